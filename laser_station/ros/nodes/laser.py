"""Laser controller node.

| | topic / name | type | meaning |
| --- | --- | --- | --- |
| Input | ``tracker/track`` | nav_msgs/Odometry | line of sight at t_k (NaN: no track) |
| Input | ``debris/state`` | nav_msgs/Odometry | debris state at t_k (for "never after the perigee target") |
| Output | ``laser/force`` | geometry_msgs/WrenchStamped | ablation force (N), eci, stamped t_k; zero when not firing |
| Output | ``laser/beam`` | sensor_msgs/JointState | ``laser.model: pulsed`` only: fluence, spot, Cm, heating power, target temperature, stamped t_k |
| Output | ``/diagnostics`` | diagnostic_msgs/DiagnosticArray | firing, engagements, passes (pulsed: fluence, spot, Cm, temperature) |
| Parameters | ``laser.*``, ``debris.*``, ``stop.perigee_altitude_km`` | | the scenario keys |

The track and the state of one step are paired by their stamp; the answer goes out when both
have arrived. A track the contract refuses (``convert.track_problem``: non-finite, a zero line
of sight, a frame other than "eci") or stamped with no state's stamp (``StampPairing.stray``:
off by as little as 1 ns) ends the node at once (exit status 3) with one line naming the topic,
its publisher, the field and the value: the tracker is named, not this node.
"""

from diagnostic_msgs.msg import DiagnosticStatus

from laser_station.ros import contract, convert
from laser_station.ros.nodes.base import EXIT_REFUSED, ScenarioNode, exit_process, spin_node
from laser_station.sim import assembly
from laser_station.sim.ledger import perigee_altitude_m, perigee_reached
from laser_station.sim.pairing import StampPairing
from laser_station.sim.roles import Track

_TRACK, _STATE = 0, 1


class LaserNode(ScenarioNode):
    """Fires along the line of sight under the engagement policy (see the module table)."""

    def __init__(self, name: str = "laser", **kwargs):
        super().__init__(name, **kwargs)

    def setup(self) -> None:
        """This run's laser: its scenario, model and endpoints (at construction, and again
        at each warm :meth:`reset`)."""
        s = self.scenario()
        self.laser = assembly.make_laser(s)
        # The stop rule as the time master's ledger has it (its model's mu and Earth).
        self.model = assembly.force_model(s)
        self.target_altitude_m = assembly.perigee_target_m(s) - self.model.r_earth_m
        self.track_sub = self.sub(contract.TRACK, self.on_track)
        self.state_sub = self.sub(contract.STATE, self.on_state)
        self.force_pub = self.pub(contract.LASER_FORCE)
        self.pulsed = s.laser.model == "pulsed"
        self.beam_pub = self.pub(contract.LASER_BEAM) if self.pulsed else None
        self._beam_msg = None
        self.pairing = StampPairing(reference=_STATE)
        self._msg = None  # the outgoing message, refilled every step
        self._reported = (-1, -1)

    def on_track(self, msg) -> None:
        if self.done:  # refused already: one error line
            return
        problem = convert.track_problem(msg, None)  # the stamp: by the pairing
        if problem:
            self._refuse(problem)
            return
        t_ns, los, vrel = convert.track_from_msg(msg)
        pair = self.pairing.add(_TRACK, t_ns, (los, vrel))
        if not self._stray():
            self._answer(t_ns, pair)

    def on_state(self, msg) -> None:
        if self.done:
            return
        t_ns, y = convert.state_from_msg(msg)
        pair = self.pairing.add(_STATE, t_ns, y)
        if not self._stray():
            self._answer(t_ns, pair)

    def _stray(self) -> bool:
        """A held track no state can pair: refused (True)."""
        stray = self.pairing.stray()
        if stray is not None:
            self._refuse(f"header.stamp {stray[0]} ns is no debris/state's stamp (the "
                         f"step's state is stamped {stray[1]} ns): copy the state's stamp")
        return stray is not None

    def _refuse(self, problem: str) -> None:
        topic = self.track_sub.topic_name
        # The first track may come before the tracker is known by name: wait for it (this
        # node ends anyway).
        self.fail(f"refused a message on {topic} from {self.publishers_of(topic, 2.0)}: "
                  f"{problem}", EXIT_REFUSED)

    def _answer(self, t_ns: int, pair) -> None:
        if pair is None:
            if self.pairing.answered(t_ns):  # a resent step: the same answer
                if self.pulsed:
                    self.beam_pub.publish(self._beam_msg)
                self.force_pub.publish(self._msg)
            return
        (los, vrel), y = pair
        track = Track.received(t_ns / convert.NS_PER_S, los, vrel)
        reached = perigee_reached(perigee_altitude_m(y, self.model), self.target_altitude_m)
        f, firing = self.laser.command(track, perigee_reached=reached)
        values = {}
        if self.pulsed:
            beam = self.laser.beam
            self._beam_msg = convert.beam_msg(t_ns, beam, out=self._beam_msg)
            self.beam_pub.publish(self._beam_msg)
            values = dict(zip(contract.BEAM_NAMES, beam))
        self._msg = convert.force_msg(t_ns, f, out=self._msg)
        self.force_pub.publish(self._msg)
        p = self.laser.policy
        counts = (p.engagements, p.passes)
        self.publish_status(DiagnosticStatus.OK, "firing" if firing else "idle",
                            {"t_s": t_ns / convert.NS_PER_S, "firing": firing,
                             "engagements": p.engagements, "passes": p.passes, **values},
                            force=counts != self._reported or reached)
        self._reported = counts


def main(args=None) -> int:
    return spin_node(LaserNode, args)


if __name__ == "__main__":
    exit_process(main())
