"""Never a non-physical answer with exit 0 (issue 13, docs/reliability.md): inputs the
schema can read but the model cannot honour are refused, and a run whose located de-orbit
step ends far past the target stops with a StepError."""

from pathlib import Path

import pytest

from laser_station import cli
from laser_station.scenario import ScenarioError, load_scenario
from laser_station.sim import engine
from laser_station.sim.lockstep import PERIGEE_OVERSHOOT_m, StepError

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


@pytest.mark.parametrize("overrides, fragment", [
    (["stop.perigee_altitude_km=221.863"], "at least 1 m below the initial perigee"),
    (["stop.perigee_altitude_km=10"], "80 <= value"),
    (["laser.pulse_duration_ns=1e9"], "duty cycle tau f <= 1 (here 10)"),
    (["laser.model=pulsed", "laser.pulse_duration_s=1e-3", "laser.repetition_rate_Hz=2000"],
     "duty cycle"),
    (["integrator.policy=fixed", "integrator.step_s=600", "integrator.fine_step_s=600"],
     "at most laser.max_engagement_s / 10 = 3 s"),
    (["orbit.epoch_utc=2025-01-01T12:34:60Z"], "second 60 exists only at 23:59:60 UTC"),
    (["orbit.epoch_utc=2025-12-31T23:59:60Z"], "a day that had a leap second"),
    (["orbit.epoch_utc=2016-12-31T23:59:60+01:00"], "23:59:60 UTC"),
])
def test_inputs_the_model_cannot_honour_are_refused(overrides, fragment):
    with pytest.raises(ScenarioError, match=None) as info:
        load_scenario(DEFAULT, overrides)
    assert fragment in str(info.value), str(info.value)


def test_a_real_leap_second_is_accepted():
    s = load_scenario(DEFAULT, ["orbit.epoch_utc=2016-12-31T23:59:60Z"])
    assert s.orbit.epoch_utc == "2016-12-31T23:59:60Z"


def test_a_solid_atmosphere_stops_the_run():
    """10 kg/m^3 at 222 km: the held drag drops the perigee 43 km past the target within the
    located step; it was a de-orbit at a 77 km perigee, exit 0."""
    s = load_scenario(DEFAULT, ["atmosphere.anchor_density_kg_m3=10"])
    with pytest.raises(StepError, match="not a physical run"):
        engine.simulate(s, record=False)


def test_forces_no_step_can_hold_stop_the_run(tmp_path, capsys):
    """Cm 0.01 N/W at 1e12 W/m^2 (a 5e8 m/s^2 push): the perigee falls hundreds of km within
    the located microsecond; before, this was a de-orbit with a perigee of -504 km, exit 0."""
    s = load_scenario(DEFAULT, ["laser.coupling_N_per_W=0.01", "laser.intensity_W_m2=1e12"])
    with pytest.raises(StepError, match="faster than any step can resolve"):
        engine.simulate(s, record=False)
    code = cli.main(["simulate", str(DEFAULT), "--set", "laser.coupling_N_per_W=0.01",
                     "--set", "laser.intensity_W_m2=1e12", "--quiet", "--out",
                     str(tmp_path / "x")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "not a physical run" in err[0]


@pytest.mark.parametrize("overrides", [[], ["laser.coupling_N_per_W=1e-3"],
                                       ["debris.mass_kg=1e-9"], ["debris.radius_m=100"]])
def test_extreme_but_honourable_runs_end_at_the_target(overrides):
    """Extreme drag or a strong laser: the located de-orbit ends within the overshoot bound,
    with a finite state; the reference mode de-orbits too (under 0.05 s for the fast ones)."""
    s = load_scenario(DEFAULT, overrides)
    r = engine.simulate(s, record=False)
    assert r.deorbited
    assert 0.0 <= s.stop.perigee_altitude_km - r.final_perigee_altitude_km <= \
        PERIGEE_OVERSHOOT_m / 1e3
    ref = engine.simulate_reference(s)
    assert ref.deorbited
    if r.deorbit_time_s < 1.0:
        assert ref.deorbit_time_s < 0.05


@pytest.mark.parametrize("overrides, culprit", [
    (["debris.mass_kg=1e-9"], "drag"), (["debris.radius_m=100"], "drag"),
    (["atmosphere.anchor_density_kg_m3=10"], "drag"),
    (["laser.coupling_N_per_W=0.01", "laser.intensity_W_m2=1e12"], "laser"),
])
def test_the_fixed_policy_refuses_forces_its_steps_cannot_hold(overrides, culprit):
    """The fixed policy holds each force constant over 10 s (0.5 s near a pass): these went
    on for 12 h to a 221 km perigee with the state's eccentricity NaN, "not de-orbited",
    exit 0. Now the step whose held forces change the velocity by more than
    HELD_DV_FRACTION of the speed stops the run and names the force."""
    s = load_scenario(DEFAULT, ["integrator.policy=fixed", *overrides])
    with pytest.raises(StepError, match="no constant-force step this long holds them") as info:
        engine.simulate(s, record=False)
    assert info.value.culprit == culprit


def test_the_held_force_bound_is_far_from_operating_forces():
    """The bound stays out of the way of honourable runs: the thesis baseline with the fixed
    policy, and the same with a 10x stronger laser, de-orbit as before; the largest velocity
    change of a step there is at least ten times below the bound."""
    from laser_station.sim import lockstep
    worst = []
    check = lockstep.TimeMaster._check_held

    def spy(self, forces_N, total, dt_ns):
        import numpy as np
        worst.append(float(np.linalg.norm(total)) / self.stepper.mass_kg * dt_ns * 1e-9
                     / float(np.linalg.norm(self.y[3:])))
        check(self, forces_N, total, dt_ns)

    lockstep.TimeMaster._check_held = spy
    try:
        for extra in ([], ["laser.intensity_W_m2=5e6"]):
            r = engine.simulate(load_scenario(DEFAULT, ["integrator.policy=fixed", *extra]),
                                record=False)
            assert r.deorbited
    finally:
        lockstep.TimeMaster._check_held = check
    assert max(worst) < lockstep.HELD_DV_FRACTION / 10.0, max(worst)
