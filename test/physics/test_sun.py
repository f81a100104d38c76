"""The Sun, the Earth's shadow and the Sun's elevation (physics/sun.py) against astropy.

Independent reference: astropy 8.0 with its bundled IERS tables (astropy-iers-data; IERS
auto-download off, so nothing is fetched). Its Sun is ``get_sun`` (ERFA's epv00, a VSOP2000
fit good to about 4 km, with aberration) in GCRS, transformed to astropy's ``TEME`` frame
(through CIRS and ITRS; the polar motion and UT1 it uses on the way cancel in the round trip),
or to ``AltAz`` with pressure 0 (no refraction).

- The Sun's direction at 400 seeded random dates of 2000-2050 within 0.01 deg
  (measured: 0.0079 deg at most, rms 0.0035 deg).
- Its elevation at two stations, hourly over 2025, within 0.01 deg of astropy's AltAz with
  astropy's UT1 forced to UTC (the project's assumption; measured 0.0066 deg at Stuttgart,
  0.0072 deg at Mount Stromlo); with astropy's real UT1 the two differ by the Earth's rotation
  in |UT1 - UTC| (<= 0.095 s in 2025, i.e. <= 0.0004 deg), which the test bounds by
  ``omega |UT1 - UTC|``; the largest possible |UT1 - UTC| (0.9 s) would add at most 0.0038 deg,
  still inside 0.01 deg.
- Shadow entries and exits for three orbits over a day within 1 s of a brute-force
  computation on a 0.1 s grid from astropy's Sun with a different formulation of the same cones
  (Vallado 2013, Algorithm 34, SHADOW: the umbral and penumbral cones about the Earth-Sun
  axis); the penumbra's lit fraction monotone across each crossing. Measured: 0.13 s at most
  (168 crossings; the brute force's own resolution is 0.05 s).
- A grazing eclipse shorter than the grid step is found (the minimisation between grid points).
- Properties: nu = 1 on the dayside, 0 on the anti-Sun axis below the umbra's apex, within
  [0, 1] everywhere above the surface.
"""

import math
import warnings

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from laser_station.physics.constants import (
    AU_m,
    MU_EARTH_m3_s2,
    OMEGA_EARTH_GMST_rad_s,
    R_EARTH_WGS84_m,
    R_SUN_m,
    SECONDS_PER_DAY_s,
)
from laser_station.physics.frames import EarthRotation, Site, julian_date_from_iso
from laser_station.physics.sun import (
    ShadowEvent,
    find_shadow_crossings,
    shadow_function,
    shadow_margins_rad,
    sun_elevation_rad,
    sun_position_eci_m,
)


@pytest.fixture(autouse=True)
def _raise_on_fp_errors():
    """House style 7: floating-point errors raise here (underflow aside: a subnormal
    component is no physics error), restored after each test so no other module inherits it."""
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)


DEG = math.pi / 180.0
SUN_DIRECTION_TOL_deg = 0.01  # issue 23: "a Sun position good to 0.01 deg"
SUN_ELEVATION_TOL_deg = 0.01  # issue 23: "the Sun's elevation within 0.01 deg"
SHADOW_TIME_TOL_s = 1.0  # issue 23: "shadow entry and exit within 1 s"
SCAN_STEP_s = 10.0  # the brute force's scan for the steps to resample (see _brute)
BRUTE_STEP_s = 0.1  # the brute force's grid (its times are the grid midpoints, +-0.05 s)
ASTROPY_SUN_STEP_s = 600.0  # astropy's Sun sampled and interpolated linearly (see _brute)
# Stations (WGS84): Stuttgart (DLR, 48.78 N) and Mount Stromlo (35.32 S, the SLR station).
STATIONS = {"stuttgart": (48.78, 9.18, 300.0), "mount_stromlo": (-35.32, 149.01, 805.0)}


@pytest.fixture(scope="module")
def astropy_sun():
    """astropy's Sun in TEME and in AltAz, offline (one import for the module)."""
    from astropy.utils import data, iers
    iers.conf.auto_download = False  # the bundled IERS-A/B tables of astropy-iers-data
    data.conf.allow_internet = False  # and no attempt at a leap-second file either
    from astropy.coordinates import ITRS, TEME, AltAz, EarthLocation, get_sun
    from astropy.time import Time
    import astropy.units as u

    def quiet(fn):
        def wrapped(*args, **kwargs):
            with warnings.catch_warnings():
                # ERFA flags UTC dates past its leap-second table as "dubious year" (no leap
                # second is assumed, as we do); astropy falls back to the 50-year mean polar
                # motion past its IERS table, which cancels in GCRS -> ITRS -> TEME.
                warnings.filterwarnings("ignore", message=".*dubious year.*")
                warnings.filterwarnings("ignore", message=".*polar motion.*")
                warnings.filterwarnings("ignore", message=".*leap-second.*expired.*")
                return fn(*args, **kwargs)
        return wrapped

    @quiet
    def times(jd_utc, ut1_is_utc=True):
        t = Time(np.asarray(jd_utc, dtype=float), format="jd", scale="utc")
        if ut1_is_utc:
            t.delta_ut1_utc = np.zeros(t.shape)
        return t

    @quiet
    def teme_m(jd_utc):
        t = times(jd_utc)
        return get_sun(t).transform_to(TEME(obstime=t)).cartesian.xyz.to_value(u.m)

    itrs_cache = {}

    @quiet
    def elevation_deg(jd_utc, lat_deg, lon_deg, alt_m, ut1_is_utc=True):
        """The Sun's AltAz altitude; GCRS -> ITRS once per set of times, then -> AltAz (the
        same numbers as GCRS -> AltAz directly, to 1e-13 deg, at half the cost)."""
        key = (jd_utc.tobytes(), ut1_is_utc)
        if key not in itrs_cache:
            t = times(jd_utc, ut1_is_utc)
            itrs_cache[key] = (get_sun(t).transform_to(ITRS(obstime=t)), t)
        sun_itrs, t = itrs_cache[key]
        where = EarthLocation.from_geodetic(lon_deg * u.deg, lat_deg * u.deg, alt_m * u.m,
                                            ellipsoid="WGS84")
        frame = AltAz(obstime=t, location=where, pressure=0.0 * u.hPa)
        return sun_itrs.transform_to(frame).alt.to_value(u.deg), t

    return {"teme_m": teme_m, "elevation_deg": elevation_deg}


def _angle_deg(u_vec, v_vec):
    cross = np.linalg.norm(np.cross(u_vec, v_vec, axis=0), axis=0)
    return np.degrees(np.arctan2(cross, np.sum(u_vec * v_vec, axis=0)))


# --- the Sun's position ---------------------------------------------------------------------

def test_sun_direction_matches_astropy_2000_2050(astropy_sun):
    rng = np.random.default_rng(23)
    jd = rng.uniform(julian_date_from_iso("2000-01-01"), julian_date_from_iso("2050-12-31"),
                     400)
    ours = sun_position_eci_m(jd)
    ref = astropy_sun["teme_m"](jd)
    err_deg = _angle_deg(ours, ref)
    assert err_deg.max() < SUN_DIRECTION_TOL_deg, (jd[np.argmax(err_deg)], err_deg.max())
    # the distance: Meeus's series to ~1e-5 au, plus the Moon's wobble we do not apply to it
    rel = np.abs(np.linalg.norm(ours, axis=0) / np.linalg.norm(ref, axis=0) - 1.0)
    assert rel.max() < 1.0e-4, rel.max()


def test_sun_position_epoch_and_offset_agree():
    """An epoch plus seconds is the same instant as the later Julian date."""
    jd0 = julian_date_from_iso("2025-03-20T00:00:00Z")
    t_s = np.array([0.0, 3600.0, 40.0 * SECONDS_PER_DAY_s])
    np.testing.assert_allclose(sun_position_eci_m(jd0, t_s),
                               sun_position_eci_m(jd0 + t_s / SECONDS_PER_DAY_s),
                               rtol=0.0, atol=1.0e3)  # 1 km of 1.5e8 km: float64 date rounding
    assert sun_position_eci_m(jd0).shape == (3,)
    assert sun_position_eci_m(jd0, t_s).shape == (3, 3)


def test_sun_at_the_march_equinox_is_on_the_equator():
    """2025-03-20 09:01 UTC, the equinox (USNO): declination 0 within the series' 0.01 deg."""
    r = sun_position_eci_m(julian_date_from_iso("2025-03-20T09:01:00Z"))
    dec_deg = math.degrees(math.asin(r[2] / np.linalg.norm(r)))
    ra_deg = math.degrees(math.atan2(r[1], r[0]))
    assert abs(dec_deg) < 0.01, dec_deg
    assert abs(ra_deg) < 0.03, ra_deg  # RA = 0 at the true equinox; TEME's is 0.004 deg off


# --- the Sun's elevation at a station -------------------------------------------------------

@pytest.mark.parametrize("station", sorted(STATIONS))
def test_sun_elevation_matches_astropy_altaz(astropy_sun, station):
    lat_deg, lon_deg, alt_m = STATIONS[station]
    epoch = julian_date_from_iso("2025-01-01T00:00:00Z")
    t_s = np.arange(0.0, 365.0 * SECONDS_PER_DAY_s, 3600.0)
    site = Site.from_degrees(lat_deg, lon_deg, alt_m)
    ours_deg = np.degrees(sun_elevation_rad(site, EarthRotation(epoch), t_s))
    jd = epoch + t_s / SECONDS_PER_DAY_s
    ref_deg, _ = astropy_sun["elevation_deg"](jd, lat_deg, lon_deg, alt_m)
    err = np.abs(ours_deg - ref_deg)
    assert err.max() < SUN_ELEVATION_TOL_deg, (t_s[np.argmax(err)], err.max())
    assert ours_deg.min() < -40.0 and ours_deg.max() > 50.0  # a year of days and nights

    # astropy with its real UT1 (daily samples) differs by the Earth's rotation in
    # UT1 - UTC and no more: omega |UT1 - UTC| bounds the change of any elevation
    daily = slice(None, None, 24)
    real_deg, t = astropy_sun["elevation_deg"](jd[daily], lat_deg, lon_deg, alt_m,
                                               ut1_is_utc=False)
    dut1_s = np.abs(t.delta_ut1_utc)
    assert 0.0 < dut1_s.max() < 0.9  # real UT1 - UTC was used
    bound_deg = np.degrees(OMEGA_EARTH_GMST_rad_s * dut1_s) * 1.01 + 1.0e-7
    assert np.all(np.abs(real_deg - ref_deg[daily]) <= bound_deg)
    assert np.abs(real_deg - ours_deg[daily]).max() < SUN_ELEVATION_TOL_deg


# --- the shadow ------------------------------------------------------------------------------

def _two_body(a_m, e, i_rad, raan_rad, argp_rad, m0_rad):
    """A Keplerian trajectory ``state_at(t_s)`` (Newton on Kepler's equation, perifocal ->
    eci by the 3-1-3 rotation): written here, so the crossings and the brute force share only
    the trajectory they are given."""
    n_rad_s = math.sqrt(MU_EARTH_m3_s2 / a_m ** 3)
    cO, sO = math.cos(raan_rad), math.sin(raan_rad)
    ci, si = math.cos(i_rad), math.sin(i_rad)
    cw, sw = math.cos(argp_rad), math.sin(argp_rad)
    p_hat = np.array([cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si])
    q_hat = np.array([-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si])

    def state_at(t_s):
        mean = m0_rad + n_rad_s * np.asarray(t_s, dtype=float)
        ecc_anom = mean.copy()
        for _ in range(30):
            ecc_anom = ecc_anom - (ecc_anom - e * np.sin(ecc_anom) - mean) / (
                1.0 - e * np.cos(ecc_anom))
        x = a_m * (np.cos(ecc_anom) - e)
        y = a_m * math.sqrt(1.0 - e * e) * np.sin(ecc_anom)
        r = np.outer(p_hat, x) + np.outer(q_hat, y)
        return r, np.zeros_like(r)  # the velocity is not used by the shadow

    return state_at


ORBITS = {  # name: (epoch, a_m, e, i_deg, raan_deg, argp_deg, m0_deg)
    "circular_600km_sso_march": ("2025-03-20T00:00:00Z", R_EARTH_WGS84_m + 600.0e3, 0.0,
                                 97.8, 40.0, 0.0, 0.0),
    "circular_600km_iss_like_june": ("2025-06-21T00:00:00Z", R_EARTH_WGS84_m + 600.0e3, 0.0,
                                     51.6, 60.0, 0.0, 30.0),
    "eccentric_500x2500km_december": ("2025-12-21T00:00:00Z", R_EARTH_WGS84_m + 1500.0e3,
                                      1000.0e3 / (R_EARTH_WGS84_m + 1500.0e3), 63.4, 300.0,
                                      270.0, 0.0),
}


def _vallado_shadow(r_m, r_sun_m):
    """(in penumbra or umbra, in umbra) by Vallado (2013) Algorithm 34, SHADOW: the cones
    tangent to the Sun and the Earth, half-angles asin((R_sun -+ R_earth) / |r_sun|)."""
    d = np.linalg.norm(r_sun_m, axis=0)
    s_hat = r_sun_m / d
    behind = -np.sum(r_m * s_hat, axis=0)  # distance behind the Earth along the anti-Sun axis
    vert = np.linalg.norm(r_m + behind * s_hat, axis=0)  # distance from the axis
    a_pen = np.arcsin((R_SUN_m + R_EARTH_WGS84_m) / d)
    a_umb = np.arcsin((R_SUN_m - R_EARTH_WGS84_m) / d)
    pen_vert = np.tan(a_pen) * (R_EARTH_WGS84_m / np.sin(a_pen) + behind)
    umb_vert = np.tan(a_umb) * (R_EARTH_WGS84_m / np.sin(a_umb) - behind)
    return (behind > 0.0) & (vert <= pen_vert), (behind > 0.0) & (vert <= umb_vert)


def _brute(astropy_sun, state_at, epoch_jd):
    """Crossing times (grid midpoints) and kinds on a 0.1 s grid, astropy's Sun.

    A scan every 10 s over the day finds where either cone's test changes; each such step is
    then resampled every 0.1 s over 10 s either side (a LEO penumbra lasts over 8 s, so no
    change is missed). astropy's Sun is sampled every 600 s and interpolated linearly: it turns
    0.007 deg in 600 s, so the chord is within (0.007 deg)^2 / 8 = 2e-9 rad of the arc."""
    coarse_s = np.arange(0.0, SECONDS_PER_DAY_s + ASTROPY_SUN_STEP_s, ASTROPY_SUN_STEP_s)
    sun_coarse = astropy_sun["teme_m"](epoch_jd + coarse_s / SECONDS_PER_DAY_s)

    def flags(t):
        r_sun = np.stack([np.interp(t, coarse_s, sun_coarse[k]) for k in range(3)])
        return _vallado_shadow(state_at(t)[0], r_sun)

    scan = np.arange(0.0, SECONDS_PER_DAY_s + SCAN_STEP_s / 2, SCAN_STEP_s)
    changed = np.flatnonzero(np.any(np.diff(np.array(flags(scan)), axis=1) != 0, axis=0))
    events = []
    for j in changed:
        t = np.arange(scan[j] - SCAN_STEP_s, scan[j + 1] + SCAN_STEP_s, BRUTE_STEP_s)
        pen, umb = flags(t)
        for flag, (entry, exit_) in ((pen, (ShadowEvent.PENUMBRA_ENTRY,
                                            ShadowEvent.PENUMBRA_EXIT)),
                                     (umb, (ShadowEvent.UMBRA_ENTRY, ShadowEvent.UMBRA_EXIT))):
            k = np.flatnonzero(flag[:-1] != flag[1:])
            events += [(0.5 * (t[i] + t[i + 1]), entry if flag[i + 1] else exit_) for i in k]
    # a crossing near a scan point is seen from both neighbouring steps' windows: keep one
    events = {(round(t, 6), kind) for t, kind in events if 0.0 <= t <= SECONDS_PER_DAY_s}
    return sorted(events, key=lambda e: e[0])


@pytest.mark.parametrize("orbit", sorted(ORBITS))
def test_shadow_crossings_match_a_brute_force_on_astropys_sun(astropy_sun, orbit):
    epoch_iso, a_m, e, i_deg, raan_deg, argp_deg, m0_deg = ORBITS[orbit]
    epoch_jd = julian_date_from_iso(epoch_iso)
    state_at = _two_body(a_m, e, i_deg * DEG, raan_deg * DEG, argp_deg * DEG, m0_deg * DEG)
    ours = find_shadow_crossings(state_at, epoch_jd, 0.0, SECONDS_PER_DAY_s)
    ref = _brute(astropy_sun, state_at, epoch_jd)
    assert len(ref) >= 40, len(ref)  # >= 10 eclipses a day, each with four crossings
    assert [c.event for c in ours] == [kind for _, kind in ref]
    dt = np.array([c.t_s - t_ref for c, (t_ref, _) in zip(ours, ref)])
    assert np.abs(dt).max() < SHADOW_TIME_TOL_s, np.abs(dt).max()

    # nu across each penumbra: 1 to 0 on the way in, 0 to 1 on the way out, monotone
    r_sun_at = lambda t: sun_position_eci_m(epoch_jd, t)  # noqa: E731
    for start, end in zip(ours[:-1], ours[1:]):
        if (start.event, end.event) not in ((ShadowEvent.PENUMBRA_ENTRY, ShadowEvent.UMBRA_ENTRY),
                                            (ShadowEvent.UMBRA_EXIT, ShadowEvent.PENUMBRA_EXIT)):
            continue
        t = np.linspace(start.t_s, end.t_s, 201)
        nu = shadow_function(state_at(t)[0], r_sun_at(t))
        step = np.diff(nu) if start.event is ShadowEvent.UMBRA_EXIT else -np.diff(nu)
        assert np.all(step >= -1e-12), step.min()
        assert nu[0] == pytest.approx(1.0 if start.event is ShadowEvent.PENUMBRA_ENTRY else 0.0,
                                      abs=1e-6)
        assert 5.0 < end.t_s - start.t_s < 60.0  # a LEO penumbra: seconds, not minutes


def test_a_coarse_grid_finds_the_same_crossings():
    """Brent's method locates the crossings, the grid only brackets them: 10 s and 120 s."""
    epoch_iso, a_m, e, i_deg, raan_deg, argp_deg, m0_deg = ORBITS["circular_600km_sso_march"]
    state_at = _two_body(a_m, e, i_deg * DEG, raan_deg * DEG, argp_deg * DEG, m0_deg * DEG)
    jd = julian_date_from_iso(epoch_iso)
    fine = find_shadow_crossings(state_at, jd, 0.0, 6.0 * 3600.0, step_s=10.0)
    coarse = find_shadow_crossings(state_at, jd, 0.0, 6.0 * 3600.0, step_s=120.0)
    assert [c.event for c in fine] == [c.event for c in coarse] and len(fine) >= 12
    np.testing.assert_allclose([c.t_s for c in fine], [c.t_s for c in coarse], atol=1e-5)


# --- properties of the shadow function ------------------------------------------------------

_dates = st.floats(julian_date_from_iso("2000-01-01"), julian_date_from_iso("2050-12-31"))
# a direction as (longitude, sine of latitude): uniform on the sphere
_directions = st.tuples(st.floats(0.0, 2.0 * math.pi), st.floats(-1.0, 1.0))


def _unit(v):
    if len(v) == 2:
        lon, z = v
        rho = math.sqrt(1.0 - z * z)
        return np.array([rho * math.cos(lon), rho * math.sin(lon), z])
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


@given(jd=_dates, direction=_directions, altitude_m=st.floats(100.0e3, 40000.0e3))
def test_nu_is_one_on_the_dayside(jd, direction, altitude_m):
    r_sun = sun_position_eci_m(jd)
    u = _unit(direction)
    if np.dot(u, r_sun) < 0.0:
        u = -u  # the sunward hemisphere
    assert shadow_function((R_EARTH_WGS84_m + altitude_m) * u, r_sun) == 1.0


@given(jd=_dates, fraction=st.floats(0.0, 0.9), altitude_m=st.floats(100.0e3, 1.0e6))
def test_nu_is_zero_on_the_anti_sun_axis_below_the_umbras_apex(jd, fraction, altitude_m):
    r_sun = sun_position_eci_m(jd)
    apex_m = R_EARTH_WGS84_m * np.linalg.norm(r_sun) / (R_SUN_m - R_EARTH_WGS84_m)  # 1.38e9 m
    dist_m = max(R_EARTH_WGS84_m + altitude_m, fraction * apex_m)
    assert shadow_function(-dist_m * _unit(r_sun), r_sun) == 0.0
    assert shadow_margins_rad(-dist_m * _unit(r_sun), r_sun)[1] < 0.0


@given(jd=_dates, direction=_directions, altitude_m=st.floats(1.0, 1.0e9))
def test_nu_is_a_fraction(jd, direction, altitude_m):
    r_sun = sun_position_eci_m(jd)
    nu = shadow_function((R_EARTH_WGS84_m + altitude_m) * _unit(direction), r_sun)
    assert 0.0 <= nu <= 1.0


def test_nu_beyond_the_apex_is_the_annular_fraction():
    """On the axis at 2 apex distances the Earth is a disc inside the Sun's: 1 - b^2 / a^2."""
    r_sun = np.array([AU_m, 0.0, 0.0])
    apex_m = R_EARTH_WGS84_m * AU_m / (R_SUN_m - R_EARTH_WGS84_m)
    r = np.array([-2.0 * apex_m, 0.0, 0.0])
    a = math.asin(R_SUN_m / (AU_m + 2.0 * apex_m))
    b = math.asin(R_EARTH_WGS84_m / (2.0 * apex_m))
    assert shadow_function(r, r_sun) == pytest.approx(1.0 - (b / a) ** 2, rel=1e-12)


def test_nu_broadcasts_and_is_nan_below_the_surface():
    r_sun = np.array([AU_m, 0.0, 0.0])
    r = np.array([[7.0e6, -7.0e6, 1.0e6], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    nu = shadow_function(r, r_sun[:, None])
    assert nu.shape == (3,) and nu[0] == 1.0 and nu[1] == 0.0 and math.isnan(nu[2])
    assert isinstance(shadow_function(r[:, 0], r_sun), float)


def test_a_grazing_eclipse_shorter_than_the_step_is_found():
    """A circular orbit whose night side just dips into the penumbra (and not the umbra): the
    dip lasts under the 120 s grid step, no grid point sees it, and the minimisation between
    grid points still finds both crossings, where a 1 s grid puts them."""
    jd = julian_date_from_iso("2025-03-20T00:00:00Z")
    s_hat = sun_position_eci_m(jd)
    s_hat = s_hat / np.linalg.norm(s_hat)
    e1 = np.cross(s_hat, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(s_hat, e1)
    r_m = R_EARTH_WGS84_m + 600.0e3
    n_rad_s = math.sqrt(MU_EARTH_m3_s2 / r_m ** 3)
    quarter_s = 0.5 * math.pi / n_rad_s  # the closest approach to the shadow's axis

    def orbit(beta_rad):
        u1 = -math.cos(beta_rad) * s_hat + math.sin(beta_rad) * e2

        def state_at(t_s):
            theta = n_rad_s * np.asarray(t_s, dtype=float) - 0.5 * math.pi
            r = r_m * (np.outer(u1, np.cos(theta)) + np.outer(e1, np.sin(theta)))
            return r, np.zeros_like(r)
        return state_at

    def deepest(beta_rad):  # the penumbra margin at the closest approach, rad
        r = orbit(beta_rad)(np.array([quarter_s]))[0]
        return float(shadow_margins_rad(r, sun_position_eci_m(jd, quarter_s)[:, None])[0][0])

    lo, hi = 0.0, 0.5 * math.pi  # deepest(lo) < 0 < deepest(hi): bisect to a -2e-5 rad graze
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if deepest(mid) < -2.0e-5 else (lo, mid)
    state_at = orbit(lo)
    window = (quarter_s - 1000.0, quarter_s + 1000.0)
    grid = np.linspace(*window, math.ceil(2000.0 / 120.0) + 1)  # find_shadow_crossings's grid
    assert np.all(shadow_margins_rad(state_at(grid)[0],
                                     sun_position_eci_m(jd, grid))[0] > 0.0)  # grid misses it
    coarse = find_shadow_crossings(state_at, jd, *window, step_s=120.0)
    fine = find_shadow_crossings(state_at, jd, *window, step_s=1.0)
    assert [c.event for c in coarse] == [ShadowEvent.PENUMBRA_ENTRY, ShadowEvent.PENUMBRA_EXIT]
    assert [c.event for c in fine] == [c.event for c in coarse]
    np.testing.assert_allclose([c.t_s for c in coarse], [c.t_s for c in fine], atol=1e-5)
    assert 0.0 < coarse[1].t_s - coarse[0].t_s < 120.0
