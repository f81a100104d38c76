"""Time, Earth rotation, geodetic coordinates and topocentric look angles.

Frames (see ``docs/design.md``)
-------------------------------
- ``eci``: true equator, mean equinox of date (the frame SGP4/TEME states are in). It is an
  of-date frame, so the Earth's rotation axis is its z axis.
- ``ecef``: pseudo-Earth-fixed; ``eci`` rotated about z by the Greenwich mean sidereal angle
  (IAU 1982, Vallado 2013 Eq. 3-45). Polar motion is ignored (< 15 m) and UT1 is taken equal to
  UTC (|UT1 - UTC| < 0.9 s, i.e. < 400 m of Earth rotation at the equator).
- ``enu``: local east-north-up of a site on the WGS84 ellipsoid (geodetic up).

After the scenario epoch the Earth turns at the constant GMST rate,
``theta(t) = GMST(epoch) + OMEGA_EARTH_GMST_rad_s * t_s``.

Vectors are ``(3,)`` or ``(3, N)`` ndarrays in SI units; the functions broadcast over the trailing
axis. Time ``t_s`` is float seconds since the scenario epoch.
"""

from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from functools import cached_property
import math
import re
from typing import NamedTuple

import numpy as np

from laser_station.physics._arrays import TWO_PI as _TWO_PI
from laser_station.physics._arrays import as_vec3 as _as_vec3
from laser_station.physics._arrays import out as _out
from laser_station.physics._arrays import wrap_two_pi as _wrap_two_pi
from laser_station.physics.constants import (
    E2_EARTH_WGS84,
    F_EARTH_WGS84,
    B_EARTH_WGS84_m,
    DAYS_PER_JULIAN_CENTURY_day,
    GMST_COEFFS_s,
    JD_J2000_day,
    OMEGA_EARTH_GMST_rad_s,
    R_EARTH_WGS84_m,
    SECONDS_PER_DAY_s,
)

__all__ = [
    "EarthRotation",
    "LookAngles",
    "R_enu_from_ecef",
    "Site",
    "ecef_to_geodetic",
    "ecef_to_geodetic_bowring",
    "geodetic_to_ecef",
    "gmst_rad",
    "julian_date_from_iso",
    "look_angles",
    "up_ecef",
]

_J2000_DATETIME = datetime(2000, 1, 1, 12, 0, 0)
# A leap second, "hh:mm:60[.fff]", which datetime cannot hold.
_LEAP_SECOND_RE = re.compile(r"^(?P<head>.*[T ]\d{2}:\d{2}):60(?P<tail>[.,]\d+)?(?P<zone>.*)$")
# Semi-minor axis from the defining constants (TR8350.2 Table 3.3: 6356752.3142 m).
_B_m = R_EARTH_WGS84_m * (1.0 - F_EARTH_WGS84)


# --- helpers ------------------------------------------------------------------------------------


def _rotate_z(vec, angle_rad):
    """Rotate the coordinates of ``vec`` (3, ...) into a frame turned by ``angle_rad`` about z."""
    c = np.cos(angle_rad)
    s = np.sin(angle_rad)
    x, y, z = np.broadcast_arrays(vec[0], vec[1], vec[2], c)[:3]
    return np.stack([c * x + s * y, -s * x + c * y, z])


# --- time ---------------------------------------------------------------------------------------


def julian_date_from_iso(epoch_utc: str) -> float:
    """Julian date of an ISO 8601 UTC time string.

    Parameters
    ----------
    epoch_utc : str
        ISO 8601 date-time, e.g. ``"2025-03-20T00:00:00Z"``. Accepted: a ``Z`` or numeric
        offset suffix (``+00:00``; other offsets are converted to UTC), no suffix (taken as
        UTC), fractional seconds, a date alone (midnight) and a leap second ``hh:mm:60``.

    Returns
    -------
    float
        Julian date, day (UTC; used as UT1, see Notes).

    Notes
    -----
    ``JD = 2451545.0 + (t - 2000-01-01T12:00:00) / 86400 s`` (J2000.0 is JD 2451545.0, Meeus 1998,
    Ch. 7; Vallado 2013 Sec. 3.5), evaluated with exact integer day and second arithmetic.
    A float64 Julian date resolves about 40 microseconds; digits after the sixth fractional
    second digit are truncated. The calendar is the proleptic Gregorian calendar of
    ``datetime`` (years 1-9999). A leap second ``23:59:60`` maps onto the next minute's start,
    since UT1 (which this value stands for) has no leap seconds.

    Raises
    ------
    TypeError
        If ``epoch_utc`` is not a string.
    ValueError
        If the string is not an ISO 8601 date-time.
    """
    delta = utc_datetime_from_iso(epoch_utc) - _J2000_DATETIME
    seconds = delta.seconds + delta.microseconds * 1e-6
    return JD_J2000_day + delta.days + seconds / SECONDS_PER_DAY_s


def utc_datetime_from_iso(epoch_utc: str) -> datetime:
    """An ISO 8601 UTC time string as a naive UTC ``datetime`` (microseconds).

    Accepted as by :func:`julian_date_from_iso`: a ``Z`` or numeric offset (converted to UTC),
    no suffix (UTC), fractional seconds, a date alone, and a leap second ``hh:mm:60``, which
    maps onto the next minute's start (``datetime`` has no second 60).

    Raises
    ------
    TypeError
        If ``epoch_utc`` is not a string.
    ValueError
        If the string is not an ISO 8601 date-time.
    """
    if not isinstance(epoch_utc, str):
        raise TypeError(
            f"epoch_utc must be an ISO 8601 string such as '2025-03-20T00:00:00Z'; "
            f"got {type(epoch_utc).__name__}"
        )
    text = epoch_utc.strip()
    extra_s = 0
    leap = _LEAP_SECOND_RE.match(text)
    if leap is not None:
        text = leap["head"] + ":59" + (leap["tail"] or "") + leap["zone"]
        extra_s = 1
    try:
        moment = datetime.fromisoformat(text)
    except ValueError:
        raise ValueError(
            f"epoch_utc = {epoch_utc!r} is not an ISO 8601 UTC date-time; expected e.g. "
            f"'2025-03-20T00:00:00Z', '2025-03-20T00:00:00.250+00:00' or '2025-03-20T00:00:00'"
        ) from None
    if moment.tzinfo is not None:
        moment = moment.astimezone(timezone.utc).replace(tzinfo=None)
    return moment + timedelta(seconds=extra_s)


def gmst_rad(jd_ut1):
    """Greenwich mean sidereal time (IAU 1982), wrapped to [0, 2 pi).

    Parameters
    ----------
    jd_ut1 : float or ndarray, day
        Julian date in UT1, any shape.

    Returns
    -------
    float or ndarray, rad
        GMST, same shape as ``jd_ut1`` (a float for scalar input).

    Notes
    -----
    Vallado (2013) Eq. 3-45::

        theta_GMST = 67310.54841 s + (876600 h + 8640184.812866 s) T
                     + 0.093104 s T^2 - 6.2e-6 s T^3,    T = (JD_UT1 - 2451545.0) / 36525,

    reduced modulo 86400 s and converted at 2 pi / 86400 s rad per second of time
    (coefficients ``constants.GMST_COEFFS_s``). The angle is referred to the mean equinox of
    date. Valid for UT1 within a few centuries of J2000; the float64 Julian date limits the
    resolution to about 3e-9 rad (2 cm at the equator).
    """
    jd = np.asarray(jd_ut1, dtype=float)
    t_cent = (jd - JD_J2000_day) / DAYS_PER_JULIAN_CENTURY_day
    c0, c1, c2, c3 = GMST_COEFFS_s
    gmst_s = c0 + t_cent * (c1 + t_cent * (c2 + t_cent * c3))
    theta = np.mod(gmst_s, SECONDS_PER_DAY_s) * (_TWO_PI / SECONDS_PER_DAY_s)
    return _out(np.where(theta >= _TWO_PI, 0.0, theta))


class EarthRotation:
    """Rotation of the Earth-fixed frame relative to eci after a scenario epoch.

    Parameters
    ----------
    epoch_jd_ut1 : float, day
        Julian date (UT1) of the scenario epoch ``t_s = 0``.

    Attributes
    ----------
    epoch_jd_ut1 : float, day
        The epoch.
    theta0_rad : float, rad
        GMST at the epoch, ``gmst_rad(epoch_jd_ut1)``.
    omega_rad_s : float, rad/s
        Rotation rate, ``constants.OMEGA_EARTH_GMST_rad_s`` (the GMST rate at J2000).

    Notes
    -----
    ``theta(t) = theta0 + omega * t_s`` (``docs/design.md``); ``R_ecef_from_eci(t) = R3(theta)``
    (``r_ecef = ROT3(theta_GMST) r_eci``, Vallado et al. 2006, without polar motion). Holding
    the rate fixed drifts from Eq. 3-45 by about 1e-10 rad per day of scenario time near 2025,
    negligible over the days a scenario lasts.
    """

    def __init__(self, epoch_jd_ut1: float):
        jd = float(epoch_jd_ut1)
        if not math.isfinite(jd):
            raise ValueError(f"epoch_jd_ut1 = {epoch_jd_ut1!r}; expected a finite Julian date")
        self.epoch_jd_ut1 = jd
        self.theta0_rad = gmst_rad(jd)
        self.omega_rad_s = OMEGA_EARTH_GMST_rad_s

    @classmethod
    def from_iso(cls, epoch_utc: str) -> "EarthRotation":
        """Build from an ISO 8601 UTC epoch string (UT1 = UTC), see ``julian_date_from_iso``."""
        return cls(julian_date_from_iso(epoch_utc))

    def __repr__(self) -> str:
        return f"EarthRotation(epoch_jd_ut1={self.epoch_jd_ut1!r})"

    def angle_rad(self, t_s):
        """Earth rotation angle ``theta0 + omega t``, not wrapped.

        Parameters
        ----------
        t_s : float or ndarray, s
            Time since the epoch, any shape.

        Returns
        -------
        float or ndarray, rad
            ``theta0_rad + OMEGA_EARTH_GMST_rad_s * t_s`` (continuous in t, not wrapped).
        """
        return _out(self.theta0_rad + self.omega_rad_s * np.asarray(t_s, dtype=float))

    def R_ecef_from_eci(self, t_s):
        """Rotation matrix from eci to ecef coordinates, ``R3(theta(t))``.

        Parameters
        ----------
        t_s : float or ndarray, s
            Time since the epoch. A scalar gives one matrix; shape ``S`` gives a stack.

        Returns
        -------
        (3, 3) ndarray, or S + (3, 3) ndarray
            ``r_ecef = R @ r_eci`` with ``R = [[c, s, 0], [-s, c, 0], [0, 0, 1]]``,
            ``c, s = cos(theta), sin(theta)``: the TEME-to-pseudo-Earth-fixed rotation
            ``ROT3(theta_GMST)`` of Vallado et al. (2006, AIAA 2006-6753), polar motion omitted.
        """
        theta = np.asarray(self.angle_rad(t_s), dtype=float)
        c, s = np.cos(theta), np.sin(theta)
        zero, one = np.zeros_like(theta), np.ones_like(theta)
        rows = [[c, s, zero], [-s, c, zero], [zero, zero, one]]
        return np.moveaxis(np.array(rows), (0, 1), (-2, -1))

    rotation_at = R_ecef_from_eci

    def eci_to_ecef(self, r_eci_m, t_s):
        """Express an eci vector in ecef coordinates.

        Parameters
        ----------
        r_eci_m : (3,) or (3, N) ndarray, m
            Position (or any vector) in eci.
        t_s : float or (N,) ndarray, s
            Time since the epoch; broadcasts against the trailing axis of ``r_eci_m``.

        Returns
        -------
        (3,) or (3, N) ndarray, m
            ``R3(theta(t)) @ r_eci_m``. This rotates coordinates only: a velocity needs the
            transport term too (``v_ecef = R (v_eci - omega x r_eci)``).
        """
        r = _as_vec3(r_eci_m, "r_eci_m")
        return _rotate_z(r, self.angle_rad(t_s))

    def ecef_to_eci(self, r_ecef_m, t_s):
        """Express an ecef vector in eci coordinates, ``R3(-theta(t)) @ r_ecef_m``.

        Parameters
        ----------
        r_ecef_m : (3,) or (3, N) ndarray, m
            Position (or any vector) in ecef.
        t_s : float or (N,) ndarray, s
            Time since the epoch.

        Returns
        -------
        (3,) or (3, N) ndarray, m
            The same vector in eci (the inverse of ``eci_to_ecef``).
        """
        r = _as_vec3(r_ecef_m, "r_ecef_m")
        return _rotate_z(r, -np.asarray(self.angle_rad(t_s)))

    def station_state_eci(self, r_ecef_m, t_s):
        """Inertial position and velocity of a point fixed on the Earth.

        Parameters
        ----------
        r_ecef_m : (3,) or (3, N) ndarray, m
            Earth-fixed position (e.g. ``Site.r_ecef_m``).
        t_s : float or (N,) ndarray, s
            Time since the epoch.

        Returns
        -------
        r_eci_m : (3,) or (3, N) ndarray, m
            ``R3(-theta) r_ecef``.
        v_eci_m_s : (3,) or (3, N) ndarray, m/s
            ``omega_vec x r_eci`` with ``omega_vec = (0, 0, omega)``: the transport theorem
            ``v_eci = R^T (v_ecef + omega x r_ecef)`` with ``v_ecef = 0``.

        Notes
        -----
        Exact for the uniform rotation modelled here (no polar motion, constant rate).
        """
        r_eci = self.ecef_to_eci(r_ecef_m, t_s)
        v_eci = self.omega_rad_s * np.stack([-r_eci[1], r_eci[0], np.zeros_like(r_eci[2])])
        return r_eci, v_eci


# --- geodetic coordinates -----------------------------------------------------------------------


def geodetic_to_ecef(lat_rad, lon_rad, alt_m):
    """Earth-fixed position of a point given by WGS84 geodetic coordinates.

    Parameters
    ----------
    lat_rad : float or (N,) ndarray, rad
        Geodetic latitude, [-pi/2, pi/2].
    lon_rad : float or (N,) ndarray, rad
        Longitude, east positive.
    alt_m : float or (N,) ndarray, m
        Height above the ellipsoid.

    Returns
    -------
    (3,) or (3, N) ndarray, m
        ``[(N + h) cos(lat) cos(lon), (N + h) cos(lat) sin(lon), (N (1 - e^2) + h) sin(lat)]``
        with the prime-vertical radius ``N = a / sqrt(1 - e^2 sin^2(lat))`` (Vallado 2013
        Sec. 3.2, site vector with C_earth = N and S_earth = N (1 - e^2); NIMA TR8350.2).

    Notes
    -----
    Exact for any height; WGS84 a and e^2 from ``constants`` (TR8350.2 Tables 3.1, 3.3).
    """
    lat, lon, alt = np.broadcast_arrays(
        np.asarray(lat_rad, dtype=float),
        np.asarray(lon_rad, dtype=float),
        np.asarray(alt_m, dtype=float),
    )
    sin_lat, cos_lat = np.sin(lat), np.cos(lat)
    n_m = R_EARTH_WGS84_m / np.sqrt(1.0 - E2_EARTH_WGS84 * sin_lat * sin_lat)
    rho_m = (n_m + alt) * cos_lat
    return np.stack(
        [rho_m * np.cos(lon), rho_m * np.sin(lon), (n_m * (1.0 - E2_EARTH_WGS84) + alt) * sin_lat]
    )


def _foot_parametric_latitude(p_m, z_m, iterations=60):
    """Parametric latitude beta in [0, pi/2] of the foot of the normal through (p, z >= 0).

    Solves ``G(beta) = a p sin(beta) - b z cos(beta) - (a^2 - b^2) sin(beta) cos(beta) = 0``
    (the point lies on the ellipsoid normal at (a cos beta, b sin beta); Bowring 1976) by Newton
    steps, falling back to bisection when a step leaves the bracket. ``G(0) <= 0 <= G(pi/2)``,
    so a root is bracketed for every point, including the centre and the axis.
    """
    a, b = R_EARTH_WGS84_m, _B_m
    c_ab = a * a - b * b
    beta = np.arctan2(a * z_m, b * p_m)  # exact for points on the ellipsoid
    lo = np.zeros_like(beta)
    hi = np.full_like(beta, 0.5 * math.pi)
    for _ in range(iterations):
        s, c = np.sin(beta), np.cos(beta)
        g = a * p_m * s - b * z_m * c - c_ab * s * c
        dg = a * p_m * c + b * z_m * s - c_ab * (c * c - s * s)
        lo = np.where(g < 0.0, beta, lo)
        hi = np.where(g > 0.0, beta, hi)
        safe_dg = np.where(dg > 0.0, dg, 1.0)
        newton = beta - g / safe_dg
        bad = (dg <= 0.0) | (newton < lo) | (newton > hi)
        new_beta = np.where(bad, 0.5 * (lo + hi), newton)
        new_beta = np.where(g == 0.0, beta, new_beta)
        done = np.abs(new_beta - beta) <= 1e-15
        beta = new_beta
        if np.all(done):
            break
    return beta


def ecef_to_geodetic(r_ecef_m):
    """WGS84 geodetic latitude, longitude and height of an Earth-fixed position.

    Parameters
    ----------
    r_ecef_m : (3,) or (3, N) ndarray, m
        Earth-fixed position.

    Returns
    -------
    lat_rad : float or (N,) ndarray, rad
        Geodetic latitude in [-pi/2, pi/2].
    lon_rad : float or (N,) ndarray, rad
        Longitude in (-pi, pi]; 0 on the polar axis.
    alt_m : float or (N,) ndarray, m
        Height above the ellipsoid along the normal.

    Notes
    -----
    The foot of the normal is found from its parametric latitude beta, the root of
    ``a p sin(beta) - b z cos(beta) - (a^2 - b^2) sin(beta) cos(beta) = 0`` with
    ``p = hypot(x, y)`` (the condition Bowring 1976, Survey Review 23(181), iterates), solved by
    a bracketed Newton method. Then ``tan(lat) = (a / b) tan(beta)`` and
    ``h = (p - a cos(beta)) cos(lat) + (|z| - b sin(beta)) sin(lat)``.
    Accurate to well below 1 mm at all heights above about -6000 km and at the poles. Points deep
    inside the Earth (within about 43 km of the centre, inside the evolute of the meridian
    ellipse) have several normals; one of them is returned, so ``geodetic_to_ecef`` still
    reproduces the point. The centre gives (0, 0, -a).
    """
    r = _as_vec3(r_ecef_m, "r_ecef_m")
    x, y, z = r[0], r[1], r[2]
    p_m = np.hypot(x, y)
    z_abs = np.abs(z)
    beta = _foot_parametric_latitude(p_m, z_abs)
    sin_beta, cos_beta = np.sin(beta), np.cos(beta)
    lat_abs = np.arctan2(R_EARTH_WGS84_m * sin_beta, _B_m * cos_beta)
    alt = (p_m - R_EARTH_WGS84_m * cos_beta) * np.cos(lat_abs) + (
        z_abs - _B_m * sin_beta
    ) * np.sin(lat_abs)
    lat = np.where(z < 0.0, -lat_abs, lat_abs)
    lon = np.arctan2(y, x)
    return _out(lat), _out(lon), _out(alt)


def up_ecef(lat_rad, lon_rad):
    """Geodetic up unit vector (outward ellipsoid normal) in ecef.

    Parameters
    ----------
    lat_rad : float or (N,) ndarray, rad
        Geodetic latitude.
    lon_rad : float or (N,) ndarray, rad
        Longitude.

    Returns
    -------
    (3,) or (3, N) ndarray
        ``[cos(lat) cos(lon), cos(lat) sin(lon), sin(lat)]`` (unit vector, no unit).

    Notes
    -----
    The normal to the ellipsoid, not the radial direction; they differ by up to 0.19 deg at
    45 deg latitude (Vallado 2013 Sec. 3.2, geodetic versus geocentric latitude).
    """
    lat, lon = np.broadcast_arrays(np.asarray(lat_rad, float), np.asarray(lon_rad, float))
    cos_lat = np.cos(lat)
    return np.stack([cos_lat * np.cos(lon), cos_lat * np.sin(lon), np.sin(lat)])


def R_enu_from_ecef(lat_rad, lon_rad):
    """Rotation from ecef to the local east-north-up frame of a site.

    Parameters
    ----------
    lat_rad : float or (N,) ndarray, rad
        Geodetic latitude.
    lon_rad : float or (N,) ndarray, rad
        Longitude.

    Returns
    -------
    (3, 3) ndarray, or (N, 3, 3) ndarray
        Rows are the east, north and up unit vectors in ecef::

            [[-sin(lon),           cos(lon),            0       ],
             [-sin(lat) cos(lon), -sin(lat) sin(lon),   cos(lat)],
             [ cos(lat) cos(lon),  cos(lat) sin(lon),   sin(lat)]]

        so ``v_enu = R @ v_ecef`` (Vallado 2013 Sec. 4.4, the SEZ frame with S = -north and
        E = east reordered to east, north, zenith).

    Notes
    -----
    North is undefined at the poles; there this returns the limit along the given longitude.
    """
    lat, lon = np.broadcast_arrays(np.asarray(lat_rad, float), np.asarray(lon_rad, float))
    sin_lat, cos_lat = np.sin(lat), np.cos(lat)
    sin_lon, cos_lon = np.sin(lon), np.cos(lon)
    rows = [
        [-sin_lon, cos_lon, np.zeros_like(lat)],
        [-sin_lat * cos_lon, -sin_lat * sin_lon, cos_lat],
        [cos_lat * cos_lon, cos_lat * sin_lon, sin_lat],
    ]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


@dataclass(frozen=True)
class Site:
    """A ground station on the WGS84 ellipsoid.

    Parameters
    ----------
    lat_rad : float, rad
        Geodetic latitude, [-pi/2, pi/2].
    lon_rad : float, rad
        Longitude, east positive.
    alt_m : float, m
        Height above the ellipsoid.

    Notes
    -----
    ``r_ecef_m``, ``up_ecef`` and ``R_enu_from_ecef`` are computed once and returned read-only.
    """

    lat_rad: float
    lon_rad: float
    alt_m: float = 0.0

    def __post_init__(self):
        for name in ("lat_rad", "lon_rad", "alt_m"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"Site.{name} = {value!r}; expected a finite number")
            object.__setattr__(self, name, value)
        if abs(self.lat_rad) > 0.5 * math.pi:
            raise ValueError(
                f"Site.lat_rad = {self.lat_rad!r}; expected -pi/2 <= value <= pi/2 rad"
            )

    @classmethod
    def from_degrees(cls, latitude_deg: float, longitude_deg: float, altitude_m: float = 0.0):
        """Build a site from latitude and longitude in degrees and height in metres."""
        return cls(math.radians(latitude_deg), math.radians(longitude_deg), float(altitude_m))

    @cached_property
    def r_ecef_m(self) -> np.ndarray:
        """(3,) ndarray, m: Earth-fixed position (``geodetic_to_ecef``)."""
        return _read_only(geodetic_to_ecef(self.lat_rad, self.lon_rad, self.alt_m))

    @cached_property
    def up_ecef(self) -> np.ndarray:
        """(3,) ndarray: geodetic up unit vector in ecef."""
        return _read_only(up_ecef(self.lat_rad, self.lon_rad))

    @cached_property
    def R_enu_from_ecef(self) -> np.ndarray:
        """(3, 3) ndarray: rotation from ecef to the site's east-north-up frame."""
        return _read_only(R_enu_from_ecef(self.lat_rad, self.lon_rad))


def _read_only(arr):
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


# --- look angles --------------------------------------------------------------------------------


class LookAngles(NamedTuple):
    """Topocentric track of a target seen from a site (floats, or (N,) arrays for N epochs).

    Fields: ``azimuth_rad`` from north, clockwise (towards east), [0, 2 pi); ``elevation_rad``
    above the geodetic horizon, [-pi/2, pi/2]; ``range_m``; ``range_rate_m_s`` (positive when
    receding); ``los_eci_m`` (3,) or (3, N), target minus station position in eci;
    ``v_rel_eci_m_s`` (3,) or (3, N), target minus station inertial velocity in eci.
    """

    azimuth_rad: float | np.ndarray
    elevation_rad: float | np.ndarray
    range_m: float | np.ndarray
    range_rate_m_s: float | np.ndarray
    los_eci_m: np.ndarray
    v_rel_eci_m_s: np.ndarray


def look_angles(r_eci_m, v_eci_m_s, site: Site, rotation: EarthRotation, t_s) -> LookAngles:
    """Azimuth, elevation, range and range rate of a target from a ground site.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) ndarray, m
        Target position in eci.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Target inertial velocity in eci.
    site : Site
        The observing station.
    rotation : EarthRotation
        Earth rotation since the scenario epoch.
    t_s : float or (N,) ndarray, s
        Time since the epoch.

    Returns
    -------
    LookAngles
        With ``rho = r - r_site`` (eci), ``[e, n, u] = R_enu_from_ecef @ R_ecef_from_eci @ rho``:
        ``azimuth = atan2(e, n)`` wrapped to [0, 2 pi), ``elevation = atan2(u, hypot(e, n))``,
        ``range = |rho|`` and ``range_rate = rho . (v - omega x r_site) / |rho|``
        (Vallado 2013 Algorithm 27, RAZEL, with east-north-up in place of SEZ).

    Notes
    -----
    Geometric (no light time, no refraction); the range rate is frame independent because
    ``|rho|`` is. At zero range the range rate is NaN and the azimuth 0.
    """
    r = _as_vec3(r_eci_m, "r_eci_m")
    v = _as_vec3(v_eci_m_s, "v_eci_m_s")
    r_site_eci, v_site_eci = rotation.station_state_eci(site.r_ecef_m, t_s)
    los_eci = r - r_site_eci
    v_rel_eci = v - v_site_eci
    enu = site.R_enu_from_ecef @ rotation.eci_to_ecef(los_eci, t_s)
    east, north, up = enu[0], enu[1], enu[2]
    horizontal_m = np.hypot(east, north)
    range_m = np.hypot(horizontal_m, up)
    closing = np.sum(los_eci * v_rel_eci, axis=0)
    range_rate = np.divide(
        closing, range_m, out=np.full_like(range_m, np.nan), where=range_m > 0.0
    )
    return LookAngles(
        azimuth_rad=_out(_wrap_two_pi(np.arctan2(east, north))),
        elevation_rad=_out(np.arctan2(up, horizontal_m)),
        range_m=_out(range_m),
        range_rate_m_s=_out(range_rate),
        los_eci_m=los_eci,
        v_rel_eci_m_s=v_rel_eci,
    )


def los_elevation_rad(rotation: EarthRotation, up_ecef, t_s: float, los_eci_m) -> float:
    """Elevation (rad) of a line of sight above a station's geodetic horizon, at one time.

    Parameters
    ----------
    rotation : EarthRotation
        Earth rotation since the scenario epoch.
    up_ecef : (3,) array_like
        The station's geodetic up (a unit vector, ecef).
    t_s : float, s
        Time since the epoch.
    los_eci_m : (3,) array_like, m
        Target minus station position, eci.

    Returns
    -------
    float, rad
        ``asin(u_eci . los / |los|)``, u_eci = R_eci_from_ecef(theta(t)) up_ecef: the elevation
        ``look_angles`` gives as ``atan2(up, hypot(east, north))`` (a test holds them equal),
        in the scalar operations of the compiled tracker's (``fast.line_of_sight``); NaN for a
        non-finite line of sight (no track).

    Notes
    -----
    One formula for every elevation read from a line of sight (the pulsed laser's, the
    replayed recording's series), so that they are the tracker's numbers.
    """
    th = float(rotation.angle_rad(t_s))
    c, s = math.cos(th), math.sin(th)
    ux, uy, uz = float(up_ecef[0]), float(up_ecef[1]), float(up_ecef[2])
    x, y, z = float(los_eci_m[0]), float(los_eci_m[1]), float(los_eci_m[2])
    sin_el = ((c * ux - s * uy) * x + (s * ux + c * uy) * y + uz * z) / math.sqrt(
        x * x + y * y + z * z)
    if sin_el != sin_el:
        return math.nan
    return math.asin(max(-1.0, min(1.0, sin_el)))


def ecef_to_geodetic_bowring(x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]:
    """Geodetic latitude (rad), longitude (rad) and height (m) of one point, in closed form.

    Bowring's (1976) formula with one step from the parametric latitude of the point itself:
    ``theta = atan2(z a, p b)``, ``phi = atan2(z + e'^2 b sin^3 theta, p - e^2 a cos^3 theta)``,
    ``h = p / cos(phi) - N(phi)`` (Bowring, B. R. 1976, Survey Review 23(181), 323-327). Scalar
    and without iteration, for per-step use (the atmosphere's position).

    Parameters
    ----------
    x_m, y_m, z_m : float, m
        Earth-fixed (ecef) position.

    Returns
    -------
    lat_rad, lon_rad, alt_m : float

    Notes
    -----
    From the surface to 1200 km the latitude differs from the exact one by less than 2e-9 rad
    (1 cm on the ground) and the height by less than 2 cm (a test against
    :func:`geodetic_to_ecef`'s inverse); near the poles ``p -> 0`` the height uses the z form.
    """
    a, b = R_EARTH_WGS84_m, B_EARTH_WGS84_m
    e2 = E2_EARTH_WGS84
    ep2 = (a * a - b * b) / (b * b)
    p = math.hypot(x_m, y_m)
    theta = math.atan2(z_m * a, p * b)
    st, ct = math.sin(theta), math.cos(theta)
    lat = math.atan2(z_m + ep2 * b * st ** 3, p - e2 * a * ct ** 3)
    sl, cl = math.sin(lat), math.cos(lat)
    n = a / math.sqrt(1.0 - e2 * sl * sl)
    if abs(cl) > 1e-3:
        alt = p / cl - n
    else:
        alt = z_m / sl - n * (1.0 - e2)
    return lat, math.atan2(y_m, x_m), alt
