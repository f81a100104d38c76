"""`run --no-record`: no recorder, no bag, yet the same time series and plots as a recorded run.

The orchestrator's monitor follows the lockstep topics and builds the series with the bag
reader's own functions (``bag.steps_of``, ``bag.series_of``: StepRecorder and SeriesRule). The
short scenario of test_graph.py: a strong laser (10 dyne/W) de-orbits in the first pass.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from laser_station.ros import orchestrator
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
NETWORK = ROOT / "config" / "examples" / "network.yaml"
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200"]


def _series(path: Path) -> dict:
    with path.open() as fh:
        rows = list(csv.reader(fh))
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


@pytest.mark.parametrize(("scenario", "sets", "record_mode"), [
    (DEFAULT, SHORT, "passes"), (DEFAULT, SHORT, "all"),
    # Three stations: per-station tracks and forces in their namespaces (test_network.py).
    (NETWORK, ["stop.max_duration_s=7200"], "all")], ids=["passes", "all", "network"])
def test_no_record_run_writes_the_series_and_plots_of_the_recorded_run(
        tmp_path, scenario, sets, record_mode):
    s = load_scenario(scenario, sets)
    recorded = orchestrator.run(RunPlan(s, tmp_path / "bag", record_mode=record_mode))
    assert recorded.exit_code == 0, recorded.error
    unrecorded = orchestrator.run(RunPlan(s, tmp_path / "none", record=False))
    assert unrecorded.exit_code == 0, unrecorded.error
    assert unrecorded.bag_path is None and not (tmp_path / "none" / "bag").exists()
    res = unrecorded.result
    assert res.figures_note is None  # no step missed by the monitor
    assert res.sim_steps == recorded.result.sim_steps
    a = _series(tmp_path / "bag" / "timeseries.csv")
    b = _series(tmp_path / "none" / "timeseries.csv")
    assert list(a) == list(b)
    # Both series are the same code (bag.series_of) over the same doubles: the lockstep is
    # deterministic (its steps do not depend on wall time) and DDS carries the IEEE values
    # unchanged, and the CSV's shortest repr reads back exactly. So no tolerance is needed;
    # a passes bag gives the same rows as every step because SeriesRule keeps all it kept.
    assert len(a["t_s"]) == len(b["t_s"]) == res.summary()["series"]["rows"]
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    # The dense output: the bag's samples (the recorder's) and the monitor's, the same rows.
    ta = _series(tmp_path / "bag" / "trajectory.csv")
    tb = _series(tmp_path / "none" / "trajectory.csv")
    assert list(ta) == list(tb) and len(ta["t_s"]) > 20  # 556 s: 30 s apart, 1 s in the pass
    for name in ta:
        np.testing.assert_array_equal(ta[name], tb[name], err_msg=name)
    pngs = sorted(p.name for p in (tmp_path / "bag").glob("*.png"))
    assert pngs and pngs == sorted(p.name for p in (tmp_path / "none").glob("*.png"))
    assert all((tmp_path / "none" / n).stat().st_size > 10_000 for n in pngs)
