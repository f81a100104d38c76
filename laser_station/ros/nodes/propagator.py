"""Orbit propagator node: the time master of the lockstep.

| | topic / name | type | meaning |
| --- | --- | --- | --- |
| Output | ``/clock`` | rosgraph_msgs/Clock | simulation time t_k |
| Output | ``debris/state`` | nav_msgs/Odometry | debris state at t_k, eci |
| Output | ``debris/trajectory`` | trajectory_msgs/MultiDOFJointTrajectory | the samples inside the step from t_k (dense output), after it |
| Output | ``laser_station/scenario`` | std_msgs/String | the scenario as run (YAML, latched) |
| Output | ``laser_station/summary`` | std_msgs/String | the run's figures (JSON of ``sim.result.Figures``, latched), at the end |
| Output | ``/diagnostics`` | diagnostic_msgs/DiagnosticArray | step rate, perigee |
| Input | each of ``force_topics`` | geometry_msgs/WrenchStamped | one force (N, eci) stamped t_k per topic |
| Input | each of ``ack_topics`` | std_msgs/Header | the recorder has written step t_k |
| Input | each of ``beam_topics`` | sensor_msgs/JointState | a pulsed laser's step (its heating, for the target's temperature) |
| Input | each station's ``tracker/track`` | nav_msgs/Odometry | observed, not awaited: only its stamp, to name a silent tracker |
| Parameters | the scenario; ``force_topics``, ``laser_force_topics``, ``beam_topics``, ``ack_topics``, ``peer_topics``, ``answer_timeout_s``, ``first_step_timeout_s``, ``resend_s``, ``first_resend_s``, ``start_timeout_s``, ``start_delay_s`` | | |

Each step: publish /clock and the state at t_k, wait for one message stamped t_k on every force
and ack topic, check each (stamp, frame "eci", finite), sum the forces in ``force_topics`` order,
hold the sum over the step and integrate (``sim.lockstep.TimeMaster``, the same object the
in-process engine uses; ``sim.barrier.StepBarrier`` keeps the step's answers and decides on
resends and timeouts). The propagator runs on wall time (never ``use_sim_time``): its watchdog
resends a step that got no complete answer within ``resend_s`` (the first step within
``first_resend_s``: a message lost while the endpoints still match at start-up) and fails,
naming the silent topics and their publishers, after ``answer_timeout_s``. A laser waits for
its station's track: when a laser topic is silent and no track stamped t_k came on that
station's ``tracker/track`` either, the tracker is named first (the laser is not to blame).
After each step it samples the trajectory inside it (``sim.dense.TrajectorySampler``, as the
in-process engine does, from the step's own held integration) and publishes the samples on
``debris/trajectory`` before the next state, for the recorder and the viewer. It refuses to
step, and stops stepping, while another node publishes ``debris/state`` or
``/clock`` on its domain (a second graph), naming that node.
"""

from __future__ import annotations

import math
import struct
import time

from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
import yaml

from laser_station.ros import cdr, contract, convert
from laser_station.ros.nodes.base import (
    EXIT_REFUSED,
    UNKNOWN_NODE,
    UNNAMED,
    ScenarioNode,
    UNNAMED_GRACE_s,
    exit_process,
    publisher_names,
    spin_node,
)
from laser_station.sim import assembly
from laser_station.sim.barrier import StepBarrier
from laser_station.sim.dense import TrajectorySampler
from laser_station.sim.lockstep import StepError, TimeMaster

_STAMP = struct.Struct("<iI")


class PropagatorNode(ScenarioNode):
    """Time master (see the module table)."""

    def __init__(self, name: str = "propagator", **kwargs):
        super().__init__(name, **kwargs)

    def setup(self) -> None:
        """This run's propagator: its scenario, model and endpoints (at construction, and again
        at each warm :meth:`reset`)."""
        s = self.scenario()

        def param(key, default, doc):
            return self.declare_parameter(key, default, ParameterDescriptor(
                description=doc, read_only=True)).value

        lasers = contract.laser_topics(s)
        self.force_topics = list(param("force_topics", lasers + [contract.DRAG_FORCE.name],
                                       "force topics summed every step (WrenchStamped, N, eci)"))
        self.laser_topics = list(param("laser_force_topics", lasers,
                                       "each station's laser force topic, in the order of the "
                                       "scenario's stations (laser on time, delta-v)"))
        # Per station, in station order; "" for a station without a pulsed laser.
        self.beam_topics = list(param("beam_topics", contract.beam_topics(s) or [""],
                                      "each station's laser/beam topic (pulsed lasers; '' for "
                                      "none), in the order of the scenario's stations"))
        self.peer_topics = [t for t in param(
            "peer_topics", [""], "topics that must have a publisher before the first step "
            "besides those awaited (the stations' tracks)") if t]
        self.ack_topics = [t for t in param("ack_topics", [""], "topics (std_msgs/Header) whose "
                                            "step acknowledgements are awaited, e.g. the "
                                            "recorder's") if t]
        answer_timeout_s = param("answer_timeout_s", 5.0,
                                 "a step without all answers after this wall time fails [s]")
        first_step_timeout_s = param(
            "first_step_timeout_s", 60.0, "the first step without all answers after this wall "
            "time fails: start-up (a node that loads or compiles at its first message) [s]")
        resend_s = param("resend_s", 1.0, "resend a step unanswered for this long [s]")
        first_resend_s = param("first_resend_s", 0.1,
                               "resend the first step unanswered for this long (a message "
                               "lost while the graph's endpoints still match) [s]")
        self.start_timeout_s = param("start_timeout_s", 60.0,
                                     "give up if the graph is not connected after this [s]")
        self.start_delay_s = param("start_delay_s", 0.0,
                                   "wait after the graph is connected before the first step "
                                   "[s]")

        self.tm = TimeMaster(assembly.make_orbit_stepper(s), assembly.initial_state(s),
                             round(s.stop.max_duration_s * convert.NS_PER_S),
                             s.station_names(), assembly.target_heat(s))
        self.barrier = StepBarrier(self.force_topics, self.ack_topics, resend_s,
                                   answer_timeout_s, [t for t in self.beam_topics if t],
                                   first_resend_s, max(first_step_timeout_s, answer_timeout_s))
        self.scenario_yaml = yaml.safe_dump(s.to_dict(), sort_keys=False)

        self.force_subs = [self.sub(contract.spec_of(t), self._force_cb(t), topic=t)
                           for t in self.force_topics]
        self.ack_subs = [self.sub(contract.RECORDER_ACK, self._ack_cb(t), topic=t)
                         for t in self.ack_topics]
        self.beam_subs = [self.sub(contract.LASER_BEAM, self._beam_cb(t), topic=t)
                          for t in self.beam_topics if t]
        # Each station's track, by the laser topic that waits for it: observed raw (the stamp
        # only, no deserialisation), never awaited, so that a timeout names a silent tracker.
        self.track_of = {laser: track for laser, track in zip(contract.laser_topics(s),
                                                               contract.track_topics(s))
                         if laser in self.force_topics}
        self.track_ns: dict[str, int | None] = dict.fromkeys(self.track_of.values())
        self.track_subs = [self.sub(contract.TRACK, self._track_cb(t), topic=t, raw=True)
                           for t in self.track_of.values()]
        # The dense output, as the engine samples it (sim.engine.simulate); None: no samples.
        dense = TrajectorySampler(self.tm.stepper.step_policy.models, s.station_names(),
                                  s.output.sample_s, s.output.pass_sample_s, s.output.max_rows)
        self.dense = dense if dense.enabled else None
        self._first_sample = None
        self.clock_pub = self.pub(contract.CLOCK)
        self.state_pub = self.pub(contract.STATE)
        self.trajectory_pub = self.pub(contract.TRAJECTORY)
        self.scenario_pub = self.pub(contract.SCENARIO)
        self.summary_pub = self.pub(contract.SUMMARY)
        self.watchdog = self.create_timer(0.05, self.on_watchdog)

        self.started = False
        self._clock_msg, self._state = Clock(), None
        self._stepping_wall0 = math.nan
        self._t0_wall = time.monotonic()
        self._ready_wall = None
        self._rate_t0 = (time.monotonic(), 0)
        self._unnamed_since = None

    def on_built(self) -> None:
        # A warm graph's run: every peer is built and matched already; look now rather
        # than at the watchdog's first turn.
        self.on_watchdog()

    # --- start-up and watchdog (wall time) ---------------------------------------------------

    def _missing_peers(self) -> list[str]:
        # A publisher counts once its node is known too (the graph learns endpoints and node
        # names separately): an error about its message names it.
        missing = [f"a publisher on {t}" for t in self.force_topics + self.ack_topics
                   + [b for b in self.beam_topics if b] + self.peer_topics
                   if not self._known_publisher(t)]
        if self.count_subscribers(contract.STATE.name) == 0:
            missing.append(f"a subscriber on {contract.STATE.name}")
        if self.count_subscribers(contract.SUMMARY.name) == 0:
            # The summary leaves with this process: someone (the orchestrator's monitor, a
            # recorder) must be listening before the run starts, or a short run ends unheard.
            missing.append(f"a subscriber on {contract.SUMMARY.name}")
        return missing

    def _known_publisher(self, topic: str) -> bool:
        infos = self.get_publishers_info_by_topic(self.resolve_topic_name(topic))
        return bool(infos) and all(i.node_name != UNKNOWN_NODE for i in infos)

    def other_time_masters(self) -> list[str]:
        """Nodes other than this one that publish ``debris/state`` or ``/clock`` on this
        domain (a second graph), by name; an endpoint whose node is not known yet counts once
        it has been seen for ``UNNAMED_GRACE_s``."""
        now = time.monotonic()
        me = self.get_fully_qualified_name()
        others, unnamed = set(), False
        for topic in (contract.STATE.in_network(), contract.CLOCK.name):
            names = publisher_names(self, topic)
            if me in names:
                names.remove(me)  # one is ours; a second of our name is another node's
            unnamed |= UNNAMED in names
            others |= set(names) - {UNNAMED}
        if not unnamed:
            self._unnamed_since = None
        elif self._unnamed_since is None:
            self._unnamed_since = now
        elif now - self._unnamed_since > UNNAMED_GRACE_s:
            others.add(UNNAMED)
        return sorted(others)

    def on_watchdog(self) -> None:
        if self.done:
            return
        now = time.monotonic()
        others = self.other_time_masters()
        if others:
            # Two time masters on one domain: each one's nodes would answer, and its recorder
            # record, the other's states. A run already stepping stops as well: it cannot
            # tell whether states of the other reached its recorder.
            self.fail(f"another graph on ROS domain {self.context.get_domain_id()}: "
                      f"{', '.join(others)[:120]} also publishes {contract.STATE.name} or "
                      f"{contract.CLOCK.name}; refusing to step (one run a domain id)")
            return
        if not self.started:
            missing = self._missing_peers()
            # A heartbeat while waiting (at most one a second): the orchestrator's silence
            # watchdog counts from it, and a person sees what is missing.
            self.publish_status(DiagnosticStatus.OK, "waiting for the graph",
                                {"missing": ", ".join(missing) or "none"}, force=False)
            if missing:
                self._ready_wall = None
                if now - self._t0_wall > self.start_timeout_s:
                    self.fail(f"graph not connected after {self.start_timeout_s:g} s: missing "
                              + ", ".join(missing))
                return
            if self._ready_wall is None:
                self._ready_wall = now
            if now - self._ready_wall >= self.start_delay_s:
                self.started = True
                self._stepping_wall0 = time.monotonic()
                self.scenario_pub.publish(String(data=self.scenario_yaml))
                self.get_logger().info(f"graph connected; stepping (force topics "
                                       f"{self.force_topics}, acks {self.ack_topics})")
                if self.dense is not None:  # the run's first state is a sample
                    self.dense.start(self.tm.t_ns, self.tm.y)
                    self._first_sample = (self.tm.t_ns, self.tm.y.copy())
                self._publish_step()
            return
        self._status()  # a heartbeat also while a step waits for its answers (throttled)
        decision = self.barrier.poll(now)
        if decision == "timeout":
            self.fail(self._timeout_message())
        elif decision == "resend":
            if self.barrier.opened > 1:  # the first step's are counted in "first step answered"
                self.get_logger().warning(f"resending step t = {self.tm.t_s:.3f} s: no answer "
                                          f"yet on {', '.join(self.barrier.missing())}")
            self.barrier.resent(now)
            self._publish_state()

    def _timeout_message(self) -> str:
        """The step's silent topics and their publishers; a laser whose station's track of the
        step never came is waiting for its tracker: the tracker first, with its last stamp."""
        t_ns = self.tm.t_ns
        head = (f"no answer to step t = {self.tm.t_s:.3f} s within "
                f"{self.barrier.step_timeout_s:g} s")
        missing = self.barrier.missing()
        blocked = [t for t in missing if t in self.track_of
                   and self.track_ns[self.track_of[t]] != t_ns]
        rest = "; ".join(f"{t} (publisher: {self.publishers_of(t)})"
                         for t in missing if t not in blocked)
        if not blocked:
            return f"{head} from: {rest}"
        why = []
        for laser in blocked:
            track, last = self.track_of[laser], self.track_ns[self.track_of[laser]]
            why.append(f"no track stamped {t_ns} ns on {track} (publisher: "
                       f"{self.publishers_of(track)}; "
                       + ("none yet" if last is None else f"the last stamped {last} ns")
                       + f"), which {laser} (publisher: {self.publishers_of(laser)}) waits for")
        return f"{head}: " + "; ".join(why) + (f"; missing too: {rest}" if rest else "")

    # --- the lockstep --------------------------------------------------------------------------

    def _publish_step(self) -> None:
        self.barrier.open(self.tm.t_ns, time.monotonic())
        self._publish_state()

    def _publish_state(self) -> None:
        self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = divmod(self.tm.t_ns,
                                                                          convert.NS_PER_S)
        self.clock_pub.publish(self._clock_msg)
        self._state = convert.state_msg(self.tm.t_ns, self.tm.y, out=self._state)
        self.state_pub.publish(self._state)

    def _force_cb(self, topic):
        def cb(msg):
            t_ns = convert.ns_from_time(msg.header.stamp)
            if t_ns < self.tm.t_ns or topic in self.barrier.forces:
                return  # an answer to a resent or an earlier step
            problem = convert.force_problem(msg, self.tm.t_ns)
            if problem:
                self.fail(f"refused a message on {topic} from {self.publishers_of(topic)}: "
                          f"{problem}", EXIT_REFUSED)
                return
            if self.barrier.offer_force(topic, t_ns, convert.force_from_msg(msg)[1]):
                self._try_advance()
        return cb

    def _beam_cb(self, topic):
        def cb(msg):
            try:
                t_ns, beam = convert.beam_from_msg(msg)
            except ValueError as exc:
                self.fail(f"refused a message on {topic} from {self.publishers_of(topic)}: "
                          f"{exc}", EXIT_REFUSED)
                return
            if self.barrier.offer_data(topic, t_ns, beam):
                self._try_advance()
        return cb

    def _track_cb(self, topic):
        def cb(data):
            # CDR: the 4-byte encapsulation, then header.stamp (int32 sec, uint32 nanosec).
            sec, nanosec = _STAMP.unpack_from(data, 4)
            self.track_ns[topic] = sec * convert.NS_PER_S + nanosec
        return cb

    def _ack_cb(self, topic):
        def cb(msg):
            if self.barrier.offer_ack(topic, convert.ns_from_time(msg.stamp)):
                self._try_advance()
        return cb

    def _try_advance(self) -> None:
        if not self.barrier.complete or self.done:
            return
        if self.tm.final:
            self.finish()
            return
        try:
            beams = None
            if self.tm.ledger.heat is not None:
                beams = [self.barrier.data[t] if t else None for t in self.beam_topics]
            t0_ns, seen0 = self.tm.t_ns, self._seen()
            self.tm.advance(self.barrier.ordered_forces(), self.laser_topics, beams)
            if self.dense is not None:
                self._publish_samples(t0_ns, seen0)
        except StepError as exc:
            self.fail(f"{exc}" if exc.culprit is None else
                      f"{exc} (from {self.publishers_of(exc.culprit)})")
            return
        if self.tm.steps == 1:  # start-up latency, for people and for tests that wait on it
            self.get_logger().info(f"first step answered after "
                                   f"{time.monotonic() - self._stepping_wall0:.2f} s "
                                   f"({self.barrier.resends} resends)")
        self._publish_step()
        self._status()

    def _seen(self) -> bool:
        """A station sees the debris at the current state (the ledger's passes)."""
        return any(t.visible for t in self.tm.ledger.stations.values())

    def _publish_samples(self, t0_ns: int, seen0: bool) -> None:
        """The samples inside the step just taken from ``t0_ns`` (``sim.dense``'s
        ``sample_step``, the call ``sim.engine.simulate`` makes), on ``debris/trajectory``
        (none: nothing)."""
        points = self.dense.sample_step(self.tm, seen0 or self._seen(), collect=True)
        if self._first_sample is not None:
            points.insert(0, self._first_sample)
            self._first_sample = None
        if points:
            self.trajectory_pub.publish(cdr.trajectory(t0_ns, points))

    def _status(self) -> None:
        tm = self.tm
        now = time.monotonic()
        t0, k0 = self._rate_t0
        values = {"t_s": tm.t_s, "sim_steps": tm.steps, "resends": self.barrier.resends,
                  "perigee_altitude_km": tm.perigee_altitude_m / 1e3,
                  "engagements": sum(t.engagements for t in tm.ledger.stations.values()),
                  "steps_per_s": (tm.steps - k0) / max(now - t0, 1e-9)}
        if now - t0 > 2.0:
            self._rate_t0 = (now, tm.steps)
        self.publish_status(DiagnosticStatus.OK, "stepping", values, force=False)

    def finish(self) -> None:
        """The stop condition holds and the final step is answered: publish the summary, exit 0."""
        fig = self.tm.figures()
        if self._first_sample is not None:  # a run that ended before its first step
            self.trajectory_pub.publish(cdr.trajectory(self._first_sample[0],
                                                       [self._first_sample]))
            self._first_sample = None
        self.summary_pub.publish(String(data=fig.to_json(
            {"stepping_wall_s": time.monotonic() - self._stepping_wall0})))
        self.publish_status(DiagnosticStatus.OK, "finished", {
            "t_s": self.tm.t_s, "sim_steps": self.tm.steps, "resends": self.barrier.resends})
        # Give the summary a moment to leave before the process ends (acks come with Fast DDS's
        # heartbeat, seconds later, so this is not a full wait; the bag holds every step anyway
        # and the bag reader replays them through the same Ledger when the summary is missing).
        self.summary_pub.wait_for_all_acked(Duration(seconds=0.3))
        self.trajectory_pub.wait_for_all_acked(Duration(seconds=0.3))
        self.get_logger().info(
            f"finished at t = {self.tm.t_s:.1f} s after {self.tm.steps} steps "
            f"({'de-orbited' if self.tm.reached else 'time limit'})")
        self.stop(0)


def main(args=None) -> int:
    return spin_node(PropagatorNode, args)


if __name__ == "__main__":
    exit_process(main())
