"""A run spread over two "hosts": network namespaces joined by a veth pair (root only).

Host A runs `laser-station run --external tracker --external laser` (the orchestrator, the
propagator, the drag model and the recorder); host B runs `laser-station node tracker` and
`laser-station node laser`. The subnet 10.213.X.0/24 exists only inside the two namespaces this
test creates; nothing is sent anywhere else. The namespaces (and every process in them) are
removed at teardown, also when a test fails.
"""

import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import pytest

from laser_station.scenario import load_scenario
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200"]
CLI = [sys.executable, "-m", "laser_station.cli"]
_PID = os.getpid()
SUBNET = f"10.213.{20 + _PID % 200}"

pytestmark = [
    pytest.mark.e2e,
    pytest.mark.skipif(os.geteuid() != 0, reason="needs root: creates network namespaces"),
    pytest.mark.skipif(shutil.which("ip") is None, reason="needs iproute2 (ip netns)"),
]


def sh(*args, check=True):
    return subprocess.run(args, check=check, capture_output=True, text=True, timeout=30)


@pytest.fixture
def hosts():
    """Two namespaces A (SUBNET.1) and B (SUBNET.2) on a veth pair; removed at teardown."""
    ns = {"a": f"lsA{_PID}", "b": f"lsB{_PID}"}
    dev = {"a": f"lsa{_PID % 100000}", "b": f"lsb{_PID % 100000}"}
    ip = {"a": f"{SUBNET}.1", "b": f"{SUBNET}.2"}
    try:
        for k in ns:
            sh("ip", "netns", "add", ns[k])
        sh("ip", "link", "add", dev["a"], "type", "veth", "peer", "name", dev["b"])
        for k in ns:
            sh("ip", "link", "set", dev[k], "netns", ns[k])
            sh("ip", "-n", ns[k], "addr", "add", f"{ip[k]}/24", "dev", dev[k])
            sh("ip", "-n", ns[k], "link", "set", "lo", "up")
            sh("ip", "-n", ns[k], "link", "set", dev[k], "up")
            # Multicast (DDS discovery) leaves through the veth: the namespace has no default
            # route.
            sh("ip", "-n", ns[k], "route", "add", "224.0.0.0/4", "dev", dev[k])
        yield {"ns": ns, "ip": ip}
    finally:
        for name in ns.values():
            pids = sh("ip", "netns", "pids", name, check=False).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            sh("ip", "netns", "del", name, check=False)


def in_ns(ns, cmd, env, log):
    return subprocess.Popen(["ip", "netns", "exec", ns, *cmd], env=env, cwd=ROOT,
                            stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)


def host_env(tmp_path, peers=None):
    env = dict(os.environ)
    env["ROS_LOG_DIR"] = str(tmp_path / "roslog")
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)  # the default: SUBNET
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)  # nothing of a one-host run's profile
    env.pop("ROS_STATIC_PEERS", None)
    if peers:
        env["ROS_STATIC_PEERS"] = ";".join(peers)
    return env


def sets():
    return sum((["--set", x] for x in SHORT), [])


def start_remote(hosts, tmp_path, env, domain_id, roles=("tracker", "laser")):
    procs = []
    for role in roles:
        with open(tmp_path / f"b_{role}.log", "w") as log:
            procs.append(in_ns(hosts["ns"]["b"], [*CLI, "node", role, str(DEFAULT), *sets(),
                                                  "--domain-id", str(domain_id), "--out",
                                                  str(tmp_path / f"b_{role}")], env, log))
    return procs


def stop(procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def distributed_run(hosts, tmp_path, domain_id, peers=None):
    env = host_env(tmp_path, peers)
    remote = start_remote(hosts, tmp_path, env, domain_id)
    try:
        out = tmp_path / "a_run"
        with open(tmp_path / "a_run.log", "w") as log:
            run = in_ns(hosts["ns"]["a"], [*CLI, "run", str(DEFAULT), *sets(), "--external",
                                           "tracker", "--external", "laser", "--domain-id",
                                           str(domain_id), "--out", str(out), "--quiet"],
                        env, log)
            code = run.wait(timeout=150)
        text = (tmp_path / "a_run.log").read_text()
        assert code == 0, text + "".join((tmp_path / f"b_{r}.log").read_text()
                                         for r in ("tracker", "laser"))
        return json.loads((out / "summary.json").read_text())
    finally:
        stop(remote)


def assert_single_host_summary(summary):
    # test_graph.py holds a single-host `run` to `simulate` to 1e-9 relative.
    sim = engine.simulate(load_scenario(DEFAULT, SHORT), record=False)
    assert summary["engagements"] == sim.engagements == 1
    assert summary["sim_steps"] == sim.sim_steps
    assert summary["deorbited"] is True
    assert summary["deorbit_time_s"] == pytest.approx(sim.deorbit_time_s, rel=1e-9)
    assert summary["delta_v_laser_m_s"] == pytest.approx(sim.delta_v_laser_m_s, rel=1e-9)
    assert summary["final_perigee_altitude_km"] == pytest.approx(
        sim.final_perigee_altitude_km, rel=1e-9)


PROBE = """
import sys, time, rclpy
rclpy.init(domain_id=int(sys.argv[1]))
node = rclpy.create_node("probe")
end = time.monotonic() + float(sys.argv[2])
while time.monotonic() < end and node.count_publishers("tracker/track") == 0:
    rclpy.spin_once(node, timeout_sec=0.1)
print(node.count_publishers("tracker/track"))
"""


def seen_from_a(hosts, tmp_path, domain_id, peers, wait_s):
    """Whether host A discovers a tracker started on host B within ``wait_s``."""
    env = host_env(tmp_path, peers)
    remote = start_remote(hosts, tmp_path, env, domain_id, roles=("tracker",))
    try:
        proc = subprocess.run(["ip", "netns", "exec", hosts["ns"]["a"], sys.executable, "-c",
                               PROBE, str(domain_id), str(wait_s)], env=env,
                              capture_output=True, text=True, timeout=wait_s + 60)
        assert proc.returncode == 0, proc.stderr
        return int(proc.stdout.strip().splitlines()[-1]) > 0
    finally:
        stop(remote)


def test_two_hosts_give_the_single_host_summary(hosts, tmp_path, free_domain_id):
    """Multicast discovery (the default) across the veth pair."""
    assert_single_host_summary(distributed_run(hosts, tmp_path, free_domain_id()))


@pytest.mark.skipif(shutil.which("iptables-legacy") is None,
                    reason="needs iptables-legacy (Debian: apt-get install iptables)")
def test_static_peers_work_without_multicast(hosts, tmp_path, free_domain_id):
    for ns in hosts["ns"].values():
        sh("ip", "netns", "exec", ns, "iptables-legacy", "-A", "OUTPUT", "-d", "224.0.0.0/4",
           "-j", "DROP")
    peers = [hosts["ip"]["a"], hosts["ip"]["b"]]
    # The control: with multicast blocked and no peers, the hosts do not find each other.
    t0 = time.monotonic()
    assert not seen_from_a(hosts, tmp_path, free_domain_id(), None, wait_s=10.0)
    assert time.monotonic() - t0 < 80.0
    # The documented setting: the same ROS_STATIC_PEERS list on both hosts.
    assert_single_host_summary(distributed_run(hosts, tmp_path, free_domain_id(), peers))
