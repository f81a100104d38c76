"""``run --composed``: every built-in node in one process; the same figures, bag and failures
as the separate processes (test_graph.py), a ``--replace`` node beside it, a station network.

Each run claims a free ROS_DOMAIN_ID of its own (test_graph's SHORT scenario, about 150 steps).
"""

import json
from pathlib import Path
import sys

import numpy as np
import pytest
from test_graph import DEFAULT, SHORT, assert_same_figures, same

from laser_station.ros import bag, orchestrator, roles
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import engine
from laser_station.sim.result import BEAM_COLUMNS

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def composed_run(tmp_path_factory):
    s = load_scenario(DEFAULT, SHORT)
    out = tmp_path_factory.mktemp("composed") / "short"
    res = orchestrator.run(RunPlan(s, out, composed=True))
    assert res.exit_code == 0, res.error
    return s, res


def test_composed_run_equals_simulate(composed_run):
    s, res = composed_run
    assert_same_figures(res.result, engine.simulate(s, record=False))
    assert res.result.deorbited and res.result.engagements == 1
    assert res.exit_codes == {r: 0 for r in roles.graph_roles(s, record=True)}
    # One process for every node, with the nodes' own names in its log.
    assert not (res.out_dir / "logs" / "tracker.log").exists()
    log = (res.out_dir / "logs" / "composed.log").read_text()
    assert "[propagator]: finished" in log and "[recorder]: closed" in log
    pids = json.loads((res.out_dir / "pids.json").read_text())
    assert len(set(pids.values())) == 1 and set(pids) == set(res.exit_codes)


def test_composed_bag_holds_every_step_of_every_topic_once(composed_run):
    """As test_graph's bag test: each lockstep topic once per step, published on DDS too (the
    recorder gets the bytes that were published)."""
    _, res = composed_run
    data = bag.read_bag(res.bag_path)
    steps = res.result.sim_steps + 1
    counts = data["counts"]
    for topic in ("/clock", "debris/state", "tracker/track", "laser/force", "drag/force"):
        assert counts[topic] == steps, (topic, counts)
    assert sorted(data["states"]) == sorted(data["forces"]["laser/force"])
    assert data["clock"] == sorted(data["states"])
    assert counts["laser_station/scenario"] == 1 and data["summary"] is not None
    # /diagnostics come over DDS (any node may publish them), with the nodes' names.
    assert {"propagator", "tracker", "laser", "drag"} <= set(data["diagnostics"])


def test_node_failing_in_the_composed_process_is_named_and_the_run_fails(tmp_path):
    raising = f"{ROOT / 'test' / 'e2e' / 'raising_node.py'}:RaisingTracker"
    # The fixed step policy: the tracker raises at step 19, which the events policy's few
    # steps of this short run would not reach.
    s = load_scenario(DEFAULT, SHORT + ["integrator.policy=fixed"])
    res = orchestrator.run(RunPlan(s, tmp_path / "raise", composed=True,
                                   node_classes={"tracker": raising}))
    assert res.exit_code == orchestrator.EXIT_FAILED
    assert "node tracker failed in the composed process" in res.error, res.error
    assert "RuntimeError: the tracker's mount froze" in res.error, res.error
    assert res.exit_codes["tracker"] != 0
    assert all(res.exit_codes[r] == 0 for r in ("propagator", "laser", "drag", "recorder"))
    # The others stopped cleanly: the bag closed and reads back, cut short at step 19.
    partial = bag.result_from_bag(res.bag_path)
    assert partial.interrupted and partial.sim_steps == 18, partial.sim_steps
    assert not res.result.interrupted and res.result.error == res.error  # failed, not stopped


def test_replaced_node_runs_as_its_own_process_beside_the_composed_one(tmp_path):
    """An extra force node (--replace srp=...) is subscribed over DDS by the composed
    propagator and recorded; a zero force leaves the figures as simulate's."""
    node = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_force_node.py'} zero srp/force"
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "extra", composed=True,
                                   replace={"srp": node}, extra_force_topics=["srp/force"]))
    assert res.exit_code == 0, res.error
    assert (res.out_dir / "logs" / "srp.log").is_file()
    data = bag.read_bag(res.bag_path)
    assert data["counts"]["srp/force"] == res.result.sim_steps + 1
    assert_same_figures(res.result, engine.simulate(s, record=False))


def test_composed_pulsed_laser_records_its_beam_and_equals_simulate(tmp_path):
    """laser/beam (JointState) in the composed process: the propagator waits for it, the bag
    holds it once per step and reads back into the engine's beam series."""
    s = load_scenario(DEFAULT, ["laser.model=pulsed", "stop.max_duration_s=2400"])
    res = orchestrator.run(RunPlan(s, tmp_path / "pulsed", composed=True))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s)
    assert_same_figures(res.result, sim)
    assert sim.engagements >= 1 and same(res.result.peak_temperature_K, sim.peak_temperature_K)
    assert bag.read_bag(res.bag_path)["counts"]["laser/beam"] == sim.sim_steps + 1
    for col in BEAM_COLUMNS:
        np.testing.assert_allclose(res.result.timeseries[col], sim.timeseries[col], rtol=1e-9,
                                   atol=0.0, equal_nan=True, err_msg=col)


def test_composed_network_keeps_the_station_namespaces(tmp_path):
    s = load_scenario(ROOT / "config" / "examples" / "network.yaml", ["stop.max_duration_s=7200"])
    res = orchestrator.run(RunPlan(s, tmp_path / "net", composed=True))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s, record=False)
    assert res.result.stations == sim.stations
    assert res.result.sim_steps == sim.sim_steps
    assert same(res.result.final_perigee_altitude_km, sim.final_perigee_altitude_km)
    data = bag.read_bag(res.bag_path)
    for name in ("metsahovi", "potsdam", "mendeleevo"):
        assert data["counts"][f"{name}/tracker/track"] == sim.sim_steps + 1, name
        assert f"{name}/laser" in data["diagnostics"], name
