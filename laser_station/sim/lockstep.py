"""The lockstep's time master: the propagator's state and time, the stop rule, one step.

The in-process engine and the propagator node use this same object, so that ``simulate`` and
``run`` agree and the logic is tested without DDS: :class:`TimeMaster` holds the state and
time, the stop rule, one step with the summed force held, and a check of every force and of
the new state (:class:`StepError`). Its neighbours: the figures in ``sim.ledger``, the step
lengths in ``sim.stepping``, the propagator node's barrier in ``sim.barrier``, the laser
node's stamp pairing in ``sim.pairing``.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from laser_station.physics.constants import NS_PER_S
from laser_station.sim.ledger import Ledger
from laser_station.sim.result import Figures
from laser_station.sim.stepping import EventStepper, norm3

_ZERO3 = np.zeros(3)


#: How far past the perigee target the located de-orbit step may end (m): the crossing is
#: located to a microsecond, where any physical force moves the perigee by millimetres.
PERIGEE_OVERSHOOT_m = 1000.0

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


class TimeMaster:
    """The propagator's lockstep: time (integer ns), state, stop rule, one step, the ledger.

    Parameters
    ----------
    stepper : laser_station.sim.roles.OrbitStepper
    y0 : (6,) ndarray, m and m/s
    t_max_ns : int, ns
        ``stop.max_duration_s``.
    stations : sequence of str
        The station names, in the stepper's station order.
    heat : laser_station.physics.pulsed.TargetHeat or None
        The ledger's target temperature (a pulsed laser; ``assembly.target_heat``).
    """

    def __init__(self, stepper, y0: np.ndarray, t_max_ns: int, stations=("station",),
                 heat=None):
        self.stepper = stepper
        self.t_ns = 0
        self.y = np.asarray(y0, dtype=np.float64)
        self.t_max_ns = int(t_max_ns)
        self.ledger = Ledger(stepper.mass_kg, stepper.perigee_target_m - stepper.model.r_earth_m,
                             stations, heat)
        # The events policy's steps (None: the fixed policy's, sized by the step policy).
        self._events = (None if stepper.step_policy.policy == "fixed"
                        else EventStepper(stepper, self.ledger, self.t_max_ns))
        self._last = None  # (t_ns, y, summed force) at the last step's start
        self._observe()

    @property
    def events(self) -> int:
        """Steps the events policy shortened to land on an event."""
        return 0 if self._events is None else self._events.events

    def _observe(self, looks=None, hp_m=None) -> None:
        # The stations' geometry at this state serves the passes now and the next step's size.
        orbit = self.stepper
        self._looks = looks if looks is not None else orbit.step_policy.looks(self.t_s, self.y)
        self.ledger.observe(self.t_ns, hp_m if hp_m is not None else
                            orbit.perigee_altitude_m(self.y),
                            orbit.visible(self.t_s, self.y, self._looks))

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
        orbit = self.stepper
        self._last = (self.t_ns, self.y, total)  # the step's start, for state_in_step
        if orbit.step_policy.policy == "fixed":
            dt_ns = min(orbit.step_size_ns(self.t_s, self.y, self._looks),
                        self.t_max_ns - self.t_ns)
            self._check_held(forces_N, total, dt_ns)
            y = orbit.step(self.y, dt_ns, total)
        else:
            laser_f = [forces_N.get(k, _ZERO3) for k in lasers]
            other = np.zeros(3)
            for name, f in forces_N.items():
                if name not in lasers:
                    other = other + f
            dt_ns, y, end, parts = self._events.step(self.t_ns, self.y, self._looks, laser_f,
                                                     other, beams)
        if not math.isfinite(sum(y.tolist())):
            raise StepError(self.t_s, f"the integrator gave a non-finite state over "
                            f"{dt_ns / NS_PER_S:g} s (held force {np.linalg.norm(total):.6g} N)")
        laser_end = None
        if orbit.step_policy.policy != "fixed":
            laser_end = orbit.laser_at((self.t_ns + dt_ns) / NS_PER_S, y, len(lasers), parts)
        self.ledger.step(self.t_ns, dt_ns, [forces_N.get(k, _ZERO3) for k in lasers], beams,
                         laser_end)
        self.y = y
        self.t_ns += dt_ns
        if orbit.step_policy.policy == "fixed":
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
                                f"{np.linalg.norm(total):.3g} N on {orbit.mass_kg:g} kg): the "
                                "forces change the orbit faster than any step can resolve; "
                                "not a physical run")

    def state_in_step(self, t_ns: int) -> np.ndarray:
        """The state at ``t_ns`` inside the last step taken (its dense output, docs/design.md):
        the same held integration as the step's own (``OrbitStepper.step``, or with the
        ``events`` policy ``step_held`` with the step's hold), from the same start state, over
        ``t_ns`` minus the start; the step's own result is not touched. At the step's end
        it is the step's end state."""
        t0_ns, y0, total = self._last
        orbit = self.stepper
        if self._events is None:
            return orbit.step(y0, t_ns - t0_ns, total)
        return orbit.step_held(t0_ns / NS_PER_S, y0, t_ns - t0_ns, self._events.hold)

    def held_step(self) -> tuple:
        """The last step's held integration, for its dense output (``sim.dense``,
        ``fast.sampling.sample_step``): (los, t0_s, t0_ns, y0, held, P). ``los`` is True for
        the ``events`` policy (``OrbitStepper.step_held``: ``held`` the step's hold, ``P``
        the hold network), False for the ``fixed`` one (``OrbitStepper.step``: ``held`` the
        summed force over the mass, m/s^2, ``P`` the packed model); (t0_s, t0_ns, y0) the
        step's start, as :meth:`state_in_step` integrates from it."""
        t0_ns, y0, total = self._last
        orbit = self.stepper
        if self._events is None:
            return False, t0_ns / NS_PER_S, t0_ns, y0, total / orbit.mass_kg, orbit.model.packed
        return True, t0_ns / NS_PER_S, t0_ns, y0, self._events.hold, orbit.hold_network

    def _check_held(self, forces_N, total, dt_ns: int) -> None:
        """``fixed`` policy: a force held constant over a step is an approximation only while
        it changes the velocity little within the step (the drag's deceleration time, the
        laser's delta-v per step, far longer than the step): StepError past
        :data:`HELD_DV_FRACTION` of the speed, the largest force named."""
        m = self.stepper.mass_kg
        dt_s = dt_ns / NS_PER_S
        dv = norm3(total) / m * dt_s
        speed = norm3(self.y[3:])
        if dv <= HELD_DV_FRACTION * speed:
            return
        name = max(forces_N, key=lambda k: norm3(forces_N[k]))
        raise StepError(self.t_s, f"the held forces change the velocity by {dv:.3g} m/s "
                        f"({100.0 * dv / speed:.3g} % of the speed) within one {dt_s:g} s step "
                        f"(the {name} force {norm3(forces_N[name]):.3g} N on {m:g} kg): no "
                        f"constant-force step this long holds them (a shorter step, or "
                        f"integrator.policy: events, which sizes its steps by the forces)",
                        culprit=name)
