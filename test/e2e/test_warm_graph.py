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

from laser_station.ros import bag, orchestrator
from laser_station.ros.orchestrator import RunPlan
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
#: What differs from run to run of the same scenario: wall clock, the domain id claimed.
WALL = ("wall_time_s", "steps_per_s", "stepping_wall_s", "ros_domain_id")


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
    return [outcome(orchestrator.run(RunPlan(load_scenario(f, ov), root / f"c{i}")))
            for i, (f, ov) in enumerate(CASES)]


def test_warm_runs_equal_graphs_started_for_them(tmp_path, cold):
    order = [0, 1, 2, 0, 2]
    with orchestrator.WarmGraph() as g:
        runs = [orchestrator.run(RunPlan(load_scenario(*CASES[i]), tmp_path / f"w{j}", graph=g))
                for j, i in enumerate(order)]
        assert g.starts == 1  # every run on the processes of the first
        domain = g.domain_id
    for i, rr in zip(order, runs):
        assert outcome(rr) == cold[i]
        assert rr.domain_id == domain
        # Each run's bag reads back on its own, with the run's steps only.
        assert bag.result_from_bag(rr.bag_path).sim_steps == rr.result.sim_steps
    assert all(pids(rr) == pids(runs[0]) for rr in runs)
    # The processes are gone with the graph.
    time.sleep(0.5)
    for pid in pids(runs[0]).values():
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_warm_graph_starts_again_after_a_lost_node_a_failed_run_or_another_shape(tmp_path):
    s = load_scenario(DEFAULT, SHORT)
    with orchestrator.WarmGraph() as g:
        first = orchestrator.run(RunPlan(s, tmp_path / "a", graph=g))
        ref = outcome(first)
        os.kill(pids(first)["tracker"], signal.SIGKILL)  # lost between two runs
        time.sleep(0.3)
        again = orchestrator.run(RunPlan(s, tmp_path / "b", graph=g))
        assert outcome(again) == ref and g.starts == 2
        assert pids(again)["tracker"] != pids(first)["tracker"]
        # A run that fails (the fixed policy refuses a held force that is out of bounds)
        # stops the processes; the next run starts them again and is right.
        bad = orchestrator.run(RunPlan(load_scenario(DEFAULT, SHORT + [
                    "integrator.policy=fixed", "debris.mass_kg=1e-9"]), tmp_path / "c", graph=g))
        assert bad.exit_code == orchestrator.EXIT_FAILED and "force" in bad.error
        assert g.launcher is None
        after = orchestrator.run(RunPlan(s, tmp_path / "d", graph=g))
        assert outcome(after) == ref and g.starts == 3
        # Another shape (no recorder: a study's runs) starts processes of that shape.
        unrecorded = orchestrator.run(RunPlan(s, tmp_path / "e", record=False, graph=g))
        assert unrecorded.exit_code == 0 and g.starts == 4
        assert unrecorded.result.sim_steps == first.result.sim_steps
        assert "recorder" not in pids(unrecorded)
        with pytest.raises(ValueError, match="warm graph"):
            orchestrator.run(RunPlan(s, tmp_path / "f", graph=g, composed=True))


def test_each_study_thread_runs_on_a_warm_graph_of_its_own(tmp_path):
    """A Dask worker runs a study's tasks on several threads: each thread's graph runs are
    on a warm graph of its own (one run at a time each), and give the engine's figures."""
    import threading

    from laser_station import studies as sweep

    base = sweep.base_of(DEFAULT, SHORT)
    values = [1e-4, 6e-5, 8e-5, 5e-5]
    jobs = sweep.jobs_of(base, [{"laser.coupling_N_per_W": v} for v in values], graph=True,
                         out_dir=tmp_path)
    outs, graphs = [None] * len(jobs), {}

    def worker(indices):
        for i in indices:
            outs[i] = sweep.run_one(jobs[i])
        graphs[threading.get_ident()] = sweep.warm_graph()

    threads = [threading.Thread(target=worker, args=(ix,)) for ix in ([0, 1], [2, 3])]
    try:
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        assert len(graphs) == 2
        assert len({g.domain_id for g in graphs.values()}) == 2
        assert all(g.starts == 1 for g in graphs.values())
    finally:
        sweep._close_all_warm_graphs()
    local = sweep.run_study(sweep.jobs_of(base, [{"laser.coupling_N_per_W": v}
                                                 for v in values]))
    for o, ref in zip(outs, local):
        assert o["error"] is None
        for k in ("sim_steps", "engagements", "deorbit_time_s", "final_perigee_altitude_km"):
            assert o["summary"][k] == ref["summary"][k], k
