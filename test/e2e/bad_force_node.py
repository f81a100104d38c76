"""A force node for the tests, written as a user would, from messages only.

argv[1]: nan (a NaN force), frame (a force in frame "map"), zero (a valid zero force), mute
(on the graph with its publisher, but never answers); argv[2]: the topic (default drag/force).
"""

import sys

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


class BadDrag(Node):
    def __init__(self, mode, topic):
        super().__init__({"zero": "extra_force", "mute": "mute_force"}.get(mode, "bad_drag"))
        self.mode = mode
        self.pub = self.create_publisher(WrenchStamped, topic, 10)
        self.sub = self.create_subscription(Odometry, "debris/state", self.on_state, 10)

    def on_state(self, msg):
        if self.mode == "mute":
            return
        out = WrenchStamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = "map" if self.mode == "frame" else "eci"
        out.wrench.force.x = float("nan") if self.mode == "nan" else 0.0
        self.pub.publish(out)


def spin_user_node(make) -> None:
    """What a user's node script does: rclpy from argv, the node ``make(args)`` of the
    arguments left (ROS ones removed), spun until Ctrl-C or shutdown. Shared by the test
    nodes of this folder."""
    rclpy.init(args=sys.argv)
    node = make(rclpy.utilities.remove_ros_args(sys.argv))
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass


def main():
    spin_user_node(lambda args: BadDrag(args[1] if len(args) > 1 else "nan",
                                        args[2] if len(args) > 2 else "drag/force"))


if __name__ == "__main__":
    main()
