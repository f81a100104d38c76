"""Compiled kernels: the force model, the per-step propagator and the reference integrator.

The numpy modules (``gravity``, ``atmosphere``, ``drag``, ``laser``, ``frames``) are the readable
statement of the physics; this package repeats the same formulas in scalar form compiled with
numba (``@njit(cache=True)``), so that no Python runs per integrator step. A test
(``test/physics/test_fast_crosscheck.py``) checks the two against each other on random states,
pair by pair as the register ``twins`` lists them (a new public kernel goes there).

Modules, each with the physics and sources of what it holds:

- ``model``: :class:`ForceModel` (a :class:`StationGeometry` with the common model), the
  packed parameter layout the kernels read, status codes;
  :class:`StationNetwork` (several stations' models for the reference integrator) and
  :func:`state_size` (its state's length);
- ``forces``: gravity (+ J2), density table, co-rotating drag, station position, laser recoil,
  the integrators' right-hand side (the force model's equations are in its docstring);
- ``dop853``: DOP853 coefficients, step, step-size control and dense output;
- ``held``: :func:`propagate_held`, the stepping engine's per-step propagator;
- ``geometry``: :func:`look`, :func:`line_of_sight`, :func:`perigee_radius_m`;
- ``events``: the event functions and their location, :func:`integrate_segment` (the reference
<<<<<<< HEAD
  integrator), :class:`SegmentResult`, :class:`Event`;
- ``stepping`` and ``sampling`` (imported as modules, not in ``__all__``): the events policy's
  laser-off steps, and a step's dense output (``sampling.sample_step``, ``sim.dense``).
=======
  integrator), :class:`SegmentResult`, :class:`Event`.
- ``attitude``: :func:`~laser_station.physics.fast.attitude.propagate_split`, the compiled
  rigid-body splitting of ``physics.attitude`` (not yet used by the engine);
>>>>>>> hF
- ``twins``: the register of numpy/numba twins (``TWINS``) and of the public functions with
  none (``NO_TWIN``), with tolerances and reasons.

Import from the package (``from laser_station.physics import fast``): ``__all__`` below is its
API. :func:`warm_up` calls every public wrapper once, which compiles (or loads) every kernel; it
lives here rather than in a module of its own because it is a second list of that API, and next
to the exports a new kernel is not left out of it.
"""

from __future__ import annotations

import numpy as np

from laser_station.physics.constants import (
    F_EARTH_WGS84,
    J2_EARTH,
    MU_EARTH_m3_s2,
    OMEGA_EARTH_GMST_rad_s,
    OMEGA_EARTH_WGS84_rad_s,
    R_EARTH_WGS84_m,
)
from laser_station.physics.fast.events import (
    ALL_EVENTS,
    Event,
    SegmentResult,
    event_bit,
    event_values,
    integrate_segment,
)
from laser_station.physics.fast.forces import (
    accel_components,
    accel_total_m_s2,
    density_kg_m3,
    drag_accel_m_s2,
)
from laser_station.physics.fast.geometry import line_of_sight, look, perigee_radius_m
from laser_station.physics.fast.held import (
    HELD_RTOL,
    HELD_ATOL_m,
    propagate_held,
    propagate_held_los,
)
from laser_station.physics.fast.model import (
    STATUS_MAX_STEPS,
    STATUS_MESSAGES,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
    ForceModel,
    StationGeometry,
    StationNetwork,
    state_size,
)

__all__ = [
    "ALL_EVENTS",
    "Event",
    "ForceModel",
    "HELD_ATOL_m",
    "HELD_RTOL",
    "STATUS_MAX_STEPS",
    "STATUS_MESSAGES",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_STEP_UNDERFLOW",
    "SegmentResult",
    "StationGeometry",
    "StationNetwork",
    "accel_components",
    "accel_total_m_s2",
    "density_kg_m3",
    "drag_accel_m_s2",
    "event_bit",
    "event_values",
    "integrate_segment",
    "line_of_sight",
    "look",
    "perigee_radius_m",
    "propagate_held",
    "propagate_held_los",
    "state_size",
    "warm_up",
]


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel once; return the seconds it took.

    The first call after an edit of a module of this package compiles for about 10-20 s;
    afterwards numba's on-disk cache makes it a fraction of a second. ``scripts/_venv.sh`` and
    every node call it before they start, so that no node stalls the lockstep while it compiles.
    """
    import time
    t0 = time.perf_counter()
    # numba compiles for the argument types, not their values: the values are the physical
    # constants (physics/constants.py) only so that this model is a real one; the rest are round
    # numbers of the right size.
    model = ForceModel(
        mu_m3_s2=MU_EARTH_m3_s2, j2=J2_EARTH, r_earth_m=R_EARTH_WGS84_m,
        flattening=F_EARTH_WGS84, height_on_ellipsoid=True,
        omega_atmosphere_rad_s=OMEGA_EARTH_WGS84_rad_s,
        atm_base_altitude_m=[0.0, 1.0e5], atm_base_density_kg_m3=[1.2, 5.0e-7],
        atm_scale_height_m=[7.0e3, 6.0e3], atm_scale=1.0, ballistic_m2_kg=0.1,
        laser_gain_m_s2=np.eye(3) * 0.5, station_ecef_m=[3.2e6, 1.8e6, 5.5e6],
        station_up_ecef=[0.43, 0.25, 0.87], theta0_rad=1.0,
        omega_earth_rad_s=OMEGA_EARTH_GMST_rad_s,
        min_elevation_rad=0.5, perigee_target_m=6.5e6)
    y = np.array([6.6e6, 0.0, 0.0, 0.0, 3.3e3, 6.9e3])
    propagate_held(y, 1.0, np.zeros(3), model)
    drag_accel_m_s2(y[:3], y[3:], model)
    density_kg_m3(y[:3], model)
    perigee_radius_m(y, model.mu_m3_s2)
    look(0.0, y, model)
    accel_components(0.0, y, model, True)
    event_values(0.0, y, model)
    integrate_segment(0.0, y, 10.0, model, firing=True)
    line_of_sight(0.0, y, model)
    hold = np.zeros(12)
    propagate_held_los(0.0, y, 1.0, hold, model)
    # The dense output's kernel (a module of its own, as ``stepping``): runs without a time
    # series, such as engine.warm_up's, do not reach it.
    from laser_station.physics.fast.sampling import sample_step
    buf = (np.empty(4, dtype=np.int64), np.empty((4, 6)), np.empty((4, 1)))
    for los, held in ((True, hold), (False, np.zeros(3))):
        sample_step(los, 0.0, 0, 10**9, y, held, model.packed, model.packed, 250_000_000,
                    100_000_000, True, 4, 0, y.copy(), 0, *buf)
    return time.perf_counter() - t0
