"""The viewer's messages: ``app.scene`` shapes as visualization_msgs/MarkerArray, the
sub-satellite point as sensor_msgs/NavSatFix, the numbers to plot as sensor_msgs/JointState
(the recorder publishes and records them)."""

from __future__ import annotations

from sensor_msgs.msg import JointState, NavSatFix, NavSatStatus
from visualization_msgs.msg import Marker, MarkerArray

from laser_station.ros import contract, convert

_KINDS = {"sphere": Marker.SPHERE, "line_strip": Marker.LINE_STRIP,
          "line_list": Marker.LINE_LIST, "text": Marker.TEXT_VIEW_FACING}


def marker_array(t_ns: int, shapes) -> MarkerArray:
    """A MarkerArray of ``app.scene`` shapes, stamped ``t_ns``, frame eci, a DELETEALL first."""
    sec, nanosec = divmod(t_ns, convert.NS_PER_S)
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = contract.FRAME_ECI
    clear.header.stamp.sec, clear.header.stamp.nanosec = sec, nanosec
    out = [clear]
    for sh in shapes:
        m = Marker(ns=sh.ns, id=sh.id, type=_KINDS[sh.kind], action=Marker.ADD, text=sh.text)
        m.header.frame_id = contract.FRAME_ECI
        m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
        m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in
                                                                 sh.position)
        m.pose.orientation.w = 1.0
        m.scale.x, m.scale.y, m.scale.z = (float(v) for v in sh.scale)
        m.color.r, m.color.g, m.color.b, m.color.a = (float(v) for v in sh.colour)
        m.frame_locked = False
        if sh.points is not None:
            pts = []
            for x, y, z in sh.points.tolist():
                p = type(m.pose.position)()
                p.x, p.y, p.z = x, y, z
                pts.append(p)
            m.points = pts
        out.append(m)
    return MarkerArray(markers=out)


def navsat_fix(t_ns: int, lat_deg: float, lon_deg: float, height_m: float) -> NavSatFix:
    """The debris' sub-satellite point (geodetic, WGS84) stamped ``t_ns``."""
    fix = NavSatFix()
    fix.header.frame_id = contract.VIZ_FIX.frame
    fix.header.stamp.sec, fix.header.stamp.nanosec = divmod(t_ns, convert.NS_PER_S)
    fix.status.status = NavSatStatus.STATUS_FIX
    fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
    fix.latitude, fix.longitude, fix.altitude = float(lat_deg), float(lon_deg), float(height_m)
    return fix


def orbit_state(t_ns: int, names, values) -> JointState:
    """``viz/orbit``: the numbers to plot, as names and values, stamped ``t_ns``."""
    msg = JointState(name=list(names), position=[float(v) for v in values])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, convert.NS_PER_S)
    return msg
