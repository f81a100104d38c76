"""Physical constants, one per line, SI units in the name, each with its source.

Sources
-------
- NIMA TR8350.2 (2000), *Department of Defense World Geodetic System 1984*, 3rd ed.,
  Table 3.1 (WGS84 defining parameters) and Table 3.3 (derived).
- Lemoine et al. (1998), *The Development of the Joint NASA GSFC and NIMA Geopotential Model
  EGM96*, NASA/TP-1998-206861: C20 = -4.841653717360e-4 (normalized), so J2 = -sqrt(5) C20.
- Vallado (2013), *Fundamentals of Astrodynamics and Applications*, 4th ed., Eq. 3-45
  (GMST, IAU 1982).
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

# --- Units ------------------------------------------------------------------------------------
N_PER_W_PER_DYNE_PER_W = 1.0e-5  # 1 dyne/W = 1e-5 N/W (the thesis quotes Cm in dyne/W)
W_M2_PER_W_CM2 = 1.0e4  # 1 W/cm^2 = 1e4 W/m^2

# --- The thesis's canonical units (Karampudi 2019, Sec. 3) ------------------------------------
THESIS_LU_m = 6600.0e3  # length unit: the start orbit radius
THESIS_TU_s = math.sqrt(THESIS_LU_m**3 / MU_EARTH_m3_s2)  # time unit, 849.27 s
THESIS_MU_kg = 1.0  # mass unit
