"""Each node class in process: a private rclpy context, stub inputs, the answers checked.

The harness (house style, section 7.4) runs the node under test and a probe node in one
executor of a context of its own, publishes stub messages from the probe and spins until the
expected answer arrives or a deadline passes. The physics of each answer is checked against
the plain role objects (laser_station.sim), which the nodes must only wrap.
"""

import json
import math
import time

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from std_msgs.msg import Header, String

from laser_station.physics.constants import NS_PER_S
from laser_station.ros import contract, convert
from laser_station.ros.domain_lock import claim_domain_id
from laser_station.ros.nodes.base import EXIT_FAILED, EXIT_REFUSED, PrivateNode
from laser_station.ros.nodes.drag import DragNode
from laser_station.ros.nodes.laser import LaserNode
from laser_station.ros.nodes.propagator import PropagatorNode
from laser_station.ros.nodes.recorder import RecorderNode
from laser_station.ros.nodes.tracker import TrackerNode
from laser_station.scenario import load_scenario
from laser_station.sim import assembly
from laser_station.sim.lockstep import TimeMaster
from laser_station.sim.result import Figures

S = load_scenario(None)
Y0 = assembly.initial_state(S)
# The default pass: the debris is above epsilon (30 deg) around t = 560 s, below it at t = 0.
T_VISIBLE_S = 560.0


def _state_at(t_s: float) -> np.ndarray:
    from laser_station.physics.orbits import kepler_propagate
    r, v = kepler_propagate(Y0[:3], Y0[3:], t_s)
    return np.concatenate([np.asarray(r, float), np.asarray(v, float)])


class Harness:
    """The base's :class:`PrivateNode` (a private context with one executor, no signal
    handlers) as the probe, the nodes under test added to its executor, and helpers to
    publish and wait."""

    def __init__(self, tmp_path, monkeypatch):
        monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "log"))
        self.domain_id, self._lock = claim_domain_id()
        self._private = PrivateNode("probe", self.domain_id)
        self.context, self.executor = self._private.context, self._private.executor
        self.probe = self._private.node
        self.nodes = []
        self.received: dict[str, list] = {}

    def start(self, cls, **params):
        node = cls(context=self.context, parameter_overrides=[
            Parameter(k, value=v) for k, v in params.items()])
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def pub(self, spec, topic=None):
        return self.probe.create_publisher(spec.type_class, topic or spec.name, spec.qos)

    def listen(self, spec, topic=None):
        name = topic or spec.name
        self.received[name] = []
        self.probe.create_subscription(spec.type_class, name, self.received[name].append,
                                       spec.qos)
        return self.received[name]

    def spin_until(self, condition, timeout_s: float = 5.0) -> bool:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return condition()

    def matched(self, pub, n: int = 1) -> bool:
        return self.spin_until(lambda: pub.get_subscription_count() >= n)

    def close(self):
        for node in self.nodes:
            node.on_shutdown()
            node.destroy_node()
        self._private.close()
        if self._lock is not None:
            self._lock.close()


@pytest.fixture
def ros(tmp_path, monkeypatch, localhost_transport):
    h = Harness(tmp_path, monkeypatch)
    yield h
    h.close()


def test_tracker_node_answers_with_the_roles_track_and_repeats_a_resent_step(ros):
    ros.start(TrackerNode)
    states, tracks = ros.pub(contract.STATE), ros.listen(contract.TRACK)
    assert ros.matched(states)
    role = assembly.make_tracker(S)
    for t_s in (0.0, T_VISIBLE_S):
        y = _state_at(t_s)
        n = len(tracks)
        states.publish(convert.state_msg(round(t_s * NS_PER_S), y))
        assert ros.spin_until(lambda n=n: len(tracks) > n)
        t_ns, los, vrel = convert.track_from_msg(tracks[-1])
        want = role.track(t_s, y[:3], y[3:])
        assert t_ns == round(t_s * NS_PER_S) and tracks[-1].header.frame_id == "eci"
        assert want.visible == bool(np.all(np.isfinite(los)))
        if want.visible:
            assert np.array_equal(los, want.los_eci_m) and np.array_equal(vrel,
                                                                          want.v_rel_eci_m_s)
    n = len(tracks)
    states.publish(convert.state_msg(round(T_VISIBLE_S * NS_PER_S), _state_at(T_VISIBLE_S)))
    assert ros.spin_until(lambda: len(tracks) > n)  # the resent step: the same answer again
    assert convert.track_from_msg(tracks[-1])[0] == round(T_VISIBLE_S * NS_PER_S)


def test_drag_node_answers_with_the_roles_force(ros):
    ros.start(DragNode)
    states, forces = ros.pub(contract.STATE), ros.listen(contract.DRAG_FORCE)
    assert ros.matched(states)
    y = _state_at(100.0)
    states.publish(convert.state_msg(100 * NS_PER_S, y))
    assert ros.spin_until(lambda: forces)
    t_ns, f = convert.force_from_msg(forces[-1])
    assert t_ns == 100 * NS_PER_S
    assert np.array_equal(f, assembly.make_drag(S).force(100.0, y[:3], y[3:]))
    assert 0.0 < np.linalg.norm(f) < 1e-3  # a 0.1 kg sphere at 222 km: micro-newtons
    states.publish(convert.state_msg(100 * NS_PER_S, y))  # a resent step
    assert ros.spin_until(lambda: len(forces) == 2)
    assert np.array_equal(convert.force_from_msg(forces[-1])[1], f)  # the same answer again


def test_laser_node_pairs_track_and_state_by_stamp_in_either_order(ros):
    ros.start(LaserNode)
    tracks_pub, states = ros.pub(contract.TRACK), ros.pub(contract.STATE)
    forces = ros.listen(contract.LASER_FORCE)
    assert ros.matched(tracks_pub) and ros.matched(states)
    tracker = assembly.make_tracker(S)
    t_ns = round(T_VISIBLE_S * NS_PER_S)
    y = _state_at(T_VISIBLE_S)
    tr = tracker.track(T_VISIBLE_S, y[:3], y[3:])
    assert tr.visible and tr.range_rate_m_s < 0.0  # approaching: the policy fires
    # The state first, then the step's track (a track of no state's stamp is refused:
    # test_laser_node_refuses_a_bad_track_naming_the_tracker).
    states.publish(convert.state_msg(t_ns, y))
    assert not ros.spin_until(lambda: forces, timeout_s=0.5)  # nothing paired yet
    tracks_pub.publish(convert.track_msg(t_ns, "s", tr.los_eci_m, tr.v_rel_eci_m_s))
    assert ros.spin_until(lambda: forces)
    got_ns, f = convert.force_from_msg(forces[-1])
    want, firing = assembly.make_laser(S).command(tr)
    assert got_ns == t_ns and firing and np.array_equal(f, want)
    # A track below epsilon (NaN) of the next step: no force.
    nan3 = np.full(3, np.nan)
    tracks_pub.publish(convert.track_msg(t_ns + NS_PER_S, "s", nan3, nan3))
    states.publish(convert.state_msg(t_ns + NS_PER_S, y))
    assert ros.spin_until(lambda: len(forces) == 2)
    assert np.array_equal(convert.force_from_msg(forces[-1])[1], np.zeros(3))


@pytest.mark.parametrize("los, frame, dt_ns, cause", [
    ([np.inf, 0.0, 0.0], "eci", 0, "non-finite line of sight pose.pose.position = (inf, 0, 0) m"),
    ([np.nan, 1.0, 0.0], "eci", 0, "pose.pose.position = (nan, 1, 0) m"),
    ([0.0, 0.0, 0.0], "eci", 0, "zero line of sight"),
    (None, "map", 0, "header.frame_id 'map', expected 'eci'"),
    (None, "eci", 1, "header.stamp {t1} ns is no debris/state's stamp (the step's state is "
                     "stamped {t} ns): copy the state's stamp"),
    (None, "eci", -1, "header.stamp {t1} ns is no debris/state's stamp"),
])
def test_laser_node_refuses_a_bad_track_naming_the_tracker(ros, los, frame, dt_ns, cause):
    """The consumer refuses what the contract does not allow, at once, exit status 3, with
    the topic, its publisher (the probe here), the field and the value; no force goes out."""
    node = ros.start(LaserNode)
    tracks_pub, states = ros.pub(contract.TRACK), ros.pub(contract.STATE)
    forces, diag = ros.listen(contract.LASER_FORCE), ros.listen(contract.DIAGNOSTICS)
    assert ros.matched(tracks_pub) and ros.matched(states)
    y = _state_at(T_VISIBLE_S)
    tr = assembly.make_tracker(S).track(T_VISIBLE_S, y[:3], y[3:])
    t_ns = round(T_VISIBLE_S * NS_PER_S)
    # A healthy step first: the refusal is not of the node's first message.
    states.publish(convert.state_msg(t_ns - NS_PER_S, y))
    tracks_pub.publish(convert.track_msg(t_ns - NS_PER_S, "s", tr.los_eci_m, tr.v_rel_eci_m_s))
    assert ros.spin_until(lambda: forces)
    msg = convert.track_msg(t_ns + dt_ns, "s", tr.los_eci_m if los is None else np.array(los),
                            tr.v_rel_eci_m_s)
    msg.header.frame_id = frame
    states.publish(convert.state_msg(t_ns, y))
    tracks_pub.publish(msg)
    assert ros.spin_until(lambda: node.done)
    assert node.exit_code == EXIT_REFUSED and len(forces) == 1
    want = cause.format(t=t_ns, t1=t_ns + dt_ns)
    assert node.error.startswith("refused a message on /tracker/track from /probe: "), node.error
    assert want in node.error and len(node.error) < 300, node.error
    assert ros.spin_until(lambda: any(want in st.message for d in diag for st in d.status))


def _propagator(ros, **params):
    # The first step's own timeout (start-up, 60 s by default) as short as the others': these
    # tests time out at the first step.
    base = {"force_topics": [contract.LASER_FORCE.name, contract.DRAG_FORCE.name],
            "start_delay_s": 0.0, "resend_s": 0.3, "answer_timeout_s": 1.5,
            "first_step_timeout_s": 1.5}
    base.update(params)
    node = ros.start(PropagatorNode, **base)
    laser, drag = ros.pub(contract.LASER_FORCE), ros.pub(contract.DRAG_FORCE)
    states = ros.listen(contract.STATE)
    summary = ros.listen(contract.SUMMARY)
    return node, laser, drag, states, summary


def test_propagator_node_steps_like_the_time_master_and_publishes_the_summary(ros):
    s = load_scenario(None, ["stop.max_duration_s=30"])
    node, laser, drag, states, summary = _propagator(
        ros, **{"stop.max_duration_s": 30.0})
    tm = TimeMaster(assembly.make_orbit_stepper(s), assembly.initial_state(s), 30 * NS_PER_S,
                    s.station_names())
    f_drag = np.array([1e-6, -2e-6, 3e-7])
    for _ in range(3):
        assert ros.spin_until(lambda: states and convert.state_from_msg(states[-1])[0]
                              == tm.t_ns)
        t_ns, y = convert.state_from_msg(states[-1])
        assert np.array_equal(y, tm.y)  # bit for bit
        laser.publish(convert.force_msg(t_ns, np.zeros(3)))
        drag.publish(convert.force_msg(t_ns, f_drag))
        tm.advance({"laser/force": np.zeros(3), "drag/force": f_drag}, ["laser/force"])
    assert tm.final
    assert ros.spin_until(lambda: states and convert.state_from_msg(states[-1])[0] == tm.t_ns)
    laser.publish(convert.force_msg(tm.t_ns, np.zeros(3)))
    drag.publish(convert.force_msg(tm.t_ns, f_drag))
    assert ros.spin_until(lambda: summary and node.done)
    assert node.exit_code == 0
    fig, extra = Figures.from_json(summary[-1].data)
    assert fig == tm.figures() and extra["stepping_wall_s"] > 0.0
    assert set(json.loads(summary[-1].data)) >= {"passes", "engagements", "sim_steps"}


def test_propagator_node_resends_then_names_the_silent_topic(ros):
    node, laser, drag, states, _ = _propagator(ros)
    assert ros.spin_until(lambda: states)
    laser.publish(convert.force_msg(0, np.zeros(3)))  # drag never answers
    assert ros.spin_until(lambda: len(states) >= 3, timeout_s=2.0)  # resent twice
    assert all(convert.state_from_msg(m)[0] == 0 for m in states)
    assert ros.spin_until(lambda: node.done, timeout_s=3.0)
    assert node.exit_code == EXIT_FAILED and node.barrier.missing() == ["drag/force"]


@pytest.mark.parametrize("track_dt_ns", [None, 1, 0])
def test_propagator_node_names_the_tracker_a_silent_laser_waits_for(ros, track_dt_ns):
    """The laser is silent: with no track of the step (none, or one stamped 1 ns off) the
    timeout names the tracker first, with its last stamp; with the step's track, the laser."""
    node, laser, drag, states, _ = _propagator(ros)
    tracks = ros.pub(contract.TRACK)
    assert ros.spin_until(lambda: states and node.track_subs[0].get_publisher_count() > 0)
    drag.publish(convert.force_msg(0, np.zeros(3)))
    if track_dt_ns is not None:
        tracks.publish(convert.track_msg(track_dt_ns, "s", np.full(3, np.nan), np.full(3, np.nan)))
    assert ros.spin_until(lambda: node.done, timeout_s=4.0)
    assert node.exit_code == EXIT_FAILED, node.error
    head = "no answer to step t = 0.000 s within 1.5 s"
    if track_dt_ns == 0:
        assert node.error == f"{head} from: laser/force (publisher: /probe)", node.error
        return
    last = "none yet" if track_dt_ns is None else "the last stamped 1 ns"
    assert node.error == (f"{head}: no track stamped 0 ns on tracker/track (publisher: /probe; "
                          f"{last}), which laser/force (publisher: /probe) waits for"), \
        node.error


def test_propagator_node_gives_the_first_step_its_start_up_timeout(ros):
    """A first answer 2.5 s late (a node that loads at its first message) is start-up, not
    silence: the first step waits ``first_step_timeout_s``, the next ones
    ``answer_timeout_s`` (1.5 s), named as such."""
    node, laser, drag, states, _ = _propagator(ros, first_step_timeout_s=6.0)
    assert ros.spin_until(lambda: states)
    assert not ros.spin_until(lambda: node.done, timeout_s=2.5)  # > 1.5 s: still waiting
    laser.publish(convert.force_msg(0, np.zeros(3)))
    drag.publish(convert.force_msg(0, np.zeros(3)))
    assert ros.spin_until(lambda: any(convert.state_from_msg(m)[0] > 0 for m in states))
    assert ros.spin_until(lambda: node.done, timeout_s=4.0)  # step 2 is never answered
    assert node.exit_code == EXIT_FAILED
    assert "within 1.5 s" in node.error and "t = 0.000 s" not in node.error, node.error


@pytest.mark.parametrize("bad, cause", [
    ((np.array([np.nan, 0.0, 0.0]), "eci"), "non-finite force"),
    ((np.zeros(3), "ecef"), "frame_id 'ecef'"),
])
def test_propagator_node_refuses_a_bad_force(ros, bad, cause):
    node, laser, drag, states, _ = _propagator(ros)
    diag = ros.listen(contract.DIAGNOSTICS)
    assert ros.spin_until(lambda: states)
    msg = convert.force_msg(0, bad[0])
    msg.header.frame_id = bad[1]
    drag.publish(msg)
    assert ros.spin_until(lambda: node.done)
    assert node.exit_code == EXIT_REFUSED
    assert ros.spin_until(lambda: any(cause in st.message and "drag/force" in st.message
                                      for d in diag for st in d.status))


def test_propagator_node_blames_itself_for_a_failed_integration(ros, monkeypatch):
    node, laser, drag, states, _ = _propagator(ros)  # built (and warmed up) unpatched
    from laser_station.sim.roles import OrbitStepper
    monkeypatch.setattr(OrbitStepper, "step", lambda self, y, dt, f: np.full(6, np.nan))
    monkeypatch.setattr(OrbitStepper, "step_held", lambda self, t, y, dt, h: np.full(6, np.nan))
    from laser_station.physics.fast import stepping  # the laser-off steps' own integration
    real = stepping.end_of_coast
    monkeypatch.setattr(stepping, "end_of_coast",
                        lambda *a: (np.full(6, np.nan), *real(*a)[1:2], 0))
    diag = ros.listen(contract.DIAGNOSTICS)
    assert ros.spin_until(lambda: states)
    laser.publish(convert.force_msg(0, np.zeros(3)))
    drag.publish(convert.force_msg(0, np.zeros(3)))
    assert ros.spin_until(lambda: node.done)
    assert node.exit_code == EXIT_FAILED
    assert ros.spin_until(lambda: any("step at t = 0.000 s failed" in st.message
                                      and "non-finite state" in st.message
                                      for d in diag for st in d.status))
    assert len(states) == 1  # the bad state was never published


def test_propagator_node_refuses_to_step_beside_another_publisher_of_the_state(ros):
    """Another node publishes debris/state on the domain (a second graph): no step at all,
    the node named."""
    ros.pub(contract.STATE)  # the probe: "another graph"
    node, laser, drag, states, _ = _propagator(ros)
    assert ros.spin_until(lambda: node.done, timeout_s=5.0)
    assert node.exit_code == EXIT_FAILED and states == []
    assert "another graph on ROS domain" in node.error and "/probe" in node.error, node.error


def test_propagator_node_stops_stepping_when_another_clock_appears(ros):
    node, laser, drag, states, _ = _propagator(ros, answer_timeout_s=30.0)
    assert ros.spin_until(lambda: states)
    ros.pub(contract.CLOCK)  # a second time master joins while this one steps
    assert ros.spin_until(lambda: node.done, timeout_s=5.0)
    assert node.exit_code == EXIT_FAILED and "/probe" in node.error, node.error


def test_recorder_node_acknowledges_a_complete_step_and_writes_a_readable_bag(ros, tmp_path):
    from laser_station.ros.bag import read_bag
    topics = [contract.CLOCK.name, contract.STATE.name]
    node = ros.start(RecorderNode, bag_path=str(tmp_path / "bag"), lockstep_topics=topics)
    clock, states = ros.pub(contract.CLOCK), ros.pub(contract.STATE)
    scen = ros.pub(contract.SCENARIO)
    acks = ros.listen(contract.RECORDER_ACK)
    assert ros.matched(clock) and ros.matched(states) and ros.matched(scen)
    import yaml
    scen.publish(String(data=yaml.safe_dump(S.to_dict())))
    from rosgraph_msgs.msg import Clock
    for k in range(3):
        t_ns = k * 10 * NS_PER_S
        c = Clock()
        c.clock.sec = k * 10
        clock.publish(c)
        assert not ros.spin_until(lambda k=k: len(acks) > k, timeout_s=0.2)  # no state yet
        states.publish(convert.state_msg(t_ns, Y0))
        assert ros.spin_until(lambda k=k: len(acks) > k)
        assert isinstance(acks[-1], Header) and convert.ns_from_time(acks[-1].stamp) == t_ns
    # A resent step (its acknowledgement may be what was lost): acknowledged again, recorded
    # once.
    n = len(acks)
    states.publish(convert.state_msg(20 * NS_PER_S, Y0))
    assert ros.spin_until(lambda: len(acks) > n)
    assert convert.ns_from_time(acks[-1].stamp) == 20 * NS_PER_S
    node.on_shutdown()
    ros.nodes.remove(node)
    node.destroy_node()
    data = read_bag(tmp_path / "bag")
    assert sorted(data["states"]) == [0, 10 * NS_PER_S, 20 * NS_PER_S]
    assert data["counts"][contract.CLOCK.name] == 3
    assert math.isclose(data["states"][0][0], Y0[0])


def test_recorder_node_refuses_a_state_while_a_second_publisher_is_matched(ros, tmp_path):
    """Two publishers of debris/state (a second graph on the domain): the recorder writes
    and acknowledges none of its states and names both publishers."""
    topics = [contract.CLOCK.name, contract.STATE.name]
    node = ros.start(RecorderNode, bag_path=str(tmp_path / "bag"), lockstep_topics=topics)
    intruder = rclpy.create_node("intruder", context=ros.context)
    try:
        states = ros.pub(contract.STATE)
        other = intruder.create_publisher(contract.STATE.type_class, contract.STATE.name,
                                          contract.STATE.qos)
        acks = ros.listen(contract.RECORDER_ACK)
        assert ros.matched(states) and ros.matched(other)
        states.publish(convert.state_msg(0, Y0))
        assert ros.spin_until(lambda: node.done)
    finally:
        intruder.destroy_node()
    assert acks == [] and "another graph" in node.error
    assert "/intruder" in node.error and "/probe" in node.error, node.error
