"""The pulsed laser in the lockstep: physics/pulsed.py and the PulsedLaserController.

The per-step formulas are held to the validated array functions of beam.py and ablation.py
(which have their own worked examples in test/physics), the limits the issue names are
asserted on them, the heat balance is held to its closed form, and the controller's thermal
limit and the engine's figures are checked as properties.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from laser_station.physics import ablation, beam
from laser_station.physics.engagement import EngagementPolicy
from laser_station.physics.laser import area_matrix_sphere_m2, laser_force_N
from laser_station.physics.pulsed import AMBIENT_TEMPERATURE_K, PulsedLaser, TargetHeat
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine
from laser_station.sim.result import BEAM_COLUMNS
from laser_station.sim.roles import Beam, Track

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
PULSED = ["laser.model=pulsed"]
AL = ablation.material("aluminium")
SPHERE_G = area_matrix_sphere_m2(0.05)  # the default sphere's


def laser(**kw) -> PulsedLaser:
    s = load_scenario(DEFAULT, PULSED + [f"{k}={v}" for k, v in kw.items()])
    return assembly.pulsed_laser(s)


@pytest.mark.parametrize("r0", [None, 0.1])
@pytest.mark.parametrize("range_km, el_deg", [(250.0, 90.0), (600.0, 35.0), (1500.0, 10.0)])
def test_per_step_formulas_equal_the_array_functions(range_km, el_deg, r0):
    extra = {} if r0 is None else {"laser.fried_parameter_m": r0}
    la = laser(**extra)
    z, el = range_km * 1e3, math.radians(el_deg)
    f = la.at(z, el)
    r0_here = None if r0 is None else beam.fried_parameter_m(r0, la.wavelength_m,
                                                             zenith_angle_rad=0.5 * math.pi - el)
    spot = beam.spot_diameter_m(la.wavelength_m, z, la.aperture_m, la.beam_quality_M2,
                                jitter_1sigma_rad=la.pointing_jitter_rad, r0_m=r0_here)
    trans = beam.transmission(la.zenith_transmission, el)
    phi = beam.fluence_J_m2(la.pulse_energy_J, spot, trans)
    e_int = beam.intercepted_energy_J(la.pulse_energy_J, spot, la.target_area_m2, trans)
    cm = ablation.coupling_coefficient_N_s_J(phi, la.regime)
    want = (spot, trans, phi, e_int, cm,
            ablation.heat_per_pulse_J(e_int, AL.residual_heat_fraction))
    assert f == pytest.approx(want, rel=1e-13, abs=0.0)
    # The sphere takes 2/3 of the impulse of a disc of its cross-section facing the beam
    # (pulse_impulse_N_s, top hat, the fluence-resolved integral), along the line of sight.
    k = np.array([0.6, 0.0, 0.8])
    j = la.impulse_N_s(f, SPHERE_G, k)
    disc = ablation.pulse_impulse_N_s(trans * la.pulse_energy_J, spot, la.target_area_m2,
                                      la.regime)
    assert j == pytest.approx(2.0 / 3.0 * disc * k, rel=1e-12, abs=1e-12 * disc)


def test_no_force_below_threshold_and_fluence_falls_as_one_over_range_squared():
    la = laser(**{"laser.pointing_jitter_rad": 0.0})
    el = math.radians(60.0)
    near, far = la.at(400e3, el), la.at(800e3, el)
    # Diffraction only: the spot grows as z, the fluence falls as 1/z^2 (the spot is larger
    # than the 5 cm target at both ranges, so the intercepted energy falls as 1/z^2 too).
    assert far.spot_diameter_m == pytest.approx(2.0 * near.spot_diameter_m, rel=1e-14)
    assert far.fluence_J_m2 == pytest.approx(near.fluence_J_m2 / 4.0, rel=1e-14)
    assert far.intercepted_energy_J == pytest.approx(near.intercepted_energy_J / 4.0, rel=1e-14)
    # Far enough the fluence is below threshold: no coupling, no impulse, yet heat.
    z = 3000e3
    gone = la.at(z, el)
    assert gone.fluence_J_m2 < la.regime.threshold_fluence_J_m2
    assert gone.coupling_N_s_J == 0.0
    assert not la.impulse_N_s(gone, SPHERE_G, np.array([0.0, 0.0, 1.0])).any()
    assert gone.heat_per_pulse_J > 0.0


def test_force_is_capped_when_the_target_is_larger_than_the_spot():
    el = math.radians(90.0)
    small = laser(**{"debris.radius_m": 0.05})
    big = laser(**{"debris.radius_m": 2.0, "debris.mass_kg": 100})
    huge = laser(**{"debris.radius_m": 4.0, "debris.mass_kg": 100})
    fs, fb, fh = (x.at(300e3, el) for x in (small, big, huge))
    assert fs.intercepted_energy_J < fb.intercepted_energy_J
    # Beyond the spot the target takes the whole transmitted pulse, and no more.
    assert fb.intercepted_energy_J == fh.intercepted_energy_J == pytest.approx(
        fb.transmission * big.pulse_energy_J, rel=1e-15)
    # The force is then the whole beam's: E_int / A_proj falls as the area grows, G grows as
    # it, so F = f_rep Cm (E_int / A_proj) G k stays capped: (2/3) f_rep Cm T E along k.
    k = np.array([0.0, 0.0, 1.0])
    fg, fhg = (x.force_N(f, area_matrix_sphere_m2(r), k)
               for x, f, r in ((big, fb, 2.0), (huge, fh, 4.0)))
    cap = 2.0 / 3.0 * big.repetition_rate_Hz * fb.coupling_N_s_J * fb.intercepted_energy_J
    assert fg == pytest.approx(cap * k, rel=1e-14, abs=1e-14 * cap)
    assert fhg == pytest.approx(cap * k, rel=1e-14, abs=1e-14 * cap)


def test_a_target_inside_the_spot_sees_the_beam_intensity():
    """When the spot covers the target, I_eff = f_rep T E / A_spot: the intensity model."""
    la = laser()
    f = la.at(500e3, math.radians(45.0))
    spot_area = 0.25 * math.pi * f.spot_diameter_m ** 2
    assert spot_area > la.target_area_m2
    k = np.array([0.0, 0.6, 0.8])
    intensity = la.repetition_rate_Hz * f.transmission * la.pulse_energy_J / spot_area
    want = laser_force_N(f.coupling_N_s_J, intensity, SPHERE_G, k)
    assert la.force_N(f, SPHERE_G, k) == pytest.approx(want, rel=1e-14, abs=0.0)


@pytest.mark.parametrize("power_W, t0, dt", [(120.0, 300.0, 30.0), (5000.0, 300.0, 3.0),
                                             (0.0, 900.0, 7200.0), (40.0, 700.0, 600.0)])
def test_heat_balance_steps_agree_with_the_closed_form(power_W, t0, dt):
    """RK4 substeps against the separated closed form (ablation.temperature_after_K)."""
    m, area = 0.05, 4.0 * math.pi * 0.02 ** 2
    heat = TargetHeat(m, AL.specific_heat_J_kg_K, AL.emissivity, area, 1e4)
    heat.temperature_K = t0
    got = heat.advance(dt, power_W)
    want = ablation.temperature_after_K(dt, t0, power_W, m, AL.specific_heat_J_kg_K,
                                        AL.emissivity, area,
                                        environment_temperature_K=AMBIENT_TEMPERATURE_K)
    assert got == pytest.approx(want, abs=1e-6)


def test_an_allowed_step_never_reaches_the_limit():
    rng = np.random.default_rng(7)
    for _ in range(300):
        heat = TargetHeat(10 ** rng.uniform(-3, 0), AL.specific_heat_J_kg_K, AL.emissivity,
                          10 ** rng.uniform(-4, -1), AL.melting_temperature_K)
        heat.temperature_K = rng.uniform(300.0, 930.0)
        p, dt = 10 ** rng.uniform(0, 4), rng.uniform(0.1, 5.0)
        if heat.allows(p, dt):
            assert heat.advance(dt, p) < AL.melting_temperature_K


def _controller(mass_kg=0.01, radius_m=0.01, rate_Hz=50.0):
    s = load_scenario(DEFAULT, PULSED + [f"debris.mass_kg={mass_kg}",
                                         f"debris.radius_m={radius_m}",
                                         f"laser.repetition_rate_Hz={rate_Hz}",
                                         "laser.max_engagement_s=600"])
    return s, assembly.make_laser(s)


def _overhead_track(ctl, t_s, range_m=400e3):
    """A line of sight straight up the station's zenith, approaching."""
    up = ctl.rotation.ecef_to_eci(ctl.up_ecef[:, None], np.array([t_s]))[:, 0]
    return Track(t_s, True, range_m * up, -100.0 * up, math.pi / 2, range_m, -100.0)


def test_the_thermal_limit_ends_the_engagement_below_the_melting_point():
    s, ctl = _controller()
    dt = s.integrator.fine_step_s
    fired, temps = [], []
    for k in range(2000):
        f, firing = ctl.command(_overhead_track(ctl, k * dt))
        fired.append(firing)
        temps.append(ctl.beam.temperature_K)
        if firing:
            assert ctl.beam.heating_power_W > 0.0 and np.linalg.norm(f) > 0.0
    on = np.flatnonzero(fired)
    assert on[0] == 0 and ctl.policy.engagements == 1
    stop = on[-1] + 1
    assert stop * dt < 600.0  # stopped by the limit, not by max_engagement_s
    assert max(temps) < AL.melting_temperature_K
    # It stopped because one more fine step could have melted the target.
    ctl.heat.temperature_K = temps[stop]
    assert not ctl.heat.allows(ctl.laser.heating_power_W(ctl.laser.at(400e3, math.pi / 2)), dt)
    # Without the limit, continuous firing would melt it within the engagement.
    p = ctl.laser.heating_power_W(ctl.laser.at(400e3, math.pi / 2))
    melt_s = ablation.firing_time_limit_s(p, 0.01, assembly.radiating_area_m2(s),
                                          AMBIENT_TEMPERATURE_K, AL,
                                          environment_temperature_K=AMBIENT_TEMPERATURE_K)
    assert melt_s < 600.0 and stop * dt <= melt_s


def test_no_firing_below_threshold():
    s, ctl = _controller()
    f, firing = ctl.command(_overhead_track(ctl, 0.0, range_m=5000e3))
    assert not firing and np.all(f == 0.0) and ctl.policy.engagements == 0
    assert ctl.beam.coupling_N_per_W == 0.0 and ctl.beam.heating_power_W == 0.0


def test_policy_allowed_callable_is_only_asked_when_it_matters():
    asked = []

    def allowed():
        asked.append(True)
        return True

    p = EngagementPolicy(30.0)
    assert not p.update(0.0, False, False, allowed=allowed)  # not visible: never asked
    assert not p.update(1.0, True, False, allowed=allowed)  # receding: never asked
    assert asked == []
    assert p.update(2.0, True, True, allowed=allowed) and len(asked) == 1
    assert not p.update(3.0, True, True, allowed=False)  # a limit ends the engagement
    assert p.engagements == 1 and p.firing is False


def test_engine_pulsed_figures_and_series():
    s = load_scenario(DEFAULT, PULSED)
    r = engine.simulate(s)
    assert r.deorbited and r.engagements >= 1
    ts = r.timeseries
    for col in BEAM_COLUMNS:
        assert len(ts[col]) == len(ts["t_s"]), col
    fire = ts["firing"].astype(bool)
    assert np.all(ts["heating_power_W"][fire] > 0.0) and np.all(ts["heating_power_W"][~fire] == 0)
    assert np.all(ts["coupling_N_per_W"][fire] > 0.0)
    # The ledger's temperature (from the heating powers) and the controller's (reported at
    # every step) are two integrations of the same heat: their peaks are the same number.
    assert r.peak_temperature_K == np.nanmax(ts["temperature_K"])
    assert AMBIENT_TEMPERATURE_K < r.peak_temperature_K < AL.melting_temperature_K
    # The mean force while firing is f_rep Cm E_int through the sphere's G = (2/3) pi R^2.
    la = assembly.pulsed_laser(s)
    k = np.flatnonzero(fire)[0]
    e_int = ts["heating_power_W"][k] / (la.repetition_rate_Hz * AL.residual_heat_fraction)
    assert ts["laser_force_N"][k] == pytest.approx(
        la.repetition_rate_Hz * ts["coupling_N_per_W"][k] * e_int * 2.0 / 3.0, rel=1e-12)


def test_beam_fields_are_the_series_columns():
    assert Beam._fields == BEAM_COLUMNS


def test_intensity_model_has_no_temperature():
    r = engine.simulate(load_scenario(DEFAULT, ["stop.max_duration_s=3000"]), record=True)
    assert math.isnan(r.peak_temperature_K) and "temperature_K" not in r.timeseries
    assert r.summary()["peak_temperature_K"] is None
