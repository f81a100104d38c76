"""The studies' commands, ``sweep`` and ``montecarlo``: parse and check the varied keys, run
the study (``laser_station.studies``) and write results.csv, the plots and study.json."""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
import sys
import time

from laser_station.app.files import replaced
from laser_station.commands import common
from laser_station.scenario import cut_text, load_scenario


def study(args, release) -> int:
    """``laser-station sweep`` or ``montecarlo``; the exit status. ``release()`` lets the
    held stop signals through (a Dask study's; a local one's go to ``studies.StopSignals``)."""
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
        replace = common.replace_commands(args.replace)
        if args.engine == "dask" and args.address is not None:
            sweep.check_dask_address(args.address)  # malformed: exit 2, before the scenario
        base = sweep.base_of(args.scenario, args.overrides)
        if replace:  # as `run` refuses them (every run would fail with it, said nowhere)
            common.check_roles(load_scenario(base), replace)
        flag = "--grid" if args.command == "sweep" else "--vary"
        sweep.check_runs(base, runs, flag)
        common.check_out_dir(args.out or Path("runs"),
                             "--out" if args.out else "the output folder")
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
                common.error(f"writing the study's results.csv, plots and study.json to "
                             f"{cut_text(str(out_dir))} failed ({exc.strerror or exc})")
                return common.EXIT_FAILED
    except BaseException as exc:
        for d in reversed(made):  # a refused study leaves no empty folder behind
            common.remove_empty_tree(d)
        if not isinstance(exc, sweep.StudyError):
            raise
        common.error(exc)
        return exc.exit_code


def _study_written(args, sweep, out_dir, keys, runs, outcomes, jobs, workers, wall_s, base,
                   axes, dists) -> int:
    """results.csv, the plots and study.json of a study's outcomes; its exit status."""
    csv_path = sweep.write_results(out_dir / "results.csv", keys, runs, outcomes)
    stopped = [i for i, o in enumerate(outcomes) if o.get("interrupted")]
    failed = [i for i, o in enumerate(outcomes) if o["error"] and i not in stopped]
    from laser_station.app.study_plots import study_title
    title = study_title(args.scenario, args.command, keys, len(runs), args.overrides,
                        name=base["output"]["name"])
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
        common.error(f"{len(failed)} of {len(jobs)} runs failed ({csv_path}'s error column); run "
                     f"{i} ({', '.join(sweep.overrides_of(runs[i]))}): {outcomes[i]['error']}")
    if stopped:  # the last line: the study did not end by itself
        print(f"laser-station: interrupted: {len(jobs) - len(stopped)} of {len(jobs)} runs "
              f"done ({csv_path}: the others' error is '{sweep.INTERRUPTED}')",
              file=sys.stderr)
        return common.EXIT_INTERRUPTED
    return common.EXIT_FAILED if failed else common.EXIT_OK

