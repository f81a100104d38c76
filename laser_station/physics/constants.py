"""Physical constants, one per line, SI units in the name, each with its source.

Sources
-------
- NIMA TR8350.2 (2000), *Department of Defense World Geodetic System 1984*, 3rd ed.,
  Table 3.1 (WGS84 defining parameters) and Table 3.3 (derived).
- Lemoine et al. (1998), *The Development of the Joint NASA GSFC and NIMA Geopotential Model
  EGM96*, NASA/TP-1998-206861: C20 = -4.841653717360e-4 (normalized), so J2 = -sqrt(5) C20.
- Vallado (2013), *Fundamentals of Astrodynamics and Applications*, 4th ed., Eq. 3-45
  (GMST, IAU 1982).
- Meeus (1998), *Astronomical Algorithms*, 2nd ed., Ch. 22 (mean obliquity) and Ch. 25 (the
  Sun, low accuracy, with the nutation's main term), the series the Astronomical Almanac's
  Section C "Low-precision formulas for the Sun" and Vallado (2013) Algorithm 29 truncate.
- IAU 2012 Resolution B2 (the astronomical unit); IAU 2015 Resolution B3 (nominal solar radius).
- IERS Bulletin C (TAI - UTC = 37 s since 2017-01-01).
- Karampudi (2019), MSc thesis, Wichita State University: the canonical units LU, TU, MU.
"""

import math

# --- Earth: WGS84 (NIMA TR8350.2, Table 3.1) --------------------------------------------------
R_EARTH_WGS84_m = 6378137.0  # semi-major (equatorial) axis, TR8350.2 Table 3.1
F_EARTH_WGS84 = 1.0 / 298.257223563  # flattening, TR8350.2 Table 3.1
E2_EARTH_WGS84 = F_EARTH_WGS84 * (2.0 - F_EARTH_WGS84)  # first ecc. squared, Table 3.3
B_EARTH_WGS84_m = R_EARTH_WGS84_m * (1.0 - F_EARTH_WGS84)  # 6356752.3142 m, Table 3.3
MU_EARTH_m3_s2 = 3.986004418e14  # GM incl. atmosphere, TR8350.2 Table 3.1 (also EGM96)
OMEGA_EARTH_WGS84_rad_s = 7.292115e-5  # nominal mean angular velocity, TR8350.2 Table 3.1

# --- Gravity field: EGM96 (Lemoine et al. 1998) -----------------------------------------------
J2_EARTH = 1.0826266835531513e-3  # = -sqrt(5) * C20, C20 = -4.841653717360e-4 (EGM96, normalized)

# --- Earth rotation in the "eci" frame (true equator, mean equinox of date; see frames.py) ----
# GMST (IAU 1982, Vallado 2013 Eq. 3-45) in seconds of time:
#   67310.54841 + (876600 h + 8640184.812866) T + 0.093104 T^2 - 6.2e-6 T^3,
# T in Julian centuries of UT1 from J2000.
GMST_COEFFS_s = (67310.54841, 876600.0 * 3600.0 + 8640184.812866, 0.093104, -6.2e-6)
# Its rate at T = 0: (1 + 8640184.812866 / (36525 * 86400)) * 2 pi / 86400 = 7.29211585e-5 rad/s.
OMEGA_EARTH_GMST_rad_s = GMST_COEFFS_s[1] / (36525.0 * 86400.0) * 2.0 * math.pi / 86400.0

# --- Time -------------------------------------------------------------------------------------
SECONDS_PER_DAY_s = 86400.0
NS_PER_S = 1_000_000_000  # integer nanoseconds per second (ROS time stamps, the lockstep)
JD_J2000_day = 2451545.0  # Julian date of J2000.0 (2000-01-01 12:00 TT); used with UT1 in GMST
JD_UNIX_EPOCH_day = 2440587.5  # JD of 1970-01-01 00:00 UTC, the Unix epoch (Meeus 1998, Ch. 7)
DAYS_PER_JULIAN_CENTURY_day = 36525.0

# --- Time scales (the Sun's series runs on TT; see physics/sun.py) --------------------------
# TT - UTC = 32.184 s (TT - TAI) + 37 s (TAI - UTC since 2017-01-01, IERS Bulletin C): the
# value of every date from 2017 on (no leap second announced since); 32.184 + 32 s in 2000.
TT_MINUS_UTC_s = 32.184 + 37.0

# --- The Sun: Meeus (1998), Ch. 25, "low accuracy" (0.01 deg); T in Julian centuries of TT ----
# The series the Astronomical Almanac's low-precision Sun (Section C) truncates, with the
# secular terms of its elements kept (physics/sun.py says why). Polynomials in T, ascending.
AU_m = 149597870700.0  # astronomical unit, exact, IAU 2012 Resolution B2
R_SUN_m = 6.957e8  # nominal solar (photospheric) radius, IAU 2015 Resolution B3
SUN_MEAN_LONGITUDE_deg = (280.46646, 36000.76983, 0.0003032)  # L0, Meeus Eq. 25.2
SUN_MEAN_ANOMALY_deg = (357.52911, 35999.05029, -0.0001537)  # M, Meeus Eq. 25.3
EARTH_ORBIT_ECCENTRICITY = (0.016708634, -0.000042037, -0.0000001267)  # e, Meeus Eq. 25.4
# Equation of the centre C = C1 sin M + C2 sin 2M + C3 sin 3M (Meeus Ch. 25, p. 164):
SUN_CENTRE_SIN_M_deg = (1.914602, -0.004817, -0.000014)
SUN_CENTRE_SIN_2M_deg = (0.019993, -0.000101)
SUN_CENTRE_SIN_3M_deg = 0.000289
SUN_DISTANCE_SCALE_au = 1.000001018  # R = 1.000001018 (1 - e^2) / (1 + e cos nu), Eq. 25.5
SUN_ABERRATION_deg = -0.00569  # annual aberration in longitude (20.4898"/R), Meeus p. 164
# Mean obliquity of the ecliptic, IAU 1976 (Lieske et al. 1977; Meeus Eq. 22.2):
# 23 deg 26' 21.448" - 46.8150" T - 0.00059" T^2 + 0.001813" T^3.
MEAN_OBLIQUITY_arcsec = (84381.448, -46.8150, -0.00059, 0.001813)
ARCSEC_PER_DEG = 3600.0
# The nutation's 18.6-year term (Meeus 1998, Ch. 25, p. 164-165): Omega = 125.04 - 1934.136 T,
# dpsi = -0.00478 sin(Omega), deps = +0.00256 cos(Omega), deg.
MOON_NODE_LONGITUDE_deg = (125.04, -1934.136)
NUTATION_LONGITUDE_deg = -0.00478
NUTATION_OBLIQUITY_deg = 0.00256

# The Earth's offset from the Earth-Moon barycentre moves the Sun's geocentric longitude by
# (mu / (1 + mu)) a_Moon / 1 au sin(D) = 6.4 arcsec sin(D), D the Moon's mean elongation:
MOON_EARTH_MASS_RATIO = 1.0 / 81.30056  # IAU 2009 System of Astronomical Constants (Luzum 2011)
MOON_MEAN_DISTANCE_m = 384400.0e3  # mean Earth-Moon distance (Meeus 1998, Ch. 47)
MOON_MEAN_ELONGATION_deg = (297.8501921, 445267.1114034)  # D, Meeus 1998 Eq. 47.2

# --- Units ------------------------------------------------------------------------------------
N_PER_W_PER_DYNE_PER_W = 1.0e-5  # 1 dyne/W = 1e-5 N/W (the thesis quotes Cm in dyne/W)
W_M2_PER_W_CM2 = 1.0e4  # 1 W/cm^2 = 1e4 W/m^2

# --- The thesis's canonical units (Karampudi 2019, Sec. 3) ------------------------------------
THESIS_LU_m = 6600.0e3  # length unit: the start orbit radius
THESIS_TU_s = math.sqrt(THESIS_LU_m**3 / MU_EARTH_m3_s2)  # time unit, 849.27 s
THESIS_MU_kg = 1.0  # mass unit
