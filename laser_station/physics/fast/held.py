"""The per-step propagator of the stepping engine: gravity (+ J2) with a held acceleration.

``propagate_held`` integrates one lockstep step: point-mass gravity and J2 (``forces._gravity``)
plus the drag and laser acceleration held constant over the step, with adaptive DOP853
(``dop853.py``) at the fixed tolerances below. The propagator role calls it once a step.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from laser_station.physics.fast.dop853 import ATOL_TIME_s, dop853_step, step_factor
from laser_station.physics.fast.forces import MODE_HELD, MODE_HELD_LOS, rhs
from laser_station.physics.fast.model import ForceModel, network_of

# Fixed tolerances of the per-step propagator: a 0.1-30 s step of a LEO orbit is exact to well
# below a millimetre with them (test_fast_crosscheck checks it against Kepler).
HELD_RTOL = 1.0e-12
HELD_ATOL_m = 1.0e-6


@njit(cache=True)
def _propagate_held_kernel(y0, dt, a_held, P):
    return held_kernel(MODE_HELD, 0.0, y0, dt, a_held, P)


@njit(cache=True)
def held_kernel(mode, t0, y0, dt, a_held, P):
    y = np.empty(6)
    if dt == 0.0:
        y[:] = y0
        return y
    K = np.empty((13, 6))
    y_new = np.empty(6)
    ytmp = np.empty(6)
    y[:] = y0
    direction = 1.0 if dt > 0.0 else -1.0
    atol_v = HELD_ATOL_m / ATOL_TIME_s
    rhs(mode, t0, y, P, 0, a_held, K[0])
    t = 0.0
    h = dt
    rejected = False
    for _ in range(100000):
        last = (t + 1.01 * h - dt) * direction >= 0.0
        if last:
            h = dt - t
        err = dop853_step(mode, t0 + t, y, h, P, 0, a_held, 6, 6, K, y_new, ytmp,
                           HELD_RTOL, HELD_ATOL_m, atol_v)
        if not math.isfinite(err):
            y[:] = np.nan
            return y
        fac = step_factor(err, rejected)
        if err <= 1.0:
            if last:
                return y_new
            t += h
            y[:] = y_new
            rhs(mode, t0 + t, y, P, 0, a_held, K[0])
            h *= fac
            rejected = False
        else:
            h *= fac
            rejected = True
            if abs(h) < 1e-12 * abs(dt):
                y[:] = np.nan
                return y
    y[:] = np.nan
    return y


# --- Python-facing API --------------------------------------------------------------------------

def propagate_held(y0: np.ndarray, dt_s: float, a_held_m_s2: np.ndarray,
                   model: ForceModel | np.ndarray) -> np.ndarray:
    """State after ``dt_s`` under gravity (+ J2) and a constant held acceleration.

    Parameters
    ----------
    y0 : (6,) float64 ndarray, m and m/s
        eci state at the start of the step.
    dt_s : float, s
        Step length (may be negative or zero).
    a_held_m_s2 : (3,) float64 ndarray, m/s^2
        Acceleration held constant over the step (drag + laser of the lockstep).
    model : ForceModel or its ``packed`` array
        Only mu, J2 and the Earth radius are used.

    Returns
    -------
    (6,) ndarray
        The state at ``dt_s``; NaN if the integration failed (a non-finite force).

    Notes
    -----
    Adaptive DOP853 with fixed tolerances (rtol 1e-12, atol 1e-6 m, 1e-9 m/s): a 30 s LEO step
    is usually one DOP853 step (12 force evaluations), a few microseconds. Deterministic: the same
    inputs give bit-identical outputs. Pass float64 arrays to avoid conversions.
    """
    return _propagate_held_kernel(y0, dt_s, a_held_m_s2,
                                  model.packed if isinstance(model, ForceModel) else model)


def propagate_held_los(t0_s: float, y0: np.ndarray, dt_s: float, hold: np.ndarray,
                       network) -> np.ndarray:
    """State after ``dt_s`` under gravity (+ J2), a held acceleration with a held rate, and
    each station's laser along its current line of sight with a scale of held rate (the
    lockstep's hold).

    Parameters
    ----------
    t0_s : float, s
        Time of ``y0`` (the stations' geometry depends on it).
    y0 : (6,) float64 ndarray, m and m/s
    dt_s : float, s
    hold : (10 + 2 n,) float64 ndarray
        ``[a (3) m/s^2, da/dt (3) m/s^3, t0_s, f, df/dt, shape, s_0 .. s_{n-1}, ds_0/dt ..
        ds_{n-1}/dt]``: the acceleration is ``a + da/dt (t - t0) + (f + df/dt (t - t0)) D(t)
        + sum_j (s_j + ds_j/dt (t - t0)) (G/m)_j k_j(t)`` (a station with s_j = 0 does not
        fire: its rate is not read). With shape 1, D is the model's own drag acceleration at
        the current state (its table density, ``forces.drag``) and f a ratio; with shape 0,
        D = -|v_rel| v_rel, v_rel the velocity relative to the atmosphere, and f is kd (1/m).
        k_j is the unit line of sight from station j to the debris at t, (G/m)_j the gain of
        station j in ``network``.
    network : ForceModel, StationNetwork or packed array
        The stations in order, each with ``laser_gain_m_s2`` = its target's G / m (m^2/kg).

    Returns
    -------
    (6,) ndarray; NaN if the integration failed.

    Notes
    -----
    The same DOP853 and tolerances as :func:`propagate_held`; with every s_j = 0 and no rate it
    integrates the same equation. Deterministic: the same inputs give bit-identical outputs.
    """
    P = network if isinstance(network, np.ndarray) else network_of(network)[0]
    return held_kernel(MODE_HELD_LOS, float(t0_s), y0, float(dt_s), hold, P)
