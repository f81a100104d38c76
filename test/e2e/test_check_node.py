"""`laser-station check-node`: the built-in nodes and the examples conform, broken nodes do not."""

from pathlib import Path
import subprocess
import sys

import pytest

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable
EXAMPLES = {
    "tracker": f"{PY} {ROOT}/examples/noisy_tracker/noisy_tracker.py --ros-args --params-file "
               "{params}",
    "laser": f"{PY} {ROOT}/examples/phipps_laser/phipps_laser.py --ros-args --params-file "
             "{params}",
    "srp": f"{PY} {ROOT}/examples/srp_force/srp_force.py --ros-args --params-file "
           "{params}",
}
BAD = f"{PY} {ROOT}/test/e2e/bad_force_node.py"
BAD_TRACKER = f"{PY} {ROOT}/test/e2e/bad_tracker_node.py"


# The Phipps example is the core pulsed laser with another coupling law: it needs pulsed.
NEEDS = {EXAMPLES["laser"]: ["--set", "laser.model=pulsed"]}
NETWORK = ["--scenario", str(ROOT / "config" / "examples" / "network.yaml")]


def _start(role, command):
    """check-node without --domain-id: it claims a free one, as `laser-station run` does."""
    args = [PY, "-m", "laser_station.cli", "check-node", role]
    if command:
        args += [command, *NEEDS.get(command, [])]
    if "/" in role:  # a station of the example network, checked in that station's view
        args += NETWORK
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT)


CONFORMING = [("tracker", None), ("laser", None), ("drag", None),
              ("tracker", EXAMPLES["tracker"]), ("laser", EXAMPLES["laser"]),
              ("srp", EXAMPLES["srp"]),
              # Issue 19: a network station's node (a FileNotFoundError on its log path).
              ("metsahovi/tracker", None), ("potsdam/laser", None)]
BROKEN = [("drag", f"{BAD} nan"), ("drag", f"{BAD} frame"), ("tracker", f"{BAD_TRACKER} nan"),
          ("tracker", f"{BAD_TRACKER} inf"), ("tracker", f"{BAD_TRACKER} frame")]


@pytest.fixture(scope="module")
def checked():
    """Every check of this module's tables, run at once (each one spends most of its seven
    seconds waiting on the graph; one after the other they took about 80 s): (role, command)
    -> the finished process."""
    procs = {case: _start(*case) for case in CONFORMING + BROKEN}
    done = {}
    try:
        for case, p in procs.items():
            out, err = p.communicate(timeout=180)
            done[case] = subprocess.CompletedProcess(p.args, p.returncode, out, err)
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.communicate()
    return done


@pytest.mark.parametrize("role, command", CONFORMING)
def test_conforms(role, command, checked):
    proc = checked[(role, command)]
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == f"{role}: conforms"


@pytest.mark.parametrize("mode, fragment", [("nan", "non-finite force"),
                                            ("frame", "frame_id 'map'")])
def test_broken_node_does_not_conform(mode, fragment, checked):
    proc = checked[("drag", f"{BAD} {mode}")]
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert fragment in proc.stdout and "violation: drag/force" in proc.stdout, proc.stdout
    assert "contract violation(s)" in proc.stdout.splitlines()[-1]


@pytest.mark.parametrize("mode, fragment", [
    ("nan", "a non-finite (NaN) line of sight at every one of the 8 steps well above epsilon"),
    ("inf", "non-finite line of sight pose.pose.position = (inf, 0, 0) m"),
    ("frame", "frame_id 'map', expected 'eci'")])
def test_broken_tracker_does_not_conform(mode, fragment, checked):
    """Always NaN (no track even at culmination), an infinite line of sight, frame "map"."""
    proc = checked[("tracker", f"{BAD_TRACKER} {mode}")]
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert fragment in proc.stdout and "violation: tracker/track" in proc.stdout, proc.stdout
    assert "tracker: " in proc.stdout.splitlines()[-1] and "contract violation(s)" in \
        proc.stdout.splitlines()[-1]


def _mute_drag(name: str, then: str) -> str:
    """A drag node's command: endpoints on drag/force and debris/state, no answer ever; then
    ``then`` (Python, lines after the node ``n`` is made)."""
    return (f"{PY} -c \"import rclpy, sys, time; from geometry_msgs.msg import WrenchStamped; "
            f"from nav_msgs.msg import Odometry; rclpy.init(); n = rclpy.create_node('{name}'); "
            "n.create_publisher(WrenchStamped, 'drag/force', 10); "
            "n.create_subscription(Odometry, 'debris/state', lambda m: None, 10)\n"
            f"{then}\"")


def test_silent_node_misses_steps():
    """A node that publishes the topic but never answers: every step is missed."""
    silent = _mute_drag("mute", "rclpy.spin(n)")
    proc = subprocess.run([PY, "-m", "laser_station.cli", "check-node", "drag", silent,
                           "--timeout", "1"],
                          capture_output=True, text=True, cwd=ROOT, timeout=180)
    assert proc.returncode == 1
    assert "no answer within 1 s (a missed step)" in proc.stdout, proc.stdout


def test_node_that_joins_then_refuses_is_said_once():
    """A node that shows its endpoints, then exits 1 before answering (a plug-in that refuses
    its scenario once built; on a loaded machine the Phipps example does this for seconds):
    one line, the same as for a node that exits before joining, and no missed steps for
    the steps it was no longer there to answer (check-node stopped sending at its exit)."""
    refusing = _mute_drag("refusing", "end = time.monotonic() + 3.0\n"
                          "while time.monotonic() < end: rclpy.spin_once(n, timeout_sec=0.05)\n"
                          "sys.exit('refusing: no scenario of mine')")
    proc = subprocess.run([PY, "-m", "laser_station.cli", "check-node", "drag", refusing,
                           "--timeout", "20"],
                          capture_output=True, text=True, cwd=ROOT, timeout=180)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stdout.splitlines() == [
        "violation: the node exited with status 1 before it answered a step",
        "drag: 1 contract violation(s)"], proc.stdout
    assert "refusing: no scenario of mine" in proc.stderr
