"""CDR bytes of the lockstep's messages, written directly (the composed process's publish path).

In the composed process every lockstep message is serialised once, for the recorder and for DDS
(``composed.LocalBus``); rclpy's ``serialize_message`` converts the whole Python message to its
C form first and cost 10-20 us for an Odometry, 5-10 us for a WrenchStamped (measured), a
quarter of a composed step. The encoders here write the same bytes with ``struct`` for the
types that carry a step (Odometry, WrenchStamped, Clock, and a pulsed laser's JointState, for
which ``serialize_message`` gives 8 bytes too many); any other message goes through
``serialize_message``. The format is what rmw_fastrtps writes (a test: rclpy's deserialiser
reads them back, the rosbags serialiser writes the same bytes): the little-endian CDR
encapsulation ``00 01 00 00``, then the fields in order, each primitive aligned to its size (8
for a double) from the start of the payload, a string as its uint32 length with the terminating
NUL and its bytes, a sequence as its uint32 length and its elements, a fixed array as its
elements. Padding is written as zeros.
"""

from __future__ import annotations

import math
import struct

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
_STAMP_LEN = struct.Struct("<iII")
_LEN = struct.Struct("<I")
_D7 = struct.Struct("<7d")
_D6 = struct.Struct("<6d")
_CLOCK = struct.Struct("<iI")


def _header(stamp, frame_id: str, child_frame_id: str | None = None, pad_to: int = 8) -> bytes:
    """std_msgs/Header (and an Odometry's child_frame_id), padded for the field after it."""
    frame = frame_id.encode()
    out = _STAMP_LEN.pack(stamp.sec, stamp.nanosec, len(frame) + 1) + frame + b"\0"
    if child_frame_id is not None:
        out += _string(len(out), child_frame_id)
    return out + b"\0" * (-len(out) % pad_to)


def _string(offset: int, text: str) -> bytes:
    """A string at payload offset ``offset``: padding to 4, its length with the NUL, bytes."""
    data = text.encode()
    return b"\0" * (-offset % 4) + _LEN.pack(len(data) + 1) + data + b"\0"


def _doubles(values) -> bytes:
    return np.asarray(values, dtype="<f8").tobytes()


def odometry(msg: Odometry) -> bytes:
    """nav_msgs/Odometry as CDR."""
    pose, twist = msg.pose, msg.twist
    p, q = pose.pose.position, pose.pose.orientation
    lin, ang = twist.twist.linear, twist.twist.angular
    return b"".join((
        _ENCAPSULATION, _header(msg.header.stamp, msg.header.frame_id, msg.child_frame_id),
        _D7.pack(p.x, p.y, p.z, q.x, q.y, q.z, q.w), _doubles(pose.covariance),
        _D6.pack(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z), _doubles(twist.covariance)))


def wrench_stamped(msg: WrenchStamped) -> bytes:
    """geometry_msgs/WrenchStamped as CDR."""
    f, t = msg.wrench.force, msg.wrench.torque
    return b"".join((_ENCAPSULATION, _header(msg.header.stamp, msg.header.frame_id),
                     _D6.pack(f.x, f.y, f.z, t.x, t.y, t.z)))


def clock(msg: Clock) -> bytes:
    """rosgraph_msgs/Clock as CDR."""
    return _ENCAPSULATION + _CLOCK.pack(msg.clock.sec, msg.clock.nanosec)


def joint_state(msg: JointState) -> bytes:
    """sensor_msgs/JointState (a pulsed laser's ``laser/beam``) as CDR.

    rclpy's ``serialize_message`` gives this type 8 bytes more than the message holds (its
    empty velocity and effort sequences), which the rosbags reader refuses; DDS delivers the
    exact size, as written here.
    """
    out = bytearray(_header(msg.header.stamp, msg.header.frame_id, pad_to=4))
    names = list(msg.name)
    out += _LEN.pack(len(names))
    for name in names:
        out += _string(len(out), name)
    for values in (msg.position, msg.velocity, msg.effort):
        out += b"\0" * (-len(out) % 4) + _LEN.pack(len(values))
        if len(values):
            out += b"\0" * (-len(out) % 8) + _doubles(values)
    return _ENCAPSULATION + bytes(out)


def trajectory(t0_ns: int, samples) -> bytes:
    """``debris/trajectory`` (trajectory_msgs/MultiDOFJointTrajectory) as CDR, from the
    samples themselves: header stamped ``t0_ns`` (the step's start) in frame "eci", one joint
    "debris", and a point per sample (t_ns, y (6,)): ``transforms[0].translation`` the
    position (m, identity rotation), ``velocities[0].linear`` the velocity (m/s), no
    accelerations, ``time_from_start`` t_ns - t0_ns (exact ns). Published as these bytes
    (``Publisher.publish`` takes serialised data): a Python message of many points costs
    rclpy a constructor per field."""
    sec, nanosec = divmod(int(t0_ns), NS_PER_S)
    out = bytearray(_STAMP_LEN.pack(sec, nanosec, 4) + b"eci\0")  # payload bytes 0-16
    out += _LEN.pack(1) + _LEN.pack(7) + b"debris\0"  # joint_names: 16-31
    out += b"\0" + _LEN.pack(len(samples))  # points: the count at 32-36
    for t_ns, y in samples:
        # Each point starts 4 past a multiple of 8 (36, 164, ...): the transforms' count (4),
        # 7 doubles (8-aligned); the velocities' count, 4 of padding, 6 doubles; the
        # accelerations' count (0), the duration (int32 sec, uint32 nanosec): 128 bytes.
        d_sec, d_nanosec = divmod(int(t_ns) - int(t0_ns), NS_PER_S)
        out += _POINT.pack(1, float(y[0]), float(y[1]), float(y[2]), 0.0, 0.0, 0.0, 1.0,
                           1, float(y[3]), float(y[4]), float(y[5]), 0.0, 0.0, 0.0,
                           0, d_sec, d_nanosec)
    return _ENCAPSULATION + bytes(out)


# One point of a MultiDOFJointTrajectory that starts 4 bytes past a multiple of 8.
_POINT = struct.Struct("<I7dI4x6dIiI")
NS_PER_S = 1_000_000_000


ENCODERS = {Odometry: odometry, WrenchStamped: wrench_stamped, Clock: clock,
            JointState: joint_state}


def serialize(msg) -> bytes:
    """The message's CDR bytes: written directly for the types above, else rclpy's (bytes
    already serialised are returned as they are)."""
    if isinstance(msg, (bytes, bytearray)):
        return bytes(msg)
    encode = ENCODERS.get(type(msg))
    return encode(msg) if encode is not None else serialize_message(msg)


# --- reading: the fields a node needs from raw CDR, without deserialising the message ---

_STAMP = struct.Struct("<iI")  # header.stamp (sec, nanosec) right after the CDR encapsulation
_U32, _VEC3 = struct.Struct("<I"), struct.Struct("<3d")


def _fields_offset(data: bytes, strings: int) -> int:
    """Offset of the first double after a header stamp and ``strings`` strings in
    little-endian CDR (each string: uint32 length with the NUL, the bytes; alignment counted
    from the end of the 4-byte encapsulation)."""
    pos = 12  # encapsulation (4), stamp (8)
    for _ in range(strings):
        pos += -(pos - 4) % 4
        pos += 4 + _U32.unpack_from(data, pos)[0]
    return pos + (-(pos - 4) % 8)


def state_from_cdr(data: bytes) -> np.ndarray:
    """(6,) position and velocity of a raw nav_msgs/Odometry (``debris/state``): pose.pose
    .position after frame_id and child_frame_id, twist.twist.linear after the pose's
    orientation (4 doubles) and covariance (36)."""
    p0 = _fields_offset(data, 2)
    return np.array(_VEC3.unpack_from(data, p0) + _VEC3.unpack_from(data, p0 + 43 * 8))


def force_from_cdr(data: bytes) -> tuple[float, float, float]:
    """wrench.force of a raw geometry_msgs/WrenchStamped."""
    return _VEC3.unpack_from(data, _fields_offset(data, 1))


def stamp_ns_from_cdr(data: bytes) -> int:
    """The first Time field of a little-endian CDR message (header.stamp, or Clock.clock)."""
    if data[1] != 1:
        raise ValueError("expected little-endian CDR (encapsulation 0x0001)")
    sec, nanosec = _STAMP.unpack_from(data, 4)
    return sec * 1_000_000_000 + nanosec


def trajectory_from_cdr(data: bytes) -> tuple[int, list]:
    """(stamp ns, [(t_ns, y (6,))]) of a raw ``debris/trajectory`` message written by any
    publisher (any frame name and joint names; the first transform and velocity of each
    point), little-endian CDR."""
    t0_ns = stamp_ns_from_cdr(data)
    pos = 12 + 4 + _U32.unpack_from(data, 12)[0]  # the frame_id's end, then joint_names
    pos += -(pos - 4) % 4
    names = _U32.unpack_from(data, pos)[0]
    pos += 4
    for _ in range(names):
        pos += -(pos - 4) % 4
        pos += 4 + _U32.unpack_from(data, pos)[0]
    pos += -(pos - 4) % 4
    n = _U32.unpack_from(data, pos)[0]
    pos += 4
    out = []
    for _ in range(n):
        r, pos = _first_vec3(data, pos, 56)  # transforms: Transform (translation, rotation)
        v, pos = _first_vec3(data, pos, 48)  # velocities: Twist (linear, angular)
        _, pos = _first_vec3(data, pos, 48)  # accelerations
        pos += -(pos - 4) % 4
        d_sec, d_nanosec = _STAMP.unpack_from(data, pos)
        pos += 8
        out.append((t0_ns + d_sec * NS_PER_S + d_nanosec, np.array(r + v)))
    return t0_ns, out


def _first_vec3(data: bytes, pos: int, size: int) -> tuple[tuple, int]:
    """A sequence at ``pos`` of elements of ``size`` bytes (doubles, 8-aligned): the first
    element's first three doubles (NaN for an empty sequence) and the offset after it."""
    pos += -(pos - 4) % 4
    count = _U32.unpack_from(data, pos)[0]
    pos += 4
    if not count:
        return (math.nan,) * 3, pos
    pos += -(pos - 4) % 8
    return _VEC3.unpack_from(data, pos), pos + size * count
