"""Properties of laser_station.physics.frames: round trips, geometry, broadcasting, parsing."""

import dataclasses
from datetime import datetime, timedelta
import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from laser_station.physics import frames, orbits
from laser_station.physics.constants import (
    B_EARTH_WGS84_m,
    OMEGA_EARTH_GMST_rad_s,
    R_EARTH_WGS84_m,
    SECONDS_PER_DAY_s,
)

METER = 1.0
MM = 1e-3 * METER
DEG = math.pi / 180.0

SETTINGS = settings(max_examples=60, deadline=None, database=None)

lat_st = st.floats(-math.pi / 2, math.pi / 2)
lon_st = st.floats(-math.pi, math.pi)
t_st = st.floats(-1e6, 1e6)
jd_st = st.floats(2433282.5, 2469807.5)  # 1950-2050
coord_st = st.floats(-5e7, 5e7)
vec_st = st.tuples(coord_st, coord_st, coord_st).map(np.array)


@pytest.fixture(autouse=True, scope="module")
def _raise_on_floating_point_errors():
    with np.errstate(divide="raise", over="raise", invalid="raise", under="ignore"):
        yield


# --- time --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["2025-03-20T00:00:00Z", "2025-03-20T00:00:00+00:00", "2025-03-20T00:00:00", "2025-03-20",
     "2025-03-20T02:00:00+02:00", "2025-03-19T19:00:00-05:00", " 2025-03-20T00:00:00Z "],
)
def test_iso_variants_give_the_same_julian_date(text):
    # 2025-03-20T00:00 UTC = JD 2460754.5 (J2000 + 9210.5 days).
    assert frames.julian_date_from_iso(text) == 2460754.5


def test_fractional_seconds_and_leap_second():
    jd0 = frames.julian_date_from_iso("2016-12-31T23:59:59Z")
    jd_frac = frames.julian_date_from_iso("2016-12-31T23:59:59.25Z")
    assert abs((jd_frac - jd0) * SECONDS_PER_DAY_s - 0.25) <= 1e-4  # float64 JD: ~40 us
    # The leap second 2016-12-31T23:59:60 maps onto 2017-01-01T00:00:00 (UT1 has no leap).
    assert frames.julian_date_from_iso("2016-12-31T23:59:60Z") == frames.julian_date_from_iso(
        "2017-01-01T00:00:00Z"
    )


@pytest.mark.parametrize(
    "bad", ["", "yesterday", "2025-13-01T00:00:00Z", "2025-03-20T25:00:00Z", "2025/03/20 00:00"]
)
def test_bad_iso_strings_raise_a_clear_value_error(bad):
    with pytest.raises(ValueError, match="ISO 8601"):
        frames.julian_date_from_iso(bad)


def test_non_string_epoch_raises_type_error():
    with pytest.raises(TypeError, match="ISO 8601"):
        frames.julian_date_from_iso(2451545.0)


@SETTINGS
@given(
    st.datetimes(min_value=datetime(1950, 1, 1), max_value=datetime(2050, 1, 1)),
    st.integers(-10**6, 10**6),
)
def test_julian_date_differences_are_elapsed_days(moment, step_s):
    later = moment + timedelta(seconds=step_s)
    jd0 = frames.julian_date_from_iso(moment.isoformat() + "Z")
    jd1 = frames.julian_date_from_iso(later.isoformat() + "Z")
    # Two float64 JDs near 2.45e6 each carry 4.7e-10 day of rounding (40 us).
    assert abs((jd1 - jd0) * SECONDS_PER_DAY_s - step_s) <= 1e-4


@SETTINGS
@given(jd_st, st.floats(-SECONDS_PER_DAY_s, SECONDS_PER_DAY_s))
def test_gmst_advances_at_the_sidereal_rate(jd, dt_s):
    theta0 = frames.gmst_rad(jd)
    theta1 = frames.gmst_rad(jd + dt_s / SECONDS_PER_DAY_s)
    assert 0.0 <= theta0 < 2 * math.pi
    diff = (theta1 - theta0 - OMEGA_EARTH_GMST_rad_s * dt_s + math.pi) % (2 * math.pi) - math.pi
    # The rate drifts by 2 c2 T / c1 ~ 1e-11 relative over +-50 yr; JD rounding 3e-9 rad each.
    assert abs(diff) <= 2e-8


def test_gmst_broadcasts_over_arrays():
    jd = np.array([[2451545.0, 2460754.5], [2448855.0097222222, 2440587.5]])
    theta = frames.gmst_rad(jd)
    assert theta.shape == (2, 2)
    assert theta[1, 0] == frames.gmst_rad(2448855.0097222222)
    assert isinstance(frames.gmst_rad(2451545.0), float)


# --- Earth rotation ----------------------------------------------------------------------------


def test_earth_rotation_epoch_angle():
    rotation = frames.EarthRotation.from_iso("2025-03-20T00:00:00Z")
    assert rotation.theta0_rad == frames.gmst_rad(2460754.5)
    assert rotation.angle_rad(0.0) == rotation.theta0_rad
    assert rotation.angle_rad(100.0) == rotation.theta0_rad + OMEGA_EARTH_GMST_rad_s * 100.0
    with pytest.raises(ValueError, match="finite"):
        frames.EarthRotation(float("nan"))


@SETTINGS
@given(jd_st, vec_st, t_st)
def test_eci_ecef_round_trip_preserves_vectors(jd, r_eci_m, t_s):
    rotation = frames.EarthRotation(jd)
    r_ecef = rotation.eci_to_ecef(r_eci_m, t_s)
    assert r_ecef.shape == (3,)
    assert r_ecef[2] == r_eci_m[2]  # a rotation about the Earth's axis
    scale = 1e-15 * max(1.0, float(np.linalg.norm(r_eci_m)))
    assert abs(np.linalg.norm(r_ecef) - np.linalg.norm(r_eci_m)) <= 4 * scale
    np.testing.assert_allclose(rotation.ecef_to_eci(r_ecef, t_s), r_eci_m, rtol=0, atol=4 * scale)
    R = rotation.R_ecef_from_eci(t_s)
    assert R.shape == (3, 3)
    np.testing.assert_allclose(R @ R.T, np.eye(3), rtol=0, atol=1e-15)
    assert abs(np.linalg.det(R) - 1.0) <= 1e-15
    np.testing.assert_allclose(R @ r_eci_m, r_ecef, rtol=0, atol=4 * scale)
    assert rotation.rotation_at(t_s).tolist() == R.tolist()


def test_ecef_axis_points_at_greenwich_meridian():
    # At t with theta = 0 the frames coincide; a quarter turn later eci +x is ecef -y.
    rotation = frames.EarthRotation(2451545.0)
    t_zero_s = (2 * math.pi - rotation.theta0_rad) / OMEGA_EARTH_GMST_rad_s
    np.testing.assert_allclose(rotation.R_ecef_from_eci(t_zero_s), np.eye(3), atol=1e-12)
    t_quarter_s = t_zero_s + 0.5 * math.pi / OMEGA_EARTH_GMST_rad_s
    np.testing.assert_allclose(
        rotation.eci_to_ecef(np.array([1.0, 0.0, 0.0]), t_quarter_s), [0.0, -1.0, 0.0], atol=1e-12
    )


@SETTINGS
@given(jd_st, lat_st, lon_st, st.floats(-1e3, 1e4), t_st)
def test_station_velocity_is_the_time_derivative_of_its_eci_position(jd, lat, lon, alt, t_s):
    rotation = frames.EarthRotation(jd)
    r_ecef = frames.geodetic_to_ecef(lat, lon, alt)
    r_eci, v_eci = rotation.station_state_eci(r_ecef, t_s)
    np.testing.assert_allclose(r_eci, rotation.ecef_to_eci(r_ecef, t_s), rtol=0, atol=1e-8)
    h_s = 1.0
    fd = (rotation.ecef_to_eci(r_ecef, t_s + h_s) - rotation.ecef_to_eci(r_ecef, t_s - h_s)) / (
        2 * h_s
    )
    # Central difference error omega^3 r h^2 / 6 ~ 4e-7 m/s; rounding 1e-9 m / 1 s.
    np.testing.assert_allclose(v_eci, fd, rtol=0, atol=1e-6)
    assert abs(np.linalg.norm(v_eci) - OMEGA_EARTH_GMST_rad_s * np.hypot(*r_ecef[:2])) <= 1e-9


def test_rotation_broadcasts_over_epochs():
    rotation = frames.EarthRotation(2460754.5)
    t = np.array([0.0, 10.0, 1000.0, -5.0e4])
    r = np.arange(12.0).reshape(3, 4) * 1e6
    out = rotation.eci_to_ecef(r, t)
    assert out.shape == (3, 4)
    for k in range(4):
        np.testing.assert_array_equal(out[:, k], rotation.eci_to_ecef(r[:, k], t[k]))
    assert rotation.eci_to_ecef(r[:, 0], t).shape == (3, 4)  # one vector, many epochs
    assert rotation.eci_to_ecef(r, 5.0).shape == (3, 4)  # many vectors, one epoch
    assert rotation.R_ecef_from_eci(t).shape == (4, 3, 3)
    np.testing.assert_array_equal(rotation.R_ecef_from_eci(t)[2], rotation.R_ecef_from_eci(t[2]))
    r_st, v_st = rotation.station_state_eci(r, t)
    assert r_st.shape == v_st.shape == (3, 4)
    with pytest.raises(ValueError, match=r"\(3,\) or \(3, N\)"):
        rotation.eci_to_ecef(np.zeros(4), 0.0)


# --- geodetic coordinates ----------------------------------------------------------------------


@SETTINGS
@given(lat_st, lon_st, st.floats(-5e6, 1e8))
def test_geodetic_ecef_geodetic_round_trip_is_sub_millimetre(lat, lon, alt):
    r = frames.geodetic_to_ecef(lat, lon, alt)
    lat2, lon2, alt2 = frames.ecef_to_geodetic(r)
    assert abs(alt2 - alt) <= 1 * MM
    assert abs(lat2 - lat) * (R_EARTH_WGS84_m + abs(alt)) <= 1 * MM
    dlon = (lon2 - lon + math.pi) % (2 * math.pi) - math.pi
    assert abs(dlon) * np.hypot(r[0], r[1]) <= 1 * MM  # longitude is free on the axis
    assert np.linalg.norm(frames.geodetic_to_ecef(lat2, lon2, alt2) - r) <= 1 * MM


@SETTINGS
@given(
    st.one_of(
        vec_st,
        st.tuples(st.floats(-1e5, 1e5), st.floats(-1e5, 1e5), st.floats(-1e5, 1e5)).map(np.array),
        st.tuples(st.just(0.0), st.just(0.0), coord_st).map(np.array),
        st.tuples(coord_st, coord_st, st.just(0.0)).map(np.array),
    )
)
def test_ecef_geodetic_ecef_reproduces_any_point(r_ecef_m):
    # Including the poles, the equatorial plane and the centre, where the normal is not unique.
    lat, lon, alt = frames.ecef_to_geodetic(r_ecef_m)
    assert -math.pi / 2 <= lat <= math.pi / 2
    assert -math.pi <= lon <= math.pi
    back = frames.geodetic_to_ecef(lat, lon, alt)
    assert np.linalg.norm(back - r_ecef_m) <= 1 * MM + 1e-15 * np.linalg.norm(r_ecef_m)


def test_special_points():
    assert frames.ecef_to_geodetic(np.zeros(3)) == (0.0, 0.0, -R_EARTH_WGS84_m)
    lat, lon, alt = frames.ecef_to_geodetic(np.array([0.0, 0.0, -7.0e6]))
    assert (lat, lon) == (-math.pi / 2, 0.0)
    assert abs(alt - (7.0e6 - B_EARTH_WGS84_m)) <= 1e-6
    lat, lon, alt = frames.ecef_to_geodetic(np.array([0.0, -7.0e6, 0.0]))
    assert (lat, lon) == (0.0, -math.pi / 2)
    assert abs(alt - (7.0e6 - R_EARTH_WGS84_m)) <= 1e-6


def test_geodetic_broadcasting_shapes():
    lat = np.array([0.1, -0.5, 1.2])
    lon = np.array([3.0, -2.0, 0.0])
    alt = np.array([0.0, 400e3, -100.0])
    r = frames.geodetic_to_ecef(lat, lon, alt)
    assert r.shape == (3, 3)
    assert frames.geodetic_to_ecef(0.1, 3.0, 0.0).shape == (3,)
    assert frames.geodetic_to_ecef(lat, 0.0, 0.0).shape == (3, 3)
    lat2, lon2, alt2 = frames.ecef_to_geodetic(r)
    assert lat2.shape == lon2.shape == alt2.shape == (3,)
    for k in range(3):
        assert frames.ecef_to_geodetic(r[:, k]) == (lat2[k], lon2[k], alt2[k])
    assert isinstance(frames.ecef_to_geodetic(r[:, 0])[0], float)
    assert frames.up_ecef(lat, lon).shape == (3, 3)
    assert frames.R_enu_from_ecef(lat, lon).shape == (3, 3, 3)
    np.testing.assert_array_equal(
        frames.R_enu_from_ecef(lat, lon)[1], frames.R_enu_from_ecef(lat[1], lon[1])
    )


@SETTINGS
@given(lat_st, lon_st)
def test_up_is_the_ellipsoid_normal_and_enu_is_right_handed(lat, lon):
    up = frames.up_ecef(lat, lon)
    assert abs(np.linalg.norm(up) - 1.0) <= 1e-15
    # The outward normal of x^2/a^2 + y^2/a^2 + z^2/b^2 = 1 at the surface point.
    r = frames.geodetic_to_ecef(lat, lon, 0.0)
    grad = r / np.array([R_EARTH_WGS84_m, R_EARTH_WGS84_m, B_EARTH_WGS84_m]) ** 2
    np.testing.assert_allclose(up, grad / np.linalg.norm(grad), rtol=0, atol=1e-12)
    R = frames.R_enu_from_ecef(lat, lon)
    np.testing.assert_allclose(R @ R.T, np.eye(3), rtol=0, atol=1e-15)
    assert abs(np.linalg.det(R) - 1.0) <= 1e-15
    np.testing.assert_array_equal(R[2], up)
    assert R[0, 2] == 0.0  # east is horizontal
    assert R[1, 2] >= 0.0  # north climbs towards the north pole
    # North is the direction of increasing latitude.
    d_lat = 1e-7
    dr = frames.geodetic_to_ecef(lat + d_lat, lon, 0.0) - frames.geodetic_to_ecef(
        lat - d_lat, lon, 0.0
    )
    if abs(lat) < math.pi / 2 - 1e-6:
        np.testing.assert_allclose(R[1], dr / np.linalg.norm(dr), rtol=0, atol=1e-6)


def test_site_is_frozen_validated_and_caches_read_only_arrays():
    site = frames.Site.from_degrees(39.007, -104.883, 2187.0)
    assert site.lat_rad == math.radians(39.007)
    with pytest.raises(dataclasses.FrozenInstanceError):
        site.lat_rad = 0.0
    assert site.r_ecef_m is site.r_ecef_m
    with pytest.raises(ValueError):
        site.r_ecef_m[0] = 0.0
    np.testing.assert_array_equal(site.up_ecef, frames.up_ecef(site.lat_rad, site.lon_rad))
    np.testing.assert_array_equal(site.R_enu_from_ecef[2], site.up_ecef)
    with pytest.raises(ValueError, match="lat_rad"):
        frames.Site(2.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        frames.Site(0.0, float("inf"), 0.0)


# --- look angles -------------------------------------------------------------------------------


def _target_from_look(site, rotation, t_s, az, el, range_m):
    enu = range_m * np.array([math.cos(el) * math.sin(az), math.cos(el) * math.cos(az),
                              math.sin(el)])
    r_ecef = site.r_ecef_m + site.R_enu_from_ecef.T @ enu
    return rotation.ecef_to_eci(r_ecef, t_s)


@SETTINGS
@given(
    lat_st, lon_st, st.floats(-100.0, 5000.0), jd_st, t_st,
    st.floats(0.0, 2 * math.pi, exclude_max=True), st.floats(-1.55, 1.55), st.floats(1e3, 4e7),
)
def test_look_angles_recover_a_constructed_direction(lat, lon, alt, jd, t_s, az, el, range_m):
    site = frames.Site(lat, lon, alt)
    rotation = frames.EarthRotation(jd)
    r_eci = _target_from_look(site, rotation, t_s, az, el, range_m)
    look = frames.look_angles(r_eci, np.zeros(3), site, rotation, t_s)
    tol_m = 1 * MM + 1e-15 * range_m * 10
    assert abs(look.range_m - range_m) <= tol_m
    assert abs(look.elevation_rad - el) * range_m <= tol_m
    daz = (look.azimuth_rad - az + math.pi) % (2 * math.pi) - math.pi
    assert abs(daz) * range_m * math.cos(el) <= tol_m
    assert 0.0 <= look.azimuth_rad < 2 * math.pi
    r_site_eci, v_site_eci = rotation.station_state_eci(site.r_ecef_m, t_s)
    np.testing.assert_array_equal(look.los_eci_m, r_eci - r_site_eci)
    np.testing.assert_array_equal(look.v_rel_eci_m_s, -v_site_eci)


@SETTINGS
@given(
    lat_st, lon_st, st.floats(-100.0, 5000.0), jd_st, t_st,
    st.floats(0.0, 2 * math.pi, exclude_max=True), st.floats(-1.55, 1.55), st.floats(1e3, 4e7),
)
def test_elevation_from_a_line_of_sight_is_look_angles_elevation(lat, lon, alt, jd, t_s, az, el,
                                                                   range_m):
    """frames.los_elevation_rad (the pulsed laser's and the replay's) equals look_angles'.

    asin(u . k) against atan2(up, horizontal): one angle, rounding apart; asin's slope
    1 / cos(el) is at most 50 here (el <= 1.55 rad), so 1e-9 rad (1 mm at 1000 km) is far
    above the rounding and far below a wrong up vector (a degree, or the geocentric
    instead of the geodetic vertical: up to 0.19 deg)."""
    site = frames.Site(lat, lon, alt)
    rotation = frames.EarthRotation(jd)
    r_eci = _target_from_look(site, rotation, t_s, az, el, range_m)
    look = frames.look_angles(r_eci, np.zeros(3), site, rotation, t_s)
    got = frames.los_elevation_rad(rotation, site.up_ecef, t_s, look.los_eci_m)
    assert abs(got - look.elevation_rad) < 1e-9
    assert math.isnan(frames.los_elevation_rad(rotation, site.up_ecef, t_s, np.full(3, np.nan)))


def test_cardinal_directions():
    site = frames.Site.from_degrees(10.0, 20.0, 0.0)
    rotation = frames.EarthRotation(2460754.5)
    for az_deg, el_deg in [(0.0, 10.0), (90.0, 0.0), (180.0, 45.0), (270.0, -5.0), (0.0, 90.0)]:
        r = _target_from_look(site, rotation, 3.0, az_deg * DEG, el_deg * DEG, 1.0e6)
        look = frames.look_angles(r, np.zeros(3), site, rotation, 3.0)
        assert abs(look.elevation_rad - el_deg * DEG) <= 1e-9
        if el_deg < 90.0:
            daz = (look.azimuth_rad - az_deg * DEG + math.pi) % (2 * math.pi) - math.pi
            assert abs(daz) <= 1e-9


@SETTINGS
@given(
    st.floats(6.6e6, 4.2e7), st.floats(0.0, 0.5), st.floats(0.0, math.pi),
    st.floats(0.0, 2 * math.pi), st.floats(0.0, 2 * math.pi), st.floats(0.0, 2 * math.pi),
    lat_st, lon_st, st.floats(0.0, 1e4),
)
def test_range_rate_is_the_time_derivative_of_range(a, e, inc, raan, argp, nu, lat, lon, t_s):
    r0, v0 = orbits.elements_to_state(orbits.Elements(a, e, inc, raan, argp, nu))
    site = frames.Site(lat, lon, 100.0)
    rotation = frames.EarthRotation(2460754.5)
    look = frames.look_angles(r0, v0, site, rotation, t_s)
    h_s = 0.05
    ranges = []
    for sign in (-1.0, 1.0):
        r, v = orbits.kepler_propagate(r0, v0, sign * h_s)
        ranges.append(frames.look_angles(r, v, site, rotation, t_s + sign * h_s).range_m)
    fd = (ranges[1] - ranges[0]) / (2 * h_s)
    # Central difference: O(h^2 d3rho/dt3) < 1e-4 m/s; rounding 1e-8 m / 0.1 s.
    assert abs(look.range_rate_m_s - fd) <= 1e-3


def test_look_angles_broadcast_over_epochs():
    site = frames.Site.from_degrees(-30.0, 150.0, 500.0)
    rotation = frames.EarthRotation(2460754.5)
    t = np.linspace(0.0, 3000.0, 5)
    r0, v0 = orbits.elements_to_state(orbits.Elements(6.9e6, 0.01, 1.0, 0.5, 0.2, 0.0))
    r, v = orbits.kepler_propagate(r0, v0, t)
    look = frames.look_angles(r, v, site, rotation, t)
    assert look.azimuth_rad.shape == look.range_rate_m_s.shape == (5,)
    assert look.los_eci_m.shape == look.v_rel_eci_m_s.shape == (3, 5)
    for k in range(5):
        one = frames.look_angles(r[:, k], v[:, k], site, rotation, t[k])
        assert isinstance(one.range_m, float)
        np.testing.assert_allclose(
            [one.azimuth_rad, one.elevation_rad, one.range_m, one.range_rate_m_s],
            [look.azimuth_rad[k], look.elevation_rad[k], look.range_m[k],
             look.range_rate_m_s[k]],
            rtol=1e-14, atol=1e-12,
        )
