"""The time series' memory bound (issue 13: ``integrator.step_s=0.001`` kept every step in
memory until MemoryError): ``output.max_rows`` caps the rows kept, the figures stay the run's."""

import json
from pathlib import Path
import subprocess
import sys

import numpy as np

from laser_station.scenario import load_scenario
from laser_station.sim import engine
from laser_station.sim.result import StepRecorder

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


def _offer(rec, n):
    for k in range(n):
        y = np.array([7.0e6 + k, 0.0, 0.0, 0.0, 7.5e3, 0.0])
        rec.add(k * 1_000_000_000, y, [(0.0, 0.0, 0.0, False, np.zeros(3))], np.zeros(3),
                None, active=True)


def test_rows_never_exceed_the_bound_and_keep_the_ends():
    for n in (999, 1000, 1001, 5000, 12345):
        rec = StepRecorder(decimate_s=0.0, max_rows=1000)
        _offer(rec, n)
        cols = rec.columns()
        t = cols["t_s"]
        assert len(t) <= 1000
        assert t[0] == 0.0 and t[-1] == n - 1  # first and last step kept
        assert np.all(np.diff(t) > 0)  # in time order, no step twice
        # What is kept is evenly thinned: the spacing is the stride (a power of two), bar
        # the last step.
        gaps = set(np.diff(t[:-1]).tolist())
        assert gaps <= {float(rec.stride)}, (n, rec.stride, sorted(gaps)[:5])
        assert (rec.stride == 1) == (n <= 1000)


def test_a_bounded_series_leaves_the_figures_alone():
    sets = ["integrator.policy=fixed", "integrator.step_s=5", "integrator.fine_step_s=0.5",
            "output.decimate_s=0"]
    whole = engine.simulate(load_scenario(DEFAULT, sets))
    thin = engine.simulate(load_scenario(DEFAULT, sets + ["output.max_rows=1000"]))
    assert len(whole.timeseries["t_s"]) > 2500  # the bound really bites
    assert len(thin.timeseries["t_s"]) <= 1000 and thin.series_stride >= 4
    for key in ("deorbit_time_s", "engagements", "delta_v_laser_m_s", "sim_steps",
                "final_perigee_altitude_km"):
        assert getattr(thin, key) == getattr(whole, key), key
    # The rows kept are rows of the whole series.
    idx = np.searchsorted(whole.timeseries["t_s"], thin.timeseries["t_s"])
    assert np.array_equal(whole.timeseries["x_m"][idx], thin.timeseries["x_m"])
    assert "thinned" in thin.summary()["series"] and "thinned" not in whole.summary()["series"]


def test_the_cli_says_the_series_was_thinned(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "laser_station.cli", "simulate", str(DEFAULT),
                           "--set", "output.max_rows=1000", "--set", "output.decimate_s=0",
                           "--set", "integrator.policy=fixed", "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "keeps one row in" in proc.stderr and "output.max_rows = 1000" in proc.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert "thinned" in summary["series"]
    rows = (tmp_path / "timeseries.csv").read_text().count("\n") - 1
    assert rows == summary["series"]["rows"] <= 1000
