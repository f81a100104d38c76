"""The example plug-ins (examples/) in a real node graph, started through --replace."""

from dataclasses import fields
import importlib.util
import math
from pathlib import Path
import sys

import numpy as np
import pytest

from laser_station.ros import bag, orchestrator
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200"]
PULSED = ["laser.model=pulsed"]
PY = sys.executable


def example(name):
    return f"{PY} {ROOT}/examples/{name}/{name}.py --ros-args --params-file {{params}}"


def load_example(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / name / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_noisy_tracker_misses_reduce_engagements(tmp_path):
    # epsilon 10 deg: four passes in 5 h, two of them low (closest 550-580 km), where the
    # detection probability (50 % at 450 km, steepness 16) is a few percent; a negligible
    # laser (1e-9 N/W) leaves the orbit, and so the passes, as they are.
    # The fixed step policy: the tracker's detection model draws once per step, so its
    # misses depend on the step; the fine steps of the fixed policy are what it was made for.
    s = load_scenario(DEFAULT, ["laser.coupling_N_per_W=1e-9", "laser.min_elevation_deg=10",
                                "stop.max_duration_s=18000", "integrator.policy=fixed"])
    base = engine.simulate(s, record=False)
    assert base.engagements == 4
    res = orchestrator.run(RunPlan(s, tmp_path / "noisy",
                                   replace={"tracker": example("noisy_tracker") + " -p seed:=7"}))
    assert res.exit_code == 0, res.error
    assert 1 <= res.result.engagements < base.engagements
    assert res.result.sim_steps == base.sim_steps  # the same trajectory
    assert res.result.passes == base.passes == 4  # passes are the geometry's, not the tracker's
    # The run's time series shows what this tracker said (report reads the recorded tracks):
    ts = res.result.timeseries
    geo, tracked = ts["geometric_elevation_deg"], ts["elevation_deg"]
    in_cone = geo >= 10.0
    missed = in_cone & np.isnan(tracked)
    assert missed.sum() > 10  # undetected or lost in the cone: no track, NaN
    seen = np.isfinite(tracked)
    assert seen.sum() > 10 and not np.any(seen & (geo < 9.0))  # tracks only near the cone
    err = np.abs(tracked[seen] - geo[seen])
    # Not the built-in geometry recomputed: the tracker's noisy and coasted measurements,
    # close to the truth most of the time.
    assert err.max() > 0.01 and np.median(err) < 0.05


def test_phipps_coupling_is_zero_below_threshold_and_peaks_at_optimum():
    m = load_example("phipps_laser")
    s = load_scenario(DEFAULT, PULSED)
    core = assembly.pulsed_laser(s)
    law = m.PhippsLogLaser(**{f.name: getattr(core, f.name) for f in fields(core)})
    th, cm_opt = core.regime.threshold_fluence_J_m2, core.regime.coupling_opt_N_s_J
    assert law.coupling_N_s_J(0.5 * th) == 0.0 and law.coupling_N_s_J(th) == 0.0
    peak = law.coupling_N_s_J(math.e * th)
    assert peak == pytest.approx(cm_opt, rel=1e-12)
    assert law.coupling_N_s_J(1.5 * th) < peak > law.coupling_N_s_J(8 * th)
    # Only Cm differs from the core: the optics of a pulse are the same numbers.
    a, b = core.at(400e3, 1.0), law.at(400e3, 1.0)
    assert a[:4] == b[:4] and a.coupling_N_s_J != b.coupling_N_s_J
    G, k = assembly.area_matrix_m2(s), np.array([0.0, 0.0, 1.0])
    ja, jb = core.impulse_N_s(a, G, k), law.impulse_N_s(b, G, k)
    assert jb == pytest.approx(ja * (b.coupling_N_s_J / a.coupling_N_s_J), rel=1e-14)


def test_phipps_laser_run_finishes_and_differs_from_builtin(tmp_path):
    s = load_scenario(DEFAULT, PULSED + ["laser.pulse_energy_J=1000"])
    res = orchestrator.run(RunPlan(s, tmp_path / "phipps",
                                   replace={"laser": example("phipps_laser")}))
    assert res.exit_code == 0, res.error
    builtin = engine.simulate(s, record=False)
    assert res.result.deorbited and res.result.engagements >= 1
    assert res.result.delta_v_laser_m_s > 0.0
    assert res.result.delta_v_laser_m_s != pytest.approx(builtin.delta_v_laser_m_s, rel=1e-3)
    # The core's beam topic and heating come with it: the series and the peak temperature.
    ts = res.result.timeseries
    assert np.nanmax(ts["coupling_N_per_W"]) > 0.0
    assert res.result.peak_temperature_K > 300.0


def test_phipps_laser_refuses_the_intensity_model(tmp_path):
    res = orchestrator.run(RunPlan(load_scenario(DEFAULT, SHORT), tmp_path / "phipps_i",
                                   replace={"laser": example("phipps_laser")}))
    assert res.exit_code != 0
    # One line naming the key, the value and what is allowed (not a traceback of int()).
    refusal = ("phipps_laser: laser.model = 'intensity'; expected 'pulsed' (this plug-in "
               "replaces the pulsed laser's coupling law): add --set laser.model=pulsed")
    assert "laser" in res.error and refusal in res.error, res.error
    log = (tmp_path / "phipps_i" / "logs" / "laser.log").read_text()
    assert log.splitlines() == [refusal]


def test_srp_node_is_summed_through_force_topics(tmp_path):
    # The thesis baseline: one engagement, then drag de-orbits it in 3.7 h, through the Earth's
    # shadow (the first pass, at 2 am local time, is in it) and the sunlight.
    s = load_scenario(DEFAULT)
    res = orchestrator.run(RunPlan(s, tmp_path / "srp",
                                   replace={"srp": example("srp_force")},
                                   extra_force_topics=["srp/force"], record_mode="all"))
    assert res.exit_code == 0, res.error
    data = bag.read_bag(res.bag_path)
    assert data["counts"]["srp/force"] == res.result.sim_steps + 1
    forces = data["forces"]["srp/force"]
    assert sorted(forces) == sorted(data["states"])
    sizes = [math.sqrt(sum(c * c for c in f)) for f in forces.values()]
    assert 1e-8 < max(sizes) < 1e-7  # P Cr pi R^2 = 4.7e-8 N in sunlight
    assert min(sizes) == 0.0  # in the shadow
    without = engine.simulate(s, record=False)
    t, t0 = res.result.deorbit_time_s, without.deorbit_time_s
    assert t != pytest.approx(t0, rel=1e-9, abs=0.0)  # summed: the de-orbit time moved ...
    assert t == pytest.approx(t0, rel=1e-3)  # ... by a tiny amount
