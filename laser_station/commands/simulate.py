"""The in-process commands: ``simulate`` (the lockstep engine, or the continuous reference
mode) and ``reproduce`` (the thesis's results)."""

from __future__ import annotations

from pathlib import Path

from laser_station.commands import common
from laser_station.scenario import load_scenario


def simulate(args, release) -> int:
    """``laser-station simulate``; the exit status. ``release()`` lets the held stop signals
    through, once the kernels are loaded and the stepping (which handles them) starts."""
    from laser_station.app import output
    from laser_station.progress import PerigeeProgress
    from laser_station.sim import engine

    scenario = load_scenario(args.scenario, args.overrides)
    common.check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
    out_dir = args.out or output.new_run_dir("runs", "reference" if args.reference
                                              else "simulate")
    try:
        # Every kernel loaded while the signals are held: a Ctrl-C inside numba's loading
        # was swallowed there (the run went on, exit 0) or killed the process by SIGINT.
        engine.warm_up()
        if args.reference:
            release()
            result = engine.simulate_reference(scenario)
            paths = common.write_results(result, out_dir)
        else:
            with PerigeeProgress(scenario, enabled=not args.quiet) as bar:
                release()
                result = engine.simulate(scenario, progress=bar.update)
                bar.finish(result, result.interrupted)
                bar.phase(f"writing outputs ({len(output.planned_outputs(result))} files)")
                paths = common.write_results(result, out_dir)
    except engine.StepError as exc:
        common.error(exc)
        return common.EXIT_FAILED
    if paths is None:
        return common.EXIT_FAILED
    if not args.quiet:
        common.print_result(result, paths.values())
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
    return common.EXIT_INTERRUPTED if result.interrupted else common.EXIT_OK


def reproduce(args) -> int:
    """``laser-station reproduce``: REPORT.md and results.json under ``args.out``."""
    from laser_station import reproduce
    reproduce.reproduce(args.out, quick=args.quick, workers=max(1, args.workers),
                        grid=args.grid, write_figures=not args.no_figures)
    print(f"wrote: {args.out / 'REPORT.md'}, {args.out / 'results.json'}")
    return common.EXIT_OK

