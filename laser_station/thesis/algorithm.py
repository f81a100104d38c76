"""The thesis's own reduced de-orbit method, taken literally (Karampudi 2019, Ch. 3-4).

This is *not* the physics of this package (``laser_station.physics`` and the engine do that
correctly). It reproduces what the thesis computes, with its printed coefficients and its
equations, so that a report can show the thesis's numbers, the thesis's method and the physical
simulation side by side. Wherever the thesis leaves a choice open, the choice made here is
listed in :data:`READINGS` (short name, what the thesis says / what we chose / why).

The method (Sec. 3.5, 4.1-4.3)
------------------------------
1. **Engagement** (30 s): the laser acceleration of the printed Eq. 3.16 (sphere coefficient
   ``cbrt(9/96) pi R^2 / m``, 0.681 of the correct one) along a *fixed* propagation vector
   ``k = cos(eps) e_theta + sin(eps) e_r`` at the station (Eq. 3.17), projected on a fixed
   velocity direction, lowers the perigee radius by Eq. 3.38,
   ``dr_p = 4 a v r_p v' dt_e / (mu (1 - 2a/r_p - a v^2/mu))``.
2. **Drag phase**: King-Hele's decay (Eq. 3.44-3.49, leading order) from the post-engagement
   orbit until its eccentricity has dropped by 5 % (Sec. 3.5.4), the perigee following
   Eq. 3.45.
3. Repeat until the perigee radius reaches 6498 km (120 km); the total time is the sum of the
   engagement and drag times (Eq. 3.51).

With ``a = r_p / (1 - e)`` and ``v`` the perigee speed, Eq. 3.35 reduces exactly to
``r_p' = -2 r_p v' / v``: half the physical ``4 r dv / v`` of a tangential burn, with the sign
flipped, so that a push *along* the velocity lowers the perigee in the thesis's model.

Everything is ROS-free, numpy/scipy only, SI units inside (``cm_dyne_per_W`` is the one
thesis-unit input, converted once by :func:`coupling_N_per_W`).
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from laser_station.physics.analytic import (
    king_hele_decay,
    king_hele_lifetime_s,
    quasi_circular_deorbit,
    single_impulse_deorbit,
)
from laser_station.physics.atmosphere import ExponentialAtmosphere, PiecewiseExponentialAtmosphere
from laser_station.physics.constants import (
    N_PER_W_PER_DYNE_PER_W,
    MU_EARTH_m3_s2,
    R_EARTH_WGS84_m,
    THESIS_TU_s,
)
from laser_station.physics.drag import thesis_rotation_factor
from laser_station.physics.laser import (
    equivalent_cube_side_m,
    mean_projected_area_m2,
    thesis_sphere_coefficient_m2_kg,
)
from laser_station.thesis import baseline

MU = MU_EARTH_m3_s2

READINGS = [
    ("sphere coefficient",
     "The thesis prints cbrt(9/96) pi R^2 / m (Eq. 3.7, 3.16, 3.39), "
     "{sphere_coefficient_ratio:.3f} times the correct (2/3) pi R^2 / m of its own Eq. 3.6. "
     "We use the printed value "
     "(laser.thesis_sphere_coefficient_m2_kg), because it is what the thesis's algorithm "
     "uses; for a cube the printed s^2 / m (correct), s = cbrt(4 pi / 3) R (Eq. 3.13)."),
    ("mass",
     "Sec. 3.5.4 and 4.3 state a {mass_kg:g} kg sphere of radius {radius_cm:g} cm, but the "
     "canonical units set '1 MU equal to 1 kg (mass of the debris)' (Sec. 3.3.3). We use "
     "ThesisCase.mass_kg = {mass_kg:g} kg as stated, in both the laser and the drag terms. The "
     "{check_mass_kg:g} kg reading is one field away (mass_kg={check_mass_kg:.1f}) and is not the "
     "default because the text states {mass_kg:g} kg four times; it matters most for Fig. 3.7, "
     "whose plotted range (about {fig_3_7_published_first_LU:.2f} to "
     "{fig_3_7_published_last_LU:.2f} LU for Cm = {fig_3_7_cm_first}..{fig_3_7_cm_last}) "
     "{fig_3_7_1kg_words} with {check_mass_kg:g} kg ({fig_3_7_1kg_first_LU:.3f} to "
     "{fig_3_7_1kg_last_LU:.3f} LU), {fig_3_7_stated_words} with {mass_kg:g} kg "
     "({fig_3_7_first_LU:.3f} LU at Cm = {fig_3_7_cm_first})."),
    ("propagation vector k",
     "Eq. 3.17: k = cos(eps) e_theta + sin(eps) e_r at the station's colatitude theta and "
     "longitude phi, with e_r, e_theta from the clean Eq. 3.19 (the printed Cartesian "
     "expansion, Eq. 3.21-3.23, has sign and term errors). k is fixed in the inertial frame for "
     "the whole run ('the angle eps is considered constant throughout the ablation process', "
     "Sec. 4.1). For theta = {theta_deg:g}, phi = {phi_deg:g} and eps = {eps_deg:g} deg, "
     "k = ({k_x:.3f}, {k_y:.3f}, {k_z:.3f})."),
    ("projection of k on the velocity",
     "The thesis never states the debris's position or orbit plane. We take the canonical "
     "initial state of its propagations, r = (1, 0, 0) LU, v = (0, 1, 0) LU/TU (an equatorial "
     "orbit, Sec. 3.3.3), and, since the thesis treats every engagement as happening at the "
     "same point B, keep that geometry at every engagement: the fixed along-track projection "
     "is k_y = sin(phi) cos(theta - eps) ({k_y:.3f} at {theta_deg:g}/{phi_deg:g}/{eps_deg:g}), "
     "the radial one k_x, the out-of-plane one k_z. This reading makes theta, phi and eps "
     "matter, as Fig. 4.1 and Table 4.1 say they do; a line-of-sight k (the physics) is in the "
     "engine, not here."),
    ("how v' enters Eq. 3.35/3.38",
     "v' is the signed along-track laser acceleration, coefficient x Cm x I x k_y, held "
     "constant over the {engagement_s:g} s engagement (Eq. 3.36-3.38 multiply the rate by "
     "dt_e). a is the current semi-major axis, r_p the current perigee radius, v the perigee "
     "speed sqrt(mu (1 + e) / r_p) (the thesis evaluates everything at 'point B, the perigee', "
     "Sec. 3.5.1), not the {published_speed_km_s:.2f} km/s of Sec. 3.5.4 (the circular speed "
     "at {start_radius_km:g} km is {circular_speed_km_s:.3f} km/s). Eq. 3.35 then reduces to "
     "r_p' = -2 r_p v' / v: with k_y > 0 (a push along the velocity) the perigee falls, as in "
     "the thesis; with k_y < 0 it rises and the debris never de-orbits (deorbited=False)."),
    ("state after an engagement",
     "r_p: the old perigee plus Eq. 3.38. e: 'the orbital elements can be calculated from the "
     "radius r and velocity vector v' (Sec. 3.5.1), i.e. Eq. 3.29 (the correct osculating e "
     "from r, |v| and the radial speed v_r) at r = the old perigee radius with the velocity "
     "v_p e_y + dv k, dv = coefficient Cm I dt_e (Eq. 3.16, 3.24). a: r_p / (1 - e) "
     "(Eq. 3.25), so that the carried r_p, a, e are one orbit. The thesis's Eq. 3.28/3.31 "
     "were not integrated instead, because together with Eq. 3.35 they keep e exactly 0 for a "
     "circle (da = dr_p, de = 0), which leaves the '{drop_percent:g} % drop of e' drag phase "
     "undefined; the thesis shows e after engagements up to {published_max_e_axis:g} on the "
     "axes of Fig. 4.6-4.7 and {published_max_e_text:g} in its text."),
    ("drag phase",
     "King-Hele's leading-order law as printed, (e/e0)^2 = 1 - T_d / T_L with T_L = "
     "beta a0 e0^2 / 2 and B of Eq. 3.49 (analytic.king_hele_decay, order=0), from the "
     "post-engagement (a, e, r_p), run until e = {e_kept:.2f} e_start ('a 5 percent drop of "
     "its value resulted from the laser force', Sec. 3.5.4), i.e. for (1 - {e_kept:.2f}^2) = "
     "{drag_phase_percent:.2f} % of the King-Hele lifetime; the perigee follows King-Hele's "
     "perigee law (Eq. 3.45). If the perigee reaches the target within a phase, the phase is "
     "cut at that instant."),
    ("density and scale height",
     "Density {density0_kg_m3:.3g} kg/m^3 at {density0_altitude_km:g} km (Sec. 3.5.4); a scale "
     "height that grows with altitude (Fig. 3.10). We use Vallado's (2013) Table 8-4, scaled "
     "through {density0_kg_m3:.3g} at the start altitude (height above the "
     "{earth_radius_km:.3f} km sphere), and at each drag phase the density and band scale "
     "height at that phase's initial perigee, held constant over the phase (King-Hele's theory "
     "needs a constant H). ThesisCase.scale_height_m switches to a single exponential through "
     "the same anchor."),
    ("ballistic coefficient and rotation",
     "b = S Cd / m (Eq. 3.41) with Cd = {drag_coefficient:g} and S the mean cross-section "
     "(pi R^2 for the sphere, {cube_drag_area_per_side2:g} s^2 for a tumbling cube): the thesis "
     "calls S a 'surface area', but only the cross-section makes Eq. 3.40 a drag law. "
     "f = 1 - omega_E r_p cos(i) / v_p (Eq. 3.50) at the phase's perigee, with "
     "i = ThesisCase.inclination_deg = {thesis_inclination_deg:g} (the equatorial canonical "
     "frame above)."),
    ("when the loop stops",
     "After each engagement and each drag phase: stop when r_p <= {target_radius_km:g} km (the "
     "thesis's target, Sec. 4.2), after at most ThesisCase.max_engagements engagements "
     "(deorbited=False then). The engagements are counted; the total time is the sum of the "
     "engagement and drag times (Eq. 3.51); the first engagement is at t = 0."),
    ("drag only (Cm = 0, tau = 0)",
     "The thesis's King-Hele e-law has no e to drop for a circular orbit. We use King-Hele's "
     "circular limit (z -> 0) in the constant scale height at the start perigee: "
     "a0 - a = -H ln(1 - t / L0), L0 = H / (f^2 b rho0 sqrt(mu a0)), so the time to fall "
     "from r0 to the target is L0 (1 - exp(-(r0 - r_t) / H)); for e0 > 0, the e-law until "
     "the perigee law reaches the target."),
    ("pulse duration (Table 4.3)",
     "Eq. 4.1 (E = I tau A) makes the energy, so the delivered impulse, linear in tau; the "
     "text calls tau a 'pulse duration multiplier'. With pulse_duration_ns set, the intensity "
     "is intensity_W_m2 x tau / {reference_pulse_ns:g} ns: the reference duration is "
     "{reference_pulse_ns:g} ns because Table 4.3's tau = 0 row is the drag-only row and its "
     "tau = {reference_pulse_ns:g} ns row has {published_tau_1_engagements} engagements, "
     "{tau_row_words} Table 4.2's Cm = {table_4_3_cm:g} row ({published_cm_1_engagements}), so "
     "tau = {reference_pulse_ns:g} ns is the baseline laser. Run Table 4.3 with Cm = "
     "{table_4_3_cm:g} dyne/W for that reason (the thesis does not state the Cm it used)."),
    ("continuous thrust (Fig. 3.5-3.7)",
     "Two-body motion with a constant acceleration of the printed magnitude, anti-parallel to "
     "the velocity (Sec. 3.3.3-3.3.5), integrated numerically (DOP853) from the perigee of "
     "the start orbit (circular {start_radius_km:g} km, or e = {fig_3_6_e0:g} with perigee "
     "{start_radius_km:g} km); no drag, no Earth surface (the thesis plots radii below it). "
     "Integration stops at a {floor_radius_km:g} km radius and later samples are NaN."),
]
"""Every reading of the thesis that had to be chosen: ``(short name, explanation)``.

The numbers in the explanations are ``{name:spec}`` fields (``str.format``): inputs of
:class:`ThesisCase` and :mod:`~laser_station.thesis.baseline`, published values and results of
this module, which :func:`laser_station.reproduce.derived.readings_values` computes, so that the
text cannot drift from the code. ``fig_3_7_1kg_words``, ``fig_3_7_stated_words`` and
``tau_row_words`` are phrases chosen by a comparison (1 kg and stated-mass results against the
published range; Table 4.3's tau = 1 ns row against Table 4.2's Cm = 1 row).
"""


@dataclass(frozen=True)
class ThesisCase:
    """One case of the thesis's reduced algorithm (defaults: Karampudi 2019, Sec. 3.5.4).

    Attributes
    ----------
    cm_dyne_per_W : float, dyne/W
        Coupling coefficient in the thesis's unit (1 dyne/W = 1e-5 N/W); 0 for drag only.
    intensity_W_m2 : float, W/m^2
        Laser intensity at the debris (50 W/cm^2).
    mass_kg : float, kg
        Debris mass.
    radius_m : float, m
        Sphere radius (the cube's side is ``cbrt(4 pi / 3) R``, Eq. 3.13).
    shape : {"sphere", "cube"}
    eps_deg, theta_deg, phi_deg : float, deg
        Laser elevation, station colatitude and longitude (Eq. 3.17).
    engagement_s : float, s
        Duration of one engagement.
    r0_m : float, m
        Start perigee radius (the circular radius for ``e0 = 0``).
    e0 : float
        Start eccentricity.
    rp_target_m : float, m
        Target perigee radius.
    density0_kg_m3 : float, kg/m^3
        Density at the start altitude ``r0 - R_E``.
    drag_coefficient : float
        Cd.
    pulse_duration_ns : float or None, ns
        If set, the intensity is ``intensity_W_m2 * tau / reference_pulse_duration_ns``
        (Table 4.3); None uses ``intensity_W_m2`` as given.
    reference_pulse_duration_ns : float, ns
        The duration at which the intensity is ``intensity_W_m2`` (1 ns, see READINGS).
    inclination_deg : float, deg
        Inclination used only in the rotation factor f (Eq. 3.50).
    scale_height_m : float or None, m
        None: the anchored Vallado Table 8-4; a value: one exponential band of that H.
    eccentricity_drop : float
        Fraction by which e falls in each drag phase (0.05, Sec. 3.5.4).
    max_engagements : int
        Give up (``deorbited=False``) after this many engagements.
    """

    cm_dyne_per_W: float = baseline.COUPLING_dyne_W
    intensity_W_m2: float = baseline.INTENSITY_W_m2
    mass_kg: float = baseline.MASS_kg
    radius_m: float = baseline.RADIUS_m
    shape: str = "sphere"
    eps_deg: float = baseline.MIN_ELEVATION_deg
    theta_deg: float = baseline.STATION_THETA_deg
    phi_deg: float = baseline.STATION_PHI_deg
    engagement_s: float = baseline.ENGAGEMENT_s
    r0_m: float = baseline.START_RADIUS_m
    e0: float = 0.0
    rp_target_m: float = baseline.THESIS_TARGET_PERIGEE_RADIUS_m
    density0_kg_m3: float = baseline.DENSITY0_kg_m3
    drag_coefficient: float = baseline.DRAG_COEFFICIENT
    pulse_duration_ns: float | None = None
    reference_pulse_duration_ns: float = 1.0
    inclination_deg: float = 0.0
    scale_height_m: float | None = None
    eccentricity_drop: float = 0.05
    max_engagements: int = 1000

    def __post_init__(self):
        if self.shape not in ("sphere", "cube"):
            raise ValueError(f"shape = {self.shape!r}; expected 'sphere' or 'cube'")
        if not (self.mass_kg > 0.0 and self.radius_m > 0.0 and self.engagement_s > 0.0):
            raise ValueError("mass_kg, radius_m and engagement_s must be > 0")
        if not 0.0 <= self.e0 < 1.0:
            raise ValueError(f"e0 = {self.e0!r}; expected 0 <= e0 < 1")
        if not 0.0 < self.eccentricity_drop < 1.0:
            raise ValueError(f"eccentricity_drop = {self.eccentricity_drop!r}; expected (0, 1)")


@dataclass(frozen=True)
class ThesisResult:
    """Outcome of :func:`thesis_deorbit`.

    Attributes
    ----------
    engagements : int
        Number of 30 s engagements.
    total_time_s, total_time_TU : float, s and TU
        Sum of engagement and drag times (Eq. 3.51); 1 TU = 849.27 s.
    engagement_time_s, drag_time_s : float, s
        The two parts of the total.
    deorbited : bool
        Whether the perigee reached ``rp_target_m``.
    t_s, rp_m, a_m, e : (K,) ndarray, s, m, m, -
        One row per phase boundary: the start, then after each engagement and drag phase.
    phase : tuple of str
        ``"start"``, ``"engagement"`` or ``"drag"`` for each row.
    """

    engagements: int
    total_time_s: float
    total_time_TU: float
    engagement_time_s: float
    drag_time_s: float
    deorbited: bool
    t_s: np.ndarray
    rp_m: np.ndarray
    a_m: np.ndarray
    e: np.ndarray
    phase: tuple


class ContinuousThrust(NamedTuple):
    """Radius and osculating apsides under continuous anti-velocity thrust, shaped like t_s.

    Attributes
    ----------
    r_m, rp_m, ra_m : (N,) ndarray, m
        Radius, perigee and apogee radius; NaN after the orbit reached 1000 km radius.
    """

    r_m: np.ndarray
    rp_m: np.ndarray
    ra_m: np.ndarray


# --- laser ------------------------------------------------------------------------------------

def coupling_N_per_W(case: ThesisCase) -> float:
    """Coupling coefficient in SI: ``Cm [dyne/W] * 1e-5``, N/W."""
    return case.cm_dyne_per_W * N_PER_W_PER_DYNE_PER_W


def effective_intensity_W_m2(case: ThesisCase) -> float:
    """Intensity used by the algorithm, W/m^2.

    ``I`` as given, or ``I tau / tau_ref`` when ``pulse_duration_ns`` is set (Eq. 4.1, Table
    4.3: the delivered energy is linear in the pulse duration; tau_ref = 1 ns, see READINGS).
    """
    if case.pulse_duration_ns is None:
        return case.intensity_W_m2
    return case.intensity_W_m2 * case.pulse_duration_ns / case.reference_pulse_duration_ns


def thesis_coefficient_m2_kg(case: ThesisCase) -> float:
    """The thesis's factor multiplying ``Cm I k`` (Eq. 3.7/3.16), m^2/kg.

    Sphere: the printed ``cbrt(9/96) pi R^2 / m`` (0.681 of the correct value); cube:
    ``s^2 / m``, ``s = cbrt(4 pi / 3) R`` (Eq. 3.13).
    """
    if case.shape == "sphere":
        return float(thesis_sphere_coefficient_m2_kg(case.radius_m, case.mass_kg))
    return float(equivalent_cube_side_m(case.radius_m)) ** 2 / case.mass_kg


def thesis_acceleration_m_s2(case: ThesisCase) -> float:
    """Magnitude of the thesis's laser acceleration ``coefficient Cm I``, m/s^2 (Eq. 3.16)."""
    return thesis_coefficient_m2_kg(case) * coupling_N_per_W(case) * effective_intensity_W_m2(case)


def propagation_vector(theta_deg: float, phi_deg: float, eps_deg: float) -> np.ndarray:
    """Laser propagation vector ``k = cos(eps) e_theta + sin(eps) e_r`` (Eq. 3.17).

    Parameters
    ----------
    theta_deg, phi_deg : float, deg
        Colatitude and longitude of the station in the inertial frame.
    eps_deg : float, deg
        Elevation of the beam above the local horizon.

    Returns
    -------
    (3,) ndarray
        Unit vector, inertial Cartesian components, with
        ``e_r = (sin th cos ph, sin th sin ph, cos th)`` and
        ``e_theta = (cos th cos ph, cos th sin ph, -sin th)`` (the clean Eq. 3.19-3.21).
    """
    th, ph, ep = np.radians([theta_deg, phi_deg, eps_deg])
    e_r = np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
    e_theta = np.array([math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), -math.sin(th)])
    return math.cos(ep) * e_theta + math.sin(ep) * e_r


def perigee_rate_m_s(a_m, v_m_s, rp_m, vdot_m_s2, mu_m3_s2=MU):
    """The thesis's perigee-radius rate, Eq. 3.35 (as printed).

    ``r_p' = 4 a v r_p v' / (mu (1 - 2a/r_p - a v^2/mu))``.

    Parameters
    ----------
    a_m : float or array_like, m
        Semi-major axis.
    v_m_s : float or array_like, m/s
        Speed at the point treated as the perigee.
    rp_m : float or array_like, m
        Perigee radius.
    vdot_m_s2 : float or array_like, m/s^2
        Signed along-track acceleration.
    mu_m3_s2 : float, m^3/s^2

    Returns
    -------
    float or ndarray, m/s

    Notes
    -----
    Not physical: it treats the current radius as the perigee. For a circle (``a = r_p = r``,
    ``v^2 = mu / r``) it is ``-2 r v' / v``, half the ``4 r v' / v`` by which a tangential
    burn moves the opposite apsis, with the sign flipped.
    """
    a = np.asarray(a_m, dtype=np.float64)
    v = np.asarray(v_m_s, dtype=np.float64)
    rp = np.asarray(rp_m, dtype=np.float64)
    den = mu_m3_s2 * (1.0 - 2.0 * a / rp - a * v * v / mu_m3_s2)
    return (4.0 * a * v * rp * np.asarray(vdot_m_s2, dtype=np.float64) / den)[()]


def eccentricity_from_state(r_m, v_m_s, v_radial_m_s, mu_m3_s2=MU):
    """Eccentricity from radius, speed and radial speed, Eq. 3.29.

    ``e = sqrt((2 mu - r v^2) r v_r^2 + (mu - r v^2)^2) / mu`` (exact two-body).

    Parameters
    ----------
    r_m : float, m
    v_m_s : float, m/s
        Speed |v|.
    v_radial_m_s : float, m/s
        Radial component of v.
    mu_m3_s2 : float, m^3/s^2

    Returns
    -------
    float
    """
    rv2 = r_m * v_m_s * v_m_s
    return math.sqrt(max((2.0 * mu_m3_s2 - rv2) * r_m * v_radial_m_s**2
                         + (mu_m3_s2 - rv2) ** 2, 0.0)) / mu_m3_s2


# --- drag -------------------------------------------------------------------------------------

def _atmosphere(case: ThesisCase):
    h0 = case.r0_m - R_EARTH_WGS84_m
    if case.scale_height_m is None:
        return PiecewiseExponentialAtmosphere.vallado(case.density0_kg_m3, h0)
    return ExponentialAtmosphere(case.density0_kg_m3, h0, case.scale_height_m)


def _density_and_scale_height(atmosphere, rp_m: float) -> tuple[float, float]:
    h = rp_m - R_EARTH_WGS84_m  # the thesis's altitude above the sphere
    rho = float(atmosphere.density_kg_m3(h))
    if isinstance(atmosphere, ExponentialAtmosphere):
        return rho, atmosphere.scale_height_m
    return rho, float(atmosphere.local_scale_height_m(h))


def thesis_ballistic_coefficient_m2_kg(case: ThesisCase) -> float:
    """``b = S Cd / m`` (Eq. 3.41), S the mean cross-section (pi R^2; 1.5 s^2 for the cube)."""
    if case.shape == "sphere":
        area = mean_projected_area_m2("sphere", radius_m=case.radius_m)
    else:
        area = mean_projected_area_m2("cube", side_m=float(equivalent_cube_side_m(case.radius_m)))
    return case.drag_coefficient * area / case.mass_kg


def _rotation_factor(case: ThesisCase, rp_m: float, e: float) -> float:
    v_p = math.sqrt(MU * (1.0 + e) / rp_m)
    return float(thesis_rotation_factor(rp_m, v_p, math.radians(case.inclination_deg)))


def thesis_drag_phase(case: ThesisCase, a_m: float, e: float, rp_target_m: float | None = None):
    """One drag phase: King-Hele decay until e has dropped by ``case.eccentricity_drop``.

    ``(e / e0)^2 = 1 - T_d / T_L`` (Eq. 3.46, leading order), so the phase lasts
    ``(1 - (1 - drop)^2) L0``, ``L0 = T_L tau0 / B`` (Eq. 3.47-3.49, the King-Hele lifetime);
    a and r_p follow King-Hele's perigee law (Eq. 3.45), via
    :func:`~laser_station.physics.analytic.king_hele_decay` with ``order=0``.

    Parameters
    ----------
    case : ThesisCase
        Drag data (Cd, mass, shape, atmosphere, inclination).
    a_m : float, m
        Semi-major axis at the start of the phase.
    e : float
        Eccentricity at the start of the phase, 0 < e < 1.
    rp_target_m : float or None, m
        If the perigee reaches this radius within the phase, the phase ends there.

    Returns
    -------
    (dt_s, a_m, e, rp_m) : tuple of float
        Phase duration (s) and the elements at its end.

    Notes
    -----
    Density and scale height at the phase's initial perigee, constant over the phase. The
    thesis applies this at e of 1e-3 to 1e-2, outside King-Hele's domain (e0 >~ 0.02); this
    reproduces the thesis, it does not endorse it.
    """
    rp0 = a_m * (1.0 - e)
    rho, H = _density_and_scale_height(_atmosphere(case), rp0)
    b = thesis_ballistic_coefficient_m2_kg(case)
    f = _rotation_factor(case, rp0, e)
    args = (a_m, e, rho, H, b, f, MU, 0)
    L0 = king_hele_lifetime_s(*args)
    dt = (1.0 - (1.0 - case.eccentricity_drop) ** 2) * L0
    end = king_hele_decay(dt, *args)
    if rp_target_m is not None and float(end.rp_m) <= rp_target_m < rp0:
        dt = brentq(lambda t: float(king_hele_decay(t, *args).rp_m) - rp_target_m, 0.0, dt,
                    xtol=1e-6, rtol=1e-12)
        end = king_hele_decay(dt, *args)
    return float(dt), float(end.a_m), float(end.e), float(end.rp_m)


def thesis_drag_only_lifetime_s(case: ThesisCase) -> float:
    """The thesis's drag-only time from the start orbit to ``rp_target_m`` (Cm = 0 row).

    Circular start (``e0 = 0``): King-Hele's circular limit in a constant scale height H,
    ``a0 - a = -H ln(1 - t / L0)``, ``L0 = H / (f^2 b rho0 sqrt(mu a0))``, so
    ``t = L0 (1 - exp(-(r0 - r_t) / H))``. Eccentric start: King-Hele's e-law (Eq. 3.46,
    leading order) until its perigee law reaches the target (or its lifetime).

    Parameters
    ----------
    case : ThesisCase
        Start orbit, target and drag data; the laser fields are ignored.

    Returns
    -------
    float, s

    Notes
    -----
    H and rho at the start perigee, held constant (King-Hele's constant-H theory): in the
    anchored Vallado atmosphere the real scale height falls from 37 km to below 10 km on the
    way to 120 km, which this ignores, as the thesis does.
    """
    rp0 = case.r0_m
    if rp0 <= case.rp_target_m:
        return 0.0
    rho, H = _density_and_scale_height(_atmosphere(case), rp0)
    b = thesis_ballistic_coefficient_m2_kg(case)
    f = _rotation_factor(case, rp0, case.e0)
    if case.e0 == 0.0:
        L0 = H / (f * f * b * rho * math.sqrt(MU * case.r0_m))
        return L0 * -math.expm1(-(case.r0_m - case.rp_target_m) / H)
    a0 = rp0 / (1.0 - case.e0)
    args = (a0, case.e0, rho, H, b, f, MU, 0)
    L0 = king_hele_lifetime_s(*args)
    t_end = L0 * (1.0 - 1e-12)
    if float(king_hele_decay(t_end, *args).rp_m) > case.rp_target_m:
        return float(L0)
    return float(brentq(lambda t: float(king_hele_decay(t, *args).rp_m) - case.rp_target_m,
                        0.0, t_end, xtol=1e-6, rtol=1e-12))


# --- the algorithm ----------------------------------------------------------------------------

def thesis_deorbit(case: ThesisCase) -> ThesisResult:
    """The thesis's reduced de-orbit algorithm (Karampudi 2019, Sec. 3.5, 4.2-4.3).

    Alternates 30 s engagements, each lowering the perigee by Eq. 3.38 with the printed
    coefficient and the fixed projection of k (Eq. 3.16-3.17), with King-Hele drag phases that
    end when e has dropped by 5 % (Eq. 3.44-3.49), until the perigee reaches the target; the
    total time is Eq. 3.51. Every reading is in :data:`READINGS`.

    Parameters
    ----------
    case : ThesisCase

    Returns
    -------
    ThesisResult

    Notes
    -----
    Reproduces the thesis's method, not the physics: the thesis's perigee rate has a factor 2
    and a sign slip, k is fixed in inertial space rather than a line of sight, and the drag
    phases end at an eccentricity drop rather than at the next pass.
    """
    rp = case.r0_m
    e = case.e0
    a = rp / (1.0 - e)
    rows = [(0.0, rp, a, e, "start")]
    accel = thesis_acceleration_m_s2(case)
    if accel == 0.0 or rp <= case.rp_target_m:
        dt = thesis_drag_only_lifetime_s(case) if rp > case.rp_target_m else 0.0
        if dt > 0.0:
            rows.append((dt, case.rp_target_m, case.rp_target_m, 0.0, "drag"))  # stays circular
        return _result(rows, 0, 0.0, dt, True, case)

    k = propagation_vector(case.theta_deg, case.phi_deg, case.eps_deg)
    k_radial, k_along, k_normal = k  # canonical point B: r along x, v along y
    dt_e = case.engagement_s
    dv = accel * dt_e
    t = t_eng = t_drag = 0.0
    n = 0
    deorbited = False
    while n < case.max_engagements:
        v_p = math.sqrt(MU * (1.0 + e) / rp)
        rp_new = rp + float(perigee_rate_m_s(a, v_p, rp, accel * k_along)) * dt_e
        v_r, v_t, v_n = dv * k_radial, v_p + dv * k_along, dv * k_normal
        e = eccentricity_from_state(rp, math.sqrt(v_r**2 + v_t**2 + v_n**2), v_r)
        rp = rp_new
        a = rp / (1.0 - e)
        n += 1
        t += dt_e
        t_eng += dt_e
        rows.append((t, rp, a, e, "engagement"))
        if rp <= case.rp_target_m:
            deorbited = True
            break
        if e <= 0.0:
            break
        dt, a, e, rp = thesis_drag_phase(case, a, e, case.rp_target_m)
        t += dt
        t_drag += dt
        rows.append((t, rp, a, e, "drag"))
        if rp <= case.rp_target_m * (1.0 + 1e-12):
            deorbited = True
            break
    return _result(rows, n, t_eng, t_drag, deorbited, case)


def _result(rows, n, t_eng, t_drag, deorbited, case) -> ThesisResult:
    t_s, rp_m, a_m, e, phase = zip(*rows, strict=True)
    total = t_eng + t_drag
    return ThesisResult(
        engagements=int(n), total_time_s=float(total), total_time_TU=float(total / THESIS_TU_s),
        engagement_time_s=float(t_eng), drag_time_s=float(t_drag), deorbited=bool(deorbited),
        t_s=np.array(t_s), rp_m=np.array(rp_m), a_m=np.array(a_m), e=np.array(e),
        phase=tuple(phase))


# --- Chapter 3 figures ------------------------------------------------------------------------

def thesis_fig_3_4(dr_km, case: ThesisCase | None = None):
    """Fig. 3.4: single-impulse and quasi-circular de-orbit times against the radius change.

    The thesis's acceleration (printed coefficient, Eq. 3.7; default case: 0.1 kg sphere of
    5 cm, Cm = 2 dyne/W, 50 W/cm^2) in Eq. 3.8-3.10 (single impulse) and Eq. 3.12
    (quasi-circular), from the circular ``case.r0_m`` (6600 km) to ``r0 - dr``.

    Parameters
    ----------
    dr_km : float or (N,) array_like, km
        Radius change, 0 < dr < r0.
    case : ThesisCase or None
        Debris and laser; None for the default case.

    Returns
    -------
    (single_impulse_time_s, quasi_circular_time_s) : float or (N,) ndarray, s
        Delta-v divided by the constant acceleration; their ratio is about 1/2 for small dr.
    """
    case = ThesisCase() if case is None else case
    r_f = case.r0_m - 1.0e3 * np.asarray(dr_km, dtype=np.float64)
    accel = thesis_acceleration_m_s2(case)
    single = single_impulse_deorbit(case.r0_m, r_f, accel).time_s
    quasi = quasi_circular_deorbit(case.r0_m, r_f, accel).time_s
    return single, quasi


FLOOR_RADIUS_m = 1000.0e3  # stop the thrust integration well before the 1/r^2 singularity


def thesis_continuous_thrust(case: ThesisCase, t_s) -> ContinuousThrust:
    """Fig. 3.5/3.6: the orbit under continuous anti-velocity laser thrust, thesis's model.

    ``r'' = -mu r / |r|^3 - A v / |v|`` (Eq. 3.2 with p of Eq. 3.7 along -v, Sec. 3.3.3-3.3.4),
    ``A`` the printed-coefficient acceleration, from the perigee of the start orbit
    (``case.r0_m``, ``case.e0``: circular 6600 km, or e = 0.1 with perigee 6600 km).

    Parameters
    ----------
    case : ThesisCase
    t_s : (N,) array_like, s
        Times since the start, >= 0, non-decreasing.

    Returns
    -------
    ContinuousThrust
        Radius, osculating perigee and apogee radius at ``t_s``, m.

    Notes
    -----
    Two-body, no drag, no Earth surface (the thesis's radii go below it); the integration
    (DOP853, rtol 1e-10) stops at a 1000 km radius, and later samples are NaN.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    accel = thesis_acceleration_m_s2(case)
    rp0 = case.r0_m
    y0 = np.array([rp0, 0.0, 0.0, math.sqrt(MU * (1.0 + case.e0) / rp0)])

    def rhs(_t, y):
        r = y[:2]
        v = y[2:]
        rn = math.hypot(r[0], r[1])
        vn = math.hypot(v[0], v[1])
        return np.concatenate([v, -MU * r / rn**3 - accel * v / vn])

    def floor(_t, y):
        return math.hypot(y[0], y[1]) - FLOOR_RADIUS_m

    floor.terminal = True
    n = t.size
    r = np.full(n, np.nan)
    rp = np.full(n, np.nan)
    ra = np.full(n, np.nan)
    if n == 0:
        return ContinuousThrust(r, rp, ra)
    t_end = float(t.max())
    if t_end > 0.0:
        sol = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-6,
                        dense_output=True, events=floor)
        ok = t <= sol.t[-1]
        states = sol.sol(t[ok]) if np.any(ok) else np.empty((4, 0))
    else:
        ok = np.ones(n, dtype=bool)
        states = np.repeat(y0[:, None], n, axis=1)
    x, y, vx, vy = states
    rn = np.hypot(x, y)
    v2 = vx * vx + vy * vy
    a = 1.0 / (2.0 / rn - v2 / MU)
    h = x * vy - y * vx
    ecc = np.sqrt(np.maximum(1.0 - h * h / (MU * a), 0.0))
    r[ok], rp[ok], ra[ok] = rn, a * (1.0 - ecc), a * (1.0 + ecc)
    return ContinuousThrust(r, rp, ra)


def thesis_final_radius_after(case: ThesisCase, duration_s: float = 3600.0) -> float:
    """Fig. 3.7: the radius after ``duration_s`` of continuous anti-velocity thrust, m.

    :func:`thesis_continuous_thrust` at one time; compare ``replace(case, shape="cube")``
    (the equivalent cube, Eq. 3.13) with the sphere for Cm = 1..10 dyne/W.

    Parameters
    ----------
    case : ThesisCase
    duration_s : float, s
        Firing time (1 h in the thesis).

    Returns
    -------
    float, m
        NaN if the orbit reached a 1000 km radius first.
    """
    return float(thesis_continuous_thrust(case, [duration_s]).r_m[0])
