"""The orchestrator's own node on a run's graph: graph queries, the propagator's heartbeat and
progress from /diagnostics, and its final figures from the summary topic; in a run without a
recorder it also follows the lockstep streams (the state, each station's track, laser force
and beam, the drag) and builds the time series from them as the bag's reader does
(``bag.steps_of``, ``bag.series_of``: the same StepRecorder and SeriesRule as the engine). It
is never part of the lockstep."""

from __future__ import annotations

import math
import time

from laser_station.ros import contract, transport
from laser_station.ros.nodes.base import UNNAMED, PrivateNode, publisher_names
from laser_station.scenario import Scenario
from laser_station.sim import assembly
from laser_station.sim.result import Figures, SimResult


class Monitor:
    """The orchestrator's own node: graph queries and /diagnostics (never in the lockstep)."""

    def __init__(self, domain_id: int, env: dict):
        # The nodes' environment (:func:`node_env`: transport, ROS_LOG_DIR) while rclpy starts
        # here: the monitor is a participant of the run like them, and rcl's log file goes to
        # the run's logs, never to ~/.ros/log.
        with transport.environ(env):
            self._private = PrivateNode("laser_station_orchestrator", domain_id)
        self.node, self.executor = self._private.node, self._private.executor
        self.node.create_subscription(contract.DIAGNOSTICS.type_class, contract.DIAGNOSTICS.name,
                                      self._on_diag, contract.DIAGNOSTICS.qos)
        self._summary_sub = self._listen_for_summary()
        self._woken = False
        self._wake = self.node.create_guard_condition(self._on_wake)
        self._following = False
        self._unmatched = []  # followed subscriptions not yet matched with their publisher
        self.reset()

    def _listen_for_summary(self):
        return self.node.create_subscription(contract.SUMMARY.type_class, contract.SUMMARY.name,
                                             self._on_summary, contract.SUMMARY.qos)

    def follow_steps(self, s: Scenario) -> None:
        """Keep every step's lockstep messages from here on (a run without a recorder: its
        time series). Call before the graph starts.

        A step published before these subscriptions have matched its publishers would not
        be seen (the lockstep topics are volatile), and a short run is over in less time
        than discovery may take. The propagator starts stepping only once someone listens to
        its summary (``_missing_peers``), so the summary subscription waits until every
        followed one has matched a publisher (:meth:`spin` checks). A step missed anyway (an
        external recorder listening to the summary) is said by :meth:`result`."""
        from laser_station.ros import bag
        if self._summary_sub is not None:
            self.node.destroy_subscription(self._summary_sub)
            self._summary_sub = None
        topics = ([(contract.STATE.name, contract.STATE),
                   (contract.TRAJECTORY.name, contract.TRAJECTORY),
                   (contract.DRAG_FORCE.name, contract.DRAG_FORCE)]
                  + [(t, contract.TRACK) for t in contract.track_topics(s)]
                  + [(t, contract.LASER_FORCE) for t in contract.laser_topics(s)]
                  + [(t, contract.LASER_BEAM) for t in contract.beam_topics(s) if t])
        self._unmatched = [self.node.create_subscription(spec.type_class, topic,
                                                         self._filer(topic, spec.msg_type),
                                                         contract.QOS_FOLLOW)
                           for topic, spec in topics]
        self._following = True
        self.steps = bag.no_messages()
        self._filed = 0

    def _whole_count(self, s: Scenario) -> int:
        """At most this many steps are whole (state, drag, each laser force and beam): the
        fewest messages of those topics (cheap: no step matched)."""
        d = self.steps
        kept = [d["states"], d["forces"].get(contract.DRAG_FORCE.name, {})]
        kept += [d["forces"].get(t, {}) for t in contract.laser_topics(s)]
        kept += [d["beams"].get(t, {}) for t in contract.beam_topics(s) if t]
        return min(len(k) for k in kept)

    def _filer(self, topic: str, msg_type: str):
        from laser_station.ros import bag

        def cb(msg):
            bag.take_message(self.steps, topic, msg_type, msg)
            self._filed += 1
        return cb

    def drain(self, s: Scenario, quiet_s: float = 0.5, max_s: float = 30.0) -> None:
        """After the run: take the lockstep messages still queued (the run loop ends when the
        propagator does, which may be before this node took its last steps), until every
        state the summary counts is whole, or nothing came for ``quiet_s``."""
        if self.steps is None:
            return
        states = None
        if self.summary is not None:
            states = Figures.from_json(self.summary)[0].sim_steps + 1
        now = time.monotonic()
        end, last_n, last_change = now + max_s, -1, now
        while now < end:
            self.executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if self._filed != last_n:
                last_n, last_change = self._filed, now
                if states is not None and self._whole_count(s) >= states:
                    return
            elif now - last_change > quiet_s:
                return

    def reset(self) -> None:
        """Forget the last run (a warm graph's next run)."""
        self.summary = None  # the propagator's summary (JSON text)
        self._beat = None
        self.last_t_s = self.last_perigee_km = None
        self.last_engagements = 0
        self.last_steps = 0  # steps answered, as the propagator last said
        if self._following:
            from laser_station.ros import bag
            self.steps, self._filed = bag.no_messages(), 0
        else:
            self.steps = None  # no lockstep messages kept

    def _on_diag(self, msg):
        # The propagator's status is the run's heartbeat and its progress (for people only).
        for st in msg.status:
            if st.name.lstrip("/") != "propagator":
                continue
            self._beat = time.monotonic()
            values = {kv.key: kv.value for kv in st.values}
            if "t_s" in values:
                self.last_t_s = float(values["t_s"])
                self.last_perigee_km = float(values.get("perigee_altitude_km", "nan"))
                self.last_engagements = int(values.get("engagements", "0"))
                self.last_steps = int(values.get("sim_steps", "0"))

    def _on_summary(self, msg):
        self.summary = msg.data

    def finished(self) -> bool:
        """The propagator has published its final figures."""
        return self.summary is not None

    def propagator_beat(self):
        beat, self._beat = self._beat, None
        return beat

    def _on_wake(self):
        self._woken = True

    def wake(self) -> None:
        """End the current :meth:`spin` now (from any thread: a node's status changed)."""
        self._wake.trigger()

    def spin(self, seconds: float):
        if self._summary_sub is None:
            self._unmatched = [sub for sub in self._unmatched if sub.get_publisher_count() == 0]
            if not self._unmatched:
                self._summary_sub = self._listen_for_summary()
        end = time.monotonic() + seconds
        self._woken = False
        while not self._woken:
            left = end - time.monotonic()
            if left <= 0:
                break
            self.executor.spin_once(timeout_sec=left)

    def count_publishers(self, topic: str) -> int:
        return self.node.count_publishers(topic)

    def time_masters(self) -> list[str]:
        """The publishers of ``debris/state`` and of ``/clock`` on the domain, by node name,
        for the topic that has more (one in a run: its propagator). An endpoint whose node
        is not known yet (the graph learns names a moment later) is not counted."""
        found = []
        for topic in (contract.STATE.in_network(), contract.CLOCK.name):
            names = [n for n in publisher_names(self.node, topic) if n != UNNAMED]
            found = max(found, sorted(names), key=len)
        return found

    def result(self, s: Scenario, wall_s: float, interrupted: bool) -> SimResult | None:
        """The run from the summary topic (a run without recording), with the time series of
        the steps followed (:meth:`follow_steps`); ``figures_note`` says how many steps the
        series lacks if the monitor did not get them all whole."""
        if self.summary is None:
            return None
        fig, extra = Figures.from_json(self.summary)
        series = {}
        if self.steps is not None:
            from laser_station.ros import bag
            stamps, tracks, laser_f, drag_f, beams = bag.steps_of(s, self.steps)
            rec = bag.series_of(s, stamps, self.steps["states"], tracks, laser_f, drag_f,
                                beams)
            series = dict(timeseries=rec.columns(), decimate_s=s.output.decimate_s,
                          series_stride=rec.stride, **bag.trajectory_of(s, self.steps))
            states = fig.sim_steps + 1  # the first state and one after each step
            if len(stamps) < states:
                series["figures_note"] = (
                    f"the time series lacks {states - len(stamps)} of the run's {states} "
                    "states (the orchestrator's monitor, not in the lockstep, did not get "
                    "their messages whole); the figures are the run's own")
        return SimResult.of(fig, mode="run", wall_time_s=wall_s, scenario=s.to_dict(),
                            target=assembly.target_summary(s),
                            interrupted=interrupted,
                            stepping_wall_s=float(extra.get("stepping_wall_s", math.nan)),
                            **series)

    def close(self):
        self._private.close()
