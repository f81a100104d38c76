"""A warm graph (``orchestrator.WarmGraph``): node processes kept from run to run, each node
built anew from each run's parameter file on the same rcl node and endpoints. Its runs must be
the runs of a graph started for them (the same figures and time series, bit for bit, whatever
ran before), and a run that fails, a node process that is lost, or a run of another shape must
start the processes again rather than run on a broken graph."""

import json
import os
from pathlib import Path
import signal
import time

import pytest

from laser_station.ros import bag as report
from laser_station.ros import orchestrator
from laser_station.scenario import load_scenario

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
SHORT = ["stop.max_duration_s=7200"]
#: Three scenarios of one graph shape that differ in what each node builds: the thesis
#: baseline, no J2 with a stronger coupling (the stepping changes), and a literature laser with
#: another station, target and epsilon.
CASES = [
    (DEFAULT, SHORT),
    (DEFAULT, SHORT + ["gravity.j2=false", "laser.coupling_N_per_W=5e-5"]),
    (ROOT / "config" / "literature" / "phipps2012_lodr.yaml", SHORT),
]
WALL = ("wall_time_s", "steps_per_s", "stepping_wall_s")


def outcome(rr) -> tuple[str, str]:
    """A run's summary without its wall-clock figures, and its time series."""
    assert rr.exit_code == 0, rr.error
    summary = json.loads((rr.out_dir / "summary.json").read_text())
    for k in WALL:
        summary.pop(k, None)
    return json.dumps(summary, sort_keys=True), (rr.out_dir / "timeseries.csv").read_text()


def pids(rr) -> dict:
    return json.loads((rr.out_dir / "pids.json").read_text())


@pytest.fixture(scope="module")
def cold(tmp_path_factory):
    """Each case through a graph of its own (the reference)."""
    root = tmp_path_factory.mktemp("cold")
    return [outcome(orchestrator.run(load_scenario(f, ov), root / f"c{i}"))
            for i, (f, ov) in enumerate(CASES)]


def test_warm_runs_equal_graphs_started_for_them(tmp_path, cold):
    order = [0, 1, 2, 0, 2]
    with orchestrator.WarmGraph() as g:
        runs = [orchestrator.run(load_scenario(*CASES[i]), tmp_path / f"w{j}", graph=g)
                for j, i in enumerate(order)]
        assert g.starts == 1  # every run on the processes of the first
        domain = g.domain_id
    for i, rr in zip(order, runs):
        assert outcome(rr) == cold[i]
        assert rr.domain_id == domain
        # Each run's bag reads back on its own, with the run's steps only.
        assert report.result_from_bag(rr.bag_path).sim_steps == rr.result.sim_steps
    assert all(pids(rr) == pids(runs[0]) for rr in runs)
    # The processes are gone with the graph.
    time.sleep(0.5)
    for pid in pids(runs[0]).values():
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_warm_graph_starts_again_after_a_lost_node_a_failed_run_or_another_shape(tmp_path):
    s = load_scenario(DEFAULT, SHORT)
    with orchestrator.WarmGraph() as g:
        first = orchestrator.run(s, tmp_path / "a", graph=g)
        ref = outcome(first)
        os.kill(pids(first)["tracker"], signal.SIGKILL)  # lost between two runs
        time.sleep(0.3)
        again = orchestrator.run(s, tmp_path / "b", graph=g)
        assert outcome(again) == ref and g.starts == 2
        assert pids(again)["tracker"] != pids(first)["tracker"]
        # A run that fails (the fixed policy refuses a held force that is out of bounds)
        # stops the processes; the next run starts them again and is right.
        bad = orchestrator.run(load_scenario(DEFAULT, SHORT + [
            "integrator.policy=fixed", "debris.mass_kg=1e-9"]), tmp_path / "c", graph=g)
        assert bad.exit_code == orchestrator.EXIT_FAILED and "force" in bad.error
        assert g.launcher is None
        after = orchestrator.run(s, tmp_path / "d", graph=g)
        assert outcome(after) == ref and g.starts == 3
        # Another shape (no recorder: a study's runs) starts processes of that shape.
        unrecorded = orchestrator.run(s, tmp_path / "e", record=False, graph=g)
        assert unrecorded.exit_code == 0 and g.starts == 4
        assert unrecorded.result.sim_steps == first.result.sim_steps
        assert "recorder" not in pids(unrecorded)
        with pytest.raises(ValueError, match="warm graph"):
            orchestrator.run(s, tmp_path / "f", graph=g, composed=True)
