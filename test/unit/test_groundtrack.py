"""The ground-track map and the per-station chart of every run (``app/output.py``).

A short run of ``config/examples/network.yaml`` (its first 20 minutes: a Potsdam and a Metsahovi
engagement). The map's geometry is checked against the run's own elevations: a step seen above
epsilon from a station has its sub-satellite point inside that station's visibility circle,
one seen below it outside, to the circle model's accuracy (sphere, geodetic latitudes).
"""

import math
from pathlib import Path

import numpy as np
import pytest

from laser_station.app import output
from laser_station.physics import passes as pass_physics
from laser_station.physics.frames import EarthRotation, Site
from laser_station.scenario import load_scenario
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def short_network_run(tmp_path_factory):
    # Short steps (max_step_s) for many samples of the geometry inside the passes.
    s = load_scenario(ROOT / "config" / "examples" / "network.yaml", ["stop.max_duration_s=1200",
                                                                     "integrator.max_step_s=2"])
    result = engine.simulate(s)
    out = tmp_path_factory.mktemp("plots")
    return s, result, out, output.write_plots(result, out)


def test_groundtrack_and_stations_png_are_written(short_network_run):
    _, result, out, paths = short_network_run
    assert result.engagements == 2
    names = [p.name for p in paths]
    for name in ("groundtrack.png", "stations.png"):
        assert name in names
        assert (out / name).stat().st_size > 30_000, name  # a drawn figure, not an empty one


def test_visibility_circle_agrees_with_the_elevation(short_network_run):
    s, result, _, _ = short_network_run
    cols = result.timeseries
    t = np.asarray(cols["t_s"])
    r = np.stack([np.asarray(cols[k]) for k in ("x_m", "y_m", "z_m")])
    lat, lon = pass_physics.subsatellite_point(r, EarthRotation.from_iso(s.orbit.epoch_utc), t)
    checked = 0
    for view in s.station_views():
        st, eps_deg = view.station, view.laser.min_elevation_deg
        site = Site.from_degrees(st.latitude_deg, st.longitude_deg, st.altitude_m)
        r_site = float(np.linalg.norm(site.r_ecef_m))
        lam = pass_physics.visibility_half_angle_rad(np.linalg.norm(r, axis=0) - r_site,
                                                     math.radians(eps_deg), r_site)
        central = np.arccos(np.clip(
            np.sin(site.lat_rad) * np.sin(lat)
            + np.cos(site.lat_rad) * np.cos(lat) * np.cos(lon - site.lon_rad), -1.0, 1.0))
        el = np.asarray(cols[f"geometric_elevation_deg@{st.name}"])
        # 1 deg of elevation moves the contour by >= 0.4 deg of central angle here, more than
        # the sphere's and the geodetic latitudes' error (<= 0.2 deg).
        above, below = el >= eps_deg + 1.0, el <= eps_deg - 1.0
        assert np.all(central[above] < lam[above]), st.name
        assert np.all(central[below] > lam[below]), st.name
        firing = np.asarray(cols[f"firing@{st.name}"]).astype(bool)
        assert np.all(central[firing] < lam[firing] + math.radians(0.2)), st.name
        checked += int(above.sum())
    assert checked > 100
