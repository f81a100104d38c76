"""Rigid-body attitude (physics/attitude.py; issue 22, "Must show": torque-free tumbling).

- conventions: the rotation of a scalar-last quaternion is scipy's, body <-> inertial round
  trips, the product composes rotations, the matrix -> quaternion inverse;
- torque-free, a day of a few deg/s asymmetric tumble keeps the inertial angular momentum and
  the energy to 1e-10 (relative) and the quaternion unit;
- cross-methods: scipy's DOP853 of Euler's equations (body tensor not diagonal), Jacobi's
  elliptic solution (Landau & Lifshitz Sec. 37) in both of its regimes, the closed form of an
  axisymmetric body, a sphere's uniform rotation;
- the intermediate-axis flip (Dzhanibekov) at the elliptic half period, stable major and minor
  axis spins;
- a body torque about a principal axis adds exactly its angular impulse, from rest the angle
  tau t^2 / (2 I);
- random attitudes uniform over SO(3) (Shoemake 1992): mean of R v ~ 0, a body axis' cos(polar
  angle) uniform by Kolmogorov-Smirnov, and the same test rejecting uniform Euler angles.
"""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from laser_station.physics import attitude as att
from laser_station.physics.constants import SECONDS_PER_DAY_s

DEG_S = math.pi / 180.0  # rad/s per deg/s
ROUNDING = 1e-14  # a few ulps of numbers of order 1 after a dozen operations
# A flat irregular fragment: a 10 x 6 x 1 cm aluminium-like plate, 0.16 kg:
# I = m (b^2 + c^2) / 12, ... (a box's moments), kg m^2.
_M, _A, _B, _C = 0.16, 0.10, 0.06, 0.01
PLATE_kg_m2 = _M / 12.0 * np.array([_B**2 + _C**2, _A**2 + _C**2, _A**2 + _B**2])


@pytest.fixture(autouse=True)
def _raise_on_fp_errors():
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)


def rel(a, b):
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b))


def same_rotation(p, q):
    """Distance of two unit quaternions as rotations (q and -q are one rotation)."""
    return min(float(np.abs(p - q).max()), float(np.abs(p + q).max()))


# --- Conventions ---------------------------------------------------------------------------------

def test_rotation_matrix_is_scipys_and_round_trips():
    rng = np.random.default_rng(7)
    for q in att.random_attitude(rng, 200):
        R = att.rotation_matrix(q)
        assert np.abs(R - Rotation.from_quat(q).as_matrix()).max() < ROUNDING
        assert np.abs(R @ R.T - np.eye(3)).max() < ROUNDING and np.linalg.det(R) > 0.0
        v = rng.standard_normal(3)
        assert rel(att.to_body(q, att.to_inertial(q, v)), v) < ROUNDING
        assert same_rotation(att.quat_from_rotation_matrix(R), q) < ROUNDING
        p = att.random_attitude(rng)
        assert np.abs(att.rotation_matrix(att.quat_multiply(p, q))
                      - att.rotation_matrix(p) @ R).max() < ROUNDING
        assert np.abs(att.rotation_matrix(att.quat_conjugate(q)) - R.T).max() < ROUNDING


def test_axis_angle_turns_the_right_way():
    # A right-handed quarter turn about z takes the body x axis to inertial y.
    q = att.quat_from_axis_angle([0.0, 0.0, 2.0], 0.5 * math.pi)
    assert np.abs(att.to_inertial(q, [1.0, 0.0, 0.0]) - [0.0, 1.0, 0.0]).max() < 1e-15


def test_principal_axes_of_a_rotated_tensor_and_bad_inertia():
    R = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    moments, q_bp = att.principal_axes(R @ np.diag(PLATE_kg_m2) @ R.T)
    assert rel(moments, np.sort(PLATE_kg_m2)) < 1e-12
    P = att.rotation_matrix(q_bp)
    assert rel(P.T @ R @ np.diag(PLATE_kg_m2) @ R.T @ P, np.diag(moments)) < 1e-12
    for bad in ([1.0, 1.0, 3.0], [1.0, -1.0, 1.0], [[1, 2, 0], [0, 1, 0], [0, 0, 1]]):
        with pytest.raises(ValueError):
            att.principal_axes(bad)


# --- Torque-free: conservation over a day --------------------------------------------------------

@pytest.mark.parametrize("rate_deg_s", [1.0, 5.0, 10.0])
def test_a_day_of_tumbling_conserves_L_and_E(rate_deg_s):
    rng = np.random.default_rng(22)
    q0 = att.random_attitude(rng)
    w0 = att.random_spin_body_rad_s(rng, rate_deg_s * DEG_S)
    L0 = att.angular_momentum_inertial_kg_m2_s(q0, w0, PLATE_kg_m2)
    E0 = att.rotational_energy_J(w0, PLATE_kg_m2)
    q, w = q0, w0
    w_spread = []
    for _ in range(24):  # every hour of the day
        q, w = att.propagate_attitude(q, w, PLATE_kg_m2, SECONDS_PER_DAY_s / 24)
        assert rel(att.angular_momentum_inertial_kg_m2_s(q, w, PLATE_kg_m2), L0) < 1e-10
        assert abs(att.rotational_energy_J(w, PLATE_kg_m2) / E0 - 1.0) < 1e-10
        assert abs(np.linalg.norm(q) - 1.0) < 1e-15
        w_spread.append(w)
    # The tumble is no fixed point: the body-frame omega wanders over the day.
    assert np.ptp(np.array(w_spread), axis=0).max() > 0.1 * rate_deg_s * DEG_S


def test_the_energy_error_is_sixth_order_in_the_step():
    # Yoshida's composition of a symmetric step: halving the step divides the (bounded) energy
    # error by 2^6 = 64; a broken stage weight leaves a second-order method (a factor 4).
    q0 = att.random_attitude(np.random.default_rng(23))
    w0 = np.array([3.0, -4.0, 5.0]) * DEG_S
    E0 = att.rotational_energy_J(w0, PLATE_kg_m2)
    err = []
    for angle_rad in (0.4, 0.2):
        q, w, worst = q0, w0, 0.0
        for _ in range(12):
            q, w = att.propagate_attitude(q, w, PLATE_kg_m2, 300.0, step_angle_rad=angle_rad)
            worst = max(worst, abs(att.rotational_energy_J(w, PLATE_kg_m2) / E0 - 1.0))
        err.append(worst)
    assert 32.0 < err[0] / err[1] < 128.0, err


def test_bad_durations_and_inertias_are_refused():
    with pytest.raises(ValueError, match="dt_s"):
        att.propagate_attitude([0, 0, 0, 1], [0, 0, 1], PLATE_kg_m2, -1.0)
    with pytest.raises(ValueError, match="I_1 < I_2 < I_3"):
        att.omega_period_s([0, 1, 0], [2.0, 2.0, 3.0])
    q, w = att.propagate_attitude([0, 0, 0, 2.0], [0, 0, 1], PLATE_kg_m2, 0.0)
    assert np.array_equal(q, [0, 0, 0, 1.0]) and np.array_equal(w, [0, 0, 1.0])


def test_against_dop853_with_a_full_tensor():
    R = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    inertia = R @ np.diag(PLATE_kg_m2) @ R.T
    q0 = att.random_attitude(np.random.default_rng(3))
    w0 = np.array([3.0, -4.0, 5.0]) * DEG_S
    T_s = 600.0
    sol = solve_ivp(att.attitude_rhs, (0.0, T_s), np.concatenate([q0, w0]), method="DOP853",
                    rtol=1e-12, atol=1e-14, args=(inertia,))
    q, w = att.propagate_attitude(q0, w0, inertia, T_s)
    # Over 600 s (some 30 turns) the two stay within 1e-9 rad/s and 1e-8 in q; a wrong sign
    # of the cross product or a transposed rotation is off at the first turn.
    assert np.abs(w - sol.y[4:, -1]).max() < 1e-9
    assert same_rotation(q, sol.y[:4, -1] / np.linalg.norm(sol.y[:4, -1])) < 1e-8


@pytest.mark.parametrize("w0_deg_s", [[3.0, 4.0, 5.0],      # L^2 > 2 E I_2: about axis 3
                                      [5.0, 0.3, 0.5],      # L^2 < 2 E I_2: about axis 1
                                      [-2.0, 1.0, -6.0]])
def test_against_jacobis_elliptic_solution(w0_deg_s):
    w0 = np.array(w0_deg_s) * DEG_S
    q = att.random_attitude(np.random.default_rng(5))
    w, t_s = w0, 0.0
    for _ in range(40):
        q, w = att.propagate_attitude(q, w, PLATE_kg_m2, 25.0)
        t_s += 25.0
        want = att.asymmetric_omega_body_rad_s(w0, PLATE_kg_m2, t_s)
        assert np.abs(w - want).max() < 1e-9 * np.linalg.norm(w0)


def test_axisymmetric_closed_form():
    inertia = np.array([2.0e-4, 2.0e-4, 3.5e-4])  # a squat cylinder, kg m^2
    q0 = att.random_attitude(np.random.default_rng(11))
    w0 = np.array([2.0, -1.0, 6.0]) * DEG_S
    q, w, t_s = q0, w0, 0.0
    for _ in range(20):
        q, w = att.propagate_attitude(q, w, inertia, 50.0)
        t_s += 50.0
        q_want, w_want = att.axisymmetric_solution(q0, w0, inertia[0], inertia[2], t_s)
        # Exact by construction (the split remainder vanishes for I_1 = I_2): rounding only.
        assert np.abs(w - w_want).max() < 1e-13
        assert same_rotation(q, q_want) < 1e-12
    # The body-frame omega has precessed: (I3 - I1) / I1 omega_3 t is radians, not zero.
    assert abs(w[0] - w0[0]) > 1e-2 * DEG_S


def test_a_sphere_keeps_omega_in_both_frames():
    q0 = att.random_attitude(np.random.default_rng(13))
    w0 = np.array([1.0, 7.0, -4.0]) * DEG_S
    w_inertial = att.to_inertial(q0, w0)
    T_s = 1000.0
    q, w = att.propagate_attitude(q0, w0, [1e-3, 1e-3, 1e-3], T_s)
    assert np.abs(w - w0).max() < 1e-15
    assert rel(att.to_inertial(q, w), w_inertial) < 1e-13
    # and the attitude is a uniform rotation about the fixed omega by |omega| t
    q_want = att.quat_multiply(att.quat_from_axis_angle(w_inertial, np.linalg.norm(w0) * T_s),
                               q0)
    assert same_rotation(q, q_want) < 1e-11


# --- Stability of the principal spins: the Dzhanibekov flip --------------------------------------

def _series(axis, small_rad_s, T_s, dt_s):
    w0 = np.full(3, small_rad_s)
    w0[axis] = 5.0 * DEG_S
    q, w = np.array([0.0, 0.0, 0.0, 1.0]), w0
    out = [w0]
    for _ in range(int(T_s / dt_s)):
        q, w = att.propagate_attitude(q, w, PLATE_kg_m2, dt_s)
        out.append(w)
    return w0, np.array(out)


def test_intermediate_axis_spin_flips_at_the_elliptic_half_period():
    w0, ws = _series(1, 1e-3 * DEG_S, 3000.0, 0.5)
    w2 = ws[:, 1]
    i = np.nonzero(np.sign(w2[1:]) != np.sign(w2[:-1]))[0]
    # The sign change's time, linear between samples.
    t_flip = 0.5 * (i + w2[i] / (w2[i] - w2[i + 1]))
    half_period_s = 0.5 * att.omega_period_s(w0, PLATE_kg_m2)
    assert 3 <= len(t_flip) == int((3000.0 - t_flip[0]) // half_period_s) + 1
    assert np.abs(np.diff(t_flip) / half_period_s - 1.0).max() < 1e-4
    # each flip reverses the spin almost completely
    assert w2.min() < -0.99 * w0[1] and w2.max() > 0.99 * w0[1]


@pytest.mark.parametrize("axis", [0, 2])
def test_major_and_minor_axis_spins_are_stable(axis):
    w0, ws = _series(axis, 1e-3 * DEG_S, 3000.0, 5.0)
    assert np.all(np.sign(ws[:, axis]) == 1.0)
    others = np.delete(ws, axis, axis=1)
    # The small components oscillate with amplitudes of the order of the perturbation.
    assert np.abs(others).max() < 20 * 1e-3 * DEG_S


# --- Torques -------------------------------------------------------------------------------------

@pytest.mark.parametrize("axis", [0, 1, 2])
def test_a_constant_torque_adds_exactly_its_angular_impulse(axis):
    tau_N_m, t_s = 2e-7, 120.0
    w0, torque = np.zeros(3), np.zeros(3)
    w0[axis], torque[axis] = 3.0 * DEG_S, tau_N_m
    q0 = att.random_attitude(np.random.default_rng(17))
    q, w = att.propagate_attitude(q0, w0, PLATE_kg_m2, t_s, torque=torque)
    # Exact up to the rounding of some 10^4 kicks' sum: 1e-13 of the final rate.
    assert abs(w[axis] / (w0[axis] + tau_N_m * t_s / PLATE_kg_m2[axis]) - 1.0) < 1e-12
    assert np.abs(np.delete(w, axis)).max() == 0.0
    # The angle: omega_0 t + tau t^2 / (2 I) about the fixed axis.
    angle_rad = w0[axis] * t_s + 0.5 * tau_N_m * t_s**2 / PLATE_kg_m2[axis]
    q_want = att.quat_multiply(q0, att.quat_from_axis_angle(np.eye(3)[axis], angle_rad))
    assert same_rotation(q, q_want) < 1e-12
    assert abs(np.linalg.norm(q) - 1.0) < 1e-15


def test_a_callable_torque_runs_the_same_steps_and_a_time_dependent_one():
    q0 = att.random_attitude(np.random.default_rng(19))
    w0 = np.array([2.0, -3.0, 1.0]) * DEG_S
    tau = np.array([1e-7, -2e-7, 5e-8])
    # Constant torque: the Python steps (callable) equal the compiled ones.
    q_a, w_a = att.propagate_attitude(q0, w0, PLATE_kg_m2, 30.0, torque=tau)
    q_b, w_b = att.propagate_attitude(q0, w0, PLATE_kg_m2, 30.0, torque=lambda t, q: tau)
    assert np.abs(w_a - w_b).max() < 1e-17 and np.abs(q_a - q_b).max() < 1e-15
    # tau_3 cos(nu t) about the major axis from rest: omega_3 = tau_3 sin(nu t) / (nu I_3).
    nu_rad_s, tau3_N_m, t_s = 0.2, 1e-6, 17.0
    q, w = att.propagate_attitude(
        q0, np.zeros(3), PLATE_kg_m2, t_s,
        torque=lambda t, q: np.array([0.0, 0.0, tau3_N_m * math.cos(nu_rad_s * t)]))
    want = tau3_N_m * math.sin(nu_rad_s * t_s) / (nu_rad_s * PLATE_kg_m2[2])
    assert abs(w[2] / want - 1.0) < 1e-9 and np.abs(w[:2]).max() == 0.0


# --- Random attitudes and spins ------------------------------------------------------------------

def test_random_attitudes_are_uniform_over_so3():
    rng = np.random.default_rng(2026)
    n = 20000
    qs = att.random_attitude(rng, n)
    assert np.abs(np.linalg.norm(qs, axis=1) - 1.0).max() < 1e-15
    Rs = Rotation.from_quat(qs).as_matrix()
    v = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    # Each component of R v has variance 1/3 under the Haar measure: the mean is within 5 sigma.
    assert np.abs((Rs @ v).mean(axis=0)).max() < 5.0 / math.sqrt(3.0 * n)
    for axis in range(3):  # a body axis' cos(polar angle) is uniform on [-1, 1]
        assert stats.kstest(Rs[:, 2, axis], "uniform", args=(-1.0, 2.0)).pvalue > 1e-3


def test_the_uniformity_test_rejects_uniform_euler_angles():
    # Detector: Euler angles drawn uniformly are the classic non-uniform sampler.
    rng = np.random.default_rng(2026)
    angles = rng.uniform([0.0, 0.0, 0.0], [2 * math.pi, math.pi, 2 * math.pi], (20000, 3))
    Rs = Rotation.from_euler("ZXZ", angles).as_matrix()
    assert stats.kstest(Rs[:, 2, 2], "uniform", args=(-1.0, 2.0)).pvalue < 1e-6


def test_random_spins_have_the_rate_distribution_and_isotropic_axes():
    rng = np.random.default_rng(99)
    n = 5000
    fixed = att.random_spin_body_rad_s(rng, 5.0 * DEG_S, n)
    assert np.abs(np.linalg.norm(fixed, axis=1) / (5.0 * DEG_S) - 1.0).max() < 1e-14
    d = fixed / np.linalg.norm(fixed, axis=1, keepdims=True)
    assert np.abs(d.mean(axis=0)).max() < 5.0 / math.sqrt(3.0 * n)
    assert stats.kstest(d[:, 2], "uniform", args=(-1.0, 2.0)).pvalue > 1e-3
    lo, hi = 1.0 * DEG_S, 10.0 * DEG_S
    rates = np.linalg.norm(att.random_spin_body_rad_s(rng, (lo, hi), n), axis=1)
    assert stats.kstest(rates, "uniform", args=(lo, hi - lo)).pvalue > 1e-3
    drawn = att.random_spin_body_rad_s(rng, lambda g: g.lognormal(-3.0, 0.5), n)
    assert stats.kstest(np.linalg.norm(drawn, axis=1), "lognorm",
                        args=(0.5, 0.0, math.exp(-3.0))).pvalue > 1e-3
    assert att.random_spin_body_rad_s(rng, 1.0).shape == (3,)
    assert att.random_attitude(rng).shape == (4,)
