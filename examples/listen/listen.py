"""Listen to a running graph: print the debris' state and the laser force as they go by.

    .venv/bin/python examples/listen/listen.py DOMAIN_ID

DOMAIN_ID is the one `laser-station run` prints at its start ("run on ROS_DOMAIN_ID=N") and
keeps in summary.json (ros_domain_id). Any topic of docs/topics.md can be heard the same way;
listening never slows the run (the lockstep waits only for the nodes it is configured with).
"""

import os
import sys

os.environ["ROS_DOMAIN_ID"] = sys.argv[1]
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # a run on this host

from geometry_msgs.msg import WrenchStamped  # noqa: E402 - after the domain id is set
from nav_msgs.msg import Odometry  # noqa: E402
import rclpy  # noqa: E402

rclpy.init()
node = rclpy.create_node("listener")


def on_state(msg):
    p = msg.pose.pose.position
    r_km = (p.x * p.x + p.y * p.y + p.z * p.z) ** 0.5 / 1e3
    print(f"t = {msg.header.stamp.sec:6d} s  |r| = {r_km:8.2f} km", flush=True)


def on_laser(msg):
    f = msg.wrench.force
    if f.x or f.y or f.z:
        print(f"t = {msg.header.stamp.sec:6d} s  laser firing: "
              f"{(f.x * f.x + f.y * f.y + f.z * f.z) ** 0.5:.3f} N", flush=True)


node.create_subscription(Odometry, "debris/state", on_state, 10)
node.create_subscription(WrenchStamped, "laser/force", on_laser, 10)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, BrokenPipeError):  # Ctrl-C, or `| head` has read enough
    pass
