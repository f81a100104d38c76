"""A node's ``SystemExit`` in spin_node, as Python's own exit treats it (issue 18): a message
is printed on stderr as one line and the status is 1; an integer is the status; none is 0.
(``SystemExit("...")`` from a plug-in's constructor ended in ``ValueError: invalid literal for
int()``.)"""

import os
import subprocess
import sys

import pytest

from laser_station.ros import domain_lock, transport
from laser_station.ros.nodes.base import exit_code_of

# A node process on spin_node whose constructor, or first timer callback, raises
# SystemExit(argv[2]) (a Python literal).
NODE = """
import ast, sys
from laser_station.ros.nodes.base import ScenarioNode, exit_process, spin_node
where, code = sys.argv[1], ast.literal_eval(sys.argv[2])

class Refusing(ScenarioNode):
    KERNELS = False

    def __init__(self):
        super().__init__("refusing")
        if where == "init":
            raise SystemExit(code)
        self.create_timer(0.05, self.tick)

    def tick(self):
        raise SystemExit(code)

exit_process(spin_node(Refusing, ["refusing"]))
"""

REFUSAL = "refusing: laser.model = 'intensity'; expected 'pulsed'"


@pytest.mark.parametrize("code, status, stderr", [
    (REFUSAL, 1, REFUSAL + "\n"),
    ("first line\n  second line", 1, "first line second line\n"),
    (3, 3, ""),
    (0, 0, ""),
    (None, 0, ""),
    (False, 0, ""),
])
def test_exit_code_of(code, status, stderr, capsys):
    assert exit_code_of(SystemExit(code)) == status
    assert capsys.readouterr().err == stderr


@pytest.fixture(scope="module")
def ended(tmp_path_factory):
    """Each case's node process, all run at once on a domain id of their own: (where, code)
    -> the finished process."""
    domain_id, lock = domain_lock.claim_domain_id()
    env = transport.localhost_env(dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
                                       ROS_LOG_DIR=str(tmp_path_factory.mktemp("ros"))))
    cases = [("init", repr(REFUSAL)), ("callback", repr(REFUSAL)), ("init", "3"),
             ("callback", "4"), ("init", "None")]
    try:
        procs = {c: subprocess.Popen([sys.executable, "-c", NODE, *c], env=env, text=True,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE)
                 for c in cases}
        done = {}
        for c, p in procs.items():
            try:
                out, err = p.communicate(timeout=120)
            except subprocess.TimeoutExpired:
                p.kill()
                out, err = p.communicate()
            done[c] = subprocess.CompletedProcess(p.args, p.returncode, out, err)
        return done
    finally:
        lock.close()


def test_a_refusal_at_the_start_is_one_line_on_stderr_and_status_1(ended):
    proc = ended[("init", repr(REFUSAL))]
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.splitlines() == [REFUSAL]  # no traceback, no "invalid literal"
    assert proc.stdout == ""


def test_a_message_from_a_callback_ends_stderr_and_is_status_1(ended):
    # rclpy's executor logs an exception in a callback (FATAL, with its place) before it
    # passes it on; the message is then the last line.
    proc = ended[("callback", repr(REFUSAL))]
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.splitlines()[-1] == REFUSAL
    assert "invalid literal" not in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("where, code, status", [("init", "3", 3), ("callback", "4", 4),
                                                 ("init", "None", 0)])
def test_an_integer_is_the_status(where, code, status, ended):
    proc = ended[(where, code)]
    assert proc.returncode == status, proc.stderr
    if where == "init":
        assert proc.stderr == ""
