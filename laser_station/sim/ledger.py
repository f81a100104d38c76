"""The run's figures, step by step: the :class:`Ledger` and the stop rule.

The one producer of :class:`~laser_station.sim.result.Figures`: the time master keeps one in
process and in the propagator node alike, and the bag reader (``ros/bag.py``) replays a
recording through it. Beside it the two rules its figures are counted by: the stop rule
(:func:`perigee_altitude_m`, :func:`perigee_reached`), which the laser node reads too for
"never after the perigee target", and the visibility rule (:func:`in_view`), which the tracker
reports and the ledger's passes count.
"""

from __future__ import annotations

import math

import numpy as np

from laser_station.physics import fast
from laser_station.physics.constants import NS_PER_S
from laser_station.sim.result import Figures


def perigee_altitude_m(y: np.ndarray, model: fast.ForceModel) -> float:
    """Osculating perigee altitude r_p - a_WGS84 (m) of the state ``y`` (6,) under the model's
    mu and Earth (``fast.perigee_radius_m``), the stop rule's altitude."""
    return fast.perigee_radius_m(y, model.mu_m3_s2) - model.r_earth_m


def perigee_reached(perigee_altitude_m: float, target_altitude_m: float) -> bool:
    """The stop rule: the perigee altitude is at or below the target's (m)."""
    return perigee_altitude_m <= target_altitude_m


def in_view(elevation_rad: float, min_elevation_rad: float) -> bool:
    """The visibility rule: the debris is in a station's view at or above its epsilon.

    ``elevation_rad`` is the geometric elevation above the station's geodetic horizon at the
    lockstep's state (``fast.look`` / ``fast.line_of_sight``, the compiled
    ``frames.look_angles``). The tracker reports it (its track's ``visible`` and non-NaN line
    of sight, which the laser controllers read), the ledger counts passes by it
    (``roles.OrbitStepper.visible``) and the ``events`` policy's epsilon event is its sign
    (``elevation - epsilon >= 0``, the same test). docs/design.md, "Visibility".
    """
    return elevation_rad >= min_elevation_rad


def _mean_norm(a, b) -> float:
    """(|a| + |b|) / 2 of two 3-vectors, exactly |a| when they are the same object."""
    na = math.sqrt(float(a @ a))
    return na if a is b else 0.5 * (na + math.sqrt(float(b @ b)))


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
        if not self.reached and perigee_reached(perigee_altitude_m, self.target_altitude_m):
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
