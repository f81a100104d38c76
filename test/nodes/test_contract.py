"""Every built-in node's publishers and subscriptions match the topic contract (in process)."""

from pathlib import Path

import pytest
import rclpy
from rclpy.parameter import Parameter

from laser_station.ros import contract
from laser_station.ros.domain_lock import claim_domain_id
from laser_station.ros.nodes.drag import DragNode
from laser_station.ros.nodes.laser import LaserNode
from laser_station.ros.nodes.propagator import PropagatorNode
from laser_station.ros.nodes.recorder import RecorderNode
from laser_station.ros.nodes.tracker import TrackerNode

ROOT = Path(__file__).resolve().parents[2]
NODES = {"propagator": PropagatorNode, "tracker": TrackerNode, "laser": LaserNode,
         "drag": DragNode, "recorder": RecorderNode}


@pytest.fixture
def context(tmp_path, monkeypatch, localhost_transport):
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "log"))
    domain_id, lock = claim_domain_id()  # held while the nodes exist, as a run holds its id
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    try:
        yield ctx
    finally:
        rclpy.shutdown(context=ctx)
        lock.close()


def _endpoints(node):
    pubs = {(p.topic_name, p.msg_type.__module__.split(".")[0] + "/msg/"
             + p.msg_type.__name__) for p in node.publishers}
    subs = {(s.topic_name, s.msg_type.__module__.split(".")[0] + "/msg/"
             + s.msg_type.__name__) for s in node.subscriptions}
    qos = {p.topic_name: p.qos_profile for p in node.publishers}
    qos.update({s.topic_name: s.qos_profile for s in node.subscriptions})
    return pubs, subs, qos


def _absolute(name):
    return name if name.startswith("/") else "/" + name


@pytest.mark.parametrize("role", sorted(NODES))
def test_node_matches_contract(role, context, tmp_path):
    overrides = {"recorder": [Parameter("bag_path", value=str(tmp_path / "bag"))],
                 "propagator": [Parameter("ack_topics", value=[contract.RECORDER_ACK.name])]
                 }.get(role, [])
    node = NODES[role](context=context, parameter_overrides=overrides)
    try:
        pubs, subs, qos = _endpoints(node)
        spec = contract.ROLE_ENDPOINTS[role]
        # The default scenario's laser is the intensity model: no laser/beam topic.
        want_pubs = {(_absolute(t.name), t.msg_type) for t in spec["pub"] if not t.pulsed_only}
        want_subs = {(_absolute(t.name), t.msg_type) for t in spec["sub"] if not t.pulsed_only}
        # rclpy adds /rosout and /parameter_events publishers to every node
        pubs = {p for p in pubs if p[0] not in ("/rosout", "/parameter_events")}
        subs = {s for s in subs if s[0] != "/parameter_events"}
        assert pubs == want_pubs
        assert subs == want_subs
        for t in spec["pub"]:
            if t.pulsed_only:
                continue
            q = qos[_absolute(t.name)]
            assert (q.reliability, q.durability, q.depth) == (
                t.qos.reliability, t.qos.durability, t.qos.depth), t.name
    finally:
        node.on_shutdown()
        node.destroy_node()


def test_scenario_parameters_have_descriptions_and_ranges(context):
    node = TrackerNode(context=context)
    try:
        d = node.describe_parameters(["laser.min_elevation_deg"])[0]
        assert "deg" in d.description and "epsilon" in d.description
        assert d.floating_point_range[0].from_value == 0.0
        assert d.floating_point_range[0].to_value == 90.0
        assert node.get_parameter("station.latitude_deg").value == 60.0
    finally:
        node.destroy_node()


def test_docs_topics_page_names_every_topic():
    page = (ROOT / "docs" / "topics.md").read_text()
    for t in contract.TOPICS:
        assert f"`{t.name}` | `{t.msg_type}`" in page, t.name
