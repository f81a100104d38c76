"""The one boundary between messages and physics types (house style, section 1).

Stamps are integer nanoseconds since the scenario epoch (``builtin_interfaces/Time``: sec and
nanosec); physics takes float seconds ``t_s = t_ns / 1e9``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from sensor_msgs.msg import JointState

from laser_station.ros.contract import BEAM_NAMES, CHILD_FRAME_DEBRIS, FRAME_ECI

if TYPE_CHECKING:
    from laser_station.sim.roles import Beam

NS_PER_S = 1_000_000_000


def time_from_ns(t_ns: int) -> Time:
    """builtin_interfaces/Time from integer nanoseconds (t >= 0)."""
    sec, nanosec = divmod(int(t_ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def ns_from_time(stamp) -> int:
    """Integer nanoseconds from a builtin_interfaces/Time."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def _stamp(header, t_ns: int) -> None:
    header.stamp.sec, header.stamp.nanosec = divmod(int(t_ns), NS_PER_S)


def state_msg(t_ns: int, y: np.ndarray, out: Odometry | None = None) -> Odometry:
    """debris/state: position (m) and velocity (m/s) in eci (``out``: a message to refill)."""
    msg = out
    if msg is None:
        msg = Odometry()
        msg.header.frame_id = FRAME_ECI
        msg.child_frame_id = CHILD_FRAME_DEBRIS
        msg.pose.pose.orientation.w = 1.0
    _stamp(msg.header, t_ns)
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    p.x, p.y, p.z = float(y[0]), float(y[1]), float(y[2])
    v.x, v.y, v.z = float(y[3]), float(y[4]), float(y[5])
    return msg


def state_from_msg(msg: Odometry) -> tuple[int, np.ndarray]:
    """(t_ns, y (6,)) from a debris/state message."""
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    return ns_from_time(msg.header.stamp), np.array([p.x, p.y, p.z, v.x, v.y, v.z])


def track_msg(t_ns: int, station_id: str, los_eci_m: np.ndarray, v_rel_eci_m_s: np.ndarray,
              sigma_m: float = 0.0, out: Odometry | None = None) -> Odometry:
    """tracker/track: line of sight (m) and relative velocity (m/s), eci; NaN = no track.

    ``out``: a message made by an earlier call to refill (its station id and covariance stay).
    """
    msg = out
    if msg is None:
        msg = Odometry()
        msg.header.frame_id = FRAME_ECI
        msg.child_frame_id = station_id
        msg.pose.pose.orientation.w = 1.0
        var = float(sigma_m) ** 2
        cov = [0.0] * 36
        cov[0] = cov[7] = cov[14] = var
        msg.pose.covariance = cov
    _stamp(msg.header, t_ns)
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    p.x, p.y, p.z = float(los_eci_m[0]), float(los_eci_m[1]), float(los_eci_m[2])
    v.x, v.y, v.z = float(v_rel_eci_m_s[0]), float(v_rel_eci_m_s[1]), float(v_rel_eci_m_s[2])
    return msg


def track_from_msg(msg: Odometry) -> tuple[int, np.ndarray, np.ndarray]:
    """(t_ns, los_eci_m, v_rel_eci_m_s) from a tracker/track message."""
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    return (ns_from_time(msg.header.stamp), np.array([p.x, p.y, p.z]),
            np.array([v.x, v.y, v.z]))


def force_msg(t_ns: int, force_eci_N: np.ndarray,
              out: WrenchStamped | None = None) -> WrenchStamped:
    """A force topic message (N, eci), torque zero (``out``: a message to refill)."""
    msg = out
    if msg is None:
        msg = WrenchStamped()
        msg.header.frame_id = FRAME_ECI
    _stamp(msg.header, t_ns)
    f = msg.wrench.force
    f.x, f.y, f.z = float(force_eci_N[0]), float(force_eci_N[1]), float(force_eci_N[2])
    return msg


def force_from_msg(msg: WrenchStamped) -> tuple[int, np.ndarray]:
    """(t_ns, force_eci_N) from a force message."""
    f = msg.wrench.force
    return ns_from_time(msg.header.stamp), np.array([f.x, f.y, f.z])


def force_problem(msg: WrenchStamped, expected_ns: int) -> str | None:
    """Why a force message is refused, or None: stamp, frame and finiteness (the lockstep rule)."""
    t_ns = ns_from_time(msg.header.stamp)
    if t_ns != expected_ns:
        return f"stamp {t_ns} ns, expected the step's stamp {expected_ns} ns"
    if msg.header.frame_id != FRAME_ECI:
        return f"frame_id {msg.header.frame_id!r}, expected {FRAME_ECI!r}"
    f = msg.wrench.force
    if not all(math.isfinite(c) for c in (f.x, f.y, f.z)):
        return f"non-finite force ({f.x}, {f.y}, {f.z}) N"
    return None


def _xyz(v) -> str:
    return f"({v.x:.9g}, {v.y:.9g}, {v.z:.9g})"


def track_values_problem(msg: Odometry) -> str | None:
    """Why a track's values are refused, or None (a track, or no track: a NaN position).

    The contract (``contract.TRACK``): no track is a NaN in all three components of the line
    of sight (``pose.pose.position``), whatever the velocity; a track has a finite line of
    sight (m) and a finite relative velocity (``twist.twist.linear``, m/s), and a line of sight
    of zero length (the debris at the station) is none a tracker can measure.
    """
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    nan = [math.isnan(c) for c in (p.x, p.y, p.z)]
    if all(nan):
        return None
    if any(nan) or not all(math.isfinite(c) for c in (p.x, p.y, p.z)):
        return (f"non-finite line of sight pose.pose.position = {_xyz(p)} m (no track is NaN "
                "in all three)")
    if not all(math.isfinite(c) for c in (v.x, v.y, v.z)):
        return (f"non-finite relative velocity twist.twist.linear = {_xyz(v)} m/s with a "
                f"line of sight {_xyz(p)} m")
    if p.x == 0.0 and p.y == 0.0 and p.z == 0.0:
        return ("zero line of sight pose.pose.position = (0, 0, 0) m (the debris at the "
                "station; no track is NaN)")
    return None


def track_problem(msg: Odometry, expected_ns: int | None) -> str | None:
    """Why a ``tracker/track`` message is refused, or None: stamp, frame, values.

    Parameters
    ----------
    msg : nav_msgs/Odometry
        The track: line of sight (m) and relative velocity (m/s) in eci.
    expected_ns : int or None, ns
        The stamp it must carry (the step's); None: not checked (a consumer that pairs
        tracks with states by stamp judges the stamp itself, ``sim.pairing.StampPairing``).

    Returns
    -------
    str or None
        One clause naming the field and its value (for an error line), or None for a valid
        track or a valid "no track" (NaN position, ``track_values_problem``).
    """
    if expected_ns is not None:
        t_ns = ns_from_time(msg.header.stamp)
        if t_ns != expected_ns:
            return f"header.stamp {t_ns} ns, expected the step's stamp {expected_ns} ns"
    if msg.header.frame_id != FRAME_ECI:
        return f"header.frame_id {msg.header.frame_id[:40]!r}, expected {FRAME_ECI!r}"
    return track_values_problem(msg)


def beam_msg(t_ns: int, beam: Beam, out: JointState | None = None) -> JointState:
    """A ``laser/beam`` message: the Beam's fields as ``name``/``position`` pairs (SI units in
    the names), stamped t_k (``out``: a message to refill)."""
    msg = out
    if msg is None:
        msg = JointState()
        msg.header.frame_id = FRAME_ECI
        msg.name = list(BEAM_NAMES)
    _stamp(msg.header, t_ns)
    msg.position = [float(x) for x in beam]
    return msg


def beam_from_msg(msg: JointState) -> tuple[int, Beam]:
    """(t_ns, Beam) from a ``laser/beam`` message, by name (any order).

    Raises
    ------
    ValueError
        A name of the contract is missing, or the lengths differ.
    """
    # Imported here: sim.roles brings numba, which the recorder (a user of this module)
    # never needs.
    from laser_station.sim.roles import Beam
    names = list(msg.name)
    values = list(msg.position)
    if len(names) != len(values) or any(n not in names for n in BEAM_NAMES):
        raise ValueError(f"laser/beam message with names {names} and {len(values)} values; "
                         f"expected the names {list(BEAM_NAMES)} with one value each")
    by = dict(zip(names, values))
    return ns_from_time(msg.header.stamp), Beam(*(float(by[n]) for n in BEAM_NAMES))
