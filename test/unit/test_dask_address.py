"""A study's ``--address`` where no Dask scheduler answers (issue 19).

``distributed.Client(address, timeout=...)`` bounds only the TCP connect, never the handshake
after it: an HTTP server at the address hung ``sweep`` past 100 s, and an address whose
reply was HTTP gave numpy's ArrayMemoryError of "3.07 EiB" (the bytes "HTTP/1.1" read as a
frame length). Each such address must be one line naming it and exit 1, about 10 s
(``studies.DASK_ANSWER_S``) after it is asked; a malformed one one line and exit 2. Every
server here is this process's own, on a port the system chose; "unroutable" is a listener
whose queue is full, so that a connect's SYN goes unanswered as it does to
tcp://10.255.255.1:8786 on a network that drops it.
"""

import contextlib
import http.server
from pathlib import Path
import re
import socket
import subprocess
import sys
import threading
import time

import pytest

from laser_station import studies

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
#: The promise is 10 s after the asking (an idle machine: 10.0-10.1 s, and 1-2 s to start the
#: command); a loaded 2-core machine gets the rest.
BOUND_S = 30.0


def _listener(backlog: int = 16) -> socket.socket:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(backlog)
    return s


@contextlib.contextmanager
def _serving(kind: str):
    """``tcp://127.0.0.1:PORT`` of a server that is no Dask scheduler, for the block."""
    held, stop = [], threading.Event()
    if kind == "http.server":  # what `python3 -m http.server` runs
        httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                                http.server.BaseHTTPRequestHandler)
        httpd.daemon_threads = True
        thread = threading.Thread(target=httpd.serve_forever, daemon=True)
        thread.start()
        try:
            yield f"tcp://127.0.0.1:{httpd.server_address[1]}"
        finally:
            httpd.shutdown()
            httpd.server_close()
        return
    if kind == "nothing listens":  # bound, never listening: the connect is refused
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        held.append(s)
    elif kind == "unroutable":  # backlog 0 holds one connection; later SYNs are dropped
        s = _listener(0)
        first = socket.create_connection(s.getsockname(), timeout=5)
        held += [s, first]
    else:
        s = _listener()
        held.append(s)

        def serve():
            s.settimeout(0.2)
            while not stop.is_set():
                try:
                    conn, _ = s.accept()
                except OSError:
                    continue
                if kind == "closes at once":
                    conn.close()
                    continue
                if kind == "replies HTTP":  # the reply tcp://10.255.255.1:8786 gave here
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
                held.append(conn)  # "says nothing": accepted, never read, never closed

        threading.Thread(target=serve, daemon=True).start()
    try:
        yield f"tcp://127.0.0.1:{s.getsockname()[1]}"
    finally:
        stop.set()
        for h in held:
            h.close()


def _study(command: str, address: str, out: Path):
    if command == "sweep":
        what = ["--grid", "laser.min_elevation_deg=20,30"]
    else:
        what = ["--vary", "laser.min_elevation_deg=uniform:20:30", "--samples", "2"]
    t0 = time.monotonic()
    res = subprocess.run([sys.executable, "-m", "laser_station.cli", command, str(DEFAULT),
                          *what, "--set", "stop.max_duration_s=300", "--engine", "dask",
                          "--address", address, "--out", str(out), "--quiet"],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    return res, time.monotonic() - t0


def _one_line(res) -> str:
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("laser-station: error: "), res.stderr
    return lines[0]


NOT_SCHEDULERS = ["http.server", "says nothing", "closes at once", "replies HTTP",
                  "unroutable", "nothing listens"]


@pytest.mark.slow  # the 10 s deadline itself (or 2-3 s to start the command)
@pytest.mark.parametrize("command, kind", [
    *(("sweep", k) for k in NOT_SCHEDULERS),
    ("montecarlo", "http.server"), ("montecarlo", "replies HTTP"),
    ("montecarlo", "says nothing"),
])
def test_an_address_with_no_scheduler_is_one_line_exit_1(tmp_path, command, kind):
    with _serving(kind) as address:
        res, elapsed_s = _study(command, address, tmp_path / "d")
    line = _one_line(res)
    assert res.returncode == 1, res.stderr
    assert repr(address) in line, line
    assert "not a Dask scheduler" in line or "no Dask scheduler answered" in line, line
    assert "EiB" not in line and "Traceback" not in res.stderr
    assert elapsed_s < BOUND_S, f"{elapsed_s:.1f} s: {line}"
    assert not (tmp_path / "d").exists()  # a refused study leaves no --out folder


@pytest.mark.slow  # 1-2 s to start the command, more on a loaded machine
@pytest.mark.parametrize("command", ["sweep", "montecarlo"])
@pytest.mark.parametrize("address", ["garbage", "tcp://host:notaport"])
def test_a_malformed_address_is_one_line_exit_2(tmp_path, command, address):
    res, elapsed_s = _study(command, address, tmp_path / "d")
    line = _one_line(res)
    assert res.returncode == 2, res.stderr
    assert repr(address) in line and "expected SCHEME://HOST:PORT" in line, line
    assert elapsed_s < BOUND_S
    assert not (tmp_path / "d").exists()


@pytest.mark.parametrize("address", ["garbage", "tcp://host:notaport", "", "tcp://:8786",
                                     "tcp://host:0", "tcp://host:99999", "foo://host:8786",
                                     "inproc://x", "tcp://h:1:2"])
def test_malformed_addresses_are_argument_errors(address):
    with pytest.raises(studies.StudyError, match="expected SCHEME://HOST:PORT") as err:
        studies.check_dask_address(address)
    assert err.value.exit_code == 2


@pytest.mark.parametrize("address", ["tcp://10.0.0.5:8786", "127.0.0.1:8786",
                                     "tls://sched.example:8786", "tcp://[::1]:8786"])
def test_well_formed_addresses_pass(address):
    studies.check_dask_address(address)


@pytest.mark.parametrize("kind, fragment", [
    ("says nothing", "no Dask handshake came back"),
    ("http.server", "no Dask scheduler answered"),
    ("closes at once", "closed the connection without a Dask handshake"),
    ("replies HTTP", "not in Dask's protocol"),
])
def test_the_deadline_holds_the_handshake(kind, fragment):
    """In process, with a 1 s deadline: the answer's wait is bounded, not only the connect."""
    with _serving(kind) as address:
        t0 = time.monotonic()
        with pytest.raises(studies.StudyError, match=fragment) as err:
            studies.ask_dask_scheduler(address, timeout_s=1.0)
        elapsed_s = time.monotonic() - t0
    assert err.value.exit_code == 1 and address in str(err.value)
    assert elapsed_s < 10.0, elapsed_s  # 1 s idle


@pytest.mark.slow  # a Dask cluster in process: 1-5 s
def test_a_worker_is_named_and_a_scheduler_answers():
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                      dashboard_address=None, host="127.0.0.1", protocol="tcp://") as cluster:
        identity = studies.ask_dask_scheduler(cluster.scheduler_address)
        assert identity["type"] == "Scheduler"
        worker = next(iter(cluster.scheduler.workers))
        with pytest.raises(studies.StudyError, match="a Dask Worker answered, not a scheduler: "
                           "its scheduler is " + re.escape(cluster.scheduler_address)):
            studies.ask_dask_scheduler(worker)
