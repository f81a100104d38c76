"""The orchestrator's own node on a run's graph: graph queries, the propagator's heartbeat and
progress from /diagnostics, and its final figures from the summary topic. It is never part of
the lockstep."""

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
        self.node.create_subscription(contract.SUMMARY.type_class, contract.SUMMARY.name,
                                      self._on_summary, contract.SUMMARY.qos)
        self._woken = False
        self._wake = self.node.create_guard_condition(self._on_wake)
        self.reset()

    def reset(self) -> None:
        """Forget the last run (a warm graph's next run)."""
        self.summary = None  # the propagator's summary (JSON text)
        self._beat = None
        self.last_t_s = self.last_perigee_km = None
        self.last_engagements = 0
        self.last_steps = 0  # steps answered, as the propagator last said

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
        """The run from the summary topic alone (a run without recording)."""
        if self.summary is None:
            return None
        fig, extra = Figures.from_json(self.summary)
        return SimResult.of(fig, mode="run", wall_time_s=wall_s, scenario=s.to_dict(),
                            target=assembly.target_summary(s),
                            interrupted=interrupted,
                            stepping_wall_s=float(extra.get("stepping_wall_s", math.nan)))

    def close(self):
        self._private.close()
