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
"""

import copy
from pathlib import Path

import numpy as np
import pytest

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

    Both policies hold a pulsed force over each firing step of at most ``fine_step_s``: a
    first-order error in the delta-v, 0.81 m/s per second of step here (the events run
    converges as 17.904, 18.226, 18.266, 18.291 m/s at 0.5, 0.1, 0.05, 0.02 s, the fixed run
    to 18.307 at 0.005 s), which the fixed policy's start up to one step late (further into a
    rising fluence) partly offsets: at the default 0.5 s the two differ by 2.5 %. The delta-v
    is compared at 0.05 s steps, where that error is 0.2 %; the counts at both.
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
    if fine_step_s <= 0.05:
        assert ev.delta_v_laser_m_s == pytest.approx(fx.delta_v_laser_m_s, rel=0.01)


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
