"""The built-in tracker, except that its first answer comes SLEEP_S late (a node that loads a
catalogue, a model or compiled code at its first message, or a machine under load): issue 18's
slow start, which must count against the start-up budget, not the step watchdog.

As a script (``--replace tracker="PYTHON THIS_FILE {params}"``): argv after the script are the
node's ROS arguments; as a class (``composed=True, node_classes={"tracker":
"THIS_FILE:SlowStartTracker"}``), its sleep also holds every other node of the composed
process, the propagator's heartbeat included.
"""

import time

from laser_station.ros.nodes.base import exit_process, spin_node
from laser_station.ros.nodes.tracker import TrackerNode

SLEEP_S = 20.0


class SlowStartTracker(TrackerNode):
    def on_state(self, msg) -> None:
        if not getattr(self, "slept", False):
            self.slept = True
            time.sleep(SLEEP_S)
        super().on_state(msg)


if __name__ == "__main__":
    exit_process(spin_node(SlowStartTracker))
