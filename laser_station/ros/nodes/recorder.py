"""Recorder node: writes a rosbag2 of every contract topic and takes part in the lockstep.

| | topic / name | type | meaning |
| --- | --- | --- | --- |
| Input | each of ``lockstep_topics`` | as the contract | recorded raw (CDR), one message per step |
| Input | ``debris/trajectory`` | trajectory_msgs/MultiDOFJointTrajectory | the samples inside each step (dense output): recorded, in every mode, and drawn |
| Input | ``laser_station/scenario``, ``laser_station/summary``, ``/diagnostics`` | std_msgs/String, DiagnosticArray | recorded |
| Output | ``viz/markers``, ``viz/subsatellite``, ``viz/orbit`` | MarkerArray, NavSatFix, JointState | the viewer's scene, ground track and numbers to plot, drawn from the samples and the steps (``_Viewer``) and recorded |
| Output | ``recorder/ack`` | std_msgs/Header | stamped t_k once every lockstep topic of step k is received (``all``: written) |
| Parameters | ``bag_path``, ``storage`` (mcap, sqlite3), ``lockstep_topics``, ``record`` (all, passes), ``viz``, ``markers_interval_s``, ``fix_interval_s``, ``quiet_after_s``, ``quiet_markers_interval_s``, ``quiet_fix_interval_s`` | | |

A message on ``/clock`` or ``debris/state`` while that subscription is matched with more than one
publisher (a second graph on the domain) is refused: the node fails, naming the publishers,
and the bag keeps what came before.

Python subscribers drop messages when a publisher outruns them; this one cannot be outrun,
because the propagator waits for its acknowledgement before the next step. Messages are written
as received (no deserialisation: the stamp is read from the CDR header), with message
definitions and type hashes from the rosbags ROS2_JAZZY typestore, so rosbags, the mcap reader,
Foxglove and ``ros2 bag`` can read the bag. The bag's log time is the simulation stamp (ns since
the scenario epoch).

``record: passes`` writes the lockstep topics of the steps the time series keeps
(``sim.result.SeriesRule`` with ``output.decimate_s``: every step in a pass and the steps
beside it, one step per interval outside); every step is still acknowledged. A step's messages
are held until the next step is complete (the rule looks one step ahead), so the last step is
written when the summary arrives or the node stops; the latched scenario, the summary,
``/diagnostics`` and the samples (``debris/trajectory``, at their step's stamp) are always
written. The bag's ``custom_data`` holds the mode, the decimation
and the count of steps acknowledged (``ros.bag.RECORD_KEY``, ...), for the reader.
"""

from __future__ import annotations

from pathlib import Path
import sys
import time

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Header

from laser_station.physics.constants import SECONDS_PER_DAY_s
from laser_station.ros import contract, convert, viz
from laser_station.ros.bag import DECIMATE_KEY, RECORD_KEY, STEPS_KEY
from laser_station.ros.cdr import (
    force_from_cdr,
    serialize,
    stamp_ns_from_cdr,
    state_from_cdr,
    trajectory_from_cdr,
)
from laser_station.ros.nodes.base import (
    UNNAMED,
    ScenarioNode,
    UNNAMED_GRACE_s,
    exit_process,
    spin_node,
)
from laser_station.sim import assembly
from laser_station.sim.result import SeriesRule

#: Wall time between two flushes of the bag's pending chunk to disk (s).
FLUSH_S = 1.0
DEFAULT_LOCKSTEP_TOPICS = (contract.CLOCK.name, contract.STATE.name, contract.TRACK.name,
                           contract.LASER_FORCE.name, contract.DRAG_FORCE.name)


class RecorderNode(ScenarioNode):
    """Lockstep recorder (see the module table)."""

    KERNELS = False

    def __init__(self, name: str = "recorder", **kwargs):
        super().__init__(name, **kwargs)

    def setup(self) -> None:
        """This run's recorder: its scenario, model and endpoints (at construction, and again
        at each warm :meth:`reset`)."""
        s = self.scenario()  # declares the scenario parameters like every node (and validates)

        def param(key, default, doc):
            return self.declare_parameter(key, default, ParameterDescriptor(
                description=doc, read_only=True)).value

        bag_path = Path(param("bag_path", "bag", "folder of the rosbag2 to write (must not "
                                                 "exist)"))
        storage = param("storage", "mcap", "rosbag2 storage: mcap or sqlite3")
        self.lockstep_topics = list(param("lockstep_topics", list(DEFAULT_LOCKSTEP_TOPICS),
                                          "topics with one message per step (the force "
                                          "topics included)"))
        self.record = param("record", "all", "all: every step; passes: the steps the time "
                            "series keeps (output.decimate_s), every step acknowledged")
        plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}.get(storage)
        if plugin is None:
            raise ValueError(f"storage = {storage!r}; expected mcap or sqlite3")
        if self.record not in ("all", "passes"):
            raise ValueError(f"record = {self.record!r}; expected all or passes")
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(bag_path, version=9, storage_plugin=plugin)
        self.writer.set_custom_data(RECORD_KEY, self.record)
        self.writer.set_custom_data(DECIMATE_KEY, repr(s.output.decimate_s))
        self.writer.open()
        self.get_logger().info(f"recording to {bag_path} ({storage}, record {self.record})")
        self.steps = 0  # steps complete (and acknowledged)
        if self.record == "passes":
            # The series rule's "active", as the propagator's ledger sees the step.
            self._orbit = assembly.make_orbit_stepper(s)
            self._laser_topics = [t for t in contract.laser_topics(s)
                                  if t in self.lockstep_topics]
            self._rule = SeriesRule(s.output.decimate_s)
            self._held: dict[int, list] = {}  # t_ns -> [(topic, conn, data)] not yet written
        self.bag_path = bag_path
        self.connections = {}
        self.subs = []
        for topic in self.lockstep_topics:
            spec = contract.spec_of(topic)  # a station's topics and extra force topics too
            self._record(topic, spec, lockstep=True)
        # The dense output: never awaited, written at its stamp (the step's start) in every mode.
        self.connections[contract.TRAJECTORY.name] = self.writer.add_connection(
            contract.bag_topic(contract.TRAJECTORY.name), contract.TRAJECTORY.msg_type,
            typestore=self.typestore)
        self.subs.append(self.sub(contract.TRAJECTORY, self._on_samples, raw=True))
        self._record(contract.SCENARIO.name, contract.SCENARIO, lockstep=False)
        self._record(contract.SUMMARY.name, contract.SUMMARY, lockstep=False)
        self._record(contract.DIAGNOSTICS.name, contract.DIAGNOSTICS, lockstep=False)
        self.viz = None
        if param("viz", True, "draw the viewer's topics (viz/markers, viz/subsatellite) from "
                 "the recorded steps, publish and record them (run --no-viz: false)"):
            self.viz = _Viewer(self, s, param(
                "markers_interval_s", 120.0, "simulated time between two marker arrays (s)"),
                param("fix_interval_s", 60.0, "simulated time between two sub-satellite "
                      "points (s)"),
                param("quiet_after_s", SECONDS_PER_DAY_s, "record passes: the quiet intervals apply "
                      "from this much simulated time on (s)"),
                param("quiet_markers_interval_s", 10800.0, "record passes: outside passes, "
                      "a marker array this often (s of simulated time)"),
                param("quiet_fix_interval_s", 600.0, "record passes: outside passes, a "
                      "sub-satellite point this often (s of simulated time)"))
        self.ack_pub = self.pub(contract.RECORDER_ACK)
        # rosbags keeps the MCAP chunk being written in memory until it holds 1 MB (and
        # commits sqlite3 only at its close): a recorder killed before then would leave a
        # file without a single message. Every second (and once the scenario is in) the
        # pending chunk goes to disk (the transaction is committed), so a crash loses at
        # most the last second; ``report`` reads such a file up to its cut.
        self.create_timer(FLUSH_S, self.flush_to_disk)
        self._seen: dict[int, set] = {}
        self._written: dict[str, int] = {}
        self._ack = Header()
        self._acked_ns = -1
        self._last_ns = 0
        self._second_since = None  # when a second publisher of the clock or state was seen
        self.messages = 0

    def _record(self, topic: str, spec: contract.TopicSpec, lockstep: bool) -> None:
        conn = self.writer.add_connection(contract.bag_topic(topic), spec.msg_type,
                                          typestore=self.typestore)
        self.connections[topic] = conn
        qos = spec.qos
        if topic == contract.CLOCK.name:
            qos = contract.QOS_LOCKSTEP  # reliable: the publisher is reliable too
        # The time master's topics have one publisher in a run: a second one matched with
        # this subscription is another graph's, whose messages would be taken for ours.
        sole = [] if topic in (contract.CLOCK.name, contract.STATE.name) else None
        sub = self.sub(spec, self._callback(topic, conn, lockstep, sole), topic=topic, qos=qos,
                       raw=True)
        if sole is not None:
            sole.append(sub)
        self.subs.append(sub)

    def _callback(self, topic, conn, lockstep, sole=None):
        def cb(data: bytes):
            if sole and self.dds_publisher_count(sole[0]) > 1:
                self._second_graph(topic)  # the message is not ours to record
                return
            if lockstep:
                t_ns = stamp_ns_from_cdr(data)
                if t_ns <= self._written.get(topic, -1):
                    # A resent step is recorded once; its acknowledgement is repeated (it may
                    # be the one that was lost).
                    if t_ns == self._acked_ns:
                        self.ack_pub.publish(self._ack)
                    return
                self._written[topic] = t_ns
                self._last_ns = max(self._last_ns, t_ns)
                if self.record == "all":
                    self.writer.write(conn, t_ns, data)
                else:
                    self._held.setdefault(t_ns, []).append((topic, conn, data))
                seen = self._seen.setdefault(t_ns, set())
                seen.add(topic)
                if self.viz is not None and topic in self.viz.topics:
                    self.viz.latest[topic] = data
                if len(seen) == len(self.lockstep_topics):
                    self.steps += 1
                    st = self._ack.stamp
                    st.sec, st.nanosec = divmod(t_ns, convert.NS_PER_S)
                    self.ack_pub.publish(self._ack)
                    self._acked_ns = t_ns
                    for old in [k for k in self._seen if k <= t_ns]:
                        del self._seen[old]
                    active = None
                    if self.record == "passes":
                        # After the ack: the decision overlaps the propagator's next step.
                        active = self._decide(t_ns)
                    if self.viz is not None:
                        self.viz.step(t_ns, active)
            else:
                if topic == contract.SUMMARY.name and self.record == "passes":
                    self._flush()  # the summary follows the last step
                self.writer.write(conn, self._last_ns, data)
                if topic == contract.SCENARIO.name:
                    self.flush_to_disk()  # a partial bag must say what was run
            self.messages += 1
            self.publish_status(DiagnosticStatus.OK, "recording",
                                {"messages": self.messages, "t_s": self._last_ns / 1e9},
                                force=False)
        return cb

    def _on_samples(self, data: bytes) -> None:
        """A step's samples (``debris/trajectory``): written at the step's stamp, drawn."""
        self.writer.write(self.connections[contract.TRAJECTORY.name], stamp_ns_from_cdr(data),
                          data)
        if self.viz is not None:
            self.viz.samples(data)
        self.messages += 1

    def _second_graph(self, topic: str) -> None:
        """A message on ``topic`` while a second publisher is matched: fail, naming the
        publishers once the graph knows their names (at most ``UNNAMED_GRACE_s`` later; the
        propagator resends the step meanwhile, unanswered)."""
        now = time.monotonic()
        if self._second_since is None:
            self._second_since = now
        names = self.publishers_of(topic)
        if UNNAMED in names and now - self._second_since < UNNAMED_GRACE_s:
            return
        self.fail(f"another graph on ROS domain {self.context.get_domain_id()}: {topic} is "
                  f"published by {names[:120]}; refusing to record what may be its messages "
                  "(one run a domain id)")

    def _active(self, t_ns: int) -> bool:
        """Step ``t_ns`` is in a pass or fires (``SeriesRule``), from its held messages."""
        msgs = {topic: data for topic, _, data in self._held[t_ns]}
        for topic in self._laser_topics:
            if any(force_from_cdr(msgs[topic])):
                return True
        y = state_from_cdr(msgs[contract.STATE.name])
        return any(self._orbit.visible(t_ns / convert.NS_PER_S, y))

    def _decide(self, t_ns: int) -> bool:
        """Step ``t_ns`` is complete: the rule decides on the step before it. Returns whether
        step ``t_ns`` is active (in a pass or firing)."""
        active = self._active(t_ns)
        decided = self._rule.push(t_ns, active, t_ns)
        if decided is not None:
            self._release(*decided)
        return active

    def _release(self, t_ns: int, keep: bool) -> None:
        for _, conn, data in self._held.pop(t_ns, ()):
            if keep:
                self.writer.write(conn, t_ns, data)

    def _flush(self) -> None:
        """Write the last complete step (the rule keeps it); drop a step never completed."""
        last = self._rule.finish()
        if last is not None:
            self._release(*last)
        self._held.clear()

    def flush_to_disk(self) -> None:
        """Write the MCAP writer's pending chunk to the file now, or commit the sqlite3
        writer's transaction (rosbags internals: its storage's ``chunk`` and
        ``close_chunk``, or ``conn``; rosbags commits sqlite3 only at its close, so a killed
        recorder left a database without a message). Nothing for a rosbags without them."""
        storage = getattr(self.writer, "storage", None)
        conn = getattr(storage, "conn", None)
        if conn is not None and hasattr(conn, "commit"):
            conn.commit()
            return
        chunk = getattr(storage, "chunk", None)
        if chunk is None or not hasattr(storage, "close_chunk") or not chunk.msgs:
            return
        storage.close_chunk()
        storage.bio.flush()

    def on_shutdown(self) -> None:
        """Close the bag (writes its metadata), so that it reads back."""
        if self.record == "passes":
            self._flush()
        self.writer.set_custom_data(STEPS_KEY, str(self.steps))
        self.writer.close()
        text = f"closed {self.bag_path}: {self.messages} messages"
        if self.context.ok():
            self.get_logger().info(text)
        else:  # shut down by a signal: /rosout is gone, the log file is what is left
            sys.stderr.write(f"[recorder] {text}\n")


class _Viewer:
    """The recorder's drawing of the viewer's topics (``app.scene``, ``ros.viz``).

    From the samples inside each step (``debris/trajectory``, the dense output: 30 s apart, 1 s
    in passes by default) and the laser forces held over the step: a marker array at the first
    sample of every ``markers_interval_s`` of simulated time (120 s), a NavSatFix at the first
    of every ``fix_interval_s`` (60 s), and ``viz/orbit`` with each of them; from the steps: a
    marker array where a station starts or stops firing (so every beam shows, however short)
    and ``viz/orbit`` at every step while a laser fires. A run without samples
    (``output.sample_s`` and ``pass_sample_s`` 0) draws all of it from the steps. With
    ``record: passes`` (long runs), from ``quiet_after_s`` (a day) on and outside passes, a
    marker array comes every ``quiet_markers_interval_s`` (3 h) and a map point every
    ``quiet_fix_interval_s`` (600 s): a marker array is about 7 kB; 30 days at 600 km (500 W/m^2)
    added 6.8 MB to a 10.1 MB bag (511 arrays, 4139 map points, 4506 plot samples; measured
    when they were drawn from the steps). Each is serialised once, published (raw) and
    written into the bag at its time. Drawn here, not in a node of its own: another reader of
    the lockstep's topics cost the graph 10-20 % of its steps per second on two cores
    (measured, bench/bench_graph.py --viz-only), this costs it under 10 %.
    """

    def __init__(self, node: "RecorderNode", s, markers_interval_s: float,
                 fix_interval_s: float, quiet_after_s: float, quiet_markers_interval_s: float,
                 quiet_fix_interval_s: float):
        from laser_station.app.scene import Scene
        self.node = node
        self.scene = Scene.of(s)
        self.laser_topics = contract.laser_topics(s)
        self.topics = {contract.STATE.name, *self.laser_topics}
        self.latest: dict[str, bytes] = {}
        self.markers_ns = round(float(markers_interval_s) * convert.NS_PER_S)
        self.fix_ns = round(float(fix_interval_s) * convert.NS_PER_S)
        self.quiet_after_ns = round(float(quiet_after_s) * convert.NS_PER_S)
        self.quiet_ns = (round(float(quiet_fix_interval_s) * convert.NS_PER_S),
                         round(float(quiet_markers_interval_s) * convert.NS_PER_S))
        self.last_markers_ns = self.last_fix_ns = None
        self.shown = None
        self.arrays = 0
        # The samples draw the cadence; the steps only the firing changes (and the steps of
        # a run without samples).
        self.dense = s.output.sample_s > 0 or s.output.pass_sample_s > 0
        self.quiet = node.record == "passes"
        self._orbit = node._orbit if self.quiet else None  # the recorder's own (passes rule)
        self.held: dict[int, tuple] = {}  # step stamp -> (forces, firing) held over it
        # Per viewer topic: its publisher and its connection in the bag.
        self.out = {spec.name: (node.pub(spec), node.writer.add_connection(
            contract.bag_topic(spec.name), spec.msg_type, typestore=node.typestore))
            for spec in contract.VIEWER_TOPICS}

    def _emit(self, spec: contract.TopicSpec, t_ns: int, msg) -> None:
        """Serialise once (``ros.cdr``: rclpy's JointState has 8 bytes too many), publish the
        bytes and write them into the bag at the step's time."""
        pub, conn = self.out[spec.name]
        data = serialize(msg)
        pub.publish(data)
        self.node.writer.write(conn, t_ns, data)

    def _forces(self) -> tuple[list, list[bool]]:
        """Each station's laser force of the newest step, and whether it fires."""
        forces = [force_from_cdr(self.latest[t]) if t in self.latest else (0.0, 0.0, 0.0)
                  for t in self.laser_topics]
        return forces, [bool(f[0] or f[1] or f[2]) for f in forces]

    def _draw(self, t_ns: int, y, forces, firing, fix: bool, markers: bool) -> None:
        """``viz/orbit`` at (t_ns, y), and the map point and the marker array if asked."""
        t_s = t_ns / convert.NS_PER_S
        lat_deg, lon_deg, height_m = self.scene.subsatellite(t_s, y)
        names, values = self.scene.figures(t_s, y, height_m)
        names.insert(3, "laser_force_N")
        values.insert(3, float(np.linalg.norm(np.sum(np.asarray(forces, float), axis=0))))
        self._emit(contract.VIZ_ORBIT, t_ns, viz.orbit_state(t_ns, names, values))
        if fix:
            self._emit(contract.VIZ_FIX, t_ns, viz.navsat_fix(t_ns, lat_deg, lon_deg, height_m))
        if markers:
            self._emit(contract.VIZ_MARKERS, t_ns,
                       viz.marker_array(t_ns, self.scene.shapes(t_s, y, firing)))
            self.shown = firing
            self.arrays += 1

    def step(self, t_ns: int, active: bool | None = None) -> None:
        """Draw what step ``t_ns`` is due for; ``active`` False (``record: passes``, outside
        passes and firing): the quiet intervals (for a run without samples)."""
        forces, firing = self._forces()
        if self.dense:
            self.held[t_ns] = (forces, firing)
            for old in [k for k in self.held if k < t_ns][:-4]:
                del self.held[old]  # a step's samples come right after it
            change = self.shown is None or firing != self.shown
            if change or any(firing):
                y = state_from_cdr(self.latest[contract.STATE.name])
                self._draw(t_ns, y, forces, firing, fix=False, markers=change)
            return
        quiet = active is False and t_ns >= self.quiet_after_ns
        fix_ns, markers_ns = self.quiet_ns if quiet else (self.fix_ns, self.markers_ns)
        due_fix = self.last_fix_ns is None or t_ns - self.last_fix_ns >= fix_ns
        due_markers = (self.last_markers_ns is None or firing != self.shown
                       or t_ns - self.last_markers_ns >= markers_ns)
        # The numbers to plot: with every map point, and every step while a laser fires.
        if not (due_fix or due_markers or any(firing)):
            return
        y = state_from_cdr(self.latest[contract.STATE.name])
        self._draw(t_ns, y, forces, firing, due_fix, due_markers)
        if due_fix:
            self.last_fix_ns = t_ns
        if due_markers:
            self.last_markers_ns = t_ns

    def samples(self, data: bytes) -> None:
        """Draw what the samples of a step (a raw ``debris/trajectory``) are due for: the
        first sample in each interval of simulated time (a slot: t // interval)."""
        t0_ns, points = trajectory_from_cdr(data)
        forces, firing = self.held.get(t0_ns) or self._forces()
        for t_ns, y in points:
            fix_ns, markers_ns = self.fix_ns, self.markers_ns
            if (self.quiet and t_ns >= self.quiet_after_ns and not any(firing)
                    and not any(self._orbit.visible(t_ns / convert.NS_PER_S, y))):
                fix_ns, markers_ns = self.quiet_ns
            due_fix = self.last_fix_ns is None or t_ns // fix_ns > self.last_fix_ns // fix_ns
            due_markers = (self.last_markers_ns is None
                           or t_ns // markers_ns > self.last_markers_ns // markers_ns)
            if not (due_fix or due_markers):
                continue
            self._draw(t_ns, y, forces, firing, due_fix, due_markers)
            if due_fix:
                self.last_fix_ns = t_ns
            if due_markers:
                self.last_markers_ns = t_ns


def main(args=None) -> int:
    return spin_node(RecorderNode, args)


if __name__ == "__main__":
    exit_process(main())
