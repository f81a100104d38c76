"""Station-to-debris geometry and the osculating perigee radius, compiled.

``look`` and ``line_of_sight`` are the compiled form of ``frames.look_angles`` for the station in
the model (a test, ``test/physics/test_fast_crosscheck.py``, holds them equal): the step policy
and the tracker call them every step, where numpy's ``look_angles`` would cost 70 us a step.
The station is rotated into eci by ``forces.station_eci`` (theta(t) = theta0 + omega_E t), the
same rotation the laser direction uses; the relative velocity is
v_rel = v - omega_E z_hat x r_station.

The perigee radius is p / (1 + e), p = h^2 / mu, with e the length of the eccentricity vector
(Vallado 2013 Algorithm 9), as ``orbits.perigee_apogee_radius_m``.

The kernels ``look_kernel`` and ``perigee_radius_kernel`` are also the elevation, range-rate and
perigee event functions of the reference integrator (``events.py``).
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from laser_station.physics.fast.forces import station_eci
from laser_station.physics.fast.model import I_OMEGA_E, ForceModel

# --- Kernels ------------------------------------------------------------------------------------

@njit(cache=True)
def perigee_radius_kernel(y, mu):
    x, yy, z, vx, vy, vz = y[0], y[1], y[2], y[3], y[4], y[5]
    r = math.sqrt(x * x + yy * yy + z * z)
    hx = yy * vz - z * vy
    hy = z * vx - x * vz
    hz = x * vy - yy * vx
    # p / (1 + e) with e from the eccentricity vector, as orbits.perigee_apogee_radius_m: the
    # energy form e^2 = 1 + 2 E h^2 / mu^2 loses half the digits for near-circular orbits.
    c1 = vx * vx + vy * vy + vz * vz - mu / r
    c2 = x * vx + yy * vy + z * vz
    ex = (c1 * x - c2 * vx) / mu
    ey = (c1 * yy - c2 * vy) / mu
    ez = (c1 * z - c2 * vz) / mu
    e = math.sqrt(ex * ex + ey * ey + ez * ez)
    return (hx * hx + hy * hy + hz * hz) / (mu * (1.0 + e))


@njit(cache=True)
def look_kernel(t, y, P, o):
    """(sin elevation, range, range rate, |v_rel|) of the debris seen from the station whose
    entries start at offset ``o`` of P (0 for a ForceModel's, see ``model.StationNetwork``)."""
    sx, sy, sz, ux, uy, uz = station_eci(t, P, o)
    w = P[I_OMEGA_E]
    dx = y[0] - sx
    dy = y[1] - sy
    dz = y[2] - sz
    # v_rel = v - omega_E z_hat x r_station.
    vx = y[3] + w * sy
    vy = y[4] - w * sx
    vz = y[5]
    rng = math.sqrt(dx * dx + dy * dy + dz * dz)
    sin_el = (dx * ux + dy * uy + dz * uz) / rng
    rr = (dx * vx + dy * vy + dz * vz) / rng
    return sin_el, rng, rr, math.sqrt(vx * vx + vy * vy + vz * vz)


@njit(cache=True)
def _line_of_sight(t, y, P, out):
    sx, sy, sz, ux, uy, uz = station_eci(t, P, 0)
    w = P[I_OMEGA_E]
    out[0] = y[0] - sx
    out[1] = y[1] - sy
    out[2] = y[2] - sz
    out[3] = y[3] + w * sy
    out[4] = y[4] - w * sx
    out[5] = y[5]
    rng = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
    sin_el = (out[0] * ux + out[1] * uy + out[2] * uz) / rng
    out[6] = math.asin(min(1.0, max(-1.0, sin_el)))
    out[7] = rng
    out[8] = (out[0] * out[3] + out[1] * out[4] + out[2] * out[5]) / rng


# --- Python-facing API --------------------------------------------------------------------------

def perigee_radius_m(y: np.ndarray, mu_m3_s2: float) -> float:
    """Osculating perigee radius p / (1 + e), p = h^2 / mu (m), of the state y (m, m/s).

    e is the length of the eccentricity vector (Vallado 2013 Algorithm 9), the same quantity as
    ``orbits.perigee_apogee_radius_m``.
    """
    return float(perigee_radius_kernel(np.asarray(y, dtype=np.float64), float(mu_m3_s2)))


def look(t_s: float, y: np.ndarray, model: ForceModel) -> tuple[float, float, float, float]:
    """Elevation (rad), range (m), range rate (m/s) and |v_rel| (m/s) seen from the station.

    The compiled form of ``frames.look_angles`` for the station in ``model`` (a test checks
    them against each other); the step policy calls it every step.
    """
    sin_el, rng, rr, vrel = look_kernel(float(t_s), y, model.packed, 0)
    return math.asin(min(1.0, max(-1.0, sin_el))), rng, rr, vrel


def line_of_sight(t_s: float, y: np.ndarray, model: ForceModel) -> np.ndarray:
    """Station-to-debris geometry at ``t_s`` as one (9,) array.

    Returns
    -------
    (9,) ndarray
        [0:3] line of sight r - r_station (m, eci), [3:6] relative velocity v - omega_E x
        r_station (m/s, eci), [6] elevation (rad, above the geodetic horizon), [7] range (m),
        [8] range rate (m/s).

    Notes
    -----
    The compiled form of ``frames.look_angles`` (a test checks them against each other); the
    tracker calls it every step.
    """
    out = np.empty(9)
    _line_of_sight(float(t_s), y, model.packed, out)
    return out
