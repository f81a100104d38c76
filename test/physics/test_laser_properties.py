"""Properties of the laser-recoil model, checked against its definition, and its reference values.

The area matrix is defined by the physics of Liedahl et al. (2013): each lit element dA
(outward normal n, n . k < 0) recoils along -n with impulse proportional to I |n . k| dA. The
tests build that sum or integral directly and compare it with ``Cm I G k``.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from laser_station.physics.constants import N_PER_W_PER_DYNE_PER_W, W_M2_PER_W_CM2
from laser_station.physics.laser import (
    Shape,
    area_matrix,
    area_matrix_cube_m2,
    area_matrix_plate_m2,
    area_matrix_sphere_m2,
    average_intensity_from_pulses_W_m2,
    equivalent_cube_side_m,
    laser_acceleration_m_s2,
    laser_force_N,
    mean_projected_area_m2,
    thesis_sphere_coefficient_m2_kg,
)

METER = 1.0
CM = 0.01 * METER
PROPS = settings(deadline=None, max_examples=100)
CM_N_PER_W = 2.0 * N_PER_W_PER_DYNE_PER_W  # 2 dyne/W (Karampudi 2019, Fig. 3.4)
INTENSITY_W_M2 = 50.0 * W_M2_PER_W_CM2  # 50 W/cm^2 (Karampudi 2019, Sec. 3.3)


@pytest.fixture(autouse=True, scope="module")
def _raise_on_floating_point_errors():
    # Underflow is ignored: it is benign and scipy triggers it internally.
    with np.errstate(divide="raise", over="raise", invalid="raise", under="ignore"):
        yield


def _unit(theta, phi):
    return np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi),
                     math.cos(theta)])


def _rotation(q):
    """Rotation matrix of a (non-normalised) quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


direction = dict(theta=st.floats(0.0, math.pi), phi=st.floats(-math.pi, math.pi))
quaternion = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1)


def _parallel(a, b):
    return np.linalg.norm(np.cross(a, b)) <= 1e-12 * np.linalg.norm(a) * np.linalg.norm(b)


# --- Force against the physical definition ------------------------------------------------------


def _sphere_recoil_by_quadrature(radius_m, k, n_mu=64, n_phi=128):
    """integral over the lit hemisphere of |n . k| (-n) dA and of n n^T dA."""
    # Orthonormal (e1, e2, k); lit side n . k = -mu < 0, mu in (0, 1]: Gauss-Legendre in mu,
    # uniform in azimuth (exact for these low-degree integrands).
    e1 = np.cross(k, [1.0, 0.0, 0.0] if abs(k[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(k, e1)
    x, w = np.polynomial.legendre.leggauss(n_mu)
    mu, w_mu = 0.5 * (x + 1.0), 0.5 * w
    az = np.linspace(0.0, 2.0 * math.pi, n_phi, endpoint=False)
    M, A = np.meshgrid(mu, az, indexing="ij")
    s = np.sqrt(1.0 - M * M)
    n = (s * np.cos(A))[None] * e1[:, None, None] + (s * np.sin(A))[None] * e2[:, None, None] \
        - M[None] * k[:, None, None]  # outward normals of the lit side
    weight = w_mu[:, None] * (2.0 * math.pi / n_phi) * radius_m**2
    recoil = np.sum(weight * M * (-n), axis=(1, 2))  # |n . k| = mu
    nnT = np.einsum("iab,jab,ab->ij", n, n, weight)
    return recoil, nnT


@PROPS
@given(radius=st.floats(1.0 * CM, 1.0 * METER), **direction)
def test_sphere_area_matrix_equals_the_lit_hemisphere_integral(radius, theta, phi):
    k = _unit(theta, phi)
    recoil, G_num = _sphere_recoil_by_quadrature(radius, k)
    G = area_matrix_sphere_m2(radius)
    np.testing.assert_allclose(G_num, G, rtol=0.0, atol=1e-12 * radius**2)
    np.testing.assert_allclose(recoil, G @ k, rtol=0.0, atol=1e-12 * radius**2)


@PROPS
@given(side=st.floats(1.0 * CM, 1.0 * METER), q=quaternion, **direction)
def test_cube_recoil_summed_over_lit_faces_is_s2_k_for_any_attitude(side, q, theta, phi):
    R_body_from_eci = _rotation(q)
    k = _unit(theta, phi)
    normals = np.concatenate([R_body_from_eci, -R_body_from_eci])  # rows: +-b_j in eci
    lit = normals @ k < 0.0
    recoil = sum(side**2 * abs(n @ k) * (-n) for n in normals[lit])
    G = area_matrix_cube_m2(side, R_body_from_eci)
    np.testing.assert_allclose(recoil, G @ k, rtol=0.0, atol=1e-12 * side**2)
    F = laser_force_N(CM_N_PER_W, INTENSITY_W_M2, G, k)
    assert _parallel(F, k) and F @ k > 0.0


@PROPS
@given(area=st.floats(1e-4, 1.0), **direction,
       theta_n=st.floats(0.0, math.pi), phi_n=st.floats(-math.pi, math.pi))
def test_plate_recoil_is_along_its_normal_and_away_from_the_station(area, theta, phi, theta_n,
                                                                     phi_n):
    k, n = _unit(theta, phi), _unit(theta_n, phi_n)
    G = area_matrix_plate_m2(area, n)
    F = laser_force_N(CM_N_PER_W, INTENSITY_W_M2, G, k)
    # The lit face is the one with n_lit . k < 0; its recoil is |n . k| A (-n_lit).
    n_lit = n if n @ k < 0.0 else -n
    expected = CM_N_PER_W * INTENSITY_W_M2 * area * abs(n @ k) * (-n_lit)
    np.testing.assert_allclose(F, expected, rtol=0.0, atol=1e-12 * np.linalg.norm(
        CM_N_PER_W * INTENSITY_W_M2 * area))
    if abs(n @ k) > 1e-6:
        assert _parallel(F, n)
        assert F @ k > 0.0


@PROPS
@given(radius=st.floats(1.0 * CM, 1.0 * METER), mass=st.floats(1e-3, 100.0), **direction)
def test_sphere_delta_v_is_along_the_beam(radius, mass, theta, phi):
    k = _unit(theta, phi)
    a = laser_acceleration_m_s2(CM_N_PER_W, INTENSITY_W_M2, area_matrix_sphere_m2(radius), k,
                                mass)
    assert _parallel(a, k) and a @ k > 0.0
    # magnitude (2/3) pi R^2 Cm I / m (Karampudi 2019, Eq. 3.6)
    assert np.linalg.norm(a) == pytest.approx(
        2.0 / 3.0 * math.pi * radius**2 * CM_N_PER_W * INTENSITY_W_M2 / mass, rel=1e-13)


# --- Area matrices -----------------------------------------------------------------------------


@PROPS
@given(size=st.floats(1.0 * CM, 1.0 * METER), q=quaternion,
       theta_n=st.floats(0.0, math.pi), phi_n=st.floats(-math.pi, math.pi))
def test_area_matrices_are_symmetric_positive_semidefinite(size, q, theta_n, phi_n):
    for G in (area_matrix_sphere_m2(size), area_matrix_cube_m2(size, _rotation(q)),
              area_matrix_plate_m2(size**2, _unit(theta_n, phi_n))):
        assert G.shape == (3, 3)
        np.testing.assert_array_equal(G, G.T)
        assert np.min(np.linalg.eigvalsh(G)) >= -1e-15 * size**2
        # trace: the lit surface's area-weighted sum of |n|^2 = lit area
        assert np.trace(G) > 0.0


def test_lit_area_is_the_trace():
    # trace G = integral over the lit surface of n . n dA = lit area: 2 pi R^2 (hemisphere),
    # 3 s^2 (three faces), A (one face).
    assert np.trace(area_matrix_sphere_m2(0.05)) == pytest.approx(2 * math.pi * 0.05**2)
    assert np.trace(area_matrix_cube_m2(0.1)) == pytest.approx(3 * 0.1**2)
    assert np.trace(area_matrix_plate_m2(0.02, [0.0, 3.0, 4.0])) == pytest.approx(0.02)


def test_dispatcher_matches_the_shape_functions():
    np.testing.assert_array_equal(area_matrix("sphere", radius_m=0.05),
                                  area_matrix_sphere_m2(0.05))
    np.testing.assert_array_equal(area_matrix(Shape.CUBE, side_m=0.08),
                                  area_matrix_cube_m2(0.08))
    np.testing.assert_array_equal(area_matrix("plate", plate_area_m2=0.01, normal_eci=[1, 1, 0]),
                                  area_matrix_plate_m2(0.01, [1, 1, 0]))
    with pytest.raises(ValueError, match="radius_m"):
        area_matrix("sphere")
    with pytest.raises(ValueError):
        area_matrix("cone", radius_m=1.0)


# --- Linearity and broadcasting ----------------------------------------------------------------


@PROPS
@given(alpha=st.floats(0.0, 10.0), beta=st.floats(0.0, 10.0), **direction)
def test_force_is_linear_in_coupling_and_intensity(alpha, beta, theta, phi):
    k = _unit(theta, phi)
    G = area_matrix_plate_m2(0.01, [0.3, -0.2, 0.9])
    F = laser_force_N(CM_N_PER_W, INTENSITY_W_M2, G, k)
    F_scaled = laser_force_N(alpha * CM_N_PER_W, beta * INTENSITY_W_M2, G, k)
    np.testing.assert_allclose(F_scaled, alpha * beta * F, rtol=1e-14, atol=1e-300)


def test_force_broadcasts_over_the_trailing_axis():
    rng = np.random.default_rng(3)
    k = rng.normal(size=(3, 5))
    k /= np.linalg.norm(k, axis=0)
    G = area_matrix_plate_m2(0.01, [0.3, -0.2, 0.9])
    cm = rng.uniform(1e-5, 6e-5, size=5)
    F = laser_force_N(cm, INTENSITY_W_M2, G, k)
    assert F.shape == (3, 5)
    assert laser_force_N(CM_N_PER_W, INTENSITY_W_M2, G, k[:, 0]).shape == (3,)
    for i in range(5):
        np.testing.assert_allclose(F[:, i], laser_force_N(cm[i], INTENSITY_W_M2, G, k[:, i]),
                                   rtol=1e-15)
    a = laser_acceleration_m_s2(cm, INTENSITY_W_M2, G, k, 0.1)
    np.testing.assert_allclose(a, F / 0.1, rtol=1e-15)


# --- Pulse train, shapes and the thesis's coefficient ------------------------------------------


@PROPS
@given(tau=st.floats(1e-10, 1e-7), peak=st.floats(1e8, 1e14), rep=st.floats(1.0, 1e4),
       c=st.floats(0.1, 10.0))
def test_average_intensity_is_linear_in_pulse_duration(tau, peak, rep, c):
    i1 = average_intensity_from_pulses_W_m2(tau, peak, rep)
    assert i1 == pytest.approx(tau * peak * rep, rel=1e-15)
    assert average_intensity_from_pulses_W_m2(c * tau, peak, rep) == pytest.approx(c * i1,
                                                                                  rel=1e-14)


def _fibonacci_directions(n):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = math.pi * (1.0 + 5.0**0.5) * i
    s = np.sqrt(1.0 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z])


def test_mean_projected_areas_match_an_average_over_directions():
    u = np.abs(_fibonacci_directions(200_000))
    s, plate = 0.08, 0.01
    # projected area along u: cube s^2 (|ux| + |uy| + |uz|), plate A |uz|
    assert mean_projected_area_m2("cube", side_m=s) == pytest.approx(
        np.mean(s**2 * u.sum(axis=0)), rel=1e-4)
    assert mean_projected_area_m2("plate", plate_area_m2=plate) == pytest.approx(
        np.mean(plate * u[2]), rel=1e-4)
    assert mean_projected_area_m2("sphere", radius_m=0.05) == pytest.approx(math.pi * 0.05**2,
                                                                           rel=1e-15)
    with pytest.raises(ValueError, match="side_m"):
        mean_projected_area_m2("cube", radius_m=0.05)


def test_equivalent_cube_side_for_a_5_cm_sphere():
    # Karampudi (2019), Sec. 3.3.5: a sphere of R = 5 cm and its equal-mass, equal-density cube
    # of side 8.05996 cm (6 printed digits: tolerance 5e-6 cm).
    assert abs(equivalent_cube_side_m(5.0 * CM) - 8.05996 * CM) <= 0.000005 * CM
    assert equivalent_cube_side_m(5.0 * CM) ** 3 == pytest.approx(4 / 3 * math.pi * 0.05**3,
                                                                  rel=1e-14)


def test_thesis_sphere_coefficient_is_0_681_of_the_correct_one():
    # Model page (docs/thesis_model.md): the printed Eq. 3.7/3.16/3.39 coefficient
    # cbrt(9/96) pi R^2 / m is 0.681 times the correct (2/3) pi R^2 / m;
    # cbrt(0.09375) / (2/3) = 0.45428 / 0.66667 = 0.68142.
    r, m = 0.05, 0.1
    correct = area_matrix_sphere_m2(r)[0, 0] / m
    ratio = thesis_sphere_coefficient_m2_kg(r, m) / correct
    assert abs(ratio - 0.68142) <= 0.000005
    assert round(ratio, 3) == 0.681


def test_correct_sphere_coefficient_equals_the_printed_eq_3_6_form():
    # Karampudi (2019), Eq. 3.6: cbrt(pi / (6 rho^2 m)) with rho = m / (4/3 pi R^3) equals
    # (2/3) pi R^2 / m (model page); 0.1 kg, R = 5 cm: rho = 190.99 kg/m^3.
    r, m = 0.05, 0.1
    rho = m / (4.0 / 3.0 * math.pi * r**3)
    assert rho == pytest.approx(190.99, abs=0.005)
    assert np.cbrt(math.pi / (6.0 * rho**2 * m)) == pytest.approx(
        area_matrix_sphere_m2(r)[0, 0] / m, rel=1e-14)
