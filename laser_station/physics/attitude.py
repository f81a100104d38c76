"""Rigid-body attitude: quaternions, Euler's equations, a structure-preserving propagator.

Not yet used by the engine or the graph (issue 22 builds it in steps; docs/attitude.md).

Conventions
-----------
- A quaternion is ``[x, y, z, w]``, **scalar last**, as ``scipy.spatial.transform.Rotation``
  (``as_quat``) and ``geometry_msgs/Quaternion`` hold it, with Hamilton's product
  (``i j = k``).
- The attitude is ``q_inertial_from_body``: ``v_inertial = R(q) @ v_body`` with
  ``R = rotation_matrix(q)``, ``R_inertial_from_body`` in the house style's naming.
- The angular velocity ``omega_body_rad_s`` and the torque ``torque_body_N_m`` are in the
  body frame; the angular momentum is ``L_body = I omega_body`` (kg m^2/s) and
  ``L_inertial = R L_body``.
- ``inertia_kg_m2`` is either the three principal moments (the body axes are principal axes)
  or a symmetric (3, 3) tensor in the body frame, kg m^2.

Equations
---------
Euler's equations (Landau & Lifshitz, *Mechanics*, 3rd ed., Sec. 36) and the quaternion
kinematics of Hamilton's convention with a body-frame omega (Sola 2017, "Quaternion kinematics
for the error-state Kalman filter", arXiv:1711.02508, Sec. 4)::

    I d(omega)/dt = torque - omega x (I omega),        dq/dt = 1/2 q (x) [omega, 0].

The propagator (:func:`propagate_attitude`) does not integrate these with a Runge-Kutta
method but splits the Hamiltonian (Lie-Poisson splitting: McLachlan 1993, Phys. Rev. Lett.
71:3043; Touma & Wisdom 1994, Astron. J. 107:1189; Dullweber, Leimkuhler & McLachlan 1997,
J. Chem. Phys. 107:5840; Hairer, Lubich & Wanner 2006, *Geometric Numerical Integration*,
2nd ed., Sec. VII.5). In the principal frame, with I_mid the middle moment::

    H = |L|^2 / (2 I_mid) + c_a L_a^2 / 2 + c_b L_b^2 / 2,    c_i = 1/I_i - 1/I_mid,

a and b the other two axes. Each part's flow is exact and elementary: |L|^2 / (2 I_mid) turns
the body about L by |L| h / I_mid and leaves the body-frame L alone; c_i L_i^2 / 2 turns the
body about e_i by theta = c_i L_i h and the body-frame L by -theta. |L|^2 is a Casimir, so
the first part commutes with the others and only the remainder's split is an approximation:
a sphere or an axisymmetric body (c_a or c_b = 0) is exact to rounding. Every sub-flow
conserves the inertial angular momentum and |L| exactly (to rounding), so the method does
too; the energy error of a symplectic method stays bounded, without drift. The symmetric
step S(h) = P(h/2) R_a(h/2) R_b(h) R_a(h/2) P(h/2) (P the spin about L) is second order;
Yoshida's composition (1990, Phys. Lett. A 150:262, sixth order, solution A, 7 stages)
raises it to sixth. A body torque enters as a kick, L += torque h/2, before and after each
stage (Strang splitting). The kick is the exact flow of a torque constant in the body frame or
depending on time and attitude only, as the laser's will (its lit facets depend on the
attitude, not on the spin), so the composition keeps its order.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from laser_station.physics.fast.attitude import YOSHIDA6, propagate_split

#: Largest split rotation angle per step, rad: the step is this over the fastest split rate
#: (torque-free: max |c_i| |L|; with a torque: |L| / I_min, module docstring). Measured
#: (docs/attitude.md): a day of a 1-10 deg/s tumbling plate keeps the energy to 1.9e-12
#: (1.2e-10 at 0.2 rad, 7.7e-9 at 0.4 rad: the sixth order).
STEP_ANGLE_rad = 0.1


# --- Quaternions (scalar last) -----------------------------------------------------------------

def quat_multiply(p, q):
    """Hamilton product ``p (x) q`` of scalar-last quaternions.

    Parameters
    ----------
    p, q : (4,) array_like
        ``[x, y, z, w]``.

    Returns
    -------
    (4,) ndarray
        ``[w_p v_q + w_q v_p + v_p x v_q, w_p w_q - v_p . v_q]``; the rotation of ``p (x) q``
        is ``R(p) @ R(q)``.
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    vp, wp = p[:3], p[3]
    vq, wq = q[:3], q[3]
    return np.concatenate([wp * vq + wq * vp + np.cross(vp, vq), [wp * wq - vp @ vq]])


def quat_conjugate(q):
    """``[-x, -y, -z, w]``: the inverse rotation of a unit quaternion."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([-q[:3], q[3:]])


def quat_from_axis_angle(axis, angle_rad):
    """The unit quaternion of a rotation by ``angle_rad`` (rad, right hand) about ``axis``.

    ``axis`` is a (3,) vector of any non-zero length: ``[sin(a/2) n, cos(a/2)]``.
    """
    n = np.asarray(axis, dtype=float)
    n = n / np.linalg.norm(n)
    return np.concatenate([math.sin(0.5 * angle_rad) * n, [math.cos(0.5 * angle_rad)]])


def rotation_matrix(q):
    """``R_inertial_from_body`` of ``q_inertial_from_body`` (normalised first).

    Parameters
    ----------
    q : (4,) array_like
        Scalar last.

    Returns
    -------
    (3, 3) ndarray
        The proper orthogonal matrix with ``v_inertial = R @ v_body`` (Hamilton's
        convention, scalar last: scipy's ``Rotation.from_quat(q).as_matrix()``, a test).
    """
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)]])


def quat_from_rotation_matrix(R):
    """The unit quaternion (``w >= 0``) of a proper orthogonal (3, 3) matrix.

    Shepperd's method (Shepperd 1978, J. Guidance Control 1:223): the largest of
    ``w^2, x^2, y^2, z^2`` is taken from the trace or a diagonal element, the others from
    off-diagonal sums, so that no square root of a small number is taken.
    """
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    d = np.array([R[0, 0], R[1, 1], R[2, 2], tr])
    k = int(np.argmax(d))
    if k == 3:
        w = 0.5 * math.sqrt(1.0 + tr)
        q = [(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
             (R[1, 0] - R[0, 1]) / (4 * w), w]
    else:
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        v = np.zeros(3)
        v[i] = 0.5 * math.sqrt(1.0 + 2.0 * R[i, i] - tr)
        v[j] = (R[j, i] + R[i, j]) / (4 * v[i])
        v[m] = (R[m, i] + R[i, m]) / (4 * v[i])
        q = [v[0], v[1], v[2], (R[m, j] - R[j, m]) / (4 * v[i])]
    q = np.asarray(q)
    return q if q[3] >= 0.0 else -q


def to_inertial(q, v_body):
    """``R(q) @ v_body``: a body-frame (3,) or (3, N) vector in the inertial frame."""
    return rotation_matrix(q) @ np.asarray(v_body, dtype=float)


def to_body(q, v_inertial):
    """``R(q).T @ v_inertial``: an inertial (3,) or (3, N) vector in the body frame."""
    return rotation_matrix(q).T @ np.asarray(v_inertial, dtype=float)


# --- Inertia, momentum, energy -----------------------------------------------------------------

def inertia_matrix(inertia_kg_m2):
    """The (3, 3) body-frame tensor, kg m^2, of three principal moments or of a tensor."""
    a = np.asarray(inertia_kg_m2, dtype=float)
    if a.shape == (3,):
        return np.diag(a)
    if a.shape != (3, 3) or not np.allclose(a, a.T, rtol=1e-12, atol=0.0):
        raise ValueError(f"inertia_kg_m2 must be (3,) principal moments or a symmetric (3, 3) "
                         f"tensor in kg m^2; got shape {a.shape}")
    return a


def principal_axes(inertia_kg_m2):
    """Principal moments and ``q_body_from_principal`` of a body-frame inertia.

    Parameters
    ----------
    inertia_kg_m2 : (3,) or (3, 3) array_like
        kg m^2 (module docstring).

    Returns
    -------
    moments_kg_m2 : (3,) ndarray
        The principal moments (ascending for a tensor; as given for three moments, whose
        principal frame is the body frame).
    q_body_from_principal : (4,) ndarray
        Unit quaternion of the proper rotation whose columns are the principal axes.

    Raises
    ------
    ValueError
        A moment <= 0 or a triangle inequality broken (I_i <= I_j + I_k holds for every
        rigid body): the tensor is no body's.
    """
    a = np.asarray(inertia_kg_m2, dtype=float)
    if a.shape == (3,) or np.count_nonzero(a - np.diag(np.diag(a))) == 0:
        moments = a.copy() if a.shape == (3,) else np.diag(a).copy()
        q_bp = np.array([0.0, 0.0, 0.0, 1.0])
    else:
        moments, P = np.linalg.eigh(inertia_matrix(a))
        if np.linalg.det(P) < 0.0:
            P[:, 2] = -P[:, 2]
        q_bp = quat_from_rotation_matrix(P)
    s = moments.sum()
    if np.any(moments <= 0.0) or np.any(2.0 * moments > s * (1.0 + 1e-12)):
        raise ValueError(f"principal moments {moments.tolist()} kg m^2 are no rigid body's: "
                         "each must be > 0 and at most the sum of the other two")
    return moments, q_bp


def angular_momentum_inertial_kg_m2_s(q, omega_body_rad_s, inertia_kg_m2):
    """``L_inertial = R(q) I omega_body``, kg m^2/s, (3,)."""
    return to_inertial(q, inertia_matrix(inertia_kg_m2) @ np.asarray(omega_body_rad_s))


def rotational_energy_J(omega_body_rad_s, inertia_kg_m2):
    """``E = omega . I omega / 2``, J."""
    w = np.asarray(omega_body_rad_s, dtype=float)
    return 0.5 * float(w @ inertia_matrix(inertia_kg_m2) @ w)


def euler_rates_rad_s2(omega_body_rad_s, inertia_kg_m2, torque_body_N_m=None):
    """Euler's equations: ``d(omega)/dt = I^-1 (torque - omega x I omega)``, rad/s^2, (3,).

    Landau & Lifshitz, *Mechanics*, Sec. 36 (there in principal axes; the tensor form holds
    in any body frame).
    """
    w = np.asarray(omega_body_rad_s, dtype=float)
    inertia = inertia_matrix(inertia_kg_m2)
    tau = np.zeros(3) if torque_body_N_m is None else np.asarray(torque_body_N_m, dtype=float)
    return np.linalg.solve(inertia, tau - np.cross(w, inertia @ w))


def quaternion_rate(q, omega_body_rad_s):
    """``dq/dt = q (x) [omega_body / 2, 0]``, 1/s, (4,) (Sola 2017, Sec. 4; module docstring)."""
    return quat_multiply(q, np.concatenate([0.5 * np.asarray(omega_body_rad_s), [0.0]]))


def attitude_rhs(t_s, y, inertia_kg_m2, torque=None):
    """The right-hand side of ``y = [q (4), omega_body (3)]`` for a general ODE solver.

    ``torque`` is None, a (3,) body torque in N m, or ``torque(t_s, q) -> (3,)``. Used to
    cross-check :func:`propagate_attitude` against ``scipy.integrate.solve_ivp`` (DOP853).
    """
    q, w = y[:4], y[4:]
    tau = torque(t_s, q) if callable(torque) else torque
    return np.concatenate([quaternion_rate(q, w), euler_rates_rad_s2(w, inertia_kg_m2, tau)])


# --- The propagator ----------------------------------------------------------------------------

def _turn(q, b):
    x, y, z, w = q
    q[0] = w * b[0] + x * b[3] + y * b[2] - z * b[1]
    q[1] = w * b[1] - x * b[2] + y * b[3] + z * b[0]
    q[2] = w * b[2] + x * b[1] - y * b[0] + z * b[3]
    q[3] = w * b[3] - x * b[0] - y * b[1] - z * b[2]


def _rotate(q, L, c_inv, i, h_s):
    theta = L[i] * c_inv[i] * h_s
    c, s = math.cos(theta), math.sin(theta)
    j, k = (i + 1) % 3, (i + 2) % 3
    L[j], L[k] = c * L[j] + s * L[k], -s * L[j] + c * L[k]
    b = [0.0, 0.0, 0.0, math.cos(0.5 * theta)]
    b[i] = math.sin(0.5 * theta)
    _turn(q, b)


def _spin(q, L, inv_I0, h_s):
    n = math.sqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2])
    if n == 0.0:
        return
    half = 0.5 * n * inv_I0 * h_s
    f = math.sin(half) / n
    _turn(q, [f * L[0], f * L[1], f * L[2], math.cos(half)])


def split_steps(q0, L0_kg_m2_s, inertia_kg_m2, h_s, n_steps, torque_N_m=None, t0_s=0.0):
    """``n_steps`` steps of the sixth-order Lie-Poisson splitting in the principal frame.

    The numpy statement of ``fast.attitude.propagate_split`` (its compiled twin, which
    :func:`propagate_attitude` calls for a constant torque). Each stage of weight w (Yoshida
    1990, sixth order, solution A) is::

        K(w h/2) P(w h/2) R_a(w h/2) R_b(w h) R_a(w h/2) P(w h/2) K(w h/2)

    with P the exact spin about L, R_i the exact flow of c_i L_i^2 / 2 (module docstring;
    a, b the axes of the smallest and largest moments) and K(s) the kick
    L += torque s. Time advances with the rotations, so the second kick of a stage reads
    the torque at its end. The quaternion is renormalised after every step.

    Parameters
    ----------
    q0 : (4,) array_like
        ``q_inertial_from_principal``, scalar last.
    L0_kg_m2_s : (3,) array_like
        Principal-frame angular momentum, kg m^2/s.
    inertia_kg_m2 : (3,) array_like
        Principal moments, kg m^2.
    h_s : float
        Step, s.
    n_steps : int
        Steps.
    torque_N_m : None, (3,) array_like or callable
        Principal-frame torque, N m: constant, or ``torque_N_m(t_s, q) -> (3,)`` of the time
        and the attitude ``q_inertial_from_principal``.
    t0_s : float
        Time of ``q0``, s (for a callable torque).

    Returns
    -------
    q : (4,) ndarray
    L : (3,) ndarray
        kg m^2/s.
    """
    q = [float(v) for v in q0]
    L = [float(v) for v in L0_kg_m2_s]
    inertia = np.asarray(inertia_kg_m2, dtype=float)
    mid = int(np.argsort(inertia)[1])
    a, b = (0 if mid != 0 else 1), (2 if mid != 2 else 1)
    inv_I0 = 1.0 / inertia[mid]
    c_inv = list(1.0 / inertia - inv_I0)
    c_inv[mid] = 0.0
    const = None if callable(torque_N_m) else (
        [0.0, 0.0, 0.0] if torque_N_m is None else [float(v) for v in torque_N_m])
    t_s = t0_s

    def kick(s):
        tau = const if const is not None else torque_N_m(t_s, np.array(q))
        for m in range(3):
            L[m] += tau[m] * s

    for _ in range(n_steps):
        for w in YOSHIDA6:
            hw = w * h_s
            kick(0.5 * hw)
            _spin(q, L, inv_I0, 0.5 * hw)
            _rotate(q, L, c_inv, a, 0.5 * hw)
            _rotate(q, L, c_inv, b, hw)
            _rotate(q, L, c_inv, a, 0.5 * hw)
            _spin(q, L, inv_I0, 0.5 * hw)
            t_s += hw
            kick(0.5 * hw)
        norm = math.sqrt(sum(v * v for v in q))
        q = [v / norm for v in q]
    return np.array(q), np.array(L)


def propagate_attitude(q0, omega0_body_rad_s, inertia_kg_m2, dt_s, torque=None, t0_s=0.0,
                       step_angle_rad=STEP_ANGLE_rad):
    """Attitude and body angular velocity after ``dt_s`` under a body torque (or none).

    The sixth-order Lie-Poisson splitting (module docstring, :func:`split_steps`) in the
    principal frame: ``n = ceil(dt / h_max)`` equal steps, ``h_max = step_angle_rad /
    rate``, rate = max |c_i| |L| torque-free and |L| / I_min with a torque (|L| bounded by
    its start plus |torque| dt). Torque-free or with a constant body torque it runs compiled
    (``fast.attitude.propagate_split``); a callable torque runs the same steps in Python.

    Parameters
    ----------
    q0 : (4,) array_like
        ``q_inertial_from_body`` at ``t0_s``, scalar last (normalised first).
    omega0_body_rad_s : (3,) array_like
        Body-frame angular velocity, rad/s.
    inertia_kg_m2 : (3,) or (3, 3) array_like
        Principal moments along the body axes, or the body-frame tensor, kg m^2.
    dt_s : float
        Duration, s, >= 0.
    torque : None, (3,) array_like or callable
        Body-frame torque, N m: None (torque-free), constant, or ``torque(t_s, q) -> (3,)``
        of the time and ``q_inertial_from_body`` (not of the spin: module docstring).
    t0_s : float
        Time of the initial state, s (passed to a callable torque).
    step_angle_rad : float
        Largest sub-rotation angle of a step, rad (:data:`STEP_ANGLE_rad`).

    Returns
    -------
    q : (4,) ndarray
        ``q_inertial_from_body`` at ``t0_s + dt_s``, unit.
    omega_body_rad_s : (3,) ndarray
        rad/s.

    Notes
    -----
    Torque-free, the inertial angular momentum is conserved to rounding (a day of 10^5
    steps: 5e-13 relative) and the energy to a bounded error of order (step_angle)^6:
    2e-12 at the default (docs/attitude.md has the measurements). The phase is not exact:
    against Jacobi's solution the body-frame omega of a 5 deg/s tumbling plate is off by
    6e-10 of |omega| after an hour, 5e-9 after a day.
    """
    if not dt_s >= 0.0:
        raise ValueError(f"dt_s = {dt_s}; expected a duration >= 0 s")
    moments, q_bp = principal_axes(inertia_kg_m2)
    R_bp = rotation_matrix(q_bp)
    q0 = np.asarray(q0, dtype=float)
    q_ip = quat_multiply(q0 / np.linalg.norm(q0), q_bp)
    L_p = moments * (R_bp.T @ np.asarray(omega0_body_rad_s, dtype=float))
    tau_const = None
    if not callable(torque):
        tau_const = np.zeros(3) if torque is None else R_bp.T @ np.asarray(torque, float)
    tau0 = tau_const if tau_const is not None else np.asarray(torque(t0_s, q0), float)
    L_max = float(np.linalg.norm(L_p)) + float(np.linalg.norm(tau0)) * dt_s
    if np.any(tau0 != 0.0) or callable(torque):
        # Kicks do not commute with the spin about L: every rate counts.
        rate_rad_s = L_max / float(moments.min())
    else:
        # Torque-free, the spin about L commutes with the rest and is exact at any angle:
        # only the rotations of the remainder (1/I_i - 1/I_mid) L_i^2 / 2 are split.
        inv = 1.0 / moments
        rate_rad_s = L_max * float(np.max(np.abs(inv - np.median(inv))))
    n = max(1, math.ceil(dt_s * rate_rad_s / step_angle_rad)) if dt_s > 0.0 else 0
    h_s = dt_s / n if n else 0.0
    if tau_const is not None:
        q_ip, L_p = propagate_split(q_ip, L_p, moments, tau_const, h_s, n)
    else:
        q_bp_conj = quat_conjugate(q_bp)

        def tau_p(t_s, q):
            return R_bp.T @ np.asarray(torque(t_s, quat_multiply(q, q_bp_conj)), float)

        q_ip, L_p = split_steps(q_ip, L_p, moments, h_s, n, tau_p, t0_s)
    q = quat_multiply(q_ip, quat_conjugate(q_bp))
    return q / np.linalg.norm(q), R_bp @ (L_p / moments)


# --- Closed forms (torque-free) ----------------------------------------------------------------

def axisymmetric_solution(q0, omega0_body_rad_s, inertia_transverse_kg_m2, inertia_axial_kg_m2,
                          t_s):
    """The torque-free motion of an axisymmetric body (I_1 = I_2 = I_t, I_3 = I_a), closed form.

    The body-frame omega precesses about e_3 at Omega = (I_a - I_t) / I_t omega_3
    (Landau & Lifshitz, *Mechanics*, Sec. 36, problem; Sec. 33 for the free symmetric top)::

        omega_1 + i omega_2 = (omega_1 + i omega_2)(0) exp(i Omega t),   omega_3 constant,

    and the attitude is a rotation about the fixed L at |L| / I_t after the body's own
    rotation about e_3 by -Omega t::

        R(t) = Rot(L_inertial, |L| t / I_t) R(0) Rot(e_3, -Omega t).

    Parameters
    ----------
    q0 : (4,) array_like
        ``q_inertial_from_body`` at t = 0, scalar last.
    omega0_body_rad_s : (3,) array_like
        rad/s.
    inertia_transverse_kg_m2, inertia_axial_kg_m2 : float
        I_t = I_1 = I_2 and I_a = I_3, kg m^2.
    t_s : float
        s.

    Returns
    -------
    q : (4,) ndarray
    omega_body_rad_s : (3,) ndarray
    """
    w0 = np.asarray(omega0_body_rad_s, dtype=float)
    inertia = np.array([inertia_transverse_kg_m2, inertia_transverse_kg_m2,
                        inertia_axial_kg_m2])
    big_omega = (inertia_axial_kg_m2 - inertia_transverse_kg_m2) / inertia_transverse_kg_m2 \
        * w0[2]
    c, s = math.cos(big_omega * t_s), math.sin(big_omega * t_s)
    w = np.array([c * w0[0] - s * w0[1], s * w0[0] + c * w0[1], w0[2]])
    L_i = to_inertial(q0, inertia * w0)
    L_norm = float(np.linalg.norm(L_i))
    q_space = (quat_from_axis_angle(L_i, L_norm * t_s / inertia_transverse_kg_m2)
               if L_norm > 0.0 else np.array([0.0, 0.0, 0.0, 1.0]))
    q_body = quat_from_axis_angle([0.0, 0.0, 1.0], -big_omega * t_s)
    q = quat_multiply(quat_multiply(q_space, np.asarray(q0, dtype=float)), q_body)
    return q / np.linalg.norm(q), w


def _jacobi_parameters(omega0_body_rad_s, inertia_kg_m2):
    # Landau & Lifshitz Sec. 37 in the labelling where L^2 > 2 E I_2 (their Sec. 37 formulas): for
    # L^2 < 2 E I_2 axes 1 and 3 swap (their remark after them). The swapped labels
    # are a reflection, under which Euler's equations change sign, and so do the closed
    # forms' derivatives once I_1 > I_3: the same formulas hold, nothing to undo.
    inertia = np.asarray(inertia_kg_m2, dtype=float)
    w = np.asarray(omega0_body_rad_s, dtype=float)
    if not (inertia[0] < inertia[1] < inertia[2]):
        raise ValueError(f"inertia_kg_m2 = {inertia.tolist()}; the elliptic solution needs "
                         "I_1 < I_2 < I_3 (axisymmetric bodies: axisymmetric_solution)")
    L2 = float(np.sum((inertia * w) ** 2))
    two_E = float(np.sum(inertia * w * w))
    swap = L2 < two_E * inertia[1]
    if swap:
        inertia, w = inertia[::-1], w[::-1]
    I1, I2, I3 = inertia
    a = np.sqrt(np.array([(two_E * I3 - L2) / (I1 * (I3 - I1)),
                          (two_E * I3 - L2) / (I2 * (I3 - I2)),
                          (L2 - two_E * I1) / (I3 * (I3 - I1))]))
    rate_1_s = math.sqrt((I3 - I2) * (L2 - two_E * I1) / (I1 * I2 * I3))
    m = (I2 - I1) * (two_E * I3 - L2) / ((I3 - I2) * (L2 - two_E * I1))
    sign = 1.0 if w[2] >= 0.0 else -1.0
    u0 = float(special.ellipkinc(math.atan2(sign * w[1] / a[1], w[0] / a[0]), m))
    return swap, a, rate_1_s, m, sign, u0


def asymmetric_omega_body_rad_s(omega0_body_rad_s, inertia_kg_m2, t_s):
    """Body-frame omega of a torque-free asymmetric top at ``t_s``: Jacobi's solution.

    Landau & Lifshitz, *Mechanics*, 3rd ed., Sec. 37, for I_1 < I_2 < I_3
    and L^2 > 2 E I_2 (axes 1 and 3 swap below)::

        omega_1 = a_1 cn(u, m),  omega_2 = s a_2 sn(u, m),  omega_3 = s a_3 dn(u, m),
        u = lambda t + u_0,  lambda = sqrt((I_3 - I_2)(L^2 - 2 E I_1) / (I_1 I_2 I_3)),
        m = k^2 = (I_2 - I_1)(2 E I_3 - L^2) / ((I_3 - I_2)(L^2 - 2 E I_1)),

    with a_1^2 = (2 E I_3 - L^2) / (I_1 (I_3 - I_1)), a_2^2 = (2 E I_3 - L^2) /
    (I_2 (I_3 - I_2)), a_3^2 = (L^2 - 2 E I_1) / (I_3 (I_3 - I_1)), s = sign(omega_3(0)) and
    u_0 = F(atan2(s omega_2 / a_2, omega_1 / a_1), m) placing the initial state on the
    curve (L&L take u_0 = 0). The period of omega is 4 K(m) / lambda (:func:`omega_period_s`).

    Parameters
    ----------
    omega0_body_rad_s : (3,) array_like
        rad/s, in principal axes.
    inertia_kg_m2 : (3,) array_like
        Principal moments, I_1 < I_2 < I_3, kg m^2.
    t_s : float or (N,) array_like
        s.

    Returns
    -------
    (3,) or (3, N) ndarray
        rad/s.

    Notes
    -----
    Not on the separatrix L^2 = 2 E I_2 itself (m = 1, infinite period).
    """
    swap, a, rate_1_s, m, sign, u0 = _jacobi_parameters(omega0_body_rad_s, inertia_kg_m2)
    sn, cn, dn, _ = special.ellipj(rate_1_s * np.asarray(t_s, dtype=float) + u0, m)
    w = np.array([a[0] * cn, sign * a[1] * sn, sign * a[2] * dn])
    return w[::-1] if swap else w


def omega_period_s(omega0_body_rad_s, inertia_kg_m2):
    """The period of the body-frame omega of a torque-free asymmetric top, s: 4 K(m) / lambda.

    Landau & Lifshitz Sec. 37 (symbols as in :func:`asymmetric_omega_body_rad_s`).
    Near the intermediate axis the component along it reverses every half period: the
    Dzhanibekov flip.
    """
    _, _, rate_1_s, m, _, _ = _jacobi_parameters(omega0_body_rad_s, inertia_kg_m2)
    return 4.0 * float(special.ellipk(m)) / rate_1_s


# --- Random attitudes and spins (Monte Carlo) --------------------------------------------------

def random_attitude(rng, size=None):
    """Unit quaternions uniformly distributed over SO(3) (Haar measure).

    Shoemake (1992), "Uniform random rotations", *Graphics Gems III*, pp. 124-132: with u_1,
    u_2, u_3 uniform on [0, 1), ``[sqrt(1 - u_1) sin(2 pi u_2), sqrt(1 - u_1) cos(2 pi u_2),
    sqrt(u_1) sin(2 pi u_3), sqrt(u_1) cos(2 pi u_3)]`` is uniform on the unit 3-sphere, and
    so its rotation is uniform over SO(3).

    Parameters
    ----------
    rng : numpy.random.Generator
    size : None or int
        None: one (4,) quaternion; n: an (n, 4) array.

    Returns
    -------
    (4,) or (n, 4) ndarray
        Scalar last.
    """
    u = rng.random((1 if size is None else size, 3))
    a, b = np.sqrt(1.0 - u[:, 0]), np.sqrt(u[:, 0])
    t2, t3 = 2.0 * math.pi * u[:, 1], 2.0 * math.pi * u[:, 2]
    q = np.stack([a * np.sin(t2), a * np.cos(t2), b * np.sin(t3), b * np.cos(t3)], axis=1)
    return q[0] if size is None else q


def random_spin_body_rad_s(rng, rate_rad_s, size=None):
    """Angular velocities of isotropic direction and a given rate distribution, rad/s.

    Parameters
    ----------
    rng : numpy.random.Generator
    rate_rad_s : float, (2,) tuple or callable
        The rate |omega|: fixed, uniform on ``(low, high)``, or drawn by ``rate_rad_s(rng)``.
    size : None or int
        None: one (3,) vector; n: an (n, 3) array.

    Returns
    -------
    (3,) or (n, 3) ndarray
        Directions uniform on the sphere (normalised Gaussian triples: Muller 1959, Commun.
        ACM 2(4):19).
    """
    n = 1 if size is None else size
    d = rng.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    if callable(rate_rad_s):
        rate = np.array([float(rate_rad_s(rng)) for _ in range(n)])
    elif np.ndim(rate_rad_s) == 1:
        low, high = rate_rad_s
        rate = rng.uniform(low, high, n)
    else:
        rate = np.full(n, float(rate_rad_s))
    w = d * rate[:, None]
    return w[0] if size is None else w
