"""Laser-ablation recoil: area matrices, force, intensity from a pulse train, target shapes.

Every lit surface element dA with outward normal n (``n . k < 0``) ablates and recoils along -n
with an impulse proportional to the intercepted intensity ``I |n . k|``. Summing,

    F = Cm I G k,    G = integral over the lit surface of n n^T dA   (m^2, symmetric, PSD),

the area matrix of Liedahl et al. (2013), used by Karampudi (2019), Eq. 3.4/3.5. ``k`` is the
unit propagation vector of the beam (from the station to the target), so the force pushes the
target away from the station; Cm is the momentum coupling coefficient (N/W = N s / J).
"""

import enum
import math

import numpy as np


class Shape(enum.StrEnum):
    """Target shapes with a closed-form area matrix."""

    SPHERE = "sphere"
    CUBE = "cube"
    PLATE = "plate"


def area_matrix_sphere_m2(radius_m: float) -> np.ndarray:
    """Area matrix of a sphere: ``G = (2/3) pi R^2 I``.

    Parameters
    ----------
    radius_m : float, m
        Sphere radius.

    Returns
    -------
    (3, 3) ndarray, m^2

    Notes
    -----
    The lit hemisphere carries half of the full-sphere integral of ``n n^T``, which is
    ``(4 pi R^2 / 3) I`` by symmetry (Liedahl et al. 2013; Karampudi 2019, Eq. 3.6). Valid for
    any beam direction: a sphere's recoil is always along k.
    """
    return (2.0 / 3.0) * math.pi * float(radius_m) ** 2 * np.eye(3)


def area_matrix_cube_m2(side_m: float, R_body_from_eci=None) -> np.ndarray:
    """Area matrix of a cube: ``G = s^2 I`` for any attitude.

    Parameters
    ----------
    side_m : float, m
        Edge length s.
    R_body_from_eci : (3, 3) array_like or None
        Attitude (rotation taking eci vectors to body axes); it cancels, see Notes.

    Returns
    -------
    (3, 3) ndarray, m^2

    Notes
    -----
    The face normals in eci are the rows b_j of R_body_from_eci, in pairs ±b_j. For a beam not
    parallel to a face, exactly one face of each pair is lit, and ``n n^T`` does not depend on
    the sign of n, so ``G = s^2 sum_j b_j b_j^T = s^2 R^T R = s^2 I`` (Liedahl et al. 2013).
    If k lies in a face plane, that pair is unlit but also contributes nothing to ``G k``
    (``b_j . k = 0``), so ``G k = s^2 k`` holds for every k.
    """
    if R_body_from_eci is not None:
        R = np.asarray(R_body_from_eci, dtype=np.float64)
        if R.shape != (3, 3):
            raise ValueError(f"R_body_from_eci has shape {R.shape}; expected (3, 3)")
    return float(side_m) ** 2 * np.eye(3)


def area_matrix_plate_m2(area_m2: float, normal_eci) -> np.ndarray:
    """Area matrix of a thin flat plate: ``G = A n n^T``.

    Parameters
    ----------
    area_m2 : float, m^2
        Area of one face.
    normal_eci : (3,) array_like
        Plate normal, eci (normalised here; either sign).

    Returns
    -------
    (3, 3) ndarray, m^2

    Notes
    -----
    Whichever face is lit, ``n n^T`` is the same (Liedahl et al. 2013): the recoil is along the
    normal, with magnitude ``Cm I A |n . k|``, whatever the beam direction. Edges are ignored.
    """
    n = np.asarray(normal_eci, dtype=np.float64).reshape(3)
    norm = np.sqrt(n @ n)
    if not norm > 0.0:
        raise ValueError("normal_eci must be a non-zero vector")
    n = n / norm
    return float(area_m2) * np.outer(n, n)


def area_matrix(shape: str, *, radius_m: float | None = None, side_m: float | None = None,
                plate_area_m2: float | None = None, normal_eci=None,
                R_body_from_eci=None) -> np.ndarray:
    """Area matrix of a named shape (dispatches to the ``area_matrix_*_m2`` functions).

    Parameters
    ----------
    shape : {"sphere", "cube", "plate"} or Shape
    radius_m : float, m
        Sphere radius (sphere).
    side_m : float, m
        Edge length (cube).
    plate_area_m2 : float, m^2
        Face area (plate).
    normal_eci : (3,) array_like
        Plate normal (plate).
    R_body_from_eci : (3, 3) array_like or None
        Cube attitude (cancels).

    Returns
    -------
    (3, 3) ndarray, m^2
    """
    s = Shape(shape)
    if s is Shape.SPHERE:
        return area_matrix_sphere_m2(_required(radius_m, "radius_m", s))
    if s is Shape.CUBE:
        return area_matrix_cube_m2(_required(side_m, "side_m", s), R_body_from_eci)
    return area_matrix_plate_m2(_required(plate_area_m2, "plate_area_m2", s),
                                _required(normal_eci, "normal_eci", s))


def _required(value, name: str, shape: Shape):
    if value is None:
        raise ValueError(f"shape {shape.value!r} needs {name}")
    return value


def laser_force_N(coupling_N_per_W, intensity_W_m2, G_m2, k_unit):
    """Ablation recoil force ``F = Cm I G k`` (Karampudi 2019, Eq. 3.4/3.5).

    Parameters
    ----------
    coupling_N_per_W : float or (N,) array_like, N/W
        Momentum coupling Cm (1 dyne/W = 1e-5 N/W).
    intensity_W_m2 : float or (N,) array_like, W/m^2
        Time-averaged intensity at the target (0 when the laser is off).
    G_m2 : (3, 3) array_like, m^2
        Area matrix in eci.
    k_unit : (3,) or (3, N) array_like
        Unit propagation vector of the beam, station to target, eci.

    Returns
    -------
    (3,) or (3, N) ndarray, N
        The force pushes the target along +k for a sphere or cube.

    Notes
    -----
    Linear in Cm and I: no ablation threshold, saturation or plasma shielding. The beam is
    assumed to overfill the target uniformly.
    """
    G = np.asarray(G_m2, dtype=np.float64)
    k = np.asarray(k_unit, dtype=np.float64)
    gain = np.asarray(coupling_N_per_W, dtype=np.float64) * np.asarray(intensity_W_m2,
                                                                        dtype=np.float64)
    return gain * (G @ k)


def laser_acceleration_m_s2(coupling_N_per_W, intensity_W_m2, G_m2, k_unit, mass_kg):
    """Ablation recoil acceleration ``a = Cm I G k / m`` (Karampudi 2019, Eq. 3.5).

    Parameters
    ----------
    coupling_N_per_W : float or (N,) array_like, N/W
        Momentum coupling Cm.
    intensity_W_m2 : float or (N,) array_like, W/m^2
        Time-averaged intensity at the target.
    G_m2 : (3, 3) array_like, m^2
        Area matrix in eci.
    k_unit : (3,) or (3, N) array_like
        Unit propagation vector, eci.
    mass_kg : float or (N,) array_like, kg
        Target mass (constant: the ablated mass is neglected).

    Returns
    -------
    (3,) or (3, N) ndarray, m/s^2

    Notes
    -----
    As :func:`laser_force_N`; the mass loss by ablation is neglected (a few percent of the mass
    for a full de-orbit of a centimetre-size target).
    """
    return laser_force_N(coupling_N_per_W, intensity_W_m2, G_m2, k_unit) / np.asarray(
        mass_kg, dtype=np.float64)


def average_intensity_from_pulses_W_m2(pulse_duration_s, peak_intensity_W_m2,
                                       repetition_rate_Hz):
    """Time-averaged intensity of a pulse train: ``I = tau I_peak f_rep``.

    Parameters
    ----------
    pulse_duration_s : float or (N,) array_like, s
        Pulse duration tau.
    peak_intensity_W_m2 : float or (N,) array_like, W/m^2
        Intensity during a pulse.
    repetition_rate_Hz : float or (N,) array_like, Hz
        Pulse repetition rate.

    Returns
    -------
    float or (N,) ndarray, W/m^2

    Notes
    -----
    Rectangular pulses, duty cycle ``tau f_rep <= 1``. Linear in the pulse duration, as the
    thesis's Table 4.3 assumes (Karampudi 2019, Sec. 4.3); a real coupling coefficient also
    depends on tau and fluence, which this does not model.
    """
    tau = np.asarray(pulse_duration_s, dtype=np.float64)
    return (tau * np.asarray(peak_intensity_W_m2, dtype=np.float64)
            * np.asarray(repetition_rate_Hz, dtype=np.float64))[()]


def equivalent_cube_side_m(radius_m):
    """Side of the cube with the volume (so mass, at equal density) of a sphere of radius R.

    ``s = cbrt(4 pi / 3) R`` (Karampudi 2019, Sec. 3.3.5: 8.05996 cm for R = 5 cm).

    Parameters
    ----------
    radius_m : float or (N,) array_like, m

    Returns
    -------
    float or (N,) ndarray, m
    """
    return (np.cbrt(4.0 * np.pi / 3.0) * np.asarray(radius_m, dtype=np.float64))[()]


def mean_projected_area_m2(shape: str, radius_m: float | None = None,
                           side_m: float | None = None,
                           plate_area_m2: float | None = None) -> float:
    """Mean projected (cross-sectional) area, the drag reference area of a tumbling body.

    Sphere ``pi R^2``; a randomly tumbling convex body projects a quarter of its surface on
    average (Cauchy's formula): cube ``6 s^2 / 4 = 1.5 s^2``, thin plate ``2 A / 4 = A / 2``.

    Parameters
    ----------
    shape : {"sphere", "cube", "plate"} or Shape
    radius_m : float, m
        Sphere radius (sphere only).
    side_m : float, m
        Edge length (cube only).
    plate_area_m2 : float, m^2
        Area of one face (plate only).

    Returns
    -------
    float, m^2

    Notes
    -----
    Random tumbling with all orientations equally likely; a body with a fixed attitude relative
    to the flow has its own projected area instead.
    """
    s = Shape(shape)
    if s is Shape.SPHERE:
        return math.pi * float(_required(radius_m, "radius_m", s)) ** 2
    if s is Shape.CUBE:
        return 1.5 * float(_required(side_m, "side_m", s)) ** 2
    return 0.5 * float(_required(plate_area_m2, "plate_area_m2", s))


def thesis_sphere_coefficient_m2_kg(radius_m, mass_kg):
    """The thesis's printed sphere coefficient ``cbrt(9/96) pi R^2 / m`` (Eq. 3.7, 3.16, 3.39).

    Kept only to reproduce the thesis's own algorithm: it is ``cbrt(9/96) / (2/3) = 0.6814``
    times the correct ``(2/3) pi R^2 / m`` of :func:`area_matrix_sphere_m2` (an algebra slip in
    the thesis; the printed Eq. 3.6, ``cbrt(pi / (6 rho^2 m))``, is the correct value).

    Parameters
    ----------
    radius_m : float or (N,) array_like, m
        Sphere radius.
    mass_kg : float or (N,) array_like, kg
        Mass.

    Returns
    -------
    float or (N,) ndarray, m^2/kg
        The factor multiplying ``Cm I k`` in the thesis's acceleration.

    Notes
    -----
    Karampudi (2019), Eq. 3.7/3.16/3.39 as reconstructed on the model page
    (docs/thesis_model.md). Not physical: use the area matrix for the physics.
    """
    r = np.asarray(radius_m, dtype=np.float64)
    return (np.cbrt(9.0 / 96.0) * np.pi * r * r / np.asarray(mass_kg, dtype=np.float64))[()]
