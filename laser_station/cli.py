"""The ``laser-station`` command line: one entry point, one subcommand per job."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import os
from pathlib import Path
import signal
import sys
import time

#: The signals that stop a command (Ctrl-C, ``kill``, a closed terminal).
HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: This process is the command (``laser-station``, ``python -m laser_station.cli``): the stop
#: signals are held back from here, through the imports below (numpy, numba and rclpy broke
#: off inside theirs: a traceback, a Ctrl-C swallowed, or Python's flag of an unhandled
#: Ctrl-C left set, exit -2 after "interrupted"), until :func:`main` lets them through where
#: the command handles them. A program that imports this module is left as it is.
if Path(sys.argv[0]).name in ("laser-station", "cli.py"):
    signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)

from laser_station.scenario import (  # noqa: E402 - after the signals are held
    ScenarioError,
    check_pulsed_target,
    cut_text,
    error_line,
    load_scenario,
    schema_rows,
)

log = logging.getLogger("laser_station")

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def _add_scenario(p: argparse.ArgumentParser,
                  example: str = "laser.min_elevation_deg=45") -> None:
    p.add_argument("scenario", help="scenario YAML file (see `laser-station schema`)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help=f"override a scenario key, e.g. --set {example}")


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    _add_scenario(p)
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default: a new folder under runs/)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="laser-station",
        description="Ground-based laser removal of small space debris: simulation tools.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("simulate", help="run the lockstep simulation in one process",
                       description="Step the tracker, laser controller, drag model and "
                       "propagator in one process until the perigee target or the time limit; "
                       "write summary.json, timeseries.csv and plots.")
    _add_scenario_args(p)
    p.add_argument("--reference", action="store_true",
                   help="continuous reference mode (adaptive DOP853, every force inside, "
                   "located firing events); writes summary.json only")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary print")

    p = sub.add_parser("run", help="run the ROS 2 node graph (one process per node, or "
                       "all in one with --composed)",
                       description="Start the propagator, tracker, laser controller, drag "
                       "model and recorder as separate processes (or, with --composed, in one "
                       "process), run the lockstep to the end, and write summary.json, "
                       "timeseries.csv, plots and the bag.")
    _add_scenario_args(p)
    p.add_argument("--composed", action="store_true",
                   help="every built-in node in one process and one executor (the same node "
                   "names, topics, parameters, bag and figures; messages between them "
                   "delivered in process, several times faster per step); --replace and "
                   "--external roles still run as their own processes beside it")
    p.add_argument("--domain-id", type=int, default=None,
                   help="ROS_DOMAIN_ID (default: a unique id for this run)")
    p.add_argument("--connect-timeout", type=float, default=60.0, metavar="SECONDS",
                   help="how long every role may take to appear on the graph before the run "
                   "stops naming the missing ones (default 60; longer for nodes on other "
                   "hosts started by hand)")
    p.add_argument("--no-record", action="store_true", help="no bag (summary only)")
    p.add_argument("--record", default=None, metavar="all|passes",
                   help="the bag's lockstep steps: all, or passes (those the time series "
                   "keeps, output.decimate_s); default passes for stop.max_duration_s over a "
                   "day, else all")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap",
                   help="bag storage (default mcap)")
    p.add_argument("--no-viz", action="store_true",
                   help="the recorder draws no viewer topics: no viz/markers (3D scene), "
                   "viz/subsatellite (map) and viz/orbit (plots) in the graph and the bag "
                   "(docs/foxglove.md)")
    p.add_argument("--replace", action="append", default=[], metavar="ROLE=COMMAND",
                   help="start COMMAND instead of the built-in node for ROLE ({params} is the "
                   "parameter file), as a process of its own (also with --composed); a new "
                   "ROLE adds an extra force node on topic ROLE/force")
    p.add_argument("--external", action="append", default=[], metavar="ROLE",
                   help="start nothing for ROLE: wait for it on the graph (a process of its "
                   "own, also with --composed)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary print")

    p = sub.add_parser("node", help="start one built-in node (a run spread over hosts)",
                       description="Start one built-in node with the scenario's parameters, "
                       "for a run whose nodes live on several hosts: give every host the same "
                       "scenario, --set options and --domain-id; `laser-station run --external "
                       "ROLE` waits for it (docs/distributed.md). The node serves that one run: "
                       "it exits (status 0) once the run's propagator has left the graph.")
    p.add_argument("role", help="propagator, tracker, laser, drag or recorder; in a station "
                   "network NAME/tracker or NAME/laser")
    _add_scenario_args(p)
    p.add_argument("--domain-id", type=int, default=None,
                   help="the run's ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID)")
    p.add_argument("--force-topic", action="append", default=[], metavar="TOPIC",
                   help="propagator, recorder: an extra force topic (ROLE/force) of the run")
    p.add_argument("--no-record", action="store_true",
                   help="propagator: the run has no recorder (no step acknowledgements)")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap",
                   help="recorder: bag storage (default mcap)")
    p.add_argument("--record", default=None, metavar="all|passes",
                   help="recorder: every step, or the time series' steps (default as run)")

    p = sub.add_parser("check-node", help="check a node against the topic contract",
                       description="Start COMMAND ({params} is the parameter file), drive it "
                       "through scripted steps of the scenario's first pass (visible and "
                       "invisible, approaching and receding, a resent step, a stop) and print "
                       "every contract violation, or 'conforms'. Exit status 0: conforms; 1: "
                       "violations.")
    p.add_argument("role", help="tracker, laser, drag, or the ROLE of an extra force node "
                   "(topic ROLE/force)")
    p.add_argument("node_command", nargs="?", default=None, metavar="COMMAND",
                   help="the node's command line (default: the built-in node for ROLE)")
    p.add_argument("--scenario", default=None,
                   help="scenario YAML (default: the schema defaults, the thesis baseline)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key")
    p.add_argument("--domain-id", type=int, default=None,
                   help="ROS_DOMAIN_ID (default: a unique id)")
    p.add_argument("--timeout", type=float, default=5.0,
                   help="seconds to wait for each answer (default 5)")

    p = sub.add_parser("passes", help="predicted passes of the target over each station",
                       description="Predict the passes of the scenario's target over each "
                       "station with the laser off: AOS and LOS (rise and set through the "
                       "station's epsilon), culmination, maximum elevation and the approaching "
                       "interval (range rate < 0), in UTC and seconds from the scenario epoch.")
    _add_scenario(p, "laser.min_elevation_deg=20")
    p.add_argument("--days", type=float, default=1.0,
                   help="days after the scenario epoch to search (default 1)")
    p.add_argument("--station", default=None, metavar="NAME",
                   help="one station of the network (default: every station)")
    p.add_argument("--csv", type=Path, default=None, metavar="FILE",
                   help="also write the passes as CSV")
    p.add_argument("--propagator", choices=("numerical", "sgp4"), default="numerical",
                   help="numerical: our model (gravity, J2, drag; default); sgp4: the TLE or "
                   "OMM target's own theory (orbit.tle_line1/2 or orbit.omm_file)")

    p = sub.add_parser("report", help="summary, time series and plots from a recorded bag",
                       description="Read a run's bag (MCAP or sqlite3, also one cut short by "
                       "a crash: read up to its cut, and said so) and write summary.json, "
                       "timeseries.csv and the plots, as the run did; print the summary.")
    p.add_argument("bag", type=Path, help="the bag folder (OUT/bag of a run)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: the "
                   "bag's parent)")
    p.add_argument("--quiet", action="store_true",
                   help="no summary print (warnings and errors still on stderr)")

    p = sub.add_parser("budget", help="the pulsed laser's link budget (spot, fluence, Cm, "
                       "impulse, heat) at one geometry or along the first pass",
                       description="The link budget of laser.* (pulse energy, rate, duration, "
                       "wavelength, aperture, M^2, transmission, jitter, r0) on the debris: spot "
                       "diameter, transmission, fluence, Cm, impulse and delta-v per pulse and "
                       "per engagement, heat per pulse and the firing time to melting. With no "
                       "--range-km, along the first pass over the (first) station.")
    _add_scenario(p, "laser.pulse_energy_J=5000")
    p.add_argument("--range-km", type=float, default=None, help="slant range (km)")
    p.add_argument("--elevation-deg", type=float, default=None,
                   help="elevation of the line of sight (deg); with --range-km")
    p.add_argument("--station", default=None, help="the station whose first pass (a network)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")

    for name, what in (("sweep", "every combination of --grid values"),
                       ("montecarlo", "--samples runs with --vary keys drawn from "
                        "distributions")):
        p = sub.add_parser(name, help=f"a study: {what}; results.csv and plots",
                           description=f"Run the scenario for {what}, each run in process "
                           "(or through the node graph with --graph), on all cores or a "
                           "Dask cluster; write results.csv (one row per run: the varied keys, "
                           "then the summary figures), study.json and plots.")
        _add_scenario_args(p)
        if name == "sweep":
            p.add_argument("--grid", action="append", default=[], required=True,
                           metavar="KEY=V1,V2,...",
                           help="a scenario key and its values, or KEY=START:STOP:N (N values, "
                           "both ends included); repeat for more keys")
        else:
            p.add_argument("--vary", action="append", default=[], required=True,
                           metavar="KEY=DIST:A:B",
                           help="a scenario key drawn from normal:MEAN:SD, uniform:LO:HI or "
                           "lognormal:MU:SIGMA (of ln x); repeat for more keys")
            p.add_argument("--samples", type=int, required=True, help="number of runs")
            p.add_argument("--seed", type=int, default=0,
                           help="random seed (the same seed gives the same table)")
        p.add_argument("--workers", type=int, default=None,
                       help="local processes (default: every core; 1 with --graph)")
        p.add_argument("--engine", choices=("local", "dask"), default="local",
                       help="local processes, or Dask: the cluster at --address, or without "
                       "one a local Dask cluster of --workers processes started for the study")
        p.add_argument("--address", default=None,
                       help="--engine dask: the scheduler (e.g. tcp://10.0.0.5:8786; default: "
                       "a local cluster)")
        p.add_argument("--graph", action="store_true",
                       help="each run through the node graph (its own domain id) instead of "
                       "the in-process engine")
        p.add_argument("--replace", action="append", default=[], metavar="ROLE=COMMAND",
                       help="--graph: start COMMAND for ROLE in every run (as `run --replace`)")
        p.add_argument("--quiet", action="store_true", help="no progress bar, no summary print")

    p = sub.add_parser("schema", help="list every scenario key with its default, unit and range")
    p.add_argument("--format", choices=("text", "markdown"), default="text")

    p = sub.add_parser("reproduce", help="recompute the thesis's results: REPORT.md, "
                       "results.json and figures",
                       description="Recompute every quantitative result of Karampudi (2019) "
                       "with the thesis's own algorithm and with the physical simulation, and "
                       "write OUT/REPORT.md (tables, PNG figures) and OUT/results.json.")
    p.add_argument("--out", type=Path, default=Path("reproduction"),
                   help="output folder (default: ./reproduction)")
    p.add_argument("--quick", action="store_true",
                   help="a subset: Fig 3.4, Tables 4.2 and 4.3, the drag-only lifetime")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--grid", choices=("full", "reduced"), default="full",
                   help="reduced: the small grid the tests check against "
                   "(docs/reproduction/reduced/)")
    p.add_argument("--no-figures", action="store_true", help="results and report only")
    return parser


def _error(message) -> None:
    """Print ``message`` as the one error line (``scenario.error_line``)."""
    print(error_line(message), file=sys.stderr)


#: ROS 2 domain ids: DDS maps an id d to the UDP ports 7400 + 250 d + 10 + 2 p (RTPS
#: PortParameters: base 7400, domain gain 250, unicast offset 10, participant gain 2), so
#: 232 is the highest whose ports stay below 65536 (docs.ros.org "About Domain ID").
MAX_DOMAIN_ID = 232


def _check_domain_id(domain_id, flag: str = "--domain-id") -> None:
    if domain_id is not None and not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise ScenarioError(f"{flag} {domain_id}; expected 0 <= N <= {MAX_DOMAIN_ID} (DDS's "
                            "UDP ports of higher ids pass 65535; 0-101 are free of Linux's "
                            "ephemeral ports)")


def _check_out_dir(path, flag: str = "--out") -> None:
    """``path`` is a folder this process can write in, or can be made: a one-line
    ScenarioError before anything runs otherwise (nothing is left behind by the check)."""
    if path is None:
        return
    try:  # a name too long for the file system: an OSError from the first look at it
        _check_out_dir_at(Path(path), flag)
    except OSError as exc:
        raise ScenarioError(f"{flag} {cut_text(str(path))} cannot be written "
                            f"({exc.strerror or exc}); expected a folder this user can write "
                            "in") from None


def _check_out_dir_at(path: Path, flag: str) -> None:
    import tempfile

    shown = cut_text(str(path))
    if path.exists() and not path.is_dir():
        raise ScenarioError(f"{flag} {shown} is a file; expected a folder (a new one, or one "
                            "to write into)")
    probe = path
    while not probe.exists():  # the nearest folder above that exists
        probe = probe.parent
    if not probe.is_dir():
        raise ScenarioError(f"{flag} {shown}: {cut_text(str(probe))} is a file, so no folder "
                            "can be made there; expected a folder path")
    try:
        tempfile.TemporaryDirectory(dir=probe, prefix=".laser_station_probe_").cleanup()
    except OSError as exc:
        raise ScenarioError(f"{flag} {shown} cannot be written ({exc.strerror or exc}); "
                            "expected a folder this user can write in") from None


def _csv_target(path, flag: str = "--csv"):
    """Open a temporary file beside ``path`` for its rows (renamed onto it once written, so
    that nothing half-written is left); a one-line ScenarioError if ``path`` cannot be one."""
    try:  # a name too long for the file system: an OSError from the first look at it
        return _csv_target_at(Path(path), flag)
    except OSError as exc:
        raise ScenarioError(f"{flag} {cut_text(str(path))} cannot be written "
                            f"({exc.strerror or exc}); expected a file path in a folder this "
                            "user can write in") from None


def _csv_target_at(path: Path, flag: str):
    import tempfile

    shown = cut_text(str(path))
    if path.is_dir():
        raise ScenarioError(f"{flag} {shown} is a folder; expected a file path")
    if path.exists() and not path.is_file():
        raise ScenarioError(f"{flag} {shown} is not a regular file (a device, a pipe); "
                            "expected a file path")
    above = path.parent
    while not above.exists():
        above = above.parent
    if not above.is_dir():
        raise ScenarioError(f"{flag} {shown}: {cut_text(str(above))} is a file, so the file "
                            "cannot be made there; expected a file path")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.",
                                           suffix=".part", delete=False, newline="")
    except OSError as exc:
        raise ScenarioError(f"{flag} {shown} cannot be written ({exc.strerror or exc}); "
                            "expected a file path in a folder this user can write in") from None


def _check_roles(scenario, roles) -> None:
    """``--replace``/``--external`` role names the scenario's graph has room for (a ROS name,
    or STATION/tracker, STATION/laser of its network); a one-line ScenarioError otherwise (a
    name such as ``../x`` would put the role's log outside the run's folder)."""
    from laser_station.ros import roles as graph
    from laser_station.ros.errors import RunError
    try:
        graph.expand_roles(scenario, list(roles))
    except RunError as exc:
        raise ScenarioError(str(exc)) from None


def _replace_commands(items) -> dict:
    """``--replace ROLE=COMMAND`` items as {role: command} (ScenarioError: exit 2)."""
    out = {}
    for item in items:
        role, sep, command = item.partition("=")
        if not sep or not role or not command.strip():
            raise ScenarioError(f"--replace {cut_text(item)!r}; expected ROLE=COMMAND")
        out[role] = command
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``laser-station``; returns the exit status."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    args = build_parser().parse_args(argv)
    try:
        if args.command not in ("simulate", "run", "sweep", "montecarlo"):  # let through there
            signal.pthread_sigmask(signal.SIG_UNBLOCK, HELD_SIGNALS)
        if args.command == "simulate":
            return _simulate(args)
        if args.command == "run":
            return _run(args)
        if args.command == "node":
            return _node(args)
        if args.command == "check-node":
            return _check_node(args)
        if args.command == "report":
            return _report(args)
        if args.command == "passes":
            return _passes(args)
        if args.command == "budget":
            return _budget(args)
        if args.command == "schema":
            return _schema(args)
        if args.command == "reproduce":
            return _reproduce(args)
        if args.command in ("sweep", "montecarlo"):
            return _study(args)
    except KeyboardInterrupt:  # Ctrl-C outside a run's own handling: one line, no traceback
        print("laser-station: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except ScenarioError as exc:
        _error(exc)
        return EXIT_USAGE
    return EXIT_USAGE


@contextlib.contextmanager
def _signals_held():
    """:data:`HELD_SIGNALS` held back (pending, not lost) while a command starts; the
    function yielded lets them through earlier (one that came meanwhile arrives then)."""
    def release():
        signal.pthread_sigmask(signal.SIG_UNBLOCK, HELD_SIGNALS)
    signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)
    try:
        yield release
    finally:
        release()


def _simulate(args) -> int:
    # Ctrl-C while the engine's modules import and its kernels load could break off inside
    # them: an extension's own code swallowed it (the run went on, exit 0) or left Python's
    # flag of an unhandled Ctrl-C set (it killed itself with SIGINT after saying
    # "interrupted"; both seen under load). Held back until the stepping starts, which
    # handles it (the results so far are written, exit 130).
    with _signals_held() as release:
        return _simulate_held(args, release)


def _simulate_held(args, release) -> int:
    from laser_station.app import output
    from laser_station.progress import PerigeeProgress
    from laser_station.sim import engine

    scenario = load_scenario(args.scenario, args.overrides)
    _check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
    out_dir = args.out or output.new_run_dir("runs", "reference" if args.reference
                                              else "simulate")
    try:
        # Every kernel loaded while the signals are held: a Ctrl-C inside numba's loading
        # was swallowed there (the run went on, exit 0) or killed the process by SIGINT.
        engine.warm_up()
        if args.reference:
            release()
            result = engine.simulate_reference(scenario)
        else:
            with PerigeeProgress(scenario, enabled=not args.quiet) as bar:
                release()
                result = engine.simulate(scenario, progress=bar.update)
    except engine.StepError as exc:
        _error(exc)
        return EXIT_FAILED
    paths = _write_results(result, out_dir)
    if paths is None:
        return EXIT_FAILED
    if not args.quiet:
        _print_result(result, paths.values())
        if args.reference and scenario.atmosphere.model == "nrlmsis":
            from datetime import date, timedelta

            from laser_station.physics.constants import JD_UNIX_EPOCH_day
            from laser_station.physics.frames import julian_date_from_iso
            jd = julian_date_from_iso(scenario.orbit.epoch_utc)
            day = date(1970, 1, 1) + timedelta(days=int((jd - JD_UNIX_EPOCH_day) // 1))
            print(f"note: NRLMSIS 2.1 is tabulated in the reference mode: its daily global mean "
                  f"on {day.isoformat()} (UTC) at that day's activity, without the diurnal, "
                  "latitudinal and day-to-day variation that simulate integrates "
                  "(docs/atmosphere.md)")
    return EXIT_INTERRUPTED if result.interrupted else EXIT_OK


def _study(args) -> int:
    # Held back while the study starts; a local study then takes them as a stop request
    # (studies.StopSignals) until its results are written: the runs not done are marked
    # interrupted, every worker ended, exit 130. A Dask study gets them as before.
    with _signals_held() as release:
        return _study_held(args, release)


def _study_held(args, release) -> int:
    from laser_station import studies as sweep
    from laser_station.app import output

    made = []  # the folders this study made (removed again if it is refused and they are empty)
    axes = dists = None
    try:
        if args.command == "montecarlo" and not 0 <= args.seed < 2**63:
            raise sweep.StudyError(f"--seed {cut_text(args.seed, 40)}; expected an integer "
                                   "0 <= N < 2**63")
        if args.command == "sweep":
            axes = [sweep.parse_grid(g) for g in args.grid]
            keys, runs = [a.key for a in axes], sweep.grid_runs(axes)
        else:
            dists = [sweep.parse_vary(v) for v in args.vary]
            keys, runs = [d.key for d in dists], sweep.sample_runs(dists, args.samples,
                                                                   args.seed)
        if args.workers is not None and not 1 <= args.workers <= 1024:
            raise sweep.StudyError(f"--workers {args.workers}; expected 1 <= N <= 1024")
        if args.replace and not args.graph:
            raise sweep.StudyError("--replace needs --graph (the in-process engine has no "
                                   "nodes to replace)")
        replace = _replace_commands(args.replace)
        if args.engine == "dask" and args.address is not None:
            sweep.check_dask_address(args.address)  # malformed: exit 2, before the scenario
        base = sweep.base_of(args.scenario, args.overrides)
        if replace:  # as `run` refuses them (every run would fail with it, said nowhere)
            _check_roles(load_scenario(base), replace)
        flag = "--grid" if args.command == "sweep" else "--vary"
        sweep.check_runs(base, runs, flag)
        _check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
        if args.out is None:
            made = [] if Path("runs").exists() else [Path("runs")]
            out_dir = output.new_run_dir("runs", args.command)
            made.append(out_dir)
        else:
            out_dir = Path(args.out)
            made = [d for d in (*reversed(out_dir.parents), out_dir) if not d.exists()]
            out_dir.mkdir(parents=True, exist_ok=True)
        jobs = sweep.jobs_of(base, runs, args.graph, out_dir, replace)
        workers = args.workers or (1 if args.graph else os.cpu_count() or 1)
        bar = None
        if not args.quiet and sys.stderr.isatty():
            from tqdm import tqdm
            bar = tqdm(total=len(jobs), unit="run", desc=args.command, file=sys.stderr)
        stop = sweep.StopSignals() if args.engine == "local" else contextlib.nullcontext()
        if args.engine != "local":
            release()
        with stop:
            t0 = time.perf_counter()
            try:
                outcomes = sweep.run_study(jobs, workers, args.engine, args.address,
                                           progress=(lambda done, total: bar.update(1))
                                           if bar else None)
            finally:
                if bar:
                    bar.close()
            wall_s = time.perf_counter() - t0
            try:
                return _study_written(args, sweep, out_dir, keys, runs, outcomes, jobs,
                                      workers, wall_s, base, axes, dists)
            except OSError as exc:  # a full disk: each file is whole or not there (app.files)
                _error(f"writing the study's results.csv, plots and study.json to "
                       f"{cut_text(str(out_dir))} failed ({exc.strerror or exc})")
                return EXIT_FAILED
    except BaseException as exc:
        for d in reversed(made):  # a refused study leaves no empty folder behind
            _remove_empty_tree(d)
        if not isinstance(exc, sweep.StudyError):
            raise
        _error(exc)
        return exc.exit_code


def _study_written(args, sweep, out_dir, keys, runs, outcomes, jobs, workers, wall_s, base,
                   axes, dists) -> int:
    """results.csv, the plots and study.json of a study's outcomes; its exit status."""
    from laser_station.app.files import replaced

    csv_path = sweep.write_results(out_dir / "results.csv", keys, runs, outcomes)
    stopped = [i for i, o in enumerate(outcomes) if o.get("interrupted")]
    failed = [i for i, o in enumerate(outcomes) if o["error"] and i not in stopped]
    title = f"{Path(args.scenario).name}" + (f" ({', '.join(args.overrides)})"
                                             if args.overrides else "")
    extra = {}
    if args.command == "sweep":
        plot = sweep.plot_sweep(out_dir / "sweep.png", axes, runs, outcomes, title)
        extra["grid"] = {a.key: list(a.values) for a in axes}
    else:
        plot = sweep.plot_montecarlo(out_dir / "montecarlo.png", dists, runs, outcomes, title)
        rows = sweep.percentiles(outcomes)
        sweep.write_percentiles(out_dir / "percentiles.csv", rows)
        extra.update(vary={d.key: [d.kind, *d.params] for d in dists}, samples=args.samples,
                     seed=args.seed, percentiles=rows)
    study = {"command": args.command, "scenario": str(args.scenario), "set": args.overrides,
             **extra, "runs": len(jobs), "failed": len(failed), "interrupted": len(stopped),
             "engine": args.engine, "workers": workers if args.engine == "local" else None,
             "graph": args.graph, "wall_time_s": wall_s, "base_scenario": base}
    with replaced(out_dir / "study.json") as part:
        part.write_text(json.dumps(study, indent=2) + "\n")
    if not args.quiet:
        where = f"{workers} workers" if args.engine == "local" else "dask"
        print(f"{len(jobs)} runs in {wall_s:.1f} s ({where}), {len(failed)} failed: "
              f"{csv_path}" + (f", {plot}" if plot else ""))
        if args.command == "sweep" and plot is None:
            print("(no plot for more than two varied keys: the table has every run)")
        for i in failed[:5]:
            print(f"  run {i} ({', '.join(sweep.overrides_of(runs[i]))}): "
                  f"{outcomes[i]['error']}", file=sys.stderr)
    elif failed and not stopped:  # quiet, yet a study that fails says why in its one line
        i = failed[0]
        _error(f"{len(failed)} of {len(jobs)} runs failed ({csv_path}'s error column); run "
               f"{i} ({', '.join(sweep.overrides_of(runs[i]))}): {outcomes[i]['error']}")
    if stopped:  # the last line: the study did not end by itself
        print(f"laser-station: interrupted: {len(jobs) - len(stopped)} of {len(jobs)} runs "
              f"done ({csv_path}: the others' error is '{sweep.INTERRUPTED}')",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_FAILED if failed else EXIT_OK


def _write_results(result, out_dir) -> dict | None:
    """``output.write_all``; None, its failure said in one line, if writing fails (a full
    disk, a folder made read-only meanwhile)."""
    from laser_station.app import output
    try:
        return output.write_all(result, out_dir)
    except OSError as exc:
        _error(f"writing the results to {cut_text(str(out_dir))} failed "
               f"({exc.strerror or exc})")
        return None


def _remove_empty_tree(path: Path) -> None:
    """Remove ``path`` if it and its sub-folders hold no file (a refused run's folder)."""
    if not path.is_dir() or any(p.is_file() or p.is_symlink() for p in path.rglob("*")):
        return
    for sub in sorted(path.rglob("*"), key=lambda p: -len(p.parts)):
        sub.rmdir()
    path.rmdir()


def _print_result(result, paths) -> None:
    summary = result.summary()
    summary.pop("scenario")
    summary.pop("engagement_intervals_s")
    print(json.dumps(summary, indent=2))
    print("wrote: " + ", ".join(str(p) for p in paths))
    _warn_figures(result)


def _warn_figures(result) -> None:
    """A result whose figures are not all the run's own says so on stderr (one line)."""
    if result.figures_note:
        print(f"laser-station: warning: {result.figures_note}", file=sys.stderr)
    if getattr(result, "series_stride", 1) > 1:
        print(f"laser-station: warning: timeseries.csv keeps one row in "
              f"{result.series_stride} only (its rows reached output.max_rows = "
              f"{result.scenario['output']['max_rows']}); the figures are the run's own",
              file=sys.stderr)


def _check_record(record: str | None) -> None:
    from laser_station.ros.roles import RECORD_MODES
    if record is not None and record not in RECORD_MODES:
        raise ScenarioError(f"--record {record!r}; expected one of {', '.join(RECORD_MODES)}")


def _run(args) -> int:
    # Ctrl-C, SIGTERM or SIGHUP while this process starts (rclpy's import, its init) would
    # break off inside them with a traceback, or an import error that blames the install:
    # held back until the orchestrator catches them (a stop request then), or until the end.
    with _signals_held():
        return _run_held(args)


def _run_held(args) -> int:
    from laser_station.app import output
    from laser_station.physics.constants import SECONDS_PER_DAY_s
    from laser_station.progress import PerigeeProgress
    from laser_station.ros import orchestrator
    from laser_station.ros.roles import BUILTIN_ROLES, STATION_ROLES

    scenario = load_scenario(args.scenario, args.overrides)
    _check_record(args.record)
    if args.record is not None and args.no_record:
        raise ScenarioError(f"--record {args.record} with --no-record; expected one of them")
    replace, extra = _replace_commands(args.replace), []
    if not 0.0 < args.connect_timeout <= SECONDS_PER_DAY_s:
        raise ScenarioError(f"--connect-timeout {args.connect_timeout:g}; expected "
                            f"0 < SECONDS <= {SECONDS_PER_DAY_s:g}")

    def is_force_role(role):  # neither built in nor a station's tracker or laser
        return (role not in BUILTIN_ROLES
                and role.rpartition("/")[2] not in STATION_ROLES)

    for role in [*replace, *args.external]:
        if is_force_role(role):
            extra.append(f"{role}/force")
    _check_roles(scenario, list(replace) + list(args.external))
    _check_domain_id(args.domain_id)
    _check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
    out_dir = args.out or output.new_run_dir("runs", "run")
    try:
        orchestrator.check_out_dir(out_dir)
    except orchestrator.RunError as exc:
        raise ScenarioError(str(exc)) from None
    try:
        with PerigeeProgress(scenario, enabled=not args.quiet) as bar:
            res = orchestrator.run(orchestrator.RunPlan(
                scenario, out_dir, domain_id=args.domain_id, record=not args.no_record,
                storage=args.storage, replace=replace, external=args.external,
                extra_force_topics=extra, record_mode=args.record, composed=args.composed,
                viz=not args.no_viz, connect_timeout_s=args.connect_timeout,
                progress=lambda t, hp_km, n: bar.update(t, hp_km * 1e3, n),
                announce=None if args.quiet else lambda d: bar.note(
                    f"laser-station: run on ROS_DOMAIN_ID={d}, folder "
                    f"{out_dir} (README: 'Listen to a running graph')")))
    except orchestrator.DomainTakenError as exc:  # refused before anything started
        if args.out is None:  # the folder made for it holds nothing, nor may its parent
            _remove_empty_tree(Path(out_dir))
            _remove_empty_tree(Path(out_dir).parent)
        _error(exc)
        return EXIT_USAGE
    except orchestrator.RunError as exc:  # no free id, a lock folder not ours
        _error(exc)
        return EXIT_FAILED
    if res.result is not None and not args.quiet:
        names = ("summary.json", "timeseries.csv", "altitude.png", "elevation.png",
                 "engagements.png", "groundtrack.png", "stations.png", "campaign.png", "beam.png",
                 "bag")
        _print_result(res.result, [res.out_dir / n for n in names if (res.out_dir / n).exists()])
    elif res.result is not None:
        _warn_figures(res.result)
    if res.error:  # the last line printed: what went wrong, not a summary that looks fine
        sys.stdout.flush()
        _error(res.error)
    return res.exit_code


def _report(args) -> int:
    from laser_station.ros import bag
    _check_out_dir(args.out)
    try:
        result = bag.result_from_bag(args.bag)
    except bag.BagError as exc:
        _error(exc)
        return EXIT_FAILED
    out_dir = args.out or args.bag.parent
    _check_out_dir(out_dir, "--out" if args.out else "the bag's folder")
    paths = _write_results(result, out_dir)
    if paths is None:
        return EXIT_FAILED
    if args.quiet:
        _warn_figures(result)
    else:
        _print_result(result, paths.values())
    return EXIT_OK


def _passes(args) -> int:
    from laser_station.app import passes

    scenario = load_scenario(args.scenario, args.overrides)
    part = None if args.csv is None else _csv_target(args.csv)
    try:
        try:
            prediction = passes.predict(scenario, days=args.days, station=args.station,
                                        propagator=args.propagator)
        except RuntimeError as exc:
            _error(exc)
            return EXIT_FAILED
        print(passes.format_table(prediction))
        if part is not None:
            part.close()
            try:
                passes.write_csv(prediction, part.name)
                _publish(Path(part.name), args.csv)
            except OSError as exc:  # a full disk: the file is not left half-written
                _error(f"--csv {cut_text(str(args.csv))}: writing failed "
                       f"({exc.strerror or exc}); nothing was written")
                return EXIT_FAILED
            part = None
            print(f"wrote: {args.csv}")
    finally:
        if part is not None:
            part.close()
            Path(part.name).unlink(missing_ok=True)
    return EXIT_OK


def _publish(part: Path, path) -> None:
    """Rename the written ``part`` onto ``path`` with the mode a new file would get."""
    path = Path(path)
    if path.exists():
        mode = path.stat().st_mode & 0o7777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(part, mode)
    os.replace(part, path)


def _reproduce(args) -> int:
    from laser_station import reproduce
    reproduce.reproduce(args.out, quick=args.quick, workers=max(1, args.workers),
                        grid=args.grid, write_figures=not args.no_figures)
    print(f"wrote: {args.out / 'REPORT.md'}, {args.out / 'results.json'}")
    return EXIT_OK


def _budget(args) -> int:
    from laser_station.app import budget

    scenario = load_scenario(args.scenario, args.overrides)
    check_pulsed_target(scenario)  # the budget is the pulsed laser's, whatever laser.model
    names = scenario.station_names()
    if args.station is not None and args.station not in names:
        raise ScenarioError(f"--station {cut_text(args.station, 60)!r}; expected one of the "
                            f"scenario's stations: {cut_text(', '.join(names), 160)}")
    if (args.range_km is None) != (args.elevation_deg is None):
        raise ScenarioError("--range-km and --elevation-deg go together (or neither: along "
                            "the first pass)")
    if args.range_km is not None:
        # At least a metre: at 1e-300 km the spot's area underflowed to 0 (ZeroDivisionError).
        if not (math.isfinite(args.range_km) and 1.0e-3 <= args.range_km <= 1.0e5):
            raise ScenarioError(f"--range-km {args.range_km!r}; expected 0 < value <= 1e5 km "
                                "(and at least 0.001 km)")
        if not (math.isfinite(args.elevation_deg) and 0.0 < args.elevation_deg <= 90.0):
            raise ScenarioError(f"--elevation-deg {args.elevation_deg!r}; expected "
                                "0 < value <= 90 deg")
        view = scenario.for_station(args.station or scenario.station_names()[0])
        rows = [budget.at(view, args.range_km * 1e3, math.radians(args.elevation_deg))]
        pass_info = None
    else:
        pass_info, rows = budget.along_first_pass(scenario, args.station)
    if args.json:
        best = max(rows, key=lambda r: r["delta_v_per_pulse_m_s"])
        out = dict(best)
        if pass_info is not None:
            out.update(station=pass_info["station"], pass_aos_s=pass_info["aos_s"],
                       pass_los_s=pass_info["los_s"], along_pass=rows)
        print(json.dumps(_json_safe(out), indent=2, allow_nan=False))
    else:
        if pass_info is not None:
            print(f"first pass over {pass_info['station']}: AOS {pass_info['aos_utc']}, "
                  f"max elevation {pass_info['max_elevation_deg']:.1f} deg")
        print(budget.format_table(rows))
    return EXIT_OK


def _json_safe(value):
    """``value`` with every non-finite float as None (JSON has no NaN or Infinity: a target
    that never melts has no time to melting)."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) or getattr(getattr(value, "dtype", None), "kind", "") == "f":
        x = float(value)  # a numpy float as well
        return x if math.isfinite(x) else None
    return value


def _schema(args) -> int:
    rows = list(schema_rows())
    if args.format == "markdown":
        print("| key | default | unit | allowed | meaning |")
        print("| --- | --- | --- | --- | --- |")
        for key, default, unit, allowed, doc in rows:
            print(f"| `{key}` | `{json.dumps(default)}` | {unit} | {allowed} | {doc} |")
    else:
        for key, default, unit, allowed, doc in rows:
            print(f"{key} = {json.dumps(default)}  [{unit or '-'}]  {doc}; {allowed}")
    return EXIT_OK


def _node(args) -> int:
    import os

    from laser_station.app import output
    from laser_station.ros import roles as graph
    from laser_station.ros.nodes.base import END_WITH_RUN_VAR, write_params_file
    from laser_station.ros.processes import node_env

    scenario = load_scenario(args.scenario, args.overrides)
    _check_record(args.record)
    roles = graph.graph_roles(scenario, record=True)
    if args.role not in roles:
        raise ScenarioError(f"role {args.role!r}; expected one of {', '.join(roles)}")
    domain_id = args.domain_id
    _check_domain_id(domain_id)
    env_id = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if domain_id is None and env_id:
        if not env_id.isdigit():
            raise ScenarioError(f"ROS_DOMAIN_ID {cut_text(env_id, 40)!r}; expected an integer "
                                f"0 <= N <= {MAX_DOMAIN_ID}")
        domain_id = int(env_id)
        _check_domain_id(domain_id, "ROS_DOMAIN_ID")
    if domain_id is None:
        raise ScenarioError("laser-station node needs the run's domain id: --domain-id N "
                            "(or ROS_DOMAIN_ID)")
    label = args.role.replace("/", ".")
    _check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
    out_dir = (args.out or output.new_run_dir("runs", f"node-{label}")).resolve()
    (out_dir / "logs").mkdir(parents=True, exist_ok=True)
    params_file = out_dir / "params.yaml"
    write_params_file(params_file, scenario, graph.params_for(
        scenario, out_dir, not args.no_record, args.storage, list(args.force_topic),
        args.record))
    env = node_env(domain_id, out_dir / "logs" / "ros", localhost=False)
    env["LASER_STATION_PARAMS"] = str(params_file)
    env[END_WITH_RUN_VAR] = "1"  # exit 0 once the run's propagator has left the graph
    cmd = graph.builtin_command(args.role, params_file)
    print(f"laser-station node {args.role}: ROS_DOMAIN_ID={domain_id}, parameters "
          f"{params_file}", file=sys.stderr, flush=True)
    os.execve(cmd[0], cmd, env)  # the node itself gets the signals; its status is ours


def _check_node(args) -> int:
    from laser_station.ros import checknode

    scenario = load_scenario(args.scenario, args.overrides)
    _check_domain_id(args.domain_id)
    if not (math.isfinite(args.timeout) and 0.0 < args.timeout <= 3600.0):
        raise ScenarioError(f"--timeout {args.timeout!r}; expected 0 < SECONDS <= 3600")
    return checknode.main(args.role, args.node_command, scenario, args.domain_id, args.timeout)


if __name__ == "__main__":
    sys.exit(main())
