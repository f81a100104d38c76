"""The events policy lands a step on each pulsed-laser limit (issue 19, wrong answer, exit 0).

A pulsed laser fires only where the fluence on the target reaches the ablation threshold and
while one more fine step cannot melt the target; both change within a step. With the
``events`` step policy a coast step from a 5 deg rise went on to culmination, over the whole
window above the threshold: no engagement, delta-v 0, exit 0, where ``integrator.policy:
fixed`` fired once. The time master now locates both crossings (``roles.PulsedLimits``).
These tests hold the events policy to the fixed one, and each located engagement edge to the
crossing found independently: the state from the reference DOP853 integrator (gravity and
drag; no laser acts before an engagement, and over the last half-second step of one it moves
the target by millimetres), the numpy look angles, ``PulsedLaser.at`` and ``TargetHeat``.
The 5 deg engagement's delta-v is held to a continuous integration of the same forces (scipy's
DOP853, the pulsed force at every instant): the events policy held the pulsed force's scale
over each step, 2.2 % short; its hold now follows the scale's change along the step.
"""

import copy
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from laser_station.physics import fast
from laser_station.physics.frames import look_angles
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
# The issue's reproducer: a 5 deg mask, 3000 s (one pass)
ISSUE_19 = ["laser.model=pulsed", "laser.min_elevation_deg=5", "stop.max_duration_s=3000"]
# A 1 cm, 10 g aluminium sphere at 400 km, 200 Hz, 600 s engagements: the thermal limit ends
# the engagement after about 18 s, before culmination and with the perigee far above the stop
HOT = ISSUE_19 + ["debris.mass_kg=0.01", "debris.radius_m=0.01", "orbit.altitude_km=400",
                  "laser.repetition_rate_Hz=200", "laser.max_engagement_s=600"]
MS = 1e-3  # s: how close a located edge must be to the crossing


def _state_at(s, t0_s: float, y0: np.ndarray, t_s: float) -> np.ndarray:
    """The state (6,) at ``t_s`` from (t0_s, y0): adaptive DOP853, gravity and drag."""
    if t_s == t0_s:
        return y0
    seg = fast.integrate_segment(t0_s, y0, t_s, assembly.force_model(s), events=0, rtol=1e-12)
    assert seg.t_s == t_s
    return seg.y[:6]


def _pulse(s, t_s: float, y: np.ndarray):
    """The pulse at (t_s, y) from the numpy look angles (``frames.look_angles``)."""
    la = look_angles(y[:3], y[3:], assembly.site(s), assembly.earth_rotation(s), t_s)
    return assembly.pulsed_laser(s).at(float(la.range_m), float(la.elevation_rad))


def _zero_s(f, lo_s: float, hi_s: float) -> float:
    """The sign change of ``f`` from < 0 at ``lo_s`` to >= 0 at ``hi_s``, bisected to 1 us."""
    assert f(lo_s) < 0.0 <= f(hi_s)
    while hi_s - lo_s > 1e-6:
        mid = 0.5 * (lo_s + hi_s)
        if f(mid) < 0.0:
            lo_s = mid
        else:
            hi_s = mid
    return hi_s


def _row(ts, t_s: float) -> int:
    (k,) = np.flatnonzero(ts["t_s"] == t_s)
    return int(k)


def _y(ts, k: int) -> np.ndarray:
    return np.array([ts[c][k] for c in ("x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")])


@pytest.mark.parametrize("fine_step_s", [0.5, 0.05])
@pytest.mark.parametrize("mask_deg", [0.0, 5.0, 30.0])
def test_the_events_policy_fires_as_the_fixed_one(mask_deg, fine_step_s):
    """Issue 19: masks 0 and 5 deg never fired with the events policy; the fixed policy's
    half-second steps find the window above the threshold.

    The same engagement count and delta-v within 1 % (the issue's bound) at both steps. The
    fixed policy holds the pulsed force over each step (a first-order error, 0.81 m/s per
    second of step in 18.3 m/s, partly offset by its start up to a step late into a rising
    fluence) and ends on its step grid: 0.3 % from the events run at 0.5 s for masks 0 and 5,
    0.8-0.9 % at 30 deg, where the engagement ends at culmination (6.0 s on against 5.955 s).
    The events run's hold follows the scale along each step (18.3086, 18.3069 m/s at 0.5 and
    0.05 s; it held the scale, 17.904 and 18.266, before).
    """
    sets = ISSUE_19 + [f"laser.min_elevation_deg={mask_deg}",
                       f"integrator.fine_step_s={fine_step_s}"]
    ev = engine.simulate(load_scenario(DEFAULT, sets), record=False)
    fx = engine.simulate(load_scenario(DEFAULT, sets + ["integrator.policy=fixed"]),
                         record=False)
    assert ev.engagements == fx.engagements >= 1
    # the same engagement, its start within one fixed step
    assert 0.0 <= fx.engagement_intervals_s[0][0] - ev.engagement_intervals_s[0][0] \
        <= fine_step_s
    assert ev.delta_v_laser_m_s == pytest.approx(fx.delta_v_laser_m_s, rel=0.01)


def _continuous_delta_v_m_s(s, t0_s: float, t1_s: float) -> float:
    """The laser delta-v (integral of |F| / m, m/s) of firing from t0_s to t1_s, the forces
    integrated continuously: gravity and drag from the compiled model, the pulsed force at
    every instant from the numpy look angles and ``PulsedLaser.at`` / ``force_N`` (scipy's
    DOP853), from the state at t0_s (no laser acts before the engagement)."""
    model = assembly.force_model(s)
    laser, G_m2, m = assembly.pulsed_laser(s), assembly.area_matrix_m2(s), s.debris.mass_kg
    site, rotation = assembly.site(s), assembly.earth_rotation(s)

    def rhs(t, z):
        y = z[:6]
        g, d, _ = fast.accel_components(t, y, model, firing=False)
        la = look_angles(y[:3], y[3:], site, rotation, t)
        los = np.asarray(la.los_eci_m, dtype=float)
        pulse = laser.at(float(la.range_m), float(la.elevation_rad))
        a_laser = laser.force_N(pulse, G_m2, los / np.linalg.norm(los)) / m
        return np.concatenate((y[3:], g + d + a_laser, [np.linalg.norm(a_laser)]))

    y0 = _state_at(s, 0.0, assembly.initial_state(s), t0_s)
    sol = solve_ivp(rhs, (t0_s, t1_s), np.concatenate((y0, [0.0])), method="DOP853",
                    rtol=1e-11, atol=1e-9)
    assert sol.success
    return float(sol.y[6, -1])


def test_the_5_deg_pass_has_the_delta_v_of_a_continuous_integration():
    """Issue 19's reproducer at the default steps: the events and fixed policies fire the same
    single engagement, within 1 % of each other, and each within 1 % of the same engagement
    integrated continuously (from the located threshold crossing, the 30 s engagement limit).

    Measured: reference 18.30687 m/s (rtol 1e-8 to 1e-12 agree to 1e-11 relative); events
    18.30859 (+0.009 %; 17.90399, -2.2 %, with the scale held over each 0.5 s step, the issue's
    2.5 % against fixed); fixed 18.35906 (+0.28 %), converging to the reference as its step
    shrinks (18.30614 at 0.002 s). The events run's own bound, 1e-3, is what a hold that
    follows the force to first order leaves over 0.5 s steps (9.4e-5 measured), and 20 times
    less than the zero-order hold's error.
    """
    s = load_scenario(DEFAULT, ISSUE_19)
    ev = engine.simulate(s, record=False)
    fx = engine.simulate(load_scenario(DEFAULT, ISSUE_19 + ["integrator.policy=fixed"]),
                         record=False)
    assert ev.engagements == fx.engagements == 1
    t0_s, t1_s = ev.engagement_intervals_s[0]
    assert t1_s - t0_s == pytest.approx(s.laser.max_engagement_s, abs=1e-9)
    ref = _continuous_delta_v_m_s(s, t0_s, t1_s)
    assert ev.delta_v_laser_m_s == pytest.approx(fx.delta_v_laser_m_s, rel=0.01)
    assert fx.delta_v_laser_m_s == pytest.approx(ref, rel=0.01)
    assert ev.delta_v_laser_m_s == pytest.approx(ref, rel=1e-3)


def test_the_held_scale_follows_its_rate():
    """``propagate_held_los`` applies each station's scale rate: one 0.5 s step with the
    scale s0 + rate (t - t0) along the line of sight against scipy's DOP853 of the same
    acceleration. The rate moves the target by about 2 mm here (rate (G/m) dt^3 / 6); the two
    integrations agree to 1e-6 m (the held kernel's atol and scipy's at rtol 1e-12)."""
    s = load_scenario(DEFAULT, ISSUE_19)
    prop = assembly.make_orbit_stepper(s)
    model = assembly.force_model(s)
    t0_s, dt_s, s0, rate = 483.2, 0.5, 20.0, 2.0
    y0 = _state_at(s, 0.0, assembly.initial_state(s), t0_s)
    hold = np.zeros(12)
    hold[6], hold[7], hold[9] = t0_s, 1.0, 1.0  # the model's own drag, ratio 1
    hold[10], hold[11] = s0, rate

    def rhs(t, y):
        g, d, _ = fast.accel_components(t, y, model, firing=False)
        los = fast.line_of_sight(t, y, model)[0:3]
        u = prop.gain_m2_kg[0] @ (los / np.linalg.norm(los))
        return np.concatenate((y[3:], g + d + (s0 + rate * (t - t0_s)) * u))

    sol = solve_ivp(rhs, (t0_s, t0_s + dt_s), y0, method="DOP853", rtol=1e-12, atol=1e-9)
    y1 = fast.propagate_held_los(t0_s, y0, dt_s, hold, prop.hold_network)
    assert np.max(np.abs(y1[:3] - sol.y[:3, -1])) < 1e-6
    held = hold.copy()
    held[11] = 0.0
    y_held = fast.propagate_held_los(t0_s, y0, dt_s, held, prop.hold_network)
    assert np.linalg.norm(y1[:3] - y_held[:3]) > 1e-3


@pytest.mark.parametrize("mask_deg", [0.0, 5.0])
def test_the_engagement_starts_within_1_ms_of_the_threshold_crossing(mask_deg):
    s = load_scenario(DEFAULT, ISSUE_19 + [f"laser.min_elevation_deg={mask_deg}"])
    r = engine.simulate(s)
    ts = r.timeseries
    start_s = r.engagement_intervals_s[0][0]
    k = _row(ts, start_s)
    assert ts["firing"][k] and not ts["firing"][k - 1]
    threshold = assembly.pulsed_laser(s).regime.threshold_fluence_J_m2
    # Not an epsilon start: the step before sees the debris below the threshold.
    assert ts["fluence_J_m2"][k - 1] < threshold <= ts["fluence_J_m2"][k]
    t0, y0 = ts["t_s"][k - 1], _y(ts, k - 1)
    crossing_s = _zero_s(
        lambda t: _pulse(s, t, _state_at(s, t0, y0, t)).fluence_J_m2 - threshold,
        t0, ts["t_s"][k + 1])
    assert abs(start_s - crossing_s) < MS, (start_s, crossing_s)


def test_the_thermal_limit_ends_the_engagement_within_1_ms_of_its_crossing():
    s = load_scenario(DEFAULT, HOT)
    r = engine.simulate(s)
    ts = r.timeseries
    end_s = r.engagement_intervals_s[0][1]
    k = _row(ts, end_s)
    assert ts["firing"][k - 1] and not ts["firing"][k]
    # Ended by the limit, not by culmination, the timer or the threshold.
    pulse = _pulse(s, end_s, _y(ts, k))
    assert pulse.coupling_N_s_J > 0.0 and end_s - r.engagement_intervals_s[0][0] < 590.0
    la = look_angles(_y(ts, k)[:3], _y(ts, k)[3:], assembly.site(s),
                     assembly.earth_rotation(s), end_s)
    assert la.range_rate_m_s < 0.0
    # The controller's test, TargetHeat.allows, along the last step: its heat from the
    # step's start with the power held, the power of the geometry at each instant.
    laser, fine_s = assembly.pulsed_laser(s), s.integrator.fine_step_s
    t0, y0 = ts["t_s"][k - 1], _y(ts, k - 1)

    def over(t_s):
        heat = copy.copy(assembly.target_heat(s))
        heat.temperature_K = ts["temperature_K"][k - 1]
        t_K = heat.advance(t_s - t0, ts["heating_power_W"][k - 1])
        power_W = laser.heating_power_W(_pulse(s, t_s, _state_at(s, t0, y0, t_s)))
        return t_K + max(heat.rate_K_s(t_K, power_W), 0.0) * fine_s - heat.limit_temperature_K

    crossing_s = _zero_s(over, t0, end_s + 0.01)
    assert abs(end_s - crossing_s) < MS, (end_s, crossing_s)
    assert not r.deorbited and r.peak_temperature_K < heat_limit_K(s)
    fx = engine.simulate(load_scenario(DEFAULT, HOT + ["integrator.policy=fixed"]),
                         record=False)
    assert fx.engagements == r.engagements == 1
    assert abs(fx.engagement_intervals_s[0][1] - end_s) <= fine_s


def heat_limit_K(s) -> float:
    return assembly.target_heat(s).limit_temperature_K
