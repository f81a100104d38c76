"""The orchestrator: starts the node processes, waits for the graph, runs, reports.

``run(scenario, out_dir, ...)`` returns a :class:`RunResult`; ``laser-station run`` is its
command line. Each node is its own process, started with the venv's Python and the parent's
environment plus ``ROS_DOMAIN_ID`` (unique per run unless given), ``ROS_LOG_DIR`` and the
transport of ``laser_station.ros.transport`` (on one host: UDP on the loopback interface,
discovery by unicast to 127.0.0.1; never Fast DDS's shared memory): the built-in nodes forked
from one launcher process that imported their modules and loaded the numba kernels once
(``laser_station.ros.launcher``), a ``--replace`` command as it is; with ``composed``, every
built-in node in one process (``laser_station.ros.composed``, ``OUT/logs/composed.log``).
Node output goes to ``OUT/logs/ROLE.log``. The ROS parameter file generated from the scenario
is ``OUT/params.yaml``. ``run(..., graph=WarmGraph())`` runs on node processes kept from the
graph's last run (:class:`WarmGraph`: a study's runs through the graph).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import errno
import json
import math
import os
from pathlib import Path
import re
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import time

from laser_station.ros import contract, transport
from laser_station.ros.nodes.base import (
    UNNAMED,
    WATCH_PARENT_VAR,
    PrivateNode,
    publisher_names,
    write_params_file,
)
from laser_station.scenario import SECTIONS, Scenario
from laser_station.sim import assembly
from laser_station.sim.result import Figures, SimResult

BUILTIN_ROLES = ("recorder", "tracker", "laser", "drag", "propagator")

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class RunError(RuntimeError):
    """The run failed; the message names the node and what happened."""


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


class DomainTakenError(RunError):
    """The domain id asked for is held by another laser_station run on this machine."""


#: The folder of the domain lock files: this user's own (mode 0700), one a machine, whatever
#: TMPDIR says (two runs must find each other's locks). LASER_STATION_LOCK_DIR overrides it.
_DOMAIN_LOCKS = Path(os.environ.get("LASER_STATION_LOCK_DIR",
                                    f"/tmp/laser_station_domains-{os.getuid()}"))
#: Ids claimed by this process so far: the next search starts past them, so that a run does
#: not take the id that the previous run of the same process (a study) has just left, whose
#: nodes may still be on the graph for a while if one was killed.
_claims = 0


def _open_lock_dir() -> int:
    """Open (and first create, mode 0700) the lock folder; return its descriptor.

    Refused (RunError) if it is a symlink, not a folder, not this user's, or open to others:
    a lock file there must be one no one else can plant or replace.
    """
    folder = _DOMAIN_LOCKS
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.mkdir(folder, 0o700)
        except FileExistsError:
            pass
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError as exc:
        what = ("is a symlink or not a folder" if exc.errno in (errno.ELOOP, errno.ENOTDIR)
                else f"cannot be opened ({exc.strerror})")
        raise RunError(f"the domain lock folder {str(folder)[:120]} {what}: remove it, or set "
                       "LASER_STATION_LOCK_DIR to a folder of your own") from None
    st = os.fstat(fd)
    problem = None
    if st.st_uid != os.getuid():
        problem = f"belongs to uid {st.st_uid}, not to you (uid {os.getuid()})"
    elif st.st_mode & 0o077:
        problem = f"is open to other users (mode {stat.S_IMODE(st.st_mode):o}); chmod 700 it"
    if problem:
        os.close(fd)
        raise RunError(f"the domain lock folder {str(folder)[:120]} {problem}, or set "
                       "LASER_STATION_LOCK_DIR to a folder of your own")
    return fd


class DomainLock:
    """A claimed domain id: an exclusive ``flock`` on ``ID.lock`` in the lock folder, which
    holds the claimer's pid.

    The file is opened without following a symlink and without truncating it, and removed by
    :meth:`close` while the lock is still held. A claimer that locks a file and then finds
    that its name no longer leads to the inode it locked (the holder removed it in between)
    tries again, so that two runs never hold the same id through two files. The lock is
    released when the process ends, however it ends; the file of a killed run stays until the
    next claim removes it.
    """

    def __init__(self, domain_id: int, dir_fd: int, fd: int):
        self.domain_id, self._dir_fd, self._fd = domain_id, dir_fd, fd
        self._ino = os.fstat(fd).st_ino

    @property
    def name(self) -> str:
        return f"{self.domain_id}.lock"

    @property
    def path(self) -> Path:
        return _DOMAIN_LOCKS / self.name

    def close(self) -> None:
        """Remove the lock file (only while holding its lock) and release the id."""
        if self._fd is None:
            return
        try:
            if os.stat(self.name, dir_fd=self._dir_fd, follow_symlinks=False).st_ino \
                    == self._ino:
                os.unlink(self.name, dir_fd=self._dir_fd)
        except OSError:
            pass  # gone already: nothing to remove
        finally:
            os.close(self._fd)
            os.close(self._dir_fd)
            self._fd = None


def _try_lock(domain_id: int, dir_fd: int):
    """Lock ``ID.lock``: a DomainLock, or the pid written in the file (0 if unknown) when
    another process holds it."""
    import fcntl
    name = f"{domain_id}.lock"
    while True:
        try:
            fd = os.open(name, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600,
                         dir_fd=dir_fd)
        except OSError as exc:
            raise RunError(f"domain lock file {str(_DOMAIN_LOCKS / name)[:120]}: "
                           f"{exc.strerror}{' (a symlink)' if exc.errno == errno.ELOOP else ''}"
                           "; remove it") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
            os.close(fd)
            return int(holder) if holder.isdigit() else 0
        try:
            same = os.stat(name, dir_fd=dir_fd, follow_symlinks=False).st_ino \
                == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:  # removed (or replaced) by its holder before we locked it: again
            os.close(fd)
            continue
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:
            os.close(fd)
            raise RunError(f"domain lock file {str(_DOMAIN_LOCKS / name)[:120]} is not a plain "
                           "file of its own (a hard link?); remove it")
        os.ftruncate(fd, 0)  # our own file now, under our lock
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        return DomainLock(domain_id, os.dup(dir_fd), fd)


def _sweep(dir_fd: int) -> None:
    """Remove the lock files that no process holds: those of runs that were killed (the
    same rule as :meth:`DomainLock.close`: removed only while locked)."""
    import fcntl
    for name in os.listdir(dir_fd):
        if not name.endswith(".lock"):
            continue
        try:
            fd = os.open(name, os.O_RDWR | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC,
                         dir_fd=dir_fd)
        except OSError:
            continue  # gone meanwhile, or not a file to touch
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            if os.stat(name, dir_fd=dir_fd, follow_symlinks=False).st_ino == \
                    os.fstat(fd).st_ino:
                os.unlink(name, dir_fd=dir_fd)
        except OSError:
            pass  # held: a run's; or removed by someone else holding it
        finally:
            os.close(fd)


def claim_domain_id(preferred: int | None = None):
    """Claim a ROS domain id no other laser_station run on this machine holds.

    Returns (domain_id, lock): the :class:`DomainLock` must stay open for the run; close it
    at the end (it removes its file). The files of killed runs are removed first. Ids 1..101
    are searched, starting at a pid-derived one (Fast DDS's port mapping on Linux stays valid
    up to 101) past those this process claimed before; a ``preferred`` id is claimed as given,
    and :class:`DomainTakenError` (naming the holder's pid) if another run holds it.
    """
    global _claims
    dir_fd = _open_lock_dir()
    try:
        _sweep(dir_fd)
        if preferred is not None:
            candidates = [preferred]
        else:
            start = os.getpid() + _claims
            candidates = [1 + (start + k) % 101 for k in range(101)]
        for domain_id in candidates:
            got = _try_lock(domain_id, dir_fd)
            if isinstance(got, DomainLock):
                _claims += 1
                return domain_id, got
            if preferred is not None:
                pid = f" (pid {got})" if got else ""
                raise DomainTakenError(f"ROS domain id {domain_id} is held by another "
                                       f"laser_station run on this machine{pid}; give another "
                                       "--domain-id, or none (a free one is picked)")
    finally:
        os.close(dir_fd)
    raise RunError("no free ROS domain id in 1..101: too many runs on this machine")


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


STATION_ROLES = ("tracker", "laser")


def station_roles(s: Scenario) -> list[str]:
    """The per-station roles of a scenario: ``tracker``, ``laser`` for one station without a
    ``stations:`` list; ``NAME/tracker``, ``NAME/laser`` for each station of a network."""
    return [f"{ns}/{r}" if ns else r for _, ns in contract.stations_of(s) for r in STATION_ROLES]


def graph_roles(s: Scenario, record: bool) -> list[str]:
    """Every built-in role of the scenario's graph, in start order."""
    return (["recorder"] if record else []) + station_roles(s) + ["drag", "propagator"]


def role_topic(role: str) -> str:
    """The topic a role must offer before the run starts (``ROLE/force`` for an extra force
    node)."""
    ns, _, base = role.rpartition("/")
    topic = {"tracker": contract.TRACK.name, "laser": contract.LASER_FORCE.name,
             "drag": contract.DRAG_FORCE.name, "recorder": contract.RECORDER_ACK.name,
             "propagator": contract.STATE.name}.get(base)
    if topic is None:
        return f"{role}/force"
    return f"{ns}/{topic}" if ns else topic


def station_args(role: str) -> list[str]:
    """ROS arguments that put a station role's node in its namespace under its role name,
    with the network's state topic from the root (for nodes written for one station)."""
    ns, _, base = role.rpartition("/")
    if not ns:
        return []
    return ["-r", f"__ns:=/{ns}", "-r", f"__node:={base}",
            "-r", f"{contract.STATE.name}:={contract.STATE.in_network()}"]


def builtin_command(role: str, params_file: Path) -> list[str]:
    """The command line of a built-in node (the venv's python, not a resolved symlink)."""
    base = role.rpartition("/")[2]
    return [sys.executable, "-m", f"laser_station.ros.nodes.{base}", "--ros-args",
            "--params-file", str(params_file), "-r", f"__node:={base}", *station_args(role)]


RECORD_MODES = ("all", "passes")


def default_record(s: Scenario) -> str:
    """``--record``'s default: ``passes`` for a run longer than a day, else ``all``."""
    return "passes" if s.stop.max_duration_s > 86400.0 else "all"


def params_for(s: Scenario, out_dir: Path, record: bool, storage: str,
               extra_force_topics: list[str], record_mode: str | None = None,
               viz: bool = True, first_step_timeout_s: float = 60.0) -> dict:
    """Per-node entries of the parameter file: {node key: (sections, extra[, scenario])}.

    ``record_mode``: the recorder's ``all`` or ``passes`` (None: :func:`default_record`).
    ``viz``: the recorder draws the viewer's topics (``viz/markers``, ``viz/subsatellite``).
    ``first_step_timeout_s``: how long the propagator waits for the first step's answers
    (start-up: ``run``'s ``connect_timeout_s``), where later steps get ``answer_timeout_s``.

    A network's station nodes get their station's one-station view under their fully
    qualified name (``/NAME/tracker``), so a node written for one station works in a network.
    """
    sections = tuple(SECTIONS)
    force_topics = contract.laser_topics(s) + [contract.DRAG_FORCE.name] + list(
        extra_force_topics)
    beams = contract.beam_topics(s)
    lockstep = ([contract.CLOCK.name, contract.STATE.name] + contract.track_topics(s)
                + force_topics + [b for b in beams if b])
    extra_roles = {t.split("/")[0]: (sections, {}) for t in extra_force_topics
                   if t.endswith("/force") and t.count("/") == 1}
    stations = {}
    for name, ns in contract.stations_of(s):
        for r in STATION_ROLES:
            stations[f"/{ns}/{r}" if ns else r] = (sections, {}, s.for_station(name))
    return {
        "propagator": (sections, {"force_topics": force_topics,
                                  "laser_force_topics": contract.laser_topics(s),
                                  "beam_topics": beams,
                                  "ack_topics": [contract.RECORDER_ACK.name] if record
                                  else [""],
                                  "peer_topics": contract.track_topics(s),
                                  "first_step_timeout_s": float(first_step_timeout_s)}),
        **stations,
        "drag": (sections, {}),
        "recorder": (sections, {"bag_path": str(out_dir / "bag"), "storage": storage,
                                "lockstep_topics": lockstep,
                                "record": record_mode or default_record(s),
                                "viz": bool(viz)}),
        # An extra force node ROLE (topic ROLE/force) gets the scenario under its own name.
        **{r: v for r, v in extra_roles.items() if r not in BUILTIN_ROLES},
    }


#: A role is a node name, or a station's: it names the node's log file inside OUT/logs, so it
#: may hold nothing that leaves that folder.
ROLE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}(/[A-Za-z][A-Za-z0-9_]{0,62})?")


#: What a ``--replace``/``check-node`` command may hold in braces.
_PLACEHOLDER = re.compile(r"\{(params|python)\}")
#: A command's program that means this interpreter, as ``{python}`` does.
BARE_PYTHON = ("python", "python3")


def command_of(template: str, params_file: Path) -> list[str]:
    """A ``--replace``/``check-node`` command line, split as a shell would, without running
    one: ``{params}`` becomes the parameter file, ``{python}`` this interpreter (quoted, so a
    space or a quote in a path stays one argument), and so does a bare ``python`` or
    ``python3`` as the program: the venv's python, not a resolved symlink of it, and not
    whatever python the PATH holds (the venv need not be on it: only its python has rclpy
    and the message packages)."""
    values = {"params": str(params_file), "python": sys.executable}
    try:
        cmd = shlex.split(_PLACEHOLDER.sub(lambda m: shlex.quote(values[m[1]]), template))
    except ValueError as exc:  # an unclosed quote
        raise RunError(f"command {template[:80]!r}: {exc}") from None
    if cmd and cmd[0] in BARE_PYTHON:
        cmd[0] = sys.executable
    return cmd


def expand_roles(s: Scenario, names) -> list[str]:
    """``--replace``/``--external`` role names: ``tracker`` or ``laser`` in a network means
    every station's; ``NAME/tracker`` one station's (unknown stations are an error)."""
    out = []
    stations = station_roles(s)
    for name in names:
        if not ROLE_NAME.fullmatch(name):
            raise RunError(f"role {name[:60]!r}: expected a ROS name (letters, digits and _, "
                           "starting with a letter), or STATION/tracker, STATION/laser")
        if s.is_network and name in STATION_ROLES:
            out += [r for r in stations if r.endswith("/" + name)]
        elif "/" in name and name.rpartition("/")[2] in STATION_ROLES and name not in stations:
            raise RunError(f"role {name!r}: no such station role; this scenario has "
                           f"{', '.join(stations)}")
        else:
            out.append(name)
    return out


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


class _Proc:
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


class _Launcher:
    """The launcher process (``laser_station.ros.launcher``) that forks the built-in nodes,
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
                [sys.executable, "-m", "laser_station.ros.launcher",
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


class _ForkedProc:
    """A built-in node forked by the launcher (the same interface as :class:`_Proc`)."""

    def __init__(self, launcher: _Launcher, role: str, log_path: Path):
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


def _stop_all(procs, launcher=None, grace_s: float = 10.0) -> dict:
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


class WarmGraph:
    """Built-in node processes kept from one run to the next (a study through the graph).

    The first run given the graph starts its nodes as every run does (forked by the
    launcher, which stays, ``laser_station.ros.launcher --serve``); each node process then
    keeps its rclpy context, its DDS participant, its node and that node's endpoints, and
    rebuilds the node from each run's own parameter file (``nodes.base.serve_node``,
    ``ScenarioNode.rebuild``: the class's own ``__init__`` again, the same parameters, topics
    and lockstep as a process of its own, so the same answer). A run then costs its nodes'
    rebuilding, not processes, imports, participants and discovery. At the end of a run its
    nodes are told to stop (the recorder closes the bag) and report their exit status. The
    graph holds one domain id and the orchestrator's own node from the first run to
    :meth:`close`.

    A run that fails, is interrupted or needs other roles (another network, no recorder)
    stops the processes; the next run starts them again. Use as a context manager::

        with WarmGraph() as g:
            for s in scenarios:
                run(s, out, graph=g)
    """

    def __init__(self):
        self.domain_id, self.lock = None, None
        self.launcher, self.monitor = None, None
        self.shape: list | None = None  # (role, ROS arguments) of the processes (_shape)
        self.starts = 0  # how many times the node processes were started

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def claim(self, domain_id: int | None):
        """The graph's domain id and lock (claimed by the first run)."""
        if self.lock is None:
            self.domain_id, self.lock = claim_domain_id(domain_id)
        elif domain_id is not None and domain_id != self.domain_id:
            raise RunError(f"--domain-id {domain_id}: this warm graph runs on domain "
                           f"{self.domain_id}")
        return self.domain_id, self.lock

    def monitor_for(self, env: dict):
        if self.monitor is None:
            self.monitor = _Monitor(self.domain_id, env)
        self.monitor.reset()
        return self.monitor

    @property
    def roles(self) -> list[str]:
        return [role for role, _ in self.shape or []]

    def alive(self) -> bool:
        """The node processes are all running (between runs: waiting for the next)."""
        la = self.launcher
        return (la is not None and la.popen.poll() is None and not la.ended
                and set(la.pids) == set(self.roles) and not la.codes)

    @staticmethod
    def _shape(specs: list[dict]) -> list:
        """What must be equal for a run to use the processes of the last: the roles and
        their ROS arguments but the parameter file (a node keeps its name, namespace and
        remappings from run to run)."""
        out = []
        for sp in specs:
            argv = list(sp["argv"])
            if "--params-file" in argv:
                argv[argv.index("--params-file") + 1] = "PARAMS"
            out.append((sp["role"], argv))
        return out

    def launch(self, specs: list[dict], env: dict, logs: Path) -> _Launcher:
        """Start the run of ``specs`` on the warm processes (starting them if none fit)."""
        shape = self._shape(specs)
        if self.launcher is not None and not (shape == self.shape and self.alive()):
            self._stop()
        if self.launcher is None:
            from laser_station.ros.composed import BUILTIN_CLASSES
            serve = [{"role": sp["role"], "module": sp["module"], "log": sp["log"],
                      "class": BUILTIN_CLASSES[sp["role"].rpartition("/")[2]]}
                     for sp in specs]
            self.launcher = _Launcher(serve, env, logs, serve=True,
                                      on_change=self.monitor.wake)
            self.shape = shape
            self.starts += 1
        self.launcher.start_run({sp["role"]: {"argv": sp["argv"], "log": sp["log"]}
                                 for sp in specs})
        return self.launcher

    def end_run(self, procs, clean: bool, grace_s: float = 10.0) -> dict:
        """End the run's nodes; the processes stay if the run was ``clean`` and every node
        ended its run. Returns each role's exit code."""
        la = self.launcher
        if clean and la is not None and self.alive():
            try:
                la.stop_run()
                deadline = time.monotonic() + grace_s
                for p in procs:
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except (OSError, subprocess.TimeoutExpired):
                pass
            codes = {p.role: p.poll() for p in procs}
            if self.alive() and None not in codes.values():
                return codes
        codes = _stop_all(procs, la)
        self.launcher = None
        return codes

    def _stop(self) -> None:
        if self.launcher is not None:
            procs = [_ForkedProc(self.launcher, r, Path(os.devnull)) for r in self.roles]
            _stop_all(procs, self.launcher)
            self.launcher = None

    def close(self) -> None:
        """Stop the node processes, the orchestrator's node, and free the domain id."""
        try:
            self._stop()
        finally:
            if self.monitor is not None:
                self.monitor.close()
                self.monitor = None
            if self.lock is not None:
                self.lock.close()
                self.lock = None


def run(s: Scenario, out_dir: Path, *, domain_id: int | None = None, record: bool = True,
        storage: str = "mcap", replace: dict | None = None, external: list | None = None,
        extra_force_topics: list | None = None, connect_timeout_s: float = 60.0,
        silence_timeout_s: float = 5.0, progress=None, composed: bool = False,
        node_classes: dict | None = None, record_mode: str | None = None,
        viz: bool = True, graph: WarmGraph | None = None, announce=None) -> RunResult:
    """Run the node graph on scenario ``s`` and write the results to ``out_dir``.

    The built-in nodes are forked from one pre-loaded launcher process
    (``laser_station.ros.launcher``), each its own process; with ``composed`` they all run in
    one process and one executor instead (``laser_station.ros.composed``: the same node
    names, namespaces, topics and parameters, messages between them delivered in process).
    ``--replace`` commands are always processes of their own.

    Parameters
    ----------
    replace : {role: command string}
        Start this command instead of the built-in node; ``{params}`` in it is replaced by the
        parameter file's path (also in ``LASER_STATION_PARAMS``). A role not built in
        (an extra force node) needs its topic in ``extra_force_topics``.
    external : [role]
        Start nothing for these roles: wait for them to appear on the graph.
    extra_force_topics : [topic]
        Force topics beyond laser/force and drag/force that the propagator sums.
    progress : callable(t_s, perigee_altitude_km, engagements) or None
        From the propagator's status on /diagnostics, about once a second.
    composed : bool
        Every built-in node in one process (``OUT/logs/composed.log``).
    node_classes : {role: "module:Class" or "file.py:Class"}
        ``composed`` only: compose this ScenarioNode subclass for the role instead of the
        built-in class (a plug-in written as a node class).
    record_mode : "all", "passes" or None
        The bag's steps: every one, or those the time series keeps (``sim.result.SeriesRule``);
        None: :func:`default_record`.
    viz : bool
        The recorder draws the viewer's topics (``viz/markers``, ``viz/subsatellite``: it
        publishes them and keeps them in the bag); nothing without a recorder.
    announce : callable(domain_id) or None
        Called with the run's ``ROS_DOMAIN_ID`` once it is claimed, before any node starts
        (the command line prints it: a person can listen to the graph).
    graph : WarmGraph or None
        Run on these warm node processes (started by the first run that is given it, kept
        for the next; see :class:`WarmGraph`) and on its domain id. Built-in nodes in
        separate processes only: not with ``replace``, ``external`` or ``composed``.
    """
    if graph is not None and (replace or external or composed):
        raise ValueError("a warm graph runs the built-in nodes in processes of their own: "
                         "not with replace, external or composed")
    record_mode = record_mode or default_record(s)
    if record_mode not in RECORD_MODES:
        raise RunError(f"--record {record_mode!r}; expected one of {', '.join(RECORD_MODES)}")
    from laser_station.ros import bag as report
    from laser_station.sim import output as results

    replace = {r: cmd for name, cmd in (replace or {}).items() for r in expand_roles(s, [name])}
    external = expand_roles(s, external or [])
    extra_force_topics = list(extra_force_topics or [])
    out_dir = Path(out_dir).resolve()
    check_out_dir(out_dir)
    # Before anything is started or written: another run of this machine on the id refuses.
    if graph is not None:
        domain_id, domain_lock = graph.claim(domain_id)
    else:
        domain_id, domain_lock = claim_domain_id(domain_id)
    if announce is not None:
        announce(domain_id)
    params_file = out_dir / "params.yaml"
    logs = out_dir / "logs"
    try:
        logs.mkdir(parents=True, exist_ok=True)
        write_params_file(params_file, s, params_for(s, out_dir, record, storage,
                                                     extra_force_topics, record_mode, viz,
                                                     connect_timeout_s))
        env = node_env(domain_id, logs / "ros", localhost=not external)
        env["LASER_STATION_PARAMS"] = str(params_file)
        env[WATCH_PARENT_VAR] = "1"  # the nodes end when this process is gone (even SIGKILLed)
        monitor = graph.monitor_for(env) if graph is not None else _Monitor(domain_id, env)
    except BaseException:
        if graph is None:
            domain_lock.close()
        raise
    roles = graph_roles(s, record)
    roles += [r for r in [*replace, *external] if r not in roles]
    builtin = [r for r in roles if r not in external and r not in replace]
    # Every role but the propagator must offer its topic before the run counts as connected:
    # the built-in ones and each extra force node the propagator awaits (one that never
    # joins is named, not taken for a propagator that fell silent).
    awaited = [r for r in roles if r != "propagator" and (
        r.rpartition("/")[2] in BUILTIN_ROLES or role_topic(r) in extra_force_topics)]
    procs, launcher, pids_written = [], None, False
    wall0 = time.monotonic()
    error, code, interrupted = None, EXIT_OK, False
    stop_requests = []
    previous_handlers = _catch_stop_signals(stop_requests)
    try:
        for role in replace:
            cmd = command_of(replace[role], params_file)
            if station_args(role):
                cmd += ["--ros-args", *station_args(role)]
            try:
                # Ends with this process even when it is SIGKILLed (the built-in nodes watch
                # their parent themselves; a command of yours need not).
                procs.append(_Proc(role, dies_with_parent(cmd, env),
                                   env, logs / f"{role.replace('/', '.')}.log"))
            except OSError as exc:
                raise RunError(f"cannot start node {role} ({shlex.join(cmd)}): "
                               f"{exc.strerror or exc}") from None
        if builtin and composed:
            cmd = composed_command(builtin, params_file, logs / "composed.json", node_classes)
            procs.append(_Proc("composed", cmd, env, logs / "composed.log", roles=builtin))
        elif builtin:
            specs = [{"role": r, "module": f"laser_station.ros.nodes.{r.rpartition('/')[2]}",
                      "argv": builtin_command(r, params_file)[3:],
                      "log": str(logs / f"{r.replace('/', '.')}.log")} for r in builtin]
            try:
                launcher = (graph.launch(specs, env, logs) if graph is not None
                            else _Launcher(specs, env, logs))
            except OSError as exc:
                raise RunError(f"cannot start the node launcher: {exc.strerror or exc}") \
                    from None
            procs += [_ForkedProc(launcher, sp["role"], Path(sp["log"])) for sp in specs]
        by_role = {r: p for p in procs for r in p.roles}
        connected = False
        last_beat = time.monotonic()
        while True:
            monitor.spin(0.05)
            if stop_requests:
                raise KeyboardInterrupt
            if not pids_written and all(p.pid is not None for p in procs):
                (out_dir / "pids.json").write_text(json.dumps(
                    {r: p.pid for p in procs for r in p.roles}))
                pids_written = True
            others = monitor.time_masters()
            if len(others) > 1:  # another run's propagator (or any node) beside ours
                raise RunError(f"two graphs on ROS domain {domain_id}: "
                               f"{', '.join(others)[:120]} publish {contract.STATE.name} or "
                               f"{contract.CLOCK.name}; one run a domain id: stop the other, "
                               "or give this run another --domain-id")
            if not connected:
                missing = [r for r in awaited if monitor.count_publishers(role_topic(r)) == 0]
                if not missing and monitor.count_publishers(contract.STATE.name) > 0:
                    connected = True
                    # Silence counts from here: starting the processes may take long.
                    last_beat = max(last_beat, time.monotonic())
                elif time.monotonic() - wall0 > connect_timeout_s:
                    raise RunError(f"graph not connected after {connect_timeout_s:g} s: no "
                                   + ", ".join(f"{r} ({role_topic(r)})" for r in missing))
            beat = monitor.propagator_beat()
            if beat is not None:
                last_beat = beat
                if progress is not None and monitor.last_t_s is not None:
                    progress(monitor.last_t_s, monitor.last_perigee_km,
                             monitor.last_engagements)
            prop = by_role.get("propagator")
            if prop is None and "propagator" in external and monitor.finished():
                break  # a propagator on another host reported its final figures
            if prop is not None and prop.poll() is not None:
                if prop.poll() == 0:
                    break
                raise RunError(_exit_error(prop, "propagator"))
            if (prop is not None and monitor.finished() and prop.pid is not None
                    and not getattr(prop, "running", lambda: True)()):
                break  # it ended with its figures, unreported (a stopped launcher)
            for p in procs:
                if p is not prop and p.poll() is not None:
                    raise RunError(_exit_error(p))
            # Until the first step is answered, silence is start-up (a node loading or
            # compiling at its first message, a slow machine): --connect-timeout allows it.
            allowed_s = silence_timeout_s + 5.0 if monitor.last_steps else max(
                connect_timeout_s, silence_timeout_s) + 5.0
            if connected and time.monotonic() - last_beat > allowed_s:
                raise RunError(f"node propagator fell silent for more than {allowed_s:g} s"
                               + ("" if monitor.last_steps else " before its first step"))
        if not monitor.finished():
            monitor.spin(0.3)  # the summary may still be on its way
    except RunError as exc:
        error, code = str(exc), EXIT_FAILED
    except KeyboardInterrupt:
        interrupted, code = True, EXIT_INTERRUPTED
    finally:
        # Signals stay caught until the results are written: a second Ctrl-C (or a SIGTERM)
        # while the nodes stop must not break the stop off half-way.
        if graph is not None:
            exit_codes = graph.end_run(procs, clean=error is None and not interrupted)
        else:
            exit_codes = _stop_all(procs, launcher)
        for p in procs:
            if p.role == "composed":
                exit_codes.pop("composed")
                exit_codes.update(_composed_status(p)["exit_codes"])
        if graph is None:
            monitor.close()
            domain_lock.close()
    try:
        wall_s = time.monotonic() - wall0
        bag = out_dir / "bag" if record else None
        result = None
        if record and bag.exists():
            try:
                result = report.result_from_bag(bag, wall_time_s=wall_s,
                                                interrupted=interrupted)
            except report.BagError as exc:
                error = error or str(exc)
        elif not record or "recorder" in external:  # no bag here: figures from /diagnostics
            result = monitor.result(s, wall_s, interrupted)
            if result is not None:
                result.record = record_mode if record else "none"
        if result is not None:
            # The run knows why it ended: a stop signal (interrupted) or an error, never both
            # (the bag alone would call any campaign cut short interrupted).
            result.interrupted = interrupted
            result.error, result.ros_domain_id = error, domain_id
            results.write_all(result, out_dir)
    finally:
        _restore_signals(previous_handlers)
    return RunResult(result, out_dir, bag, code, error, domain_id, exit_codes)


def check_out_dir(out_dir: Path) -> None:
    """A run's folder must not hold an earlier run (its bag, summary and logs would be
    overwritten or mixed with this one's): RunError, before anything is started."""
    out_dir = Path(out_dir)
    earlier = [n for n in ("bag", "summary.json", "pids.json") if (out_dir / n).exists()]
    if earlier:
        raise RunError(f"--out {str(out_dir)[:120]!r} holds an earlier run "
                       f"({', '.join(earlier)}); give a new folder (nothing was overwritten)")


def composed_command(roles, params_file: Path, status_file: Path,
                     node_classes: dict | None = None) -> list[str]:
    """The command line of the composed process hosting ``roles``."""
    classes = [a for role, spec in (node_classes or {}).items()
               for a in ("--class", f"{role}={spec}")]
    return [sys.executable, "-m", "laser_station.ros.composed", "--status", str(status_file),
            *classes, *roles, "--ros-args", "--params-file", str(params_file)]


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


class _Monitor:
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
