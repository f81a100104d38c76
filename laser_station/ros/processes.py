"""The processes of a run: the launcher that forks the built-in nodes, and the orchestrator's
handles on every node process.

Handles (the orchestrator's side): :class:`CommandProcess` (a ``--replace`` command or the
composed process, started with Popen), :class:`Launcher` (the launcher process and what it
reports) and :class:`ForkedNode` (a built-in node it forked), one interface for the three;
:func:`stop_all` ends them, :func:`dies_with_parent` makes a command end with this process,
:func:`node_env` is a node's environment. This module imports nothing of ROS: the launcher
process runs it (``python -m laser_station.ros.processes``).

The launcher: the built-in node processes of a run, forked from one pre-loaded process. Every
node process imports the same modules (rclpy, the message packages, numpy, numba, the
scenario and the roles) and starts numba: about 0.8 s of CPU a process, measured, and a run
starts five of them at once (two more per extra station) on cores that other jobs share.
The launcher does that once and then forks one child per node. Each child is a process of its
own as before (its own DDS participant, log file, pid, signals and exit status) and runs the
``main`` that ``python -m laser_station.ros.nodes.ROLE`` runs; rclpy is initialised only in
the children (nothing of ROS runs in the launcher before it forks).

With ``--serve`` the children are warm node processes (``nodes.base.serve_node``) that take
run after run, for ``warm_graph.WarmGraph``: SPEC.json then names each role's node class
(``"class": "MODULE:CLASS"``) and the log it writes to until its first run; each run comes as a
line on stdin (below) and each child reports ``ready ROLE 0`` once its node of the run is built
and ``done ROLE CODE`` once it has stopped.

Protocol (the orchestrator's side is :class:`Launcher`)::

    python -m laser_station.ros.processes SPEC.json
        SPEC.json: [{"role": ROLE, "module": MODULE, "argv": [...], "log": PATH}, ...]
    stdout: "started ROLE PID" for each child, then "exit ROLE CODE" as each ends
            (CODE as subprocess gives it: negative for a signal)
    stdin:  end of file (the orchestrator is done, or gone): SIGINT to every child still
            running, SIGKILL after 10 s. Before the children exist: none is started (exit 130).

    python -m laser_station.ros.processes --serve SPEC.json
        stdin lines (JSON): {"run": N, "jobs": {ROLE: {"argv": [...], "log": PATH[, "hold":
            true]}}}, {"go": N, "roles": [ROLE...]} (a held node may start), {"stop": N}
        stdout: "started ROLE PID", then per run "ready ROLE 0" and "done ROLE CODE", and
            "exit ROLE CODE" when a process ends; end of file on stdin as above
"""

from __future__ import annotations

import errno
import importlib
import json
import os
from pathlib import Path
import re
import select
import shutil
import signal
import subprocess
import sys
import time
import traceback

from laser_station.ros import transport

GRACE_S = 10.0
EXIT_NOT_STARTED = 130


def _stdin_closed() -> tuple[bool, bytes]:
    """Whether the orchestrator closed our stdin (without blocking), and what it had sent."""
    ready, _, _ = select.select([0], [], [], 0)
    if not ready:
        return False, b""
    data = os.read(0, 65536)
    return data == b"", data


def _redirect(path: str) -> None:
    """The process's stdout and stderr to ``path`` (truncated)."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)


def _start_child(spec: dict, inherited_fds) -> None:
    """In a forked child: the node's own session and log, stdin from nothing."""
    for fd in inherited_fds:  # the siblings' pidfds (and control pipes)
        os.close(fd)
    os.setsid()  # signals to the node alone, as ``start_new_session`` gives a Popen
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)
    _redirect(spec["log"])
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)


def _child(spec: dict, inherited_fds) -> None:
    """In the forked child: the node's own session, log and main; never returns."""
    code = 1
    try:
        _start_child(spec, inherited_fds)
        module = importlib.import_module(spec["module"])
        sys.argv = [module.__file__, *spec["argv"]]
        code = int(module.main(list(sys.argv)) or 0)
    except SystemExit as exc:
        code = int(exc.code or 0)
    except BaseException:  # noqa: BLE001 - the traceback goes to the node's log
        traceback.print_exc()
    from laser_station.ros.nodes.base import exit_process
    exit_process(code)


def _warm_child(spec: dict, control_fd: int, inherited_fds) -> None:
    """In a forked child of ``--serve``: a warm node process (``nodes.base.serve_node``) that
    takes its runs from ``control_fd``; never returns."""
    import queue
    import threading
    code = 1
    try:
        report_fd = os.dup(1)  # the launcher's stdout: "done ROLE CODE" lines
        _start_child(spec, inherited_fds)
        module_name, _, class_name = spec["class"].partition(":")
        node_class = getattr(importlib.import_module(module_name), class_name)
        jobs = queue.Queue()
        current = {"stop": None, "go": None}

        def read_control():
            with os.fdopen(control_fd, "rb") as fh:
                for line in fh:  # one message a line, until the launcher closes the pipe
                    msg = json.loads(line)
                    if "stop" in msg or "go" in msg:
                        event = current["stop" if "stop" in msg else "go"]
                        if event is not None:
                            event.set()
                    else:
                        current["stop"], current["go"] = threading.Event(), threading.Event()
                        if not msg.get("hold"):
                            current["go"].set()
                        jobs.put((msg, current["stop"], current["go"]))
            for event in (current["stop"], current["go"]):
                if event is not None:
                    event.set()
            jobs.put(None)  # the launcher is gone or done: no more runs

        threading.Thread(target=read_control, daemon=True).start()

        def next_job():
            import rclpy
            while rclpy.ok():
                try:
                    job = jobs.get(timeout=0.2)
                except queue.Empty:
                    continue
                if job is None:
                    return None
                msg, stop, go = job
                _redirect(msg["log"])
                return msg["argv"], stop, go
            return None

        def report(code):
            line = f"ready {spec['role']} 0" if code is None else f"done {spec['role']} {code}"
            os.write(report_fd, (line + "\n").encode())

        from laser_station.ros.nodes.base import serve_node
        code = serve_node(node_class, next_job, report)
    except SystemExit as exc:
        code = int(exc.code or 0)
    except BaseException:  # noqa: BLE001 - the traceback goes to the node's log
        traceback.print_exc()
    from laser_station.ros.nodes.base import exit_process
    exit_process(code)


def launcher_main(argv: list[str]) -> int:
    """The launcher process (``python -m laser_station.ros.processes [--serve] SPEC.json``)."""
    serve = argv[:1] == ["--serve"]
    with open(argv[-1]) as fh:
        specs = json.load(fh)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the orchestrator stops us (stdin)
    for spec in specs:
        importlib.import_module(spec["module"])
    from laser_station.sim import engine
    engine.warm_up()  # numba's start-up and every kernel a run calls, once for every child
    closed, pending = _stdin_closed()
    if closed:
        return EXIT_NOT_STARTED
    children = {}  # pid -> role
    pidfds = {}  # pidfd -> pid
    controls = {}  # role -> write end of the child's control pipe (--serve)
    for spec in specs:
        sys.stdout.flush()
        if serve:
            read_fd, write_fd = os.pipe()
        pid = os.fork()
        if pid == 0:
            if serve:
                _warm_child(spec, read_fd, [*pidfds, *controls.values(), write_fd])
            _child(spec, list(pidfds))
        if serve:
            os.close(read_fd)
            controls[spec["role"]] = write_fd
        children[pid] = spec["role"]
        pidfds[os.pidfd_open(pid)] = pid
        print(f"started {spec['role']} {pid}", flush=True)
    stdin_open, kill_at = True, None
    pending = _forward_lines(pending, controls)
    while children:
        watch = list(pidfds) + ([0] if stdin_open else [])
        ready, _, _ = select.select(watch, [], [], 0.5)
        if stdin_open and 0 in ready:
            chunk = os.read(0, 65536)
            if chunk == b"":
                stdin_open, kill_at = False, time.monotonic() + GRACE_S
                for fd in controls.values():
                    os.close(fd)
                controls.clear()
                for pid in children:
                    _signal(pid, signal.SIGINT)
            pending = _forward_lines(pending + chunk, controls)
        for fd in [f for f in ready if f in pidfds]:
            pid = pidfds.pop(fd)
            os.close(fd)
            _, status = os.waitpid(pid, 0)
            role = children.pop(pid)
            if role in controls:
                os.close(controls.pop(role))
            print(f"exit {role} {os.waitstatus_to_exitcode(status)}", flush=True)
        if kill_at is not None and time.monotonic() > kill_at:
            for pid in children:
                _signal(pid, signal.SIGKILL)
            kill_at = None
    return 0


def _forward_lines(data: bytes, controls: dict) -> bytes:
    """:func:`_forward` each whole line of ``data``; the rest (a line still coming)."""
    *lines, rest = data.split(b"\n")
    for line in lines:
        _forward(json.loads(line), controls)
    return rest


def _forward(msg: dict, controls: dict) -> None:
    """A line of the orchestrator's to the warm children: a run's job to each of its roles
    (``{"run": N, "jobs": {ROLE: {"argv": [...], "log": PATH[, "hold": true]}}}``), the go
    of held ones (``{"go": N, "roles": [ROLE...]}``) or a stop to all (``{"stop": N}``)."""
    for role, fd in controls.items():
        if "stop" in msg:
            line = {"stop": msg["stop"]}
        elif "go" in msg:
            if role not in msg["roles"]:
                continue
            line = {"go": msg["go"]}
        elif role in msg["jobs"]:
            line = {"run": msg["run"], **msg["jobs"][role]}
        else:
            continue
        try:
            os.write(fd, json.dumps(line).encode() + b"\n")
        except BrokenPipeError:  # that child has ended: its "exit" line says so
            pass


def _signal(pid: int, sig) -> None:
    try:
        os.killpg(pid, sig)
    except ProcessLookupError:
        pass


# The orchestrator's side.

def node_env(domain_id: int, log_dir: Path, localhost: bool = True) -> dict:
    """The environment of a node process."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_LOG_DIR"] = str(log_dir)
    env["PYTHONUNBUFFERED"] = "1"
    # A node's vectors have three components: OpenBLAS's thread pool only costs start-up CPU
    # (0.1-0.25 s a process, measured), with every node starting at once on the same cores.
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    # UDP, never Fast DDS's shared memory (a killed node can wedge it for the whole machine).
    return (transport.localhost_env if localhost else transport.network_env)(env)


_LOG_PREFIX = re.compile(r"^\[(\w+)\] \[[\d.]+\] ")  # "[WARN] [1797455824.05] "
_SEVERE = ("[ERROR]", "[FATAL]", "Error", "error:", "Traceback")


def _tail(path: Path, lines: int = 3) -> str:
    """A node's last words for an error line: its last ERROR/FATAL (or exception) line first,
    then the lines before its end, newest first, without the log's timestamps (the error
    line is cut at 300 characters: what matters comes first)."""
    try:
        text = [x.strip() for x in path.read_text(errors="replace").strip().splitlines()
                if x.strip()]
    except OSError:
        return ""
    text = [_LOG_PREFIX.sub(r"[\1] ", x) for x in text[-50:]]
    severe = [x for x in text if any(k in x for k in _SEVERE)]
    first = severe[-1] if severe else (text[-1] if text else "")
    rest = [x for x in reversed(text[-lines:]) if x != first]
    return " | ".join([first, *rest][:lines]) if first else ""


#: A ``--replace`` command gets SIGTERM once the orchestrator is gone, even SIGKILLed: this
#: stub sets Linux's parent-death signal (kept across exec) and becomes the command. It runs
#: Python without site or user paths (about 15 ms); the parent's pid is checked after the
#: prctl, in case the orchestrator died before it.
_PARENT_DEATH_STUB = (
    "import ctypes, os, signal, sys\n"
    "ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG\n"
    "if os.getppid() != int(sys.argv[1]):\n"
    "    os._exit(1)\n"
    "try:\n"
    "    os.execvp(sys.argv[2], sys.argv[2:])\n"
    "except OSError as exc:\n"
    "    sys.stderr.write(f'cannot run {sys.argv[2]}: {exc.strerror}\\n')\n"
    "    os._exit(127)\n")


def dies_with_parent(cmd: list[str], env: dict) -> list[str]:
    """``cmd`` started so that it ends with this process (Linux; elsewhere ``cmd`` as it is).

    Raises
    ------
    FileNotFoundError
        The command's program is not found on ``env``'s PATH (said at once, as Popen would).
    """
    if not sys.platform.startswith("linux"):
        return cmd
    prog = cmd[0]
    found = (os.access(prog, os.X_OK) and not os.path.isdir(prog) if os.sep in prog
             else shutil.which(prog, path=env.get("PATH", os.defpath)) is not None)
    if not found:
        raise FileNotFoundError(errno.ENOENT, "No such file or directory", prog)
    return [sys.executable, "-I", "-S", "-c", _PARENT_DEATH_STUB, str(os.getpid()), *cmd]


class CommandProcess:
    """A process started with Popen: a ``--replace`` command, or the composed process
    (``roles``: the nodes it hosts)."""

    def __init__(self, role, cmd, env, log_path, roles=None):
        self.role = role
        self.roles = list(roles or [role])
        self.log_path = log_path
        self.log = open(log_path, "w")
        try:
            self.popen = subprocess.Popen(cmd, env=env, stdout=self.log,
                                          stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                          start_new_session=True)
        except OSError:
            self.log.close()
            raise

    @property
    def pid(self):
        return self.popen.pid

    def poll(self):
        return self.popen.poll()

    def wait(self, timeout=None):
        return self.popen.wait(timeout=timeout)

    def tail(self, lines: int = 3) -> str:
        return _tail(self.log_path, lines)

    def signal(self, sig):
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
            except ProcessLookupError:
                pass

    def close(self):
        self.log.close()


class Launcher:
    """The launcher process (``laser_station.ros.processes``) that forks the built-in nodes,
    and what it reports: each node's pid, then its exit status."""

    def __init__(self, specs: list[dict], env: dict, log_dir: Path, serve: bool = False,
                 on_change=None):
        import threading
        spec_file = log_dir / "launcher.json"
        spec_file.write_text(json.dumps(specs))
        self.log_path = log_dir / "launcher.log"
        self.log = open(self.log_path, "w")
        self.on_change = on_change  # called (reader thread) after each line
        try:
            self.popen = subprocess.Popen(
                [sys.executable, "-m", "laser_station.ros.processes",
                 *(["--serve"] if serve else []), str(spec_file)], env=env,
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, text=True,
                start_new_session=True)
        except OSError:
            self.log.close()
            raise
        self.pids, self.codes = {}, {}
        self.done = {}  # --serve: role -> exit code of its node in the current run
        self.ready = {}  # --serve: the roles whose node of the current run is built
        self.runs = 0
        self.ended = False
        self.changed = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        tables = {"started": self.pids, "exit": self.codes, "done": self.done,
                  "ready": self.ready}
        for line in self.popen.stdout:
            kind, role, value = line.split()
            with self.changed:
                tables[kind][role] = int(value)
                self.changed.notify_all()
            if self.on_change is not None:
                self.on_change()
        self.popen.wait()
        with self.changed:
            self.ended = True
            self.changed.notify_all()

    def _send(self, msg: dict) -> None:
        self.popen.stdin.write(json.dumps(msg) + "\n")
        self.popen.stdin.flush()

    def start_run(self, jobs: dict, timeout_s: float = 30.0) -> None:
        """``--serve``: the next run, ``{role: {"argv": ROS_ARGS, "log": PATH}}``. Every
        node is built at once; the propagator starts only once each of the others is (their
        endpoints stay on the graph from run to run, so the graph cannot tell). A role that
        ends or is not built in ``timeout_s`` leaves the propagator held: the run's loop
        sees the role's status, or its connect timeout."""
        with self.changed:
            self.done.clear()
            self.ready.clear()
            self.runs += 1
        held = "propagator" in jobs
        self._send({"run": self.runs, "jobs": {
            r: {**j, "hold": True} if r == "propagator" else j for r, j in jobs.items()}})
        if not held:
            return
        others = set(jobs) - {"propagator"}
        end = time.monotonic() + timeout_s
        with self.changed:
            while not (others <= set(self.ready) or self.done or self.codes or self.ended
                       or time.monotonic() > end):
                self.changed.wait(max(0.0, end - time.monotonic()))
            if not others <= set(self.ready):
                return
        self._send({"go": self.runs, "roles": ["propagator"]})

    def stop_run(self) -> None:
        """``--serve``: end the current run's nodes (each reports ``done``)."""
        self._send({"stop": self.runs})

    def code(self, role: str):
        """The node's exit status (with ``--serve``: its node's in the current run), None
        while it runs; a node the launcher never started, or lost, has the launcher's."""
        with self.changed:
            for table in (self.done, self.codes):
                if role in table:
                    return table[role]
            return self.popen.returncode if self.ended else None

    def wait(self, role: str, timeout=None) -> int:
        end = None if timeout is None else time.monotonic() + timeout
        with self.changed:
            while self.code(role) is None:
                left = None if end is None else end - time.monotonic()
                if left is not None and left <= 0:
                    raise subprocess.TimeoutExpired(f"launcher: {role}", timeout)
                self.changed.wait(left)
            return self.code(role)

    def stop(self):
        """No more nodes: it stops (SIGINT) those still running, then ends."""
        if self.popen.stdin and not self.popen.stdin.closed:
            try:
                self.popen.stdin.close()
            except OSError:
                pass

    def close(self, timeout: float = 15.0):
        self.stop()
        try:
            self.popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.popen.pid, signal.SIGKILL)
            self.popen.wait()
        self._reader.join(timeout=5.0)
        self.popen.stdout.close()
        self.log.close()


class ForkedNode:
    """A built-in node forked by the launcher (the same interface as :class:`CommandProcess`)."""

    def __init__(self, launcher: Launcher, role: str, log_path: Path):
        self.launcher = launcher
        self.role = role
        self.roles = [role]
        self.log_path = log_path

    @property
    def pid(self):
        return self.launcher.pids.get(self.role)

    def poll(self):
        return self.launcher.code(self.role)

    def wait(self, timeout=None):
        return self.launcher.wait(self.role, timeout)

    def tail(self, lines: int = 3) -> str:
        return _tail(self.log_path, lines) or _tail(self.launcher.log_path, lines)

    def lost(self) -> bool:
        """The launcher ended without reporting this node's end: it may run on (its
        parent's death is all it saw), and only its pid can tell."""
        with self.launcher.changed:
            return (self.launcher.ended and self.pid is not None
                    and self.role not in self.launcher.codes)

    def running(self) -> bool:
        """The node's process is there (not ended, not a zombie): read from /proc."""
        try:
            stat = Path(f"/proc/{self.pid}/stat").read_text()
        except OSError:
            return False
        return stat.rpartition(")")[2].split()[:1] != ["Z"]

    def signal(self, sig):
        pid = self.pid
        if pid is not None and (self.poll() is None or self.lost()):
            try:
                os.killpg(pid, sig)
            except (ProcessLookupError, PermissionError):
                pass

    def close(self):
        pass


def stop_all(procs, launcher=None, grace_s: float = 10.0) -> dict:
    """SIGINT every node, then SIGKILL what is left after ``grace_s``; return exit codes.

    A stopped process (SIGSTOP, a debugger) cannot act on SIGINT: it gets SIGCONT first,
    the launcher too (stopped, it reports no node's end: the waits for them hung). A node
    its killed launcher left running (it recorded on after the run's figures were read: a
    summary of 290 steps from a bag of 405) is stopped by its pid and waited for.
    """
    if launcher is not None and launcher.popen.poll() is None:
        try:
            os.kill(launcher.popen.pid, signal.SIGCONT)
        except ProcessLookupError:
            pass
    for p in procs:
        p.signal(signal.SIGCONT)
        p.signal(signal.SIGINT)
    if launcher is not None:
        launcher.stop()  # and it starts none that was not started yet
    deadline = time.monotonic() + grace_s
    for p in procs:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.signal(signal.SIGKILL)
            try:
                p.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                pass  # its launcher's report is lost: the launcher is killed below
    for p in procs:
        if getattr(p, "lost", lambda: False)():
            while p.running() and time.monotonic() < deadline:
                time.sleep(0.05)
            if p.running():
                p.signal(signal.SIGKILL)
    if launcher is not None:
        launcher.close()
    for p in procs:
        p.close()
    return {p.role: p.poll() for p in procs}


if __name__ == "__main__":
    status = launcher_main(sys.argv[1:])
    sys.stdout.flush()
    os._exit(status)  # no interpreter teardown (0.3 s with numba loaded): nothing is left
