"""A built-in node started by hand (``laser-station node ROLE``) for ``run --external ROLE``
ends by itself, with status 0, when its run ends (issue 18): it sees the run's propagator leave
the graph (docs/distributed.md)."""

import json
from pathlib import Path
import subprocess
import time

import pytest

from laser_station.ros import domain_lock

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
SHORT = ["--set", "stop.max_duration_s=900"]  # about 40 steps: a few seconds of graph
#: After its run: the propagator leaves at once, the node looks every 0.25 s and waits 0.5 s
#: (base.RunWatch); the rest is room for a loaded machine.
NODE_EXIT_S = 30.0


def _free_id() -> int:
    """A domain id no run on this machine holds now (claimed and released: the run claims it
    again, and the node started by hand takes no lock)."""
    d, lock = domain_lock.claim_domain_id()
    lock.close()
    return d


def test_a_node_started_by_hand_ends_with_its_run(tmp_path, cli):
    domain_id = _free_id()
    node = cli("node", "tracker", str(DEFAULT), *SHORT, "--domain-id", str(domain_id),
               "--out", str(tmp_path / "node"))
    time.sleep(3.0)  # before any run: nothing to end with
    assert node.poll() is None, node.communicate()[1]
    run = cli("run", str(DEFAULT), *SHORT, "--domain-id", str(domain_id),
              "--external", "tracker", "--out", str(tmp_path / "run"), "--quiet")
    _, run_err = run.communicate(timeout=240)
    assert run.returncode == 0, run_err
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["sim_steps"] > 10  # the hand-started tracker answered every step
    try:
        _, node_err = node.communicate(timeout=NODE_EXIT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the tracker started by hand still runs {NODE_EXIT_S:g} s after its run")
    assert node.returncode == 0, node_err
    assert "the run's propagator has left the graph" in node_err, node_err
