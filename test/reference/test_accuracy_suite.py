"""The events step policy against the reference mode (issue 11).

The verification cases are the data file test/data/engine_cases.yaml (its header has the
fields, the rule and the source of the references), which bench/bench_accuracy.py reads too;
this suite runs the cases marked ``suite``. Beside them: the located events, the holds, and the
growth of the step far from every station."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from laser_station.physics import fast
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
CASES_FILE = ROOT / "test" / "data" / "engine_cases.yaml"
_FILE = yaml.safe_load(CASES_FILE.read_text())
SUITE = [c for c in _FILE["cases"] if c["suite"]]


def test_the_data_file_holds_the_suite_and_bench_cases():
    """Every case has its fields (the bench runs them all); the ill-conditioned one is in the
    suite."""
    cases = _FILE["cases"]
    assert len(cases) >= 20 and cases[0]["name"].startswith("ill-conditioned") and SUITE
    for c in cases:
        assert set(c) == {"name", "overrides", "suite", "reference", "tolerance", "source"}, c
        ref = c["reference"]
        assert (ref["deorbit_time_s"] is not None) == ref["deorbited"], c["name"]
        assert c["tolerance"]["deorbit_rtol"] > 0.0 and c["tolerance"]["perigee_atol_m"] > 0.0


@pytest.mark.parametrize("case", SUITE, ids=[c["name"] for c in SUITE])
def test_stepping_agrees_with_the_reference(case):
    """By the data file's rule and tolerances: de-orbit time within 0.1 % (final perigee within
    100 m without a de-orbit) and equal engagement counts, against the reference mode run
    afresh; case 0 is the ill-conditioned one (20 % off with fixed steps). The fresh reference
    gives the file's figures (to its ``reproduce`` bounds)."""
    sets, tol = case["overrides"], case["tolerance"]
    step = engine.simulate(load_scenario(DEFAULT, sets + ["integrator.policy=events"]),
                           record=False)
    ref = engine.simulate_reference(load_scenario(DEFAULT, sets))
    assert step.deorbited == ref.deorbited and step.engagements == ref.engagements, case["name"]
    if step.deorbited:
        assert abs(step.deorbit_time_s / ref.deorbit_time_s - 1.0) <= tol["deorbit_rtol"]
    else:
        perigee_m = (step.final_perigee_altitude_km - ref.final_perigee_altitude_km) * 1e3
        assert abs(perigee_m) <= tol["perigee_atol_m"]
    want, rep = case["reference"], _FILE["reproduce"]
    assert (ref.deorbited, ref.engagements) == (want["deorbited"], want["engagements"])
    if want["deorbited"]:
        assert ref.deorbit_time_s == pytest.approx(want["deorbit_time_s"],
                                                   rel=rep["deorbit_rtol"])
    else:
        assert abs(ref.final_perigee_altitude_km - want["final_perigee_altitude_km"]) * 1e3 \
            <= rep["perigee_atol_m"]


def test_engagements_start_and_end_where_the_reference_says():
    """Steps land on the epsilon crossing and the engagement timer to within 1 ms."""
    sets = ["gravity.j2=false", "laser.coupling_N_per_W=5e-5"]
    step = engine.simulate(load_scenario(DEFAULT, sets), record=False)
    ref = engine.simulate_reference(load_scenario(DEFAULT, sets))
    assert len(step.engagement_intervals_s) == len(ref.engagement_intervals_s) == 1
    for a, b in zip(step.engagement_intervals_s, ref.engagement_intervals_s):
        assert a[0] == pytest.approx(b[0], abs=1e-3) and a[1] == pytest.approx(b[1], abs=1e-3)
    fixed = engine.simulate(load_scenario(DEFAULT, sets + ["integrator.policy=fixed"]),
                            record=False)
    assert abs(fixed.engagement_intervals_s[0][0] - ref.engagement_intervals_s[0][0]) > 0.1


def test_the_laser_hold_follows_the_line_of_sight_as_the_reference_does():
    """One held step with a laser scale Cm I equals the reference integrator firing (no drag)."""
    s = load_scenario(DEFAULT)
    m = assembly.force_model(s)
    prop = assembly.make_orbit_stepper(s)
    y0 = assembly.initial_state(s)
    no_drag = fast.ForceModel(**{**{f: getattr(m, f) for f in m.__dataclass_fields__
                                    if m.__dataclass_fields__[f].init}, "ballistic_m2_kg": 0.0})
    hold = np.zeros(10 + 2)  # one station: its scale s_0, and its rate ds_0/dt = 0
    hold[10] = s.laser.coupling_N_per_W * assembly.laser_intensity_W_m2(s)
    t0 = 540.0
    held = prop.step_held(t0, y0, 30_000_000_000, hold)
    ref = fast.integrate_segment(t0, y0, t0 + 30.0, no_drag, firing=True, rtol=1e-12,
                                 atol_m=1e-6, events=0)
    assert np.max(np.abs(held[:3] - ref.y[:3])) < 1e-6  # m


def test_steps_grow_far_from_the_stations():
    """At 600 km with the laser mostly idle the events policy takes minutes-long steps and
    lands within 100 m of the reference's perigee after 5 days, in a tenth of the fixed steps."""
    sets = ["orbit.altitude_km=600", "laser.intensity_W_m2=500", "stop.max_duration_s=432000"]
    ev = engine.simulate(load_scenario(DEFAULT, sets), record=True)
    fixed = engine.simulate(load_scenario(DEFAULT, sets + ["integrator.policy=fixed"]),
                            record=False)
    ref = engine.simulate_reference(load_scenario(DEFAULT, sets))
    assert ev.final_t_s / ev.sim_steps > 60.0  # the mean step, s
    assert ev.sim_steps * 10 < fixed.sim_steps
    assert ev.engagements == ref.engagements
    assert abs(ev.final_perigee_altitude_km - ref.final_perigee_altitude_km) * 1e3 < 100.0


def test_a_drag_node_other_than_the_table_is_held_as_a_ratio():
    """NRLMSIS drag (not the table the hold is shaped by): the held ratio keeps the step
    accurate; the stepping engine with steps up to 60 s stays within 0.1 % of itself with
    2 s ones (the reference cannot call NRLMSIS per step). The de-orbit is drag's (one
    engagement at the start): the de-orbit time moves by 0.48 of a relative drag change.

    Capped at 60 s the step sequence is the same whatever the last bits: 342 steps, -3.8e-5,
    for each of 20 inputs changed by 1e-12 to 1e-9 relative (Cd, altitude, Cm). With the
    default cap (600 s) the steps far from the station (a 450 s one at t = 3100 s) take other
    lengths on other last bits (271-283 steps) and the de-orbit time lies anywhere in -1.3e-3
    to +2.3e-4 of the 2 s run's: an ill-conditioned comparison, failed on an AVX2 CPU."""
    msis = ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=150",
            "atmosphere.ap=15"]
    long = engine.simulate(load_scenario(DEFAULT, msis + ["integrator.max_step_s=60"]),
                           record=False)
    short = engine.simulate(load_scenario(DEFAULT, msis + ["integrator.max_step_s=2"]),
                            record=False)
    assert long.sim_steps * 5 < short.sim_steps
    assert long.deorbit_time_s == pytest.approx(short.deorbit_time_s, rel=1e-3)
    assert math.isfinite(long.deorbit_time_s)
