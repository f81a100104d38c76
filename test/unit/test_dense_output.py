"""Dense output (issue 21): the trajectory sampled inside the steps, the steps as they were.

The samples (``SimResult.trajectory``, ``sim.dense``) are checked against independent
solutions of the same scenario at the same times: the continuous reference mode (every force
inside an adaptive DOP853, rtol 1e-10) and fine fixed-step runs, Richardson-extrapolated to a
zero step (the fixed policy's held drag is a first-order method: its error halves with the
step, measured 6.9 m at 2 s and 1.7 m at 0.5 s after an hour). Each is sampled at the same
times by its own dense output, so no interpolation enters the comparison.
"""

from pathlib import Path

import numpy as np
import pytest

from laser_station.physics import fast
from laser_station.physics.frames import look_angles
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, dense, engine
from laser_station.sim.result import Figures

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
NETWORK = ROOT / "config" / "examples" / "network.yaml"
METRE = 1.0
POSITION = ("x_m", "y_m", "z_m")


def at_common_times(a: dict, b: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, positions of a, positions of b) at the sample times both have (exact float
    times: both grids are integer nanoseconds from the epoch)."""
    t, ia, ib = np.intersect1d(a["t_s"], b["t_s"], return_indices=True)
    return (t, np.stack([a[k][ia] for k in POSITION], axis=1),
            np.stack([b[k][ib] for k in POSITION], axis=1))


@pytest.fixture(scope="module")
def default_runs():
    s = load_scenario(DEFAULT)
    return s, engine.simulate(s), engine.simulate_reference(s)


def test_samples_agree_with_the_reference_over_the_default_run(default_runs):
    """The default run (drag, one engagement, de-orbit at 3.66 h): the events policy's samples
    against the continuous reference's at every common time, within 1 m (measured 7 mm)."""
    _, run, ref = default_runs
    t, r_run, r_ref = at_common_times(run.trajectory, ref.trajectory)
    assert len(t) > 400 and t[-1] > 0.99 * run.final_t_s  # a sample each 30 s, to the end
    assert np.max(np.linalg.norm(r_run - r_ref, axis=1)) < 1.0 * METRE


def test_samples_agree_with_fine_fixed_steps_extrapolated():
    """Laser off (the fixed policy's firing starts on its step grid, not at the located
    event), drag on, one hour: the events policy's samples against 2 x (0.5 s run) - (1 s run)
    of the fixed policy, within 1 m."""
    sets = {"stop.max_duration_s": 3600.0, "laser.max_engagements_per_pass": 0}
    run = engine.simulate(load_scenario(DEFAULT, sets))
    fine = {}
    for step_s in (1.0, 0.5):
        fine[step_s] = engine.simulate(load_scenario(DEFAULT, {
            **sets, "integrator.policy": "fixed", "integrator.step_s": step_s,
            "integrator.fine_step_s": step_s})).trajectory
    t, r_run, r_1 = at_common_times(run.trajectory, fine[1.0])
    t2, _, r_half = at_common_times(run.trajectory, fine[0.5])
    assert np.array_equal(t, t2) and len(t) >= 120
    r_zero = 2.0 * r_half - r_1
    assert np.max(np.linalg.norm(r_run - r_zero, axis=1)) < 1.0 * METRE


def test_fixed_policy_samples_inside_its_steps():
    """The fixed policy, sampled every 7 s inside its 10 s steps, against a 0.5 s fixed run
    sampled the same way; no drag, so that nothing is held and any difference is the
    sampling's (the DOP853 tolerances: far below a millimetre)."""
    sets = {"stop.max_duration_s": 3600.0, "atmosphere.model": "none",
            "integrator.policy": "fixed", "output.sample_s": 7.0}
    coarse = engine.simulate(load_scenario(DEFAULT, sets))
    fine = engine.simulate(load_scenario(DEFAULT, {**sets, "integrator.step_s": 0.5,
                                                   "integrator.fine_step_s": 0.5}))
    t, r_c, r_f = at_common_times(coarse.trajectory, fine.trajectory)
    assert len(t) > 500
    assert np.any(t % coarse.scenario["integrator"]["step_s"] != 0.0)  # inside the steps
    assert np.max(np.linalg.norm(r_c - r_f, axis=1)) < 1e-3 * METRE


@pytest.mark.parametrize("policy", ["events", "fixed"])
def test_sampling_leaves_the_steps_and_figures_as_they_were(policy):
    """With and without samples: the same steps, every figure and the time series bit for
    bit (the samples are computed after each step, from its start state)."""
    sets = {"integrator.policy": policy, "stop.max_duration_s": 14400.0}
    on = engine.simulate(load_scenario(DEFAULT, sets))
    off = engine.simulate(load_scenario(DEFAULT, {**sets, "output.sample_s": 0.0,
                                                  "output.pass_sample_s": 0.0}))
    assert on.trajectory and not off.trajectory
    for f in Figures.__dataclass_fields__:
        assert getattr(on, f) == getattr(off, f) or (
            getattr(on, f) != getattr(on, f) and getattr(off, f) != getattr(off, f)), f
    assert list(on.timeseries) == list(off.timeseries)
    for k in on.timeseries:
        assert np.array_equal(on.timeseries[k], off.timeseries[k], equal_nan=True), k


def test_passes_are_sampled_at_pass_sample_s(default_runs):
    """Inside a pass (elevation at or above epsilon) consecutive samples are 1 s apart;
    outside, 30 s (the grid from the epoch); the last state closes the trajectory."""
    s, run, _ = default_runs
    tr = run.trajectory
    t, el = tr["t_s"], tr["elevation_deg"]
    seen = el >= s.laser.min_elevation_deg
    assert seen.sum() > 60  # the default run's passes, a few minutes each
    both = seen[1:] & seen[:-1]
    assert np.allclose(np.diff(t)[both], 1.0, rtol=0, atol=1e-9)
    coarse = ~seen[:-1]
    coarse[-1] = False  # the last state is off the grid
    on_grid = t[:-1][coarse]
    assert np.allclose(on_grid % 30.0, 0.0, rtol=0, atol=1e-9)
    assert t[-1] == run.final_t_s
    assert run.summary()["trajectory"]["rows"] == len(t)


def test_network_elevations_per_station():
    """A network's trajectory has each station's elevation (``elevation_deg@NAME``), equal to
    the numpy ``frames.look_angles`` of that station at the sampled state (the independent
    twin of the compiled geometry, to 1e-9 rad)."""
    s = load_scenario(NETWORK, {"stop.max_duration_s": 21600.0})
    run = engine.simulate(s)
    tr = run.trajectory
    names = s.station_names()
    assert [k for k in tr if k.startswith("elevation_deg")] == [
        f"elevation_deg@{n}" for n in names]
    rot = assembly.earth_rotation(s)
    r = np.stack([tr[k] for k in POSITION])
    v = np.stack([tr[k] for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    for name, view in zip(names, s.station_views()):
        el = look_angles(r, v, assembly.site(view), rot, tr["t_s"]).elevation_rad
        assert np.max(np.abs(np.radians(tr[f"elevation_deg@{name}"]) - el)) < 1e-9
        eps = view.laser.min_elevation_deg
        assert np.any(tr[f"elevation_deg@{name}"] >= eps), name  # each station has a pass


def test_network_reference_samples_and_series():
    """The network's reference run: its samples agree with the stepping engine's within 1 m
    (measured 4 cm over 6 h, six engagements), and its series has each station's columns,
    firing where that station engaged."""
    s = load_scenario(NETWORK, {"stop.max_duration_s": 21600.0})
    run, ref = engine.simulate(s), engine.simulate_reference(s)
    t, r_run, r_ref = at_common_times(run.trajectory, ref.trajectory)
    assert len(t) > 700
    assert np.max(np.linalg.norm(r_run - r_ref, axis=1)) < 1.0 * METRE
    assert list(ref.trajectory) == list(run.trajectory)
    assert list(ref.timeseries) == list(run.timeseries)
    for name, st in ref.stations.items():
        fired = ref.timeseries[f"firing@{name}"]
        assert (fired.sum() > 0) == (st["engagements"] > 0), name
        assert np.all(ref.timeseries[f"laser_force_N@{name}"][fired == 1] > 0.0), name


def test_trajectory_is_bounded_by_max_rows():
    """Past output.max_rows the cadences double (the rows stay on a regular grid)."""
    s = load_scenario(DEFAULT, {"stop.max_duration_s": 86400.0, "output.max_rows": 1000,
                                "laser.max_engagements_per_pass": 0})
    run = engine.simulate(s)
    info = run.summary()["trajectory"]
    assert info["rows"] <= 1001 and "thinned" in info
    doubled = info["sample_s"] / 30.0  # both cadences doubled the same number of times
    assert doubled in (2.0, 4.0, 8.0, 16.0, 32.0) and info["pass_sample_s"] == doubled * 1.0
    t = run.trajectory["t_s"][:-1]
    seen = run.trajectory["elevation_deg"][:-1] >= s.laser.min_elevation_deg
    assert np.allclose(t[~seen] % info["sample_s"], 0.0, rtol=0, atol=1e-9)


def _circular(y0: np.ndarray):
    """``state_at(t_ns)``: y0 turned about its orbit normal at its circular rate (a smooth
    trajectory for the sampler's bookkeeping; no physics is asserted with it)."""
    r0, v0 = y0[:3], y0[3:]
    r, h = np.linalg.norm(r0), np.cross(r0, v0)
    n = np.linalg.norm(v0) / r
    e1, e3 = r0 / r, h / np.linalg.norm(h)
    e2 = np.cross(e3, e1)

    def state_at(t_ns: int) -> np.ndarray:
        u = n * t_ns / 1e9
        return np.concatenate([r * (np.cos(u) * e1 + np.sin(u) * e2),
                               r * n * (-np.sin(u) * e1 + np.cos(u) * e2)])
    return state_at


@pytest.mark.parametrize("max_rows", [250_000, 300], ids=["whole", "thinned"])
def test_published_samples_rebuild_the_samplers_rows(max_rows):
    """What the propagator publishes (each step's samples as they are taken) and a reader
    rebuilds with ``sampler_of_points`` (the bag, the monitor) are the sampler's own rows,
    bit for bit, also when the rows reach max_rows and the cadences double."""
    from laser_station.sim.dense import TrajectorySampler, sampler_of_points
    s = load_scenario(DEFAULT)
    models = assembly.make_orbit_stepper(s).step_policy.models
    names = s.station_names()
    state_at = _circular(assembly.initial_state(s))
    own = TrajectorySampler(models, names, 30.0, 1.0, max_rows)
    published = {0: state_at(0)}
    own.start(0, published[0])
    rng = np.random.default_rng(3)
    t0 = 0
    while t0 < 2 * 86400 * 10**9:
        t1 = t0 + int(rng.uniform(1.0, 600.0) * 1e9)
        seen = own.seen(own.elevations_rad(t0 / 1e9, state_at(t0))) or own.seen(
            own.elevations_rad(t1 / 1e9, state_at(t1)))
        for t_ns, y, _ in own.step(t0, t1, seen, state_at):
            published[t_ns] = y
        t0 = t1
    own.finish(t0, state_at(t0))
    rebuilt = sampler_of_points(models, names, 30.0, 1.0, max_rows, published,
                                (t0, state_at(t0)))
    a, b = own.columns(), rebuilt.columns()
    assert list(a) == list(b) and len(a["t_s"]) > 100
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert rebuilt.describe() == own.describe()
    assert (own.thinned > 0) == (max_rows < 1000)


_PYTHON_PATH_CASES = {
    "events, drag": (DEFAULT, {}),
    "fixed": (DEFAULT, {"integrator.policy": "fixed", "stop.max_duration_s": 7200.0}),
    "network": (NETWORK, {"stop.max_duration_s": 21600.0}),
    "thinned": (DEFAULT, {"stop.max_duration_s": 86400.0, "output.max_rows": 1000,
                          "laser.max_engagements_per_pass": 0}),
    "passes only, thinned": (DEFAULT, {"stop.max_duration_s": 864000.0,
                                       "atmosphere.model": "none",
                                       "laser.coupling_N_per_W": 1e-8,
                                       "output.sample_s": 0.0, "output.max_rows": 1000}),
}


@pytest.mark.parametrize("case", list(_PYTHON_PATH_CASES))
def test_compiled_samples_agree_with_the_python_path(case, monkeypatch):
    """The compiled samples (one call a step, integrated on from one grid time to the next)
    against the Python path they replaced (``state_in_step`` afresh from the step's start and
    ``fast.look`` per sample): the same rows at the same times, thinned alike; positions
    within 1 cm (the two integrations' pieces differ; where a step crosses a density band
    edge both lose their order: measured 0.7 mm on the default run, 1.0 mm on the network,
    7.0 mm on config/literature/phipps2012_lodr.yaml, 5e-7 m without drag); each elevation
    ``fast.look``'s at its own row, bit for bit."""
    source, sets = _PYTHON_PATH_CASES[case]
    s = load_scenario(source, sets)
    monkeypatch.setattr(dense, "COMPILED_SAMPLES", False)
    old = engine.simulate(s)
    monkeypatch.setattr(dense, "COMPILED_SAMPLES", True)
    new = engine.simulate(s)
    a, b = old.trajectory, new.trajectory
    assert list(a) == list(b) and np.array_equal(a["t_s"], b["t_s"]) and len(a["t_s"]) > 100
    assert old.summary()["trajectory"] == new.summary()["trajectory"]
    for k in POSITION:
        assert np.max(np.abs(a[k] - b[k])) < 0.01 * METRE, k
    names, models = s.station_names(), assembly.station_models(s)
    y = np.stack([b[k] for k in POSITION + ("vx_m_s", "vy_m_s", "vz_m_s")], axis=1)
    for name, model in zip(names, models):
        col = b["elevation_deg" if len(names) == 1 else f"elevation_deg@{name}"]
        look = [np.degrees(fast.look(t, yk, model)[0]) for t, yk in zip(b["t_s"], y)]
        assert np.array_equal(col, look), name


def test_a_sample_at_a_step_end_is_the_step_end_state():
    """The fixed policy's 10 s steps end on the 30 s grid: there the sample is the step's own
    end state (the series' row at the next step's start), bit for bit."""
    s = load_scenario(DEFAULT, {"integrator.policy": "fixed", "stop.max_duration_s": 7200.0,
                                "atmosphere.model": "none", "output.decimate_s": 0.0})
    run = engine.simulate(s)
    tr, ts = run.trajectory, run.timeseries
    t, it, iseries = np.intersect1d(tr["t_s"], ts["t_s"], return_indices=True)
    assert len(t) > 50  # the 30 s grid, and the 1 s pass grid on the fine 0.5 s steps
    for k in POSITION + ("vx_m_s", "vy_m_s", "vz_m_s"):
        assert np.array_equal(tr[k][it], ts[k][iseries]), k
