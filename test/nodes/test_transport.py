"""The transport of a run's processes (laser_station.ros.transport): UDP, no shared memory.

Fast DDS's shared-memory ports are shared by every participant on the machine; one left half
made by a killed process wedges every later participant that opens it (CI, stop 14). The
processes of a run must therefore never map one, and still find each other on one host.
"""

import os
from pathlib import Path
import subprocess
import sys
import xml.etree.ElementTree as ET

from laser_station.ros import domain_lock, processes, transport

PROBE = """
import sys, time, rclpy
from std_msgs.msg import String
from laser_station.ros import transport
rclpy.init(domain_id=int(sys.argv[1]))
node = rclpy.create_node("probe_" + sys.argv[2])
got, matched_at = [], None
if sys.argv[2] == "talker":
    pub = node.create_publisher(String, "probe", 10)
else:
    node.create_subscription(String, "probe", lambda m: got.append(m.data), 10)
end = time.monotonic() + 30
while time.monotonic() < end and not got:
    rclpy.spin_once(node, timeout_sec=0.1)
    if sys.argv[2] == "talker":
        pub.publish(String(data="hello"))
        if matched_at is None and pub.get_subscription_count() > 0:
            matched_at = time.monotonic()
        if matched_at is not None and time.monotonic() - matched_at > 2.0:
            got.append("matched")
print("GOT" if got else "NONE", len(transport.shared_memory_ports()))
"""


def test_localhost_env_sets_the_udp_profile_and_keeps_a_users_own():
    env = transport.localhost_env({"ROS_LOCALHOST_ONLY": "1", "FASTDDS_BUILTIN_TRANSPORTS": "SHM",
                                   "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"})
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT",
                   "FASTRTPS_DEFAULT_PROFILES_FILE": str(transport.PROFILE)}
    mine = transport.localhost_env({"FASTRTPS_DEFAULT_PROFILES_FILE": "/etc/my_dds.xml"})
    assert mine["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/etc/my_dds.xml"


def test_network_env_drops_the_one_host_profile_and_keeps_discovery():
    env = transport.network_env(transport.localhost_env({"ROS_STATIC_PEERS": "10.0.0.2"}))
    assert env == {"ROS_STATIC_PEERS": "10.0.0.2", "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}
    mine = transport.network_env({"FASTRTPS_DEFAULT_PROFILES_FILE": "/etc/my_dds.xml",
                                  "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})
    assert mine["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/etc/my_dds.xml"
    assert mine["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"


def test_process_env_is_restored():
    before = dict(os.environ)
    with transport.process_env(localhost=True):
        assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(transport.PROFILE)
    assert dict(os.environ) == before


def test_profile_is_udp_on_loopback_only():
    ns = {"d": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    root = ET.parse(transport.PROFILE).getroot()
    desc = root.find(".//d:transport_descriptor", ns)
    assert desc.find("d:type", ns).text == "UDPv4"
    assert [a.text for a in desc.findall("d:interfaceWhiteList/d:address", ns)] == ["127.0.0.1"]
    part = root.find(".//d:participant", ns)
    assert part.get("is_default_profile") == "true"
    assert part.find("d:rtps/d:useBuiltinTransports", ns).text == "false"
    # A network of 20 stations is 44 participants in one domain: all must find each other.
    assert int(desc.find("d:maxInitialPeersRange", ns).text) >= 44


def test_two_processes_of_a_run_talk_without_shared_memory(tmp_path):
    domain_id, lock = domain_lock.claim_domain_id()
    try:
        env = processes.node_env(domain_id, tmp_path / "log")
        script = tmp_path / "probe.py"
        script.write_text(PROBE)
        listener = subprocess.Popen([sys.executable, str(script), str(domain_id), "listener"],
                                    env=env, stdout=subprocess.PIPE, text=True)
        talker = subprocess.Popen([sys.executable, str(script), str(domain_id), "talker"],
                                  env=env, stdout=subprocess.PIPE, text=True)
        out, _ = listener.communicate(timeout=60)
        talker_out, _ = talker.communicate(timeout=60)
    finally:
        if lock is not None:
            lock.close()
    assert out.split() == ["GOT", "0"], out
    assert talker_out.split() == ["GOT", "0"], talker_out
    assert Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).exists()
