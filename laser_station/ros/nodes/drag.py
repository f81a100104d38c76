"""Drag model node.

| | topic / name | type | meaning |
| --- | --- | --- | --- |
| Input | ``debris/state`` | nav_msgs/Odometry | debris state at t_k, eci |
| Output | ``drag/force`` | geometry_msgs/WrenchStamped | drag force (N), eci, stamped t_k |
| Output | ``/diagnostics`` | diagnostic_msgs/DiagnosticArray | density, force |
| Parameters | ``debris.*``, ``atmosphere.*``, ``orbit.epoch_utc`` | | the scenario keys |
"""

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np

from laser_station.ros import contract, convert
from laser_station.ros.nodes.base import ScenarioNode, exit_process, spin_node
from laser_station.sim import assembly


class DragNode(ScenarioNode):
    """Answers every debris state with the drag force (see the module table)."""

    def __init__(self, name: str = "drag", **kwargs):
        super().__init__(name, **kwargs)

    def setup(self) -> None:
        """This run's drag: its scenario, model and endpoints (at construction, and again
        at each warm :meth:`reset`)."""
        s = self.scenario()
        self.drag = assembly.make_drag(s)
        self.state_sub = self.sub(contract.STATE, self.on_state)
        self.force_pub = self.pub(contract.DRAG_FORCE)
        self._msg = None  # the outgoing message, refilled every step

    def on_state(self, msg) -> None:
        t_ns, y = convert.state_from_msg(msg)
        if self.repeat_answer(self.force_pub, t_ns):
            return
        f = self.drag.force(t_ns / convert.NS_PER_S, y[:3], y[3:])
        self._msg = convert.force_msg(t_ns, f, out=self._msg)
        self.answer(self.force_pub, t_ns, self._msg)
        self.publish_status(DiagnosticStatus.OK, "drag",
                            {"t_s": t_ns / convert.NS_PER_S,
                             "drag_force_N": float(np.linalg.norm(f))}, force=False)


def main(args=None) -> int:
    return spin_node(DragNode, args)


if __name__ == "__main__":
    exit_process(main())
