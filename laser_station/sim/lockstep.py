"""The lockstep as plain objects: the time master, its ledger, the step barrier, stamp pairing.

The in-process engine and the ROS nodes use these same objects, so that ``simulate`` and
``run`` agree and the logic is tested without DDS:

- :class:`TimeMaster`: the propagator's state and time, the stop rule, one step with the summed
  force held, and a check of every force and of the new state (:class:`StepError`);
- :class:`Ledger`: the run's figures accumulated step by step (the one producer of
  :class:`~laser_station.sim.result.Figures`); the bag reader replays a recording through it;
- :class:`StepBarrier`: the propagator node's wait for one answer per topic for step k, with
  the resend and timeout decisions taken on wall time;
- :class:`StampPairing`: the laser node's pairing of the track and the state of one step.
"""

from __future__ import annotations

from collections import deque
import math
from typing import Mapping

import numpy as np

from laser_station.physics.constants import NS_PER_S
from laser_station.physics.fast import stepping as fast_stepping
from laser_station.sim.result import Figures

_ZERO3 = np.zeros(3)


#: How far past the perigee target the located de-orbit step may end (m): the crossing is
#: located to a microsecond, where any physical force moves the perigee by millimetres.
PERIGEE_OVERSHOOT_m = 1000.0

#: The ``events`` policy's steps with every laser off run their arithmetic in two compiled
#: calls (``physics.fast.stepping``), the same numbers as the Python path (a test compares
#: the two step for step); False keeps every step in Python (for that test).
COMPILED_COAST = True

#: The ``fixed`` policy's bound on the held forces: the velocity change they make within one
#: step, relative to the speed. Past it the held force's own change over the step (the drag
#: goes with v^2, the line of sight with the orbit) is no longer small. Operating forces stay
#: far below it (the thesis baseline's laser over a 0.5 s step: 3e-5 of the speed; drag at
#: 120 km over a 10 s step: about 1e-5); the forces of issue 13 were 3.7 to 5e6 times the
#: speed (a 1e-9 kg target's drag, Cm 0.01 N/W at 1e12 W/m^2).
HELD_DV_FRACTION = 1.0e-2


class StepError(RuntimeError):
    """A step could not be computed accurately: the message names the step time and the cause.

    Attributes
    ----------
    t_s : float, s
        Start of the step.
    culprit : str or None
        The force (role or topic) that was non-finite, or None for the integrator itself.
    """

    def __init__(self, t_s: float, cause: str, culprit: str | None = None):
        super().__init__(f"step at t = {t_s:.3f} s failed: {cause}")
        self.t_s = t_s
        self.culprit = culprit


def _mean_norm(a, b) -> float:
    """(|a| + |b|) / 2 of two 3-vectors, exactly |a| when they are the same object."""
    na = math.sqrt(float(a @ a))
    return na if a is b else 0.5 * (na + math.sqrt(float(b @ b)))


def _norm3(v) -> float:
    """|v| of a 3-vector (scalar arithmetic: numpy's norm costs more on 3 numbers)."""
    x, y, z = v.tolist()
    return math.sqrt(x * x + y * y + z * z)


def crossing_time_s(t0_s: float, h0_m: float, t1_s: float, h1_m: float,
                    target_m: float) -> float:
    """When the perigee altitude crossed ``target_m`` between two steps (s), linear in time.

    h0 > target >= h1 is the bracket; without one (h0 <= h1) the later time is returned.
    """
    if h0_m > h1_m:
        return t0_s + (t1_s - t0_s) * ((h0_m - target_m) / (h0_m - h1_m))
    return t1_s


class _Tally:
    """One laser's (or the network's) laser-on bookkeeping."""

    __slots__ = ("engagements", "laser_on_ns", "delta_v_laser_m_s", "on", "intervals_s",
                 "passes", "visible", "on_start_ns", "last_end_ns", "pass_engagements")

    def __init__(self):
        self.engagements = 0
        self.laser_on_ns = 0
        self.delta_v_laser_m_s = 0.0
        self.on = False
        self.intervals_s: list[list[float]] = []
        self.passes = 0
        self.visible = False
        self.on_start_ns = None  # the running engagement's start (the events step policy)
        self.last_end_ns = None  # the last engagement's end in this pass
        self.pass_engagements = 0

    def step(self, t_ns: int, t1_s: float, dt_ns: int, force_N: float, mass_kg: float):
        t_s = t_ns / NS_PER_S
        on = force_N > 0.0
        if on and not self.on:
            self.engagements += 1
            self.pass_engagements += 1
            self.on_start_ns = t_ns
            self.intervals_s.append([t_s, t1_s])
        if self.on and not on:
            self.last_end_ns = t_ns
            self.on_start_ns = None
        if on:
            self.intervals_s[-1][1] = t1_s
            self.laser_on_ns += dt_ns
            self.delta_v_laser_m_s += force_N / mass_kg * dt_ns / 1e9
        self.on = on

    def see(self, visible: bool) -> None:
        if visible and not self.visible:
            self.passes += 1
            self.pass_engagements = 0
            self.last_end_ns = None
        self.visible = bool(visible)

    def timer_ns(self, t_ns: int, on: bool, max_engagement_ns: int, gap_ns: int,
                 per_pass: int) -> int | None:
        """When a firing policy with these limits changes its mind at unchanged geometry, seen
        from the laser force of the step starting at ``t_ns`` (``on``: non-zero) and the steps
        before it: the running engagement's end, or the end of the gap before the next
        engagement of this pass (``EngagementPolicy.next_timer_s``); None for never."""
        if on:
            return (self.on_start_ns if self.on else t_ns) + max_engagement_ns
        last_end = t_ns if self.on else self.last_end_ns
        engaged = self.pass_engagements
        if self.visible and last_end is not None and gap_ns > 0 and engaged < per_pass:
            return last_end + gap_ns
        return None

    def station_figures(self) -> dict:
        return {"passes": self.passes, "engagements": self.engagements,
                "laser_on_time_s": self.laser_on_ns / NS_PER_S,
                "delta_v_laser_m_s": self.delta_v_laser_m_s}


class Ledger:
    """The figures of a stepping run, accumulated from the states and the held laser forces.

    Call :meth:`observe` for every state the lockstep holds (the first one included) and
    :meth:`step` for every step between two of them, with each station's laser force held
    over it.

    Per station: passes (intervals above its epsilon), engagements (its laser-on intervals),
    laser-on time and delta-v of its own force. Totals: ``engagements`` and ``passes`` are the
    sums over the stations; ``laser_on_time_s``, ``delta_v_laser_m_s`` and the engagement
    intervals are those of the summed laser force (time with any laser on; the integral of
    |sum F| / m), so two stations firing at once are not counted twice. With one station the
    two readings are the same.

    Parameters
    ----------
    mass_kg : float, kg
    target_altitude_m : float, m
        Perigee altitude of the stop rule (r_p - a_WGS84).
    stations : sequence of str
        Station names, in the order of :meth:`observe`'s and :meth:`step`'s lists.
    heat : laser_station.physics.pulsed.TargetHeat or None
        A pulsed laser's target temperature (fresh, at the ambient): the ledger heats it with
        the sum of every station's heating power held over each step and reports its peak
        (``peak_temperature_K``).
    """

    def __init__(self, mass_kg: float, target_altitude_m: float, stations=("station",),
                 heat=None):
        self.heat = heat
        self.mass_kg = float(mass_kg)
        self.target_altitude_m = float(target_altitude_m)
        self.stations = {name: _Tally() for name in stations}
        self._total = _Tally()
        self.steps = 0
        self.reached = False
        self.deorbit_time_s = math.nan
        self.t_ns = 0
        self.perigee_altitude_m = math.nan
        self._observed = False

    @property
    def laser_on_ns(self) -> int:
        return self._total.laser_on_ns

    @property
    def delta_v_laser_m_s(self) -> float:
        return self._total.delta_v_laser_m_s

    def observe(self, t_ns: int, perigee_altitude_m: float, visible) -> None:
        """A state at ``t_ns``: its perigee altitude and each station's view (list of bool)."""
        for tally, vis in zip(self.stations.values(), visible):
            tally.see(vis)
        if not self.reached and perigee_altitude_m <= self.target_altitude_m:
            self.reached = True
            self.deorbit_time_s = (crossing_time_s(
                self.t_ns / NS_PER_S, self.perigee_altitude_m, t_ns / NS_PER_S,
                perigee_altitude_m, self.target_altitude_m) if self._observed else t_ns / NS_PER_S)
        self.t_ns = int(t_ns)
        self.perigee_altitude_m = float(perigee_altitude_m)
        self._observed = True

    def step(self, t_ns: int, dt_ns: int, laser_forces_N, beams=None, laser_end_N=None) -> None:
        """The step [t_ns, t_ns + dt_ns) with each station's laser force (N) held over it;
        ``beams``: each station's :class:`~laser_station.sim.roles.Beam` of the step (None
        for an intensity-model station), with a ``heat`` model; ``laser_end_N``: each
        station's held force at the step's end, when the hold turns it (the ``events``
        policy): the delta-v then takes the mean of the magnitudes at the two ends."""
        t1_s = (t_ns + dt_ns) / NS_PER_S
        total = np.zeros(3)
        total_end = np.zeros(3)
        ends = laser_end_N if laser_end_N is not None else laser_forces_N
        for tally, f, f1 in zip(self.stations.values(), laser_forces_N, ends):
            total = total + f
            total_end = total_end + f1
            tally.step(t_ns, t1_s, dt_ns, _mean_norm(f, f1), self.mass_kg)
        self._total.step(t_ns, t1_s, dt_ns, _mean_norm(total, total_end), self.mass_kg)
        if self.heat is not None and beams is not None:
            power_W = 0.0
            for beam in beams:
                if beam is not None:
                    power_W += beam.heating_power_W
            # The controllers advance their heat by the difference of the steps' float times:
            # the same here, so that the two temperatures are the same numbers.
            self.heat.advance(t1_s - t_ns / NS_PER_S, power_W)
        self.steps += 1

    def figures(self) -> Figures:
        """The figures so far."""
        per = {name: t.station_figures() for name, t in self.stations.items()}
        return Figures(
            deorbited=self.reached, deorbit_time_s=self.deorbit_time_s,
            engagements=sum(p["engagements"] for p in per.values()),
            passes=sum(p["passes"] for p in per.values()),
            laser_on_time_s=self._total.laser_on_ns / NS_PER_S,
            delta_v_laser_m_s=self._total.delta_v_laser_m_s, final_t_s=self.t_ns / NS_PER_S,
            final_perigee_altitude_km=self.perigee_altitude_m / 1e3, sim_steps=self.steps,
            engagement_intervals_s=[list(iv) for iv in self._total.intervals_s], stations=per,
            peak_temperature_K=(self.heat.peak_temperature_K if self.heat is not None
                                else math.nan))


class TimeMaster:
    """The propagator's lockstep: time (integer ns), state, stop rule, one step, the ledger.

    Parameters
    ----------
    propagator : laser_station.sim.roles.Propagator
    y0 : (6,) ndarray, m and m/s
    t_max_ns : int, ns
        ``stop.max_duration_s``.
    stations : sequence of str
        The station names, in the propagator's station order.
    heat : laser_station.physics.pulsed.TargetHeat or None
        The ledger's target temperature (a pulsed laser; ``assembly.target_heat``).
    """

    def __init__(self, propagator, y0: np.ndarray, t_max_ns: int, stations=("station",),
                 heat=None):
        self.propagator = propagator
        self.t_ns = 0
        self.y = np.asarray(y0, dtype=np.float64)
        self.t_max_ns = int(t_max_ns)
        self.ledger = Ledger(propagator.mass_kg,
                             propagator.perigee_target_m - propagator.model.r_earth_m,
                             stations, heat)
        self._other_prev = None  # (t_ns, summed non-laser force) of the last step (events)
        self.events = 0  # steps the events policy shortened to land on an event
        # (stations above epsilon, event values) at the current state, as the last step's end
        # found them: the next step starts from the same numbers
        self._v_end, self._seen = None, None
        self._coast = None  # the compiled steps' arrays (events policy)
        self._beams = None  # the current step's beams (pulsed lasers; events policy)
        pol = propagator.step_policy
        if COMPILED_COAST and pol.policy != "fixed" and propagator.hold_network is not None:
            n = len(pol.models)
            self._coast = {
                "hist": np.zeros(5), "hist_t": np.zeros(2, dtype=np.int64),
                "hist_rest": np.zeros((2, 3)), "out": np.zeros(5), "hold_len": 10 + 2 * n,
                "values": np.zeros(2 * n + 1), "looks_at": None, "looks_of": None}
        self._observe()

    def _observe(self, looks=None, hp_m=None) -> None:
        # The stations' geometry at this state serves the passes now and the next step's size.
        prop = self.propagator
        self._looks = looks if looks is not None else prop.step_policy.looks(self.t_s, self.y)
        self.ledger.observe(self.t_ns, hp_m if hp_m is not None else
                            prop.perigee_altitude_m(self.y),
                            prop.visible(self.t_s, self.y, self._looks))

    @property
    def t_s(self) -> float:
        return self.t_ns / NS_PER_S

    @property
    def steps(self) -> int:
        return self.ledger.steps

    @property
    def reached(self) -> bool:
        return self.ledger.reached

    @property
    def perigee_altitude_m(self) -> float:
        return self.ledger.perigee_altitude_m

    @property
    def final(self) -> bool:
        """The current step is the last one: nothing is integrated past it."""
        return self.reached or self.t_ns >= self.t_max_ns

    def figures(self) -> Figures:
        """The run's figures so far (the summary's numbers)."""
        return self.ledger.figures()

    def advance(self, forces_N: Mapping[str, np.ndarray], lasers, beams=None) -> None:
        """Integrate one step with the sum of ``forces_N`` held; ``lasers`` names each
        station's laser force in ``forces_N`` (in station order; an absent one is zero);
        ``beams`` as :meth:`Ledger.step`.

        Raises
        ------
        StepError
            A force is not finite (``culprit`` names it), or the integrator gave a non-finite
            state (``culprit`` None). The time master is left at the failed step.
        """
        total = np.zeros(3)
        for f in forces_N.values():
            total = total + f
        if not math.isfinite(sum(total.tolist())):  # NaN or inf in any force
            for name, f in forces_N.items():
                if not np.all(np.isfinite(f)):
                    raise StepError(self.t_s, f"the {name} force is not finite ({f[0]}, "
                                    f"{f[1]}, {f[2]}) N", culprit=name)
            raise StepError(self.t_s, f"the summed force overflows ({total[0]}, {total[1]}, "
                            f"{total[2]}) N")
        prop = self.propagator
        if prop.step_policy.policy == "fixed":
            dt_ns = min(prop.step_size_ns(self.t_s, self.y, self._looks),
                        self.t_max_ns - self.t_ns)
            self._check_held(forces_N, total, dt_ns)
            y = prop.step(self.y, dt_ns, total)
        else:
            laser_f = [forces_N.get(k, _ZERO3) for k in lasers]
            other = np.zeros(3)
            for name, f in forces_N.items():
                if name not in lasers:
                    other = other + f
            dt_ns, y, end, parts = self._event_step(laser_f, other, beams)
            self._v_end = None if end is None else (self._seen, end[0])
        if not math.isfinite(sum(y.tolist())):
            raise StepError(self.t_s, f"the integrator gave a non-finite state over "
                            f"{dt_ns / NS_PER_S:g} s (held force {np.linalg.norm(total):.6g} N)")
        laser_end = None
        if prop.step_policy.policy != "fixed":
            laser_end = prop.laser_at((self.t_ns + dt_ns) / NS_PER_S, y, len(lasers), parts)
        self.ledger.step(self.t_ns, dt_ns, [forces_N.get(k, _ZERO3) for k in lasers], beams,
                         laser_end)
        self.y = y
        self.t_ns += dt_ns
        if prop.step_policy.policy == "fixed":
            self._observe()
        else:  # the end state's geometry and perigee, as the events policy found them
            was_reached = self.ledger.reached
            self._observe(end[1], end[2])
            overshoot_m = self.ledger.target_altitude_m - self.ledger.perigee_altitude_m
            if self.ledger.reached and not was_reached and overshoot_m > PERIGEE_OVERSHOOT_m:
                # The crossing is located to a microsecond: a perigee this far past the target
                # at the end of it means forces no step can hold (the orbit changed by
                # kilometres within a microsecond), not a de-orbit the model can vouch for.
                raise StepError(self.t_s, f"the perigee fell {overshoot_m / 1e3:.3g} km past "
                                f"the target within the located step (held force "
                                f"{np.linalg.norm(total):.3g} N on {prop.mass_kg:g} kg): the "
                                "forces change the orbit faster than any step can resolve; "
                                "not a physical run")


    def _check_held(self, forces_N, total, dt_ns: int) -> None:
        """``fixed`` policy: a force held constant over a step is an approximation only while
        it changes the velocity little within the step (the drag's deceleration time, the
        laser's delta-v per step, far longer than the step): StepError past
        :data:`HELD_DV_FRACTION` of the speed, the largest force named."""
        m = self.propagator.mass_kg
        dt_s = dt_ns / NS_PER_S
        dv = _norm3(total) / m * dt_s
        speed = _norm3(self.y[3:])
        if dv <= HELD_DV_FRACTION * speed:
            return
        name = max(forces_N, key=lambda k: _norm3(forces_N[k]))
        raise StepError(self.t_s, f"the held forces change the velocity by {dv:.3g} m/s "
                        f"({100.0 * dv / speed:.3g} % of the speed) within one {dt_s:g} s step "
                        f"(the {name} force {_norm3(forces_N[name]):.3g} N on {m:g} kg): no "
                        f"constant-force step this long holds them (a shorter step, or "
                        f"integrator.policy: events, which sizes its steps by the forces)",
                        culprit=name)

    # --- the events step policy ------------------------------------------------------------------

    def _values(self, t_s: float, y: np.ndarray, seen, looks=None, hp_m=None):
        """The event functions whose sign change a step must land on: per station elevation -
        epsilon (rad), the range rate (m/s) of the stations in ``seen`` (those above epsilon
        at the step's start: culmination matters to a laser only there), for those of them
        with a pulsed laser its two limits (``roles.PulsedLimits``: the fluence above the
        ablation threshold, J/m^2, and with the step's beams the thermal margin, K), and the
        perigee altitude above the target (m, before it is reached). Returns (values, looks,
        perigee altitude m) at (t_s, y), a time within the current step."""
        prop = self.propagator
        pol = prop.step_policy
        looks = looks if looks is not None else pol.looks(t_s, y)
        hp_m = hp_m if hp_m is not None else prop.perigee_altitude_m(y)
        pulsed = pol.pulsed or [None] * len(pol.models)
        beams = self._beams or [None] * len(pol.models)
        out = []
        for j, (model, (el, _, rr, _)) in enumerate(zip(pol.models, looks)):
            out.append(el - model.min_elevation_rad)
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
        prop, pol = self.propagator, self.propagator.step_policy
        t_ns, t_s, y = self.t_ns, self.t_s, self.y
        cap = min(pol.max_ns, self.t_max_ns - t_ns)
        kd, shape, rest, d_size = prop.drag_split(y, other)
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
            size = abs(kd) * d_size + _norm3(rest)
            change = abs(kd_rate) * d_size + _norm3(rest_rate)
            if size > 0.0:
                # The held parts may change by at most a fifth over a step, and the
                # extrapolation's impulse error, |f''| (dt^2/6 + dt1 dt/4) relative to f with
                # f'' from the last three steps, stays within drag_rtol.
                limit = 0.2 * size / change if change > 0.0 else math.inf
                if older is not None:
                    t_old, kd_old, rest_old = older
                    dt2 = (t_prev - t_old) / NS_PER_S
                    acc = 2.0 / (dt1 + dt2) * (abs(kd_rate - (kd_prev - kd_old) / dt2) * d_size
                                               + _norm3(rest_rate - (rest_prev - rest_old) / dt2))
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
        hold, parts = prop.hold(t_s, y, laser_f, kd, kd_rate, shape, rest, rest_rate)
        y1 = prop.step_held(t_s, y, cap, hold)
        if not math.isfinite(sum(y1.tolist())):
            return cap, y1, None, parts  # advance() reports the failed integration
        rates = self._scale_rates(t_s, y, cap, y1, parts) if parts and pol.pulsed else None
        if rates:
            # The pulsed force follows its Cm E_int along the step (a chord from the step's
            # start to its end): held at the start's, it was a first-order error, 0.81 m/s
            # per second of step in 18.3 m/s on issue 19's 5 deg pass.
            hold, parts = prop.hold(t_s, y, laser_f, kd, kd_rate, shape, rest, rest_rate,
                                    rates)
            y1 = prop.step_held(t_s, y, cap, hold)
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
        pulsed = self.propagator.step_policy.pulsed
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
        pol = self.propagator.step_policy
        if not pol.pulsed:
            return False
        return any(p is not None and look[0] >= m.min_elevation_rad
                   for p, m, look in zip(pol.pulsed, pol.models, self._looks))

    def _timer_cap(self, cap: int, firing) -> int:
        """``cap`` (ns) shortened to the first policy timer of any station (its engagement's
        end, its gap's end); ``firing``: each station's laser force of the step is not zero."""
        t_ns = self.t_ns
        for tally, on, (eng_ns, gap_ns, per_pass) in zip(self.ledger.stations.values(), firing,
                                                          self.propagator.step_policy.timers):
            timer = tally.timer_ns(t_ns, on, eng_ns, gap_ns, per_pass)
            if timer is not None and timer > t_ns:
                cap = min(cap, timer - t_ns)
        return cap

    def _start_values(self):
        """(stations above epsilon, event values) at the step's start: the last step's end
        values when the same stations see the debris (the same state, looks and perigee)."""
        models = self.propagator.step_policy.models
        seen = [look[0] >= m.min_elevation_rad for m, look in zip(models, self._looks)]
        self._seen = seen
        if self._v_end is not None and self._v_end[0] == seen:
            return seen, self._v_end[1]
        return seen, self._values(self.t_s, self.y, seen, self._looks,
                                  self.ledger.perigee_altitude_m)[0]

    def _coast_step(self, other):
        """:meth:`_event_step` with every laser off: the step's length, its hold, its end and
        the event values there from two compiled calls (``fast.stepping``), the same
        arithmetic as the Python they stand for."""
        prop, pol = self.propagator, self.propagator.step_policy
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
        cap = fast_stepping.plan_coast(t_ns, t_s, y, other, prop.mass_kg, prop.hold_network,
                                       h, ht, hr, looks, pol.sin_eps(), cap, pol.coarse_ns,
                                       pol.min_ns, pol.max_ns, pol.drag_rtol, out, hold)
        kd, shape = float(out[0]), float(out[1])
        older = None if hist is None or hist[4] != shape else (hist[0], hist[1], hist[2])
        self._other_prev = (t_ns, kd, out[2:5].copy(), older, shape)
        seen, v0 = self._start_values()
        looks_end = np.empty_like(looks)
        values = c["values"]
        y1, hp, k = fast_stepping.end_of_coast(
            (t_ns + cap) / NS_PER_S, t_s, y, cap, hold, prop.hold_network,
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
        prop = self.propagator
        g0 = [v >= 0.0 for v in v0]
        flipped = [i for i, (a, v) in enumerate(zip(g0, end[0])) if a != (v >= 0.0)]
        if not flipped:
            return cap, y1, end, parts
        # An event inside the step: locate the first zero of the functions that changed sign
        # (Illinois regula falsi on whole nanoseconds, bracket under 1 us) and end the step on
        # the bracket's far side, where the state is past the event.
        self.events += 1

        def at(tau_ns):
            y_tau = prop.step_held(t_s, y, tau_ns, hold)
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
        prop = self.propagator
        lo = 0
        while hi - lo > 1000:
            mid = lo + (hi - lo) // 2000 * 1000 if hi - lo >= 2000 else (lo + hi) // 2
            y_mid = prop.step_held(t_s, y, mid, hold)
            vals = self._values((t_ns + mid) / NS_PER_S, y_mid, seen)
            if [v >= 0.0 for v in vals[0]] != g0:
                hi, state_hi = mid, (mid, y_mid, vals)
            else:
                lo = mid
        return state_hi


class StepBarrier:
    """Step k of the propagator node: one answer stamped t_k per force and ack topic.

    Pure bookkeeping on wall time (seconds from any monotonic clock), so the resend and timeout
    rules are tested without DDS.

    Parameters
    ----------
    force_topics, ack_topics : list of str
    resend_s : float, s
        Resend the step when it has no complete answer this long after it was (re)sent.
    timeout_s : float, s
        Give up on the step this long after it was first sent.
    data_topics : list of str
        Topics whose stamped value of step k is awaited too (a pulsed laser's beam).
    first_resend_s : float or None, s
        ``resend_s`` of the first step (None: the same). At start-up a message can be lost
        while the endpoints of other nodes still match one another; a quick resend costs
        nothing (every answer is repeated, every repeat ignored), a fixed wait before the
        first step costs every run.
    first_timeout_s : float or None, s
        ``timeout_s`` of the first step (None: the same): start-up, where a node may load or
        compile at its first message, or a loaded machine start it late.
    """

    def __init__(self, force_topics, ack_topics, resend_s: float, timeout_s: float,
                 data_topics=(), first_resend_s: float | None = None,
                 first_timeout_s: float | None = None):
        self.first_resend_s = float(resend_s if first_resend_s is None else first_resend_s)
        self.first_timeout_s = float(timeout_s if first_timeout_s is None else first_timeout_s)
        self.opened = 0  # steps opened so far
        self.force_topics = list(force_topics)
        self.ack_topics = list(ack_topics)
        self.data_topics = list(data_topics)
        self.data: dict = {}
        self.resend_s = float(resend_s)
        self.timeout_s = float(timeout_s)
        self.t_ns = -1
        self.forces: dict[str, np.ndarray] = {}
        self.acks: set[str] = set()
        self.opened_s = 0.0
        self.sent_s = 0.0
        self.resends = 0

    def open(self, t_ns: int, now_s: float) -> None:
        """Step ``t_ns`` is published: forget the last step's answers."""
        self.t_ns = int(t_ns)
        self.opened += 1
        self.forces = {}
        self.acks = set()
        self.data = {}
        self.opened_s = self.sent_s = now_s

    def offer_force(self, topic: str, t_ns: int, force_N: np.ndarray) -> bool:
        """A force answer; True if it counts (an earlier step's or a repeated one does not)."""
        if t_ns != self.t_ns or topic in self.forces or topic not in self.force_topics:
            return False
        self.forces[topic] = force_N
        return True

    def offer_ack(self, topic: str, t_ns: int) -> bool:
        """An acknowledgement; True if it counts."""
        if t_ns != self.t_ns or topic not in self.ack_topics:
            return False
        self.acks.add(topic)
        return True

    def offer_data(self, topic: str, t_ns: int, value) -> bool:
        """A data answer (``data_topics``); True if it counts."""
        if t_ns != self.t_ns or topic in self.data or topic not in self.data_topics:
            return False
        self.data[topic] = value
        return True

    @property
    def complete(self) -> bool:
        return (len(self.forces) == len(self.force_topics)
                and len(self.acks) == len(self.ack_topics)
                and len(self.data) == len(self.data_topics))

    def ordered_forces(self) -> dict[str, np.ndarray]:
        """The forces in ``force_topics`` order (the sum is taken in this order)."""
        return {t: self.forces[t] for t in self.force_topics}

    def missing(self) -> list[str]:
        """The topics that have not answered this step."""
        return ([t for t in self.force_topics if t not in self.forces]
                + [t for t in self.ack_topics if t not in self.acks]
                + [t for t in self.data_topics if t not in self.data])

    @property
    def step_timeout_s(self) -> float:
        """The current step's timeout (s): ``first_timeout_s`` for the first, else
        ``timeout_s``."""
        return self.first_timeout_s if self.opened == 1 else self.timeout_s

    def poll(self, now_s: float) -> str:
        """``"wait"``, ``"resend"`` (then call :meth:`resent`) or ``"timeout"``."""
        if self.complete:
            return "wait"
        if now_s - self.opened_s > self.step_timeout_s:
            return "timeout"
        if now_s - self.sent_s > (self.first_resend_s if self.opened == 1 else self.resend_s):
            return "resend"
        return "wait"

    def resent(self, now_s: float) -> None:
        """The step was published again."""
        self.sent_s = now_s
        self.resends += 1


class StampPairing:
    """Pairs two inputs of one step by stamp (the laser node's track and state).

    :meth:`add` returns the pair once both halves of a stamp have arrived, and drops every
    older unpaired half; a stamp already answered is reported by :meth:`answered`, so that a
    resent step gets the same answer again.

    ``reference``: the half whose stamps are the steps' (the state, which the time master
    sends); :meth:`stray` then finds a half of the other kind that can pair with no step.

    Parameters
    ----------
    reference : 0, 1 or None
        The half that defines the steps (None: no check).
    keep : int
        How many of the latest step stamps are remembered (a late answer to a resent step
        comes within one or two steps).
    """

    def __init__(self, reference: int | None = None, keep: int = 64):
        self._halves: tuple[dict, dict] = ({}, {})
        self.last_t_ns: int | None = None
        self.reference = reference
        self._steps: deque[int] = deque(maxlen=keep)  # the reference's stamps, as they came

    def answered(self, t_ns: int) -> bool:
        """``t_ns`` is the last stamp paired (a resend: answer it again)."""
        return self.last_t_ns == t_ns

    def add(self, which: int, t_ns: int, value):
        """Half ``which`` (0 or 1) of stamp ``t_ns``; the pair (value0, value1) or None."""
        if which == self.reference and t_ns not in self._steps:
            self._steps.append(t_ns)
        if self.answered(t_ns):
            return None
        mine, other = self._halves[which], self._halves[1 - which]
        mine[t_ns] = value
        if t_ns not in other:
            return None
        pair = [None, None]
        pair[which], pair[1 - which] = mine.pop(t_ns), other.pop(t_ns)
        for half in self._halves:
            for old in [k for k in half if k < t_ns]:
                del half[old]
        self.last_t_ns = t_ns
        return tuple(pair)

    def stray(self) -> tuple[int, int] | None:
        """(its stamp, the latest step's stamp) of a held half that no step can pair, or None.

        The lockstep has one step in flight, and the time master moves on only once this
        node has answered: so this node sees every step's state, and while the latest step is
        unanswered no later step exists. A half stamped with no step seen and earlier than the
        latest step, or later than it while it is unanswered, is stamped wrong (off by as
        little as 1 ns); one later than an answered step may be the next step's, arrived
        before its state, and waits for it. Older than the ``keep`` steps remembered: not
        judged.
        """
        held = self._halves[1 - self.reference] if self.reference is not None else None
        if not held or not self._steps:
            return None
        latest, first = max(self._steps), min(self._steps)
        full = len(self._steps) == self._steps.maxlen
        for t_ns in held:
            if t_ns in self._steps or (full and t_ns < first):
                continue
            if t_ns < latest or not self.answered(latest):
                return t_ns, latest
        return None
