"""Dense output: the trajectory sampled at a plot cadence inside the steps, not at their ends.

The engine's steps are as long as the physics allows (the ``events`` policy: up to 600 s), so a
curve through the step ends is aliased. :class:`TrajectorySampler` takes, after each step (or
each reference segment), the states at the times of a regular grid inside it: every
``output.sample_s`` of simulated time, and every ``output.pass_sample_s`` while a station sees
the debris at or above its epsilon (``sim.ledger.in_view``). After a lockstep step
(:meth:`TrajectorySampler.sample_step`, the engine's and the propagator node's one call) the
states come from the step's own held equation, integrated from its start state on from one
grid time to the next in one compiled call a step (``fast.sampling.sample_step``; the step's
end state at its end); after a reference segment from the caller's ``state_at``, the
reference's continuous forces re-integrated (``engine.simulate_reference``). The step's own
result is never touched: the samples are computed after it, separately (docs/design.md,
"Dense output")."""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from laser_station.physics import fast
from laser_station.physics.constants import NS_PER_S, R_EARTH_WGS84_m
from laser_station.physics.fast import sampling as fast_sampling
from laser_station.sim.ledger import in_view

#: :meth:`TrajectorySampler.sample_step` computes a step's samples in one compiled call
#: (``fast.sampling.sample_step``); False keeps the Python path it replaced, a call per sample
#: (``step`` with ``TimeMaster.state_in_step``, each afresh from the step's start), for the
#: test that compares the two and the benchmark.
COMPILED_SAMPLES = True

#: The trajectory's columns before the per-station elevations (``trajectory.csv``).
TRAJECTORY_COLUMNS = ("t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "altitude_km")


def grid_ns(t0_ns: int, t1_ns: int, every_ns: int) -> range:
    """The multiples of ``every_ns`` in (t0_ns, t1_ns] (ns; empty for ``every_ns`` 0)."""
    if every_ns <= 0 or t1_ns <= t0_ns:
        return range(0)
    return range((t0_ns // every_ns + 1) * every_ns, t1_ns + 1, every_ns)


class TrajectorySampler:
    """The sampled trajectory of one run (``SimResult.trajectory``, ``trajectory.csv``).

    Parameters
    ----------
    models : sequence of fast.ForceModel
        One per station (its site and epsilon), in station order.
    names : sequence of str
        The station names: one station gives ``elevation_deg``, several
        ``elevation_deg@NAME`` (the time series' naming).
    sample_s : float, s
        ``output.sample_s``: the cadence everywhere (0: none outside passes).
    pass_sample_s : float, s
        ``output.pass_sample_s``: the cadence while a station sees the debris (0: none more).
    max_rows : int
        ``output.max_rows``, the memory bound: when the rows reach it both cadences are
        doubled and the rows off the new grids dropped (:attr:`thinned` counts the
        doublings), so the cadence stays regular.

    Notes
    -----
    A sample at time t is on the ``sample_s`` grid (t a multiple of it, from the epoch), or on
    the ``pass_sample_s`` grid with a station seeing the debris at t. The pass grid is tried
    only in a step where a station sees the debris at its start or its end: both policies
    land no step across a whole pass (the ``events`` policy lands on every epsilon crossing,
    the ``fixed`` one takes fine steps near epsilon; the reference ends a segment at each).

    The stepping engine and the propagator node call :meth:`sample_step` after each step of
    their ``TimeMaster``: one compiled call computes the step's samples
    (``fast.sampling.sample_step``). :meth:`step` takes any ``state_at`` instead, a Python
    call per sample (the reference mode's).
    """

    def __init__(self, models: Sequence, names: Sequence[str], sample_s: float,
                 pass_sample_s: float, max_rows: int = 250_000):
        self.models = list(models)
        self.names = list(names)
        self.sample_ns = round(float(sample_s) * NS_PER_S)
        self.pass_ns = round(float(pass_sample_s) * NS_PER_S)
        self.max_rows = max(2, int(max_rows))
        self.thinned = 0
        # The rows: times (int64 ns), eci states (m, m/s) and each station's elevation (rad;
        # a row is in a pass when one is at its epsilon), the first ``_rows`` of buffers that
        # grow up to max_rows.
        self._rows = 0
        self._T = np.empty(0, dtype=np.int64)
        self._Y = np.empty((0, 6))
        self._EL = np.empty((0, len(self.models)))
        self._last = None  # (t_ns, y) of the run's last state
        self._stations = None  # the stations' packed network (sample_step's elevations)
        self._y_from = np.empty(6)
        self._eps = np.array([m.min_elevation_rad for m in self.models], dtype=np.float64)

    @property
    def enabled(self) -> bool:
        return self.sample_ns > 0 or self.pass_ns > 0

    def elevations_rad(self, t_s: float, y: np.ndarray) -> list[float]:
        """Each station's elevation at (t_s, y) (rad), ``fast.look`` as the ledger's passes."""
        return [float(fast.look(t_s, y, m)[0]) for m in self.models]

    def seen(self, el_rad: Sequence[float]) -> bool:
        """A station sees the debris at or above its epsilon (``sim.ledger.in_view``)."""
        return any(in_view(e, m.min_elevation_rad) for e, m in zip(el_rad, self.models))

    def start(self, t_ns: int, y: np.ndarray) -> None:
        """The run's first state (always a sample)."""
        y = np.array(y[:6], dtype=np.float64)
        self._add(int(t_ns), y, self.elevations_rad(t_ns / NS_PER_S, y))

    def sample_step(self, tm, maybe_pass: bool, collect: bool = False) -> list:
        """The samples of the step a time master has just taken (``TimeMaster.advance``): the
        one call the stepping engine and the propagator node make after each step.

        ``tm`` : sim.lockstep.TimeMaster, just advanced; ``maybe_pass``: a station saw the
        debris at the step's start or sees it at its end (the ledger's view before and after
        the step: the pass grid is tried). The grid times, their states (the step's held
        equation, ``TimeMaster.held_step``, integrated on from one time to the next; the
        step's end state at its end), the elevations and the keep rule are one compiled call
        (``fast.sampling.sample_step``), resumed only when the rows reach ``max_rows`` (they
        are thinned, as :meth:`step` thins them) or the buffers' length.

        ``collect``: return the samples taken, in time order, as (t_ns, y (6,)) (the
        propagator node publishes them; a reader that takes them again in this order,
        :func:`sampler_of_points`, has the same rows); else [].
        """
        los, t0_s, t0_ns, y0, held, P = tm.held_step()
        if not COMPILED_SAMPLES:
            added = self.step(t0_ns, tm.t_ns, maybe_pass, tm.state_in_step)
            return [(t, y) for t, y, _ in added] if collect else []
        taken = []
        s_ns, p_ns, t1_ns = self.sample_ns, self.pass_ns, tm.t_ns
        if ((s_ns <= 0 or t1_ns // s_ns == t0_ns // s_ns)
                and not (maybe_pass and p_ns > 0 and t1_ns // p_ns != t0_ns // p_ns)):
            return taken  # no grid time in (t0_ns, t1_ns]
        if self._stations is None:
            self._stations = (self.models[0].packed if len(self.models) == 1
                              else fast.StationNetwork(self.models).packed)
        y_from = self._y_from
        y_from[:] = y0
        from_ns = t0_ns
        while True:
            if self._rows >= len(self._T):
                self._grow()
            first = self._rows
            self._rows, from_ns = fast_sampling.sample_step(
                los, t0_s, t0_ns, tm.t_ns, tm.y, held, P, self._stations, self.sample_ns,
                self.pass_ns, maybe_pass, self.max_rows, from_ns, y_from, self._rows, self._T,
                self._Y, self._EL)
            if collect:  # before a thinning moves them
                taken += [(int(t), y.copy()) for t, y in zip(self._T[first:self._rows],
                                                             self._Y[first:self._rows])]
            if from_ns < 0:
                return taken
            if self._rows >= self.max_rows:
                self._thin()

    def _times(self, t0_ns: int, t1_ns: int, maybe_pass: bool) -> list[int]:
        """The candidate sample times of a step from t0_ns to t1_ns (ns, increasing)."""
        coarse = grid_ns(t0_ns, t1_ns, self.sample_ns)
        if not (maybe_pass and self.pass_ns > 0):
            return list(coarse)
        return sorted(set(coarse).union(grid_ns(t0_ns, t1_ns, self.pass_ns)))

    def step(self, t0_ns: int, t1_ns: int, maybe_pass: bool,
             state_at: Callable[[int], np.ndarray]) -> list:
        """The samples in (t0_ns, t1_ns] of a step (or segment) from t0_ns to t1_ns, a
        Python call of ``state_at`` per sample (the reference mode's); returns them as (t_ns,
        y (6,), elevations rad).

        ``maybe_pass``: a station sees the debris at the step's start or end (the pass grid
        is tried). ``state_at(t_ns)`` gives the state (6,) at a time in the step; it is
        called in increasing time order."""
        added = []
        for t_ns in self._times(t0_ns, t1_ns, maybe_pass):
            # On the grids as they are now (a sample may have just thinned them)
            on_coarse = self.sample_ns > 0 and t_ns % self.sample_ns == 0
            on_pass = maybe_pass and self.pass_ns > 0 and t_ns % self.pass_ns == 0
            if not (on_coarse or on_pass):
                continue
            y = np.array(state_at(t_ns)[:6], dtype=np.float64)
            el = self.elevations_rad(t_ns / NS_PER_S, y)
            if on_coarse or self.seen(el):
                self._add(t_ns, y, el)
                added.append((t_ns, y, el))
        return added

    def finish(self, t_ns: int, y: np.ndarray) -> None:
        """The run's last state: a last sample unless it is on the grid already."""
        self._last = (int(t_ns), np.array(y[:6], dtype=np.float64))

    def _add(self, t_ns, y, el) -> None:
        if self._rows >= len(self._T):
            self._grow()
        k = self._rows
        self._T[k] = t_ns
        self._Y[k] = y
        self._EL[k] = el
        self._rows += 1
        if self._rows >= self.max_rows:
            self._thin()

    def _grow(self) -> None:
        """Twice the buffers' length (at least 1024 rows, at most max_rows)."""
        cap = min(self.max_rows, max(1024, 2 * len(self._T)))
        k = self._rows
        for name in ("_T", "_Y", "_EL"):
            old = getattr(self, name)
            new = np.empty((cap,) + old.shape[1:], dtype=old.dtype)
            new[:k] = old[:k]
            setattr(self, name, new)

    def _thin(self) -> None:
        """Double both cadences, dropping the rows off the new grids (the first stays)."""
        self.sample_ns *= 2
        self.pass_ns *= 2
        self.thinned += 1
        n = self._rows
        t_ns, els = self._T[:n], self._EL[:n]
        keep = np.zeros(n, dtype=bool)
        keep[0] = True
        if self.sample_ns:
            keep |= t_ns % self.sample_ns == 0
        if self.pass_ns:
            # A row in a pass: a station saw the debris there (its elevations tell)
            keep |= np.any(els >= self._eps, axis=1) & (t_ns % self.pass_ns == 0)
        k = int(np.count_nonzero(keep))
        for buf in (self._T, self._Y, self._EL):
            buf[:k] = buf[:n][keep]
        self._rows = k

    def describe(self) -> dict:
        """The summary's ``trajectory`` entry: rows, cadences, and whether they were thinned."""
        out = {"rows": len(self.columns().get("t_s", ())),
               "sample_s": self.sample_ns / NS_PER_S, "pass_sample_s": self.pass_ns / NS_PER_S,
               "source": "the integrator's solution inside each step (docs/design.md, "
                         "Dense output), plus the last state"}
        if self.thinned:
            out["thinned"] = (f"the cadences were doubled {self.thinned} times: the rows "
                              f"reached output.max_rows (the memory bound)")
        return out

    def columns(self) -> dict:
        """``t_s``, the eci state (m, m/s), ``altitude_km`` (|r| - R_WGS84, spherical) and each
        station's ``elevation_deg`` (``@NAME`` in a network); {} without samples."""
        n = self._rows
        t_ns, y, el = self._T[:n].copy(), self._Y[:n].copy(), self._EL[:n].copy()
        if self._last is not None and (not len(t_ns) or self._last[0] > t_ns[-1]):
            t_last, y_last = self._last
            t_ns = np.append(t_ns, np.int64(t_last))
            y = np.vstack([y, y_last.reshape(1, 6)])
            el = np.vstack([el, np.reshape(self.elevations_rad(t_last / NS_PER_S, y_last),
                                           (1, -1))])
        if not len(t_ns):
            return {}
        cols = {"t_s": t_ns / NS_PER_S,
                "x_m": y[:, 0], "y_m": y[:, 1], "z_m": y[:, 2],
                "vx_m_s": y[:, 3], "vy_m_s": y[:, 4], "vz_m_s": y[:, 5],
                "altitude_km": (np.linalg.norm(y[:, :3], axis=1) - R_EARTH_WGS84_m) / 1e3}
        el = np.degrees(el)
        suffix = [""] if len(self.names) == 1 else [f"@{n}" for n in self.names]
        for k, sfx in enumerate(suffix):
            cols[f"elevation_deg{sfx}"] = el[:, k]
        return cols


class ReferenceSamples:
    """The reference run's dense output and time series, segment by segment: the
    ``on_segment`` of ``sim.reference.run_reference``.

    The samples inside a segment re-integrate its continuous forces (``fast.integrate_segment``
    with the segment's firing flags, the run's tolerances, no event but the sample time) from
    the segment's start state, on from one sample to the next; the segment's own result is not
    touched. The time series (``StepRecorder``, the stepping series' columns) gets a row at
    every segment's start (the located events), at each sample inside it and at the last
    state, then the series rule of ``output.decimate_s`` as the stepping series.

    Parameters
    ----------
    models : sequence of fast.ForceModel
        One per station, as ``run_reference`` integrates them.
    sampler : TrajectorySampler
    recorder : laser_station.sim.result.StepRecorder or None
        The time series (None: none).
    mass_kg : float, kg
        The debris mass (the forces' columns, N).
    rtol, atol_m : float
        ``run_reference``'s tolerances.
    """

    def __init__(self, models, sampler: TrajectorySampler, recorder, mass_kg: float,
                 rtol: float, atol_m: float = 1e-3):
        self.models = list(models)
        self.network = self.models[0] if len(self.models) == 1 else fast.StationNetwork(
            self.models)
        self.sampler = sampler
        self.recorder = recorder
        self.mass_kg = float(mass_kg)
        self.rtol, self.atol_m = float(rtol), float(atol_m)

    def start(self, y0: np.ndarray) -> None:
        """The run's first state (t = 0)."""
        if self.sampler.enabled:
            self.sampler.start(0, y0)

    def __call__(self, t0_s: float, y0: np.ndarray, seg, firing) -> None:
        y0 = np.array(y0, dtype=np.float64)
        firing = [bool(f) for f in firing]
        self._row(t0_s, y0, firing)
        if not self.sampler.enabled:
            return
        t0_ns, t1_ns = round(t0_s * NS_PER_S), round(seg.t_s * NS_PER_S)
        seen = (self.sampler.seen(self.sampler.elevations_rad(t0_s, y0))
                or self.sampler.seen(self.sampler.elevations_rad(seg.t_s, seg.y)))
        at = [t0_s, y0]

        def state_at(t_ns: int) -> np.ndarray:
            t_s = t_ns / NS_PER_S
            if t_s > at[0]:
                step = fast.integrate_segment(at[0], at[1], t_s, self.network, firing=firing,
                                              rtol=self.rtol, atol_m=self.atol_m, events=0)
                at[:] = [step.t_s, np.array(step.y)]
            return at[1]

        for t_ns, y, _ in self.sampler.step(t0_ns, t1_ns, seen, state_at):
            if t_ns < t1_ns:  # the segment's end is the next one's start row
                self._row(t_ns / NS_PER_S, y, firing)

    def finish(self, t_s: float, y: np.ndarray) -> None:
        """The run's last state (laser off: nothing is integrated past it)."""
        y = np.array(y[:6], dtype=np.float64)
        if self.sampler.enabled:
            self.sampler.finish(round(t_s * NS_PER_S), y)
        self._row(t_s, y, [False] * len(self.models))

    def _row(self, t_s: float, y: np.ndarray, firing) -> None:
        """A series row at (t_s, y) with the stations' ``firing``: as the stepping series'
        (``StepRecorder.add``), the forces from the reference's own right-hand side."""
        if self.recorder is None:
            return
        y6 = np.array(y[:6], dtype=np.float64)
        rows, seen, drag_N = [], False, None
        for model, on in zip(self.models, firing):
            el, range_m, _, _ = fast.look(t_s, y6, model)
            _, drag, laser = fast.accel_components(t_s, y6, model, on)
            vis = in_view(el, model.min_elevation_rad)
            seen = seen or vis
            drag_N = self.mass_kg * drag
            laser_N = self.mass_kg * laser
            rows.append((el if vis else np.nan, range_m if vis else np.nan, el,
                         bool(on and laser_N.any()), laser_N))
        self.recorder.add(round(t_s * NS_PER_S), y6, rows, drag_N, None,
                          seen or any(r[3] for r in rows))


def sampler_of_points(models: Sequence, names: Sequence[str], sample_s: float,
                      pass_sample_s: float, max_rows: int, points: dict,
                      last=None) -> TrajectorySampler:
    """The sampler of a run whose samples were published (``debris/trajectory``: a
    recording, or the orchestrator's monitor): the same rows as the run's own sampler.

    ``points``: {t_ns: y (6,)}, every sample the run took (the first is its first state);
    ``last``: (t_ns, y) of the run's last state, or None. Each sample is taken as the run's
    sampler took it (its elevations and pass from the same ``fast.look``, the same thinning
    at ``max_rows``), so :meth:`TrajectorySampler.columns` gives the run's own columns.
    """
    sampler = TrajectorySampler(models, names, sample_s, pass_sample_s, max_rows)
    times = sorted(points)
    if times:
        sampler.start(times[0], points[times[0]])
    for t_ns in times[1:]:
        y = np.array(points[t_ns][:6], dtype=np.float64)
        sampler._add(int(t_ns), y, sampler.elevations_rad(t_ns / NS_PER_S, y))
    if last is not None:
        sampler.finish(*last)
    return sampler
