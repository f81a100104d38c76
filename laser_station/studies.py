"""Sweeps and Monte Carlo over scenario keys: ``laser-station sweep`` and ``montecarlo``.

A study is a list of runs, each the base scenario with a few keys overridden (``--set``
strings, validated by the one scenario schema before anything runs): a grid's every
combination (:func:`parse_grid`, :func:`grid_runs`), or N samples drawn from distributions
with one seed (:func:`parse_vary`, :func:`sample_runs`: all values are drawn up front in one
order, so the table does not depend on how the runs are spread). Each run is the in-process
engine (``engine.simulate`` without a time series) or, with ``graph``, the node graph
(``orchestrator.run`` on a domain id of its own). :func:`run_study` runs them in this process
(one worker), in a pool of forked processes (several), or on a Dask cluster
(``engine="dask"``: ``distributed.Client(address)``, or without an address a
``LocalCluster`` started for the study; the workers need the laser_station package
installed, nothing else of ours). The results table (:func:`write_results`,
``results.csv``) has one row per run: the varied keys as given, then every scalar figure of
the run's summary.json by its name (the wall-clock entries ``wall_time_s`` and
``steps_per_s`` left out: the same seed gives the same table), per-station figures of a
network as ``stations.NAME.FIGURE``, and ``error`` (empty for a run that finished; a run
that failed has its message there and no figures).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
import itertools
import math
import os
from pathlib import Path
import signal
import sys
import time

import numpy as np

from laser_station.app.files import replaced
from laser_station.scenario import ScenarioError, cut_text, load_scenario, parse_override

#: Summary entries left out of the table: they measure the machine, not the run; the domain
#: id a graph run happened to claim; its error (the table's own ``error`` column has it).
WALL_CLOCK = ("wall_time_s", "steps_per_s", "stepping_wall_s", "ros_domain_id", "error")
#: Distributions of ``--vary``: name -> (parameter names, what they mean).
DISTRIBUTIONS = {
    "normal": ("MEAN:SD", "normal with that mean and standard deviation"),
    "uniform": ("LO:HI", "uniform on [LO, HI)"),
    "lognormal": ("MU:SIGMA", "exp of a normal with mean MU and deviation SIGMA (of ln x)"),
}
#: The figures a study's plots show (when the runs have them).
PLOT_FIGURES = (("deorbit_time_h", "de-orbit time (h)"), ("engagements", "engagements"),
                ("delta_v_laser_m_s", "laser delta-v (m/s)"),
                ("final_perigee_altitude_km", "final perigee altitude (km)"))
MAX_RUNS = 100_000
#: The signals that stop a study (Ctrl-C, ``kill``, a closed terminal), as they stop a run.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: The ``error`` of a run a stop signal cut short or never started.
INTERRUPTED = "interrupted"
#: Seconds a pool's workers get to end their runs after a stop (their warm graphs stop their
#: nodes: up to 10 s each), then again to exit; what is left then is killed.
STOP_GRACE_S = 30.0
#: Seconds the Dask scheduler at ``--address`` gets to answer (connect, handshake, identity).
DASK_ANSWER_S = 10.0
#: The ``--address`` schemes of a scheduler on another process: Dask's HOST:PORT comms.
DASK_SCHEMES = ("tcp", "tls", "ws", "wss")


class StudyError(ValueError):
    """A study that cannot start: bad ``--grid``/``--vary`` (``exit_code`` 2), a cluster
    that does not answer (1)."""

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code


@dataclass(frozen=True)
class Axis:
    """One ``--grid`` key and its values (override texts, in the given order)."""

    key: str
    values: tuple


@dataclass(frozen=True)
class Dist:
    """One ``--vary`` key: a distribution and its parameters."""

    key: str
    kind: str
    params: tuple

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        a, b = self.params
        if self.kind == "normal":
            return rng.normal(a, b, n)
        if self.kind == "uniform":
            return rng.uniform(a, b, n)
        return rng.lognormal(a, b, n)


def _split_key(spec: str, flag: str, form: str) -> tuple[str, str]:
    key, sep, rest = spec.partition("=")
    key = key.strip()
    if not sep or not key:
        raise StudyError(f"{flag} {cut_text(spec)!r}: expected {form}")
    return key, rest.strip()


def parse_grid(spec: str) -> Axis:
    """``KEY=V1,V2,...`` or ``KEY=START:STOP:N`` (N evenly spaced values from START to STOP
    inclusive, to 12 significant digits)."""
    form = "KEY=V1,V2,... or KEY=START:STOP:N"
    key, rest = _split_key(spec, "--grid", form)
    parts = [x.strip() for x in rest.split(":")]
    if "," not in rest and len(parts) > 1 and _is_number(parts[0]):  # not a time's colons
        try:
            if len(parts) != 3:
                raise ValueError
            lo, hi, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise StudyError(f"--grid {cut_text(spec)!r}: START:STOP:N needs two numbers and a "
                             "whole number") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or not 1 <= count <= 10_000:
            raise StudyError(f"--grid {cut_text(spec)!r}: START and STOP finite, 1 <= N <= "
                             "10000")
        # lo (1 - t) + hi t, not linspace's lo + (hi - lo) t: hi - lo overflows for ends
        # near +-1.8e308 (numpy warned, then every value inside was NaN). 12 significant
        # digits: 3.0000000000000004e-05 is the 3e-05 a person meant.
        t = np.linspace(0.0, 1.0, count)
        with np.errstate(over="ignore"):  # a last bit past 1.8e308: the end it lies between
            between = np.clip(lo * (1.0 - t) + hi * t, min(lo, hi), max(lo, hi))
        values = tuple(repr(float(f"{v:.12g}")) for v in between)
    else:
        values = tuple(v.strip() for v in rest.split(",") if v.strip())
    if not values:
        raise StudyError(f"--grid {cut_text(spec)!r}: no values; expected {form}")
    return Axis(key, values)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def parse_vary(spec: str) -> Dist:
    """``KEY=normal:MEAN:SD``, ``KEY=uniform:LO:HI`` or ``KEY=lognormal:MU:SIGMA``."""
    forms = ", ".join(f"KEY={k}:{v[0]}" for k, v in DISTRIBUTIONS.items())
    key, rest = _split_key(spec, "--vary", forms)
    kind, _, params = rest.partition(":")
    if kind not in DISTRIBUTIONS:
        raise StudyError(f"--vary {cut_text(spec)!r}: unknown distribution {cut_text(kind)!r}; "
                         f"expected one of {', '.join(DISTRIBUTIONS)} ({forms})")
    try:
        a, b = (float(x) for x in params.split(":"))
    except ValueError:
        raise StudyError(f"--vary {cut_text(spec)!r}: {kind} needs two numbers, "
                         f"KEY={kind}:{DISTRIBUTIONS[kind][0]}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise StudyError(f"--vary {cut_text(spec)!r}: the parameters must be finite")
    if kind in ("normal", "lognormal") and b < 0.0:
        raise StudyError(f"--vary {cut_text(spec)!r}: the deviation must be >= 0")
    b = b + 0.0  # -0 as 0: numpy refuses a deviation whose sign bit is set (a ValueError)
    if kind == "uniform" and not a < b:
        raise StudyError(f"--vary {cut_text(spec)!r}: uniform needs LO < HI")
    if kind == "uniform" and not math.isfinite(b - a):  # numpy draws LO + (HI - LO) U
        raise StudyError(f"--vary {cut_text(spec)!r}: uniform needs HI - LO finite (at most "
                         "1.8e308)")
    return Dist(key, kind, (a, b))


def grid_runs(axes) -> list[dict]:
    """Every combination of the axes' values ({key: override text}), the last axis fastest."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise StudyError(f"--grid: a key given twice ({', '.join(keys)})")
    n = math.prod(len(a.values) for a in axes)
    if n > MAX_RUNS:
        raise StudyError(f"--grid: {n} combinations; at most {MAX_RUNS}")
    return [dict(zip(keys, combo)) for combo in itertools.product(*(a.values for a in axes))]


def sample_runs(dists, n: int, seed: int) -> list[dict]:
    """``n`` samples ({key: float}); the same seed gives the same samples (numpy's PCG64,
    one stream per key spawned from ``seed``)."""
    keys = [d.key for d in dists]
    if len(set(keys)) != len(keys):
        raise StudyError(f"--vary: a key given twice ({', '.join(keys)})")
    if not 1 <= n <= MAX_RUNS:
        raise StudyError(f"--samples {n}; expected 1 <= N <= {MAX_RUNS}")
    # A stream of its own for each key (spawned from the seed): the values of a key depend on
    # neither N (the first 10 of 1000 samples are the 10 of a 10-sample study) nor the keys
    # after it.
    streams = np.random.SeedSequence(seed).spawn(len(dists))
    columns = [d.draw(np.random.default_rng(ss), n) for d, ss in zip(dists, streams)]
    return [{k: float(c[i]) for k, c in zip(keys, columns)} for i in range(n)]


def base_of(path, overrides=()) -> dict:
    """The study's base scenario, validated, as its mapping (``Scenario.to_dict``: file paths
    made absolute; it loads back to the same scenario), sent to every run."""
    return load_scenario(path, list(overrides)).to_dict()


def overrides_of(run: dict) -> list[str]:
    """The ``--set`` strings of one run (a sampled float as its repr: every digit)."""
    return [f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}" for k, v in run.items()]


def check_runs(base: dict, runs, flag: str) -> None:
    """Every run's scenario is valid (before any runs): the schema's one line, with the run."""
    for run in runs:
        try:
            load_scenario(base, overrides_of(run))
        except ScenarioError as exc:
            raise StudyError(f"{flag} run {', '.join(overrides_of(run))}: {exc}") from None


def jobs_of(base: dict, runs, graph: bool = False, out_dir: Path | None = None,
            replace=None) -> list[dict]:
    """:func:`run_one`'s jobs (graph runs write into ``out_dir/runs/NNNN``)."""
    return [{"base": base, "overrides": overrides_of(run), "graph": graph,
             "out_dir": None if out_dir is None else str(Path(out_dir) / "runs" / f"{i:04d}"),
             "replace": replace} for i, run in enumerate(runs)]


#: The warm graphs of this process, by (pid, thread): a Dask worker runs tasks on several
#: threads, and a graph runs one run at a time. ``_warm_exit``: the pid whose exit closes them.
_warm: dict = {}
_warm_exit = {"pid": None}


def warm_graph():
    """This thread's warm node graph (``warm_graph.WarmGraph``) for the graph runs of a
    study: its node processes are started by the first run and kept for the next, so a run
    costs its stepping and about 0.1 s, not the start of five processes (over a second). A
    forked pool worker or a Dask worker (each of its threads) makes its own; they are
    stopped when the process ends, or by :func:`close_warm_graph`."""
    import threading

    from laser_station.ros.warm_graph import WarmGraph
    key = (os.getpid(), threading.get_ident())
    if key not in _warm:  # none yet (a forked worker's copy of the parent's has another pid)
        _warm[key] = WarmGraph()
        if _warm_exit["pid"] != os.getpid():
            import atexit
            import multiprocessing.util
            _warm_exit["pid"] = os.getpid()
            atexit.register(_close_all_warm_graphs)
            # A multiprocessing worker ends without atexit: its finalizers run.
            multiprocessing.util.Finalize(None, _close_all_warm_graphs, exitpriority=10)
    return _warm[key]


def close_warm_graph() -> None:
    """Stop this thread's warm graph, if it has one."""
    import threading
    graph = _warm.pop((os.getpid(), threading.get_ident()), None)
    if graph is not None:
        graph.close()


def _close_all_warm_graphs() -> None:
    for key in [k for k in _warm if k[0] == os.getpid()]:
        _warm.pop(key).close()


#: The stop signals this process has had since :class:`StopSignals` (or a pool worker's
#: start) caught them; the study's runs and pool check it between their steps.
_stop_requests: list = []
_catching = {"on": False}  # inside StopSignals


def _on_stop_signal(signum, frame) -> None:
    _stop_requests.append(signum)  # only noted: the runs stop where they check it


def stop_requested() -> bool:
    """A stop signal came (since :class:`StopSignals` or the worker's start)."""
    return bool(_stop_requests)


class StopSignals:
    """SIGINT, SIGTERM and SIGHUP caught as a request to stop the study (as ``run`` takes
    them: the orchestrator's stop signals), from ``__enter__`` until the results are
    written (``__exit__``): a run in this process stops at its next check (the engine's
    every 500 steps, a graph run's orchestrator at once), a pool's workers are told, the
    runs not done are marked :data:`INTERRUPTED`; a second signal is only noted. Main thread
    only (elsewhere nothing is caught). The signals are let through on entering (a command
    line that held them back while it started gets one that came meanwhile now)."""

    def __enter__(self):
        import threading
        self.old = {}
        if threading.current_thread() is threading.main_thread():
            del _stop_requests[:]
            _catching["on"] = True
            for sig in STOP_SIGNALS:
                self.old[sig] = signal.signal(sig, _on_stop_signal)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
        return self

    @property
    def requested(self) -> bool:
        return stop_requested()

    def __exit__(self, *exc):
        for sig, handler in self.old.items():
            signal.signal(sig, handler)
        if self.old:
            _catching["on"] = False
            del _stop_requests[:]


def _interrupted() -> dict:
    return {"summary": None, "error": INTERRUPTED, "interrupted": True}


def _check_stop(*_) -> None:
    """The engine's progress callback: a stop request ends the run there (the engine takes
    the KeyboardInterrupt as its own Ctrl-C: an interrupted result)."""
    if _stop_requests:
        raise KeyboardInterrupt


def _run_guarded(job: dict) -> dict:
    """:func:`run_one`, or :func:`_interrupted` for a run a stop request came before or
    during (its figures are not the run's; later runs of this process do not start)."""
    if _stop_requests:
        return _interrupted()
    try:
        out = run_one(job)
    except KeyboardInterrupt:  # the engine's check before its try (building the roles)
        out = _interrupted()
    if out.get("interrupted") or _stop_requests:
        _stop_requests.append("run")  # a graph run's orchestrator caught the signal itself
        return _interrupted()
    return out


def run_one(job: dict) -> dict:
    """One run of a study (a picklable function for pools and clusters): ``job`` as
    :func:`jobs_of` makes it. Returns {"summary": dict or None, "error": str or None}, and
    ``"interrupted": True`` for a run a stop signal ended.

    A graph run without ``replace`` runs on :func:`warm_graph`."""
    from laser_station.sim import engine
    try:
        s = load_scenario(job["base"], job["overrides"])
        if job.get("graph"):
            from laser_station.ros import orchestrator
            try:
                res = orchestrator.run(orchestrator.RunPlan(
                    s, Path(job["out_dir"]), record=False, replace=job.get("replace") or {},
                    graph=None if job.get("replace") else warm_graph()))
            except orchestrator.RunError as exc:  # a folder of an earlier study, say
                return {"summary": None, "error": str(exc)}
            if res.exit_code == orchestrator.EXIT_INTERRUPTED:
                return _interrupted()
            if res.exit_code != 0 or res.result is None:
                return {"summary": None, "error": res.error or f"exit {res.exit_code}"}
            summary = res.result.summary()
        else:
            result = engine.simulate(s, record=False, progress=_check_stop)
            if result.interrupted:
                return _interrupted()
            summary = result.summary()
    except (ScenarioError, engine.StepError) as exc:
        return {"summary": None, "error": str(exc)}
    return {"summary": summary, "error": None}


def figures_of(summary: dict | None) -> dict:
    """The table's figures of one run: scalar summary entries, per-station ones flattened."""
    if summary is None:
        return {}
    out = {k: v for k, v in summary.items()
           if k not in WALL_CLOCK and (v is None or isinstance(v, (bool, int, float, str)))}
    stations = summary.get("stations") or {}
    if len(stations) > 1:
        for name, figs in stations.items():
            for k, v in figs.items():
                if isinstance(v, (bool, int, float)):
                    out[f"stations.{name}.{k}"] = v
    return out


def run_study(jobs: list[dict], workers: int = 1, engine: str = "local",
              address: str | None = None, progress=None) -> list[dict]:
    """Run ``jobs`` (:func:`run_one`'s) and return their outcomes in job order.

    ``progress(done, total)`` after each run. ``engine``: ``local`` (``workers`` processes;
    1: this process) or ``dask`` (the scheduler at ``address``; none: a
    ``distributed.LocalCluster`` of ``workers`` processes started for the study and stopped
    after it).

    Inside :class:`StopSignals` (``local``), a stop signal ends the study: the run under way
    stops, no other starts, and each run not done has the outcome ``{"error":
    INTERRUPTED, "interrupted": True}``; a pool's workers are all ended before this returns
    (killed after :data:`STOP_GRACE_S` if need be).

    Raises
    ------
    StudyError
        ``dask`` and no scheduler answers at ``address``.
    """
    total = len(jobs)
    out = [None] * total
    done = 0
    if not _catching["on"]:
        del _stop_requests[:]  # an earlier study's (its interrupted run noted one)
    if engine == "dask":
        client = connect_dask(address, workers)
        try:
            from distributed import as_completed
            futures = client.map(run_one, jobs, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for fut in as_completed(futures):
                out[index[fut.key]] = fut.result()
                done += 1
                if progress:
                    progress(done, total)
        finally:
            cluster = client.cluster if not address else None
            client.close()
            if cluster is not None:
                cluster.close()
        return out
    if workers <= 1 or total <= 1:
        try:
            for i, job in enumerate(jobs):
                out[i] = _run_guarded(job)
                if _stop_requests:
                    break
                if progress:
                    progress(i + 1, total)
        finally:
            close_warm_graph()
        return [o or _interrupted() for o in out]
    import concurrent.futures as cf
    from concurrent.futures.process import BrokenProcessPool
    import multiprocessing
    # Forked workers inherit the loaded modules and compiled kernels (a spawned one would
    # import and load them again: about a second each).
    ctx = multiprocessing.get_context("fork" if hasattr(os, "fork") else "spawn")
    # Runs go out in chunks (about 8 per worker): one message each way per chunk, not per
    # run, while the chunks stay small enough to balance the workers and move the bar.
    size = max(1, math.ceil(total / (8 * workers)))
    chunks = [list(range(k, min(k + size, total))) for k in range(0, total, size)]
    pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(chunks)), mp_context=ctx,
                                  initializer=_worker_start, initargs=(os.getpid(),))
    procs, pending = [], ()
    try:
        futures = {pool.submit(_run_chunk, [jobs[i] for i in c]): c for c in chunks}
        procs = list((pool._processes or {}).values())  # forked at once (fork context)
        pending = set(futures)

        def take(finished):
            nonlocal done
            for fut in finished:
                try:
                    outcomes = fut.result()
                except (cf.CancelledError, BrokenProcessPool):
                    if not _stop_requests:
                        raise
                    continue  # a worker killed at the stop: its runs stay interrupted
                for i, o in zip(futures[fut], outcomes):
                    out[i] = o
                    done += 1
                    if progress and not o.get("interrupted"):
                        progress(done, total)

        while pending and not _stop_requests:
            finished, pending = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
            take(finished)
        if pending:  # stopping: no chunk starts, the runs under way end at their next check
            for fut in pending:
                fut.cancel()
            _signal_all(procs, signal.SIGTERM)  # a `kill` reached this process alone
            finished, _ = cf.wait(pending, timeout=STOP_GRACE_S)
            take(f for f in finished if not f.cancelled())
        pending = ()
    finally:
        if pending:  # an exception (a KeyboardInterrupt outside StopSignals): the workers too
            _signal_all(procs, signal.SIGTERM)
        pool.shutdown(wait=False, cancel_futures=True)
        # Every worker ends here (its warm graph's nodes stopped by its exit), or is killed.
        deadline = time.monotonic() + STOP_GRACE_S
        for p in procs:
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(5.0)
        pool.shutdown(wait=True)
    return [o or _interrupted() for o in out]


def _signal_all(procs, sig) -> None:
    for p in procs:
        if p.is_alive():
            try:
                os.kill(p.pid, sig)
            except ProcessLookupError:
                pass


def _worker_start(parent_pid: int) -> None:
    """A pool worker: the stop signals noted (:func:`_run_guarded` ends its chunk), and
    SIGTERM from Linux when its parent is gone (a SIGKILLed study left its workers
    computing)."""
    del _stop_requests[:]
    for sig in STOP_SIGNALS:
        signal.signal(sig, _on_stop_signal)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    if sys.platform.startswith("linux"):
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    if os.getppid() != parent_pid:  # gone before the death signal was set
        _stop_requests.append(signal.SIGTERM)


def _run_chunk(jobs: list[dict]) -> list[dict]:
    return [_run_guarded(job) for job in jobs]


def connect_dask(address: str | None, workers: int | None = None):
    """A ``distributed.Client`` on the scheduler at ``address`` (StudyError if none answers);
    without an address, on a ``distributed.LocalCluster`` of ``workers`` worker processes
    (default: every core) of one thread each, on this host only, without a dashboard (what a
    Dask user expects of a client made without an address; ``client.cluster`` is it)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise StudyError("--engine dask needs the 'distributed' package "
                         "(pip install -r requirements.txt)") from None
    if address is None:
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=None, host="127.0.0.1")
        return Client(cluster)
    check_dask_address(address)
    ask_dask_scheduler(address)
    try:
        return Client(address, timeout=f"{DASK_ANSWER_S:g}s")
    except (OSError, ValueError) as exc:  # gone since it answered
        raise StudyError(f"--address {cut_text(address)!r}: no Dask scheduler answered within "
                         f"{DASK_ANSWER_S:g} s ({type(exc).__name__}: {cut_text(exc)})",
                         exit_code=1) from None


def check_dask_address(address: str) -> None:
    """StudyError (exit 2) unless ``address`` is a scheduler address this command can dial:
    ``SCHEME://HOST:PORT`` (or ``HOST:PORT``, tcp) of a scheme in :data:`DASK_SCHEMES`."""
    from distributed.comm.addressing import get_address_host_port, parse_address
    expected = "expected SCHEME://HOST:PORT, e.g. tcp://10.0.0.5:8786"
    try:
        scheme, _ = parse_address(address)
        host, port = get_address_host_port(address)
    except (TypeError, ValueError) as exc:
        raise StudyError(f"--address {cut_text(address)!r}: {cut_text(exc)}; {expected}") from None
    if scheme not in DASK_SCHEMES or not host or not 1 <= port <= 65535:
        raise StudyError(f"--address {cut_text(address)!r}: {expected} (scheme "
                         f"{'/'.join(DASK_SCHEMES)}, port 1-65535)")


def ask_dask_scheduler(address: str, timeout_s: float | None = None) -> dict:
    """The identity of the Dask scheduler at ``address``; StudyError (exit 1) naming the
    address unless a scheduler gives it within ``timeout_s`` (:data:`DASK_ANSWER_S`).

    ``distributed.Client(address, timeout=...)`` bounds only the TCP connect: its handshake
    read waits for ever (dask/distributed#7698 took it out of the timeout), so an HTTP server
    at the address hung a study for good, and the first 8 bytes of an HTTP reply read as a
    frame length ("HTTP/1.1" = 3.5e18) raised numpy's ArrayMemoryError of 3.07 EiB. This asks
    once, connect, handshake and ``identity`` under one deadline, on an event loop of its own
    (in a thread: the caller's may be running).
    """
    import asyncio
    import threading

    from distributed.comm import connect
    from distributed.comm.core import CommClosedError
    from distributed.security import Security

    timeout_s = DASK_ANSWER_S if timeout_s is None else timeout_s
    where = f"--address {cut_text(address)!r}"
    args = Security().get_connection_args("client")
    got = {}

    async def ask():
        comm = await connect(address, timeout=timeout_s, **args)
        try:
            # No n_workers=0: a worker's identity takes no argument (and logs a traceback).
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def asking():
        try:
            got["answer"] = asyncio.run(asyncio.wait_for(ask(), timeout_s))
        except BaseException as exc:  # handed to the caller's thread
            got["error"] = exc

    thread = threading.Thread(target=asking, name="ask-dask-scheduler", daemon=True)
    thread.start()
    thread.join(timeout_s + 5.0)  # the deadline is the loop's; this only guards a stuck loop
    exc = got.get("error", None if "answer" in got else TimeoutError())
    no_answer = f"{where}: no Dask scheduler answered within {timeout_s:g} s"
    if isinstance(exc, TimeoutError):  # before OSError: its subclass
        raise StudyError(f"{no_answer} (no Dask handshake came back: not a Dask scheduler, or "
                         "one too busy to answer)", exit_code=1)
    if isinstance(exc, CommClosedError):  # connect retries its own: this is the handshake's
        raise StudyError(f"{where}: closed the connection without a Dask handshake: not a Dask "
                         "scheduler", exit_code=1)
    if isinstance(exc, OSError):
        cause = f": {cut_text(exc.__cause__, 80)}" if exc.__cause__ else ""
        raise StudyError(f"{no_answer} ({cut_text(exc, 100)}{cause})", exit_code=1)
    if isinstance(exc, MemoryError):  # its first bytes read as a message's length
        raise StudyError(f"{where}: answered, but not in Dask's protocol (its reply read as a "
                         "message length asks for more memory than there is): not a Dask "
                         "scheduler", exit_code=1)
    if isinstance(exc, Exception):
        raise StudyError(f"{where}: answered, but not in Dask's protocol: not a Dask scheduler "
                         f"({type(exc).__name__}: {cut_text(exc, 80)})", exit_code=1)
    if exc is not None:
        raise exc
    answer = got["answer"]
    kind = answer.get("type") if isinstance(answer, dict) else None
    if kind != "Scheduler":
        theirs = answer.get("scheduler") if isinstance(answer, dict) else None
        hint = (f"its scheduler is {cut_text(theirs, 80)}" if isinstance(theirs, str) else
                "give the scheduler's address (port 8786 by default)")
        raise StudyError(f"{where}: a Dask {cut_text(kind or 'peer', 40)} answered, not a "
                         f"scheduler: {hint}", exit_code=1)
    return answer


def write_results(path: Path, keys, runs, outcomes) -> Path:
    """``results.csv``: the varied keys, then the figures (union, in first-seen order),
    then ``error``."""
    figs = [figures_of(o["summary"]) for o in outcomes]
    names = []
    for f in figs:
        names += [k for k in f if k not in names]
    with replaced(path) as part, part.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(keys) + names + ["error"])
        for run, f, o in zip(runs, figs, outcomes):
            w.writerow([_cell(run[k]) for k in keys] + [_cell(f.get(n)) for n in names]
                       + [o["error"] or ""])
    return Path(path)


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def numeric(values) -> np.ndarray | None:
    """The values as floats, or None if one is not a number (a categorical axis)."""
    try:
        out = np.array([float(parse_override(f"k={v}")[1]) if isinstance(v, str) else float(v)
                        for v in values])
    except (TypeError, ValueError):
        return None
    return out if np.all(np.isfinite(out)) else None


def figure_array(outcomes, name: str) -> np.ndarray:
    """One figure over the runs (NaN where a run failed or has none)."""
    vals = []
    for o in outcomes:
        v = figures_of(o["summary"]).get(name)
        vals.append(float(v) if isinstance(v, (int, float)) and v is not None else math.nan)
    return np.array(vals)


def percentiles(outcomes, names=None) -> list[dict]:
    """Per figure: n, mean, sd, 5/50/95th percentiles over the runs that have it."""
    names = names or [n for n, _ in PLOT_FIGURES]
    rows = []
    for name in names:
        x = figure_array(outcomes, name)
        x = x[np.isfinite(x)]
        if x.size == 0:
            rows.append({"figure": name, "n": 0})
            continue
        p5, p50, p95 = np.percentile(x, [5, 50, 95])
        rows.append({"figure": name, "n": int(x.size), "mean": float(np.mean(x)),
                     "sd": float(np.std(x, ddof=1)) if x.size > 1 else 0.0,
                     "p5": float(p5), "p50": float(p50), "p95": float(p95)})
    return rows


def write_percentiles(path: Path, rows) -> Path:
    cols = ["figure", "n", "mean", "sd", "p5", "p50", "p95"]
    with replaced(path) as part, part.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in cols])
    return Path(path)


def plot_sweep(path: Path, axes, runs, outcomes, title: str = "") -> Path | None:
    """``sweep.png``: :func:`laser_station.app.study_plots.plot_sweep`."""
    from laser_station.app import study_plots
    return study_plots.plot_sweep(path, axes, runs, outcomes, title)


def plot_montecarlo(path: Path, dists, runs, outcomes, title: str = "") -> Path:
    """``montecarlo.png``: :func:`laser_station.app.study_plots.plot_montecarlo`."""
    from laser_station.app import study_plots
    return study_plots.plot_montecarlo(path, dists, runs, outcomes, title)
