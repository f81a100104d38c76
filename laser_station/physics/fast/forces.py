"""The force model in scalar compiled form: gravity (+ J2), density, drag, laser, the rhs.

The numpy modules (``gravity``, ``atmosphere``, ``drag``, ``laser``, ``frames``) are the readable
statement of the physics; this module repeats the same formulas in scalar form compiled with numba
(``@njit(cache=True)``), so that no Python runs per integrator step. A test
(``test/physics/test_fast_crosscheck.py``) checks the two against each other on random states.

Force model (eci, SI), the sum of

- point-mass gravity and J2 (z is the Earth's axis; Curtis 2014 Eq. 12.30, Vallado 2013
  Sec. 8.6)::

      a_g = -mu r / |r|^3 - 3/2 J2 mu R^2 / |r|^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2),
                                                    z (3 - 5 z^2/r^2)]

- drag in a co-rotating atmosphere (Vallado 2013 Eq. 8-28 and 8-29)::

      a_d = -1/2 rho(h) (Cd A / m) |v_rel| v_rel,   v_rel = v - omega_atm z_hat x r

  with rho from the piecewise-exponential table (band = largest base altitude <= h, the first
  band below it, the last band extrapolated above it, times ``atm_scale``) at
  h = |r| - a (1 - f sin^2 phi_gc), sin phi_gc = z / |r| (or h = |r| - a on the sphere);

- the laser recoil (Karampudi 2019 Eq. 3.4/3.5) of every station j that fires::

      a_l = sum_j (Cm I G / m)_j k_j,   k_j = unit(r - R_eci_from_ecef(theta(t)) r_station_j_ecef),
      theta(t) = theta0 + omega_E t,

  each station pushing along its own line of sight.

``rhs`` is the right-hand side both integrators call: in ``MODE_HELD`` (the per-step
propagator, ``held.py``) gravity plus a held acceleration on a (6,) state, in
``MODE_HELD_LOS`` (the lockstep's hold, ``held.propagate_held_los``) gravity plus a held
acceleration with a held rate plus each firing station's laser with a held scale (and its
rate) along its current line of sight, in ``MODE_FULL``
(the reference integrator, ``events.py``) every force on the reference state
(``model.state_size``): component 6 integrates |a_l| (the delta-v of the summed recoil, as the
stepping engine's ledger counts it) and, with more than one station, component 7 + j integrates
station j's own |a_l,j|. ``P`` is then a ``StationNetwork``'s packed array (station j's
entries at offset j times a model's length) and ``fire`` a bit mask of the stations that fire;
with one station the sum is that station's term alone, so the arithmetic is the one-station
model's.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from laser_station.physics.fast.model import (
    I_ATM,
    I_ATM_SCALE,
    I_BALLISTIC,
    I_ELLIPSOID,
    I_FLAT,
    I_GAIN,
    I_J2,
    I_MU,
    I_NATM,
    I_OMEGA_ATM,
    I_OMEGA_E,
    I_RE,
    I_ST,
    I_THETA0,
    I_UP,
    N_HEADER,
    NY,
    ForceModel,
    packed_of,
)

# The forms of the right-hand side (``rhs(mode, ...)``, see the module docstring).
MODE_HELD = 0
MODE_FULL = 1
MODE_HELD_LOS = 2
# The layout of ``a_held`` in MODE_HELD_LOS: a held acceleration, its rate, the step's start
# time, the drag ratio, its rate and form, then one laser scale per station and after them
# each scale's rate (``held.propagate_held_los``).
_H_ACC = 0
_H_RATE = 3
_H_T0 = 6
_H_KD = 7
_H_KD_RATE = 8
_H_SHAPE = 9
_H_SCALE = 10


# --- Scalar force kernels ---------------------------------------------------------------------

@njit(cache=True)
def height_m(x, y, z, P):
    r = math.sqrt(x * x + y * y + z * z)
    if P[I_ELLIPSOID] != 0.0:
        s = z / r
        return r - P[I_RE] * (1.0 - P[I_FLAT] * s * s)
    return r - P[I_RE]


@njit(cache=True)
def band(h, P):
    """Band of height h: the largest base <= h (the first below the table, the last above)."""
    n = int(P[I_NATM])
    lo = 0
    hi = n - 1
    if h >= P[I_ATM + hi]:
        return hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if P[I_ATM + mid] <= h:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def _density_kg_m3(h, P):
    n = int(P[I_NATM])
    k = band(h, P)
    return (P[I_ATM_SCALE] * P[I_ATM + n + k]
            * math.exp(-(h - P[I_ATM + k]) / P[I_ATM + 2 * n + k]))


@njit(cache=True)
def _gravity(x, y, z, P):
    r2 = x * x + y * y + z * z
    r = math.sqrt(r2)
    mu = P[I_MU]
    k = -mu / (r2 * r)
    ax = k * x
    ay = k * y
    az = k * z
    j2 = P[I_J2]
    if j2 != 0.0:
        re = P[I_RE]
        z2r2 = z * z / r2
        c = -1.5 * j2 * mu * re * re / (r2 * r2 * r)
        ax += c * x * (1.0 - 5.0 * z2r2)
        ay += c * y * (1.0 - 5.0 * z2r2)
        az += c * z * (3.0 - 5.0 * z2r2)
    return ax, ay, az


@njit(cache=True)
def drag(x, y, z, vx, vy, vz, P):
    b = P[I_BALLISTIC]
    if b == 0.0:
        return 0.0, 0.0, 0.0
    w = P[I_OMEGA_ATM]
    ux = vx + w * y
    uy = vy - w * x
    uz = vz
    u = math.sqrt(ux * ux + uy * uy + uz * uz)
    rho = _density_kg_m3(height_m(x, y, z, P), P)
    k = -0.5 * rho * b * u
    return k * ux, k * uy, k * uz


@njit(cache=True)
def model_length(P):
    """Entries of one packed model (the offset of a network's second station)."""
    return N_HEADER + 3 * int(P[I_NATM])


@njit(cache=True)
def station_eci(t, P, o):
    """Station position and up vector in eci; the station's entries start at offset ``o``."""
    th = P[I_THETA0] + P[I_OMEGA_E] * t
    c = math.cos(th)
    s = math.sin(th)
    sx, sy, sz = P[o + I_ST], P[o + I_ST + 1], P[o + I_ST + 2]
    ux, uy, uz = P[o + I_UP], P[o + I_UP + 1], P[o + I_UP + 2]
    # R_eci_from_ecef = Rz(theta): x_eci = c x - s y, y_eci = s x + c y.
    return (c * sx - s * sy, s * sx + c * sy, sz, c * ux - s * uy, s * ux + c * uy, uz)


@njit(cache=True)
def _laser(t, x, y, z, P, o):
    """Recoil of the station at offset ``o`` (m/s^2, eci)."""
    sx, sy, sz, _, _, _ = station_eci(t, P, o)
    dx = x - sx
    dy = y - sy
    dz = z - sz
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    kx = dx / d
    ky = dy / d
    kz = dz / d
    g = o + I_GAIN
    return (P[g] * kx + P[g + 1] * ky + P[g + 2] * kz,
            P[g + 3] * kx + P[g + 4] * ky + P[g + 5] * kz,
            P[g + 6] * kx + P[g + 7] * ky + P[g + 8] * kz)


@njit(cache=True, inline="always")
def _laser_sum(t, x, y, z, P, fire, out):
    """Sum of the recoils of the several stations in the bit mask ``fire`` (m/s^2, eci); each
    one's |a_l,j| goes into out[NY + j] (the state's length gives the number of stations)."""
    length = model_length(P)
    on = False
    lx = ly = lz = 0.0
    for j in range(out.shape[0] - NY):
        if not (fire >> j) & 1:
            out[NY + j] = 0.0
            continue
        jx, jy, jz = _laser(t, x, y, z, P, j * length)
        out[NY + j] = math.sqrt(jx * jx + jy * jy + jz * jz)
        # The first term is taken as it is (not added to 0.0).
        if on:
            lx += jx
            ly += jy
            lz += jz
        else:
            lx, ly, lz = jx, jy, jz
            on = True
    return lx, ly, lz


@njit(cache=True)
def rhs(mode, t, y, P, fire, a_held, out):
    """The integrators' right-hand side (module docstring); ``fire``: bit mask of the firing
    stations of the network ``P`` (0: no laser)."""
    x, yy, z = y[0], y[1], y[2]
    ax, ay, az = _gravity(x, yy, z, P)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    if mode == MODE_HELD:
        out[3] = ax + a_held[0]
        out[4] = ay + a_held[1]
        out[5] = az + a_held[2]
        return
    if mode == MODE_HELD_LOS:
        # The lockstep's hold (held.py): a_held + rate (t - t0); a drag term f = kd + kd_rate
        # (t - t0) times the model's drag (shape 1) or times -|v_rel| v_rel (shape 0); and
        # each station j's laser (s_j + ds_j/dt (t - t0)) (G/m)_j k_j(t) following its line
        # of sight (the gains of P are G/m).
        tau = t - a_held[_H_T0]
        f = a_held[_H_KD] + a_held[_H_KD_RATE] * tau
        if a_held[_H_SHAPE] != 0.0:
            # Shaped by the model's own drag (its table density at the current height):
            # f is the held ratio of the drag force to it.
            dx, dy, dz = drag(x, yy, z, y[3], y[4], y[5], P)
            ax += f * dx
            ay += f * dy
            az += f * dz
        else:
            w = P[I_OMEGA_ATM]
            vrx = y[3] + w * yy
            vry = y[4] - w * x
            vrz = y[5]
            kd = f * math.sqrt(vrx * vrx + vry * vry + vrz * vrz)
            ax -= kd * vrx
            ay -= kd * vry
            az -= kd * vrz
        ax += a_held[_H_ACC] + a_held[_H_RATE] * tau
        ay += a_held[_H_ACC + 1] + a_held[_H_RATE + 1] * tau
        az += a_held[_H_ACC + 2] + a_held[_H_RATE + 2] * tau
        length = model_length(P)
        n = (a_held.shape[0] - _H_SCALE) // 2
        for j in range(n):
            sj = a_held[_H_SCALE + j]
            if sj != 0.0:
                sj += a_held[_H_SCALE + n + j] * tau
                lx, ly, lz = _laser(t, x, yy, z, P, j * length)
                ax += sj * lx
                ay += sj * ly
                az += sj * lz
        out[3] = ax
        out[4] = ay
        out[5] = az
        return
    dx, dy, dz = drag(x, yy, z, y[3], y[4], y[5], P)
    ax += dx
    ay += dy
    az += dz
    if fire != 0:
        # One station (a state of NY components): its recoil alone. _laser_sum is inlined
        # (at the numba level): as a call it costs a quarter more time while firing.
        if out.shape[0] == NY:
            lx, ly, lz = _laser(t, x, yy, z, P, 0)
        else:
            lx, ly, lz = _laser_sum(t, x, yy, z, P, fire, out)
        out[3] = ax + lx
        out[4] = ay + ly
        out[5] = az + lz
        out[6] = math.sqrt(lx * lx + ly * ly + lz * lz)
    else:
        out[3] = ax
        out[4] = ay
        out[5] = az
        out[6] = 0.0
        for j in range(NY, out.shape[0]):
            out[j] = 0.0


@njit(cache=True)
def _components(t, y, P, firing):
    out = np.zeros((3, 3))
    out[0, 0], out[0, 1], out[0, 2] = _gravity(y[0], y[1], y[2], P)
    out[1, 0], out[1, 1], out[1, 2] = drag(y[0], y[1], y[2], y[3], y[4], y[5], P)
    if firing:
        out[2, 0], out[2, 1], out[2, 2] = _laser(t, y[0], y[1], y[2], P, 0)
    return out


@njit(cache=True)
def _drag_only(r, v, P):
    out = np.empty(3)
    out[0], out[1], out[2] = drag(r[0], r[1], r[2], v[0], v[1], v[2], P)
    return out


# --- Python-facing API --------------------------------------------------------------------------

def accel_components(t_s: float, y: np.ndarray, model: ForceModel, firing: bool = True):
    """Gravity (+ J2), drag and laser accelerations at one state (m/s^2, eci).

    Parameters
    ----------
    t_s : float, s
        Time since the epoch (sets the station position).
    y : (6,) array_like, m and m/s
        Debris state in eci.
    model : ForceModel
    firing : bool
        Laser on (else its acceleration is zero).

    Returns
    -------
    gravity, drag, laser : (3,) ndarray, m/s^2
    """
    out = _components(float(t_s), np.asarray(y, dtype=np.float64), packed_of(model),
                      bool(firing))
    return out[0], out[1], out[2]


def accel_total_m_s2(t_s: float, y: np.ndarray, model: ForceModel,
                     firing: bool = True) -> np.ndarray:
    """Total acceleration (m/s^2, eci, (3,)): the right-hand side the reference integrates."""
    g, d, la = accel_components(t_s, y, model, firing)
    return g + d + la


def drag_accel_m_s2(r_eci_m: np.ndarray, v_eci_m_s: np.ndarray, model: ForceModel) -> np.ndarray:
    """Drag acceleration (m/s^2, eci, (3,)) at one state; see the module docstring."""
    return _drag_only(np.asarray(r_eci_m, dtype=np.float64),
                      np.asarray(v_eci_m_s, dtype=np.float64), packed_of(model))


def density_kg_m3(r_eci_m: np.ndarray, model: ForceModel) -> float:
    """Table density (kg/m^3) at the model's height of ``r_eci_m`` (ellipsoid or sphere)."""
    P = packed_of(model)
    r = np.asarray(r_eci_m, dtype=np.float64)
    return float(_density_kg_m3(height_m(r[0], r[1], r[2], P), P))
