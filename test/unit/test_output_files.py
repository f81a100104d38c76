"""Writing a run's files (``app.output``): the time series' text, and plots drawn by a forked
worker that are the same files, byte for byte, as those drawn in one process."""

import csv
from pathlib import Path

import numpy as np
import pytest

from laser_station.app import output
from laser_station.scenario import load_scenario
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
# Over a day (the campaign plot too) with engagements: every plot but the beam's.
LONG = ["orbit.altitude_km=600", "laser.intensity_W_m2=500", "stop.max_duration_s=104000"]


@pytest.fixture(scope="module")
def long_run():
    return engine.simulate(load_scenario(DEFAULT, LONG))


@pytest.mark.slow  # a long run's plots: about 6 s
def test_parallel_plots_are_the_same_files(long_run, tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1790000000")  # ephemeris.oem's CREATION_DATE
    one = output.write_all(long_run, tmp_path / "one", parallel=False)
    two = output.write_all(long_run, tmp_path / "two", parallel=True)
    assert list(one) == list(two)
    assert {"altitude", "elevation", "engagements", "groundtrack", "campaign"} <= set(one)
    for name in one:
        assert one[name].read_bytes() == two[name].read_bytes(), name


def test_a_failing_plot_worker_is_reported(long_run, tmp_path, monkeypatch):
    def broken(plt, result, out_dir):
        raise ValueError("no ink")
    monkeypatch.setitem(output.PLOTTERS, "groundtrack", broken)  # the dearest: the worker's
    with pytest.raises(RuntimeError, match=r"plot worker .*groundtrack.*ValueError: no ink"):
        output.write_all(long_run, tmp_path / "broken", parallel=True)
    # The files this process wrote are there.
    assert (tmp_path / "broken" / "timeseries.csv").exists()


def test_timeseries_csv_round_trips_every_value(long_run, tmp_path):
    path = output.write_timeseries(long_run, tmp_path)
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    names, body = rows[0], rows[1:]
    assert names == list(long_run.timeseries)
    assert len(body) == len(long_run.timeseries["t_s"])
    for j, name in enumerate(names):
        want = np.asarray(long_run.timeseries[name])
        got = np.array([float(r[j]) for r in body])
        assert np.array_equal(got, want.astype(float), equal_nan=True), name  # repr: exact
        if want.dtype.kind in "iu":
            assert all("." not in r[j] and "e" not in r[j] for r in body), name
