"""The compiled steps of the events policy (``physics.fast.stepping``, every laser off) give
the same numbers as the Python they stand for: two methods, one answer, bit for bit.

The cases cover what the arithmetic depends on: J2 on and off, a strong laser (steps cut at
events, holds re-started), a network of stations, NRLMSIS drag (a drag ratio that varies
along the step), and a run past 2^53 ns (104 days), where the step's end time is an exact
integer division that a compiled float division would not always reproduce.
"""

import importlib
from pathlib import Path

import numpy as np
import pytest

from laser_station.physics.fast import twins
from laser_station.scenario import load_scenario
from laser_station.sim import engine, stepping

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
NETWORK = ROOT / "config" / "examples" / "network.yaml"

CASES = {
    "thesis baseline": (DEFAULT, []),
    "no J2, 5 dyne/W": (DEFAULT, ["gravity.j2=false", "laser.coupling_N_per_W=5e-5"]),
    "network": (NETWORK, []),
    # issue 19: the pulsed limits are events; steps with the pulsed laser in view are Python's
    "pulsed, 5 deg": (DEFAULT, ["laser.model=pulsed", "laser.min_elevation_deg=5",
                                "stop.max_duration_s=3000"]),
    "nrlmsis, 2 days at 400 km": (DEFAULT, [
        "atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=150",
        "atmosphere.ap=15", "orbit.altitude_km=400", "stop.max_duration_s=172800"]),
    "130 days at 600 km": (DEFAULT, ["orbit.altitude_km=600", "laser.intensity_W_m2=500",
                                     "stop.max_duration_s=11232000",
                                     "output.decimate_s=86400"]),
}


def _run(path, sets, compiled, monkeypatch):
    monkeypatch.setattr(stepping, "COMPILED_COAST", compiled)
    return engine.simulate(load_scenario(path, sets), record=True)


@pytest.mark.parametrize("case", [  # the 130-day campaign: about 8 s
    pytest.param(c, marks=pytest.mark.slow) if c.startswith("130 days") else c for c in CASES])
def test_compiled_coast_steps_equal_the_python_ones(case, monkeypatch):
    path, sets = CASES[case]
    fast = _run(path, sets, True, monkeypatch)
    slow = _run(path, sets, False, monkeypatch)
    assert fast.sim_steps == slow.sim_steps > 10
    for key in ("deorbited", "deorbit_time_s", "final_t_s", "final_perigee_altitude_km",
                "engagements", "passes", "laser_on_time_s", "delta_v_laser_m_s",
                "engagement_intervals_s", "stations"):
        a, b = getattr(fast, key), getattr(slow, key)
        assert a == b or (a != a and b != b), (key, a, b)
    assert fast.timeseries.keys() == slow.timeseries.keys()
    for key, col in fast.timeseries.items():
        assert np.array_equal(col, slow.timeseries[key], equal_nan=True), key
    if case.startswith("130 days"):
        assert fast.final_t_s * 1e9 > 2 ** 53


# The register's twins of these runs (fast/twins.py): each compiled function, bit for bit.
COAST = [t for t in twins.TWINS if t.case == "coast runs"]


@pytest.mark.parametrize("twin", COAST, ids=[t.name for t in COAST])
def test_the_compiled_path_is_the_one_taken(twin, monkeypatch):
    """A test of two paths that are the same path cannot fail: each coast kernel runs."""
    assert twin.tolerance == 0.0  # the runs above compare bits
    calls = []
    module, name = twin.kernel.split(".")
    mod = importlib.import_module(f"laser_station.physics.fast.{module}")
    real = getattr(mod, name)
    monkeypatch.setattr(mod, name, lambda *a: calls.append(1) or real(*a))
    r = engine.simulate(load_scenario(DEFAULT), record=False)
    assert 0 < len(calls) < r.sim_steps  # the firing steps stay in Python
