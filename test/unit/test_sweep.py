"""Sweeps and Monte Carlo (``laser_station.studies``, ``laser-station sweep``, ``montecarlo``).

The sampled and gridded values must reach the runs (a known failure of other tools:
dispersions silently not applied): each run's own scenario holds its value, and a figure that
is proportional to the varied key follows it. The same seed gives the same table, whatever
the number of workers; a Dask cluster of two workers gives the local table.
"""

import csv
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import procs  # test/procs.py
import pytest

from laser_station import studies as sweep
from laser_station.scenario import load_scenario
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "laser_station.cli", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def read_csv(path):
    with Path(path).open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_grid_forms_and_their_combinations():
    a = sweep.parse_grid("laser.coupling_N_per_W=1e-5, 2e-5,5e-5")
    assert a == sweep.Axis("laser.coupling_N_per_W", ("1e-5", "2e-5", "5e-5"))
    b = sweep.parse_grid("laser.min_elevation_deg=20:60:5")
    assert [float(v) for v in b.values] == [20.0, 30.0, 40.0, 50.0, 60.0]
    runs = sweep.grid_runs([a, b])
    assert len(runs) == 15 and runs[1] == {"laser.coupling_N_per_W": "1e-5",
                                          "laser.min_elevation_deg": "30.0"}


@pytest.mark.parametrize("spec, fragment", [
    ("laser.coupling_N_per_W=", "no values"),
    ("laser.coupling_N_per_W= , ,", "no values"),
    ("noequals", "expected KEY=V1,V2"),
    ("k=1:x:3", "two numbers and a whole number"),
    ("k=1:2:0", "1 <= N <= 10000"),
])
def test_bad_grid_is_one_line(spec, fragment):
    with pytest.raises(sweep.StudyError, match=fragment):
        sweep.parse_grid(spec)


@pytest.mark.parametrize("spec, fragment", [
    ("k=gamma:1:2", "unknown distribution 'gamma'; expected one of normal, uniform, lognormal"),
    ("k=normal:1", "normal needs two numbers"),
    ("k=normal:1:-2", "deviation must be >= 0"),
    ("k=uniform:3:2", "LO < HI"),
    ("k=normal:nan:1", "finite"),
])
def test_bad_vary_is_one_line(spec, fragment):
    with pytest.raises(sweep.StudyError, match=fragment):
        sweep.parse_vary(spec)


def test_samples_follow_their_distributions_and_the_seed():
    dists = [sweep.parse_vary("a=normal:10:2"), sweep.parse_vary("b=uniform:-1:3"),
             sweep.parse_vary("c=lognormal:0.5:0.25")]
    runs = sweep.sample_runs(dists, 4000, seed=7)
    a, b, c = (np.array([r[k] for r in runs]) for k in "abc")
    # 4000 draws: the sample moments within ~4 standard errors of the distributions'.
    assert abs(a.mean() - 10.0) < 4 * 2 / math.sqrt(4000) and abs(a.std() - 2.0) < 0.1
    assert b.min() >= -1.0 and b.max() < 3.0 and abs(b.mean() - 1.0) < 4 * 1.155 / 63
    assert abs(np.log(c).mean() - 0.5) < 4 * 0.25 / 63 and abs(np.log(c).std() - 0.25) < 0.02
    assert sweep.sample_runs(dists, 4000, seed=7) == runs
    assert sweep.sample_runs(dists, 4000, seed=8) != runs
    # A key's values do not depend on N: the first 10 of 4000 are the 10 of a 10-run study.
    assert sweep.sample_runs(dists, 10, seed=7) == runs[:10]


def test_sampled_values_reach_the_runs():
    """Each run's own scenario holds its sampled Cm, and its laser delta-v follows it: one
    30 s engagement each, delta-v = Cm I A t / m, so delta-v / Cm is the same for all."""
    dists = [sweep.parse_vary("laser.coupling_N_per_W=normal:2e-5:4e-6")]
    runs = sweep.sample_runs(dists, 12, seed=3)
    base = sweep.base_of(DEFAULT)
    out = sweep.run_study(sweep.jobs_of(base, runs), workers=2)
    ratios = []
    for run, o in zip(runs, out):
        cm = run["laser.coupling_N_per_W"]
        assert o["error"] is None
        assert o["summary"]["scenario"]["laser"]["coupling_N_per_W"] == cm
        if o["summary"]["laser_on_time_s"] == 30.0:
            ratios.append(o["summary"]["delta_v_laser_m_s"] / cm)
    assert len(ratios) >= 8
    assert np.ptp(ratios) <= 1e-9 * np.mean(ratios)
    # I G t / m of the default: 5e5 W/m^2, a sphere's G = (2/3) pi R^2 (R 0.05 m), 30 s, 0.1 kg.
    assert np.mean(ratios) == pytest.approx(5e5 * (2 / 3) * math.pi * 0.05**2 * 30.0 / 0.1,
                                            rel=1e-12)
    values = {o["summary"]["scenario"]["laser"]["coupling_N_per_W"] for o in out}
    assert len(values) == 12  # no run fell back to the file's value


def test_sweep_table_equals_direct_runs_and_pins_its_columns(tmp_path):
    res = cli("sweep", str(DEFAULT), "--grid", "laser.coupling_N_per_W=1e-5,5e-5",
              "--grid", "laser.min_elevation_deg=20,50", "--out", str(tmp_path / "s"),
              "--quiet")
    assert res.returncode == 0, res.stderr
    rows = read_csv(tmp_path / "s" / "results.csv")
    head = list(rows[0])
    assert head[:2] == ["laser.coupling_N_per_W", "laser.min_elevation_deg"]
    assert head[-1] == "error" and "deorbit_time_s" in head and "wall_time_s" not in head
    assert [(r["laser.coupling_N_per_W"], r["laser.min_elevation_deg"]) for r in rows] == [
        ("1e-5", "20"), ("1e-5", "50"), ("5e-5", "20"), ("5e-5", "50")]
    for r in rows:
        direct = engine.simulate(load_scenario(DEFAULT, [
            f"laser.coupling_N_per_W={r['laser.coupling_N_per_W']}",
            f"laser.min_elevation_deg={r['laser.min_elevation_deg']}"]), record=False)
        assert float(r["deorbit_time_s"]) == direct.deorbit_time_s
        assert int(r["engagements"]) == direct.engagements and r["error"] == ""
    assert (tmp_path / "s" / "sweep.png").stat().st_size > 20_000


@pytest.mark.slow  # worker processes or a Dask cluster: 3-11 s
def test_same_seed_same_table_on_one_or_two_workers(tmp_path):
    args = [str(DEFAULT), "--vary", "laser.coupling_N_per_W=uniform:1e-5:4e-5", "--vary",
            "laser.min_elevation_deg=normal:35:5", "--samples", "16", "--seed", "11",
            "--quiet"]
    one = cli("montecarlo", *args, "--workers", "1", "--out", str(tmp_path / "one"))
    two = cli("montecarlo", *args, "--workers", "2", "--out", str(tmp_path / "two"))
    assert one.returncode == 0 and two.returncode == 0, one.stderr + two.stderr
    text = (tmp_path / "one" / "results.csv").read_bytes()
    assert text == (tmp_path / "two" / "results.csv").read_bytes()
    rows = read_csv(tmp_path / "one" / "results.csv")
    assert len(rows) == 16 and len({r["laser.coupling_N_per_W"] for r in rows}) == 16
    pct = read_csv(tmp_path / "one" / "percentiles.csv")
    assert [p["figure"] for p in pct][0] == "deorbit_time_h"
    assert (tmp_path / "one" / "montecarlo.png").exists()


@pytest.mark.parametrize("args, fragment", [
    (["sweep", "--grid", "laser.no_such_key=1,2"], "laser.no_such_key"),
    (["sweep", "--grid", "laser.min_elevation_deg="], "no values"),
    (["sweep", "--grid", "laser.min_elevation_deg=10,95"], "laser.min_elevation_deg"),
    (["montecarlo", "--vary", "laser.coupling_N_per_W=weibull:1:2", "--samples", "3"],
     "unknown distribution 'weibull'"),
    (["montecarlo", "--vary", "laser.coupling_N_per_W=normal:1:1", "--samples", "0"],
     "--samples 0"),
])
def test_bad_study_input_is_one_line_exit_2(args, fragment, tmp_path):
    res = cli(args[0], str(DEFAULT), *args[1:], "--out", str(tmp_path / "x"), "--quiet")
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], res.stderr
    assert not (tmp_path / "x" / "results.csv").exists()


@pytest.mark.slow  # worker processes or a Dask cluster: 3-11 s
def test_unreachable_dask_scheduler_is_one_line_exit_1(tmp_path):
    res = cli("sweep", str(DEFAULT), "--grid", "laser.min_elevation_deg=20,30", "--engine",
              "dask", "--address", "tcp://127.0.0.1:9", "--out", str(tmp_path / "d"),
              "--quiet")
    assert res.returncode == 1, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "no Dask scheduler answered" in lines[0], res.stderr
    assert not (tmp_path / "d").exists()  # a refused study leaves no empty --out folder


def test_bad_study_arguments_leave_no_folder(tmp_path):
    out = tmp_path / "new" / "study"
    res = cli("montecarlo", str(DEFAULT), "--vary", "laser.coupling_N_per_W=normal:1e-5:1e-6",
              "--samples", "2", "--replace", "tracker=python x.py", "--out", str(out),
              "--quiet")
    assert res.returncode == 2 and "--replace needs --graph" in res.stderr, res.stderr
    assert not (tmp_path / "new").exists()


@pytest.mark.slow  # worker processes or a Dask cluster: 3-11 s
def test_dask_without_an_address_starts_a_local_cluster(tmp_path):
    """``--engine dask`` alone: a LocalCluster of --workers processes for the study (what
    ``distributed.Client()`` does), the same table as the local engine's."""
    grid = ["--grid", "laser.coupling_N_per_W=1e-5,3e-5", "--set", "stop.max_duration_s=20000"]
    local = cli("sweep", str(DEFAULT), *grid, "--workers", "1", "--out", str(tmp_path / "l"),
                "--quiet")
    dask = cli("sweep", str(DEFAULT), *grid, "--engine", "dask", "--workers", "2", "--out",
               str(tmp_path / "d"))
    assert local.returncode == 0 and dask.returncode == 0, dask.stderr
    assert "(dask)" in dask.stdout
    assert read_csv(tmp_path / "l" / "results.csv") == read_csv(tmp_path / "d" / "results.csv")


def test_failed_runs_are_rows_with_their_error_and_exit_1(tmp_path, monkeypatch):
    """A run the engine stops (StepError: it cannot be stepped accurately) keeps its row with
    the message and no figures; the others are written; the study exits 1."""
    from laser_station import cli as cli_module
    real = engine.simulate

    def simulate(s, **kw):
        if s.laser.min_elevation_deg == 50.0:
            raise engine.StepError(12.5, "the held drag changes too fast")
        return real(s, **kw)

    monkeypatch.setattr(engine, "simulate", simulate)
    code = cli_module.main(["sweep", str(DEFAULT), "--grid", "laser.min_elevation_deg=20,50,60",
                            "--workers", "1", "--out", str(tmp_path / "f"), "--quiet"])
    assert code == 1
    rows = read_csv(tmp_path / "f" / "results.csv")
    assert [r["error"] == "" for r in rows] == [True, False, True]
    assert "the held drag changes too fast" in rows[1]["error"]
    assert rows[1]["deorbit_time_s"] == "" and float(rows[2]["deorbit_time_s"]) > 0


@pytest.mark.slow  # worker processes or a Dask cluster: 3-11 s
def test_dask_cluster_of_two_workers_equals_the_local_run():
    from distributed import LocalCluster
    dists = [sweep.parse_vary("laser.coupling_N_per_W=normal:2e-5:4e-6")]
    runs = sweep.sample_runs(dists, 6, seed=5)
    jobs = sweep.jobs_of(sweep.base_of(DEFAULT), runs)
    local = sweep.run_study(jobs, workers=1)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        remote = sweep.run_study(jobs, engine="dask", address=cluster.scheduler_address)
    for a, b in zip(local, remote):
        assert sweep.figures_of(a["summary"]) == sweep.figures_of(b["summary"])


@pytest.mark.slow  # a study of slow runs stopped: 10-30 s
@pytest.mark.parametrize("sig, group", [(signal.SIGINT, True), (signal.SIGTERM, False)],
                         ids=["ctrl-c", "sigterm"])
def test_a_stop_signal_stops_the_whole_study(tmp_path, sig, group):
    """Ctrl-C (to the terminal's process group: the study and its workers) or SIGTERM (to
    the study alone), and a second one 0.3 s later, after the first row: exit 130, the row
    done in results.csv, the others 'interrupted', no worker left (issue 19: SIGTERM killed
    the study and its two workers computed on for over 120 s; Ctrl-C took 18-30 s)."""
    out = tmp_path / "s"
    # Run 0 is short (an hour of 1 s steps: 0.1-0.4 s); the others step 4.6 days: about a
    # minute each.
    proc = subprocess.Popen(
        [sys.executable, "-m", "laser_station.cli", "sweep", str(DEFAULT), "--grid",
         "stop.max_duration_s=3600,400000,400000,400000", "--set", "atmosphere.model=none",
         "--set", "laser.coupling_N_per_W=2e-6", "--set", "integrator.max_step_s=1",
         "--workers", "2", "--out", str(out), "--quiet"], cwd=ROOT, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        end = time.monotonic() + 60.0
        while len(workers := procs.children(proc.pid)) < 2 and time.monotonic() < end:
            time.sleep(0.1)
        assert len(workers) == 2, proc.stderr.read() if proc.poll() is not None else ""
        time.sleep(8.0)  # run 0: well under a second of stepping, on a loaded machine too
        kill = (lambda s: os.killpg(proc.pid, s)) if group else proc.send_signal
        kill(sig)
        t0 = time.monotonic()
        time.sleep(0.3)
        kill(sig)
        _, err = proc.communicate(timeout=90)
        stop_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted: 1 of 4 runs done" in err, err
    assert stop_s < 45.0, stop_s
    rows = read_csv(out / "results.csv")
    assert [r["error"] for r in rows] == ["", "interrupted", "interrupted", "interrupted"]
    assert float(rows[0]["final_t_s"]) == pytest.approx(3600.0, abs=1.0)
    assert rows[1]["final_t_s"] == ""
    end = time.monotonic() + 5.0
    while any(procs.running(w) for w in workers) and time.monotonic() < end:
        time.sleep(0.1)
    assert not [w for w in workers if procs.running(w)]
