"""The connection's clock does not count the launcher's compiling (``orchestrator._WarmUpClock``).

With an empty numba cache on a loaded machine the launcher compiled for more than the 60 s
of ``--connect-timeout`` before it forked the nodes, and the run ended in "graph not
connected after 60 s: no tracker, laser, drag" (seen with three test suites beside it). The
clock takes off every interval in which the launcher's CPU time grew; a launcher that is
stopped or waits without computing gains nothing, so a hung one still runs out of time.
"""

import signal
import subprocess
import sys
import time
from types import SimpleNamespace

import pytest

from laser_station.ros.orchestrator import _WarmUpClock

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc")


def _cpu_s(pid: int) -> float:
    """The process's CPU time so far (user + system, /proc/PID/stat; s)."""
    import os
    from pathlib import Path
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _clock_over(code: str, seconds: float) -> tuple[float, float, float]:
    """(busy_s, elapsed_s, cpu_s) of a clock sampled for ``seconds`` on a Python running
    ``code``, from the moment it has started (its interpreter's own start-up is not
    measured): what the clock took off, the time it ran, the CPU time the process got."""
    proc = subprocess.Popen([sys.executable, "-c", f"print(flush=True)\n{code}"],
                            stdout=subprocess.PIPE, text=True)
    try:
        proc.stdout.readline()
        clock = _WarmUpClock(SimpleNamespace(popen=proc))
        cpu0 = _cpu_s(proc.pid)
        t0 = time.monotonic()
        while time.monotonic() - t0 < seconds:
            time.sleep(0.05)
            clock.sample()
        return clock.busy_s, time.monotonic() - t0, _cpu_s(proc.pid) - cpu0
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()


def test_a_computing_launcher_stops_the_clock():
    busy, elapsed, cpu = _clock_over("while True: pass", 1.5)
    # Every 50 ms interval in which the busy loop got CPU time counts whole, so the clock
    # takes off at least the CPU time the launcher got (about all of the time on an idle
    # machine; a third of it beside two busy loops and two test suites, measured), less one
    # clock tick at each end of the window.
    assert cpu > 0.0 and busy >= cpu - 0.05, (busy, cpu, elapsed)


def test_a_waiting_or_stopped_launcher_does_not():
    busy, elapsed, _ = _clock_over("import time; time.sleep(60)", 1.5)
    assert busy < 0.1 * elapsed, (busy, elapsed)
    proc = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        proc.send_signal(signal.SIGSTOP)
        time.sleep(0.1)
        clock = _WarmUpClock(SimpleNamespace(popen=proc))
        for _ in range(20):
            time.sleep(0.05)
            clock.sample()
        assert clock.busy_s == 0.0
    finally:
        proc.kill()
        proc.wait()


def test_no_launcher_and_an_ended_one_give_no_credit():
    clock = _WarmUpClock(None)  # a composed run, or replaced roles only
    clock.sample()
    assert clock.busy_s == 0.0
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    clock = _WarmUpClock(SimpleNamespace(popen=proc))
    time.sleep(0.1)
    clock.sample()
    assert clock.busy_s == 0.0
