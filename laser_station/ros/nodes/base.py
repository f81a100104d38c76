"""What every laser_station node shares: scenario parameters, diagnostics, the spin loop.

Scenario keys become ROS parameters with the same dotted names (``laser.min_elevation_deg``),
declared from the one schema with a description (unit included) and a range. A null scenario
value travels as NaN (ROS parameters have no null). Parameter files use the
``node_name: ros__parameters:`` layout (written by ``ros/params_file.py``).
"""

from __future__ import annotations

from dataclasses import fields
import math
import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
import yaml

from laser_station.ros import contract
from laser_station.ros.params_file import to_param as _to_param
from laser_station.scenario import NULL_WITH_CATALOG, SECTIONS, Scenario, build_scenario

# Exit status of a node process: 0 finished, 1 failed, 3 refused a peer's message.
EXIT_OK, EXIT_FAILED, EXIT_REFUSED = 0, 1, 3

#: The node name rmw gives an endpoint before the graph has learnt its node's name (a
#: moment after the endpoint itself), and how error messages call such a node.
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
UNNAMED = "a node not yet named"
#: How long a publisher without a node name is waited for before it is reported unnamed: the
#: graph learns names within a fraction of a second (measured: 0.1 s on one host) [s].
UNNAMED_GRACE_s = 2.0


def publisher_names(node, topic: str) -> list[str]:
    """``/NS/NAME`` of each publisher of ``topic`` that ``node`` (any rclpy node) sees on the
    graph, :data:`UNNAMED` for one whose node the graph has not learnt the name of yet."""
    return [UNNAMED if i.node_name == UNKNOWN_NODE else
            f"{i.node_namespace.rstrip('/')}/{i.node_name}"
            for i in node.get_publishers_info_by_topic(topic)]


def _descriptor(f, section: str) -> ParameterDescriptor:
    m = f.metadata
    unit = f" [{m['unit']}]" if m["unit"] else ""
    d = ParameterDescriptor(description=f"{m['doc']}{unit} (scenario key {section}.{f.name})",
                            read_only=True)
    lo, hi = m["lo"], m["hi"]
    nullable = m["nullable"] or f"{section}.{f.name}" in NULL_WITH_CATALOG
    if m["kind"] == "float" and lo is not None and hi is not None and not nullable:
        d.floating_point_range = [FloatingPointRange(from_value=float(lo), to_value=float(hi),
                                                     step=0.0)]
    elif m["kind"] == "int" and lo is not None and hi is not None:
        d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
    return d


class ScenarioNode(Node):
    """A node whose parameters are (a part of) the scenario.

    Every built-in node declares the whole scenario (``SECTIONS``), so that one validated
    Scenario, with its cross-key rules, is what each node works from; subclasses call
    :meth:`scenario` once in ``__init__``.

    ``bus``: the composed process's :class:`laser_station.ros.composed.LocalBus`; the node's
    contract endpoints (:meth:`pub`, :meth:`sub`) then deliver to the other nodes of the
    process directly, besides DDS, and its callbacks are guarded (an exception names the node).
    """

    SECTIONS: tuple = tuple(SECTIONS)
    #: The node calls numba kernels (the recorder does not: it skips numba's import and its
    #: start-up, about 0.7 s of CPU).
    KERNELS: bool = True

    #: A warm node's endpoints kept from run to run (``warm=True``); None for a node of one
    #: run. A class attribute, so that rclpy's own ``Node.__init__`` (which makes endpoints)
    #: finds it before the instance has one.
    _pool = None

    def __init__(self, name: str, *, bus=None, warm: bool = False, **kwargs):
        self.bus = bus
        super().__init__(name, **kwargs)
        if self.KERNELS:
            # Compile or load the numba kernels before this node appears on the graph, so
            # that a cold cache never stalls the lockstep.
            from laser_station.sim import engine
            engine.warm_up()
        if warm:
            self._pool = _EndpointPool(self)
        self._start_run()

    def _start_run(self) -> None:
        """The run's state of the base (diagnostics, answers, exit status), then the
        subclass's :meth:`setup`."""
        self.diagnostics_pub = self.create_publisher(
            DiagnosticArray, contract.DIAGNOSTICS.name, contract.DIAGNOSTICS.qos)
        self.exit_code = EXIT_OK
        self.done = False  # set by finish/fail: the spin loop ends
        self.error: str | None = None  # what fail() said
        self._answers = {}  # publisher -> (t_ns, message): the last answer of each
        self._last_diag_wall = 0.0
        self.setup()

    def setup(self) -> None:
        """A subclass's run: declare its parameters (:meth:`scenario`), build its model,
        make its endpoints and timers. Called once at construction and, for a warm node,
        again by :meth:`reset` for each later run, so everything a run uses is made here
        (a plug-in may do it in its own ``__init__`` instead: it is never reset)."""

    def scenario(self) -> Scenario:
        """Declare this node's scenario parameters and build a validated Scenario from them."""
        stations = self.declare_parameter("stations", "", ParameterDescriptor(
            description="the station network (YAML list; empty: the station section)",
            read_only=True)).value
        flat = {"stations": yaml.safe_load(stations)} if stations.strip() else {}
        for section in self.SECTIONS:
            for f in fields(SECTIONS[section]):
                key = f"{section}.{f.name}"
                kind = f.metadata["kind"]
                default = f.default if not callable(f.default_factory) else f.default_factory()
                value = self.declare_parameter(key, _to_param(default, kind),
                                               _descriptor(f, section)).value
                if kind == "float" and isinstance(value, float) and math.isnan(value) \
                        and (f.metadata["nullable"] or key in NULL_WITH_CATALOG):
                    value = None
                if kind == "vector3":
                    value = list(value)
                if section != "station" or "stations" not in flat:
                    flat[key] = value
        return build_scenario(flat)

    def publish_status(self, level: bytes, message: str, values: dict,
                       force: bool = True) -> None:
        """Publish one DiagnosticStatus named after the node on /diagnostics."""
        now = time.monotonic()
        if not force and now - self._last_diag_wall < 1.0:
            return
        self._last_diag_wall = now
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        st = DiagnosticStatus(level=level, name=self.get_fully_qualified_name().lstrip("/"),
                              message=message,
                              hardware_id="laser_station")
        st.values = [KeyValue(key=str(k), value=repr(v) if isinstance(v, float) else str(v))
                     for k, v in values.items()]
        arr.status = [st]
        self.diagnostics_pub.publish(arr)

    def repeat_answer(self, pub, t_ns: int) -> bool:
        """A resent step (``t_ns`` is the stamp last answered on ``pub``): publish the same
        message again and return True (the lockstep rule: one answer per step, repeated)."""
        last = self._answers.get(pub)
        if last is None or last[0] != t_ns:
            return False
        pub.publish(last[1])
        return True

    def answer(self, pub, t_ns: int, msg) -> None:
        """Publish ``msg`` as the answer to step ``t_ns`` on ``pub`` (kept for a resend)."""
        self._answers[pub] = (t_ns, msg)
        pub.publish(msg)

    def pub(self, spec: contract.TopicSpec):
        """A publisher made from a contract entry (a network topic from a station's
        namespace goes to the root one); in a composed process it also delivers locally."""
        pub = self.create_publisher(spec.type_class, spec.in_network(), spec.qos)
        return pub if self.bus is None else self.bus.publisher(self, pub)

    def sub(self, spec: contract.TopicSpec, callback, topic: str | None = None, *,
            qos=None, raw: bool = False):
        """A subscription made from a contract entry (``topic`` overrides the name, ``qos``
        the QoS; ``raw``: the callback gets the CDR bytes). In a composed process a topic
        published by a node of the process is delivered by the bus instead of DDS."""
        args = (spec.type_class, topic or spec.in_network(), callback, qos or spec.qos)
        if self.bus is not None:
            return self.bus.subscribe(self, *args, raw=raw)
        return self.create_subscription(*args, raw=raw)

    def create_timer(self, timer_period_sec, callback, *args, **kwargs):
        if self.bus is not None:
            callback = self.bus.guard(self, callback)
        timer = super().create_timer(timer_period_sec, callback, *args, **kwargs)
        if self._pool is not None:
            self._pool.timers.append(timer)
        return timer

    def create_publisher(self, msg_type, topic, qos_profile, **kwargs):
        pool = self._pool
        key = ("pub", msg_type, topic, repr(qos_profile), tuple(sorted(kwargs)))
        if pool is not None and key in pool.free:
            return pool.take(key)
        pub = super().create_publisher(msg_type, topic, qos_profile, **kwargs)
        if pool is not None:
            pool.used[key] = pub
        return pub

    def create_subscription(self, msg_type, topic, callback, qos_profile, *, raw=False,
                            **kwargs):
        pool = self._pool
        key = ("sub", msg_type, topic, repr(qos_profile), raw, tuple(sorted(kwargs)))
        if pool is not None and key in pool.free:
            sub = pool.take(key)
            sub.callback = callback  # the executor calls it: this run's node's
            return sub
        sub = super().create_subscription(msg_type, topic, callback, qos_profile, raw=raw,
                                          **kwargs)
        if pool is not None:
            pool.used[key] = sub
        return sub

    def reset(self, ros_args) -> None:
        """A warm node (made with ``warm=True``) set up for the next run: the last run's
        parameters are forgotten and ``ros_args``' (the run's ``--params-file``) taken, then
        the base's run state and :meth:`setup` are made again, so every attribute is the new
        run's, as a new node's would be; what stays is the rcl node and the endpoints the
        new run asks for again (same type, topic and QoS: already matched, so the graph needs
        no discovery; their callbacks are the new run's), and anything they received since
        is dropped. An endpoint not asked for again is destroyed."""
        pool = self._pool
        pool.drain()
        self._reload_parameters(list(ros_args))
        self._start_run()
        pool.built()

    def end_run(self) -> None:
        """A warm node's run is over: its timers go (the next run makes its own)."""
        pool = self._pool
        for timer in pool.timers:
            self.destroy_timer(timer)
        pool.timers.clear()

    def _reload_parameters(self, ros_args) -> None:
        """Forget the parameters declared for the last run and take this run's overrides
        from ``--params-file`` in ``ros_args`` (the section of this node's name, as rcl
        reads it: ``/NS/NAME`` or ``NAME``)."""
        pool = self._pool
        for name in list(self._parameters):
            if name not in pool.base_parameters:
                self._parameters.pop(name)
                self._descriptors.pop(name, None)
        overrides = {}
        if "--params-file" in ros_args:
            path = ros_args[ros_args.index("--params-file") + 1]
            with open(path) as fh:
                doc = yaml.load(fh, Loader=_RclLoader) or {}
            fqn = self.get_fully_qualified_name()
            for key in (fqn, fqn.lstrip("/"), self.get_name()):
                if key in doc:
                    overrides = _flat_parameters(doc[key]["ros__parameters"])
                    break
        self._parameter_overrides = overrides

    def count_subscribers(self, topic_name: str) -> int:
        """Subscribers on DDS, and in a composed process those the bus serves."""
        n = super().count_subscribers(topic_name)
        if self.bus is not None:
            n += self.bus.local_subscribers(self.resolve_topic_name(topic_name))
        return n

    @staticmethod
    def dds_publisher_count(sub) -> int:
        """Publishers matched with subscription ``sub`` on DDS; in a composed process, 0 for
        one the bus serves (no DDS subscription: nothing from outside reaches it)."""
        dds = getattr(sub, "dds", sub)
        return 0 if dds is None else dds.get_publisher_count()

    def publishers_of(self, topic: str, wait_s: float = 0.0) -> str:
        """Names of the nodes publishing ``topic`` (for error messages; :data:`UNNAMED` for
        one the graph has not learnt the name of yet).

        The graph learns a publisher's endpoint and its node's name apart (discovery): a
        message can arrive before its sender is known by name. ``wait_s`` (s, wall time) waits
        that long at most for every name (the graph is kept by the middleware's own thread,
        so it fills in while this callback waits); then what is known.
        """
        end = time.monotonic() + wait_s
        while True:
            names = publisher_names(self, topic)
            if UNNAMED not in names or time.monotonic() >= end:
                break
            time.sleep(0.02)
        return ", ".join(sorted(set(names))) if names else "no publisher"

    def on_built(self) -> None:
        """Called by a warm node process (:func:`serve_node`) once the run's node is built
        and in its executor, every other node of the run built too."""

    def on_shutdown(self) -> None:
        """Called once when the node stops (finish files, publish a last status)."""

    def fail(self, message: str, code: int = EXIT_FAILED) -> None:
        """Log an error, publish it on /diagnostics and end the node with ``code``.

        The caller returns right after; the spin loop ends before the next callback.
        """
        self.error = message
        self.get_logger().error(message)
        self.publish_status(DiagnosticStatus.ERROR, message, {})
        self.diagnostics_pub.wait_for_all_acked(Duration(seconds=1.0))
        self.stop(code)

    def stop(self, code: int = EXIT_OK) -> None:
        """End the spin loop with exit status ``code``."""
        self.exit_code = code
        self.done = True


def exit_process(code: int) -> None:
    """End a node process with ``code`` at once, after its clean shutdown (:func:`spin_node`
    closed the bag and shut the context down): the DDS participant is deleted (3 ms; the
    others see it leave) and the interpreter's own teardown skipped, which took 0.25-0.6 s a
    process with numba and Fast DDS loaded, every node of a run exiting at the same time."""
    try:
        rclpy.get_default_context().destroy()
    except Exception:  # noqa: BLE001 - exiting anyway; the participant times out instead
        pass
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)


#: Set by the orchestrator in the environment of the processes it starts: they end when the
#: process that started them is gone (a SIGKILLed orchestrator must not leave nodes behind).
WATCH_PARENT_VAR = "LASER_STATION_WATCH_PARENT"


class ParentWatch:
    """Whether the process that started this one has ended (Linux re-parents an orphan, so
    ``getppid`` changes); only when :data:`WATCH_PARENT_VAR` is set (a node a person starts
    with ``laser-station node`` lives on its own)."""

    def __init__(self):
        self.enabled = os.environ.get(WATCH_PARENT_VAR) == "1"
        self.ppid = os.getppid()

    def gone(self) -> bool:
        return self.enabled and os.getppid() != self.ppid

    def reason(self) -> str:
        return (f"the process that started it (pid {self.ppid}) is gone: stopping "
                "(the bag is closed on the way out)")


#: Set by ``laser-station node`` in its node's environment: the node ends with the run it
#: served (:class:`RunWatch`).
END_WITH_RUN_VAR = "LASER_STATION_END_WITH_RUN"


class RunWatch:
    """Whether the run this node served is over: the run's propagator (the publisher of
    ``debris/state``) was on the graph and has left it for ``GRACE_s``. It leaves right after
    its final summary, and when its run fails or is stopped (its orchestrator stops it, or it
    ends with its orchestrator). Only when :data:`END_WITH_RUN_VAR` is set: a node started by
    hand for ``run --external`` ends with its run; the orchestrator stops the nodes it starts
    itself, and a warm node serves run after run."""

    CHECK_s = 0.25  # between looks at the graph (s, wall)
    #: The propagator gone this long (s, wall): what came before it left is handled first
    #: (the recorder writes the summary), and a publisher the graph lists late is not missed.
    GRACE_s = 0.5

    def __init__(self, node):
        self.enabled = os.environ.get(END_WITH_RUN_VAR) == "1"
        self.node = node
        self.seen = False  # a propagator was on the graph
        self.left_at = None  # when the last one left (monotonic s)
        self.next_check = 0.0

    def gone(self) -> bool:
        if not self.enabled:
            return False
        now = time.monotonic()
        if now < self.next_check:
            return False
        self.next_check = now + self.CHECK_s
        if self.node.count_publishers(contract.STATE.in_network()) > 0:
            self.seen, self.left_at = True, None
        elif self.seen and self.left_at is None:
            self.left_at = now
        return self.left_at is not None and now - self.left_at >= self.GRACE_s

    def reason(self) -> str:
        return (f"the run's propagator has left the graph ({contract.STATE.in_network()} has "
                "no publisher): the run is over, stopping")


def _spin_until_done(node, executor, watch, turn_s: float, stop=None, run=None) -> int:
    """Turn ``executor`` until ``node`` is done (or ``stop``, a ``threading.Event``, is set):
    EXIT_OK, or EXIT_FAILED once the process that started this one is gone; EXIT_OK once
    ``run`` (a :class:`RunWatch`) sees the run over."""
    while not node.done and not (stop is not None and stop.is_set()):
        executor.spin_once(timeout_sec=turn_s)
        if watch.gone():
            print(f"{node.get_name()}: {watch.reason()}", file=sys.stderr)
            return EXIT_FAILED
        if run is not None and run.gone():
            node.get_logger().info(run.reason())
            return EXIT_OK
    return EXIT_OK


def _shut_down(node, code: int) -> int:
    """``node.on_shutdown()``; the run's exit code from ``code`` and the node's."""
    code = code or node.exit_code
    try:
        node.on_shutdown()
    except Exception as exc:  # noqa: BLE001 - report, then exit non-zero
        print(f"{node.get_name()}: shutdown failed: {exc}", file=sys.stderr)
        code = code or EXIT_FAILED
    return code


def exit_code_of(exc: SystemExit) -> int:
    """A node's ``SystemExit`` as Python's own exit treats it: ``None`` is 0, an integer its
    status; anything else (a refusal, ``SystemExit("laser.model = ...")``) is printed on
    stderr, as one line, and is status 1."""
    if exc.code is None or isinstance(exc.code, int):
        return int(exc.code or 0)
    print(" ".join(str(exc.code).split()), file=sys.stderr, flush=True)
    return EXIT_FAILED


def spin_node(node_class, args=None) -> int:
    """Create ``node_class``, spin it with the EventsExecutor until done or shut down.

    A node ends itself with ``stop(code)`` or ``fail(message)`` (the loop checks ``done``
    between callbacks; an exception in a callback would be logged as FATAL); SIGINT/SIGTERM shut the context down (ExternalShutdownException is the normal
    end). A ``SystemExit`` from the node's constructor or a callback ends it as
    :func:`exit_code_of` says. Returns the node's exit code.
    """
    rclpy.init(args=args if args is not None else sys.argv)
    code = EXIT_OK
    node = None
    try:
        from rclpy.experimental import EventsExecutor
        node = node_class()
        # Measured with rclpy 7.1.6: the EventsExecutor must be given the node after all its
        # entities exist, and its spin() neither fires timers nor passes exceptions on, while
        # spin_once() does both.
        executor = EventsExecutor()
        executor.add_node(node)
        code = _spin_until_done(node, executor, ParentWatch(), 0.2, run=RunWatch(node))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except SystemExit as exc:
        code = exit_code_of(exc)
    finally:
        if node is not None:
            code = _shut_down(node, code)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


class _RclLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """YAML as rcl's parameter-file parser reads it: a date-time is text (rcl has no such
    type), everything else as the safe loader types it (bool, integer, double, string).
    libyaml's parser where PyYAML has it (a run's file: 2 ms against 15 ms)."""


_RclLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:timestamp"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}


def _flat_parameters(tree: dict, prefix: str = "") -> dict:
    """{dotted name: rclpy Parameter} of a ``ros__parameters`` mapping."""
    from rclpy.parameter import Parameter
    out = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flat_parameters(value, name + "."))
        else:
            out[name] = Parameter(name, value=value)
    return out


class _EndpointPool:
    """A warm node's endpoints, kept from one run to the next (:meth:`ScenarioNode.reset`).

    Each one is keyed by what makes it (publisher or subscription, type, topic, QoS, raw):
    ``used`` holds those of the current run, ``free`` those of the last run not asked for
    again yet. Why keep them: an endpoint made anew is announced to every participant again,
    and on this stack such a second announcement reached the others after 0.1-3 s (measured:
    a publisher destroyed and made again in a running process, or in a new context of it),
    against under 1 ms for the first; a graph whose nodes were made anew spent most of a
    short run waiting for its own endpoints.
    """

    def __init__(self, node):
        self.node = node
        self.used, self.free = {}, {}
        self.timers = []
        #: Parameters the rcl node declared itself (``use_sim_time``): they stay.
        self.base_parameters = set(node._parameters)

    def take(self, key):
        ep = self.free.pop(key)
        self.used[key] = ep
        return ep

    def drain(self) -> None:
        """Every endpoint is free again, and what came in since the last run is dropped."""
        self.free.update(self.used)
        self.used = {}
        for key, ep in self.free.items():
            if key[0] == "sub":
                while ep.handle.take_message(ep.msg_type, ep.raw) is not None:
                    pass

    def built(self) -> None:
        """The run's node is built: endpoints it did not ask for are destroyed."""
        for key, ep in self.free.items():
            if key[0] == "pub":
                self.node.destroy_publisher(ep)
            else:
                self.node.destroy_subscription(ep)
        self.free = {}


#: A warm node's turn of the executor while it waits (s, wall): how soon it sees a stop.
WARM_TURN_S = 0.005


def serve_node(node_class, next_job, report) -> int:
    """A warm node process: one rclpy context, one DDS participant and one node for run
    after run.

    ``next_job()`` blocks until the next run's job and returns ``(ros_args, stop, go)``:
    ``ros_args`` (``--params-file``, remappings) are the node's own arguments for that run;
    ``stop`` and ``go`` are ``threading.Event`` s: ``stop`` set when the run is to end (the
    nodes other than the propagator wait for more steps until then), ``go`` once the node may
    start (the propagator is built with the others but held until each of them is built: their
    endpoints stay on the graph from run to run, so the graph cannot tell). None from
    ``next_job``: no more runs. The first run makes ``node_class(cli_args=ros_args,
    warm=True)``; each later one :meth:`ScenarioNode.reset` s it from its own parameter file
    (a new node's attributes on the same rcl node and endpoints). ``report(code)`` is called with each run's exit code
    once its node has stopped (``on_shutdown``: the bag is closed). A run that fails destroys
    its node (the next run makes a new one; the orchestrator stops the processes anyway).
    SIGINT/SIGTERM shut the context down and end the process, as for :func:`spin_node`.
    Returns the exit code of the process.
    """
    rclpy.init(args=["--ros-args", "--disable-external-lib-logs"])
    from rclpy.experimental import EventsExecutor
    watch = ParentWatch()
    node = None  # kept from run to run while every run ends cleanly
    try:
        while rclpy.ok():
            job = next_job()
            if job is None:
                return EXIT_OK
            ros_args, stop, go = job
            code, executor = EXIT_OK, None
            try:
                if node is None:
                    node = node_class(cli_args=list(ros_args), warm=True)
                else:
                    node.reset(ros_args)
                executor = EventsExecutor()
                executor.add_node(node)
                report(None)  # built
                while not go.wait(WARM_TURN_S):  # a held node: until every other is built
                    if stop.is_set() or not rclpy.ok() or watch.gone():
                        break
                if go.is_set() and not stop.is_set():
                    node.on_built()
                # The EventsExecutor has no guard conditions (and its wake() does not end a
                # spin_once): short turns, so that a stop is seen within WARM_TURN_S.
                code = _spin_until_done(node, executor, watch, WARM_TURN_S, stop)
            except (KeyboardInterrupt, ExternalShutdownException):
                return EXIT_FAILED if node is None else (node.exit_code or EXIT_OK)
            except Exception:  # noqa: BLE001 - the node's constructor or a callback
                import traceback
                traceback.print_exc()
                code = EXIT_FAILED
            finally:
                if node is not None:
                    code = _shut_down(node, code)
                    if executor is not None:
                        executor.shutdown()
                    if code == EXIT_OK and rclpy.ok():
                        node.end_run()
                    else:  # a failed run's node is not built on again
                        node.destroy_node()
                        node = None
                for stream in (sys.stdout, sys.stderr):
                    stream.flush()
                if rclpy.ok():
                    report(code)
            if watch.gone():
                return EXIT_FAILED
        return EXIT_OK
    finally:
        # The node kept for the next run goes first: a context with a node left is not
        # finalised, its DDS participant then never leaves the graph (the others keep its
        # endpoints until its lease ends: a second propagator for the next graph here).
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


class PrivateNode:
    """A node in a context of its own, with its own executor and no signal handlers.

    For the orchestrator's monitor and for ``check-node``: they run inside processes (tests,
    the command line) that must keep their own SIGINT handling and may hold other contexts.
    """

    def __init__(self, name: str, domain_id: int):
        from rclpy.executors import SingleThreadedExecutor
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self) -> None:
        """Destroy the node and shut its context down."""
        try:
            self.executor.shutdown()
            self.node.destroy_node()
        finally:
            if self.context.ok():
                rclpy.shutdown(context=self.context)
