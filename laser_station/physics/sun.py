"""The Sun's position, the Earth's shadow and the Sun's elevation at a station (issue 23).

Pure numpy: no ROS, and not yet used by the engine, the tracker or the graph (see
``docs/design.md``, "The Sun and the Earth's shadow").

The Sun (:func:`sun_position_eci_m`)
------------------------------------
The low-accuracy solar coordinates of Meeus (1998, *Astronomical Algorithms*, 2nd ed., Ch. 25,
"accuracy 0.01 degree"), with ``T = (JD(TT) - 2451545.0) / 36525``::

    L0 = 280.46646 + 36000.76983 T + 0.0003032 T^2              mean longitude, deg
    M  = 357.52911 + 35999.05029 T - 0.0001537 T^2              mean anomaly, deg
    e  = 0.016708634 - 0.000042037 T - 0.0000001267 T^2          eccentricity
    C  = (1.914602 - 0.004817 T - 0.000014 T^2) sin M
         + (0.019993 - 0.000101 T) sin 2M + 0.000289 sin 3M      equation of the centre, deg
    R  = 1.000001018 (1 - e^2) / (1 + e cos(M + C))              distance, au
    lambda = L0 + C - 0.00569 - 0.00478 sin(Omega),  Omega = 125.04 - 1934.136 T
    eps = eps0(T) + 0.00256 cos(Omega)                          (eps0: IAU 1976, Eq. 22.2)

plus one term Meeus's series leaves out: the Earth's monthly motion about the Earth-Moon
barycentre, ``+ (mu / (1 + mu)) (a_Moon / 1 au) sin D = 6.4 arcsec sin D`` in ``lambda``
(``mu`` the Moon/Earth mass ratio, ``D`` the Moon's mean elongation, Meeus Eq. 47.2); it lowers
the largest error against astropy from 0.0094 to 0.0079 deg.

``lambda`` is the apparent longitude (aberration -0.00569 deg, the nutation's 18.6-year term in
longitude) on the true ecliptic and equinox of date, ``eps`` the true obliquity, so
``R [cos(lambda), cos(eps) sin(lambda), sin(eps) sin(lambda)]`` is in the true equator and
equinox of date. The project's "eci" is TEME (true equator, *mean* equinox): right ascension is
moved from the true to the mean equinox along the true equator by the equation of the
equinoxes, ``alpha_TEME = alpha_true - dpsi cos(eps)`` (up to 1.1 s of time, 0.0044 deg;
leaving it out would give errors to 0.013 deg). Neglected: the other nutation terms
(<= 1.3 arcsec) and the equation of the equinoxes' small terms (< 0.003 arcsec), the planets'
perturbations of the Earth's orbit (several arcsec each from Venus and Jupiter) and the
Moon's beyond the term above: what the remaining 0.008 deg is.

Why not the Astronomical Almanac's low-precision Sun (Section C, ``L = 280.460 + 0.9856474 n``,
``g = 357.528 + 0.9856003 n``, ``lambda = L + 1.915 sin g + 0.020 sin 2g``; Vallado 2013,
Algorithm 29, has the same with more digits): it is this series truncated to first order in
T, the equation of the centre's secular decrease (0.0024 deg by 2050) dropped. Measured
against astropy at the test's 400 dates of 2000-2050, with the conversion to TEME above, its
direction errs by up to 0.0109 deg (0.0104 deg with Vallado's digits; 0.0103 and 0.0098 deg
as published, without nutation): at or over the 0.01 deg asked for, with no margin. Meeus's
series errs by up to 0.0094 deg, and by 0.0079 deg with the Moon's term.

Time: UTC (as everywhere in the project) plus TT - UTC = 69.184 s (``constants.TT_MINUS_UTC_s``,
exact since 2017; 5 s too large in 2000, i.e. 0.00006 deg of solar longitude); TDB - TT
(< 2 ms) is neglected.

The shadow (:func:`shadow_function`)
------------------------------------
A conical umbra and penumbra: the Earth a sphere of the WGS84 equatorial radius, the Sun a
sphere of the IAU nominal radius (Montenbruck & Gill 2000, *Satellite Orbits*, Sec. 3.4.2). Seen
from the target, the Sun's disc has the apparent radius ``a = asin(R_sun / |r_sun - r|)``, the
Earth's ``b = asin(R_earth / |r|)``, and their centres are ``c`` apart; the lit fraction ``nu``
is 1 minus the covered fraction of the Sun's disc. An oblate Earth's silhouette is up to
``a - b_polar = 21 km`` smaller where the grazing ray passes near a pole; for a 600 km orbit that
moves an entry or exit by up to about 7 s (``docs/design.md``), and the atmosphere (refraction,
absorption below some 50 km) by a similar amount the other way: neither is modelled.

Vectors are ``(3,)`` or ``(3, N)`` ndarrays in SI units; times are UTC Julian dates (day) and
``t_s``, float seconds after an epoch.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from laser_station.physics._arrays import as_vec3 as _as_vec3
from laser_station.physics._arrays import out as _out
from laser_station.physics.constants import (
    ARCSEC_PER_DEG,
    EARTH_ORBIT_ECCENTRICITY,
    MOON_EARTH_MASS_RATIO,
    AU_m,
    DAYS_PER_JULIAN_CENTURY_day,
    JD_J2000_day,
    MEAN_OBLIQUITY_arcsec,
    MOON_MEAN_DISTANCE_m,
    MOON_MEAN_ELONGATION_deg,
    MOON_NODE_LONGITUDE_deg,
    NUTATION_LONGITUDE_deg,
    NUTATION_OBLIQUITY_deg,
    R_EARTH_WGS84_m,
    R_SUN_m,
    SECONDS_PER_DAY_s,
    SUN_ABERRATION_deg,
    SUN_CENTRE_SIN_2M_deg,
    SUN_CENTRE_SIN_3M_deg,
    SUN_CENTRE_SIN_M_deg,
    SUN_DISTANCE_SCALE_au,
    SUN_MEAN_ANOMALY_deg,
    SUN_MEAN_LONGITUDE_deg,
    TT_MINUS_UTC_s,
)
from laser_station.physics.frames import EarthRotation, Site

# The trajectory type and the search's grid and tolerance: the pass finder's.
from laser_station.physics.passes import DEFAULT_STEP_s, DEFAULT_TIME_TOL_s, StateFunction

__all__ = [
    "ShadowCrossing",
    "ShadowEvent",
    "find_shadow_crossings",
    "shadow_function",
    "shadow_margins_rad",
    "sun_elevation_rad",
    "sun_position_eci_m",
]

_DEG = math.pi / 180.0
# The Earth about the Earth-Moon barycentre, seen from the Sun (constants.py): 3.1e-5 rad.
_MOON_WOBBLE_rad = (MOON_EARTH_MASS_RATIO / (1.0 + MOON_EARTH_MASS_RATIO)
                    * MOON_MEAN_DISTANCE_m / AU_m)


def _days_from_j2000_tt(epoch_jd_utc, t_s):
    """``JD(TT) - 2451545.0`` in days, the epoch's offset added before the seconds (precision)."""
    offset_day = np.asarray(epoch_jd_utc, dtype=float) - JD_J2000_day
    seconds = np.asarray(t_s, dtype=float) + TT_MINUS_UTC_s
    return offset_day + seconds / SECONDS_PER_DAY_s


def sun_position_eci_m(epoch_jd_utc, t_s=0.0):
    """Geocentric position of the Sun in eci (TEME of date), apparent (aberrated) direction.

    Parameters
    ----------
    epoch_jd_utc : float or (N,) ndarray, day
        Julian date (UTC) of the epoch.
    t_s : float or (N,) ndarray, s
        Time after the epoch; broadcasts against ``epoch_jd_utc``.

    Returns
    -------
    (3,) or (3, N) ndarray, m
        ``R [cos(lambda), cos(eps) sin(lambda), sin(eps) sin(lambda)]`` (true equator and
        equinox of date) rotated about z by the equation of the equinoxes ``dpsi cos(eps)``
        into TEME; ``R`` in au times ``constants.AU_m``.

    Notes
    -----
    Meeus (1998), Ch. 25, low accuracy, with the nutation's main term; the equations are in
    the module docstring. Meeus quotes 0.01 deg. Measured against astropy 8.0 (ERFA's epv00
    with aberration, in astropy's TEME) at 400 random dates of 2000-2050 the direction errs by
    at most 0.0079 deg, rms 0.0035 deg; the distance by less than 1e-4 (relative)
    (``test/physics/test_sun.py``). Valid a few centuries either side of 2000.
    """
    n_day = _days_from_j2000_tt(epoch_jd_utc, t_s)
    t_cent = n_day / DAYS_PER_JULIAN_CENTURY_day
    mean_lon = _poly(SUN_MEAN_LONGITUDE_deg, t_cent)
    anomaly = _poly(SUN_MEAN_ANOMALY_deg, t_cent) * _DEG
    ecc = _poly(EARTH_ORBIT_ECCENTRICITY, t_cent)
    centre = (_poly(SUN_CENTRE_SIN_M_deg, t_cent) * np.sin(anomaly)
              + _poly(SUN_CENTRE_SIN_2M_deg, t_cent) * np.sin(2.0 * anomaly)
              + SUN_CENTRE_SIN_3M_deg * np.sin(3.0 * anomaly))
    dist_m = AU_m * SUN_DISTANCE_SCALE_au * (1.0 - ecc * ecc) / (
        1.0 + ecc * np.cos(anomaly + centre * _DEG))
    node = _poly(MOON_NODE_LONGITUDE_deg, t_cent) * _DEG
    dpsi = NUTATION_LONGITUDE_deg * _DEG * np.sin(node)
    elongation = _poly(MOON_MEAN_ELONGATION_deg, t_cent) * _DEG
    lon = (mean_lon + centre + SUN_ABERRATION_deg) * _DEG + dpsi + _MOON_WOBBLE_rad * np.sin(
        elongation)
    eps_mean = _poly(MEAN_OBLIQUITY_arcsec, t_cent) / ARCSEC_PER_DEG * _DEG
    eps = eps_mean + NUTATION_OBLIQUITY_deg * _DEG * np.cos(node)
    x_tod = dist_m * np.cos(lon)
    y_tod = dist_m * np.cos(eps) * np.sin(lon)
    z_tod = dist_m * np.sin(eps) * np.sin(lon)
    # TOD -> TEME: right ascension counted from the mean equinox, alpha_TEME = alpha - eqeq.
    eqeq = dpsi * np.cos(eps_mean)
    c, s = np.cos(eqeq), np.sin(eqeq)
    return np.stack([c * x_tod + s * y_tod, -s * x_tod + c * y_tod, z_tod])


def _poly(coeffs, t):
    """``coeffs[0] + coeffs[1] t + ...`` (Horner)."""
    acc = np.zeros_like(t) + coeffs[-1]
    for coeff in coeffs[-2::-1]:
        acc = acc * t + coeff
    return acc


def _apparent_geometry(r_eci_m, r_sun_eci_m, r_earth_m, r_sun_m):
    """(a, b, c) of Montenbruck & Gill Sec. 3.4.2, rad; NaN where |r| <= r_earth_m."""
    r = _as_vec3(r_eci_m, "r_eci_m")
    s = _as_vec3(r_sun_eci_m, "r_sun_eci_m") - r  # target -> Sun
    r_norm = np.sqrt(np.sum(r * r, axis=0))
    s_norm = np.sqrt(np.sum(s * s, axis=0))
    outside = r_norm > r_earth_m
    ratio = np.divide(r_earth_m, r_norm, out=np.full_like(r_norm, np.nan), where=outside)
    a = np.arcsin(np.minimum(1.0, r_sun_m / s_norm))
    b = np.arcsin(ratio, out=np.full_like(ratio, np.nan), where=outside)
    # Angle between -r (towards the Earth's centre) and s; atan2 keeps it exact near 0.
    cross = np.cross(-r, s, axis=0)
    c = np.arctan2(np.sqrt(np.sum(cross * cross, axis=0)), -np.sum(r * s, axis=0))
    return a, b, c


def shadow_function(r_eci_m, r_sun_eci_m, r_earth_m=R_EARTH_WGS84_m, r_sun_m=R_SUN_m):
    """Lit fraction of the Sun's disc seen from a target: the conical shadow function nu.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) ndarray, m
        Target position (geocentric, any inertial frame).
    r_sun_eci_m : (3,) or (3, N) ndarray, m
        Sun position in the same frame (e.g. :func:`sun_position_eci_m`).
    r_earth_m : float, m
        Radius of the spherical Earth (default the WGS84 equatorial radius).
    r_sun_m : float, m
        Radius of the Sun (default the IAU 2015 nominal radius).

    Returns
    -------
    float or (N,) ndarray
        ``nu`` in [0, 1]: 1 in sunlight (``c >= a + b``), 0 in the umbra (``c <= b - a``),
        ``1 - b^2 / a^2`` in an annular eclipse (``c <= a - b``, beyond the umbra's apex), and
        in the penumbra ``nu = 1 - A / (pi a^2)`` with the overlap of the two discs::

            x = (c^2 + a^2 - b^2) / (2 c),   y = sqrt(a^2 - x^2),
            A = a^2 acos(x / a) + b^2 acos((c - x) / b) - c y

        (evaluated as ``A = a^2 atan2(y, x) - x y + b^2 atan2(y, c - x) - (c - x) y`` with
        ``y = sqrt((a + b - c)(c + b - a)(c + a - b)(a + b + c)) / (2 c)``, the same area
        without the cancellation that costs the acos form 1e-4 of nu near the boundaries)

        where ``a = asin(R_sun / |r_sun - r|)``, ``b = asin(R_earth / |r|)`` and ``c`` is the
        angle between ``-r`` and ``r_sun - r`` (Montenbruck & Gill 2000, *Satellite Orbits*,
        Sec. 3.4.2, Eqs. 3.85-3.94). NaN for a target at or below the surface
        (``|r| <= r_earth_m``), where the model has no meaning.

    Notes
    -----
    The boundaries ``c = a + b`` and ``c = b - a`` are exact for two spheres (the cones tangent
    to both). Inside the penumbra the overlap is that of two flat discs; with the Sun's disc
    0.27 deg across, this is within about 1e-3 of the spherical overlap. No limb darkening, no
    atmosphere, a spherical Earth (module docstring).
    """
    a, b, c = _apparent_geometry(r_eci_m, r_sun_eci_m, float(r_earth_m), float(r_sun_m))
    lit = c >= a + b
    umbra = c <= b - a
    annular = c <= a - b
    partial = ~(lit | umbra | annular) & np.isfinite(b)
    c_safe = np.where(partial, c, 1.0)
    b_safe = np.where(partial, b, 1.0)
    # The chord's half-length y from factors that vanish at the boundaries (no cancellation),
    # and the segments by atan2: M&G's acos form loses 1e-4 of nu next to them when b >> a.
    x = ((c_safe - b_safe) * (c_safe + b_safe) + a * a) / (2.0 * c_safe)
    y = np.sqrt(np.maximum(
        (a + b_safe - c_safe) * (c_safe + b_safe - a) * (c_safe + a - b_safe)
        * (a + b_safe + c_safe), 0.0)) / (2.0 * c_safe)
    overlap = (a * a * np.arctan2(y, x) - x * y
               + b_safe * b_safe * np.arctan2(y, c_safe - x) - (c_safe - x) * y)
    nu = np.where(partial, np.clip(1.0 - overlap / (math.pi * a * a), 0.0, 1.0), np.nan)
    nu = np.where(lit, 1.0, np.where(umbra, 0.0, nu))
    nu = np.where(annular & ~umbra & ~lit, 1.0 - np.square(b / a), nu)
    return _out(np.where(np.isfinite(b), nu, np.nan))


def shadow_margins_rad(r_eci_m, r_sun_eci_m, r_earth_m=R_EARTH_WGS84_m, r_sun_m=R_SUN_m):
    """Signed angular distances from the penumbra's and the umbra's boundaries.

    Parameters
    ----------
    r_eci_m, r_sun_eci_m : (3,) or (3, N) ndarray, m
        Target and Sun positions, as for :func:`shadow_function`.
    r_earth_m, r_sun_m : float, m
        The two radii, as for :func:`shadow_function`.

    Returns
    -------
    penumbra_rad : float or (N,) ndarray, rad
        ``c - (a + b)``: negative inside the penumbra or the umbra (``nu < 1``).
    umbra_rad : float or (N,) ndarray, rad
        ``c - (b - a)``: negative inside the umbra (``nu = 0``).

    Notes
    -----
    The functions whose zeros are the shadow's entries and exits (:func:`find_shadow_crossings`);
    continuous in the target's position, unlike ``nu``'s derivative.
    """
    a, b, c = _apparent_geometry(r_eci_m, r_sun_eci_m, float(r_earth_m), float(r_sun_m))
    return _out(c - (a + b)), _out(c - (b - a))


def sun_elevation_rad(site: Site, rotation: EarthRotation, t_s):
    """Geometric elevation of the Sun's centre above a station's geodetic horizon.

    Parameters
    ----------
    site : Site
        The station (WGS84 geodetic).
    rotation : EarthRotation
        Earth rotation since the scenario epoch; its ``epoch_jd_ut1`` is also the Sun's epoch
        (UTC, since the project takes UT1 = UTC).
    t_s : float or (N,) ndarray, s
        Time since the epoch.

    Returns
    -------
    float or (N,) ndarray, rad
        ``atan2(u, hypot(e, n))`` of ``[e, n, u] = R_enu_from_ecef (R_ecef_from_eci r_sun -
        r_site_ecef)``: topocentric (parallax, up to 8.8 arcsec, included), geometric: no
        refraction (which lifts the Sun by about 0.57 deg at the horizon), apparent direction
        (aberration included by the series).

    Notes
    -----
    Accuracy: the Sun's direction (:func:`sun_position_eci_m`, <= 0.008 deg) plus UT1 - UTC
    (< 0.9 s, i.e. <= 0.0038 deg of Earth rotation). Measured against astropy's AltAz with
    pressure 0, hourly over 2025, with astropy's UT1 set to UTC: 0.0066 deg at most at
    Stuttgart, 0.0072 deg at Mount Stromlo (0.0067 and 0.0073 deg with its real UT1;
    ``test/physics/test_sun.py``).
    """
    t = np.asarray(t_s, dtype=float)
    r_sun_eci = sun_position_eci_m(rotation.epoch_jd_ut1, t)
    los_ecef = rotation.eci_to_ecef(r_sun_eci, t) - site.r_ecef_m.reshape(
        (3,) + (1,) * (r_sun_eci.ndim - 1))
    enu = np.tensordot(site.R_enu_from_ecef, los_ecef, axes=1)
    return _out(np.arctan2(enu[2], np.hypot(enu[0], enu[1])))


class ShadowEvent(enum.Enum):
    """What a :class:`ShadowCrossing` is, in the order an eclipse has them."""

    PENUMBRA_ENTRY = "penumbra_entry"  # nu drops below 1
    UMBRA_ENTRY = "umbra_entry"  # nu reaches 0
    UMBRA_EXIT = "umbra_exit"  # nu rises above 0
    PENUMBRA_EXIT = "penumbra_exit"  # nu returns to 1


class ShadowCrossing(NamedTuple):
    """One crossing of a shadow boundary: ``t_s`` (s after the epoch) and its ``event``."""

    t_s: float
    event: ShadowEvent


def find_shadow_crossings(state_at: StateFunction, epoch_jd_utc: float, t_start_s: float,
                          t_end_s: float, step_s: float = DEFAULT_STEP_s,
                          time_tol_s: float = DEFAULT_TIME_TOL_s,
                          r_earth_m: float = R_EARTH_WGS84_m,
                          r_sun_m: float = R_SUN_m) -> list[ShadowCrossing]:
    """Every entry into and exit from the penumbra and the umbra along a trajectory.

    Parameters
    ----------
    state_at : callable
        ``state_at(t_s)`` with ``t_s`` a (N,) ndarray of s since the epoch returns the target's
        eci position (3, N), m, and velocity (3, N), m/s (as ``physics.passes``; only the
        position is used).
    epoch_jd_utc : float, day
        Julian date (UTC) of ``t_s = 0``, for the Sun.
    t_start_s, t_end_s : float, s
        Search window.
    step_s : float, s
        Sampling grid (10 s by default; a LEO penumbra lasts 8-20 s, an umbra minutes).
    time_tol_s : float, s
        Brent's method tolerance on every located time.
    r_earth_m, r_sun_m : float, m
        The radii of :func:`shadow_function`.

    Returns
    -------
    list of ShadowCrossing
        In time order. A target already in a shadow at ``t_start_s`` has no entry for it.

    Notes
    -----
    The zeros of :func:`shadow_margins_rad`: sign changes on the grid, each located with
    Brent's method (Brent 1973, Ch. 4; ``scipy.optimize.brentq``). A grid minimum of a margin
    that stays positive on the grid is refined by a bounded Brent minimisation; if it dips
    below zero, the dip's two crossings are located on either side, so a grazing eclipse
    shorter than the step is found unless two dips share one step.
    """
    t0, t1 = float(t_start_s), float(t_end_s)
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ValueError(f"find_shadow_crossings: window [{t_start_s}, {t_end_s}] s; expected "
                         "finite t_start_s < t_end_s")
    if not step_s > 0.0:
        raise ValueError(f"find_shadow_crossings: step_s = {step_s}; expected > 0 s")

    def margins(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        r = np.asarray(state_at(t)[0], dtype=float).reshape(3, -1)
        pen, umb = shadow_margins_rad(r, sun_position_eci_m(epoch_jd_utc, t), r_earth_m,
                                      r_sun_m)
        return np.vstack([np.atleast_1d(pen), np.atleast_1d(umb)])

    n = max(2, int(math.ceil((t1 - t0) / step_s)) + 1)
    grid = np.linspace(t0, t1, n)
    values = margins(grid)
    kinds = ((ShadowEvent.PENUMBRA_ENTRY, ShadowEvent.PENUMBRA_EXIT),
             (ShadowEvent.UMBRA_ENTRY, ShadowEvent.UMBRA_EXIT))
    found = []
    for row, (entry, exit_) in enumerate(kinds):
        g = values[row]

        def f(t, row=row):
            return float(margins(t)[row][0])

        brackets = [(grid[k], grid[k + 1]) for k in np.flatnonzero((g[:-1] < 0.0)
                                                                   != (g[1:] < 0.0))]
        brackets += _dip_brackets(f, grid, g)
        for a, b in brackets:
            t_root = brentq(f, a, b, xtol=time_tol_s, rtol=4.0 * np.finfo(float).eps)
            found.append(ShadowCrossing(float(t_root), entry if f(a) >= 0.0 else exit_))
    return sorted(found, key=lambda crossing: crossing.t_s)


def _dip_brackets(f, grid, g):
    """Brackets of the two zeros of a dip of ``f`` below 0 between positive grid values."""
    out = []
    interior = np.flatnonzero((g[1:-1] > 0.0) & (g[1:-1] <= g[:-2]) & (g[1:-1] <= g[2:])) + 1
    for k in interior:
        res = minimize_scalar(f, bounds=(grid[k - 1], grid[k + 1]), method="bounded",
                              options={"xatol": 1e-3})
        if res.fun < 0.0:
            out += [(grid[k - 1], res.x), (res.x, grid[k + 1])]
    return out
