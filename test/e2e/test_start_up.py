"""A newcomer's first run (issue 18). A slow start is not a failure: a node whose first answer
comes 20 s late, in a process of its own (the propagator waits and stays alive) or in the
composed process (the propagator's heartbeat stops with it), ends the run with exit 0 and the
engine's figures; the step watchdog (``answer_timeout_s`` + 5 s) applies from the first
answered step on. A failure reads as one: its error line is the last line printed, the
summary says ``error``, not ``interrupted``, and a run without a step draws no plots."""

import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys

import pytest

from laser_station.ros import orchestrator
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import engine

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
import slow_start_node  # noqa: E402

# Short: the first pass and its engagement, then 3 h of coasting.
SCENARIO = ["stop.max_duration_s=4000"]


@pytest.fixture(scope="module")
def expected():
    return engine.simulate(load_scenario(ROOT / "config" / "default.yaml", SCENARIO),
                           record=False)


def _same_figures(got, want):
    assert got.sim_steps == want.sim_steps
    assert got.engagements == want.engagements == 1
    # run and simulate step the same arithmetic (1e-9 relative: README, test_graph.py).
    for key in ("final_perigee_altitude_km", "delta_v_laser_m_s", "laser_on_time_s",
                "final_t_s"):
        assert math.isclose(getattr(got, key), getattr(want, key), rel_tol=1e-9), key


@pytest.mark.parametrize("composed", [False, True], ids=["separate", "composed"])
def test_a_first_answer_20_s_late_is_start_up_not_silence(tmp_path, expected, composed):
    s = load_scenario(ROOT / "config" / "default.yaml", SCENARIO)
    script = Path(slow_start_node.__file__)
    if composed:
        res = orchestrator.run(RunPlan(s, tmp_path / "run", composed=True, node_classes={
                    "tracker": f"{script}:SlowStartTracker"}))
    else:
        res = orchestrator.run(RunPlan(s, tmp_path / "run", replace={
                    "tracker": f"{sys.executable} {script} {{params}}"}))
    assert res.exit_code == 0, res.error
    _same_figures(res.result, expected)
    assert res.result.wall_time_s > slow_start_node.SLEEP_S


def test_a_failed_run_reads_as_one(tmp_path):
    # A tracker with an infinite line of sight: the laser node refuses its first track, so
    # the run stops at its first step, with no step taken.
    out = tmp_path / "run"
    tracker = f"{sys.executable} {HERE / 'bad_tracker_node.py'} inf"
    done = subprocess.run(
        [sys.executable, "-m", "laser_station.cli", "run", str(ROOT / "config" / "default.yaml"),
         "--set", "stop.max_duration_s=4000", "--out", str(out), "--replace",
         f"tracker={tracker}"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, timeout=240)
    lines = [ln for ln in done.stdout.splitlines() if ln.strip()]
    assert done.returncode == 1, done.stdout[-3000:]
    # The error is the last line printed, after the summary, and names the culprit.
    assert lines[-1].startswith("laser-station: error: ") and "bad_tracker" in lines[-1], lines
    assert any(ln.startswith("wrote: ") for ln in lines[:-1])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["error"] == lines[-1].removeprefix("laser-station: error: ")
    assert summary["interrupted"] is False  # for a stop signal only
    assert summary["sim_steps"] == 0
    assert not list(out.glob("*.png"))  # nothing to draw: no plot titled "not de-orbited"
    # The domain id is said at the start and kept, so a person can listen to the graph.
    said = [ln for ln in lines if "ROS_DOMAIN_ID=" in ln]
    assert said and said[0] == lines[0], lines[:3]
    assert f"ROS_DOMAIN_ID={summary['ros_domain_id']}," in said[0]


def test_report_quiet_writes_the_outputs_and_prints_nothing(tmp_path):
    s = load_scenario(ROOT / "config" / "default.yaml", ["stop.max_duration_s=1200"])
    res = orchestrator.run(RunPlan(s, tmp_path / "run"))
    assert res.exit_code == 0, res.error
    ran = json.loads((res.out_dir / "summary.json").read_text())

    def report(*flags):
        return subprocess.run([sys.executable, "-m", "laser_station.cli", "report",
                               str(res.bag_path), "--out", str(tmp_path / "rep"), *flags],
                              capture_output=True, text=True, cwd=ROOT, timeout=240)

    quiet, loud = report("--quiet"), report()
    assert quiet.returncode == 0 and loud.returncode == 0, quiet.stderr + loud.stderr
    assert quiet.stdout == "" and quiet.stderr == ""
    assert json.loads(loud.stdout[:loud.stdout.rindex("}") + 1])["sim_steps"] == ran["sim_steps"]
    again = json.loads((tmp_path / "rep" / "summary.json").read_text())
    assert again["sim_steps"] == ran["sim_steps"] and again["engagements"] == ran["engagements"]
    assert (tmp_path / "rep" / "altitude.png").exists()
    help_text = subprocess.run([sys.executable, "-m", "laser_station.cli", "report", "--help"],
                               capture_output=True, text=True, cwd=ROOT, timeout=60).stdout
    assert "--quiet" in help_text and "summary.json" in help_text  # a description, not bare


def test_the_readme_listener_hears_a_running_graph(tmp_path):
    """README, "Listen to a running graph": the id `run` prints, and the listener of
    examples/listen/ (started as the README says, without the venv on PATH) hears the states."""
    long = ["laser.coupling_N_per_W=0", "stop.max_duration_s=400000", "integrator.max_step_s=1"]
    run = subprocess.Popen(
        [sys.executable, "-m", "laser_station.cli", "run", str(ROOT / "config" / "default.yaml"),
         *sum((["--set", x] for x in long), []), "--out", str(tmp_path / "run"), "--no-record"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = run.stderr.readline()
        assert "ROS_DOMAIN_ID=" in first, first
        domain = first.split("ROS_DOMAIN_ID=")[1].split(",")[0]
        readme = (ROOT / "README.md").read_text()
        section = readme[readme.index("### Listen to a running graph"):]
        assert ".venv/bin/python examples/listen/listen.py DOMAIN_ID" in section
        snippet = section[section.index("```python\n") + 10:]
        snippet = snippet[:snippet.index("```")]
        env = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
        env["PATH"] = "/usr/bin:/bin"

        def hear(*cmd, lines=3):
            listener = subprocess.Popen([str(ROOT / ".venv" / "bin" / "python"), *cmd, domain],
                                        cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True)
            try:
                return [listener.stdout.readline() for _ in range(lines)]
            finally:
                listener.send_signal(signal.SIGINT)
                listener.communicate(timeout=60)

        heard = hear("examples/listen/listen.py")
        times = [int(h.split()[2]) for h in heard]
        assert all("|r| =" in h for h in heard) and times == sorted(times), heard
        radius_km = float(heard[0].split("|r| =")[1].split()[0])
        assert 6590.0 < radius_km < 6610.0  # the baseline's 6600 km orbit, laser off
        (tmp_path / "snippet.py").write_text(snippet)
        heard = hear(str(tmp_path / "snippet.py"))
        assert all("geometry_msgs.msg.Point(x=" in h for h in heard), heard
    finally:
        run.send_signal(signal.SIGINT)
        run.communicate(timeout=120)
    assert run.returncode == orchestrator.EXIT_INTERRUPTED
