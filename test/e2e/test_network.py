"""A three-station network in the node graph: namespaced nodes, per-station figures, the bag."""

from pathlib import Path
import sys

import numpy as np
import pytest

from laser_station.ros import bag, orchestrator, roles
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import ScenarioError, load_scenario
from laser_station.sim import engine

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
NETWORK = ROOT / "config" / "examples" / "network.yaml"
# Two hours: metsahovi and potsdam engage on the first orbit, mendeleevo sees no pass above its
# 20 deg; a short graph run (about 1,500 steps).
SHORT = ["stop.max_duration_s=7200"]


def same(a, b, rel=1e-9):
    return a == pytest.approx(b, rel=rel, abs=1e-12)


@pytest.fixture(scope="module")
def network_run(tmp_path_factory):
    s = load_scenario(NETWORK, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path_factory.mktemp("net") / "run"))
    return s, res


def test_network_run_equals_simulate_per_station(network_run):
    s, res = network_run
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s, record=False)
    run = res.result
    assert set(run.stations) == {"metsahovi", "potsdam", "mendeleevo"}
    assert run.stations["metsahovi"]["engagements"] >= 1
    assert run.stations["potsdam"]["engagements"] >= 1
    for name, fig in sim.stations.items():
        got = run.stations[name]
        assert (got["passes"], got["engagements"]) == (fig["passes"], fig["engagements"]), name
        assert same(got["laser_on_time_s"], fig["laser_on_time_s"]), name
        assert same(got["delta_v_laser_m_s"], fig["delta_v_laser_m_s"]), name
    assert run.engagements == sum(f["engagements"] for f in sim.stations.values())
    assert run.sim_steps == sim.sim_steps and run.deorbited == sim.deorbited
    for key in ("final_t_s", "final_perigee_altitude_km", "delta_v_laser_m_s",
                "laser_on_time_s"):
        assert same(getattr(run, key), getattr(sim, key)), key
    assert run.engagement_intervals_s == sim.engagement_intervals_s


def test_network_bag_holds_every_station_topic_every_step(network_run):
    s, res = network_run
    data = bag.read_bag(res.bag_path)
    n = res.result.sim_steps + 1
    for name in ("metsahovi", "potsdam", "mendeleevo"):
        assert data["counts"][f"{name}/tracker/track"] == n, name
        assert data["counts"][f"{name}/laser/force"] == n, name
    assert "tracker/track" not in data["counts"]  # no un-namespaced station topics
    assert data["counts"]["debris/state"] == n
    # Each station's track is its own line of sight: different stations, different vectors.
    met, pot = (data["tracks"][f"{n_}/tracker/track"] for n_ in ("metsahovi", "potsdam"))
    both = [t for t in met if np.all(np.isfinite(met[t][0])) and np.all(np.isfinite(pot[t][0]))]
    assert both  # the first pass is seen from both stations at once
    for t in both:
        assert np.linalg.norm(met[t][0] - pot[t][0]) > 5e5  # the stations are ~1,000 km apart
    ts = res.result.timeseries
    assert {"elevation_deg@potsdam", "firing@metsahovi", "geometric_elevation_deg@mendeleevo"
            } <= set(ts)
    assert (res.out_dir / "logs" / "potsdam.laser.log").is_file()


def test_replace_one_station_role_and_refuse_an_unknown_station(tmp_path):
    s = load_scenario(NETWORK, SHORT)
    node = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_force_node.py'} nan laser/force"
    res = orchestrator.run(RunPlan(s, tmp_path / "bad", replace={"potsdam/laser": node}))
    assert res.exit_code != 0
    assert "potsdam/laser/force" in res.error  # the refused topic names the station
    with pytest.raises(orchestrator.RunError, match="no such station role"):
        roles.expand_roles(s, ["graz/tracker"])
    assert roles.expand_roles(s, ["tracker"]) == [
        "metsahovi/tracker", "potsdam/tracker", "mendeleevo/tracker"]
    with pytest.raises(ScenarioError):
        load_scenario(NETWORK, ["station.latitude_deg=10"])


def test_tle_target_over_a_network_in_the_graph_equals_simulate(tmp_path):
    """A catalogued target (TLE) engaged by the three stations: the graph carries it as a ROS
    parameter (a string) and gives the in-process numbers, target info included."""
    tle = load_scenario(ROOT / "config" / "examples" / "tle_target.yaml")
    net = load_scenario(NETWORK).to_dict()
    net["orbit"] = {k: v for k, v in tle.to_dict()["orbit"].items() if v is not None}
    s = load_scenario(net, ["stop.max_duration_s=3600"])
    res = orchestrator.run(RunPlan(s, tmp_path / "tle"))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s, record=False)
    assert res.result.sim_steps == sim.sim_steps
    assert same(res.result.final_perigee_altitude_km, sim.final_perigee_altitude_km)
    assert res.result.target == sim.target and sim.target["norad_id"] == 6251
    assert res.result.stations == sim.stations
