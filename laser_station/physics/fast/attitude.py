"""Rigid-body attitude: the Lie-Poisson splitting of ``physics.attitude``, compiled.

:func:`propagate_split` repeats ``physics.attitude.split_steps`` (its numpy statement, with
the equations and sources) for a constant torque in the principal frame, operation for
operation, so that a day of tumbling (some 10^5 steps of seven stages) takes a fraction of a
second. The state is the attitude quaternion ``q_inertial_from_principal`` (scalar last,
``[x, y, z, w]``) and the angular momentum in the principal frame, kg m^2/s.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

# Yoshida (1990), Phys. Lett. A 150:262, sixth order, solution A: w1, w2, w3 with
# w0 = 1 - 2 (w1 + w2 + w3); the stages are w3 w2 w1 w0 w1 w2 w3 (physics.attitude).
_W = (-1.17767998417887, 0.235573213359357, 0.784513610477560)
YOSHIDA6 = np.array([_W[2], _W[1], _W[0], 1.0 - 2.0 * sum(_W), _W[0], _W[1], _W[2]])


@njit(cache=True)
def _rotate(q, L, c_inv_kg_m2, i, h_s):
    # The exact flow of c_i L_i^2 / 2: L turns by -theta about e_i, the body by +theta.
    theta = L[i] * c_inv_kg_m2[i] * h_s
    c = math.cos(theta)
    s = math.sin(theta)
    j = (i + 1) % 3
    k = (i + 2) % 3
    Lj = L[j]
    Lk = L[k]
    L[j] = c * Lj + s * Lk
    L[k] = -s * Lj + c * Lk
    sh = math.sin(0.5 * theta)
    _turn(q, sh if i == 0 else 0.0, sh if i == 1 else 0.0, sh if i == 2 else 0.0,
          math.cos(0.5 * theta))


@njit(cache=True)
def _turn(q, bx, by, bz, bw):
    # q <- q (x) [bx, by, bz, bw]
    x, y, z, w = q[0], q[1], q[2], q[3]
    q[0] = w * bx + x * bw + y * bz - z * by
    q[1] = w * by - x * bz + y * bw + z * bx
    q[2] = w * bz + x * by - y * bx + z * bw
    q[3] = w * bw - x * bx - y * by - z * bz


@njit(cache=True)
def _spin(q, L, inv_I0, h_s):
    # The exact flow of |L|^2 / (2 I_0): the body turns about L by |L| h / I_0, L stays.
    n = math.sqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2])
    if n == 0.0:
        return
    half = 0.5 * n * inv_I0 * h_s
    f = math.sin(half) / n
    _turn(q, f * L[0], f * L[1], f * L[2], math.cos(half))


@njit(cache=True)
def propagate_split(q0, L0_kg_m2_s, inertia_kg_m2, torque_N_m, h_s, n_steps):
    """``n_steps`` steps of ``h_s`` of the sixth-order splitting, constant principal torque.

    Parameters
    ----------
    q0 : (4,) ndarray
        ``q_inertial_from_principal``, scalar last, unit.
    L0_kg_m2_s : (3,) ndarray
        Angular momentum in the principal frame, kg m^2/s.
    inertia_kg_m2 : (3,) ndarray
        Principal moments, kg m^2.
    torque_N_m : (3,) ndarray
        Torque in the principal frame, N m (zeros: torque-free).
    h_s : float
        Step, s.
    n_steps : int
        Number of steps.

    Returns
    -------
    q : (4,) ndarray
        The quaternion after ``n_steps * h_s``, renormalised after every step.
    L : (3,) ndarray
        The principal-frame angular momentum then, kg m^2/s.
    """
    q = q0.copy()
    L = L0_kg_m2_s.copy()
    mid = int(np.argsort(inertia_kg_m2)[1])
    a = 0 if mid != 0 else 1
    b = 2 if mid != 2 else 1
    inv_I0 = 1.0 / inertia_kg_m2[mid]
    c_inv = 1.0 / inertia_kg_m2 - inv_I0
    c_inv[mid] = 0.0
    for _ in range(n_steps):
        for w in YOSHIDA6:
            hw = w * h_s
            for m in range(3):
                L[m] += torque_N_m[m] * (0.5 * hw)
            _spin(q, L, inv_I0, 0.5 * hw)
            _rotate(q, L, c_inv, a, 0.5 * hw)
            _rotate(q, L, c_inv, b, hw)
            _rotate(q, L, c_inv, a, 0.5 * hw)
            _spin(q, L, inv_I0, 0.5 * hw)
            for m in range(3):
                L[m] += torque_N_m[m] * (0.5 * hw)
        norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
        for m in range(4):
            q[m] /= norm
    return q, L
