"""A tracker for the tests, written as a user would, from messages only: it breaks the contract.

argv[1]: inf (a line of sight (inf, 0, 0) m), nan (no track at every step, above epsilon too),
frame (no track, in frame "map"), late (no track stamped 1 ns after the state), early (1 ns
before it); slow keeps the contract (no track at every step) but answers the third step after
SLOW_s, longer than the propagator's resend_s (1 s), shorter than its answer_timeout_s (5 s).
The node is named bad_tracker, so an error that names it names the culprit; its
child_frame_id is the default scenario's station.
"""

import time

from bad_force_node import spin_user_node  # this script's folder is on sys.path[0]
from nav_msgs.msg import Odometry
from rclpy.node import Node

NS_PER_S = 1_000_000_000
SLOW_s = 3.5


class BadTracker(Node):
    def __init__(self, mode):
        super().__init__("bad_tracker")
        self.mode = mode
        self.stamps = set()  # the steps seen
        self.pub = self.create_publisher(Odometry, "tracker/track", 10)
        self.sub = self.create_subscription(Odometry, "debris/state", self.on_state, 10)

    def on_state(self, msg):
        t_ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        if self.mode == "slow" and t_ns not in self.stamps and len(self.stamps) == 2:
            time.sleep(SLOW_s)  # the resent copies of the state wait in the queue meanwhile
        self.stamps.add(t_ns)
        out = Odometry()
        t_ns += {"late": 1, "early": -1}.get(self.mode, 0)
        out.header.stamp.sec, out.header.stamp.nanosec = divmod(t_ns, NS_PER_S)
        out.header.frame_id = "map" if self.mode == "frame" else "eci"
        out.child_frame_id = "thesis_station"  # the default scenario's station
        out.pose.pose.orientation.w = 1.0
        nan = float("nan")
        p, v = out.pose.pose.position, out.twist.twist.linear
        p.x, p.y, p.z = (float("inf"), 0.0, 0.0) if self.mode == "inf" else (nan, nan, nan)
        v.x = v.y = v.z = 0.0 if self.mode == "inf" else nan
        self.pub.publish(out)


def main():
    spin_user_node(lambda args: BadTracker(args[1] if len(args) > 1 else "nan"))


if __name__ == "__main__":
    main()
