"""End to end: the drag node reads atmosphere.space_weather_file day by day, as simulate does."""

from pathlib import Path

import pytest

from laser_station.physics.frames import julian_date_from_iso
from laser_station.physics.nrlmsis import read_space_weather_csv
from laser_station.ros import orchestrator
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import engine

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
FIXTURE = ROOT / "test" / "data" / "sw_format_fixture.csv"
RUN = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200",
       "orbit.epoch_utc=2025-01-01T23:55:00Z", "atmosphere.model=nrlmsis"]


def test_space_weather_file_run_equals_simulate_across_midnight(tmp_path):
    """Start 5 min before 00:00 UTC, so the run's activity switches from the 2025-01-01 row
    (Ap 47) to the 2025-01-02 row; the node graph and the engine agree to 1e-9."""
    s = load_scenario(DEFAULT, RUN + [f"atmosphere.space_weather_file={FIXTURE}"])
    res = orchestrator.run(RunPlan(s, tmp_path / "sw", record=False))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s, record=False)
    assert sim.final_t_s > 300.0  # the run does cross midnight
    run = res.result
    assert run.sim_steps == sim.sim_steps and run.engagements == sim.engagements
    assert run.final_perigee_altitude_km == pytest.approx(sim.final_perigee_altitude_km,
                                                          rel=1e-9)
    assert run.final_t_s == pytest.approx(sim.final_t_s, rel=1e-9)
    # Holding the first day's values gives another run: the switch at midnight mattered.
    f107, f107a, ap = read_space_weather_csv(FIXTURE).at_time(
        julian_date_from_iso(s.orbit.epoch_utc))
    held = engine.simulate(load_scenario(DEFAULT, RUN + [
        f"atmosphere.f107_sfu={f107}", f"atmosphere.f107a_sfu={f107a}", f"atmosphere.ap={ap}"]),
        record=False)
    # (the de-orbit time: the final perigee is the stop rule's 120 km in both)
    assert held.deorbit_time_s != pytest.approx(sim.deorbit_time_s, rel=1e-7)
