"""Every built-in node of a run in one process and one executor (``laser-station run
--composed``).

The nodes are the same classes as in the separate processes, with the same names,
namespaces, parameters (the run's parameter file) and topics; what differs is how a message
travels between two nodes of this process. rclpy has no intra-process transport: a message
from one node to another in the same process is serialised, handed to DDS, taken by the
executor and deserialised into a new Python message, which costs more than the lockstep's
physics (profile of the graph in one process: ``spin_once``, ``publish`` and the message
constructors of the incoming Odometry and WrenchStamped were about 80 % of a step).
:class:`LocalBus` delivers instead: a contract publisher of a node here still publishes on DDS
(``ros2 topic echo``, external nodes and the orchestrator see every topic), and also queues the
message object itself for each subscriber of the topic in this process; the recorder, which
subscribes raw, gets the CDR bytes that were published (serialised once, by ``ros.cdr`` for the
step's types, then published as they are). The queue is drained in order between the executor's
turns, so a callback never runs inside another (no recursion over the steps), and the
lockstep's order is that of the separate processes: the propagator publishes step k+1 only once
every answer to step k, the recorder's acknowledgement included, has been delivered, so no
message object is refilled while a subscriber still has to read it. Topics with no publisher in
this process (a ``--replace`` or ``--external`` node's, ``/diagnostics``, which every node and
any plug-in publishes) are subscribed on DDS as usual.

A node that raises in a callback (or in its constructor) is reported by its name, the run
stops, every node's ``on_shutdown`` runs (the bag is closed and reads back) and the process
exits with a non-zero status; ``--status FILE`` gets each node's exit status and the failure
as JSON for the orchestrator.

    python -m laser_station.ros.composed [--status FILE] [--class ROLE=MODULE:CLASS]...
        ROLE... --ros-args --params-file PARAMS
"""

from __future__ import annotations

import argparse
from collections import deque
import importlib
import importlib.util
import json
import sys
import time
import traceback

import rclpy
from rclpy.executors import ExternalShutdownException

from laser_station.ros import cdr
from laser_station.ros.nodes.base import EXIT_FAILED, EXIT_OK, exit_process

#: The built-in node class of each role.
BUILTIN_CLASSES = {
    "propagator": "laser_station.ros.nodes.propagator:PropagatorNode",
    "tracker": "laser_station.ros.nodes.tracker:TrackerNode",
    "laser": "laser_station.ros.nodes.laser:LaserNode",
    "drag": "laser_station.ros.nodes.drag:DragNode",
    "recorder": "laser_station.ros.nodes.recorder:RecorderNode",
}
# Drain the local queue for at most this long between two turns of the executor (timers,
# DDS input, signals).
SLICE_S = 0.05
# After the last step: turn the executor this long for what is still on its way over DDS
# (the last /diagnostics, to the recorder), as the separate processes do until stopped.
END_S = 0.3


class _LocalPublisher:
    """A node's publisher in the composed process: DDS, and the subscribers of this process.

    Anything but ``publish`` (``topic_name``, ``wait_for_all_acked``, ...) is the rclpy
    publisher's.
    """

    def __init__(self, bus: LocalBus, pub):
        self._bus = bus
        self._pub = pub
        self.objects = []  # guarded callbacks taking the message object
        self.raw = []  # guarded callbacks taking the CDR bytes

    def publish(self, msg) -> None:
        queue = self._bus.queue
        if self.raw:
            data = cdr.serialize(msg)
            self._pub.publish(data)  # published as it is: no second serialisation
            for cb in self.raw:
                queue.append((cb, data))
        else:
            self._pub.publish(msg)
        for cb in self.objects:
            queue.append((cb, msg))

    def __getattr__(self, name):
        return getattr(self._pub, name)


class _Subscription:
    """A subscription asked of the bus; after :meth:`LocalBus.connect`, ``dds`` is the rclpy
    subscription of a topic that no node of this process publishes (else None)."""

    def __init__(self, node, msg_type, topic, callback, qos, raw):
        self.node, self.msg_type, self.topic = node, msg_type, topic
        self.topic_name = node.resolve_topic_name(topic)
        self.callback, self.qos, self.raw = callback, qos, raw
        self.dds = None


class LocalBus:
    """In-process delivery between the nodes of the composed process (see the module text).

    Nodes reach it through ``ScenarioNode.pub``/``sub`` when constructed with ``bus=``;
    subscriptions are resolved by :meth:`connect`, once every node exists (a node may
    subscribe to a topic whose publisher is constructed after it).
    """

    def __init__(self):
        self.queue = deque()
        self._publishers: dict[str, list[_LocalPublisher]] = {}
        self._subscriptions: list[_Subscription] = []
        self._local_count: dict[str, int] = {}
        self.failure: tuple[str, str] | None = None  # (node, error) of the first failure

    # --- what the nodes call ---------------------------------------------------------------

    def publisher(self, node, pub) -> _LocalPublisher:
        local = _LocalPublisher(self, pub)
        self._publishers.setdefault(pub.topic_name, []).append(local)
        return local

    def subscribe(self, node, msg_type, topic, callback, qos, raw=False) -> _Subscription:
        sub = _Subscription(node, msg_type, topic, self.guard(node, callback), qos, raw)
        self._subscriptions.append(sub)
        return sub

    def local_subscribers(self, topic_name: str) -> int:
        """Subscribers the bus serves on this (fully qualified) topic."""
        return self._local_count.get(topic_name, 0)

    def guard(self, node, callback):
        """``callback`` as a node's callback in this process: not called once the node has
        stopped or any node has failed; an exception is the node's failure."""
        def guarded(*args):
            if node.done or self.failure is not None:
                return
            try:
                callback(*args)
            except Exception as exc:  # noqa: BLE001 - reported by name, the run stops
                self.fail(node, exc)
        return guarded

    def fail(self, node, exc: BaseException) -> None:
        """Record ``node``'s failure (the first one is the run's) and stop the node."""
        name = node.get_fully_qualified_name().lstrip("/")
        text = f"{type(exc).__name__}: {exc}"
        sys.stderr.write(f"[{name}] raised in the composed process:\n"
                         + "".join(traceback.format_exception(exc)))
        if self.failure is None:
            self.failure = (name, text)
        node.exit_code = EXIT_FAILED
        node.done = True

    # --- what the composed process calls ----------------------------------------------------

    def connect(self) -> None:
        """Serve each subscription locally if a node here publishes its topic, else on DDS
        (before the nodes are added to the executor, which serves only what exists then)."""
        for sub in self._subscriptions:
            pubs = self._publishers.get(sub.topic_name)
            if not pubs:
                sub.dds = sub.node.create_subscription(sub.msg_type, sub.topic, sub.callback,
                                                       sub.qos, raw=sub.raw)
                continue
            for pub in pubs:
                (pub.raw if sub.raw else pub.objects).append(sub.callback)
            self._local_count[sub.topic_name] = self._local_count.get(sub.topic_name, 0) + 1

    def drain(self, until: float | None = None) -> None:
        """Deliver queued messages in order, until the queue is empty or ``until`` (monotonic
        s) has passed, or a node has failed."""
        queue = self.queue
        while queue and self.failure is None:
            callback, msg = queue.popleft()
            callback(msg)
            if until is not None and time.monotonic() > until:
                return


def load_class(spec: str):
    """A node class from ``module:Class`` or ``path/to/file.py:Class``."""
    where, _, name = spec.rpartition(":")
    if not where or not name:
        raise ValueError(f"node class {spec!r}; expected MODULE:CLASS or FILE.py:CLASS")
    if where.endswith(".py"):
        mod_spec = importlib.util.spec_from_file_location(f"_composed_{name}", where)
        if mod_spec is None:
            raise ValueError(f"node class {spec!r}: cannot load {where}")
        module = importlib.util.module_from_spec(mod_spec)
        mod_spec.loader.exec_module(module)
    else:
        module = importlib.import_module(where)
    return getattr(module, name)


def spin_composed(nodes: dict, bus: LocalBus, executor) -> bool:
    """Drain the bus and turn the executor until a node stops (the propagator at the end of
    the run, or a node that failed): True; or until the orchestrator is gone: False (the
    lockstep must not go on, and the messages still queued are the next steps')."""
    from laser_station.ros.nodes.base import ParentWatch
    watch = ParentWatch()
    while True:
        if bus.queue:
            bus.drain(time.monotonic() + SLICE_S)
            executor.spin_once(timeout_sec=0.0)
        else:
            executor.spin_once(timeout_sec=0.1)
        if bus.failure is not None or any(n.done for n in nodes.values()):
            return True
        if watch.gone():
            print(f"composed: {watch.reason()}", file=sys.stderr)
            return False


def _parse(argv: list[str]):
    ros_at = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    ap = argparse.ArgumentParser(prog="python -m laser_station.ros.composed",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("roles", nargs="+", metavar="ROLE")
    ap.add_argument("--status", default=None, help="write each node's exit status here (JSON)")
    ap.add_argument("--class", dest="classes", action="append", default=[],
                    metavar="ROLE=MODULE:CLASS", help="compose this class for ROLE")
    return ap.parse_args(argv[:ros_at]), argv[ros_at:]


def main(argv: list[str] | None = None) -> int:
    """Run the roles' nodes in this process; returns the exit status (the propagator's, or
    the failing node's)."""
    args, ros_args = _parse(list(sys.argv[1:] if argv is None else argv))
    classes = dict(BUILTIN_CLASSES)
    for item in args.classes:
        role, _, spec = item.partition("=")
        classes[role] = spec
    rclpy.init(args=[sys.argv[0], *ros_args])
    bus = LocalBus()
    nodes = {}
    interrupted = False
    try:
        for role in args.roles:
            ns, _, base = role.rpartition("/")
            try:
                cls = load_class(classes.get(role) or classes[base])
                kwargs = {"namespace": f"/{ns}"} if ns else {}
                nodes[role] = cls(name=base, bus=bus, **kwargs)
            except (Exception, SystemExit) as exc:  # noqa: BLE001 - named, the run stops
                sys.stderr.write(f"[{role}] failed to start:\n"
                                 + "".join(traceback.format_exception(exc)))
                bus.failure = (role, f"{type(exc).__name__}: {exc}")
                break
        if bus.failure is None:
            bus.connect()
            from rclpy.experimental import EventsExecutor
            executor = EventsExecutor()
            for node in nodes.values():
                executor.add_node(node)
            ended = spin_composed(nodes, bus, executor)
            if ended and bus.failure is None:
                # The propagator's summary to the recorder, say. Within END_S: an undrained
                # queue would be the lockstep going on (with the orchestrator gone, a SIGKILLed
                # run stepped on to its de-orbit, issue 19).
                end = time.monotonic() + END_S
                bus.drain(end)
                while time.monotonic() < end and bus.failure is None:
                    executor.spin_once(timeout_sec=max(0.0, end - time.monotonic()))
                    bus.drain(end)
    except (KeyboardInterrupt, ExternalShutdownException):
        interrupted = True
    finally:
        codes = _shut_down(nodes, bus)
    failed = bus.failure[0] if bus.failure else next(
        (r for r, c in codes.items() if c != EXIT_OK), None)
    code = codes.get(failed, EXIT_FAILED) if failed else EXIT_OK
    error = None
    if failed:
        error = bus.failure[1] if bus.failure else (
            nodes[failed].error or f"stopped with status {code}")
        sys.stderr.write(f"composed: node {failed} failed: {error}\n")
    if args.status:
        with open(args.status, "w") as fh:
            json.dump({"exit_codes": {r: codes.get(r, EXIT_FAILED if r == failed else None)
                                      for r in args.roles},
                       "failed": failed, "error": error, "interrupted": interrupted}, fh)
    return code


def _shut_down(nodes: dict, bus: LocalBus) -> dict:
    """Every node's ``on_shutdown`` (the recorder closes its bag), then the context; returns
    {role: exit status}."""
    codes = {}
    for role, node in nodes.items():
        codes[role] = node.exit_code
        try:
            node.on_shutdown()
        except Exception as exc:  # noqa: BLE001 - report, then exit non-zero
            sys.stderr.write(f"[{role}] shutdown failed: {exc}\n")
            codes[role] = codes[role] or EXIT_FAILED
    if bus.failure is not None:
        codes.setdefault(bus.failure[0], EXIT_FAILED)
    for node in nodes.values():
        node.destroy_node()
    if rclpy.ok():
        rclpy.shutdown()
    return codes


if __name__ == "__main__":
    exit_process(main())
