"""The ``laser-station`` command line: one entry point, one subcommand per job.

This module parses the command line (one ``_add_*`` function per subcommand), holds back the
stop signals while a command starts and calls the command's body in ``laser_station/commands/``.
"""

from __future__ import annotations

import signal
import sys

#: The signals that stop a command (Ctrl-C, ``kill``, a closed terminal).
HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: This process is the command (``laser-station``, ``python -m laser_station.cli``): the stop
#: signals are held back from here, before any other import (numpy, numba and rclpy broke off
#: inside theirs: a traceback, a Ctrl-C swallowed, or Python's flag of an unhandled Ctrl-C left
#: set, exit -2 after "interrupted"; on a loaded machine a Ctrl-C 0.25 s in still came during
#: the standard library's ``import logging`` below), until :func:`main` lets them through where
#: the command handles them. Before this line only Python's own start-up runs (its ``site``,
#: the ROS wheels' bootstrap): a Ctrl-C there is Python's own KeyboardInterrupt. A program that
#: imports this module is left as it is.
if sys.argv[0].rpartition("/")[2] in ("laser-station", "cli.py"):
    signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)

# After the signals are held (E402):
import argparse  # noqa: E402
import contextlib  # noqa: E402
import logging  # noqa: E402
from pathlib import Path  # noqa: E402

from laser_station.commands import common, graph, simulate, study, tables  # noqa: E402
from laser_station.commands.common import (  # noqa: E402
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
)
from laser_station.scenario import ScenarioError  # noqa: E402

#: ``main`` returns one of the ``EXIT_*`` statuses.
__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_USAGE", "HELD_SIGNALS",
           "build_parser", "main"]

log = logging.getLogger("laser_station")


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

    for add in (_add_simulate, _add_run, _add_node, _add_check_node, _add_passes,
                _add_report, _add_budget, _add_studies, _add_schema, _add_reproduce):
        add(sub)
    return parser


def _add_simulate(sub) -> None:
    """``simulate``: the lockstep engine in one process."""
    p = sub.add_parser("simulate", help="run the lockstep simulation in one process",
                       description="Step the tracker, laser controller, drag model and "
                       "propagator in one process until the perigee target or the time limit; "
                       "write summary.json, timeseries.csv and plots.")
    _add_scenario_args(p)
    p.add_argument("--reference", action="store_true",
                   help="continuous reference mode (adaptive DOP853, every force inside, "
                   "located firing events); the same files as a stepping run")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary print")


def _add_run(sub) -> None:
    """``run``: the ROS 2 node graph."""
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


def _add_node(sub) -> None:
    """``node``: one built-in node of a run spread over hosts."""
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


def _add_check_node(sub) -> None:
    """``check-node``: a node against the topic contract."""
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


def _add_passes(sub) -> None:
    """``passes``: the predicted passes over each station."""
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


def _add_report(sub) -> None:
    """``report``: the results from a recorded bag."""
    p = sub.add_parser("report", help="summary, time series and plots from a recorded bag",
                       description="Read a run's bag (MCAP or sqlite3, also one cut short by "
                       "a crash: read up to its cut, and said so) and write summary.json, "
                       "timeseries.csv and the plots, as the run did; print the summary.")
    p.add_argument("bag", type=Path, help="the bag folder (OUT/bag of a run)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: the "
                   "bag's parent)")
    p.add_argument("--quiet", action="store_true",
                   help="no summary print (warnings and errors still on stderr)")


def _add_budget(sub) -> None:
    """``budget``: the pulsed laser's link budget."""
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


def _add_studies(sub) -> None:
    """``sweep`` and ``montecarlo``: the studies."""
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


def _add_schema(sub) -> None:
    """``schema``: every scenario key."""
    p = sub.add_parser("schema", help="list every scenario key with its default, unit and range")
    p.add_argument("--format", choices=("text", "markdown"), default="text")


def _add_reproduce(sub) -> None:
    """``reproduce``: the thesis's results."""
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
            return graph.node(args)
        if args.command == "check-node":
            return graph.check_node(args)
        if args.command == "report":
            return graph.report(args)
        if args.command == "passes":
            return tables.passes(args)
        if args.command == "budget":
            return tables.budget(args)
        if args.command == "schema":
            return tables.schema(args)
        if args.command == "reproduce":
            return simulate.reproduce(args)
        if args.command in ("sweep", "montecarlo"):
            return _study(args)
    except KeyboardInterrupt:  # Ctrl-C outside a run's own handling: one line, no traceback
        print("laser-station: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except ScenarioError as exc:
        common.error(exc)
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
        return simulate.simulate(args, release)


def _study(args) -> int:
    # Held back while the study starts; a local study then takes them as a stop request
    # (studies.StopSignals) until its results are written: the runs not done are marked
    # interrupted, every worker ended, exit 130. A Dask study gets them as before.
    with _signals_held() as release:
        return study.study(args, release)


def _run(args) -> int:
    # Ctrl-C, SIGTERM or SIGHUP while this process starts (rclpy's import, its init) would
    # break off inside them with a traceback, or an import error that blames the install:
    # held back until the orchestrator catches them (a stop request then), or until the end.
    with _signals_held():
        return graph.run(args)


if __name__ == "__main__":
    sys.exit(main())
