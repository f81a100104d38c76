"""Solar radiation pressure on the debris: an extra force node for laser_station.

A plug-in written from the topic contract alone (docs/plugins.md): rclpy, numpy and the standard
message packages. It answers every ``debris/state`` on its own topic ``srp/force``; the
propagator sums it because the topic is in its ``force_topics``, which ``--replace`` with a new
role name arranges (no code changes):

    laser-station run config/default.yaml \
        --replace srp="{python} examples/srp_force/srp_force.py --ros-args --params-file {params}"

Force (a cannonball model): ``F = -P_sun Cr A s_hat`` in the Sun's light, zero in the Earth's
cylindrical shadow, with ``P_sun = 4.56e-6 N/m^2`` at 1 AU (scaled by (1 AU / d)^2), ``A = pi
R^2`` from ``debris.radius_m``, ``Cr`` = ``reflectivity_coefficient`` (default 1.3) and s_hat
the unit vector from the debris to the Sun. The Sun's direction is the low-precision
ephemeris of the Astronomical Almanac (Vallado 2013, Algorithm 29; about 0.01 deg), in the
mean equator and equinox of date, which is "eci" to well within that accuracy.
"""

from datetime import datetime, timezone
import math
import sys

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

P_SUN_1AU_N_m2 = 4.56e-6  # solar radiation pressure at 1 AU (Vallado 2013, Sec. 8.6.4)
AU_m = 1.495978707e11
R_EARTH_m = 6378137.0
NS_PER_S = 1_000_000_000
QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def sun_position_m(jd: float) -> np.ndarray:
    """Geocentric Sun position (m), mean equator and equinox of date (Vallado Alg. 29)."""
    t = (jd - 2451545.0) / 36525.0
    lam_m = math.radians(280.460 + 36000.771 * t)
    m = math.radians(357.5291092 + 35999.05034 * t)
    lam = lam_m + math.radians(1.914666471 * math.sin(m) + 0.019994643 * math.sin(2 * m))
    r_au = 1.000140612 - 0.016708617 * math.cos(m) - 0.000139589 * math.cos(2 * m)
    eps = math.radians(23.439291 - 0.0130042 * t)
    return r_au * AU_m * np.array([math.cos(lam), math.cos(eps) * math.sin(lam),
                                   math.sin(eps) * math.sin(lam)])


def julian_date(epoch_utc: str) -> float:
    t = datetime.fromisoformat(epoch_utc.replace("Z", "+00:00"))
    if t.tzinfo is None:
        t = t.replace(tzinfo=timezone.utc)
    j2000 = datetime(2000, 1, 1, 12, tzinfo=timezone.utc)
    return 2451545.0 + (t - j2000).total_seconds() / 86400.0


def srp_force_N(r_m: np.ndarray, sun_m: np.ndarray, area_m2: float, cr: float) -> np.ndarray:
    """Cannonball SRP force (N) at debris position r_m; zero in the cylindrical shadow."""
    s = sun_m / np.linalg.norm(sun_m)
    along = float(r_m @ s)
    if along < 0.0 and np.linalg.norm(r_m - along * s) < R_EARTH_m:
        return np.zeros(3)
    to_sun = sun_m - r_m
    d = float(np.linalg.norm(to_sun))
    return -P_SUN_1AU_N_m2 * (AU_m / d) ** 2 * cr * area_m2 * to_sun / d


def param(node: Node, name: str, default):
    if node.has_parameter(name):
        return node.get_parameter(name).value
    return node.declare_parameter(name, default).value


class SrpForce(Node):
    def __init__(self):
        super().__init__("srp", automatically_declare_parameters_from_overrides=True)
        self.jd0 = julian_date(param(self, "orbit.epoch_utc", "2025-01-01T00:00:00Z"))
        self.area_m2 = math.pi * param(self, "debris.radius_m", 0.05) ** 2
        self.cr = param(self, "reflectivity_coefficient", 1.3)
        self.topic = param(self, "topic", "srp/force")
        self.last = None
        self.sub = self.create_subscription(Odometry, "debris/state", self.on_state, QOS)
        self.pub = self.create_publisher(WrenchStamped, self.topic, QOS)

    def on_state(self, msg: Odometry) -> None:
        t_ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        if self.last is not None and self.last[0] == t_ns:
            self.pub.publish(self.last[1])
            return
        p = msg.pose.pose.position
        sun = sun_position_m(self.jd0 + t_ns / NS_PER_S / 86400.0)
        f = srp_force_N(np.array([p.x, p.y, p.z]), sun, self.area_m2, self.cr)
        out = WrenchStamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = "eci"
        out.wrench.force.x, out.wrench.force.y, out.wrench.force.z = (float(c) for c in f)
        self.last = (t_ns, out)
        self.pub.publish(out)


def main():
    rclpy.init(args=sys.argv)
    node = SrpForce()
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
