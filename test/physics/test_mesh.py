"""Facet meshes (issue 22, first part): the facet sum of one pulse against the analytic area
matrices of laser.py, the isotropic plate, torques, mass properties against closed forms.

The model (Liedahl et al. 2013; Karampudi 2019, Eq. 3.4/3.5): every lit facet takes the local
fluence ``phi |n . k|`` and recoils along its inward normal, so with a constant Cm the impulse
is ``Cm phi G k``. The sphere is the icosphere of level 5 (20,480 facets): its lit half has
``G = (S/6) I`` exactly (central and icosahedral symmetry), so its error against
``(2/3) pi R^2`` is its area deficit, -2.99e-4, a third of the 1e-3 the issue asks for; level 4
(-1.19e-3) would not do.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial import ConvexHull

from laser_station.physics import mesh as fm
from laser_station.physics.ablation import MATERIALS, coupling_coefficient_N_s_J
from laser_station.physics.constants import N_PER_W_PER_DYNE_PER_W
from laser_station.physics.laser import (
    area_matrix_cube_m2,
    area_matrix_plate_m2,
    area_matrix_sphere_m2,
)

CM_N_S_J = 2.0 * N_PER_W_PER_DYNE_PER_W  # 2 dyne/W (Karampudi 2019, Fig. 3.4)
PHI_J_M2 = 7.7837e4  # 7.78 J/cm^2: case A of docs/laser_model.md's budget (1000 km overhead)
RADIUS_m = 0.05  # the thesis's sphere, R = 5 cm (Karampudi 2019, Sec. 3)
SIDE_m = 0.0806  # about its equal-volume cube (8.06 cm, Karampudi 2019, Sec. 3.3.5)
AL_DENSITY_kg_m3 = MATERIALS["aluminium"].density_kg_m3
IR = MATERIALS["aluminium"].regime("1064nm_5ns")
LEVEL = 5
PROPS = settings(deadline=None, max_examples=40)


@pytest.fixture(autouse=True, scope="module")
def _raise_on_floating_point_errors():
    with np.errstate(divide="raise", over="raise", invalid="raise", under="ignore"):
        yield


@pytest.fixture(scope="module")
def sphere():
    return fm.icosphere_mesh(RADIUS_m, LEVEL)


def _rotations(rng, n):
    """n rotation matrices R_body_from_eci, uniform on SO(3) (normalised Gaussian quaternions;
    Shoemake 1992, Graphics Gems III)."""
    q = rng.normal(size=(4, n))
    w, x, y, z = q / np.linalg.norm(q, axis=0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def _attitudes(seed=22, n=20):
    """Axis-aligned attitudes (identity and quarter turns) and n random ones."""
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    return np.concatenate([np.stack([np.eye(3), quarter, tilt, tilt @ quarter]),
                           _rotations(np.random.default_rng(seed), n)])


K_ECI = np.array([0.48, -0.6, 0.64])  # a beam direction, station to target (unit)
K_AXES = [np.array(k, dtype=float) for k in ((0, 0, 1), (1, 0, 0), (0, -1, 0))]
K_EDGE = [np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0), np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)]


def _impulse_eci(mesh, R, k_eci, cm=CM_N_S_J, **kw):
    """The pulse's impulse in eci on a mesh at attitude R = R_body_from_eci."""
    pulse = fm.pulse_impulse(mesh, PHI_J_M2, R @ k_eci, cm, **kw)
    return R.T @ pulse.impulse_body_N_s, R.T @ pulse.angular_impulse_body_N_m_s


def _random_convex_mesh(seed, n=40):
    """The hull of n random points, triangles turned outward: a convex body with no symmetry."""
    pts = np.random.default_rng(seed).normal(size=(n, 3)) * [0.3, 0.2, 0.1]
    hull = ConvexHull(pts)
    tri = hull.simplices.copy()
    a, b, c = (pts[tri[:, i]] for i in range(3))
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), a - pts[hull.vertices].mean(0)) < 0
    tri[inward] = tri[inward][:, ::-1]
    return fm.Mesh(pts, tri)


def _dumbbell(big_m=1.0, small_m=0.5, gap_m=3.0):
    """Two cubes on the body x axis, centres at -gap/2 and +gap/2: not convex."""
    a, b = fm.cube_mesh(big_m), fm.cube_mesh(small_m)
    shift = np.array([0.5 * gap_m, 0.0, 0.0])
    return fm.Mesh(np.concatenate([a.vertices_body_m - shift, b.vertices_body_m + shift]),
                  np.concatenate([a.triangles, b.triangles + len(a.vertices_body_m)]))


# --- the facet sum against the analytic area matrices ----------------------------------------

def test_icosphere_area_deficit_is_the_documented_one(sphere):
    """The docstring's level-5 deficit, and the factor 4 per level of an h^2 error."""
    deficit = {lv: fm.icosphere_mesh(1.0, lv).surface_area_m2 / (4 * math.pi) - 1
               for lv in (3, 4)}
    deficit[LEVEL] = sphere.surface_area_m2 / (4 * math.pi * RADIUS_m ** 2) - 1
    assert deficit[LEVEL] == pytest.approx(-2.990e-4, rel=1e-3)
    assert deficit[4] == pytest.approx(-1.195e-3, rel=1e-3)
    for lv in (3, 4):
        assert deficit[lv] / deficit[lv + 1] == pytest.approx(4.0, rel=0.01)


@pytest.mark.parametrize("R", _attitudes(), ids=lambda _: "")
def test_sphere_mesh_impulse_is_the_area_matrix(sphere, R):
    """Within 1e-3 of Cm phi (2/3) pi R^2 k, and exactly (S/6) along k (the docstring's claim),
    at axis-aligned and 20 random attitudes."""
    j, _ = _impulse_eci(sphere, R, K_ECI)
    analytic = CM_N_S_J * PHI_J_M2 * area_matrix_sphere_m2(RADIUS_m) @ K_ECI
    assert j == pytest.approx(analytic, rel=1e-3, abs=1e-3 * np.linalg.norm(analytic))
    exact = CM_N_S_J * PHI_J_M2 * sphere.surface_area_m2 / 6.0 * K_ECI
    assert j == pytest.approx(exact, rel=1e-12, abs=1e-12 * np.linalg.norm(exact))


@pytest.mark.parametrize("k", K_AXES + K_EDGE + [K_ECI], ids=str)
def test_cube_mesh_impulse_is_the_area_matrix(k):
    """Cm phi s^2 k at every attitude, exactly: face-on, edge-on, corner-on and tumbled."""
    cube = fm.cube_mesh(SIDE_m)
    analytic = CM_N_S_J * PHI_J_M2 * area_matrix_cube_m2(SIDE_m) @ k
    for R in _attitudes(seed=7):
        j, _ = _impulse_eci(cube, R, k)
        assert j == pytest.approx(analytic, rel=1e-12, abs=1e-12 * np.linalg.norm(analytic))


@pytest.mark.parametrize("R", _attitudes(seed=3), ids=lambda _: "")
def test_plate_mesh_impulse_is_the_area_matrix(R):
    """Cm phi A (n . k) n along the normal, whichever face is lit (laser.area_matrix_plate_m2)."""
    area = SIDE_m ** 2
    plate = fm.plate_mesh(area)
    normal_eci = R.T @ np.array([0.0, 0.0, 1.0])
    for k in K_AXES + [K_ECI, -K_ECI]:
        j, _ = _impulse_eci(plate, R, k)
        analytic = CM_N_S_J * PHI_J_M2 * area_matrix_plate_m2(area, normal_eci) @ k
        scale = CM_N_S_J * PHI_J_M2 * area
        assert j == pytest.approx(analytic, rel=1e-12, abs=1e-12 * scale)


def test_tumbling_plate_takes_a_third_of_its_face_on_impulse():
    """Mean of J . k over 10,000 isotropic attitudes = (1/3) Cm phi A (the mean of cos^2).

    J . k = Cm phi A cos^2(theta), |cos theta| uniform on [0, 1] for isotropic attitudes:
    mean 1/3, variance 1/5 - 1/9 = 4/45, so the standard error of the mean of 10,000 is
    0.298 / 100 = 3.0e-3 (of the face-on impulse). 4 standard errors: a false alarm 6e-5 of
    the time for a new seed, while the intercepted-energy law (mean |cos| = 1/2) lies 56
    standard errors away and the law cos^3 (1/4) 28.
    """
    n = 10_000
    area = SIDE_m ** 2
    R = _rotations(np.random.default_rng(2022), n)
    k_body = np.einsum("nij,j->in", R, np.array([0.0, 0.0, 1.0]))
    pulse = fm.pulse_impulse(fm.plate_mesh(area), PHI_J_M2, k_body, CM_N_S_J)
    face_on = CM_N_S_J * PHI_J_M2 * area
    along = np.einsum("in,in->n", pulse.impulse_body_N_s, k_body) / face_on
    se = along.std(ddof=1) / math.sqrt(n)
    assert se == pytest.approx(math.sqrt(4.0 / 45.0) / math.sqrt(n), rel=0.05)
    assert abs(along.mean() - 1.0 / 3.0) < 4.0 * se
    assert abs(0.5 - 1.0 / 3.0) > 40 * se  # the test tells cos^2 from |cos|


def test_cube_face_on_takes_the_impulse_of_one_face():
    """Face-on, a cube is its front face: the plate of area s^2 at normal incidence, also with
    the fluence-dependent coupling (the same local fluence on the same area)."""
    def cm(phi):
        return coupling_coefficient_N_s_J(phi, IR)

    k = np.array([0.0, 0.0, 1.0])
    cube, plate = fm.cube_mesh(SIDE_m), fm.plate_mesh(SIDE_m ** 2)
    for coupling in (CM_N_S_J, cm):
        c, p = (fm.pulse_impulse(x, PHI_J_M2, k, coupling) for x in (cube, plate))
        assert c.impulse_body_N_s == pytest.approx(p.impulse_body_N_s, rel=1e-14)
        assert c.lit.sum() == p.lit.sum() == 2
    assert p.impulse_body_N_s[2] == pytest.approx(cm(PHI_J_M2) * PHI_J_M2 * SIDE_m ** 2,
                                                  rel=1e-14)


# --- torques ------------------------------------------------------------------------------------

def test_sphere_torque_vanishes_to_the_tessellation(sphere):
    """|L| / (|J| R) < 1e-5 at level 5 (measured 2.1e-6), falling with the facet size: the
    torque is the tessellation's (facet centroids are not quite under the sphere's centre)."""
    k_body = np.concatenate([np.eye(3), np.random.default_rng(5).normal(size=(3, 10))], axis=1)
    k_body /= np.linalg.norm(k_body, axis=0)
    ratio = {}
    for lv, mesh in ((4, fm.icosphere_mesh(RADIUS_m, 4)), (LEVEL, sphere)):
        p = fm.pulse_impulse(mesh, PHI_J_M2, k_body, CM_N_S_J, centre_body_m=np.zeros(3))
        ratio[lv] = (np.linalg.norm(p.angular_impulse_body_N_m_s, axis=0)
                     / (np.linalg.norm(p.impulse_body_N_s, axis=0) * RADIUS_m)).max()
    assert ratio[LEVEL] < 1e-5
    assert ratio[4] / ratio[LEVEL] > 3.0


def test_cube_and_cylinder_torques_vanish_exactly():
    """Each face's impulse acts through the centre's line along its normal."""
    for mesh in (fm.cube_mesh(SIDE_m), fm.cylinder_mesh(0.1, 0.5, 32)):
        for R in _attitudes(seed=11, n=10):
            j, ang = _impulse_eci(mesh, R, K_ECI)
            assert np.linalg.norm(ang) < 1e-14 * np.linalg.norm(j) * 1.0  # arm: 1 m


def test_dumbbell_torque_and_shadow_are_the_rigid_body_sums():
    """Two cubes (sides 1 and 0.5 m, 3 m apart): beam along z, each takes Cm phi s^2 along z at
    its centre, and L = sum (x_i - x_cm) e_x x J_i; beam along x, the big cube hides the small
    one (the ray cast: the mesh is not convex)."""
    bell = _dumbbell()
    assert not bell.is_convex
    mp = fm.solid_mass_properties(bell, AL_DENSITY_kg_m3)
    x_cm = (-1.5 * 1.0 + 1.5 * 0.125) / 1.125  # masses in the ratio of the volumes
    assert mp.centre_of_mass_body_m == pytest.approx([x_cm, 0, 0], abs=1e-14)
    # Parallel axes (Steiner): each cube's m s^2 / 6 plus m d^2 about the common centre.
    m_i = AL_DENSITY_kg_m3 * np.array([1.0, 0.125])
    own = m_i * np.array([1.0, 0.25]) / 6.0
    arm2 = (np.array([-1.5, 1.5]) - x_cm) ** 2
    steiner = np.diag([own.sum(), (own + m_i * arm2).sum(), (own + m_i * arm2).sum()])
    assert mp.inertia_body_kg_m2 == pytest.approx(steiner, rel=1e-13, abs=1e-12 * own.sum())
    p = fm.pulse_impulse(bell, PHI_J_M2, np.array([0.0, 0.0, 1.0]), CM_N_S_J,
                        centre_body_m=mp.centre_of_mass_body_m)
    j = CM_N_S_J * PHI_J_M2 * np.array([1.0, 0.25])
    assert p.impulse_body_N_s == pytest.approx([0, 0, j.sum()], rel=1e-13)
    torque_y = -((np.array([-1.5, 1.5]) - x_cm) @ j)  # e_x x e_z = -e_y
    assert p.angular_impulse_body_N_m_s == pytest.approx([0, torque_y, 0], rel=1e-12,
                                                         abs=1e-14 * abs(torque_y))
    along_x = fm.pulse_impulse(bell, PHI_J_M2, np.array([1.0, 0.0, 0.0]), CM_N_S_J)
    assert along_x.impulse_body_N_s == pytest.approx([j[0], 0, 0], rel=1e-13)
    unshadowed = fm.pulse_impulse(bell, PHI_J_M2, np.array([1.0, 0.0, 0.0]), CM_N_S_J,
                                 shadowing="none")
    assert unshadowed.impulse_body_N_s[0] == pytest.approx(j.sum(), rel=1e-13)


def test_a_partial_shadow_is_resolved_by_finer_facets():
    """Beam along -x: the small cube (0.5 m) hides the middle quarter of the big cube's +x
    face, so the impulse is Cm phi (0.25 + 1 - 0.25) m^2. Whole-facet shadows by centroid:
    the 12-facet cube's two face triangles both fall in the shadow (0.25 m^2 only); split
    twice, the face is a 4 x 4 grid whose lines run along the shadow's edge: exact."""
    k = np.array([-1.0, 0.0, 0.0])
    exact = CM_N_S_J * PHI_J_M2 * 1.0
    coarse = fm.pulse_impulse(_dumbbell(), PHI_J_M2, k, CM_N_S_J)
    assert -coarse.impulse_body_N_s[0] == pytest.approx(0.25 * exact, rel=1e-13)
    fine_bell = fm.subdivided_mesh(_dumbbell(), 2)
    assert fine_bell.volume_m3 == pytest.approx(_dumbbell().volume_m3, rel=1e-14)
    fine = fm.pulse_impulse(fine_bell, PHI_J_M2, k, CM_N_S_J)
    assert fine.impulse_body_N_s == pytest.approx([-exact, 0, 0], rel=1e-13, abs=1e-13 * exact)


# --- properties ---------------------------------------------------------------------------------

quaternion = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1)


def _rotation(q):
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@PROPS
@given(q=quaternion, seed=st.integers(0, 5))
def test_rotating_body_and_beam_together_rotates_the_impulse(q, seed):
    """J(R body, R k) = R J(body, k), L likewise, for an asymmetric convex body and the
    fluence-dependent coupling; the mass properties follow (I -> R I R^T)."""
    body = _random_convex_mesh(seed)
    R = _rotation(q)
    turned = fm.Mesh(body.vertices_body_m @ R.T, body.triangles)
    def cm(phi):
        return coupling_coefficient_N_s_J(phi, IR)
    phi = 3.0 * IR.optimum_fluence_J_m2
    a = fm.pulse_impulse(body, phi, K_ECI, cm)
    b = fm.pulse_impulse(turned, phi, R @ K_ECI, cm)
    scale = np.linalg.norm(a.impulse_body_N_s)
    assert b.impulse_body_N_s == pytest.approx(R @ a.impulse_body_N_s, abs=1e-12 * scale)
    assert b.angular_impulse_body_N_m_s == pytest.approx(R @ a.angular_impulse_body_N_m_s,
                                                         abs=1e-12 * scale)
    ma, mb = (fm.solid_mass_properties(x, AL_DENSITY_kg_m3) for x in (body, turned))
    assert mb.mass_kg == pytest.approx(ma.mass_kg, rel=1e-12)
    assert mb.centre_of_mass_body_m == pytest.approx(R @ ma.centre_of_mass_body_m, abs=1e-13)
    assert mb.inertia_body_kg_m2 == pytest.approx(R @ ma.inertia_body_kg_m2 @ R.T,
                                                  abs=1e-12 * np.abs(ma.inertia_body_kg_m2).max())


@pytest.mark.parametrize("seed", range(4))
def test_mirror_image_reflects_impulse_as_a_vector_and_torque_as_an_axial_vector(seed):
    """Reflect the body and the beam in the y-z plane (M = diag(-1, 1, 1); triangles reversed
    to stay outward): J' = M J, L' = det(M) M L = -M L."""
    body = _random_convex_mesh(seed)
    mirror = np.diag([-1.0, 1.0, 1.0])
    image = fm.Mesh(body.vertices_body_m @ mirror, body.triangles[:, ::-1])
    a = fm.pulse_impulse(body, PHI_J_M2, K_ECI, CM_N_S_J)
    b = fm.pulse_impulse(image, PHI_J_M2, mirror @ K_ECI, CM_N_S_J)
    scale = np.linalg.norm(a.impulse_body_N_s)
    assert np.linalg.norm(a.angular_impulse_body_N_m_s) > 1e-4 * scale  # a torque, 0.1 mm arm
    assert b.impulse_body_N_s == pytest.approx(mirror @ a.impulse_body_N_s, abs=1e-13 * scale)
    assert b.angular_impulse_body_N_m_s == pytest.approx(
        -mirror @ a.angular_impulse_body_N_m_s, abs=1e-13 * scale)


@pytest.mark.parametrize("body", [_random_convex_mesh(1), _dumbbell()], ids=["convex", "bell"])
def test_many_beams_at_once_are_each_beam_alone(body):
    """Broadcasting: k of shape (3, N) gives (3, N), column by column the (3,) answers, on the
    convex path and on the ray-cast one."""
    k = np.random.default_rng(9).normal(size=(3, 6))
    k /= np.linalg.norm(k, axis=0)
    def cm(phi):
        return coupling_coefficient_N_s_J(phi, IR)
    batch = fm.pulse_impulse(body, 3.0 * IR.optimum_fluence_J_m2, k, cm)
    assert batch.impulse_body_N_s.shape == batch.angular_impulse_body_N_m_s.shape == (3, 6)
    for i in range(6):
        one = fm.pulse_impulse(body, 3.0 * IR.optimum_fluence_J_m2, k[:, i], cm)
        assert one.impulse_body_N_s.shape == (3,)
        scale = np.linalg.norm(one.impulse_body_N_s)  # and 1 m for the angular impulse
        assert batch.impulse_body_N_s[:, i] == pytest.approx(one.impulse_body_N_s,
                                                             abs=1e-14 * scale)
        assert batch.angular_impulse_body_N_m_s[:, i] == pytest.approx(
            one.angular_impulse_body_N_m_s, abs=1e-14 * scale)
        assert (batch.lit[:, i] == one.lit).all()


@pytest.mark.parametrize("seed", range(4))
def test_mesh_area_matrix_gives_the_facet_sum(seed):
    """Cm phi G k equals the facet sum for a constant Cm; G symmetric, positive semi-definite,
    and a constant callable coupling is the constant."""
    body = _random_convex_mesh(seed)
    k = np.random.default_rng(seed).normal(size=3)
    k /= np.linalg.norm(k)
    G = fm.area_matrix_body_m2(body, k)
    p = fm.pulse_impulse(body, PHI_J_M2, k, CM_N_S_J)
    assert CM_N_S_J * PHI_J_M2 * G @ k == pytest.approx(p.impulse_body_N_s, rel=1e-13)
    assert G == pytest.approx(G.T, abs=0.0)
    assert np.linalg.eigvalsh(G).min() > -1e-15 * np.abs(G).max()
    q = fm.pulse_impulse(body, PHI_J_M2, k, lambda phi: np.full_like(phi, CM_N_S_J))
    assert q.impulse_body_N_s == pytest.approx(p.impulse_body_N_s, rel=1e-15)


def test_sphere_with_fluence_dependent_coupling_is_the_ring_integral(sphere):
    """Cross-method: each ring of the sphere at incidence theta takes Cm(phi mu) phi mu with
    mu = cos(theta), so J . k = 2 pi R^2 phi int_0^1 Cm(phi mu) mu^2 d mu (scipy quad), against
    the facet sum. At 3 phi_opt the ring mu < 1/9 is below threshold. The band 1e-3 holds the
    area deficit (measured -2.9e-4 at 3 phi_opt; -3.1e-4 at 1.5, -3.0e-4 at 10)."""
    phi = 3.0 * IR.optimum_fluence_J_m2
    def cm(x):
        return coupling_coefficient_N_s_J(x, IR)
    breaks = [IR.threshold_fluence_J_m2 / phi, IR.optimum_fluence_J_m2 / phi]
    ring, _ = quad(lambda mu: float(cm(phi * mu)) * mu * mu, 0.0, 1.0, points=breaks,
                   epsabs=0.0, epsrel=1e-12)
    expected = 2.0 * math.pi * RADIUS_m ** 2 * phi * ring
    p = fm.pulse_impulse(sphere, phi, K_ECI, cm)
    assert p.impulse_body_N_s @ K_ECI == pytest.approx(expected, rel=1e-3)
    # The local fluence matters: Cm at the beam's fluence over the whole (2/3) pi R^2 (the
    # engine's pulsed model today) is 6.7 % off here, far outside the band.
    beam_cm = float(cm(phi)) * phi * 2.0 / 3.0 * math.pi * RADIUS_m ** 2
    assert beam_cm / expected - 1.0 == pytest.approx(-0.067, abs=0.005)


def test_a_plate_below_threshold_at_its_incidence_takes_nothing():
    """Fluence-dependent Cm: an oblique plate's local fluence phi cos(theta) falls below the
    threshold and it takes no impulse, while the constant-Cm area matrix still pushes it."""
    def cm(x):
        return coupling_coefficient_N_s_J(x, IR)
    phi = 1.5 * IR.threshold_fluence_J_m2
    plate = fm.plate_mesh(SIDE_m ** 2)
    face_on = fm.pulse_impulse(plate, phi, np.array([0.0, 0.0, 1.0]), cm)
    assert face_on.impulse_body_N_s[2] > 0.0
    k = np.array([math.sin(1.0), 0.0, math.cos(1.0)])  # 57 deg: cos = 0.54 < 1 / 1.5
    assert fm.pulse_impulse(plate, phi, k, cm).impulse_body_N_s == pytest.approx(np.zeros(3),
                                                                                abs=0.0)
    assert fm.pulse_impulse(plate, phi, k, CM_N_S_J).impulse_body_N_s[2] > 0.0


# --- mass properties ----------------------------------------------------------------------------

def test_solid_sphere_inertia_is_two_fifths_m_r2(sphere):
    """I = (2/5) m R^2 and m = rho (4/3) pi R^3, each within 1e-3 at level 5 (measured
    -3.6e-4 and -5.4e-4: the inscribed polyhedron's deficits); isotropic to 1e-15."""
    mp = fm.solid_mass_properties(sphere, AL_DENSITY_kg_m3)
    m = mp.mass_kg
    assert m == pytest.approx(AL_DENSITY_kg_m3 * 4.0 / 3.0 * math.pi * RADIUS_m ** 3, rel=1e-3)
    assert mp.inertia_body_kg_m2 == pytest.approx(0.4 * m * RADIUS_m ** 2 * np.eye(3),
                                                  rel=1e-3, abs=1e-15 * m * RADIUS_m ** 2)
    assert mp.centre_of_mass_body_m == pytest.approx(np.zeros(3), abs=1e-16)
    shell = fm.shell_mass_properties(sphere, AL_DENSITY_kg_m3, 1e-3)
    assert shell.inertia_body_kg_m2 == pytest.approx(
        2.0 / 3.0 * shell.mass_kg * RADIUS_m ** 2 * np.eye(3), rel=1e-3,
        abs=1e-15 * shell.mass_kg * RADIUS_m ** 2)


def test_box_and_cube_inertia_are_exact():
    """A box's m (b^2 + c^2) / 12 ..., a cube's m s^2 / 6, a hollow cube's (5/18) m s^2: exact
    for a polyhedron (to rounding), also translated far from its origin."""
    lx, ly, lz = 0.3, 0.2, 0.1
    box = fm.box_mesh((lx, ly, lz))
    far = fm.Mesh(box.vertices_body_m + [1e3, -2e3, 5e2], box.triangles)
    for mesh, centre in ((box, [0, 0, 0]), (far, [1e3, -2e3, 5e2])):
        mp = fm.solid_mass_properties(mesh, AL_DENSITY_kg_m3)
        m = mp.mass_kg
        assert m == pytest.approx(AL_DENSITY_kg_m3 * lx * ly * lz, rel=1e-12)
        assert mp.centre_of_mass_body_m == pytest.approx(centre, abs=1e-9)
        expected = m / 12.0 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])
        assert mp.inertia_body_kg_m2 == pytest.approx(expected, rel=1e-9, abs=1e-9 * m * lx**2)
    cube = fm.cube_mesh(SIDE_m)
    mp = fm.solid_mass_properties(cube, AL_DENSITY_kg_m3)
    assert mp.inertia_body_kg_m2 == pytest.approx(mp.mass_kg * SIDE_m ** 2 / 6 * np.eye(3),
                                                  rel=1e-13, abs=1e-16)
    shell = fm.shell_mass_properties(cube, AL_DENSITY_kg_m3, 1e-3)
    assert shell.mass_kg == pytest.approx(AL_DENSITY_kg_m3 * 1e-3 * 6 * SIDE_m ** 2, rel=1e-13)
    assert shell.inertia_body_kg_m2 == pytest.approx(
        5.0 / 18.0 * shell.mass_kg * SIDE_m ** 2 * np.eye(3), rel=1e-13, abs=1e-18)


def test_cylinder_inertia_within_its_prism_deficit():
    """Solid cylinder: m = rho pi R^2 L, I_axis = m R^2 / 2, I_perp = m (3 R^2 + L^2) / 12.
    The 256-sided prism's section is short by (2 pi / 256)^2 / 6 = 1.0e-4: the band 2e-4."""
    r, length = 0.1, 0.5
    mp = fm.solid_mass_properties(fm.cylinder_mesh(r, length, 256), AL_DENSITY_kg_m3)
    m = mp.mass_kg
    assert m == pytest.approx(AL_DENSITY_kg_m3 * math.pi * r * r * length, rel=2e-4)
    i_perp = m * (3 * r * r + length ** 2) / 12.0
    assert mp.inertia_body_kg_m2 == pytest.approx(np.diag([i_perp, i_perp, 0.5 * m * r * r]),
                                                  rel=2e-4, abs=1e-15 * i_perp)


def test_sheet_plate_is_a_lamina_and_has_no_solid():
    """The double-sided plate: mass rho t A (one wall), I = m s^2 / 12 in plane, m s^2 / 6
    about the normal; a solid density is refused (no volume), a thick plate has one."""
    area, t = SIDE_m ** 2, 2e-3
    plate = fm.plate_mesh(area)
    assert plate.volume_m3 == 0.0 and plate.is_convex
    mp = fm.shell_mass_properties(plate, AL_DENSITY_kg_m3, t)
    m = mp.mass_kg
    assert m == pytest.approx(AL_DENSITY_kg_m3 * t * area, rel=1e-14)
    assert mp.inertia_body_kg_m2 == pytest.approx(m * area / 12 * np.diag([1.0, 1.0, 2.0]),
                                                  rel=1e-13, abs=1e-18)
    with pytest.raises(ValueError, match="encloses no volume"):
        fm.solid_mass_properties(plate, AL_DENSITY_kg_m3)
    thick = fm.solid_mass_properties(fm.plate_mesh(area, thickness_m=t), AL_DENSITY_kg_m3)
    assert thick.mass_kg == pytest.approx(m, rel=1e-12)
    assert thick.scaled_to(2 * m).inertia_body_kg_m2 == pytest.approx(
        2 * thick.inertia_body_kg_m2, rel=1e-15)


# --- shapes and their checks --------------------------------------------------------------------

def test_convexity_of_the_built_in_shapes():
    for mesh in (fm.icosphere_mesh(1.0, 2), fm.cube_mesh(1.0), fm.cylinder_mesh(1.0, 2.0, 16),
                 fm.plate_mesh(1.0), fm.plate_mesh(1.0, 0.1), _random_convex_mesh(0)):
        assert mesh.is_convex
    assert not _dumbbell().is_convex


def test_bad_meshes_are_refused_with_the_reason():
    cube = fm.cube_mesh(1.0)
    with pytest.raises(ValueError, match="open"):
        fm.Mesh(cube.vertices_body_m, cube.triangles[1:])
    with pytest.raises(ValueError, match="clockwise"):
        fm.Mesh(cube.vertices_body_m, cube.triangles[:, ::-1])
    with pytest.raises(ValueError, match="zero area"):
        fm.Mesh(np.zeros((3, 3)) + [[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2], [0, 2, 1]])
    with pytest.raises(ValueError, match="level"):
        fm.icosphere_mesh(1.0, 8)
    with pytest.raises(ValueError, match="unit vector"):
        fm.pulse_impulse(cube, 1.0, [0.0, 0.0, 2.0], 1.0)
