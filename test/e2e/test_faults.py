"""Faults that must not lose a recording (issue 13; docs/reliability.md): a bag cut short is
read up to its cut and says so, a killed recorder leaves a readable bag and a summary, a
damaged file is one line, never a traceback; a tracker that breaks the contract, or stops, is
named in the run's one error line, not the laser that waits for it."""

import json
import os
from pathlib import Path
import re
import shutil
import signal
import sqlite3  # noqa: F401 - the sqlite3 storage must exist for its case
import subprocess
import sys
import time

import procs  # test/procs.py
import pytest

from laser_station.ros import bag, domain_lock, orchestrator, processes
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200"]
LONG = ["laser.coupling_N_per_W=0", "stop.max_duration_s=400000", "integrator.max_step_s=1"]
def _wait_stepping(proc, log: Path, timeout_s: float = 60.0) -> None:
    """Until the run's first step is answered (the propagator logs it)."""
    end = time.monotonic() + timeout_s
    while not (log.exists() and "first step answered" in log.read_text(errors="replace")):
        assert time.monotonic() < end and proc.poll() is None, "the run never stepped"
        time.sleep(0.1)


def report_cli(bag_dir: Path, out: Path):
    return subprocess.run([sys.executable, "-m", "laser_station.cli", "report", str(bag_dir),
                           "--out", str(out)], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path_factory.mktemp("whole") / "run", record_mode="all"))
    assert res.exit_code == 0, res.error
    return res


def _damaged(whole, tmp_path, keep_fraction=None, cut_bytes=None, drop_metadata=False):
    bag_dir = tmp_path / "bag"
    shutil.copytree(whole.bag_path, bag_dir)
    mcap = next(bag_dir.glob("*.mcap"))
    size = mcap.stat().st_size
    new = size - cut_bytes if cut_bytes else int(size * keep_fraction)
    with mcap.open("r+b") as fh:
        fh.truncate(new)
    if drop_metadata:
        (bag_dir / "metadata.yaml").unlink()
    return bag_dir


def test_a_bag_missing_its_footer_reads_whole_and_says_so(whole, tmp_path):
    bag_dir = _damaged(whole, tmp_path, cut_bytes=100)
    res = report_cli(bag_dir, tmp_path / "rep")
    assert res.returncode == 0, res.stderr
    assert "warning: the bag was not closed" in res.stderr
    got = json.loads((tmp_path / "rep" / "summary.json").read_text())
    want = json.loads((whole.out_dir / "summary.json").read_text())
    assert got["sim_steps"] == want["sim_steps"] and got["deorbit_time_s"] == want[
        "deorbit_time_s"]
    assert "not closed" in got["figures_note"]


def test_a_cut_bag_reads_with_the_runtime_requirements_alone(whole, tmp_path):
    """`report` of a bag cut short, in a Python that imports only what requirements.txt
    installs (test/runtime_only.py; the venv also has the test tools): the recovery read is
    the documented result and its one warning line, not ``No module named 'mcap'``."""
    bag_dir = _damaged(whole, tmp_path, cut_bytes=100)
    res = subprocess.run([sys.executable, str(ROOT / "test" / "runtime_only.py"), "report",
                          str(bag_dir), "--out", str(tmp_path / "rep")], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "laser-station: warning: the bag was not closed"), lines
    got = json.loads((tmp_path / "rep" / "summary.json").read_text())
    want = json.loads((whole.out_dir / "summary.json").read_text())
    assert got["sim_steps"] == want["sim_steps"] > 0
    assert got["deorbit_time_s"] == want["deorbit_time_s"]


@pytest.mark.parametrize("fraction", [0.5, 0.05, 0.0])
def test_a_bag_cut_anywhere_is_a_result_or_one_line(whole, tmp_path, fraction):
    bag_dir = _damaged(whole, tmp_path, keep_fraction=fraction, drop_metadata=True)
    res = report_cli(bag_dir, tmp_path / "rep")
    lines = res.stderr.strip().splitlines()
    assert "Traceback" not in res.stderr
    if res.returncode == 0:
        assert any("not closed" in x for x in lines)
        assert json.loads((tmp_path / "rep" / "summary.json").read_text())["sim_steps"] >= 0
    else:
        assert res.returncode == 1 and len(lines) == 1 and len(lines[0]) <= 300, lines


def test_a_closed_bag_with_a_hole_says_so_or_is_one_line(whole, tmp_path):
    """64 KiB zeroed a third of the way into a closed bag (issue 19: 27 of 63 steps read,
    "not de-orbited", exit 0, no warning, the run having de-orbited): a warning naming the
    hole with the run's own figures, or one line and exit 1; never a shorter campaign."""
    bag_dir = tmp_path / "bag"
    shutil.copytree(whole.bag_path, bag_dir)
    mcap = next(bag_dir.glob("*.mcap"))
    with mcap.open("r+b") as fh:
        fh.seek(mcap.stat().st_size // 3)
        fh.write(bytes(65536))
    res = report_cli(bag_dir, tmp_path / "rep")
    lines = res.stderr.strip().splitlines()
    assert "Traceback" not in res.stderr
    want = json.loads((whole.out_dir / "summary.json").read_text())
    if res.returncode == 0:
        assert any("warning: the bag has a hole" in x for x in lines), lines
        got = json.loads((tmp_path / "rep" / "summary.json").read_text())
        assert "hole" in got["figures_note"]
        assert got["deorbited"] == want["deorbited"] and got["sim_steps"] == want["sim_steps"]
    else:
        assert res.returncode == 1 and len(lines) == 1 and len(lines[0]) <= 300, lines
        assert "hole" in lines[0] or "damaged" in lines[0], lines


def test_a_damaged_sqlite3_bag_is_one_line(tmp_path):
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, tmp_path / "sq", storage="sqlite3"))
    assert res.exit_code == 0, res.error
    db = next(res.bag_path.glob("*.db3"))
    with db.open("r+b") as fh:
        fh.truncate(db.stat().st_size // 3)
    out = report_cli(res.bag_path, tmp_path / "rep")
    lines = out.stderr.strip().splitlines()
    assert "Traceback" not in out.stderr
    assert out.returncode in (0, 1) and (out.returncode == 0 or len(lines) == 1), lines


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_killed_recorder_leaves_a_readable_bag_and_a_summary(tmp_path, cli, storage):
    """sqlite3 too (issue 19: no summary, the bag a .db3 and its journal, unreadable): the
    recorder commits every second, `report` reads a bag without its metadata.yaml."""
    out = tmp_path / "k"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet", "--record", "all", "--storage", storage)
    _wait_stepping(proc, out / "logs" / "propagator.log")
    time.sleep(2.5)  # more than a flush interval: steps are on disk
    pids = json.loads((out / "pids.json").read_text())
    os.kill(pids["recorder"], signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1 and "recorder" in err, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is False and "recorder" in summary["error"], summary
    assert summary["sim_steps"] > 10
    assert "not closed" in summary["figures_note"]
    again = bag.result_from_bag(out / "bag")
    assert again.sim_steps == summary["sim_steps"]
    res = report_cli(out / "bag", tmp_path / "rep")
    assert res.returncode == 0 and "not closed" in res.stderr, res.stderr


def _launcher_of(pid: int) -> int:
    """The pid of the node launcher the run ``pid`` started."""
    end = time.monotonic() + 60.0
    while time.monotonic() < end:
        found = [c for c in procs.children(pid)
                 if b"laser_station.ros.processes" in procs.command_line(c)]
        if found:
            return found[0]
        time.sleep(0.05)
    raise AssertionError("no launcher")


def test_a_stopped_or_killed_launcher_ends_the_run_with_a_summary_of_the_bag(tmp_path, cli):
    """Issue 19: a SIGSTOPped launcher hung the orchestrator past 230 s after the run had
    de-orbited (no summary, the launcher left stopped); after a SIGKILLed launcher the
    summary said 290 steps and the bag 405 (its nodes recorded on after the figures were
    read). Now: the run ends, summary.json and the bag agree on the steps, nothing left."""
    for how, scenario in (("stop", SHORT), ("kill", LONG)):
        out = tmp_path / how
        proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in scenario), []), "--out",
                   str(out), "--quiet", "--record", "all")
        launcher = _launcher_of(proc.pid)
        _wait_stepping(proc, out / "logs" / "propagator.log")
        nodes = list(json.loads((out / "pids.json").read_text()).values())
        os.kill(launcher, signal.SIGSTOP if how == "stop" else signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
        assert "Traceback" not in err, err
        summary = json.loads((out / "summary.json").read_text())
        assert summary["sim_steps"] == bag.result_from_bag(out / "bag").sim_steps, how
        end = time.monotonic() + 10.0
        while any(procs.running(p) for p in [launcher, *nodes]) and time.monotonic() < end:
            time.sleep(0.1)
        assert not [p for p in [launcher, *nodes] if procs.running(p)], how


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (not yet reaped) counts as gone
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("composed", [False, True], ids=["separate", "composed"])
def test_nodes_end_with_a_sigkilled_orchestrator_and_the_bag_reads(tmp_path, cli, composed):
    out = tmp_path / "o"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet", "--record", "all",
               *(["--composed"] if composed else []))
    _wait_stepping(proc, out / "logs" / ("composed.log" if composed else "propagator.log"))
    time.sleep(1.5)
    pids = set(json.loads((out / "pids.json").read_text()).values())
    proc.kill()  # SIGKILL: no handler, no clean-up of its own
    proc.communicate(timeout=30)
    end = time.monotonic() + 20
    while any(_alive(p) for p in pids) and time.monotonic() < end:
        time.sleep(0.2)
    assert not [p for p in pids if _alive(p)], "nodes outlived their orchestrator"
    partial = bag.result_from_bag(out / "bag")
    assert partial.sim_steps > 10


def test_a_replace_command_ends_with_a_sigkilled_orchestrator(tmp_path, cli):
    """A --replace command need not watch its parent: it gets SIGTERM from the kernel when
    the orchestrator is gone (the parent-death signal), here a plain `sleep` that would have
    stayed 300 s, and the built-in nodes end beside it."""
    out = tmp_path / "r"
    proc = cli("run", str(DEFAULT), "--out", str(out), "--quiet", "--replace",
               "srp=sleep 300")
    end = time.monotonic() + 60
    while not (out / "pids.json").exists() and time.monotonic() < end:
        time.sleep(0.1)
    pids = json.loads((out / "pids.json").read_text())
    assert "srp" in pids and _alive(pids["srp"])
    with open(f"/proc/{pids['srp']}/cmdline", "rb") as fh:
        assert fh.read().split(b"\0")[0] == b"sleep"  # the stub became the command
    proc.kill()
    proc.communicate(timeout=30)
    end = time.monotonic() + 20
    while any(_alive(p) for p in pids.values()) and time.monotonic() < end:
        time.sleep(0.2)
    assert not [r for r, p in pids.items() if _alive(p)], "outlived their orchestrator"


def _holds_sigint(pid: int) -> bool:
    """The process's main thread blocks SIGINT (/proc/PID/status SigBlk)."""
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("SigBlk:"):
                return bool(int(line.split()[1], 16) >> (signal.SIGINT - 1) & 1)
    return False


def test_ctrl_c_while_the_command_starts_is_clean():
    """Ctrl-C 0-0.8 s into `run` (rclpy importing, starting) or `simulate`: it broke off
    inside the imports with a KeyboardInterrupt traceback, or with rclpy's "The C extension
    ... isn't present" (exit 1). Now `run` holds the signal back until the orchestrator
    catches it and stops (exit 130, nothing on stderr with --quiet); `simulate` says
    "interrupted" in one line (exit 130). The delays count from the moment the command holds
    the signals (its first statement): what runs before it is Python's own start-up, where a
    Ctrl-C is Python's KeyboardInterrupt (on a loaded machine that start-up alone took longer
    than 0.25 s, and the signal then came during `import logging`)."""
    for cmd, delays in ((["run", str(DEFAULT), "--quiet", "--no-record"], (0.0, 0.25, 0.5, 0.8)),
                        (["simulate", str(DEFAULT), "--quiet"], (0.0, 0.3, 0.6))):
        for delay in delays:
            p = subprocess.Popen([sys.executable, "-m", "laser_station.cli", *cmd], cwd=ROOT,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 env=dict(os.environ, PYTHONUNBUFFERED="1"))
            end = time.monotonic() + 60
            while not _holds_sigint(p.pid):
                assert p.poll() is None and time.monotonic() < end, (cmd[0], "never held")
                time.sleep(0.002)
            assert not procs.sigint_ignored(p.pid), "the command was started with SIGINT ignored"
            time.sleep(delay)
            p.send_signal(signal.SIGINT)
            _, err = p.communicate(timeout=60)
            where = (cmd[0], delay, err[-600:])
            assert "Traceback" not in err and "isn't present" not in err, where
            assert p.returncode == orchestrator.EXIT_INTERRUPTED, where
            assert len(err.strip().splitlines()) <= 1, where


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGHUP], ids=["ctrl-c-twice", "sighup"])
def test_double_ctrl_c_or_sighup_ends_cleanly_with_a_summary(tmp_path, cli, sig):
    out = tmp_path / "i"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet")
    _wait_stepping(proc, out / "logs" / "propagator.log")
    time.sleep(1.0)
    proc.send_signal(sig)
    if sig == signal.SIGINT:
        time.sleep(0.15)
        proc.send_signal(sig)  # the second within 0.3 s, while the nodes stop
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err, err
    assert proc.returncode == orchestrator.EXIT_INTERRUPTED, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["sim_steps"] > 10


@pytest.mark.parametrize("args, fragment, code", [
    (["run", "--replace", "../../../evil=true"], "role '../../../evil': expected a ROS name", 2),
    (["run", "--replace", "drag=python 'x"], "No closing quotation", 1),
    (["check-node", "tracker", "no_such_command_here {params}"], "cannot start", 1),
    (["check-node", "tracker", "n" * 400 + " {params}"], "cannot start", 1),
    (["check-node", "r" * 400, "true {params}"], "expected a ROS name", 2),
    (["check-node", "../evil", "true {params}"], "expected a ROS name", 2),
])
def test_bad_commands_and_roles_are_one_line(tmp_path, args, fragment, code):
    """A role that would write outside --out, an unclosed quote, a command that does not
    exist: one line, no traceback, nothing written outside the run's folder."""
    cmd = [sys.executable, "-m", "laser_station.cli", *args]
    if args[0] == "run":
        cmd[4:4] = [str(DEFAULT)]
        cmd += ["--out", str(tmp_path / "r"), "--quiet"]
    else:
        cmd += ["--scenario", str(DEFAULT)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=120)
    lines = res.stderr.strip().splitlines()
    assert "Traceback" not in res.stderr, res.stderr
    assert res.returncode == code and fragment in lines[-1] and len(lines[-1]) <= 300, lines
    assert not (tmp_path.parent / "evil.log").exists()


def test_a_space_and_a_quote_in_the_out_path_reach_the_node_whole(tmp_path):
    """{params} in a --replace command is one argument however the path is spelt."""
    out = tmp_path / "it's a run"
    node = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_force_node.py'} zero srp/force"
    # The node starts only if its first argument is the parameter file, whole.
    cmd = f"sh -c 'test -f \"$0\" && exec {node}' {{params}}"
    s = load_scenario(DEFAULT, SHORT)
    res = orchestrator.run(RunPlan(s, out, record=False,
                                   replace={"srp": cmd}, extra_force_topics=["srp/force"]))
    assert res.exit_code == 0, res.error


def test_a_reused_out_folder_is_refused_and_the_earlier_run_kept(whole):
    before = (whole.out_dir / "summary.json").read_bytes()
    with pytest.raises(orchestrator.RunError, match="holds an earlier run"):
        orchestrator.run(RunPlan(load_scenario(DEFAULT, SHORT), whole.out_dir))
    res = subprocess.run([sys.executable, "-m", "laser_station.cli", "run", str(DEFAULT),
                          "--out", str(whole.out_dir), "--quiet"], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "holds an earlier run" in lines[0], lines
    assert (whole.out_dir / "summary.json").read_bytes() == before


# --- a tracker that breaks the contract, or stops -------------------------------------------

BAD_TRACKER = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_tracker_node.py'}"
SMALL = ["--set", "stop.max_duration_s=600"]  # the first pass is at about 560 s


def _error_line(err: str) -> str:
    """The run's one error line (a warning about the partial figures may follow it)."""
    lines = [x for x in err.splitlines() if x.startswith("laser-station: error: ")]
    assert len(lines) == 1 and len(lines[0]) <= 300 and "Traceback" not in err, err
    return lines[0]


BAD_TRACKS = [
    ("inf", "non-finite line of sight pose.pose.position = (inf, 0, 0) m"),
    ("frame", "header.frame_id 'map', expected 'eci'"),
    ("late", "header.stamp 1 ns is no debris/state's stamp (the step's state is stamped 0 ns): "
             "copy the state's stamp"),
    ("early", "header.stamp -1 ns is no debris/state's stamp (the step's state is stamped 0 "
              "ns)"),
]


@pytest.fixture(scope="module")
def bad_track_runs(tmp_path_factory):
    """The runs of BAD_TRACKS, all at once (one after the other they took about 27 s):
    mode -> (its folder, exit status, stderr)."""
    root = tmp_path_factory.mktemp("bad_tracks")
    procs = {mode: subprocess.Popen(
        [sys.executable, "-m", "laser_station.cli", "run", str(DEFAULT), *SMALL, "--replace",
         f"tracker={BAD_TRACKER} {mode}", "--out", str(root / mode), "--quiet"], cwd=ROOT,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for mode, _ in BAD_TRACKS}
    done = {}
    try:
        for mode, p in procs.items():
            _, err = p.communicate(timeout=180)
            done[mode] = (root / mode, p.returncode, err)
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                p.communicate(timeout=30)
    return done


@pytest.mark.parametrize("mode, problem", BAD_TRACKS)
def test_a_bad_track_stops_the_run_at_once_naming_the_tracker(bad_track_runs, mode, problem):
    """The laser node refuses the first bad track (exit 3): the run's error line names the
    topic, the tracker, the field and the value; the propagator never times out on /laser."""
    out, code, err = bad_track_runs[mode]
    assert code == orchestrator.EXIT_FAILED, err
    line = _error_line(err)
    assert line.startswith("laser-station: error: node laser exited with status 3 during the "
                           "run: "), line
    assert f"refused a message on /tracker/track from /bad_tracker: {problem}" in line, line
    assert "no answer to step" not in (out / "logs" / "propagator.log").read_text()


def test_a_stopped_tracker_is_named_not_the_laser(tmp_path, cli, silence):
    """SIGSTOP: the tracker is alive but silent; the laser waits for its track. The
    propagator's timeout names the tracker first, with the stamp it never sent."""
    out = tmp_path / "stopped"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet")
    _wait_stepping(proc, out / "logs" / "propagator.log")
    time.sleep(1.0)
    pids = json.loads((out / "pids.json").read_text())
    named_s, _, err = silence(proc, pids["tracker"], out / "logs" / "propagator.log")
    assert named_s is not None and named_s < 15.0  # answer_timeout_s 5 s, and room for load
    assert proc.returncode == orchestrator.EXIT_FAILED, err
    line = _error_line(err)
    assert "node propagator exited with status 1" in line, line
    assert "s within 5 s: no track stamped " in line, line
    assert " ns on tracker/track (publisher: /tracker; the last stamped " in line, line
    assert "which laser/force (publisher: /laser) waits for" in line, line


def test_a_slow_but_healthy_tracker_fails_nothing(tmp_path):
    """A tracker 3.5 s late with one step (resent meanwhile, within answer_timeout_s): the run
    ends normally, nobody blamed."""
    s = load_scenario(DEFAULT, ["stop.max_duration_s=600"])
    res = orchestrator.run(RunPlan(s, tmp_path / "slow", record=False,
                                   replace={"tracker": f"{BAD_TRACKER} slow"}))
    assert res.exit_code == 0, res.error
    assert res.result.sim_steps > 3 and not res.result.interrupted
    log = (res.out_dir / "logs" / "propagator.log").read_text()
    assert "resending step" in log  # it was slow


def test_a_domain_id_held_by_another_run_is_refused_and_its_lock_removed(tmp_path, cli,
                                                                          free_domain_id):
    """`run --domain-id N` (and `check-node`) while another run holds N: one line naming the
    id and the holder's pid, exit 2, nothing started or written; the holder's lock file is
    gone once it ends."""
    d = free_domain_id()
    first = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out",
                str(tmp_path / "first"), "--domain-id", str(d), "--quiet")
    _wait_stepping(first, tmp_path / "first" / "logs" / "propagator.log")
    lock = domain_lock.LOCK_DIR / f"{d}.lock"
    assert lock.read_text() == f"{first.pid}\n"
    for args in (["run", str(DEFAULT), "--out", str(tmp_path / "second"), "--quiet"],
                 ["check-node", "drag", "--scenario", str(DEFAULT)]):
        res = subprocess.run([sys.executable, "-m", "laser_station.cli", *args, "--domain-id",
                              str(d)], capture_output=True, text=True, cwd=ROOT, timeout=120)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and len(lines[0]) <= 300, lines
        assert f"ROS domain id {d} is held by another laser_station run" in lines[0], lines
        assert f"(pid {first.pid})" in lines[0], lines
    assert not (tmp_path / "second").exists()
    # Without --out the folder made for the run (runs/<time>-run) is taken away again.
    (tmp_path / "cwd").mkdir()
    res = subprocess.run([sys.executable, "-m", "laser_station.cli", "run", str(DEFAULT),
                          "--quiet", "--domain-id", str(d)], capture_output=True, text=True,
                         cwd=tmp_path / "cwd", timeout=120,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 2 and "is held by another" in res.stderr, res.stderr
    assert _files(tmp_path / "cwd") == [], _files(tmp_path / "cwd")
    assert first.poll() is None  # the holder runs on, untouched
    first.send_signal(signal.SIGINT)
    _, err = first.communicate(timeout=60)
    assert first.returncode == orchestrator.EXIT_INTERRUPTED, err
    assert not lock.exists()


def _bare_env(tmp_path) -> dict:
    """An environment without ROS_LOG_DIR, with a HOME and a TMPDIR of the test's own."""
    env = dict(os.environ, HOME=str(tmp_path / "home"), TMPDIR=str(tmp_path / "tmp"))
    env.pop("ROS_LOG_DIR", None)
    for key in ("home", "tmp"):
        (tmp_path / key).mkdir()
    return env


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_run_and_a_check_write_nothing_under_home_ros_and_leave_no_folder(tmp_path):
    """ROS_LOG_DIR unset: rcl's log files of every node, of the orchestrator's own monitor and
    of check-node's harness go to the run's (the check's) folder, none to ~/.ros/log; the
    check's temporary folder is removed at its end."""
    env = _bare_env(tmp_path)
    res = subprocess.run([sys.executable, "-m", "laser_station.cli", "run", str(DEFAULT),
                          *sum((["--set", x] for x in SHORT), []), "--out",
                          str(tmp_path / "r"), "--quiet",
                          "--no-record"], env=env, capture_output=True, text=True, cwd=ROOT,
                         timeout=180)
    assert res.returncode == 0, res.stderr
    assert list((tmp_path / "r" / "logs" / "ros").glob("python_*.log"))  # the monitor's own
    res = subprocess.run([sys.executable, "-m", "laser_station.cli", "check-node", "drag"],
                         env=env, capture_output=True, text=True, cwd=ROOT, timeout=180)
    assert res.returncode == 0, res.stdout + res.stderr
    assert not (tmp_path / "home" / ".ros").exists(), _files(tmp_path / "home" / ".ros")
    assert _files(tmp_path / "tmp") == []


@pytest.mark.parametrize("how", ["a command that fails", "ctrl-c"])
def test_check_node_removes_its_folder_on_error_and_ctrl_c(tmp_path, cli, how):
    env = _bare_env(tmp_path)
    if how == "ctrl-c":
        proc = cli("check-node", "drag", "sleep 300", env=env)
        end = time.monotonic() + 60
        while not list((tmp_path / "tmp").glob("laser_station_check_*/drag.log")):
            assert time.monotonic() < end and proc.poll() is None
            time.sleep(0.1)
        time.sleep(1.0)  # the harness waits for the node to join
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 130 and "Traceback" not in err, err
        assert err.strip().splitlines() == ["laser-station: check-node drag: interrupted"], err
    else:
        proc = cli("check-node", "drag", f"{sys.executable} -c 'raise SystemExit(4)'",
                   env=env)
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 1 and "exited with status 4" in out, out + err
    assert _files(tmp_path / "tmp") == []
    assert not (tmp_path / "home" / ".ros").exists(), _files(tmp_path / "home" / ".ros")


#: Fast DDS's shared-memory files (ports, their semaphores, data-sharing segments).
SHM_PREFIXES = ("fastrtps_", "sem.fastrtps_", "fast_datasharing", "sem.fast_datasharing")


def _shm_files() -> set:
    shm = Path("/dev/shm")
    return {p.name for p in shm.iterdir() if p.name.startswith(SHM_PREFIXES)} \
        if shm.is_dir() else set()


def test_a_run_with_a_killed_node_leaves_no_shared_memory_behind(tmp_path, cli):
    """No Fast DDS shared-memory file appears in /dev/shm while a run steps, nor stays after
    one of its nodes is SIGKILLed (files that were there before are not counted)."""
    before = _shm_files()
    out = tmp_path / "shm"
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out", str(out),
               "--quiet")
    _wait_stepping(proc, out / "logs" / "propagator.log")
    assert _shm_files() - before == set()
    os.kill(json.loads((out / "pids.json").read_text())["tracker"], signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1 and "tracker" in err, err
    assert _shm_files() - before == set()


INTRUDER = """
import rclpy
from nav_msgs.msg import Odometry
rclpy.init()
node = rclpy.create_node("intruder")
node.create_publisher(Odometry, "debris/state", 10)
print("up", flush=True)
rclpy.spin(node)
"""


def test_a_second_graph_on_the_domain_is_named_and_the_run_stopped(tmp_path, cli,
                                                                   free_domain_id):
    """A node that holds no lock (another host's graph, say) publishes debris/state on the
    domain: the run stops within seconds of discovering it (the propagator refuses to step,
    the orchestrator and the recorder refuse as well), one line naming it, exit 1."""
    d = free_domain_id()
    script = tmp_path / "intruder.py"
    script.write_text(INTRUDER)
    intruder = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True,
                                env=processes.node_env(d, tmp_path / "ros"))
    try:
        assert intruder.stdout.readline().strip() == "up"
        out = tmp_path / "r"
        t0 = time.monotonic()
        proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in LONG), []), "--out",
                   str(out), "--domain-id", str(d), "--quiet")
        _, err = proc.communicate(timeout=90)
        assert time.monotonic() - t0 < 30.0
    finally:
        intruder.kill()
        intruder.communicate()
    # The error is the last line (a warning about the figures of a run cut short, when it
    # had stepped before the intruder was seen, comes before it).
    line = err.strip().splitlines()[-1]
    assert proc.returncode == 1 and line.startswith("laser-station: error: "), err
    assert len(line) <= 300 and "/intruder" in line and f"ROS domain {d}" in line, err
    if (out / "summary.json").exists():  # none if it stopped before the bag's first step
        summary = json.loads((out / "summary.json").read_text())
        assert summary["interrupted"] is False and "/intruder" in summary["error"], summary


def test_a_cold_numba_cache_only_slows_the_start(tmp_path, cli):
    """Every kernel compiled anew (an empty NUMBA_CACHE_DIR: about 11 s of CPU before the
    nodes exist): the run completes, exit 0; the silence watchdog counts from the connection.

    And every kernel is compiled before the nodes join (issue 19: seven compiled 0.2-6.8 s
    after stepping began): numba writes a kernel's index (.nbi) and data (.nbc) into the
    cache as it compiles it, so no file of the cache, of any of the run's processes, may be
    newer than the propagator's 'graph connected; stepping' line, which is logged once every
    node is on the graph, before the first step. Both are the system clock (the file's a
    coarse one, at most a tick behind: never later); a compile takes far longer than a tick."""
    cache = tmp_path / "numba"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
               RCUTILS_CONSOLE_OUTPUT_FORMAT="[{severity}] [{time}] [{name}]: {message}")
    proc = cli("run", str(DEFAULT), *sum((["--set", x] for x in SHORT), []), "--out",
               str(tmp_path / "cold"), "--quiet",
               "--no-record", env=env)
    _, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err
    assert json.loads((tmp_path / "cold" / "summary.json").read_text())["deorbited"] is True
    log = (tmp_path / "cold" / "logs" / "propagator.log").read_text(errors="replace")
    joined = re.search(r"\[(\d+\.\d+)\] \[propagator\]: graph connected; stepping", log)
    assert joined and "first step answered" in log, log
    written = {f.name: f.stat().st_mtime for f in cache.rglob("*") if f.suffix in (".nbi", ".nbc")}
    assert any(n.endswith(".nbi") for n in written)  # it did compile into the empty cache
    late = {n: round(t - float(joined[1]), 3)
            for n, t in sorted(written.items(), key=lambda kv: kv[1]) if t > float(joined[1])}
    assert not late, f"compiled after the nodes joined (seconds after): {late}"


def test_a_role_that_never_answers_is_named_not_taken_for_silence(tmp_path, cli):
    """An extra force node that never starts (`--replace srp="sleep 300"`), a missing
    `--external foo`, and an extra force node on the graph that never answers: each run ends
    with one line naming the role or node and its topic, exit 1, within a bounded time
    (--connect-timeout, 12 s here, 60 s by default, for the connection and for the first
    step's answers, start-up; a later step's answer gets 5 s), never 'fell silent'. The three
    run at once."""
    mute = f"{sys.executable} {ROOT / 'test' / 'e2e' / 'bad_force_node.py'} mute srp/force"
    wait = ["--connect-timeout", "12"]
    cases = {"sleep": (["--replace", "srp=sleep 300", *wait],
                       "graph not connected after 12 s: no srp (srp/force)", 11.0, 45.0),
             "external": (["--external", "foo", *wait],
                          "graph not connected after 12 s: no foo (foo/force)", 11.0, 45.0),
             "mute": (["--replace", f"srp={mute}", *wait], "srp/force (publisher: /mute_force)",
                      11.0, 45.0)}
    procs, t0 = {}, time.monotonic()
    for name, (args, _, _, _) in cases.items():
        procs[name] = cli("run", str(DEFAULT), *sum((["--set", x] for x in SHORT), []),
                          "--out", str(tmp_path / name), "--quiet", "--no-record", *args)
    ended = {}
    while len(ended) < len(procs):
        for name, p in procs.items():
            if name not in ended and p.poll() is not None:
                ended[name] = time.monotonic() - t0
        assert time.monotonic() - t0 < 120.0, ended
        time.sleep(0.2)
    for name, p in procs.items():
        _, err = p.communicate()
        lines = err.strip().splitlines()
        _, fragment, least_s, most_s = cases[name]
        assert p.returncode == 1 and len(lines) == 1 and len(lines[0]) <= 300, (name, lines)
        assert fragment in lines[0] and "fell silent" not in lines[0], (name, lines)
        assert least_s < ended[name] < most_s, (name, ended[name], lines)
