"""End-to-end fixtures: command-line runs that never outlive their test.

A run a test starts and does not see to its end (an assertion failed, a timeout) would go on
computing beside every later test on CI's two cores and starve them. ``cli`` starts
``python -m laser_station.cli ...`` and, at the test's end, stops every run still going: SIGINT
(the orchestrator stops its nodes), SIGKILL after 20 s (its launcher then stops the nodes).
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from procs import sigint_ignored  # test/procs.py
import pytest

from laser_station.ros import domain_lock

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _sigint_as_a_shell_gives_it():
    """A command a test starts gets Ctrl-C as a user's interactive shell gives it.

    An ignored SIGINT survives fork and exec (POSIX; a shell's background job starts so), and a
    command that finds it ignored rightly keeps it so; twice in fresh-clone runs a test
    worker's children found it ignored, and the Ctrl-C tests saw a run go on to exit 0 and a
    check-node not stop. Each test starts with Python's own SIGINT handler in this process.
    """
    if sigint_ignored() or signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield


@pytest.fixture
def cli():
    started = []

    def start(*args, **kw):
        proc = subprocess.Popen([sys.executable, "-m", "laser_station.cli", *args], cwd=ROOT,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in started:
        try:
            proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()


@pytest.fixture
def silence():
    """``silence(proc, pid, log)``: SIGSTOP the node ``pid`` (alive, but silent) and wait for
    the run ``proc`` to end; the node is resumed whatever happens. Returns (seconds from the
    stop to the propagator's naming of the silence in its ``log`` (its "no answer to step"
    line; None if it never came), seconds from the stop to the run's end, the run's stderr).

    The naming is what the run promises (after ``answer_timeout_s``, 5 s); the end also holds
    stopping the frozen node (SIGINT, then SIGKILL) and writing the outputs, which a loaded
    machine stretches (30 s beside two busy loops and two test suites, where the naming took
    6 s)."""
    def stop_and_wait(proc, pid: int, log, timeout_s: float = 120.0):
        import threading
        result = {}
        waiter = threading.Thread(target=lambda: result.update(
            err=proc.communicate(timeout=timeout_s)[1]), daemon=True)
        os.kill(pid, signal.SIGSTOP)
        t0 = time.monotonic()
        named_s = None
        try:
            waiter.start()
            while waiter.is_alive():
                if named_s is None and log.exists() and "no answer to step" in log.read_text(
                        errors="replace"):
                    named_s = time.monotonic() - t0
                waiter.join(0.05)
            if named_s is None and log.exists() and "no answer to step" in log.read_text(
                    errors="replace"):
                named_s = time.monotonic() - t0
        finally:
            try:
                os.kill(pid, signal.SIGCONT)
            except ProcessLookupError:
                pass
        if "err" not in result:
            proc.kill()
            raise AssertionError(f"the run did not end within {timeout_s:g} s of the stop")
        return named_s, time.monotonic() - t0, result["err"]
    return stop_and_wait


@pytest.fixture
def free_domain_id():
    """``free_domain_id()``: a ROS domain id that no run on this machine holds now, for a test
    that must know a run's id before the run starts (a node it starts by hand, a second host).
    Claimed as `laser-station run` claims one (domain_lock.claim_domain_id) and released, so
    that the run can claim it; a run whose id the test need not know claims its own."""
    def claim() -> int:
        domain_id, lock = domain_lock.claim_domain_id()
        lock.close()
        return domain_id
    return claim
