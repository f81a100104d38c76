"""The in-process simulation: the node roles stepped in one process, and the reference mode.

``simulate(scenario)`` runs exactly the lockstep that the ROS node graph runs (tracker, laser
controller, drag model, propagator; forces held over each step), without DDS.
``simulate_reference(scenario)`` integrates the same forces continuously with an adaptive DOP853
integrator and located firing events, for one station or a network; the two must agree (tests
check it, per station for a network). Both also sample the trajectory inside their steps
(``sim.dense``: ``SimResult.trajectory``).
"""

from __future__ import annotations

import math
import time
from typing import Callable

from laser_station.physics.constants import NS_PER_S
from laser_station.scenario import Scenario
from laser_station.sim.assembly import (
    build_roles,
    check_reference_supported,
    engagement_policy,
    initial_state,
    station_models,
    target_heat,
    target_summary,
)
from laser_station.sim.dense import ReferenceSamples, TrajectorySampler
from laser_station.sim.lockstep import StepError, TimeMaster
from laser_station.sim.reference import run_reference
from laser_station.sim.result import SimResult, StepRecorder

__all__ = ["StepError", "simulate", "simulate_reference", "warm_up"]


def simulate(s: Scenario, progress: Callable[[float, float, int], None] | None = None,
             record: bool = True) -> SimResult:
    """Run the lockstep in one process until the perigee target or ``stop.max_duration_s``.

    Parameters
    ----------
    s : Scenario
    progress : callable(t_s, perigee_altitude_m, engagements) or None
        Called every few hundred steps (a progress bar).
    record : bool
        Keep the time series (the steps ``sim.result.SeriesRule`` keeps with
        ``output.decimate_s``) and the sampled trajectory (``sim.dense``, at
        ``output.sample_s`` and ``output.pass_sample_s``, from each step's own held
        integration: the steps are the same either way).

    Raises
    ------
    StepError
        A step gave a non-finite force or state (the message names the step time and cause).
    """
    wall0 = time.perf_counter()
    roles = build_roles(s)
    names = list(roles.trackers)
    stations = [(roles.trackers[n], roles.lasers[n], laser_key(s, n)) for n in names]
    lasers = [key for _, _, key in stations]
    drag = roles.drag
    tm = TimeMaster(roles.orbit_stepper, initial_state(s), round(s.stop.max_duration_s * NS_PER_S),
                    names, target_heat(s))
    pulsed = tm.ledger.heat is not None
    rec = StepRecorder(names, s.output.decimate_s, s.output.max_rows)
    tallies = list(tm.ledger.stations.values())  # each one's view of the current state
    dense = TrajectorySampler(roles.orbit_stepper.step_policy.models, names, s.output.sample_s,
                              s.output.pass_sample_s, s.output.max_rows)
    dense = dense if record and dense.enabled else None
    if dense is not None:
        dense.start(tm.t_ns, tm.y)
    interrupted = False
    try:
        while True:
            t_s, y = tm.t_s, tm.y
            forces = {}
            rows = []
            for tracker, laser, key in stations:
                track = tracker.track(t_s, y[:3], y[3:])
                forces[key], firing = laser.command(track, perigee_reached=tm.reached)
                if record:
                    seen = track.visible
                    rows.append((track.elevation_rad if seen else float("nan"),
                                 track.range_m if seen else float("nan"), track.elevation_rad,
                                 firing, forces[key]))
            forces["drag"] = f_drag = drag.force(t_s, y[:3], y[3:])
            beams = [getattr(laser, "beam", None) for _, laser, _ in stations] if pulsed \
                else None
            if record:
                # The series rule's "active": the ledger's passes and laser-on tests.
                active = any(t.visible for t in tallies) or any(
                    forces[key].any() for key in lasers)
                rec.add(tm.t_ns, y, rows, f_drag, beams, active)
            if tm.final:
                break
            if dense is None:
                tm.advance(forces, lasers, beams)
            else:  # the samples inside the step, after it (the step itself as without)
                seen0 = any(t.visible for t in tallies)
                tm.advance(forces, lasers, beams)
                dense.sample_step(tm, seen0 or any(t.visible for t in tallies))
            if progress is not None and tm.steps % 500 == 0:
                progress(tm.t_s, tm.perigee_altitude_m, sum(t.engagements for t in tallies))
    except KeyboardInterrupt:
        interrupted = True
    if dense is not None:
        dense.finish(tm.t_ns, tm.y)
    return SimResult.of(tm.figures(), mode="stepping", wall_time_s=time.perf_counter() - wall0,
                        scenario=s.to_dict(), interrupted=interrupted, target=target_summary(s),
                        timeseries=rec.columns() if record else {},
                        decimate_s=s.output.decimate_s if record else math.nan,
                        series_stride=rec.stride,
                        trajectory=dense.columns() if dense is not None else {},
                        trajectory_info=dense.describe() if dense is not None else {})


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel a run calls; return the seconds taken.

    :func:`laser_station.physics.fast.warm_up` calls each public kernel once; the stepping
    engine also calls kernels of ``fast.stepping`` with its own arrays, so the schema's default
    scenario (the thesis baseline: coasting, one engagement, drag, the perigee stop) is run
    too, without a time series (about 0.2 s once compiled). A kernel compiled during a node's
    first step instead stalled the lockstep by 7-15 s on a fresh clone (issue 18);
    ``test/physics/test_warm_up.py`` checks that runs of the other models compile nothing
    more. Once a process: compiled kernels stay loaded, so later calls return at once.
    """
    global _warm
    from laser_station.physics import fast
    from laser_station.scenario import load_scenario

    t0 = time.perf_counter()
    if not _warm:
        fast.warm_up()
        simulate(load_scenario(None), record=False)
        _warm = True
    return time.perf_counter() - t0


_warm = False  # warm_up() has run in this process


def laser_key(s: Scenario, station: str) -> str:
    """The name of a station's laser force: ``laser`` alone, ``STATION/laser`` in a network."""
    return f"{station}/laser" if s.is_network else "laser"


def simulate_reference(s: Scenario, record: bool = True) -> SimResult:
    """The continuous reference: adaptive DOP853 with every force inside and located events.

    With ``record`` the run also has a time series (the stepping series' columns, rows at each
    segment's start, the samples and the last state, ``sim.dense.ReferenceSamples``) and its
    sampled trajectory (the dense output, re-integrated; docs/design.md).

    Every station (one, or each of a network's) has its own force model (site, epsilon, laser
    gain) and firing policy, as in :func:`simulate`; the figures carry the same per-station
    ``stations`` entries and totals.

    With ``atmosphere.model: nrlmsis`` the drag is NRLMSIS 2.1 tabulated: the compiled
    integrator reads the piecewise-exponential table of its daily global mean on the epoch day
    (``assembly.atmosphere_table``), without the diurnal and latitudinal variation the
    stepping engine sees (docs/atmosphere.md).

    Raises
    ------
    ScenarioError
        ``laser.model: pulsed`` (its kernels hold the intensity model's laser only).
    """
    check_reference_supported(s, "simulate --reference")
    wall0 = time.perf_counter()
    models, names = station_models(s), s.station_names()
    dense = TrajectorySampler(models, names, s.output.sample_s, s.output.pass_sample_s,
                              s.output.max_rows)
    rec = StepRecorder(names, s.output.decimate_s, s.output.max_rows) if record else None
    samples = ReferenceSamples(models, dense if record else TrajectorySampler(
        models, names, 0.0, 0.0), rec, s.debris.mass_kg, s.integrator.reference_rtol)
    y0 = initial_state(s)
    samples.start(y0)
    res = run_reference(models, [engagement_policy(v) for v in s.station_views()],
                        y0, s.stop.max_duration_s, rtol=s.integrator.reference_rtol,
                        names=names, on_segment=samples)
    samples.finish(res.final_t_s, res.final_state)
    return SimResult.of(res, mode="reference", wall_time_s=time.perf_counter() - wall0,
                        scenario=s.to_dict(), target=target_summary(s),
                        timeseries=rec.columns() if rec is not None else {},
                        decimate_s=s.output.decimate_s if rec is not None else math.nan,
                        series_stride=rec.stride if rec is not None else 1,
                        trajectory=dense.columns() if record and dense.enabled else {},
                        trajectory_info=dense.describe() if record and dense.enabled else {})
