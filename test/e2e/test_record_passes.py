"""``run --record passes``: the bag keeps the steps of the time series' rule, and reads back.

A short run (a strong laser, one pass) with ``output.decimate_s`` 60 s: the recorded steps are
the series' rows, the series read from the bag equals ``simulate``'s, and the figures are the
propagator's. A long run interrupted (no summary in the bag): the replayed figures say what is
approximate, on stderr and in summary.json.
"""

import json
from pathlib import Path
import signal
import time

import numpy as np
import pytest

from laser_station.ros import bag, orchestrator
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import engine

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
# The fixed step policy: many steps outside the pass for the rule to leave out.
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200", "output.decimate_s=60",
         "integrator.policy=fixed"]
# A long run to interrupt: drag only, 1 s steps (minutes of wall time).
LONG = ["laser.coupling_N_per_W=0", "stop.max_duration_s=400000", "integrator.max_step_s=1"]


@pytest.fixture(scope="module")
def passes_run(tmp_path_factory):
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path_factory.mktemp("rec") / "passes",
                                   record_mode="passes"))
    assert res.exit_code == 0, res.error
    return s, res


def test_passes_bag_holds_the_series_steps_and_reads_to_simulates_series(passes_run):
    s, res = passes_run
    sim = engine.simulate(s)
    run = res.result
    assert run.sim_steps == sim.sim_steps and run.engagements == sim.engagements == 1
    data = bag.read_bag(res.bag_path)
    rows = len(sim.timeseries["t_s"])
    assert data["custom"][bag.RECORD_KEY] == "passes"
    assert int(data["custom"][bag.STEPS_KEY]) == sim.sim_steps + 1  # every step acked
    assert 20 < rows < sim.sim_steps / 2
    for topic in ("/clock", "debris/state", "tracker/track", "laser/force", "drag/force"):
        assert data["counts"][topic] == rows, topic
    assert data["counts"]["laser_station/summary"] == 1
    assert set(run.timeseries) == set(sim.timeseries)
    for col, values in sim.timeseries.items():
        if col in ("elevation_deg", "range_km"):  # from the recorded line of sight
            np.testing.assert_allclose(run.timeseries[col], values, rtol=1e-9, atol=0.0,
                                       equal_nan=True, err_msg=col)
        else:
            np.testing.assert_array_equal(run.timeseries[col], values, err_msg=col)
    summary = json.loads((res.out_dir / "summary.json").read_text())
    assert summary["record"] == "passes" and summary["series"]["rows"] == rows
    assert "figures_note" not in summary  # the propagator's own figures


def test_interrupted_passes_run_reads_back_and_says_what_is_approximate(tmp_path, cli):
    out = tmp_path / "int"
    # A pulsed laser too weak to ablate (it never fires): the target's cooling is approximate.
    sets = sum((["--set", x] for x in LONG + ["laser.model=pulsed", "laser.pulse_energy_J=1"]),
               [])
    proc = cli("run", str(DEFAULT), *sets, "--record", "passes", "--out", str(out), "--quiet")
    log = out / "logs" / "propagator.log"
    end = time.monotonic() + 90.0
    while not (log.exists() and "first step answered" in log.read_text(errors="replace")):
        assert time.monotonic() < end and proc.poll() is None, "the run never stepped"
        time.sleep(0.1)
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == orchestrator.EXIT_INTERRUPTED, err
    lines = [x for x in err.splitlines() if "warning" in x]
    assert len(lines) == 1 and "--record passes" in lines[0] and "approximate: " \
        "peak_temperature_K" in lines[0], err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["record"] == "passes"
    assert summary["approximate_figures"] == ["peak_temperature_K"]
    assert "cut short" in summary["figures_note"]
    data = bag.read_bag(out / "bag")
    assert data["summary"] is None
    # The step count is the recorder's (every step acknowledged), not the steps kept.
    assert summary["sim_steps"] == int(data["custom"][bag.STEPS_KEY]) - 1 > 100
    assert summary["series"]["rows"] == len(data["states"]) < summary["sim_steps"] / 5
