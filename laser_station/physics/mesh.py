"""Targets as triangle meshes: geometry, mass properties, and the impulse of one laser pulse.

A :class:`Mesh` holds vertices in the body frame (m) and triangles whose vertices run
counter-clockwise seen from outside, so each facet's outward unit normal is
``n = (b - a) x (c - a) / |...|``. Every lit facet (``n . k < 0``, ``k`` the beam's unit
propagation vector, station to target, as in :mod:`laser_station.physics.laser`) takes the local
fluence ``phi_f = phi cos(theta_i)``, ``cos(theta_i) = -n . k``, and recoils along its inward
normal:

    J = sum_lit Cm(phi_f) phi_f A_f (-n_f),     L = sum_lit (c_f - r_cm) x J_f,

``c_f`` the facet centroid (the centre of pressure of a uniformly lit flat facet), ``r_cm`` the
centre of mass. With a constant Cm this is ``J = Cm phi G k``, ``G = sum_lit A_f n_f n_f^T``:
the area matrix of Liedahl et al. (2013) that laser.py writes in closed form and the engine uses
(Karampudi 2019, Eq. 3.4/3.5), so the two conventions are the same one. The sums are exact for
a polyhedron; a curved body is as good as its tessellation (see :func:`icosphere_mesh`).

Not yet used by the engine, the graph or the budget (issue 22, first part;
docs/laser_model.md, "Facet meshes").
"""

from dataclasses import dataclass
import functools
import math

import numpy as np

#: Relative tolerance of the geometric tests (coplanarity, convexity, degenerate facets).
_GEOMETRY_RTOL = 1e-9
#: Most (ray, triangle) pairs held in memory at once by the shadow test.
_RAY_CHUNK_PAIRS = 2_000_000
#: A shadow ray counts a hit beyond this distance, in units of the largest facet's size.
_RAY_START_REL = 1e-6


@dataclass(frozen=True, eq=False)
class Mesh:
    """A closed triangle mesh in the body frame, outward-oriented.

    Attributes
    ----------
    vertices_body_m : (V, 3) ndarray, m
        Vertex positions, body frame.
    triangles : (F, 3) ndarray of int
        Vertex indices, counter-clockwise seen from outside.
    faces_per_wall : int
        Facets of the mesh on each physical wall: 1 for the surface of a solid or a hollow
        body; 2 for a double-sided sheet (:func:`plate_mesh` with zero thickness), whose two
        coincident faces are one wall (its shell mass counts the wall once).
    facet_area_m2 : (F,) ndarray, m^2
    facet_normal_body : (F, 3) ndarray
        Outward unit normals.
    facet_centroid_body_m : (F, 3) ndarray, m

    Raises
    ------
    ValueError
        On a degenerate (zero-area) facet, an index out of range, an open mesh (an edge not
        shared by exactly one other facet running the other way), or an inward orientation.
    """

    vertices_body_m: np.ndarray
    triangles: np.ndarray
    faces_per_wall: int = 1

    def __post_init__(self):
        v = np.array(self.vertices_body_m, dtype=np.float64)
        t = np.array(self.triangles, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 3 or len(t) == 0:
            raise ValueError(f"vertices_body_m has shape {v.shape} and triangles "
                             f"{t.shape}; expected (V, 3) and (F, 3), F > 0")
        if t.min() < 0 or t.max() >= len(v):
            raise ValueError(f"triangles index vertices {t.min()}..{t.max()}; expected "
                             f"0..{len(v) - 1}")
        if self.faces_per_wall not in (1, 2):
            raise ValueError(f"faces_per_wall = {self.faces_per_wall!r}; expected 1 or 2")
        a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
        cross = np.cross(b - a, c - a)
        twice_area = np.linalg.norm(cross, axis=1)
        scale = np.ptp(v, axis=0).max()
        bad = np.flatnonzero(twice_area <= _GEOMETRY_RTOL * scale * scale)
        if bad.size:
            raise ValueError(f"facet {bad[0]} has zero area ({bad.size} degenerate facets); "
                             "remove them before building the mesh")
        _require_closed(t)
        for name, value in (("vertices_body_m", v), ("triangles", t),
                            ("facet_area_m2", 0.5 * twice_area),
                            ("facet_normal_body", cross / twice_area[:, None]),
                            ("facet_centroid_body_m", (a + b + c) / 3.0)):
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        if self.volume_m3 < -_GEOMETRY_RTOL * scale ** 3:
            raise ValueError(f"the mesh's signed volume is {self.volume_m3:.6g} m^3 < 0: its "
                             "triangles run clockwise seen from outside; reverse them")

    @property
    def surface_area_m2(self) -> float:
        """Sum of the facet areas, m^2 (both faces of a double-sided sheet)."""
        return float(self.facet_area_m2.sum())

    @functools.cached_property
    def volume_m3(self) -> float:
        """Enclosed volume, m^3: the sum of the signed tetrahedra (origin, facet), 0 for a sheet.

        ``V = sum_f a . (b x c) / 6`` (divergence theorem; Mirtich 1996, Sec. 2).
        """
        a, b, c = self._corners()
        return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)

    @functools.cached_property
    def centroid_body_m(self) -> np.ndarray:
        """(3,) ndarray, m: the volume centroid; the area centroid of a sheet (zero volume)."""
        if self.faces_per_wall == 1 and self.volume_m3 > 0.0:
            return _solid_moments(*self._corners())[1]
        return self.facet_area_m2 @ self.facet_centroid_body_m / self.surface_area_m2

    @functools.cached_property
    def is_convex(self) -> bool:
        """True when no facet can shadow another: a flat sheet, or a mesh equal to its hull.

        A closed mesh encloses a subset of its vertices' convex hull; it is convex when the two
        volumes agree (relative 1e-9; qhull through scipy.spatial.ConvexHull).
        """
        v = self.vertices_body_m - self.vertices_body_m.mean(axis=0)
        if np.linalg.svd(v, compute_uv=False)[-1] <= _GEOMETRY_RTOL * np.abs(v).max():
            return True  # all vertices in one plane: a flat sheet shadows nothing of itself
        # Imported here: only a shadow test needs qhull (as ablation.py defers brentq).
        from scipy.spatial import ConvexHull
        hull = ConvexHull(self.vertices_body_m).volume
        return bool(self.volume_m3 >= hull * (1.0 - _GEOMETRY_RTOL))

    def _corners(self):
        t = self.triangles
        v = self.vertices_body_m
        return v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]


def _require_closed(t):
    """Every directed edge (i, j) has exactly one partner (j, i): closed and consistently
    oriented (an orientable 2-manifold without boundary)."""
    directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key = directed[:, 0] * (int(directed.max()) + 1) + directed[:, 1]
    rev = directed[:, 1] * (int(directed.max()) + 1) + directed[:, 0]
    uniq, counts = np.unique(key, return_counts=True)
    if (counts > 1).any():
        raise ValueError("an edge is used twice in the same direction: the triangles are not "
                         "consistently oriented (or a facet is repeated)")
    missing = ~np.isin(rev, uniq)
    if missing.any():
        i, j = directed[np.flatnonzero(missing)[0]]
        raise ValueError(f"the mesh is open: edge ({i}, {j}) has no facet on its other side "
                         f"({int(missing.sum())} such edges); close it (a sheet is two faces)")


# --- built-in tessellations ---------------------------------------------------------------------

def icosphere_mesh(radius_m: float, level: int) -> Mesh:
    """Sphere of radius R: an icosahedron, each triangle split in four ``level`` times.

    Parameters
    ----------
    radius_m : float, m
    level : int
        Subdivisions, 0 to 7: ``20 4^level`` facets (level 5: 20,480).

    Returns
    -------
    Mesh

    Notes
    -----
    Vertices on the sphere (an inscribed polyhedron), the new ones at the edges' midpoints
    pushed out to R. Chosen over a latitude-longitude (UV) sphere because its facets are near
    equal in size and shape with no pole, so its errors hardly depend on the attitude. The mesh
    is centrally symmetric and its full ``sum A n n^T`` is isotropic (icosahedral symmetry), so
    for any beam not edge-on to a facet the lit half is exactly ``G = (S/6) I``: the impulse is
    along k, and its relative error against the sphere's ``(2/3) pi R^2`` is the area deficit
    ``S / (4 pi R^2) - 1``: -1.195e-3, -2.990e-4, -7.476e-5 at levels 4, 5, 6 (a factor 4 per
    level, the square of the edge length).
    """
    r = _positive("radius_m", radius_m, "m")
    if not (isinstance(level, int) and 0 <= level <= 7):
        raise ValueError(f"level = {level!r}; expected an integer 0 <= level <= 7 "
                         "(20 * 4**level facets)")
    g = (1.0 + math.sqrt(5.0)) / 2.0
    v = np.array([[-1, g, 0], [1, g, 0], [-1, -g, 0], [1, -g, 0], [0, -1, g], [0, 1, g],
                  [0, -1, -g], [0, 1, -g], [g, 0, -1], [g, 0, 1], [-g, 0, -1], [-g, 0, 1]],
                 dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9],
                  [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2],
                  [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
                  [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    v /= np.linalg.norm(v, axis=1)[:, None]
    for _ in range(level):
        v, f = _split4(v, f)
        v /= np.linalg.norm(v, axis=1)[:, None]
    return Mesh(r * v, f)


def _split4(v, f):
    """Each triangle into four at its edges' midpoints (shared edges get one new vertex)."""
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    unique, inverse = np.unique(edges, axis=0, return_inverse=True)
    mid = 0.5 * (v[unique[:, 0]] + v[unique[:, 1]])
    ab, bc, ca = inverse.reshape(3, len(f)) + len(v)
    a, b, c = f.T
    f = np.concatenate([np.stack(s, axis=1) for s in
                        ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
    return np.concatenate([v, mid]), f


def subdivided_mesh(mesh: Mesh, times: int) -> Mesh:
    """The same polyhedron with each facet split in four ``times`` times (flat: same shape).

    For the shadow test, which lights or darkens a facet whole by its centroid: finer facets
    follow a shadow's edge more closely. The area matrix, volume and mass are unchanged.

    Parameters
    ----------
    mesh : Mesh
    times : int
        0 to 6 (``4^times`` as many facets).

    Returns
    -------
    Mesh
    """
    if not (isinstance(times, int) and 0 <= times <= 6):
        raise ValueError(f"times = {times!r}; expected an integer 0 <= times <= 6")
    v, f = mesh.vertices_body_m.copy(), mesh.triangles.copy()
    for _ in range(times):
        v, f = _split4(v, f)
    return Mesh(v, f, faces_per_wall=mesh.faces_per_wall)


def box_mesh(lengths_m) -> Mesh:
    """Rectangular box centred on the origin, edges along the body axes: 12 facets.

    Parameters
    ----------
    lengths_m : (3,) array_like, m
        Edge lengths along x, y, z.

    Returns
    -------
    Mesh
    """
    half = 0.5 * np.array([_positive("lengths_m", x, "m") for x in np.ravel(lengths_m)])
    if half.shape != (3,):
        raise ValueError(f"lengths_m has {half.size} values; expected 3 (x, y, z)")
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)],
                       dtype=np.float64) * half
    # Two triangles per face, counter-clockwise from outside; corner index = 4i + 2j + k.
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
             (1, 5, 7, 3)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return Mesh(corners, np.array(tris))


def cube_mesh(side_m: float) -> Mesh:
    """Cube of edge s (:func:`box_mesh`): its exact area matrix is ``s^2 I`` (laser.py)."""
    s = _positive("side_m", side_m, "m")
    return box_mesh((s, s, s))


def plate_mesh(area_m2: float, thickness_m: float = 0.0) -> Mesh:
    """Square plate of face area A in the body x-y plane, normal +z.

    Parameters
    ----------
    area_m2 : float, m^2
        Area of one face.
    thickness_m : float, m
        0 (default): the thesis's plate, a double-sided square of zero thickness (two
        coincident faces, normals +z and -z, ``faces_per_wall = 2``): its area matrix is
        exactly ``A n n^T`` whichever face is lit (laser.area_matrix_plate_m2, edges ignored).
        > 0: a closed box ``sqrt(A) x sqrt(A) x t`` whose edges also take the beam (relative
        impulse change of order ``t / sqrt(A)`` at oblique incidence) and which has a volume.

    Returns
    -------
    Mesh
    """
    side = math.sqrt(_positive("area_m2", area_m2, "m^2"))
    t = float(thickness_m)
    if not 0.0 <= t <= side:
        raise ValueError(f"thickness_m = {thickness_m!r}; expected 0 <= value <= "
                         f"{side!r} m (the side)")
    if t > 0.0:
        return box_mesh((side, side, t))
    h = 0.5 * side
    v = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])
    # The bottom face takes the other diagonal, so that every directed edge is used once.
    tris = [(0, 1, 2), (0, 2, 3), (1, 0, 3), (1, 3, 2)]
    return Mesh(v, np.array(tris), faces_per_wall=2)


def cylinder_mesh(radius_m: float, length_m: float, segments: int) -> Mesh:
    """Closed right circular cylinder, axis along body z, centred on the origin.

    Parameters
    ----------
    radius_m : float, m
    length_m : float, m
    segments : int
        Sides of the inscribed regular polygon, 3 to 100,000; ``4 segments`` facets (each
        side a rectangle of two triangles, each cap a fan from its centre).

    Returns
    -------
    Mesh

    Notes
    -----
    An inscribed prism: its cross-section is ``sinc``-short of ``pi R^2`` by
    ``1 - sin(2 pi / N) / (2 pi / N) ~ (2 pi / N)^2 / 6`` (1.0e-4 at N = 256).
    """
    r = _positive("radius_m", radius_m, "m")
    h = 0.5 * _positive("length_m", length_m, "m")
    if not (isinstance(segments, int) and 3 <= segments <= 100_000):
        raise ValueError(f"segments = {segments!r}; expected an integer 3 <= value <= 100000")
    n = segments
    phi = 2.0 * math.pi * np.arange(n) / n
    ring = np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros(n)], axis=1)
    v = np.concatenate([ring - [0, 0, h], ring + [0, 0, h], [[0, 0, -h], [0, 0, h]]])
    i = np.arange(n)
    j = (i + 1) % n
    bottom, top = 2 * n, 2 * n + 1
    tris = np.concatenate([np.stack([i, j, j + n], axis=1), np.stack([i, j + n, i + n], axis=1),
                           np.stack([np.full(n, bottom), j, i], axis=1),
                           np.stack([np.full(n, top), i + n, j + n], axis=1)])
    return Mesh(v, tris)


def _positive(name, value, unit):
    x = float(value)
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{name} = {value!r}; expected a finite value > 0 {unit}")
    return x


# --- mass properties ----------------------------------------------------------------------------

@dataclass(frozen=True)
class MassProperties:
    """Mass, centre of mass and inertia tensor of a rigid target.

    Attributes
    ----------
    mass_kg : float, kg
    centre_of_mass_body_m : (3,) ndarray, m
    inertia_body_kg_m2 : (3, 3) ndarray, kg m^2
        About the centre of mass, body axes: ``I = integral (|r|^2 1 - r r^T) dm``.
    """

    mass_kg: float
    centre_of_mass_body_m: np.ndarray
    inertia_body_kg_m2: np.ndarray

    def scaled_to(self, mass_kg: float) -> "MassProperties":
        """The same shape and density distribution with another mass (inertia ``x m'/m``).

        For a target whose mass is known but not its density or wall (issue 22: "mass given
        and inertia scaled").
        """
        m = _positive("mass_kg", mass_kg, "kg")
        return MassProperties(m, self.centre_of_mass_body_m,
                              self.inertia_body_kg_m2 * (m / self.mass_kg))


def _solid_moments(a, b, c):
    """Volume, centroid and second moment ``integral r r^T dV`` of a closed mesh.

    Signed tetrahedra (0, a, b, c), each with ``V = a . (b x c) / 6``, centroid ``(a+b+c)/4``
    and ``integral r r^T dV = V/20 (a a^T + b b^T + c c^T + s s^T)``, ``s = a + b + c``
    (Kallay 2006, "Computing the Moment of Inertia of a Solid Defined by a Triangle Mesh",
    J. Graphics Tools 11(2); Tonon 2004, J. Math. Stat. 1(1):8, for a general tetrahedron).
    """
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    s = a + b + c
    total = vol.sum()
    centroid = (vol @ s) / (4.0 * total)
    second = np.einsum("f,fi,fj->ij", vol / 20.0, a, a) + np.einsum(
        "f,fi,fj->ij", vol / 20.0, b, b) + np.einsum("f,fi,fj->ij", vol / 20.0, c, c) + (
        np.einsum("f,fi,fj->ij", vol / 20.0, s, s))
    return total, centroid, second


def _surface_moments(a, b, c, area):
    """Area, centroid and ``integral r r^T dA`` of the facets: for a triangle,
    ``A/12 (a a^T + b b^T + c c^T + s s^T)`` (the same covariance identity in two dimensions:
    exact for a uniform triangle; it gives ``A c c^T`` when the corners coincide)."""
    s = a + b + c
    total = area.sum()
    centroid = (area @ s) / (3.0 * total)
    w = area / 12.0
    second = sum(np.einsum("f,fi,fj->ij", w, x, x) for x in (a, b, c, s))
    return total, centroid, second


def _about_centre(mass, second, centroid):
    """Inertia about the centroid from the mass-weighted second moment about the origin
    (parallel axes: ``C_cm = C - m c c^T``, ``I = tr(C_cm) 1 - C_cm``)."""
    c_cm = second - mass * np.outer(centroid, centroid)
    inertia = np.trace(c_cm) * np.eye(3) - c_cm
    return 0.5 * (inertia + inertia.T)


def solid_mass_properties(mesh: Mesh, density_kg_m3: float) -> MassProperties:
    """Mass properties of the solid the mesh encloses, of uniform density.

    Parameters
    ----------
    mesh : Mesh
        Closed, with a positive volume (not a double-sided sheet).
    density_kg_m3 : float, kg/m^3

    Returns
    -------
    MassProperties

    Notes
    -----
    Exact for the polyhedron (signed tetrahedra; Mirtich 1996, J. Graphics Tools 1(2):31;
    Eberly 2002, "Polyhedral Mass Properties (Revisited)", Geometric Tools). The moments are
    taken about the vertices' mean, so that a mesh far from its origin keeps its digits.
    """
    rho = _positive("density_kg_m3", density_kg_m3, "kg/m^3")
    if mesh.faces_per_wall != 1 or not mesh.volume_m3 > 0.0:
        raise ValueError("the mesh encloses no volume (a double-sided sheet): give a wall "
                         "thickness (shell_mass_properties) or a plate thickness_m > 0")
    shift = mesh.vertices_body_m.mean(axis=0)
    a, b, c = (x - shift for x in mesh._corners())
    vol, centroid, second = _solid_moments(a, b, c)
    mass = rho * vol
    return MassProperties(mass, centroid + shift, _about_centre(mass, rho * second, centroid))


def shell_mass_properties(mesh: Mesh, density_kg_m3: float,
                          wall_thickness_m: float) -> MassProperties:
    """Mass properties of a thin hollow shell: the mesh's surface with a wall thickness t.

    Parameters
    ----------
    mesh : Mesh
    density_kg_m3 : float, kg/m^3
        Wall material.
    wall_thickness_m : float, m
        t, small against the body's size.

    Returns
    -------
    MassProperties
        ``m = rho t S / faces_per_wall`` (a double-sided sheet's two faces are one wall).

    Notes
    -----
    First order in t: the wall is a surface density ``rho t`` on the mesh (its moments over
    each triangle in closed form). A hollow sphere gives ``(2/3) m R^2``, a hollow cube of six
    plates ``(5/18) m s^2``, a sheet ``m s^2 / 12`` about an in-plane axis.
    """
    rho = _positive("density_kg_m3", density_kg_m3, "kg/m^3")
    t = _positive("wall_thickness_m", wall_thickness_m, "m")
    sigma = rho * t / mesh.faces_per_wall
    shift = mesh.vertices_body_m.mean(axis=0)
    a, b, c = (x - shift for x in mesh._corners())
    area, centroid, second = _surface_moments(a, b, c, mesh.facet_area_m2)
    mass = sigma * area
    return MassProperties(mass, centroid + shift, _about_centre(mass, sigma * second, centroid))


# --- one pulse on the mesh ----------------------------------------------------------------------

@dataclass(frozen=True)
class PulseImpulse:
    """Momentum and angular momentum one pulse gives a target (body frame).

    Attributes
    ----------
    impulse_body_N_s : (3,) or (3, N) ndarray, N s
    angular_impulse_body_N_m_s : (3,) or (3, N) ndarray, N m s
        The torque's time integral over the pulse, about the given centre.
    lit : (F,) or (F, N) ndarray of bool
        Facets facing the beam and not shadowed.
    """

    impulse_body_N_s: np.ndarray
    angular_impulse_body_N_m_s: np.ndarray
    lit: np.ndarray


def _beam(k_body):
    k = np.asarray(k_body, dtype=np.float64)
    if k.ndim not in (1, 2) or k.shape[0] != 3:
        raise ValueError(f"k_body has shape {k.shape}; expected (3,) or (3, N)")
    norm = np.linalg.norm(k, axis=0)
    if not (np.abs(norm - 1.0) <= 1e-9).all():
        raise ValueError("k_body must be a unit vector (or unit columns): normalise it")
    return k.reshape(3, -1), k.ndim == 1


def lit_facets(mesh: Mesh, k_body, shadowing: str = "auto") -> np.ndarray:
    """Facets the beam reaches: facing it (``n . k < 0``) and not shadowed by another facet.

    Parameters
    ----------
    mesh : Mesh
    k_body : (3,) or (3, N) array_like
        Unit propagation vector of the beam (station to target), body frame.
    shadowing : {"auto", "none", "raycast"}
        "auto": no test for a convex mesh (a lit facet of a convex body is never shadowed),
        the ray cast otherwise. "none": facing means lit (exact only for a convex mesh).
        "raycast": a ray from each facing facet's centroid towards the station (along -k);
        the facet is shadowed, whole, when the ray meets another facet (Moller & Trumbore
        1997, J. Graphics Tools 2(1):21). A facet the shadow's edge crosses is all lit or all
        dark by its centroid, an error of the order of the facets cut by the edge.

    Returns
    -------
    (F,) or (F, N) ndarray of bool
    """
    k, single = _beam(k_body)
    lit = mesh.facet_normal_body @ k < 0.0
    if shadowing not in ("auto", "none", "raycast"):
        raise ValueError(f"shadowing = {shadowing!r}; expected 'auto', 'none' or 'raycast'")
    if shadowing == "raycast" or (shadowing == "auto" and not mesh.is_convex):
        for col in range(k.shape[1]):
            rows = np.flatnonzero(lit[:, col])
            lit[rows, col] = ~_blocked(mesh, mesh.facet_centroid_body_m[rows], -k[:, col])
    return lit[:, 0] if single else lit


def _blocked(mesh, origins, d):
    """Does a ray ``o + t d`` (t > 0) from each origin meet a facet? Moller-Trumbore, with
    the direction shared by every ray (so ``d x e2`` and the determinant are per facet)."""
    a, b, c = mesh._corners()
    e1, e2 = b - a, c - a
    p = np.cross(d, e2)
    det = np.einsum("fi,fi->f", e1, p)
    size = np.sqrt(mesh.facet_area_m2.max())
    ok = np.abs(det) > _GEOMETRY_RTOL * size * size  # facets edge-on to the rays: never hit
    e1, e2, a, p, inv = e1[ok], e2[ok], a[ok], p[ok], 1.0 / det[ok]
    hit = np.zeros(len(origins), dtype=bool)
    step = max(1, _RAY_CHUNK_PAIRS // max(1, len(a)))
    for lo in range(0, len(origins), step):
        s = origins[lo:lo + step, None, :] - a[None]
        u = np.einsum("rfi,fi->rf", s, p) * inv
        q = np.cross(s, e1[None])
        w = (q @ d) * inv
        t = np.einsum("rfi,fi->rf", q, e2) * inv
        # Barycentric bounds a hair wide (a ray through a shared edge hits one of its two
        # facets); t above a micro-size floor, so the ray leaves its own facet.
        tol = _GEOMETRY_RTOL
        inside = (u >= -tol) & (w >= -tol) & (u + w <= 1.0 + tol)
        hit[lo:lo + step] = (inside & (t > _RAY_START_REL * size)).any(axis=1)
    return hit


def pulse_impulse(mesh: Mesh, fluence_J_m2, k_body, coupling_N_s_J, centre_body_m=None,
                  shadowing: str = "auto") -> PulseImpulse:
    """Impulse and angular impulse of one pulse of a uniform beam on a mesh.

    ``J = sum_lit Cm(phi_f) phi_f A_f (-n_f)``, ``phi_f = phi (-n_f . k)``,
    ``L = sum_lit (c_f - r_c) x J_f`` (module docstring).

    Parameters
    ----------
    mesh : Mesh
    fluence_J_m2 : float, J/m^2
        phi, the pulse's fluence on a surface facing the beam (the beam overfills the target).
    k_body : (3,) or (3, N) array_like
        Unit propagation vector of the beam, station to target, body frame.
    coupling_N_s_J : float or callable, N s/J
        Cm: a constant, or a function of the local fluence (an (F,) or (F, N) ndarray, J/m^2)
        returning Cm of the same shape, e.g.
        ``lambda phi: ablation.coupling_coefficient_N_s_J(phi, regime)``.
    centre_body_m : (3,) array_like or None, m
        Where the angular impulse is taken: the centre of mass
        (``MassProperties.centre_of_mass_body_m``); default the mesh's centroid.
    shadowing : {"auto", "none", "raycast"}
        As :func:`lit_facets`.

    Returns
    -------
    PulseImpulse

    Notes
    -----
    This is the thesis's convention (Karampudi 2019, Eq. 3.4/3.5, Liedahl et al. 2013): each
    element recoils along its inward normal with ``Cm phi |n . k| dA``. With a constant Cm it
    is ``Cm phi G k`` (:func:`area_matrix_body_m2`): a sphere's ``(2/3) pi R^2`` along k, a
    cube's ``s^2`` k. With a fluence-dependent Cm an oblique facet takes the coupling of its
    own, lower, fluence (and nothing below the threshold), which the area matrix cannot say.
    Momentum scattering, ablated mass and a non-uniform spot are not modelled.
    """
    phi = float(fluence_J_m2)
    if not (math.isfinite(phi) and phi >= 0.0):
        raise ValueError(f"fluence_J_m2 = {fluence_J_m2!r}; expected a finite value >= 0 "
                         "J/m^2")
    k, single = _beam(k_body)
    lit = lit_facets(mesh, k, shadowing)
    local = np.where(lit, -(mesh.facet_normal_body @ k), 0.0) * phi  # (F, N), J/m^2
    cm = coupling_N_s_J(local) if callable(coupling_N_s_J) else float(coupling_N_s_J)
    cm = np.broadcast_to(np.asarray(cm, dtype=np.float64), local.shape)
    magnitude = cm * local * mesh.facet_area_m2[:, None]  # (F, N), N s
    impulse = -(mesh.facet_normal_body.T @ magnitude)
    centre = (mesh.centroid_body_m if centre_body_m is None
              else np.asarray(centre_body_m, dtype=np.float64).reshape(3))
    arm = mesh.facet_centroid_body_m - centre
    # sum_f arm_f x (-n_f) m_f = (sum over f of m_f (n_f x arm_f)): one product per facet.
    angular = (np.cross(mesh.facet_normal_body, arm).T @ magnitude)
    if single:
        return PulseImpulse(impulse[:, 0], angular[:, 0], lit[:, 0])
    return PulseImpulse(impulse, angular, lit)


def area_matrix_body_m2(mesh: Mesh, k_body, shadowing: str = "auto") -> np.ndarray:
    """The mesh's area matrix for a beam along k: ``G = sum_lit A_f n_f n_f^T`` (body frame).

    Parameters
    ----------
    mesh : Mesh
    k_body : (3,) array_like
        Unit propagation vector, body frame (it selects the lit facets).
    shadowing : {"auto", "none", "raycast"}
        As :func:`lit_facets`.

    Returns
    -------
    (3, 3) ndarray, m^2
        Symmetric, positive semi-definite. ``Cm phi G k`` is :func:`pulse_impulse`'s impulse
        for a constant Cm, and ``Cm I G k`` laser.laser_force_N's force. In another frame,
        ``G_eci = R^T G R`` with ``R = R_body_from_eci``.

    Notes
    -----
    The lit set depends on k, so G is the area matrix of Liedahl et al. (2013) *at this
    attitude*; laser.py's closed forms are attitude-free only for the sphere and cube.
    """
    k, single = _beam(k_body)
    if not single:
        raise ValueError("area_matrix_body_m2 takes one beam direction, shape (3,)")
    lit = lit_facets(mesh, k[:, 0], shadowing)
    n = mesh.facet_normal_body[lit]
    G = np.einsum("f,fi,fj->ij", mesh.facet_area_m2[lit], n, n)
    return 0.5 * (G + G.T)  # symmetric to the last bit (the sum's order differs by element)
