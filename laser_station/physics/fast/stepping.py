"""The events step policy's arithmetic for a step with every laser off, compiled.

``sim.lockstep.TimeMaster`` (``sim.stepping.EventStepper``) sizes and integrates each step of
the ``events`` policy (docs/design.md, "Step policy events"). While no laser fires, which is
most of a campaign's steps, that work is the same few dozen scalar operations every step; these
two kernels do it in one call each, with the same operations in the same order as the Python it
replaces, so that a step gives the same numbers whether it runs in the engine or in the
propagator node (both call these kernels through the same ``TimeMaster``):

- :func:`plan_coast`: the non-laser force split into a drag part and a rest
  (``roles.OrbitStepper.drag_split``), their rates from the last step, the step's length from
  the drag's error estimate (``integrator.drag_rtol``), the first-step and growth limits and
  the bound of no station reaching its epsilon (``stepping.StepPolicy.reach_ns``), and the hold
  array of ``fast.propagate_held_los``;
- :func:`end_of_coast`: the state at the step's end (the held integration), every station's
  geometry there, the perigee altitude, the event functions and whether one changed sign.

The time at the step's end is computed by the caller from integer nanoseconds (Python's exact
``int / int``), which a compiled division of a float would not always reproduce past 2^53 ns.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from laser_station.physics.constants import OMEGA_EARTH_GMST_rad_s
from laser_station.physics.fast.forces import MODE_HELD_LOS, drag, model_length
from laser_station.physics.fast.geometry import look_kernel, perigee_radius_kernel
from laser_station.physics.fast.held import held_kernel
from laser_station.physics.fast.model import I_BALLISTIC, I_MIN_EL, I_MU, I_OMEGA_ATM, I_RE

_NS_PER_S = 1_000_000_000


@njit(cache=True)
def _norm3(x, y, z):
    return math.sqrt(x * x + y * y + z * z)


@njit(cache=True)
def _plan(t_ns, t_s, y, other, mass, P, hist, hist_t, hist_rest, looks, sin_eps, cap0, coarse_ns,
          min_ns, max_ns, drag_rtol, omega_e, out, hold):
    # --- the non-laser force as f D + rest (OrbitStepper.drag_split) ---
    ax = other[0] / mass
    ay = other[1] / mass
    az = other[2] / mass
    shape = 0.0
    dx = dy = dz = 0.0
    dd = 0.0
    if P[I_BALLISTIC] > 0.0:
        dx, dy, dz = drag(y[0], y[1], y[2], y[3], y[4], y[5], P)
        dd = dx * dx + dy * dy + dz * dz
        shape = 1.0 if dd > 0.0 else 0.0
    if shape == 0.0:
        w = P[I_OMEGA_ATM]
        vx = y[3] + w * y[1]
        vy = y[4] - w * y[0]
        vz = y[5]
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        dx, dy, dz = -speed * vx, -speed * vy, -speed * vz
        dd = dx * dx + dy * dy + dz * dz
    kd = (ax * dx + ay * dy + az * dz) / dd
    if shape != 0.0:
        d_size = math.sqrt(dd)
    else:
        d_size = y[3] * y[3] + y[4] * y[4] + y[5] * y[5]
    rx, ry, rz = ax - kd * dx, ay - kd * dy, az - kd * dz
    # --- the step's length (EventStepper._event_step) ---
    cap = cap0
    kd_rate = 0.0
    qx = qy = qz = 0.0
    # hist: [has, kd_prev, has_older, kd_old, shape_prev]; hist_t: [t_prev, t_old] ns;
    # hist_rest (2, 3): rest_prev, rest_old
    has = hist[0] != 0.0 and hist[4] == shape
    if not has or hist[2] == 0.0:
        cap = min(cap, coarse_ns)
    if has:
        t_prev = hist_t[0]
        kd_prev = hist[1]
        dt1 = (t_ns - t_prev) / _NS_PER_S
        kd_rate = (kd - kd_prev) / dt1
        qx = (rx - hist_rest[0, 0]) / dt1
        qy = (ry - hist_rest[0, 1]) / dt1
        qz = (rz - hist_rest[0, 2]) / dt1
        size = abs(kd) * d_size + _norm3(rx, ry, rz)
        change = abs(kd_rate) * d_size + _norm3(qx, qy, qz)
        if size > 0.0:
            limit = 0.2 * size / change if change > 0.0 else math.inf
            if hist[2] != 0.0:
                t_old = hist_t[1]
                kd_old = hist[3]
                dt2 = (t_prev - t_old) / _NS_PER_S
                acc = 2.0 / (dt1 + dt2) * (
                    abs(kd_rate - (kd_prev - kd_old) / dt2) * d_size
                    + _norm3(qx - (hist_rest[0, 0] - hist_rest[1, 0]) / dt2,
                             qy - (hist_rest[0, 1] - hist_rest[1, 1]) / dt2,
                             qz - (hist_rest[0, 2] - hist_rest[1, 2]) / dt2))
                if acc > 0.0:
                    q = drag_rtol * size / acc
                    limit = min(limit, 3.0 * (-dt1 / 4.0 + math.sqrt(dt1 * dt1 / 16.0
                                                                    + 2.0 * q / 3.0)))
            limit = min(limit, 3.0 * dt1)
            cap = min(cap, max(min_ns, np.int64(min(limit, 1e6) * _NS_PER_S)))
    # --- no station below its epsilon can reach it within the step (StepPolicy.reach_ns) ---
    cap = min(cap, _reach_ns(y, P[I_MU], looks, P, sin_eps, min_ns, max_ns, omega_e))
    # --- the hold (OrbitStepper.hold, no laser part) ---
    hold[:] = 0.0
    hold[0], hold[1], hold[2] = rx, ry, rz
    hold[3], hold[4], hold[5] = qx, qy, qz
    hold[6] = t_s
    hold[7], hold[8], hold[9] = kd, kd_rate, shape
    out[0], out[1], out[2], out[3], out[4] = kd, shape, rx, ry, rz
    return cap


@njit(cache=True)
def _reach_ns(y, mu, looks, P, sin_eps, min_ns, max_ns, omega_e):
    x, yy, z, vx, vy, vz = y[0], y[1], y[2], y[3], y[4], y[5]
    rn = math.sqrt(x * x + yy * yy + z * z)
    energy = 0.5 * (vx * vx + vy * vy + vz * vz) - mu / rn
    hx, hy, hz = yy * vz - z * vy, z * vx - x * vz, x * vy - yy * vx
    a = -mu / (2.0 * energy) if energy < 0.0 else math.inf
    e = math.sqrt(max(0.0, 1.0 + 2.0 * energy * (hx * hx + hy * hy + hz * hz) / (mu * mu)))
    r_apo = a * (1.0 + e) if e < 1.0 else math.inf
    r_peri = a * (1.0 - e) if e < 1.0 else rn
    r_station = 6.387e6
    v_max = math.sqrt(max(mu * (2.0 / r_peri - 1.0 / a), 0.0)) + omega_e * r_station
    h_min_m = max(rn - 6.4e6, 1.0e4)
    best = max_ns
    n = looks.shape[0]
    length = model_length(P)
    for j in range(n):
        el_rad, range_m, vrel_m_s = looks[j, 0], looks[j, 1], looks[j, 3]
        gap = P[j * length + I_MIN_EL] - el_rad
        if gap <= 0.0:
            continue
        dt = gap / (vrel_m_s / range_m + omega_e)
        low = dt
        for _ in range(3):
            r_min = max(range_m - vrel_m_s * dt, h_min_m)
            dt = gap / (vrel_m_s / r_min + omega_e)
            low = min(low, dt)
        if math.isfinite(r_apo):
            sin_e = sin_eps[j]
            rho_max = math.sqrt(r_apo * r_apo - r_station * r_station * (1.0 - sin_e * sin_e))
            rho_max -= r_station * sin_e
            low = max(low, (range_m - rho_max) / v_max)
        best = min(best, max(min_ns, np.int64(0.9 * low * 1e9)))
    return best


@njit(cache=True)
def _end(t1_s, t_s, y, cap, hold, P, seen, reached, target_m, looks_out, values_out):
    y1 = held_kernel(MODE_HELD_LOS, t_s, y, cap * 1e-9, hold, P)
    if not math.isfinite(y1[0] + y1[1] + y1[2] + y1[3] + y1[4] + y1[5]):
        return y1, math.nan, 0
    n = looks_out.shape[0]
    length = model_length(P)
    k = 0
    for j in range(n):
        sin_el, rng, rr, vrel = look_kernel(t1_s, y1, P, j * length)
        el = math.asin(min(1.0, max(-1.0, sin_el)))
        looks_out[j, 0], looks_out[j, 1], looks_out[j, 2], looks_out[j, 3] = el, rng, rr, vrel
        values_out[k] = el - P[j * length + I_MIN_EL]
        k += 1
        if seen[j]:
            values_out[k] = rr
            k += 1
    hp = perigee_radius_kernel(y1, P[I_MU]) - P[I_RE]
    if not reached:
        values_out[k] = hp - target_m
        k += 1
    return y1, hp, k


def plan_coast(t_ns: int, t_s: float, y: np.ndarray, other_N: np.ndarray, mass_kg: float,
               P: np.ndarray, hist: np.ndarray, hist_t: np.ndarray, hist_rest: np.ndarray,
               looks: np.ndarray,
               sin_eps: np.ndarray, cap0_ns: int, coarse_ns: int, min_ns: int, max_ns: int,
               drag_rtol: float, out: np.ndarray, hold: np.ndarray) -> int:
    """The length (ns) of a step with every laser off, and its hold.

    Parameters
    ----------
    t_ns, t_s : int ns, float s
        The step's start.
    y : (6,) float64, m and m/s
    other_N : (3,) float64, N
        The summed non-laser force (drag and any extra force node's).
    mass_kg : float, kg
    P : float64 ndarray
        The hold network (``OrbitStepper.hold_network``): station j's model at offset
        j * length; gravity, drag and the Earth from the first.
    hist : (5,) float64
        The last two steps: [has one, its drag ratio, has an older one, that one's drag
        ratio, the drag form of the last].
    hist_t : (2,) int64, ns
        Their starts (last, older).
    hist_rest : (2, 3) float64, m/s^2
        Their non-drag rests (last, older).
    looks : (n, 4) float64
        Every station's (elevation rad, range m, range rate m/s, |v_rel| m/s) at the start.
    sin_eps : (n,) float64
        sin(epsilon) of every station.
    cap0_ns, coarse_ns, min_ns, max_ns : int, ns
        The step's upper bound so far (``max_step_s``, the run's end, the policy timers), the
        first step, the shortest and the longest step.
    drag_rtol : float
    out : (5,) float64
        Filled with the drag ratio f (or kd, 1/m), its form, and the rest (m/s^2).
    hold : (10 + 2 n,) float64
        Filled with the ``propagate_held_los`` hold (every laser scale and rate zero).
    """
    return int(_plan(t_ns, t_s, y, other_N, mass_kg, P, hist, hist_t, hist_rest, looks,
                     sin_eps, cap0_ns, coarse_ns, min_ns, max_ns, drag_rtol,
                     OMEGA_EARTH_GMST_rad_s, out, hold))


def reach_ns(y: np.ndarray, looks: np.ndarray, P: np.ndarray, sin_eps: np.ndarray,
             min_ns: int, max_ns: int) -> int:
    """``stepping.StepPolicy.reach_ns`` (its docstring has the bound): a step (ns) within which
    no station below its epsilon can reach it; ``looks`` (n, 4) as :func:`plan_coast`'s,
    ``P`` the stations' packed network, ``sin_eps`` their sin(epsilon)."""
    return int(_reach_ns(y, P[I_MU], looks, P, sin_eps, min_ns, max_ns,
                         OMEGA_EARTH_GMST_rad_s))


def end_of_coast(t1_s: float, t_s: float, y: np.ndarray, cap_ns: int, hold: np.ndarray,
                 P: np.ndarray, seen: np.ndarray, reached: bool, target_m: float,
                 looks_out: np.ndarray, values_out: np.ndarray):
    """The step's end under ``hold``: (state (6,), perigee altitude m, number of event values).

    ``looks_out`` (n, 4) gets every station's geometry at the end, ``values_out`` the event
    functions (each station's elevation - epsilon, the range rate of each ``seen`` one, the
    perigee altitude over ``target_m`` until ``reached``), in ``TimeMaster._values``' order.
    A non-finite state comes back with NaN and 0 values.
    """
    y1, hp, k = _end(t1_s, t_s, y, cap_ns, hold, P, seen, reached, target_m, looks_out,
                     values_out)
    return y1, float(hp), int(k)
