"""The register of twins: which compiled function states which numpy formula, and how closely.

Every formula of this package is written twice: readably in the numpy modules (``gravity``,
``atmosphere``, ``drag``, ``laser``, ``frames``, ``orbits``) and in scalar compiled form here.
:data:`TWINS` lists each pair, one compared output a line: the compiled function, the numpy
function it repeats, the inputs the cross-check draws (``case``, by name), and the tolerance
with its reason. ``test/physics/test_fast_crosscheck.py`` iterates it; a twin of the ``coast
runs`` case is iterated by ``test/unit/test_coast_kernels.py`` (whole runs, the compiled steps
against the Python ones).

A public function of a ``fast`` module that has no numpy statement of its own is in
:data:`NO_TWIN` with the reason and the test that checks it. A test
(``test_fast_crosscheck.test_every_public_kernel_is_registered``) fails on a public function
of ``physics/fast/`` that is in neither, so that a new kernel cannot land untested: add its
twin here (and the case's comparison in the cross-check test), or say why it has none.

Measures (:meth:`Twin.error`): ``relative`` is |got - want| / max(|want|, floor), ``norm`` the
Euclidean length of got - want, ``max`` the largest component of |got - want| (for scalars
the last two are |got - want|). A twin holds when the error is below the tolerance.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Twin(NamedTuple):
    """One compared output of a compiled function and its numpy twin.

    Attributes
    ----------
    name : str
        The register's key (a test id).
    kernel : str
        ``module.function`` of ``laser_station.physics.fast``.
    output : str
        What of its result is compared.
    numpy : str
        The numpy statement (``module.function`` of ``laser_station.physics``, or the Python
        that the kernel replaces).
    case : str
        The inputs the cross-check draws, by name.
    tolerance : float
        In ``unit``; the error (:meth:`error`) must be below it.
    measure : str
        ``relative``, ``norm`` or ``max`` (module docstring).
    unit : str
        Of the tolerance (``1`` for a relative one).
    why : str
        The tolerance's reason.
    floor : float
        ``relative`` only: the smallest |want| divided by, in the output's unit.
    """

    name: str
    kernel: str
    output: str
    numpy: str
    case: str
    tolerance: float
    measure: str
    unit: str
    why: str
    floor: float = 0.0

    def error(self, got, want) -> float:
        """The error of ``got`` against ``want`` in this twin's measure (and unit)."""
        d = np.asarray(got, dtype=np.float64) - np.asarray(want, dtype=np.float64)
        if self.measure == "max":
            return float(np.max(np.abs(d)))
        size = float(np.linalg.norm(d))
        if self.measure == "norm":
            return size
        return size / max(float(np.linalg.norm(want)), self.floor)

    def holds(self, got, want) -> bool:
        """The error is below the tolerance (an exact twin, tolerance 0: equal bits)."""
        if self.tolerance == 0.0:
            return np.array_equal(got, want, equal_nan=True)
        return self.error(got, want) < self.tolerance


_SAME_ORDER = ("the same closed form in another order of operations: only rounding differs "
               "(a few 1e-16 relative); ")
_LOOK = ("the kernel's elevation is asin(u . k) of the eci up vector, look_angles' "
         "atan2(up, horizontal) of the enu components: one angle by two formulas, equal to "
         "rounding away from the zenith; ")

TWINS = (
    Twin("gravity", "forces.accel_components", "gravity (J2 on)",
         "gravity.accel_gravity_m_s2", "leo state", 1e-12, "relative", "1",
         _SAME_ORDER + "J2 is 1e-3 of the total, so a wrong J2 factor shows 1e9 times above "
         "the tolerance (measured on 3000 random LEO states: 5e-16)"),
    Twin("drag", "forces.accel_components", "drag",
         "drag.drag_acceleration_m_s2 at atmosphere.PiecewiseExponentialAtmosphere."
         "density_kg_m3 of atmosphere.height_above_ellipsoid_m (or _sphere_m)", "leo state",
         1e-12, "relative", "1",
         _SAME_ORDER + "the density's exponential turns a height's rounding (1e-9 m at "
         "7000 km) into 1e-13 of a 6 km scale height (measured: equal, 0)"),
    Twin("drag accel", "forces.drag_accel_m_s2", "drag",
         "drag.drag_acceleration_m_s2 (as 'drag')", "leo state", 1e-12, "relative", "1",
         "as 'drag': the same kernel without the other forces"),
    Twin("laser", "forces.accel_components", "laser (firing)",
         "laser.laser_force_N / mass along frames.EarthRotation.station_state_eci's line of "
         "sight", "leo state", 1e-12, "relative", "1",
         _SAME_ORDER + "the unit line of sight carries the station's rounding times "
         "|r| / |r - r_station| (under 10 for LEO; measured: 4e-16)"),
    Twin("laser gain", "forces.accel_components", "laser, a random non-symmetric gain",
         "gain @ k, k from frames.EarthRotation.station_state_eci", "gain", 1e-13, "max",
         "m/s^2",
         "gain entries up to 1 m/s^2 times a unit vector: rounding is 1e-16 m/s^2; gain.T @ k "
         "(the transposed layout) differs by the order of the entries"),
    Twin("event elevation", "events.event_values", "g[0], elevation - epsilon",
         "frames.look_angles(...).elevation_rad - epsilon", "leo state", 1e-9, "norm", "rad",
         _LOOK + "asin's slope 1 / cos(el) takes the rounding of sin to sqrt(1e-16) = 1e-8 "
         "rad at the zenith itself; 1e-9 rad is 1 mm at 1000 km (measured: 1e-14 rad)"),
    Twin("event range rate", "events.event_values", "g[1], range rate",
         "frames.look_angles(...).range_rate_m_s", "leo state", 1e-9, "relative", "1",
         _SAME_ORDER + "a range rate through zero is held absolutely (floor 1 m/s)", floor=1.0),
    Twin("event perigee", "events.event_values", "g[3], perigee radius - target",
         "orbits.perigee_apogee_radius_m - target", "leo state", 1e-6, "norm", "m",
         _SAME_ORDER + "the eccentricity vector's form (Vallado 2013 Alg. 9) keeps the radius "
         "to 1e-9 of 7000 km; 1 um (measured: 9e-10 m)"),
    Twin("perigee radius", "geometry.perigee_radius_m", "r_p",
         "orbits.perigee_apogee_radius_m", "leo state", 1e-6, "norm", "m",
         "as 'event perigee'"),
    Twin("density", "forces.density_kg_m3", "table density at band edges and inside",
         "atmosphere.PiecewiseExponentialAtmosphere.density_kg_m3", "band edges", 1e-13,
         "relative", "1",
         _SAME_ORDER + "a wrong band (largest base <= h) is off by a factor exp(dh/H), far "
         "above"),
    Twin("held step position", "held.propagate_held", "r after one step, J2 off, no hold",
         "orbits.kepler_propagate", "held step", 1e-3, "norm", "m",
         "DOP853 at rtol 1e-12 / atol 1e-6 m against universal-variable Kepler: 1 mm is "
         "1.5e-10 of the radius, a 0.1-30 s step's error far below it"),
    Twin("held step velocity", "held.propagate_held", "v after one step, J2 off, no hold",
         "orbits.kepler_propagate", "held step", 1e-6, "norm", "m/s",
         "as 'held step position': 1e-6 m/s is 1.3e-10 of the orbital speed"),
    Twin("held orbit", "held.propagate_held", "r after an orbit of 30 s and 7.3 s steps",
         "orbits.kepler_propagate over the period", "orbit of steps", 1.0, "norm", "m",
         "some 200-800 steps' errors add up (each far below 1 mm); a whole orbit comes back "
         "to the start within the same metre"),
    Twin("look elevation", "geometry.look", "elevation", "frames.look_angles", "random look",
         1e-12, "norm", "rad", _LOOK + "states at random, seldom near the zenith"),
    Twin("look range", "geometry.look", "range", "frames.look_angles", "random look", 1e-6,
         "norm", "m", _SAME_ORDER + "1e-16 of 1e7 m is 1e-9 m"),
    Twin("look range rate", "geometry.look", "range rate", "frames.look_angles",
         "random look", 1e-9, "norm", "m/s", _SAME_ORDER + "speeds of 1e4 m/s"),
    Twin("look |v_rel|", "geometry.look", "|v_rel|", "frames.look_angles (|v_rel_eci_m_s|)",
         "random look", 1e-9, "norm", "m/s", _SAME_ORDER + "speeds of 1e4 m/s"),
    Twin("line of sight los", "geometry.line_of_sight", "[0:3] los (m, eci)",
         "frames.look_angles (los_eci_m)", "random look", 1e-6, "max", "m",
         _SAME_ORDER + "1e-16 of 1e7 m is 1e-9 m"),
    Twin("line of sight v_rel", "geometry.line_of_sight", "[3:6] v_rel (m/s, eci)",
         "frames.look_angles (v_rel_eci_m_s)", "random look", 1e-9, "max", "m/s",
         _SAME_ORDER + "speeds of 1e4 m/s"),
    Twin("line of sight elevation", "geometry.line_of_sight", "[6] elevation",
         "frames.look_angles", "random look", 1e-12, "norm", "rad", "as 'look elevation'"),
    Twin("line of sight range rate", "geometry.line_of_sight", "[8] range rate",
         "frames.look_angles", "random look", 1e-9, "norm", "m/s", "as 'look range rate'"),
    Twin("sampled positions", "sampling.sample_step",
         "r at a step's grid times (either held equation)",
         "held.propagate_held_los / propagate_held from the step's start to each time "
         "(TimeMaster.state_in_step, the Python path it replaced)", "sampled step", 1e-4,
         "max", "m",
         "integrated on from one grid time to the next instead of afresh from the start: the "
         "pieces' DOP853 errors (rtol 1e-12, atol 1e-6 m) differ, micrometres over a 600 s "
         "step (measured on 300 random steps: 2.8e-6 m); where a step crosses a density band "
         "edge both lose their order there and differ by millimetres (fast/sampling.py)"),
    Twin("sampled velocities", "sampling.sample_step", "v at a step's grid times",
         "as 'sampled positions'", "sampled step", 1e-7, "max", "m/s",
         "as 'sampled positions' (measured: 4.7e-9 m/s)"),
    Twin("sampled elevations", "sampling.sample_step", "each station's elevation at the rows",
         "geometry.look at the row's own state and t_ns / NS_PER_S", "sampled step", 0.0,
         "max", "rad", "the same kernel (look_kernel, then asin) at the same time "
         "(seconds_of_ns equals Python's int / int): bit for bit"),
    Twin("seconds of ns", "sampling.seconds_of_ns", "t_ns / 1e9",
         "Python's int / int (correctly rounded)", "sampled step", 0.0, "max", "s",
         "one rounding below 2^53 ns; above, q + r / 1e9 lands on the same double (the "
         "kernel's docstring has the bound): bit for bit, 0 to 2^63 ns"),
    Twin("coast plan", "stepping.plan_coast", "a laser-off step's length and hold",
         "sim.stepping.EventStepper's Python step (OrbitStepper.drag_split, _event_step, "
         "StepPolicy.reach_ns, OrbitStepper.hold)", "coast runs", 0.0, "max", "-",
         "the same operations in the same order: a run's every figure and series equal, bit "
         "for bit"),
    Twin("coast end", "stepping.end_of_coast", "the state, looks, perigee and event values "
         "at a laser-off step's end",
         "sim.stepping.EventStepper's Python step (step_held, StepPolicy.looks, "
         "perigee_altitude_m, TimeMaster._values)", "coast runs", 0.0, "max", "-",
         "as 'coast plan'"),
    Twin("attitude split q", "attitude.propagate_split", "the quaternion after 40 steps",
         "attitude.split_steps (constant torque)", "attitude steps", 1e-14, "max", "1",
         "the same operations in the same order (numba's math and Python's): only rounding of "
         "some 3000 operations differs; a swapped stage or sign is off by the step's own "
         "rotation, 1e-2 (measured: 0)"),
    Twin("attitude split L", "attitude.propagate_split", "the principal-frame L after 40 "
         "steps", "attitude.split_steps (constant torque)", "attitude steps", 1e-13,
         "relative", "1", "as 'attitude split q' (a body at rest held absolutely: floor 1e-9 "
         "kg m^2/s)", floor=1e-9),
)

_CROSS = "test/physics/test_fast_crosscheck.py"

#: Public functions of ``physics/fast/`` without a numpy twin of their own: name -> (why,
#: the test that checks it).
NO_TWIN = {
    # Compiled building blocks: compiled into the twins above, checked through them.
    "dop853.dop853_step": ("the DOP853 step, inside every integrator", _CROSS),
    "dop853.step_factor": ("the step-size control, inside every integrator", _CROSS),
    "dop853.initial_step": ("the first step of integrate_segment",
                            "test/physics/test_reference_mode.py"),
    "dop853.dense_eval": ("integrate_segment's dense output (event location)",
                          "test/physics/test_reference_mode.py"),
    "dop853.make_dense": ("integrate_segment's dense output (event location)",
                          "test/physics/test_reference_mode.py"),
    "forces.height_m": ("inside the drag and density twins", _CROSS),
    "forces.band": ("inside the density twin, at every band edge", _CROSS),
    "forces.drag": ("inside the drag twins", _CROSS),
    "forces.model_length": ("a network's offsets (an integer), inside the coast twins",
                            "test/unit/test_coast_kernels.py"),
    "forces.station_eci": ("inside the laser and look twins", _CROSS),
    "forces.rhs": ("the integrators' right-hand side, inside the held and coast twins", _CROSS),
    "geometry.look_kernel": ("inside look and the event twins", _CROSS),
    "geometry.perigee_radius_kernel": ("inside the perigee twins", _CROSS),
    "held.held_kernel": ("inside the held and coast twins", _CROSS),
    # Compiled functions checked against other integrations, not a numpy formula.
    "forces.accel_total_m_s2": ("the sum of accel_components' three, held to it", _CROSS),
    "held.propagate_held_los": (
        "the lockstep's hold: against scipy's DOP853 of accel_components and line_of_sight, "
        "and the reference integrator firing", "test/unit/test_pulsed_events.py"),
    "events.integrate_segment": (
        "the reference integrator: against scipy's DOP853 of the numpy forces and a "
        "brute-force bisection of the events", "test/physics/test_reference_mode.py"),
    "stepping.reach_ns": ("a bound with no formula elsewhere (StepPolicy.reach_ns calls it): "
                          "the steps it bounds land on the epsilon crossings the reference "
                          "locates", "test/reference/test_accuracy_suite.py"),
    # Python helpers that are no kernel.
    "events.event_bit": ("an enum's bit (Python)", "test/physics/test_reference_mode.py"),
    "model.state_size": ("the reference state's length (Python), inside integrate_segment",
                         "test/physics/test_reference_mode.py"),
    "model.packed_of": ("the packed array of a model (Python)", _CROSS),
    "model.network_of": ("the packed array of a network (Python)",
                         "test/unit/test_pulsed_events.py"),
    "warm_up": ("compiles every kernel once", "test/physics/test_warm_up.py"),
}
