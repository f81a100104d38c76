"""The orchestrator: starts the node processes, waits for the graph, runs, reports.

``run(RunPlan(scenario, out_dir, ...))`` returns a :class:`RunResult`; ``laser-station run`` is
its command line. Each node is its own process, started with the venv's Python and the parent's
environment plus ``ROS_DOMAIN_ID`` (unique per run unless given: ``domain_lock``),
``ROS_LOG_DIR`` and the transport of ``laser_station.ros.transport`` (on one host: UDP on the
loopback interface, discovery by unicast to 127.0.0.1; never Fast DDS's shared memory): the
built-in nodes forked from one launcher process that imported their modules and loaded the
numba kernels once (``laser_station.ros.processes``), a ``--replace`` command as it is; with
``composed``, every built-in node in one process (``laser_station.ros.composed``,
``OUT/logs/composed.log``). Node output goes to ``OUT/logs/ROLE.log``. The ROS parameter file
generated from the scenario is ``OUT/params.yaml`` (``roles.params_for``). A plan with
``graph=WarmGraph()`` runs on node processes kept from the graph's last run
(``laser_station.ros.warm_graph``: a study's runs through the graph). The orchestrator's own
node is ``monitor.Monitor``.

The rooms: ``domain_lock`` (one domain id a run, no ROS), ``roles`` (names, topics, commands,
parameters), ``processes`` (the launcher and the handles on every node process), ``warm_graph``,
``monitor``, and this module (the plan, the run's loop, its stop and its results).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import json
from pathlib import Path
import shlex
import signal
import time

from laser_station.ros import contract
from laser_station.ros.domain_lock import DomainTakenError, claim_domain_id
from laser_station.ros.errors import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    RunError,
)
from laser_station.ros.monitor import Monitor
from laser_station.ros.nodes.base import WATCH_PARENT_VAR
from laser_station.ros.params_file import write_params_file
from laser_station.ros.processes import (
    CommandProcess,
    ForkedNode,
    Launcher,
    dies_with_parent,
    node_env,
    stop_all,
)
from laser_station.ros.roles import (
    BUILTIN_ROLES,
    RECORD_MODES,
    builtin_command,
    command_of,
    composed_command,
    default_record,
    expand_roles,
    graph_roles,
    params_for,
    role_topic,
    station_args,
)
from laser_station.ros.warm_graph import WarmGraph
from laser_station.scenario import Scenario
from laser_station.sim.result import SimResult

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_USAGE", "DomainTakenError",
           "RunError", "RunPlan", "RunResult", "WarmGraph", "check_out_dir", "claim_domain_id",
           "run"]


@dataclass
class RunPlan:
    """What a run of the node graph is to do: the scenario, where its results go, and how the
    graph is made up.

    Attributes
    ----------
    scenario : Scenario
    out_dir : Path
        The run's folder (``check_out_dir``: it must not hold an earlier run).
    domain_id : int or None
        The ``ROS_DOMAIN_ID`` (None: a free one, ``domain_lock.claim_domain_id``).
    record, storage : bool, "mcap" or "sqlite3"
        Record the run (the recorder node) and the bag's storage.
    replace : {role: command string}
        Start this command instead of the built-in node; ``{params}`` in it is replaced by the
        parameter file's path (also in ``LASER_STATION_PARAMS``). A role not built in
        (an extra force node) needs its topic in ``extra_force_topics``.
    external : [role]
        Start nothing for these roles: wait for them to appear on the graph.
    extra_force_topics : [topic]
        Force topics beyond laser/force and drag/force that the propagator sums.
    connect_timeout_s, silence_timeout_s : float, s
        Start-up (the connection and the first step's answers) and a later step's answer.
    progress : callable(t_s, perigee_altitude_km, engagements) or None
        From the propagator's status on /diagnostics, about once a second.
    composed : bool
        Every built-in node in one process (``OUT/logs/composed.log``).
    node_classes : {role: "module:Class" or "file.py:Class"}
        ``composed`` only: compose this ScenarioNode subclass for the role instead of the
        built-in class (a plug-in written as a node class).
    record_mode : "all", "passes" or None
        The bag's steps: every one, or those the time series keeps (``sim.result.SeriesRule``);
        None: :func:`roles.default_record`.
    viz : bool
        The recorder draws the viewer's topics (``viz/markers``, ``viz/subsatellite``: it
        publishes them and keeps them in the bag); nothing without a recorder.
    graph : WarmGraph or None
        Run on these warm node processes (started by the first run that is given it, kept
        for the next; see :class:`WarmGraph`) and on its domain id. Built-in nodes in
        separate processes only: not with ``replace``, ``external`` or ``composed``.
    announce : callable(domain_id) or None
        Called with the run's ``ROS_DOMAIN_ID`` once it is claimed, before any node starts
        (the command line prints it: a person can listen to the graph).
    finished : callable(SimResult) or None
        Called with the run's result once it is read (from the bag or the summary topic),
        before the results are written (the progress bar's final state).
    phase : callable(str) or None
        Called with what the orchestrator does after the run: "reading the bag", then
        "writing outputs (N files)".
    """

    scenario: Scenario
    out_dir: Path
    domain_id: int | None = None
    record: bool = True
    storage: str = "mcap"
    replace: dict = field(default_factory=dict)
    external: list = field(default_factory=list)
    extra_force_topics: list = field(default_factory=list)
    connect_timeout_s: float = 60.0
    silence_timeout_s: float = 5.0
    progress: Callable | None = None
    composed: bool = False
    node_classes: dict | None = None
    record_mode: str | None = None
    viz: bool = True
    graph: WarmGraph | None = None
    announce: Callable | None = None
    finished: Callable | None = None
    phase: Callable | None = None


@dataclass
class RunResult:
    """What ``run`` produced."""

    result: SimResult | None
    out_dir: Path
    bag_path: Path | None
    exit_code: int
    error: str | None = None
    domain_id: int = 0
    exit_codes: dict = field(default_factory=dict)


def run(plan: RunPlan) -> RunResult:
    """Run the node graph as ``plan`` says and write the results to ``plan.out_dir``.

    The built-in nodes are forked from one pre-loaded launcher process
    (``laser_station.ros.processes``), each its own process; with ``composed`` they all run in
    one process and one executor instead (``laser_station.ros.composed``: the same node
    names, namespaces, topics and parameters, messages between them delivered in process).
    ``--replace`` commands are always processes of their own. A failure is a RunResult with
    ``exit_code`` 1 and its ``error`` line; a stop signal (SIGINT, SIGTERM, SIGHUP) one with
    130; both keep what the bag holds.
    """
    if plan.graph is not None and (plan.replace or plan.external or plan.composed):
        raise ValueError("a warm graph runs the built-in nodes in processes of their own: "
                         "not with replace, external or composed")
    record_mode = plan.record_mode or default_record(plan.scenario)
    if record_mode not in RECORD_MODES:
        raise RunError(f"--record {record_mode!r}; expected one of {', '.join(RECORD_MODES)}")
    return _Run(plan, record_mode).go()


class _Run:
    """One run of :func:`run`: its processes, its monitor, its domain id and its loop."""

    def __init__(self, plan: RunPlan, record_mode: str):
        s = plan.scenario
        self.plan, self.s, self.record_mode = plan, s, record_mode
        self.replace = {r: cmd for name, cmd in (plan.replace or {}).items()
                        for r in expand_roles(s, [name])}
        self.external = expand_roles(s, plan.external or [])
        self.extra_force_topics = list(plan.extra_force_topics or [])
        self.out_dir = Path(plan.out_dir).resolve()
        self.procs, self.launcher = [], None
        self.stop_requests = []

    def go(self) -> RunResult:
        check_out_dir(self.out_dir)
        self._claim_and_prepare()
        plan, s = self.plan, self.s
        roles = graph_roles(s, plan.record)
        roles += [r for r in [*self.replace, *self.external] if r not in roles]
        builtin = [r for r in roles if r not in self.external and r not in self.replace]
        # Every role but the propagator must offer its topic before the run counts as
        # connected: the built-in ones and each extra force node the propagator awaits (one
        # that never joins is named, not taken for a propagator that fell silent).
        awaited = [r for r in roles if r != "propagator" and (
            r.rpartition("/")[2] in BUILTIN_ROLES or role_topic(r) in self.extra_force_topics)]
        self.wall0 = time.monotonic()
        error, code, interrupted = None, EXIT_OK, False
        previous_handlers = _catch_stop_signals(self.stop_requests)
        try:
            self._start(builtin)
            self._watch(awaited)
        except RunError as exc:
            error, code = str(exc), EXIT_FAILED
        except KeyboardInterrupt:
            interrupted, code = True, EXIT_INTERRUPTED
        finally:
            # Signals stay caught until the results are written: a second Ctrl-C (or a
            # SIGTERM) while the nodes stop must not break the stop off half-way.
            exit_codes = self._stop(clean=error is None and not interrupted)
        try:
            bag = self.out_dir / "bag" if plan.record else None
            error = self._write_results(bag, error, interrupted)
            if error and code == EXIT_OK:  # the bag unreadable, the results not written
                code = EXIT_FAILED
        finally:
            _restore_signals(previous_handlers)
        return RunResult(self.result, self.out_dir, bag, code, error, self.domain_id,
                         exit_codes)

    def _claim_and_prepare(self) -> None:
        """Claim the domain id (before anything is started or written: another run of this
        machine on the id refuses), write the parameter file, start the monitor."""
        plan, s, out_dir = self.plan, self.s, self.out_dir
        graph = plan.graph
        if graph is not None:
            self.domain_id, self.domain_lock = graph.claim(plan.domain_id)
        else:
            self.domain_id, self.domain_lock = claim_domain_id(plan.domain_id)
        if plan.announce is not None:
            plan.announce(self.domain_id)
        self.params_file = out_dir / "params.yaml"
        self.logs = out_dir / "logs"
        try:
            self.logs.mkdir(parents=True, exist_ok=True)
            write_params_file(self.params_file, s, params_for(
                s, out_dir, plan.record, plan.storage, self.extra_force_topics,
                self.record_mode, plan.viz, plan.connect_timeout_s))
            env = node_env(self.domain_id, self.logs / "ros", localhost=not self.external)
            env["LASER_STATION_PARAMS"] = str(self.params_file)
            env[WATCH_PARENT_VAR] = "1"  # the nodes end when this process is gone (even killed)
            self.env = env
            self.monitor = (graph.monitor_for(env) if graph is not None
                            else Monitor(self.domain_id, env))
            if graph is None and (not plan.record or "recorder" in self.external):
                # No bag here: the monitor keeps the steps for the series and the plots
                # (a warm graph's runs, a study's, keep the figures only).
                self.monitor.follow_steps(s)
        except BaseException:
            if graph is None:
                self.domain_lock.close()
            raise

    def _start(self, builtin: list[str]) -> None:
        """Start the ``--replace`` commands, then the built-in nodes (forked by the launcher,
        or composed in one process)."""
        env, logs, params_file = self.env, self.logs, self.params_file
        for role in self.replace:
            cmd = command_of(self.replace[role], params_file)
            if station_args(role):
                cmd += ["--ros-args", *station_args(role)]
            try:
                # Ends with this process even when it is SIGKILLed (the built-in nodes watch
                # their parent themselves; a command of yours need not).
                self.procs.append(CommandProcess(role, dies_with_parent(cmd, env), env,
                                                 logs / f"{role.replace('/', '.')}.log"))
            except OSError as exc:
                raise RunError(f"cannot start node {role} ({shlex.join(cmd)}): "
                               f"{exc.strerror or exc}") from None
        if builtin and self.plan.composed:
            cmd = composed_command(builtin, params_file, logs / "composed.json",
                                   self.plan.node_classes)
            self.procs.append(CommandProcess("composed", cmd, env, logs / "composed.log",
                                             roles=builtin))
        elif builtin:
            specs = [{"role": r, "module": f"laser_station.ros.nodes.{r.rpartition('/')[2]}",
                      "argv": builtin_command(r, params_file)[3:],
                      "log": str(logs / f"{r.replace('/', '.')}.log")} for r in builtin]
            graph = self.plan.graph
            try:
                self.launcher = (graph.launch(specs, env, logs) if graph is not None
                                 else Launcher(specs, env, logs))
            except OSError as exc:
                raise RunError(f"cannot start the node launcher: {exc.strerror or exc}") \
                    from None
            self.procs += [ForkedNode(self.launcher, sp["role"], Path(sp["log"]))
                           for sp in specs]

    def _watch(self, awaited: list[str]) -> None:
        """The run's loop, until the propagator ends with its figures: stop signals, the
        connection, the heartbeat and progress, processes that end. RunError names what
        failed; KeyboardInterrupt is a stop signal."""
        plan, monitor, procs = self.plan, self.monitor, self.procs
        by_role = {r: p for p in procs for r in p.roles}
        prop = by_role.get("propagator")
        connected, pids_written = False, False
        last_beat = time.monotonic()
        warm_up = _WarmUpClock(self.launcher)
        while True:
            monitor.spin(0.05)
            if self.stop_requests:
                raise KeyboardInterrupt
            if not pids_written and all(p.pid is not None for p in procs):
                (self.out_dir / "pids.json").write_text(json.dumps(
                    {r: p.pid for p in procs for r in p.roles}))
                pids_written = True
            elif not pids_written:
                warm_up.sample()
            self._refuse_a_second_graph()
            if not connected:
                missing = [r for r in awaited if monitor.count_publishers(role_topic(r)) == 0]
                if not missing and monitor.count_publishers(contract.STATE.name) > 0:
                    connected = True
                    # Silence counts from here: starting the processes may take long.
                    last_beat = max(last_beat, time.monotonic())
                elif (time.monotonic() - self.wall0 - warm_up.busy_s
                      > plan.connect_timeout_s):
                    raise RunError(f"graph not connected after {plan.connect_timeout_s:g} s: "
                                   "no " + ", ".join(f"{r} ({role_topic(r)})"
                                                     for r in missing))
            beat = monitor.propagator_beat()
            if beat is not None:
                last_beat = beat
                if plan.progress is not None and monitor.last_t_s is not None:
                    plan.progress(monitor.last_t_s, monitor.last_perigee_km,
                                  monitor.last_engagements)
            if self._ended(prop):
                break
            # Until the first step is answered, silence is start-up (a node loading or
            # compiling at its first message, a slow machine): --connect-timeout allows it.
            allowed_s = plan.silence_timeout_s + 5.0 if monitor.last_steps else max(
                plan.connect_timeout_s, plan.silence_timeout_s) + 5.0
            if connected and time.monotonic() - last_beat > allowed_s:
                raise RunError(f"node propagator fell silent for more than {allowed_s:g} s"
                               + ("" if monitor.last_steps else " before its first step"))
        if not monitor.finished():
            monitor.spin(0.3)  # the summary may still be on its way
        monitor.drain(self.s)  # the steps still queued (a run without a recorder)

    def _refuse_a_second_graph(self) -> None:
        others = self.monitor.time_masters()
        if len(others) > 1:  # another run's propagator (or any node) beside ours
            raise RunError(f"two graphs on ROS domain {self.domain_id}: "
                           f"{', '.join(others)[:120]} publish {contract.STATE.name} or "
                           f"{contract.CLOCK.name}; one run a domain id: stop the other, "
                           "or give this run another --domain-id")

    def _ended(self, prop) -> bool:
        """The run is over (the propagator ended with its figures); RunError for a process
        that ended before it."""
        monitor = self.monitor
        if prop is None and "propagator" in self.external and monitor.finished():
            return True  # a propagator on another host reported its final figures
        if prop is not None and prop.poll() is not None:
            if prop.poll() == 0:
                return True
            raise RunError(_exit_error(prop, "propagator"))
        if (prop is not None and monitor.finished() and prop.pid is not None
                and not getattr(prop, "running", lambda: True)()):
            return True  # it ended with its figures, unreported (a stopped launcher)
        for p in self.procs:
            if p is not prop and p.poll() is not None:
                raise RunError(_exit_error(p))
        return False

    def _stop(self, clean: bool) -> dict:
        """Stop the nodes (a warm graph keeps them after a clean run); each role's exit
        status. The monitor and the domain id go with the run unless a warm graph holds
        them."""
        graph = self.plan.graph
        if graph is not None:
            exit_codes = graph.end_run(self.procs, clean=clean)
        else:
            exit_codes = stop_all(self.procs, self.launcher)
        for p in self.procs:
            if p.role == "composed":
                exit_codes.pop("composed")
                exit_codes.update(_composed_status(p)["exit_codes"])
        if graph is None:
            self.monitor.close()
            self.domain_lock.close()
        return exit_codes

    def _write_results(self, bag_dir, error, interrupted) -> str | None:
        """The run's figures (from the bag, or from the summary topic without one) into
        summary.json and the plots; the error line (a bag that cannot be read is one)."""
        from laser_station.app import output
        from laser_station.ros import bag
        plan, s = self.plan, self.s
        wall_s = time.monotonic() - self.wall0
        self.result = None
        if plan.record and bag_dir.exists():
            if plan.phase is not None:
                plan.phase("reading the bag")
            try:
                self.result = bag.result_from_bag(bag_dir, wall_time_s=wall_s,
                                                  interrupted=interrupted)
            except bag.BagError as exc:
                error = error or str(exc)
        elif not plan.record or "recorder" in self.external:  # no bag: from /diagnostics
            self.result = self.monitor.result(s, wall_s, interrupted)
            if self.result is not None:
                self.result.record = self.record_mode if plan.record else "none"
        if self.result is not None:
            # The run knows why it ended: a stop signal (interrupted) or an error, never
            # both (the bag alone would call any campaign cut short interrupted).
            self.result.interrupted = interrupted
            self.result.error, self.result.ros_domain_id = error, self.domain_id
            if plan.finished is not None:
                plan.finished(self.result)
            if plan.phase is not None:
                plan.phase(f"writing outputs ({len(output.planned_outputs(self.result))} "
                           "files)")
            try:
                output.write_all(self.result, self.out_dir)
            except OSError as exc:  # a full disk: each file is whole or absent (app.files)
                error = error or (f"writing the results to {self.out_dir} failed "
                                  f"({exc.strerror or exc})"
                                  + ("; the bag holds the run (laser-station report)"
                                     if plan.record and bag_dir.exists() else ""))
        return error


class _WarmUpClock:
    """The wall time the node launcher spent compiling before it started the nodes.

    The launcher compiles (or loads) every kernel a run calls before it forks the nodes
    (``processes``: ``engine.warm_up``): about 11 s of CPU with an empty numba cache, several
    times that on a loaded machine. That is not the graph failing to connect, so
    ``--connect-timeout`` does not count it: every poll interval in which the launcher's CPU
    time (``/proc/PID/stat``, utime + stime) grew is taken off the connection's clock. A
    launcher that is stopped (SIGSTOP) or hangs without computing gains no CPU time, so its
    clock runs and the connection's time still runs out.
    """

    def __init__(self, launcher) -> None:
        self.pid = getattr(getattr(launcher, "popen", None), "pid", None)
        self.busy_s = 0.0
        self._last = (time.monotonic(), self._cpu_ticks())

    def _cpu_ticks(self) -> int | None:
        if self.pid is None:
            return None
        try:
            with open(f"/proc/{self.pid}/stat") as fh:
                fields = fh.read().rpartition(")")[2].split()
            return int(fields[11]) + int(fields[12])  # utime, stime (stat fields 14, 15)
        except (OSError, ValueError, IndexError):  # not Linux, or the launcher has ended
            return None

    def sample(self) -> None:
        """Take the interval since the last sample off the clock if the launcher computed."""
        now, ticks = time.monotonic(), self._cpu_ticks()
        t0, ticks0 = self._last
        if ticks is not None and ticks0 is not None and ticks > ticks0:
            self.busy_s += now - t0
        self._last = (now, ticks)


def check_out_dir(out_dir: Path) -> None:
    """A run's folder must not hold an earlier run (its bag, summary and logs would be
    overwritten or mixed with this one's): RunError, before anything is started."""
    out_dir = Path(out_dir)
    earlier = [n for n in ("bag", "summary.json", "pids.json") if (out_dir / n).exists()]
    if earlier:
        raise RunError(f"--out {str(out_dir)[:120]!r} holds an earlier run "
                       f"({', '.join(earlier)}); give a new folder (nothing was overwritten)")


def _composed_status(p) -> dict:
    """What the composed process wrote at its end (each node's exit status, the node that
    failed); every node has the process's status if it wrote nothing (killed)."""
    try:
        status = json.loads(Path(p.log_path).with_suffix(".json").read_text())
    except (OSError, ValueError):
        status = {}
    status.setdefault("exit_codes", {r: p.poll() for r in p.roles})
    return status


def _exit_error(p, role: str | None = None) -> str:
    """The run's error line for a process that ended: the node, its status, its last words."""
    code = p.poll()
    if p.role != "composed":
        during = "" if role == "propagator" else " during the run"
        return f"node {p.role} exited with status {code}{during}: {p.tail()}"
    status = _composed_status(p)
    if status.get("failed"):
        return (f"node {status['failed']} failed in the composed process (status {code}): "
                f"{status.get('error') or p.tail()}")
    return f"the composed process ({', '.join(p.roles)}) exited with status {code}: {p.tail()}"


#: The signals that stop a run cleanly (Ctrl-C, ``kill``, a closed terminal).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _catch_stop_signals(requests: list) -> dict:
    """Turn SIGINT/SIGTERM/SIGHUP into a request the run loop sees between two polls.

    A KeyboardInterrupt raised at an arbitrary point (inside an rclpy call, say) could be lost
    or leave the monitor half-way; the flag is checked at one place. Main thread only.
    """
    import threading
    if threading.current_thread() is not threading.main_thread():
        return {}
    old = {}
    # SIGHUP too: a closed terminal stops the run like Ctrl-C (the nodes, the bag, the
    # summary), instead of killing the orchestrator and leaving its nodes behind.
    for sig in STOP_SIGNALS:
        old[sig] = signal.signal(sig, lambda signum, frame: requests.append(signum))
    # The command line holds these back while it starts (imports, rclpy): one that came then
    # arrives now, as a request (and every process started from here gets them unblocked).
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    return old


def _restore_signals(old: dict) -> None:
    for sig, handler in old.items():
        signal.signal(sig, handler)
