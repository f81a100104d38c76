"""``laser-station passes`` with our numerical propagator, and the command's input and output.

The numerical mode on ``config/examples/network.yaml`` is checked against a brute-force scan:
the same laser-off model stepped by ``fast.integrate_segment`` in 1 s segments (not through
the 10 s nodes and their interpolation) and ``fast.look`` of every station's model at each
second. Each pass must agree with the scan to within the scan's resolution. (The network's
debris reaches the 120 km perigee stop after 7.46 h with the laser off: both end there.)
"""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from laser_station.app import passes
from laser_station.cli import main
from laser_station.physics import fast
from laser_station.physics import passes as pass_physics
from laser_station.physics.frames import EarthRotation, Site
from laser_station.scenario import load_scenario
from laser_station.sim import assembly

ROOT = Path(__file__).resolve().parents[2]
NETWORK = ROOT / "config" / "examples" / "network.yaml"
TLE_TARGET = ROOT / "config" / "examples" / "tle_target.yaml"
SLACK_s = 1e-5  # our times are exact to 1e-6 s; the scan's states differ by round-off


@pytest.fixture(scope="module")
def network():
    return load_scenario(NETWORK)


@pytest.fixture(scope="module")
def scan(network):
    """(t (N,), {station: (elevation_rad (N,), range_rate_m_s (N,), epsilon_rad)}) every 1 s."""
    models = assembly.station_models(network)
    y = np.zeros(7)
    y[:6] = assembly.initial_state(network)
    t, h = 0.0, math.nan
    ts, ys = [t], [y[:6].copy()]
    while t < 86400.0:
        seg = fast.integrate_segment(t, y, t + 1.0, models[0], events=fast.event_bit(
            fast.Event.PERIGEE), h0_s=h)
        t, y, h = seg.t_s, seg.y, seg.h_next_s
        if seg.event == fast.Event.PERIGEE:
            break
        ts.append(t)
        ys.append(y[:6].copy())
    out = {}
    for name, model in zip(network.station_names(), models):
        look = np.array([fast.look(tk, yk, model) for tk, yk in zip(ts, ys)])
        out[name] = (look[:, 0], look[:, 2], model.min_elevation_rad)
    return np.array(ts), out


@pytest.fixture(scope="module")
def prediction(network):
    return passes.predict(network, days=1.0)


def test_numerical_passes_match_a_1_s_scan(network, scan, prediction):
    t, looks = scan
    # Both stop at the perigee target, where the scan's last whole second is.
    assert prediction.t_end_s == pytest.approx(26851.52, abs=0.01)
    assert t[-1] <= prediction.t_end_s < t[-1] + 1.0
    assert len(prediction.rows) >= 6
    for name, (el, _, eps) in looks.items():
        rows = [r for r in prediction.rows if r["station"] == name]
        vis = (el >= eps).astype(int)
        starts = np.flatnonzero(np.diff(vis) == 1) + 1
        ends = np.flatnonzero(np.diff(vis) == -1)
        assert not vis[0] and not vis[-1]
        assert len(rows) == len(starts) == len(ends), (name, len(rows), len(starts))
        for r, a, b in zip(rows, starts, ends):
            where = f"{name} pass at {r['aos_s']:.1f} s"
            assert not r["cut"]
            # Rise between the last second below and the first above; set likewise.
            assert t[a] - 1.0 - SLACK_s < r["aos_s"] <= t[a] + SLACK_s, where
            assert t[b] - SLACK_s <= r["los_s"] < t[b] + 1.0 + SLACK_s, where
            # The highest second is at most 0.5 s from the maximum, so it lies below it by at
            # most el'' (0.5 s)^2 / 2 (el'' from the scan's second difference, 1.5x margin).
            k = a + int(np.argmax(el[a:b + 1]))
            el_pp = abs(el[k + 1] - 2.0 * el[k] + el[k - 1])
            gap = math.radians(r["max_elevation_deg"]) - el[k]
            assert -1e-9 <= gap <= 1.5 * 0.5 * el_pp * 0.25 + 1e-9, (where, gap, el_pp)
            assert abs(r["culmination_s"] - t[k]) <= 1.0, where


def test_approaching_interval_is_aos_to_the_culmination(scan, prediction):
    t, looks = scan
    for name, (el, rr, eps) in looks.items():
        rows = [r for r in prediction.rows if r["station"] == name]
        starts = np.flatnonzero(np.diff((el >= eps).astype(int)) == 1) + 1
        for r, a in zip(rows, starts):
            where = f"{name} pass at {r['aos_s']:.1f} s"
            assert r["approach_start_s"] == r["aos_s"] and rr[a] < 0.0, where
            # It ends where the range rate turns positive (the scan's first such second) ...
            k = a + int(np.argmax(rr[a:] >= 0.0))
            assert t[k] - 1.0 - SLACK_s < r["approach_end_s"] <= t[k] + SLACK_s, where
            # ... the closest approach, which is the culmination: for a circular orbit over a
            # sphere the elevation is a function of the range alone; the geodetic up and the
            # radial velocity (J2, drag) move the two apart by 0.6 s at most here.
            assert abs(r["approach_end_s"] - r["culmination_s"]) < 1.0, where


def test_interpolated_trajectory_follows_the_integrator(network):
    model = assembly.station_models(network)[0]
    y0 = assembly.initial_state(network)
    traj = pass_physics.numerical_trajectory(model, y0, 3600.0)
    for t_mid in (5.0, 1234.5, 3595.0):
        seg = fast.integrate_segment(0.0, y0, t_mid, model, events=0)
        r, v = traj(np.array([t_mid]))
        assert np.linalg.norm(r[:, 0] - seg.y[:3]) < 0.01  # m
        assert np.linalg.norm(v[:, 0] - seg.y[3:6]) < 1e-4  # m/s


def test_a_coarse_grid_finds_the_same_passes():
    """Passes come from located extrema, so a grid coarser than a pass still finds it."""
    from sgp4.api import Satrec
    sat = Satrec.twoline2rv(
        "1 25544U 98067A   18184.80969102  .00001614  00000-0  31745-4 0  9993",
        "2 25544  51.6414 295.8524 0003435 262.6267 204.2868 15.54005638121106")
    jd = 2458303.5  # 2018-07-04T00:00:00Z
    state_at = pass_physics.sgp4_trajectory(sat, jd)
    site, rot = Site.from_degrees(52.38, 13.07, 148.0), EarthRotation(jd)
    fine = pass_physics.find_passes(state_at, site, rot, math.radians(10.0), 0.0, 86400.0)
    coarse = pass_physics.find_passes(state_at, site, rot, math.radians(10.0), 0.0, 86400.0,
                                      step_s=240.0)
    assert len(fine) == len(coarse) >= 4
    for p, q in zip(fine, coarse):
        for a, b in zip(p, q):
            assert a == pytest.approx(b, abs=1e-5)


def test_window_cuts_a_pass_in_progress():
    from sgp4.api import Satrec
    sat = Satrec.twoline2rv(
        "1 25544U 98067A   18184.80969102  .00001614  00000-0  31745-4 0  9993",
        "2 25544  51.6414 295.8524 0003435 262.6267 204.2868 15.54005638121106")
    jd = 2458303.5
    state_at = pass_physics.sgp4_trajectory(sat, jd)
    site, rot = Site.from_degrees(52.38, 13.07, 148.0), EarthRotation(jd)
    first = pass_physics.find_passes(state_at, site, rot, 0.1, 0.0, 86400.0)[0]
    mid = 0.5 * (first.culmination_s + first.los_s)
    cut = pass_physics.find_passes(state_at, site, rot, 0.1, mid, 86400.0)[0]
    assert not cut.rise_found and cut.set_found and cut.aos_s == mid
    assert cut.los_s == pytest.approx(first.los_s, abs=1e-5)
    assert math.isnan(cut.approach_start_s)  # receding all along


def test_visibility_circle_is_where_elevation_is_epsilon():
    # A target straight above a point of the circle is seen from its centre at epsilon.
    r_e, h, eps = 6378137.0, 400e3, math.radians(10.0)
    lam = float(pass_physics.visibility_half_angle_rad(h, eps, r_e))
    site = np.array([r_e, 0.0, 0.0])
    target = (r_e + h) * np.array([math.cos(lam), math.sin(lam), 0.0])
    los = target - site
    assert math.asin(los[0] / np.linalg.norm(los)) == pytest.approx(eps, abs=1e-12)
    lat, lon = pass_physics.ground_circle(math.radians(52.0), math.radians(13.0), lam)
    cos_d = (math.sin(math.radians(52.0)) * np.sin(lat) + math.cos(math.radians(52.0))
             * np.cos(lat) * np.cos(lon - math.radians(13.0)))
    assert np.allclose(np.arccos(np.clip(cos_d, -1, 1)), lam, atol=1e-12)


# --- the command ---------------------------------------------------------------------------------

def test_cli_table_and_csv(tmp_path, capsys):
    out = tmp_path / "passes.csv"
    assert main(["passes", str(NETWORK), "--station", "metsahovi", "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "metsahovi" in text and "potsdam" not in text.split("\n", 1)[1]
    assert "perigee reaches the stop altitude" in text
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    for col in ("station", "aos_s", "los_s", "culmination_s", "max_elevation_deg", "aos_utc",
                "los_utc", "approach_start_s", "approach_end_s"):
        assert col in rows[0], col
    assert len(rows) == 5 and {r["station"] for r in rows} == {"metsahovi"}
    assert rows[0]["aos_utc"].startswith("2025-01-01T00:07:2") and rows[0]["aos_utc"][-1] == "Z"
    assert float(rows[0]["aos_s"]) < float(rows[0]["culmination_s"]) < float(rows[0]["los_s"])


def test_cli_sgp4_on_a_tle_target(tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["passes", str(TLE_TARGET), "--propagator", "sgp4", "--csv", str(out)]) == 0
    assert "propagator sgp4" in capsys.readouterr().out
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 and all(float(r["max_elevation_deg"]) >= float(r["min_elevation_deg"])
                        for r in rows)


@pytest.mark.parametrize("args, needle", [
    (["--station", "nowhere"], "expected one of: metsahovi, potsdam, mendeleevo"),
    (["--propagator", "sgp4"], "needs a catalogued target"),
    (["--days", "0"], "--days 0.0; expected 0 < value"),
])
def test_cli_bad_input_is_one_line_and_exit_2(args, needle, capsys):
    assert main(["passes", str(NETWORK), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1, err
