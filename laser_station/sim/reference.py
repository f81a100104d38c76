"""The continuous reference mode: every force inside an adaptive DOP853, firing at located events.

The stepping engine holds the forces constant over each step; the reference integrates gravity
(+ J2), drag and the laser continuously (``fast.integrate_segment``) and takes the discrete
firing decisions only at located events: the elevation crossing epsilon (rise, set), the range
rate crossing zero (culmination), the policy timer (end of an engagement or of a gap) and the
perigee reaching the target. At each event it asks the same :class:`EngagementPolicy` as the
stepping engine whether to fire until the next event. A station network has a policy per
station, each asked in its own geometry (every station's crossings are located), and the laser
term is the sum of the firing stations' recoils.

The Python loop runs once per segment (tens to hundreds per run), never per step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import logging
import math
from typing import Callable

import numpy as np

from laser_station.physics import fast
from laser_station.physics.engagement import EngagementPolicy
from laser_station.physics.fast import Event, ForceModel, event_bit
from laser_station.sim.result import Figures

_log = logging.getLogger(__name__)

# Names in ``ReferenceResult.events``.
_EVENT_NAMES = {
    (Event.ELEVATION, 1): "rise",
    (Event.ELEVATION, -1): "set",
    (Event.RANGE_RATE, 1): "culmination",
    (Event.RANGE_RATE, -1): "range_max",
    (Event.TIMER, 1): "timer",
    (Event.PERIGEE, -1): "perigee_target",
    (Event.END, 1): "end",
}

# A run is tens to hundreds of segments; this many means an event chatters.
_MAX_SEGMENTS = 1_000_000


@dataclass
class ReferenceResult(Figures):
    """Outcome of a reference run: the :class:`Figures` (``sim_steps`` = accepted DOP853 steps
    over all segments; ``engagements`` and ``passes`` from the policies, per station in
    ``stations`` and summed) and the following.

    Attributes
    ----------
    final_state : (6,) ndarray, m and m/s (eci)
    segments : int
        Calls of the compiled integrator.
    events : list of (t_s, name)
        Located events ("rise", "set", "culmination", "range_max", "timer", "perigee_target",
        "end") and the firing changes ("fire_start", "fire_stop") in time order. In a network
        a station's events and firing changes carry its name: "rise@potsdam".
    """

    final_state: np.ndarray = None
    segments: int = 0
    events: list = field(default_factory=list)


def _conditions(models, t_s: float, y: np.ndarray, event: Event, direction: int, stations):
    """Per station (visible, approaching), and perigee_reached, at a segment boundary.

    At the crossing event itself the crossing direction decides for the station(s) whose event
    it is (the function is ~0 there).
    """
    visible, approaching = [], []
    for j, model in enumerate(models):
        g = fast.event_values(t_s, y, model)
        vis, appr = g[0] >= 0.0, g[1] < 0.0
        if j in stations:
            if event == Event.ELEVATION:
                vis = direction > 0
            elif event == Event.RANGE_RATE:
                appr = direction < 0
        visible.append(bool(vis))
        approaching.append(bool(appr))
    # The perigee is the same in every station's model.
    reached = bool(g[3] <= 0.0 or event == Event.PERIGEE)
    return visible, approaching, reached


def _note_firing(t: float, firing, was_firing, was_any: bool, suffix, events: list,
                 intervals: list) -> bool:
    """Log each station's firing start or stop at ``t`` and open or close the engagement
    interval (any station firing); return whether any station fires."""
    for j, (now, before) in enumerate(zip(firing, was_firing)):
        if now != before:
            events.append((t, ("fire_start" if now else "fire_stop") + suffix[j]))
    any_firing = any(firing)
    if any_firing and not was_any:
        intervals.append([t, t])
    elif was_any and not any_firing:
        intervals[-1][1] = t
    return any_firing


def run_reference(model, policy, y0: np.ndarray, t_end_s: float, rtol: float = 1e-10,
                  atol_m: float = 1e-3, progress: Callable[[float, float], None] | None = None,
                  names=None, on_segment: Callable | None = None) -> ReferenceResult:
    """Integrate every force continuously and fire at located events until deorbit or t_end.

    Parameters
    ----------
    model : ForceModel, or a sequence of them (a station network)
        One force model per station; they may differ only in the station (site, epsilon,
        laser gain), see ``fast.StationNetwork``.
    policy : EngagementPolicy, or a sequence of them
        A fresh policy per station; each is advanced in place (their counters are the result's).
    y0 : (6,) array_like, m and m/s
        Initial eci state at t = 0.
    t_end_s : float, s
        Longest simulated time.
    rtol, atol_m : float
        DOP853 tolerances (relative; absolute on position in m, velocity gets atol_m / 1000 s).
    progress : callable(t_s, perigee_altitude_m) or None
        Called after every segment.
    names : sequence of str or None
        Station names, the keys of ``stations`` (default "station", or "station0", ... for a
        network).
    on_segment : callable(t0_s, y0, segment, firing) or None
        Called after every segment with its start (time, state) and firing flags, and its
        ``fast.SegmentResult`` (the dense output's samples, ``engine.simulate_reference``).

    Returns
    -------
    ReferenceResult

    Notes
    -----
    At every boundary each station's policy gets ``update(t, visible, approaching,
    perigee_reached)`` in its own geometry, and the earliest of their ``next_timer_s()``
    after t becomes the next segment's timer. The laser term is the sum of the firing
    stations' recoils. Totals as the stepping engine's ``Ledger``: ``engagements`` and
    ``passes`` are sums over the stations, ``laser_on_time_s`` and the engagement intervals
    those of any station firing, ``delta_v_laser_m_s`` the integral of |sum of the recoils|;
    per station its on time (exact from the events) and the integral of its own recoil.
    Passes shorter than about 1 s above epsilon can be missed (``fast.integrate_segment``).
    """
    models = [model] if isinstance(model, ForceModel) else list(model)
    policies = [policy] if isinstance(policy, EngagementPolicy) else list(policy)
    n_st = len(models)
    if len(policies) != n_st:
        raise ValueError(f"run_reference: {len(policies)} policies for {n_st} stations; give "
                         "one fresh EngagementPolicy per station")
    if names is None:
        names = ["station"] if n_st == 1 else [f"station{j}" for j in range(n_st)]
    names = list(names)
    suffix = [""] if n_st == 1 else [f"@{name}" for name in names]
    network = models[0] if n_st == 1 else fast.StationNetwork(models)
    y = np.zeros(fast.state_size(n_st))
    y[:6] = np.asarray(y0, dtype=np.float64)
    t = 0.0
    t_end_s = float(t_end_s)
    mu = models[0].mu_m3_s2
    r_earth_m = models[0].r_earth_m
    events, intervals = [], []  # (t, name); [start, end] of the engagements, any station
    steps = segments = 0
    on_time_s = 0.0
    station_on_s = [0.0] * n_st
    deorbit_t = h = math.nan
    event, direction, stations = Event.NONE, 0, ()
    visible, approaching, reached = _conditions(models, t, y, event, direction, stations)
    was_firing = [False] * n_st
    was_any = False
    while True:
        if t >= t_end_s and not reached:
            # The run ends here: close the engagements without asking the policies again.
            _note_firing(t, [False] * n_st, was_firing, was_any, suffix, events, intervals)
            break
        firing = [p.update(t, visible[j], approaching[j], reached)
                  for j, p in enumerate(policies)]
        any_firing = _note_firing(t, firing, was_firing, was_any, suffix, events, intervals)
        was_firing, was_any = firing, any_firing
        if reached:
            deorbit_t = t
            break
        if segments >= _MAX_SEGMENTS:
            raise RuntimeError(f"run_reference: {segments} segments by t = {t:.3f} s; an event "
                               "chatters. Loosen rtol or report the scenario")
        timer = min((tm for tm in (p.next_timer_s() for p in policies) if tm > t),
                    default=math.inf)
        seg = fast.integrate_segment(t, y, t_end_s, network, firing=firing, t_timer_s=timer,
                                     h0_s=h, rtol=rtol, atol_m=atol_m, events=fast.ALL_EVENTS,
                                     last_event=event, last_direction=direction,
                                     last_stations=stations)
        segments += 1
        steps += seg.steps
        if any_firing:
            on_time_s += seg.t_s - t
            station_on_s = [on + (seg.t_s - t) if f else on for on, f in zip(station_on_s, firing)]
        if on_segment is not None:
            on_segment(t, y, seg, firing)
        t, y, h = seg.t_s, seg.y, seg.h_next_s
        event, direction, stations = seg.event, seg.direction, seg.stations
        name = _EVENT_NAMES.get((event, direction), event.name.lower())
        if stations:
            events.extend((t, name + suffix[j]) for j in stations)
        else:
            events.append((t, name))
        visible, approaching, reached = _conditions(models, t, y, event, direction, stations)
        if progress is not None:
            progress(t, fast.perigee_radius_m(y, mu) - r_earth_m)
    _log.debug("reference: %d segments, %d steps, t = %.1f s", segments, steps, t)
    per_station = _per_station(names, policies, station_on_s, y)
    return ReferenceResult(
        deorbited=not math.isnan(deorbit_t), deorbit_time_s=deorbit_t,
        engagements=sum(p.engagements for p in policies),
        passes=sum(p.passes for p in policies), laser_on_time_s=on_time_s,
        delta_v_laser_m_s=float(y[6]), final_t_s=t,
        final_perigee_altitude_km=(fast.perigee_radius_m(y, mu) - r_earth_m) / 1e3,
        sim_steps=steps, engagement_intervals_s=intervals, final_state=np.array(y[:6]),
        segments=segments, events=events, stations=per_station)


def _per_station(names, policies, station_on_s, y) -> dict:
    """The figures' ``stations``: each one's passes, engagements, on time and delta-v."""
    n_st = len(names)
    # The state (fast.state_size): y[6] the delta-v of the summed recoil, y[7 + j] station j's.
    return {names[j]: {"passes": policies[j].passes, "engagements": policies[j].engagements,
                       "laser_on_time_s": station_on_s[j],
                       "delta_v_laser_m_s": float(y[6] if n_st == 1 else y[7 + j])}
            for j in range(n_st)}


def drag_decay(model: ForceModel, y0: np.ndarray, t_end_s: float, rtol: float = 1e-10,
               atol_m: float = 1e-3, stop_at_perigee: bool = True) -> ReferenceResult:
    """Laser-off integration of gravity (+ J2) and drag: one segment, the perigee stop only.

    Parameters
    ----------
    model : ForceModel
    y0 : (6,) array_like, m and m/s
    t_end_s : float, s
    rtol, atol_m : float
        As in ``run_reference``.
    stop_at_perigee : bool
        End at the perigee target (else run to t_end_s whatever the perigee).

    Returns
    -------
    ReferenceResult
        With no engagements or passes.
    """
    y = np.zeros(7)
    y[:6] = np.asarray(y0, dtype=np.float64)
    mask = event_bit(Event.PERIGEE) if stop_at_perigee else 0
    seg = fast.integrate_segment(0.0, y, float(t_end_s), model, firing=False, rtol=rtol,
                                 atol_m=atol_m, events=mask)
    deorbited = seg.event == Event.PERIGEE
    mu = model.mu_m3_s2
    name = _EVENT_NAMES.get((seg.event, seg.direction), seg.event.name.lower())
    return ReferenceResult(
        deorbited=deorbited, deorbit_time_s=seg.t_s if deorbited else math.nan,
        engagements=0, passes=0, laser_on_time_s=0.0, delta_v_laser_m_s=0.0,
        final_t_s=seg.t_s,
        final_perigee_altitude_km=(fast.perigee_radius_m(seg.y, mu) - model.r_earth_m) / 1e3,
        sim_steps=seg.steps, final_state=np.array(seg.y[:6]), segments=1,
        events=[(seg.t_s, name)])
