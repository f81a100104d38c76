"""The built-in node processes of a run, forked from one pre-loaded process.

Every node process imports the same modules (rclpy, the message packages, numpy, numba, the
scenario and the roles) and starts numba: about 0.8 s of CPU a process, measured, and a run
starts five of them at once (two more per extra station) on cores that other jobs share.
The launcher does that once and then forks one child per node. Each child is a process of its
own as before (its own DDS participant, log file, pid, signals and exit status) and runs the
``main`` that ``python -m laser_station.ros.nodes.ROLE`` runs; rclpy is initialised only in
the children (nothing of ROS runs in the launcher before it forks).

With ``--serve`` the children are warm node processes (``nodes.base.serve_node``) that take
run after run, for ``orchestrator.WarmGraph``: SPEC.json then names each role's node class
(``"class": "MODULE:CLASS"``) and the log it writes to until its first run; each run comes as a
line on stdin (below) and each child reports ``ready ROLE 0`` once its node of the run is built
and ``done ROLE CODE`` once it has stopped.

Protocol (the orchestrator's side is ``orchestrator._Launcher``)::

    python -m laser_station.ros.launcher SPEC.json
        SPEC.json: [{"role": ROLE, "module": MODULE, "argv": [...], "log": PATH}, ...]
    stdout: "started ROLE PID" for each child, then "exit ROLE CODE" as each ends
            (CODE as subprocess gives it: negative for a signal)
    stdin:  end of file (the orchestrator is done, or gone): SIGINT to every child still
            running, SIGKILL after 10 s. Before the children exist: none is started (exit 130).

    python -m laser_station.ros.launcher --serve SPEC.json
        stdin lines (JSON): {"run": N, "jobs": {ROLE: {"argv": [...], "log": PATH[, "hold":
            true]}}}, {"go": N, "roles": [ROLE...]} (a held node may start), {"stop": N}
        stdout: "started ROLE PID", then per run "ready ROLE 0" and "done ROLE CODE", and
            "exit ROLE CODE" when a process ends; end of file on stdin as above
"""

from __future__ import annotations

import importlib
import json
import os
import select
import signal
import sys
import time
import traceback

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


def main(argv: list[str]) -> int:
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


if __name__ == "__main__":
    status = main(sys.argv[1:])
    sys.stdout.flush()
    os._exit(status)  # no interpreter teardown (0.3 s with numba loaded): nothing is left
