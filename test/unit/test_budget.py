"""`laser-station budget`: the pulsed link budget from the scenario's hardware keys."""

import json
import math
from pathlib import Path
import subprocess
import sys

import pytest

from laser_station.app import budget
from laser_station.physics import ablation, beam
from laser_station.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "laser_station.cli", *args],
                          capture_output=True, text=True, cwd=ROOT)


def test_budget_composes_the_beam_and_ablation_physics():
    """Every figure is the physics modules' own, composed once (no formula written again)."""
    s = load_scenario(DEFAULT)
    la = s.laser
    b = budget.at(s, 800e3, math.radians(30.0))
    spot = beam.spot_diameter_m(la.wavelength_m, 800e3, la.aperture_m, la.beam_quality_M2,
                                jitter_1sigma_rad=la.pointing_jitter_rad)
    trans = beam.transmission(la.zenith_transmission, math.radians(30.0))
    phi = beam.fluence_J_m2(la.pulse_energy_J, spot, trans)
    area = math.pi * s.debris.radius_m ** 2
    e_int = beam.intercepted_energy_J(la.pulse_energy_J, spot, area, trans)
    cm = ablation.coupling_coefficient_N_s_J(phi, budget.regime_of(s))
    assert b["spot_diameter_m"] == spot and b["transmission"] == trans
    assert b["fluence_J_m2"] == phi
    assert b["coupling_N_per_W"] == cm
    # A sphere takes (2/3) pi R^2 of fluence along the beam (its area matrix), not the
    # Cm E_int of a disc of its cross-section facing the beam; all of it along the line of sight.
    j = 2.0 / 3.0 * cm * e_int
    assert b["impulse_per_pulse_N_s"] == pytest.approx(j, rel=1e-15)
    assert b["impulse_along_los_N_s"] == pytest.approx(j, rel=1e-15)
    assert b["delta_v_per_pulse_m_s"] == pytest.approx(j / s.debris.mass_kg, rel=1e-15)
    assert b["delta_v_per_engagement_m_s"] == pytest.approx(
        la.repetition_rate_Hz * la.max_engagement_s * b["delta_v_per_pulse_m_s"], rel=1e-15)
    # The default hardware at 1.064 um and 5 ns is the aluminium regime of the literature fit.
    ref = ablation.ALUMINIUM.regime("1064nm_5ns")
    assert budget.regime_of(s).coupling_opt_N_s_J == pytest.approx(ref.coupling_opt_N_s_J,
                                                                  rel=2e-3)
    assert budget.regime_of(s).optimum_fluence_J_m2 == ref.optimum_fluence_J_m2


def test_fluence_falls_as_one_over_range_squared_and_vanishes_below_threshold():
    s = load_scenario(DEFAULT)
    near, far = (budget.at(s, r, math.radians(60.0)) for r in (400e3, 800e3))
    # The spot (diffraction + jitter, both proportional to range) grows as the range.
    assert far["spot_diameter_m"] == pytest.approx(2.0 * near["spot_diameter_m"], rel=1e-12)
    assert far["fluence_J_m2"] == pytest.approx(near["fluence_J_m2"] / 4.0, rel=1e-12)
    gone = budget.at(s, 3000e3, math.radians(60.0))
    assert gone["fluence_J_m2"] < gone["threshold_fluence_J_m2"]
    assert gone["coupling_N_per_W"] == 0.0 and gone["impulse_per_pulse_N_s"] == 0.0
    assert gone["heat_per_pulse_J"] > 0.0  # below threshold the pulse still heats
    # A target larger than the spot intercepts the whole (transmitted) pulse, no more.
    big = load_scenario(DEFAULT, ["debris.radius_m=2.0", "debris.mass_kg=100"])
    whole = budget.at(big, 300e3, math.radians(90.0))
    assert whole["intercepted_fraction"] == pytest.approx(whole["transmission"], rel=1e-12)


def test_budget_command_json_along_the_first_pass():
    proc = cli("budget", str(DEFAULT), "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    for key in budget.PINNED:
        assert isinstance(out[key], float), key
    assert out["station"] == "thesis_station" and len(out["along_pass"]) == 7
    els = [r["elevation_deg"] for r in out["along_pass"]]
    assert els[0] == pytest.approx(30.0, abs=1e-6) and els[-1] == pytest.approx(30.0, abs=1e-6)
    assert max(els) > 80.0  # the baseline's first pass is nearly overhead
    # The best row is the culmination: the shortest range, the smallest spot.
    assert out["spot_diameter_m"] == min(r["spot_diameter_m"] for r in out["along_pass"])


@pytest.mark.parametrize("args, fragment", [
    (["--set", "laser.pulse_energy_J=-5"], "laser.pulse_energy_J = -5.0; expected a number, 0 <"),
    (["--set", "laser.wavelength_m=1064"], "laser.wavelength_m = 1064.0; expected a number"),
    (["--set", "laser.zenith_transmission=1.2"], "laser.zenith_transmission = 1.2; expected"),
    (["--set", "debris.material=steel"], "debris.material = 'steel'; expected one of aluminium"),
    (["--range-km", "800"], "--range-km and --elevation-deg go together"),
    (["--range-km", "-3", "--elevation-deg", "30"], "--range-km -3.0; expected 0 < value"),
])
def test_bad_budget_input_is_one_line_exit_2(args, fragment):
    proc = cli("budget", str(DEFAULT), *args)
    assert proc.returncode == 2, proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0]


def test_the_reference_refuses_the_pulsed_model_in_one_line(tmp_path):
    """The compiled reference integrator holds the intensity model's laser only: it says so
    instead of integrating the wrong laser."""
    proc = cli("simulate", str(DEFAULT), "--set", "laser.model=pulsed", "--reference",
               "--quiet", "--out", str(tmp_path))
    assert proc.returncode == 2, proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "laser.model = 'pulsed'; simulate --reference integrates the " \
        "laser in compiled code with the intensity model only" in lines[0], proc.stderr
