"""How long a lockstep step is: :class:`StepPolicy`, and the ``events`` policy's step.

- :class:`StepPolicy` (``integrator.policy``): the ``fixed`` policy's step length and the
  ``events`` policy's bounds (its longest step, the elevation bound, the timers, a pulsed
  laser's limits);
- :class:`EventStepper`: the ``events`` policy's step for the time master
  (``sim.lockstep.TimeMaster``): the held forces and their rates, the step's length, the
  laser-off steps in compiled code (``physics.fast.stepping``), and the step cut at the first
  event inside it (an epsilon crossing, a culmination, a pulsed laser's limits, the perigee
  target).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from laser_station.physics import fast
from laser_station.physics.constants import NS_PER_S, OMEGA_EARTH_GMST_rad_s
from laser_station.physics.fast import stepping as fast_stepping
from laser_station.sim.ledger import in_view

#: The ``events`` policy's steps with every laser off run their arithmetic in two compiled
#: calls (``physics.fast.stepping``), the same numbers as the Python path (a test compares
#: the two step for step); False keeps every step in Python (for that test).
COMPILED_COAST = True


def norm3(v) -> float:
    """|v| of a 3-vector (scalar arithmetic: numpy's norm costs more on 3 numbers)."""
    x, y, z = v.tolist()
    return math.sqrt(x * x + y * y + z * z)


#: The step policies (``integrator.policy``).
POLICIES = ("events", "fixed")


@dataclass
class StepPolicy:
    """Step size of the lockstep (``integrator.policy``).

    ``fixed`` (the thesis's stepping): coarse far from visibility, fine near and inside it. A
    fine step is taken while the debris approaches a station and could climb to its epsilon
    within two coarse steps at the largest possible elevation rate, |v_rel| / range + omega_E
    (the line of sight cannot turn faster than that).

    ``events``: the time master places a step on every event that changes what a node does
    (``TimeMaster``: epsilon crossings, culminations, a pulsed laser's threshold and thermal
    limit, policy timers, the perigee target) and
    otherwise lets the step grow, up to ``max_ns``, as far as the held forces stay accurate
    (``drag_rtol``) and no station can reach its epsilon (:meth:`reach_ns`).

    Attributes
    ----------
    models : list of fast.ForceModel
        One per station (its site and epsilon), in the network's order.
    coarse_ns, fine_ns : int, ns
        ``fixed``: the two steps. ``events``: ``fine_ns`` is the longest step while a pulsed
        laser fires (its scale is held over the step), ``coarse_ns`` the first step (no rate
        of the held forces is known yet).
    policy : {"events", "fixed"}
    max_ns : int, ns
        ``events``: the longest step.
    drag_rtol : float
        ``events``: the largest relative change of the held non-laser force over one step,
        from its rate over the last step.
    min_ns : int, ns
        ``events``: the shortest step the elevation bound may ask for (the reference mode's
        1 s: a pass above epsilon for less than that inside one step can be missed).
    timers : list of (int, int, int)
        ``events``: per station (max engagement ns, engagement gap ns, engagements per pass).
    pulsed : list of (PulsedLimits or None)
        ``events``: per station, a pulsed laser's limits as events (None: intensity model).
    """

    models: list
    coarse_ns: int
    fine_ns: int
    policy: str = "fixed"
    max_ns: int = 600 * 1_000_000_000
    drag_rtol: float = 1.0e-3
    min_ns: int = 1_000_000_000
    timers: list = None
    pulsed: list = None
    _reach_args: tuple = field(default=None, init=False, repr=False, compare=False)

    def looks(self, t_s: float, y: np.ndarray) -> list[tuple]:
        """``fast.look`` of every station at (t_s, y): (elevation, range, range rate, |v_rel|)."""
        return [fast.look(t_s, y, model) for model in self.models]

    def step_ns(self, t_s: float, y: np.ndarray, looks: list | None = None) -> int:
        """``fixed``: length of the step that starts at ``t_s`` from state ``y`` (6,) (integer
        ns); ``looks``: :meth:`looks` at that state, if the caller has them already."""
        if self.fine_ns == self.coarse_ns:
            return self.coarse_ns
        for model, look in zip(self.models, looks or self.looks(t_s, y)):
            el_rad, range_m, rr_m_s, vrel_m_s = look
            if rr_m_s >= 0.0:
                continue
            rate_rad_s = vrel_m_s / range_m + OMEGA_EARTH_GMST_rad_s
            if model.min_elevation_rad - el_rad <= 2.0 * rate_rad_s * self.coarse_ns * 1e-9:
                return self.fine_ns
        return self.coarse_ns

    def reach_ns(self, looks: list, y: np.ndarray) -> int:
        """``events``: a step (ns) within which no station below its epsilon can reach it.

        Two lower bounds on the time to reach epsilon; the larger holds. (1) The elevation
        rate is at most |v_rel| / range + omega_E; over a step of dt the range cannot fall
        below range - |v_rel| dt (nor below the debris' height over the highest ground,
        |r| - 6400 km), so dt (|v_rel| / (range - |v_rel| dt) + omega_E) = gap bounds the time
        to climb the gap; its fixed point is approached from below by the odd iterates, and
        the smallest of three iterates is taken. (2) Above epsilon the range is at most the
        slant range at epsilon of a debris at its apogee radius seen from 6387 km (the highest
        station), and the range falls at most at the largest relative speed (the speed at
        perigee plus the highest station's), so the time to close that distance bounds it
        too. Times 0.9 for the speed's change, and never less than ``min_ns``.
        """
        net, sin_eps = self.reach_args()
        return fast_stepping.reach_ns(y, np.array(looks, dtype=np.float64), net, sin_eps,
                                      self.min_ns, self.max_ns)

    def reach_args(self) -> tuple:
        """The compiled bound's station arguments (``fast.stepping``, shared with the
        laser-off steps): the stations' packed models and sin(epsilon), made once."""
        if self._reach_args is None:
            self._reach_args = (
                fast.StationNetwork(tuple(self.models)).packed,
                np.array([math.sin(m.min_elevation_rad) for m in self.models]))
        return self._reach_args

    def sin_eps(self) -> np.ndarray:
        """sin(epsilon) of each station, in station order."""
        return self.reach_args()[1]


class EventStepper:
    """The ``events`` policy's steps of one run, as the time master asks for them.

    It keeps what a step needs from the steps before it: the held non-laser forces of the
    last steps (their rates), the event values at the current state as the last step's end
    found them, and the compiled laser-off steps' arrays.

    Parameters
    ----------
    stepper : laser_station.sim.roles.OrbitStepper
        The orbit's step under held forces, with the step policy.
    ledger : laser_station.sim.ledger.Ledger
        The time master's ledger (the stop rule's state, the policy timers' tallies).
    t_max_ns : int, ns
        ``stop.max_duration_s``.
    """

    def __init__(self, stepper, ledger, t_max_ns: int):
        self.stepper = stepper
        self.ledger = ledger
        self.t_max_ns = int(t_max_ns)
        self.t_ns, self.t_s, self.y, self._looks = 0, 0.0, None, None  # the step's start
        self._other_prev = None  # (t_ns, summed non-laser force) of the last step
        self.events = 0  # steps shortened to land on an event
        # (stations above epsilon, event values) at the current state, as the last step's end
        # found them: the next step starts from the same numbers
        self._v_end, self._seen = None, None
        self._coast = None  # the compiled steps' arrays
        self._beams = None  # the current step's beams (pulsed lasers)
        self.hold = None  # the hold of the last step returned (its dense output)
        if COMPILED_COAST and stepper.hold_network is not None:
            n = len(stepper.step_policy.models)
            self._coast = {
                "hist": np.zeros(5), "hist_t": np.zeros(2, dtype=np.int64),
                "hist_rest": np.zeros((2, 3)), "out": np.zeros(5), "hold_len": 10 + 2 * n,
                "values": np.zeros(2 * n + 1), "looks_at": None, "looks_of": None}

    def step(self, t_ns: int, y: np.ndarray, looks: list, laser_f, other, beams):
        """The step from (``t_ns``, ``y``), where the stations' looks are ``looks``, with each
        station's laser force ``laser_f`` (N), the summed other forces ``other`` (N) and the
        pulsed lasers' ``beams``: (dt_ns, state at its end, the end's values/looks/perigee or
        None when the integration failed, the laser hold's parts)."""
        self.t_ns, self.t_s, self.y, self._looks = t_ns, t_ns / NS_PER_S, y, looks
        dt_ns, y1, end, parts = self._event_step(laser_f, other, beams)
        self._v_end = None if end is None else (self._seen, end[0])
        return dt_ns, y1, end, parts

    # --- the events step policy ------------------------------------------------------------------

    def _values(self, t_s: float, y: np.ndarray, seen, looks=None, hp_m=None):
        """The event functions whose sign change a step must land on: per station elevation -
        epsilon (rad), the range rate (m/s) of the stations in ``seen`` (those above epsilon
        at the step's start: culmination matters to a laser only there), for those of them
        with a pulsed laser its two limits (``roles.PulsedLimits``: the fluence above the
        ablation threshold, J/m^2, and with the step's beams the thermal margin, K), and the
        perigee altitude above the target (m, before it is reached). Returns (values, looks,
        perigee altitude m) at (t_s, y), a time within the current step."""
        orbit = self.stepper
        pol = orbit.step_policy
        looks = looks if looks is not None else pol.looks(t_s, y)
        hp_m = hp_m if hp_m is not None else orbit.perigee_altitude_m(y)
        pulsed = pol.pulsed or [None] * len(pol.models)
        beams = self._beams or [None] * len(pol.models)
        out = []
        for j, (model, (el, _, rr, _)) in enumerate(zip(pol.models, looks)):
            out.append(el - model.min_elevation_rad)  # its sign is in_view's test
            if seen[j]:
                out.append(rr)
                if pulsed[j] is not None:
                    # dt as the controller advances its heat: the difference of float times
                    out.extend(pulsed[j].margins(t_s, y, beams[j], t_s - self.t_s))
        if not self.ledger.reached:
            out.append(hp_m - self.ledger.target_altitude_m)
        return out, looks, hp_m

    def _event_step(self, laser_f, other, beams):
        """(dt_ns, state at its end, the end's values/looks/perigee, the laser hold's parts) of
        the ``events`` policy (``roles.StepPolicy``)."""
        self._beams = beams
        if (self._coast is not None and not any(f[0] or f[1] or f[2] for f in laser_f)
                and not self._pulsed_in_view()):
            return self._coast_step(other)
        orbit, pol = self.stepper, self.stepper.step_policy
        t_ns, t_s, y = self.t_ns, self.t_s, self.y
        cap = min(pol.max_ns, self.t_max_ns - t_ns)
        kd, shape, rest, d_size = orbit.drag_split(y, other)
        kd_rate, rest_rate = 0.0, np.zeros(3)
        hist = self._other_prev
        if hist is not None and hist[4] != shape:  # the drag's form changed: start afresh
            hist = None
        if hist is None or hist[3] is None:
            # Until three held forces give their second derivative, the first step's length.
            cap = min(cap, pol.coarse_ns)
        if hist is not None:
            # First-order holds from the last step (backward differences).
            t_prev, kd_prev, rest_prev, older, _ = hist
            dt1 = (t_ns - t_prev) / NS_PER_S
            kd_rate = (kd - kd_prev) / dt1
            rest_rate = (rest - rest_prev) / dt1
            size = abs(kd) * d_size + norm3(rest)
            change = abs(kd_rate) * d_size + norm3(rest_rate)
            if size > 0.0:
                # The held parts may change by at most a fifth over a step, and the
                # extrapolation's impulse error, |f''| (dt^2/6 + dt1 dt/4) relative to f with
                # f'' from the last three steps, stays within drag_rtol.
                limit = 0.2 * size / change if change > 0.0 else math.inf
                if older is not None:
                    t_old, kd_old, rest_old = older
                    dt2 = (t_prev - t_old) / NS_PER_S
                    acc = 2.0 / (dt1 + dt2) * (abs(kd_rate - (kd_prev - kd_old) / dt2) * d_size
                                               + norm3(rest_rate - (rest_prev - rest_old) / dt2))
                    if acc > 0.0:
                        q = pol.drag_rtol * size / acc  # dt^2/6 + dt1 dt/4 = q
                        limit = min(limit, 3.0 * (-dt1 / 4.0 + math.sqrt(dt1 * dt1 / 16.0
                                                                        + 2.0 * q / 3.0)))
                # ... and a step grows at most threefold over the last one.
                limit = min(limit, 3.0 * dt1)
                cap = min(cap, max(pol.min_ns, int(min(limit, 1e6) * NS_PER_S)))
        self._other_prev = (t_ns, kd, rest,
                            None if hist is None else (hist[0], hist[1], hist[2]), shape)
        if beams is not None and any(b is not None and (f[0] or f[1] or f[2])
                                     for b, f in zip(beams, laser_f)):
            # A pulsed laser's heating is held over the step, and its thermal limit looks one
            # fine step ahead (TargetHeat.allows).
            cap = min(cap, pol.fine_ns)
        cap = min(cap, pol.reach_ns(self._looks, y))
        cap = self._timer_cap(cap, [bool(f[0] or f[1] or f[2]) for f in laser_f])
        hold, parts = orbit.hold(t_s, y, laser_f, kd, kd_rate, shape, rest, rest_rate)
        y1 = orbit.step_held(t_s, y, cap, hold)
        if not math.isfinite(sum(y1.tolist())):
            return cap, y1, None, parts  # advance() reports the failed integration
        rates = self._scale_rates(t_s, y, cap, y1, parts) if parts and pol.pulsed else None
        if rates:
            # The pulsed force follows its Cm E_int along the step (a chord from the step's
            # start to its end): held at the start's, it was a first-order error, 0.81 m/s
            # per second of step in 18.3 m/s on issue 19's 5 deg pass.
            hold, parts = orbit.hold(t_s, y, laser_f, kd, kd_rate, shape, rest, rest_rate,
                                    rates)
            y1 = orbit.step_held(t_s, y, cap, hold)
            if not math.isfinite(sum(y1.tolist())):
                return cap, y1, None, parts
        seen, v0 = self._start_values()
        end = self._values((t_ns + cap) / NS_PER_S, y1, seen)
        return self._landed(t_s, t_ns, y, hold, parts, seen, v0, cap, y1, end)

    def _scale_rates(self, t_s: float, y: np.ndarray, dt_ns: int, y1: np.ndarray,
                     parts) -> dict:
        """{station: d(scale)/dt (m/s^3 per unit (G/m) k)} of each firing pulsed laser over the
        step [t_s, t_s + dt_ns] from y to y1 (the end under the held scale): the change of
        ``PulsedLimits.scale_m_s2`` (the controller's arithmetic: fluence, Cm, intercepted
        energy) from the start to the end, over the step.

        The end's geometry is that of the step with the scale held: the laser's own change
        over the step moves the target by millimetres, a part in 1e9 of the range. A station
        whose force is not the model's at the start (another laser node's, a plugin) keeps
        its force held."""
        pulsed = self.stepper.step_policy.pulsed
        dt_s = dt_ns / NS_PER_S
        t1_s = (self.t_ns + dt_ns) / NS_PER_S
        rates = {}
        for j, sj, *_ in parts:
            limits = pulsed[j]
            if limits is None:
                continue
            s0 = limits.scale_m_s2(t_s, y)
            # The same arithmetic as the controller's force, through the hold's projection:
            # equal to rounding (1e-15 relative) when the force is the model's.
            if s0 is None or not abs(s0 - sj) <= 1e-9 * abs(sj):
                continue
            s1 = limits.scale_m_s2(t1_s, y1)
            if s1 is not None:
                rates[j] = (s1 - s0) / dt_s
        return rates

    def _pulsed_in_view(self) -> bool:
        """A station with a pulsed laser sees the debris: its limits are events
        (:meth:`_values`), which the compiled coast steps do not evaluate."""
        pol = self.stepper.step_policy
        if not pol.pulsed:
            return False
        return any(p is not None and in_view(look[0], m.min_elevation_rad)
                   for p, m, look in zip(pol.pulsed, pol.models, self._looks))

    def _timer_cap(self, cap: int, firing) -> int:
        """``cap`` (ns) shortened to the first policy timer of any station (its engagement's
        end, its gap's end); ``firing``: each station's laser force of the step is not zero."""
        t_ns = self.t_ns
        for tally, on, (eng_ns, gap_ns, per_pass) in zip(self.ledger.stations.values(), firing,
                                                          self.stepper.step_policy.timers):
            timer = tally.timer_ns(t_ns, on, eng_ns, gap_ns, per_pass)
            if timer is not None and timer > t_ns:
                cap = min(cap, timer - t_ns)
        return cap

    def _start_values(self):
        """(stations above epsilon, event values) at the step's start: the last step's end
        values when the same stations see the debris (the same state, looks and perigee)."""
        models = self.stepper.step_policy.models
        seen = [in_view(look[0], m.min_elevation_rad) for m, look in zip(models, self._looks)]
        self._seen = seen
        if self._v_end is not None and self._v_end[0] == seen:
            return seen, self._v_end[1]
        return seen, self._values(self.t_s, self.y, seen, self._looks,
                                  self.ledger.perigee_altitude_m)[0]

    def _coast_step(self, other):
        """:meth:`_event_step` with every laser off: the step's length, its hold, its end and
        the event values there from two compiled calls (``fast.stepping``), the same
        arithmetic as the Python they stand for."""
        orbit, pol = self.stepper, self.stepper.step_policy
        t_ns, t_s, y = self.t_ns, self.t_s, self.y
        c = self._coast
        cap = self._timer_cap(min(pol.max_ns, self.t_max_ns - t_ns), [False] * len(pol.models))
        hist = self._other_prev
        h, ht, hr = c["hist"], c["hist_t"], c["hist_rest"]
        if hist is None:
            h[0] = 0.0
        else:
            h[0], ht[0], h[1], hr[0], h[4] = 1.0, hist[0], hist[1], hist[2], hist[4]
            if hist[3] is None:
                h[2] = 0.0
            else:
                h[2], (ht[1], h[3], hr[1]) = 1.0, hist[3]
        looks = c["looks_at"] if c["looks_of"] is self._looks else np.array(self._looks)
        out, hold = c["out"], np.empty(c["hold_len"])
        cap = fast_stepping.plan_coast(t_ns, t_s, y, other, orbit.mass_kg, orbit.hold_network,
                                       h, ht, hr, looks, pol.sin_eps(), cap, pol.coarse_ns,
                                       pol.min_ns, pol.max_ns, pol.drag_rtol, out, hold)
        kd, shape = float(out[0]), float(out[1])
        older = None if hist is None or hist[4] != shape else (hist[0], hist[1], hist[2])
        self._other_prev = (t_ns, kd, out[2:5].copy(), older, shape)
        seen, v0 = self._start_values()
        looks_end = np.empty_like(looks)
        values = c["values"]
        y1, hp, k = fast_stepping.end_of_coast(
            (t_ns + cap) / NS_PER_S, t_s, y, cap, hold, orbit.hold_network,
            np.array(seen), self.ledger.reached, self.ledger.target_altitude_m, looks_end,
            values)
        if k == 0:
            return cap, y1, None, []  # advance() reports the failed integration
        looks_list = [tuple(row) for row in looks_end.tolist()]
        c["looks_at"], c["looks_of"] = looks_end, looks_list
        end = (values[:k].tolist(), looks_list, hp)
        return self._landed(t_s, t_ns, y, hold, [], seen, v0, cap, y1, end)

    def _landed(self, t_s, t_ns, y, hold, parts, seen, v0, cap, y1, end):
        """The step ``cap`` under ``hold`` as it ends (``end``: values, looks, perigee), or
        cut at the first event inside it."""
        orbit = self.stepper
        self.hold = hold  # the step's hold (TimeMaster.state_in_step)
        g0 = [v >= 0.0 for v in v0]
        flipped = [i for i, (a, v) in enumerate(zip(g0, end[0])) if a != (v >= 0.0)]
        if not flipped:
            return cap, y1, end, parts
        # An event inside the step: locate the first zero of the functions that changed sign
        # (Illinois regula falsi on whole nanoseconds, bracket under 1 us) and end the step on
        # the bracket's far side, where the state is past the event.
        self.events += 1

        def at(tau_ns):
            y_tau = orbit.step_held(t_s, y, tau_ns, hold)
            return y_tau, self._values((t_ns + tau_ns) / NS_PER_S, y_tau, seen)

        best = (cap, y1, end)
        for i in flipped:
            lo, hi = 0, best[0]
            f_lo = v0[i]
            f_hi = best[2][0][i] if hi == best[0] else None
            if f_hi is None or (f_hi >= 0.0) == (f_lo >= 0.0):
                continue  # an earlier root of another function came first
            state_hi = best
            side = 0
            while hi - lo > 1000:
                tau = lo + int(round((hi - lo) * f_lo / (f_lo - f_hi)))
                tau = min(max(tau, lo + 500), hi - 500)
                y_tau, vals = at(tau)
                f = vals[0][i]
                if (f >= 0.0) != (f_lo >= 0.0):
                    hi, f_hi, state_hi = tau, f, (tau, y_tau, vals)
                    if side == -1:
                        f_lo *= 0.5
                    side = -1
                else:
                    lo, f_lo = tau, f
                    if side == 1:
                        f_hi *= 0.5
                    side = 1
            best = state_hi
        # No other function may have changed sign before the chosen end: if one did (two
        # events closer than the bracket), its own zero is the earlier end.
        tau, y_end, vals = best
        again = [i for i, (a, v) in enumerate(zip(g0, vals[0])) if a != (v >= 0.0)]
        if tau < cap and set(again) - set(flipped):
            return (*self._bisect(t_s, t_ns, y, hold, seen, g0, tau, (tau, y_end, vals)), parts)
        return tau, y_end, vals, parts

    def _bisect(self, t_s, t_ns, y, hold, seen, g0, hi, state_hi):
        """Bisection on whole microseconds for the first time any sign of ``g0`` changed."""
        orbit = self.stepper
        lo = 0
        while hi - lo > 1000:
            mid = lo + (hi - lo) // 2000 * 1000 if hi - lo >= 2000 else (lo + hi) // 2
            y_mid = orbit.step_held(t_s, y, mid, hold)
            vals = self._values((t_ns + mid) / NS_PER_S, y_mid, seen)
            if [v >= 0.0 for v in vals[0]] != g0:
                hi, state_hi = mid, (mid, y_mid, vals)
            else:
                lo = mid
        return state_hi
