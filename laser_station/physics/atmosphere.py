"""Atmospheric density: exponential and piecewise-exponential models, and the altitude they use.

Density models
--------------
- :class:`ExponentialAtmosphere`: one band, ``rho(h) = rho0 exp(-(h - h0) / H)``.
- :class:`PiecewiseExponentialAtmosphere`: the same law in bands; :meth:`vallado` builds the
  standard table of Vallado (2013), *Fundamentals of Astrodynamics and Applications*, 4th ed.,
  Table 8-4 (:data:`VALLADO_TABLE_8_4`), optionally scaled to pass through a stated density.

Altitudes
---------
:func:`height_above_sphere_m` is the thesis's ``|r| - a``; :func:`height_above_ellipsoid_m` is a
first-order WGS84 height (error < 100 m), the default altitude for density (docs/design.md).

The models are static and spherically symmetric, with no solar or geomagnetic activity: at
200-1000 km the real thermosphere departs from Table 8-4 by a factor of several over a solar
cycle, so the table is a nominal atmosphere, not a forecast. NRLMSIS 2.1, with the activity,
is in ``nrlmsis.py``.
"""

from typing import NamedTuple

import numpy as np

from laser_station.physics._arrays import frozen as _frozen
from laser_station.physics.constants import F_EARTH_WGS84, R_EARTH_WGS84_m


class ExponentialTable(NamedTuple):
    """A piecewise-exponential density table; every array has shape (K,).

    Attributes
    ----------
    base_altitude_m : (K,) ndarray, m
        Base altitude of each band, strictly increasing.
    base_density_kg_m3 : (K,) ndarray, kg/m^3
        Nominal density at the base altitude.
    scale_height_m : (K,) ndarray, m
        Scale height of the band.
    """

    base_altitude_m: np.ndarray
    base_density_kg_m3: np.ndarray
    scale_height_m: np.ndarray


# Vallado (2013), 4th ed., Table 8-4, the exponential atmosphere (base altitude km, nominal
# density kg/m^3, scale height km). Checked digit by digit against two independent copies:
# JuliaSpace/SatelliteToolboxAtmosphericModels.jl, src/exponential/constants.jl (cites Vallado
# 2013, 4th ed.), and B. A. Jones, getDensityParams.m (U. Texas at Austin, 2017; cites Vallado
# and McClain, 3rd ed., p. 564). Verbatim copy: test/reference/vallado_table_8_4.csv.
_VALLADO_BASE_ALTITUDE_km = (
    0.0, 25.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0, 130.0, 140.0,
    150.0, 180.0, 200.0, 250.0, 300.0, 350.0, 400.0, 450.0, 500.0, 600.0, 700.0, 800.0, 900.0,
    1000.0,
)
_VALLADO_DENSITY_kg_m3 = (
    1.225, 3.899e-2, 1.774e-2, 3.972e-3, 1.057e-3, 3.206e-4, 8.770e-5, 1.905e-5, 3.396e-6,
    5.297e-7, 9.661e-8, 2.438e-8, 8.484e-9, 3.845e-9, 2.070e-9, 5.464e-10, 2.789e-10,
    7.248e-11, 2.418e-11, 9.518e-12, 3.725e-12, 1.585e-12, 6.967e-13, 1.454e-13, 3.614e-14,
    1.170e-14, 5.245e-15, 3.019e-15,
)
_VALLADO_SCALE_HEIGHT_km = (
    7.249, 6.349, 6.682, 7.554, 8.382, 7.714, 6.549, 5.799, 5.382, 5.877, 7.263, 9.473, 12.636,
    16.149, 22.523, 29.740, 37.105, 45.546, 53.628, 53.298, 58.515, 60.828, 63.822, 71.835,
    88.667, 124.64, 181.05, 268.00,
)

VALLADO_TABLE_8_4 = ExponentialTable(
    base_altitude_m=_frozen(_VALLADO_BASE_ALTITUDE_km, 1.0e3),
    base_density_kg_m3=_frozen(_VALLADO_DENSITY_kg_m3),
    scale_height_m=_frozen(_VALLADO_SCALE_HEIGHT_km, 1.0e3),
)
"""Vallado (2013), 4th ed., Table 8-4, converted to SI (m, kg/m^3, m); 28 bands from 0 to 1000 km.

The table's bands do not join exactly: the density at the top of a band, extrapolated from its
base, differs from the next band's base density by the rounding of the printed four digits
(|jump| < 1e-4), except at 25 km, where it jumps *up* by 0.14 %: the density rises with altitude
across that edge, within 10 m of it. The property tests record both.
"""


class ExponentialAtmosphere:
    """A single exponential band: ``rho(h) = rho0 exp(-(h - h0) / H)``.

    Parameters
    ----------
    density0_kg_m3 : float, kg/m^3
        Density at the reference altitude, > 0.
    altitude0_m : float, m
        Reference altitude.
    scale_height_m : float, m
        Constant scale height H, > 0.

    Notes
    -----
    The isothermal law of Vallado (2013), Table 8-4, with a single band. It holds within about one
    scale height of the reference altitude; over larger spans the real scale height changes
    (from 37 km at 200 km to 64 km at 500 km in Table 8-4).
    """

    def __init__(self, density0_kg_m3: float, altitude0_m: float, scale_height_m: float):
        if not density0_kg_m3 > 0.0:
            raise ValueError(f"density0_kg_m3 = {density0_kg_m3!r}; expected > 0 kg/m^3")
        if not scale_height_m > 0.0:
            raise ValueError(f"scale_height_m = {scale_height_m!r}; expected > 0 m")
        self.density0_kg_m3 = float(density0_kg_m3)
        self.altitude0_m = float(altitude0_m)
        self.scale_height_m = float(scale_height_m)

    def density_kg_m3(self, altitude_m):
        """Density at the given altitude.

        Parameters
        ----------
        altitude_m : float or (N,) array_like, m
            Altitude (the caller chooses sphere or ellipsoid height).

        Returns
        -------
        float or (N,) ndarray, kg/m^3
            ``rho0 exp(-(h - h0) / H)``.
        """
        h = np.asarray(altitude_m, dtype=np.float64)
        rho = self.density0_kg_m3 * np.exp(-(h - self.altitude0_m) / self.scale_height_m)
        return rho[()]

    def __repr__(self) -> str:
        return (f"ExponentialAtmosphere(density0_kg_m3={self.density0_kg_m3!r}, "
                f"altitude0_m={self.altitude0_m!r}, scale_height_m={self.scale_height_m!r})")


class PiecewiseExponentialAtmosphere:
    """Piecewise-exponential density: ``rho(h) = scale rho_k exp(-(h - h_k) / H_k)``.

    Band k is the one with the largest base altitude ``h_k <= h``. Below the first base altitude
    the first band is used (extrapolated downwards); above the last base altitude the last band
    is extrapolated upwards with its own scale height.

    Parameters
    ----------
    base_altitude_m : (K,) array_like, m
        Base altitudes h_k, strictly increasing.
    base_density_kg_m3 : (K,) array_like, kg/m^3
        Nominal densities rho_k at the base altitudes, > 0.
    scale_height_m : (K,) array_like, m
        Scale heights H_k, > 0.
    scale : float
        Constant factor multiplying every density (1 for the nominal table), > 0.

    Attributes
    ----------
    base_altitude_m, base_density_kg_m3, scale_height_m : (K,) ndarray (read-only)
        The table as given (the compiled kernels in ``fast/`` read these).
    scale : float
        The constant density factor.

    Notes
    -----
    The exponential law of Vallado (2013), Table 8-4. Static, spherically symmetric, no solar
    activity; the extrapolation beyond the table (below 0 km, above 1000 km) is a convenience,
    not data.
    """

    def __init__(self, base_altitude_m, base_density_kg_m3, scale_height_m, scale: float = 1.0):
        h0 = np.array(base_altitude_m, dtype=np.float64, ndmin=1)
        rho0 = np.array(base_density_kg_m3, dtype=np.float64, ndmin=1)
        hs = np.array(scale_height_m, dtype=np.float64, ndmin=1)
        if not (h0.ndim == 1 and h0.shape == rho0.shape == hs.shape and h0.size >= 1):
            raise ValueError(
                "base_altitude_m, base_density_kg_m3 and scale_height_m must be 1-D arrays of "
                f"one length; got shapes {h0.shape}, {rho0.shape}, {hs.shape}")
        if np.any(np.diff(h0) <= 0.0) or not np.all(np.isfinite(h0)):
            raise ValueError("base_altitude_m must be finite and strictly increasing")
        if not (np.all(rho0 > 0.0) and np.all(hs > 0.0)):
            raise ValueError("base_density_kg_m3 and scale_height_m must all be > 0")
        if not scale > 0.0:
            raise ValueError(f"scale = {scale!r}; expected a factor > 0")
        for a in (h0, rho0, hs):
            a.setflags(write=False)
        self.base_altitude_m = h0
        self.base_density_kg_m3 = rho0
        self.scale_height_m = hs
        self.scale = float(scale)

    @classmethod
    def vallado(cls, anchor_density_kg_m3: float | None = None,
                anchor_altitude_m: float | None = None) -> "PiecewiseExponentialAtmosphere":
        """The Table 8-4 model, optionally scaled to pass through one stated density.

        Parameters
        ----------
        anchor_density_kg_m3 : float or None, kg/m^3
            Density the model must give at ``anchor_altitude_m``; None for the bare table.
        anchor_altitude_m : float or None, m
            Altitude of the anchor; given together with the density.

        Returns
        -------
        PiecewiseExponentialAtmosphere
            With ``scale = anchor_density / rho_table(anchor_altitude)`` (1 without an anchor).

        Notes
        -----
        Vallado (2013), Table 8-4. The thesis (Karampudi 2019, Sec. 3.5.4) uses 1.66e-10 kg/m^3
        at 222 km, where the bare table gives 1.5415e-10: the factor is 1.0769. A constant factor
        keeps the table's shape (its scale heights) and so changes the density everywhere.
        """
        table = VALLADO_TABLE_8_4
        bare = cls(table.base_altitude_m, table.base_density_kg_m3, table.scale_height_m)
        if anchor_density_kg_m3 is None and anchor_altitude_m is None:
            return bare
        if anchor_density_kg_m3 is None or anchor_altitude_m is None:
            raise ValueError("give both anchor_density_kg_m3 and anchor_altitude_m, or neither")
        if not anchor_density_kg_m3 > 0.0:
            raise ValueError(
                f"anchor_density_kg_m3 = {anchor_density_kg_m3!r}; expected > 0 kg/m^3")
        scale = anchor_density_kg_m3 / float(bare.density_kg_m3(anchor_altitude_m))
        return cls(table.base_altitude_m, table.base_density_kg_m3, table.scale_height_m, scale)

    def band_index(self, altitude_m):
        """Index of the band used at each altitude (0 below the table, K-1 above it).

        Parameters
        ----------
        altitude_m : float or (N,) array_like, m

        Returns
        -------
        int or (N,) ndarray of int
        """
        h = np.asarray(altitude_m, dtype=np.float64)
        k = np.searchsorted(self.base_altitude_m, h, side="right") - 1
        return np.clip(k, 0, self.base_altitude_m.size - 1)[()]

    def density_kg_m3(self, altitude_m):
        """Density at the given altitude.

        Parameters
        ----------
        altitude_m : float or (N,) array_like, m
            Altitude (sphere or ellipsoid height, the caller's choice). NaN gives NaN.

        Returns
        -------
        float or (N,) ndarray, kg/m^3
            ``scale rho_k exp(-(h - h_k) / H_k)``, k the band with the largest ``h_k <= h``
            (Vallado 2013, Table 8-4).
        """
        h = np.asarray(altitude_m, dtype=np.float64)
        k = self.band_index(h)
        rho = self.scale * self.base_density_kg_m3[k] * np.exp(
            -(h - self.base_altitude_m[k]) / self.scale_height_m[k])
        return np.asarray(rho)[()]

    def local_scale_height_m(self, altitude_m):
        """Scale height of the band used at each altitude, m (e.g. for King-Hele at perigee).

        Parameters
        ----------
        altitude_m : float or (N,) array_like, m

        Returns
        -------
        float or (N,) ndarray, m
        """
        return np.asarray(self.scale_height_m[self.band_index(altitude_m)])[()]

    def __repr__(self) -> str:
        return (f"PiecewiseExponentialAtmosphere(<{self.base_altitude_m.size} bands from "
                f"{self.base_altitude_m[0]:.0f} m to {self.base_altitude_m[-1]:.0f} m>, "
                f"scale={self.scale!r})")


def height_above_sphere_m(r_eci_m):
    """Height above the equatorial sphere: ``|r| - a``, a the WGS84 semi-major axis.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) array_like, m
        Position (any Earth-centred frame).

    Returns
    -------
    float or (N,) ndarray, m

    Notes
    -----
    The thesis's altitude (Karampudi 2019: 6600 km is "222 km"). It is lower than the height
    above the ellipsoid by a f sin^2(lat), up to 21.4 km at the poles.
    """
    r = np.asarray(r_eci_m, dtype=np.float64)
    return (np.sqrt(np.sum(r * r, axis=0)) - R_EARTH_WGS84_m)[()]


def height_above_ellipsoid_m(r_eci_m):
    """Height above the WGS84 ellipsoid to first order in the flattening.

    ``h = |r| - a (1 - f sin^2(phi_gc))``, ``sin(phi_gc) = z / |r|`` (geocentric latitude).

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) array_like, m
        Position in an Earth-centred frame whose z axis is the Earth's rotation axis (eci or
        ecef; the height does not depend on the rotation about z).

    Returns
    -------
    float or (N,) ndarray, m

    Notes
    -----
    ``a (1 - f sin^2 phi)`` is the ellipsoid's radius at geocentric latitude phi to first order
    in f (the f^2 term is at most (3/8) f^2 a = 28 m), and the height is measured along the
    radius rather than the ellipsoid normal (they differ by less than h (f sin 2 phi)^2 / 2,
    6 m at h = 1000 km). The error against the exact geodetic height is below 100 m up to
    several thousand km (docs/design.md; tested against an iterative geodetic solution).
    """
    r = np.asarray(r_eci_m, dtype=np.float64)
    rn = np.sqrt(np.sum(r * r, axis=0))
    sin_phi = r[2] / rn
    return (rn - R_EARTH_WGS84_m * (1.0 - F_EARTH_WGS84 * sin_phi * sin_phi))[()]
