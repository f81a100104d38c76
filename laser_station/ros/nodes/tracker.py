"""Ground tracker node.

| | topic / name | type | meaning |
| --- | --- | --- | --- |
| Input | ``debris/state`` | nav_msgs/Odometry | debris state at t_k, eci |
| Output | ``tracker/track`` | nav_msgs/Odometry | line of sight and relative velocity, eci; NaN below epsilon |
| Output | ``/diagnostics`` | diagnostic_msgs/DiagnosticArray | visible, elevation, passes |
| Parameters | ``orbit.epoch_utc``, ``station.*``, ``laser.min_elevation_deg`` | | the scenario keys |
"""

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np

from laser_station.ros import contract, convert
from laser_station.ros.nodes.base import ScenarioNode, exit_process, spin_node
from laser_station.sim import assembly


class TrackerNode(ScenarioNode):
    """Answers every debris state with a track (see the module table)."""

    def __init__(self, name: str = "tracker", **kwargs):
        super().__init__(name, **kwargs)

    def setup(self) -> None:
        """This run's tracker: its scenario, model and endpoints (at construction, and again
        at each warm :meth:`reset`)."""
        s = self.scenario()
        self.tracker = assembly.make_tracker(s)
        self.station_id = s.station.name
        self.state_sub = self.sub(contract.STATE, self.on_state)
        self.track_pub = self.pub(contract.TRACK)
        self._msg = None  # the outgoing message, refilled every step

    def on_state(self, msg) -> None:
        t_ns, y = convert.state_from_msg(msg)
        if self.repeat_answer(self.track_pub, t_ns):
            return
        tr = self.tracker.track(t_ns / convert.NS_PER_S, y[:3], y[3:])
        self._msg = convert.track_msg(t_ns, self.station_id, tr.los_eci_m, tr.v_rel_eci_m_s,
                                      out=self._msg)
        self.answer(self.track_pub, t_ns, self._msg)
        self.publish_status(DiagnosticStatus.OK, "tracking" if tr.visible else "no track",
                            {"t_s": t_ns / convert.NS_PER_S, "visible": tr.visible,
                             "elevation_deg": float(np.degrees(tr.elevation_rad))},
                            force=False)


def main(args=None) -> int:
    return spin_node(TrackerNode, args)


if __name__ == "__main__":
    exit_process(main())
