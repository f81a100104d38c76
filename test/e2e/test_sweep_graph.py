"""``sweep --graph``: each run through the node graph (real node processes, a domain id of
its own per run) gives the in-process engine's figures."""

import csv
from pathlib import Path
import signal
import time

import procs  # test/procs.py
import pytest

from laser_station import studies as sweep

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


def test_graph_sweep_equals_the_engine(tmp_path, cli):
    out = tmp_path / "g"
    proc = cli("sweep", str(DEFAULT), "--set", "stop.max_duration_s=7200", "--grid",
               "laser.coupling_N_per_W=1e-4,6e-5", "--graph", "--workers", "2", "--out",
               str(out), "--quiet")
    _, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    base = sweep.base_of(DEFAULT, ["stop.max_duration_s=7200"])
    runs = [{"laser.coupling_N_per_W": r["laser.coupling_N_per_W"]} for r in rows]
    local = sweep.run_study(sweep.jobs_of(base, runs))
    for row, o in zip(rows, local):
        assert row["mode"] == "run" and row["error"] == ""
        assert int(row["sim_steps"]) == o["summary"]["sim_steps"]
        assert float(row["deorbit_time_s"]) == pytest.approx(o["summary"]["deorbit_time_s"],
                                                             rel=1e-9)
        assert int(row["engagements"]) == o["summary"]["engagements"]
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["0000", "0001"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_a_stop_signal_stops_a_graph_study(tmp_path, cli, sig):
    """A stop signal (and a second one 0.3 s later) during run 1 of a ``--graph`` study
    stops the study, not only its run (issue 19: the study ran the rest and exited 1):
    exit 130, run 0's row in results.csv, the others 'interrupted', the warm graph's
    launcher and nodes gone."""
    out = tmp_path / "g"
    # Run 0: 600 steps of 1 s (seconds); runs 1 and 2: 200,000 (many minutes).
    proc = cli("sweep", str(DEFAULT), "--grid", "stop.max_duration_s=600,200000,200000",
               "--set", "atmosphere.model=none", "--set", "laser.coupling_N_per_W=2e-6",
               "--set", "integrator.max_step_s=1", "--graph", "--out", str(out), "--quiet")
    end = time.monotonic() + 180.0
    while not (out / "runs" / "0001" / "pids.json").exists() and time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()[1]
        time.sleep(0.2)
    assert (out / "runs" / "0000" / "summary.json").exists()
    time.sleep(1.0)  # run 1 steps
    graph = procs.descendants(proc.pid)
    assert graph, "no launcher or node of the warm graph"
    proc.send_signal(sig)
    t0 = time.monotonic()
    time.sleep(0.3)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    stop_s = time.monotonic() - t0
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted: 1 of 3 runs done" in err, err
    assert stop_s < 60.0, stop_s
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["error"] for r in rows] == ["", "interrupted", "interrupted"]
    assert not (out / "runs" / "0002").exists()  # never started
    end = time.monotonic() + 10.0
    while any(procs.running(p) for p in graph) and time.monotonic() < end:
        time.sleep(0.1)
    assert not [p for p in graph if procs.running(p)]
