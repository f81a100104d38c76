"""The viewer's scene (``app.scene``): the cone is the visibility cone, the map point the
geodetic sub-satellite point of ``physics.passes``, and the stations turn with the Earth."""

import math
from pathlib import Path

import numpy as np
import pytest

from laser_station.app.scene import CONE_LINES, Scene
from laser_station.physics import passes
from laser_station.scenario import load_scenario
from laser_station.sim.assembly import initial_state

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def scene():
    s = load_scenario(ROOT / "config" / "examples" / "network.yaml")
    return s, Scene.of(s)


def test_cone_rays_leave_each_station_at_its_epsilon_and_end_on_the_debris_sphere(scene):
    s, sc = scene
    t_s, radius = 1234.5, 6.9e6
    for name, site, eps in sc.sites:
        pts = sc.cone(site, eps, t_s, radius)
        assert pts.shape == (4 * CONE_LINES, 3)
        station = sc.station_eci(site, t_s)
        up = np.asarray(sc.rotation.ecef_to_eci(site.up_ecef, t_s), float)
        for j in range(CONE_LINES):
            a, b = pts[4 * j], pts[4 * j + 1]
            np.testing.assert_allclose(a, station, atol=1e-6)
            assert np.linalg.norm(b) == pytest.approx(radius, rel=1e-12)
            ray = (b - a) / np.linalg.norm(b - a)
            assert math.asin(ray @ up) == pytest.approx(eps, abs=1e-12), name


def test_subsatellite_point_is_passes_and_the_stations_turn_with_the_earth(scene):
    s, sc = scene
    y = initial_state(s)
    for t_s in (0.0, 600.0, 5000.0):
        lat, lon, h = sc.subsatellite(t_s, y)
        lat_r, lon_r = passes.subsatellite_point(np.asarray(y[:3]), sc.rotation, t_s)
        assert (lat, lon) == pytest.approx((math.degrees(lat_r), math.degrees(lon_r)),
                                           abs=1e-12)
    _, site, _ = sc.sites[0]
    p0, p1 = sc.station_eci(site, 0.0), sc.station_eci(site, 3600.0)
    cross_z = p0[0] * p1[1] - p0[1] * p1[0]
    turned = math.degrees(math.atan2(cross_z, p0[:2] @ p1[:2]))
    assert turned == pytest.approx(15.041, abs=0.01)  # one sidereal hour: 15.041 deg
    assert p0[2] == pytest.approx(p1[2], abs=1e-6)


def test_trail_is_bounded_and_the_beam_only_while_firing(scene):
    s, sc = scene
    y = np.asarray(initial_state(s), float)
    for k in range(300):
        shapes = sc.shapes(float(k), y, [k % 2 == 0, False, False])
    trail = next(x for x in shapes if x.ns == "trail")
    assert len(trail.points) == sc.trail_points
    assert [x.id for x in shapes if x.ns == "beam"] == []  # k = 299: nobody fires
    shapes = sc.shapes(300.0, y, [False, True, False])
    beam = [x for x in shapes if x.ns == "beam"]
    assert [b.id for b in beam] == [1]
    np.testing.assert_allclose(beam[0].points[1], y[:3])
