"""End to end with real node processes: the orchestrator, the recording, failures, isolation.

Each run claims a free ROS_DOMAIN_ID of its own, as `laser-station run` does. Scenarios are
short: a strong laser (10 dyne/W) brings the perigee down in the first pass, about 150 steps.
"""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import procs  # test/procs.py
import pytest

from laser_station.ros import bag, orchestrator, processes, roles, transport
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import engine
from laser_station.sim.result import BEAM_COLUMNS

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200"]
# A long run to interrupt: drag only, 1 s steps for hours (minutes of wall time).
LONG = ["laser.coupling_N_per_W=0", "stop.max_duration_s=400000", "integrator.max_step_s=1"]


def same(a, b, rel=1e-9):
    return a == pytest.approx(b, rel=rel, abs=1e-12)


def assert_same_figures(run_res, sim_res):
    assert run_res.engagement_intervals_s == sim_res.engagement_intervals_s  # integer ns
    assert run_res.engagements == sim_res.engagements
    assert run_res.passes == sim_res.passes
    assert run_res.sim_steps == sim_res.sim_steps
    assert run_res.deorbited == sim_res.deorbited
    assert same(run_res.deorbit_time_s, sim_res.deorbit_time_s)
    assert same(run_res.delta_v_laser_m_s, sim_res.delta_v_laser_m_s)
    assert same(run_res.final_perigee_altitude_km, sim_res.final_perigee_altitude_km)
    assert same(run_res.laser_on_time_s, sim_res.laser_on_time_s)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    s = load_scenario(DEFAULT, SHORT)
    out = tmp_path_factory.mktemp("run") / "short"
    res = orchestrator.run(RunPlan(s, out))
    assert res.exit_code == 0, res.error
    return s, res


def test_short_run_equals_simulate(short_run):
    s, res = short_run
    assert_same_figures(res.result, engine.simulate(s, record=False))
    assert res.result.deorbited and res.result.engagements == 1
    assert all(code == 0 for code in res.exit_codes.values()), res.exit_codes


def test_bag_holds_every_step_of_every_topic(short_run):
    _, res = short_run
    data = bag.read_bag(res.bag_path)
    steps = res.result.sim_steps + 1
    counts = data["counts"]
    for topic in ("/clock", "debris/state", "tracker/track", "laser/force", "drag/force"):
        assert counts[topic] == steps, (topic, counts)
    assert sorted(data["states"]) == sorted(data["forces"]["laser/force"])
    assert counts["laser_station/scenario"] == 1


def test_bag_reads_with_mcap_and_report_reproduces_summary(short_run, tmp_path):
    _, res = short_run
    from mcap.reader import make_reader
    mcap_files = list(res.bag_path.glob("*.mcap"))
    assert len(mcap_files) == 1
    with mcap_files[0].open("rb") as fh:
        reader = make_reader(fh)
        schemas = {s.name for s in reader.get_summary().schemas.values()}
        n = sum(1 for _ in reader.iter_messages())
    assert "nav_msgs/msg/Odometry" in schemas and n > 0
    proc = subprocess.run([sys.executable, "-m", "laser_station.cli", "report",
                           str(res.bag_path), "--out", str(tmp_path)], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    a = json.loads((res.out_dir / "summary.json").read_text())
    b = json.loads((tmp_path / "summary.json").read_text())
    for key in ("deorbit_time_s", "engagements", "delta_v_laser_m_s", "sim_steps"):
        assert a[key] == b[key], key
    assert (tmp_path / "altitude.png").stat().st_size > 10_000


def test_sqlite3_storage(tmp_path):
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "sq", storage="sqlite3"))
    assert res.exit_code == 0, res.error
    assert list(res.bag_path.glob("*.db3"))
    assert bag.result_from_bag(res.bag_path).sim_steps == res.result.sim_steps


@pytest.mark.slow
def test_default_scenario_run_equals_simulate(tmp_path):
    s = load_scenario(DEFAULT)
    res = orchestrator.run(RunPlan(s, tmp_path / "default"))
    assert res.exit_code == 0, res.error
    assert_same_figures(res.result, engine.simulate(s, record=False))
    assert res.result.wall_time_s < 60.0


def _wait_for(path: Path, text: str, timeout_s: float = 60.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.1)
    raise AssertionError(f"{text!r} never appeared in {path}")


def test_killed_node_is_named_and_the_partial_bag_reads(tmp_path, cli):
    out = tmp_path / "kill"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet")
    _wait_for(out / "logs" / "propagator.log", "first step answered")
    time.sleep(1.0)
    pids = json.loads((out / "pids.json").read_text())
    os.kill(pids["tracker"], signal.SIGKILL)
    t0 = time.monotonic()
    # The death is seen and the rest of the graph stopped within seconds (the propagator
    # gone); the run's end also holds reading the bag and drawing the plots of thousands of
    # steps, which a loaded machine stretches (29 s beside two busy loops and two suites).
    while procs.running(pids["propagator"]) and time.monotonic() - t0 < 60.0:
        time.sleep(0.05)
    assert time.monotonic() - t0 < 15.0
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0
    assert "tracker" in err, err
    partial = bag.result_from_bag(out / "bag")
    assert partial.interrupted and partial.sim_steps > 10  # the bag alone: cut short
    summary = json.loads((out / "summary.json").read_text())
    # The run knows more: it failed (its error line), it was not interrupted by a signal.
    assert summary["interrupted"] is False and "tracker" in summary["error"], summary


def test_sigint_gives_interrupted_summary_and_readable_bag(tmp_path, cli):
    out = tmp_path / "int"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet", "--record", "all")
    _wait_for(out / "logs" / "propagator.log", "first step answered")
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == orchestrator.EXIT_INTERRUPTED, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["sim_steps"] > 10
    data = bag.read_bag(out / "bag")
    assert len(data["states"]) >= summary["sim_steps"]


@pytest.mark.parametrize("mode, fragment", [("nan", "non-finite force"),
                                            ("frame", "frame_id 'map'")])
def test_bad_replacement_force_is_refused_by_name(tmp_path, mode, fragment):
    bad = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_force_node.py'} {mode}"
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / mode, replace={"drag": bad}))
    assert res.exit_code != 0
    assert "drag/force" in res.error and "/bad_drag" in res.error and fragment in res.error, \
        res.error


def test_two_parallel_runs_do_not_interfere(tmp_path, cli):
    sets = {"a": ["laser.coupling_N_per_W=1e-4"], "b": ["laser.coupling_N_per_W=6e-5"]}
    procs = {}
    for name, extra in sets.items():  # each claims a free domain id
        args = sum((["--set", x] for x in SHORT + extra), [])
        procs[name] = cli("run", str(DEFAULT), *args, "--out", str(tmp_path / name), "--quiet")
    for p in procs.values():
        _, err = p.communicate(timeout=180)
        assert p.returncode == 0, err
    domains = set()
    for name, extra in sets.items():
        summary = json.loads((tmp_path / name / "summary.json").read_text())
        sim = engine.simulate(load_scenario(DEFAULT, SHORT + extra), record=False)
        assert summary["sim_steps"] == sim.sim_steps
        assert same(summary["deorbit_time_s"], sim.deorbit_time_s)
        domains.add(summary["ros_domain_id"])
    assert len(domains) == 2, domains


def test_silent_node_is_named_within_seconds(tmp_path, cli, silence):
    out = tmp_path / "silent"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet")
    _wait_for(out / "logs" / "propagator.log", "first step answered")
    time.sleep(1.0)
    pids = json.loads((out / "pids.json").read_text())
    for pid in pids.values():  # UDP only: no node holds a port of Fast DDS's shared memory
        assert transport.shared_memory_ports(pid) == [], pid
    # alive, but silent
    named_s, _, err = silence(proc, pids["drag"], out / "logs" / "propagator.log")
    assert named_s is not None and named_s < 15.0  # answer_timeout_s 5 s, and room for load
    assert proc.returncode != 0
    assert "drag/force" in err and "/drag" in err, err
    assert bag.result_from_bag(out / "bag").interrupted


def test_external_role_started_by_hand(tmp_path, free_domain_id):
    """--external tracker: the orchestrator waits for a tracker it did not start."""
    from laser_station.ros.params_file import write_params_file
    s = load_scenario(DEFAULT, SHORT)
    params = tmp_path / "tracker_params.yaml"
    write_params_file(params, s, {"tracker": (tuple(s.to_dict()), {})})
    domain_id = free_domain_id()
    env = processes.node_env(domain_id, tmp_path / "log", localhost=False)
    hand = subprocess.Popen(roles.builtin_command("tracker", params), env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        res = orchestrator.run(RunPlan(s, tmp_path / "ext", domain_id=domain_id,
                                       external=["tracker"]))
    finally:
        hand.send_signal(signal.SIGINT)
        hand.wait(timeout=20)
    assert res.exit_code == 0, res.error
    assert "tracker" not in res.exit_codes  # not started by the orchestrator
    assert_same_figures(res.result, engine.simulate(s, record=False))


def test_missing_external_role_is_named(tmp_path):
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "noext", external=["laser"],
                                   connect_timeout_s=8.0))
    assert res.exit_code != 0
    assert "graph not connected" in res.error and "laser (laser/force)" in res.error, res.error


def test_extra_force_node_through_replace(tmp_path):
    """A new role adds its topic to the propagator's force_topics without code changes."""
    node = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_force_node.py'} zero srp/force"
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "extra", replace={"srp": node},
                                   extra_force_topics=["srp/force"]))
    assert res.exit_code == 0, res.error
    params = (res.out_dir / "params.yaml").read_text()
    assert "srp/force" in params
    data = bag.read_bag(res.bag_path)
    assert data["counts"]["srp/force"] == res.result.sim_steps + 1
    assert_same_figures(res.result, engine.simulate(s, record=False))  # a zero force


def test_figures_replayed_from_the_steps_equal_the_propagators(short_run):
    """Without the summary, the bag's steps through the same Ledger give the same figures."""
    s, res = short_run
    data = bag.read_bag(res.bag_path)
    assert data["summary"] is not None  # the recorded summary is what res.result came from
    laser_f = data["forces"]["laser/force"]
    stamps = sorted(t for t in data["states"] if t in laser_f)
    fig = bag.replay_figures(s, stamps, data["states"], [laser_f])
    r = res.result
    assert fig.sim_steps == r.sim_steps and fig.deorbited == r.deorbited
    assert (fig.engagements, fig.passes) == (r.engagements, r.passes)
    assert fig.engagement_intervals_s == r.engagement_intervals_s
    for key in ("deorbit_time_s", "laser_on_time_s", "delta_v_laser_m_s", "final_t_s",
                "final_perigee_altitude_km"):
        assert getattr(fig, key) == pytest.approx(getattr(r, key), rel=1e-12, abs=1e-12), key


def test_replacement_that_cannot_start_is_named(tmp_path):
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "nostart",
                                   replace={"tracker": "no_such_program_xyz {params}"}))
    assert res.exit_code != 0
    assert "cannot start node tracker" in res.error and "no_such_program_xyz" in res.error
    assert all(code is not None for code in res.exit_codes.values())  # the others stopped


def test_no_record_run_reports_the_same_figures(tmp_path):
    """Without a bag the figures come from the summary topic; they must arrive and agree."""
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "norec", record=False))
    assert res.exit_code == 0, res.error
    assert res.result is not None and res.bag_path is None
    assert (res.out_dir / "summary.json").is_file()
    # The figures come from the propagator's summary topic, every one of them.
    assert_same_figures(res.result, engine.simulate(s, record=False))


def test_nrlmsis_run_equals_simulate(tmp_path):
    """The drag node computes NRLMSIS 2.1 (pymsis) like the engine's drag role: 1e-9."""
    s = load_scenario(DEFAULT, SHORT + ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=180",
                                        "atmosphere.f107a_sfu=160", "atmosphere.ap=12"])
    res = orchestrator.run(RunPlan(s, tmp_path / "msis", record=False))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s, record=False)
    assert_same_figures(res.result, sim)
    table = engine.simulate(load_scenario(DEFAULT, SHORT), record=False)
    assert sim.deorbit_time_s != pytest.approx(table.deorbit_time_s, rel=1e-6)  # another air


@pytest.mark.parametrize("limit", ["threshold", "thermal"])
def test_pulsed_limits_located_in_the_graph_equal_simulate(tmp_path, limit):
    """Issue 19: the pulsed laser's threshold (a 5 deg mask: the engagement starts where the
    fluence reaches it) and its thermal limit (a 10 g target: it ends the engagement) are
    events of the time master the graph shares: the same figures and temperatures."""
    sets = ["laser.model=pulsed", "laser.min_elevation_deg=5", "stop.max_duration_s=3000"]
    if limit == "thermal":
        sets += ["debris.mass_kg=0.01", "debris.radius_m=0.01", "orbit.altitude_km=400",
                 "laser.repetition_rate_Hz=200", "laser.max_engagement_s=600"]
    s = load_scenario(DEFAULT, sets)
    res = orchestrator.run(RunPlan(s, tmp_path / limit, record=False))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s, record=False)
    run = res.result
    assert not sim.deorbited and not run.deorbited  # assert_same_figures takes a de-orbit
    assert run.engagement_intervals_s == sim.engagement_intervals_s  # integer ns
    assert run.engagements == sim.engagements == 1
    assert run.passes == sim.passes and run.sim_steps == sim.sim_steps
    for key in ("delta_v_laser_m_s", "final_perigee_altitude_km", "laser_on_time_s",
                "peak_temperature_K"):
        assert same(getattr(run, key), getattr(sim, key)), key


def test_pulsed_laser_with_nrlmsis_run_equals_simulate(tmp_path):
    """laser.model pulsed and atmosphere.model nrlmsis in the graph: the figures (1e-9), the
    target's peak temperature, and the recorded beam series (fluence, spot, Cm, heating,
    temperature) equal the engine's, value for value."""
    s = load_scenario(DEFAULT, ["laser.model=pulsed", "atmosphere.model=nrlmsis",
                                "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=150",
                                "atmosphere.ap=15"])
    res = orchestrator.run(RunPlan(s, tmp_path / "pulsed"))
    assert res.exit_code == 0, res.error
    sim = engine.simulate(s)
    assert_same_figures(res.result, sim)
    assert sim.engagements >= 1 and sim.peak_temperature_K > 300.0
    assert same(res.result.peak_temperature_K, sim.peak_temperature_K)
    for col in BEAM_COLUMNS + ("laser_force_N", "drag_force_N"):
        np.testing.assert_allclose(res.result.timeseries[col], sim.timeseries[col], rtol=1e-9,
                                   atol=0.0, equal_nan=True, err_msg=col)
    summary = json.loads((res.out_dir / "summary.json").read_text())
    assert summary["peak_temperature_K"] == pytest.approx(sim.peak_temperature_K, rel=1e-9)
