"""ros.cdr writes the bytes DDS carries: the rosbags serialiser (the bag reader's side) writes
the same bytes for the same message, and rclpy's deserialiser reads them back field for field.
(rclpy's own serialize_message is not the reference: its padding is uninitialised, and for a
JointState it gives 8 bytes too many, which the bag reader refuses.)"""

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header, String

from laser_station.ros import cdr, convert
from laser_station.sim.roles import Beam

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
RNG = np.random.default_rng(7)


def _fields(msg, prefix=""):
    """Every leaf field of a message as (dotted name, value)."""
    out = []
    for name in msg.get_fields_and_field_types():
        value = getattr(msg, name)
        if hasattr(value, "get_fields_and_field_types"):
            out += _fields(value, f"{prefix}{name}.")
        else:
            out.append((prefix + name, value))
    return out


def _same(a, b):
    """Field for field, NaN equal to NaN."""
    for (name, x), (_, y) in zip(_fields(a), _fields(b), strict=True):
        if isinstance(x, str) or (isinstance(x, list) and x and isinstance(x[0], str)):
            assert x == y, name
        else:
            np.testing.assert_array_equal(np.asarray(x, float), np.asarray(y, float),
                                          err_msg=name)


def _messages():
    y = RNG.normal(size=6) * 1e6
    state = convert.state_msg(int(RNG.integers(0, 2**40)), y)
    state.pose.covariance = list(RNG.normal(size=36))
    track = convert.track_msg(123_456_789, "métsähovi", RNG.normal(size=3),
                              np.full(3, np.nan), sigma_m=2.5)
    force = convert.force_msg(5 * 10**9 + 7, RNG.normal(size=3) * 1e-6)
    force.wrench.torque.y = -4.0
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = 86_400, 999_999_999
    beam = convert.beam_msg(17, Beam(*RNG.normal(size=5)))
    beam.velocity = [1.5]
    return [state, track, force, clock, beam, convert.beam_msg(3, Beam(*[np.nan] * 5))]


TYPE_NAMES = {"Odometry": "nav_msgs/msg/Odometry",
              "WrenchStamped": "geometry_msgs/msg/WrenchStamped",
              "Clock": "rosgraph_msgs/msg/Clock", "JointState": "sensor_msgs/msg/JointState"}


@pytest.mark.parametrize("msg", _messages(), ids=lambda m: type(m).__name__)
def test_encoded_messages_are_what_dds_and_the_bag_reader_take(msg):
    data = cdr.serialize(msg)
    name = TYPE_NAMES[type(msg).__name__]
    assert data == bytes(TYPESTORE.serialize_cdr(TYPESTORE.deserialize_cdr(data, name), name))
    _same(deserialize_message(data, type(msg)), msg)


def test_other_types_go_through_rclpy():
    h = Header(frame_id="x")
    h.stamp.sec = 3
    assert cdr.serialize(h) == serialize_message(h) or deserialize_message(
        cdr.serialize(h), Header) == h
    text = String(data="the scenario as run")
    TYPESTORE.deserialize_cdr(cdr.serialize(text), "std_msgs/msg/String")  # the bag reads it


@pytest.mark.parametrize("n", [0, 1, 5])
def test_trajectory_bytes_are_rosbags_and_read_back(n):
    """``debris/trajectory``: cdr.trajectory writes what the rosbags serialiser writes for
    the same MultiDOFJointTrajectory, rclpy reads it, and trajectory_from_cdr gives the
    samples back exactly (times in ns, doubles unchanged)."""
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    t0_ns = 3_600_123_456_789
    samples = [(t0_ns + k * 30_000_000_000 + 7 * (k == 0), RNG.normal(size=6) * 7e6)
               for k in range(n)]
    data = cdr.trajectory(t0_ns, samples)
    name = "trajectory_msgs/msg/MultiDOFJointTrajectory"
    msg = TYPESTORE.deserialize_cdr(data, name)
    assert bytes(TYPESTORE.serialize_cdr(msg, name)) == data
    assert msg.header.frame_id == "eci" and list(msg.joint_names) == ["debris"]
    ros = deserialize_message(data, MultiDOFJointTrajectory)
    assert len(ros.points) == n
    stamp, back = cdr.trajectory_from_cdr(data)
    assert stamp == t0_ns and len(back) == n
    for (t, y), (t_back, y_back), p in zip(samples, back, ros.points):
        assert t_back == t
        assert (p.time_from_start.sec * 10**9 + p.time_from_start.nanosec) == t - t0_ns
        np.testing.assert_array_equal(y_back, y)
        tr, v = p.transforms[0].translation, p.velocities[0].linear
        np.testing.assert_array_equal([tr.x, tr.y, tr.z, v.x, v.y, v.z], y)
