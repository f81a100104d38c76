"""A ground tracker with measurement noise, a range-dependent detection probability and track loss.

A laser_station plug-in written from the topic contract alone (docs/plugins.md): it needs rclpy,
numpy and the standard message packages, nothing of laser_station.

    laser-station run config/default.yaml \
        --replace tracker="{python} examples/noisy_tracker/noisy_tracker.py --ros-args \
                           --params-file {params}"

Every ``debris/state`` (stamped t_k) gets exactly one ``tracker/track`` stamped t_k, in "eci":
- below epsilon (``laser.min_elevation_deg``): a NaN position (no track);
- above it, the sensor detects the debris with probability
  ``p_d(r) = detection_p_max / (1 + (r / detection_range_50_m) ** detection_steepness)``;
  ``confirm_detections`` detections in a row confirm a track; while confirmed, a miss coasts
  the last measurement (straight line), and ``lose_after_misses`` misses in a row lose it
  (NaN again until it is confirmed anew);
- a measurement is the true line of sight plus Gaussian noise (``noise_sigma_m`` per axis,
  ``noise_sigma_m_s`` on the relative velocity); the pose covariance says so.
A resent state (same stamp) gets the same message again; the random stream (``seed``) advances
once per new step, so a run is reproducible.
"""

from datetime import datetime, timezone
import math
import sys

from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

# WGS84 (NIMA TR8350.2) and GMST (IAU 1982, Vallado 2013 Eq. 3-45): the frame "eci" of the
# contract is the true equator, mean equinox of date; Earth-fixed is eci rotated by GMST.
A_WGS84_m = 6378137.0
F_WGS84 = 1.0 / 298.257223563
E2_WGS84 = F_WGS84 * (2.0 - F_WGS84)
GMST_COEFFS_s = (67310.54841, 876600.0 * 3600.0 + 8640184.812866, 0.093104, -6.2e-6)
OMEGA_rad_s = GMST_COEFFS_s[1] / (36525.0 * 86400.0) * 2.0 * math.pi / 86400.0
NS_PER_S = 1_000_000_000

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def gmst_rad(epoch_utc: str) -> float:
    """GMST at an ISO 8601 UTC epoch (UT1 = UTC)."""
    t = datetime.fromisoformat(epoch_utc.replace("Z", "+00:00"))
    if t.tzinfo is None:
        t = t.replace(tzinfo=timezone.utc)
    j2000 = datetime(2000, 1, 1, 12, tzinfo=timezone.utc)
    centuries = (t - j2000).total_seconds() / 86400.0 / 36525.0
    c0, c1, c2, c3 = GMST_COEFFS_s
    s = c0 + centuries * (c1 + centuries * (c2 + centuries * c3))
    return (s % 86400.0) * 2.0 * math.pi / 86400.0


def station_ecef_m(lat_rad: float, lon_rad: float, alt_m: float) -> np.ndarray:
    """WGS84 geodetic to Earth-fixed (m)."""
    n = A_WGS84_m / math.sqrt(1.0 - E2_WGS84 * math.sin(lat_rad) ** 2)
    return np.array([(n + alt_m) * math.cos(lat_rad) * math.cos(lon_rad),
                     (n + alt_m) * math.cos(lat_rad) * math.sin(lon_rad),
                     (n * (1.0 - E2_WGS84) + alt_m) * math.sin(lat_rad)])


def rot_z(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def param(node: Node, name: str, default):
    """A parameter from the file (if there) or its default."""
    if node.has_parameter(name):
        return node.get_parameter(name).value
    return node.declare_parameter(name, default).value


class NoisyTracker(Node):
    def __init__(self):
        super().__init__("tracker", automatically_declare_parameters_from_overrides=True)
        lat = math.radians(param(self, "station.latitude_deg", 60.0))
        lon = math.radians(param(self, "station.longitude_deg", 30.0))
        self.station_id = param(self, "station.name", "station")
        self.r_st_ecef = station_ecef_m(lat, lon, param(self, "station.altitude_m", 0.0))
        self.up_ecef = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon),
                                 math.sin(lat)])
        self.theta0 = gmst_rad(param(self, "orbit.epoch_utc", "2025-01-01T00:00:00Z"))
        self.min_el = math.radians(param(self, "laser.min_elevation_deg", 30.0))
        self.sigma_m = param(self, "noise_sigma_m", 20.0)
        self.sigma_m_s = param(self, "noise_sigma_m_s", 0.5)
        self.p_max = param(self, "detection_p_max", 0.98)
        self.r50_m = param(self, "detection_range_50_m", 450e3)
        self.steep = param(self, "detection_steepness", 16.0)
        self.confirm = param(self, "confirm_detections", 3)
        self.lose_after = param(self, "lose_after_misses", 5)
        self.rng = np.random.default_rng(param(self, "seed", 1))
        self.hits = self.misses = 0
        self.confirmed = False
        self.last_meas = None  # (t_s, los, v_rel) of the last detection
        self.last = None  # (stamp ns, message): the answer to a resent state
        self.sub = self.create_subscription(Odometry, "debris/state", self.on_state, QOS)
        self.pub = self.create_publisher(Odometry, "tracker/track", QOS)

    def geometry(self, t_s: float, r: np.ndarray, v: np.ndarray):
        """Line of sight (m), relative velocity (m/s) in eci, elevation (rad)."""
        rot = rot_z(self.theta0 + OMEGA_rad_s * t_s)
        r_st = rot @ self.r_st_ecef
        v_st = np.cross([0.0, 0.0, OMEGA_rad_s], r_st)
        los, vrel = r - r_st, v - v_st
        el = math.asin(float(np.dot(rot @ self.up_ecef, los) / np.linalg.norm(los)))
        return los, vrel, el

    def measure(self, t_s: float, r: np.ndarray, v: np.ndarray):
        """The track at t_s: (los, v_rel) or None (no track)."""
        los, vrel, el = self.geometry(t_s, r, v)
        draw = self.rng.random()  # one draw per step, visible or not: reproducible
        noise = self.rng.normal(size=6)
        if el < self.min_el:
            self.hits = self.misses = 0
            self.confirmed, self.last_meas = False, None
            return None
        rng_m = float(np.linalg.norm(los))
        p_d = self.p_max / (1.0 + (rng_m / self.r50_m) ** self.steep)
        if draw < p_d:
            self.hits, self.misses = self.hits + 1, 0
            meas = (t_s, los + self.sigma_m * noise[:3], vrel + self.sigma_m_s * noise[3:])
            self.last_meas = meas
            if self.hits >= self.confirm:
                self.confirmed = True
            return meas[1:] if self.confirmed else None
        self.hits, self.misses = 0, self.misses + 1
        if self.confirmed and self.misses < self.lose_after and self.last_meas is not None:
            t0, los0, vrel0 = self.last_meas
            return los0 + vrel0 * (t_s - t0), vrel0  # coast
        self.confirmed = False
        return None

    def on_state(self, msg: Odometry) -> None:
        t_ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        if self.last is not None and self.last[0] == t_ns:
            self.pub.publish(self.last[1])  # the resend rule: the same answer again
            return
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        tr = self.measure(t_ns / NS_PER_S, np.array([p.x, p.y, p.z]), np.array([v.x, v.y, v.z]))
        out = Odometry()
        out.header.stamp = msg.header.stamp  # exactly the step's stamp
        out.header.frame_id = "eci"
        out.child_frame_id = self.station_id
        out.pose.pose.orientation.w = 1.0
        los, vrel = tr if tr is not None else (np.full(3, np.nan), np.full(3, np.nan))
        pos = out.pose.pose.position
        pos.x, pos.y, pos.z = (float(c) for c in los)
        vel = out.twist.twist.linear
        vel.x, vel.y, vel.z = (float(c) for c in vrel)
        cov = [0.0] * 36
        cov[0] = cov[7] = cov[14] = self.sigma_m ** 2
        out.pose.covariance = cov
        self.last = (t_ns, out)
        self.pub.publish(out)


def main():
    rclpy.init(args=sys.argv)
    node = NoisyTracker()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    main()
