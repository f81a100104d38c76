"""Writing a run's results: ``summary.json``, ``timeseries.csv``, ``trajectory.csv``,
``ephemeris.oem`` (``app.oem``), ``trajectory.czml`` (``app.czml``) and PNG plots."""

from __future__ import annotations

import csv
from datetime import datetime, timezone
import json
import math
import os
from pathlib import Path
import sys

import numpy as np

from laser_station.app.czml import samples_of, write_run_czml
from laser_station.app.files import replaced
from laser_station.app.oem import states_of, write_run_ephemeris
from laser_station.app.plots import (  # noqa: F401 - the plots' helpers, as before
    LONG_RUN_S,
    PLOTTERS,
    campaign_series,
    station_series,
    time_axis,
)
from laser_station.sim.result import SimResult

TIMESERIES_COLUMNS = (
    "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "a_km", "e",
    "perigee_altitude_km", "apogee_altitude_km", "elevation_deg", "range_km",
    "geometric_elevation_deg", "firing",
    "laser_force_N", "drag_force_N",
)


def new_run_dir(root: str | Path = "runs", label: str = "simulate") -> Path:
    """A new, empty folder ``root/<UTC time>-<label>`` (suffixed if it exists)."""
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    base = Path(root) / f"{stamp}-{label}"
    path, n = base, 1
    while path.exists():
        n += 1
        path = Path(f"{base}-{n}")
    path.mkdir(parents=True)
    return path


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_summary(result: SimResult, out_dir: Path) -> Path:
    """Write ``summary.json`` (NaN written as null)."""
    path = Path(out_dir) / "summary.json"
    summary = result.summary()
    for key, value in summary.items():
        if isinstance(value, float) and math.isnan(value):
            summary[key] = None
    text = json.dumps(summary, indent=2, default=_json_default) + "\n"
    with replaced(path) as part:
        part.write_text(text)
    return path


def write_timeseries(result: SimResult, out_dir: Path) -> Path | None:
    """Write ``timeseries.csv``, one row per step (nothing for a run without a time series)."""
    cols = result.timeseries
    if not cols:
        return None
    # TIMESERIES_COLUMNS for one station; per-station columns in a network.
    return _write_columns(cols, Path(out_dir) / "timeseries.csv")


def write_trajectory(result: SimResult, out_dir: Path) -> Path | None:
    """Write ``trajectory.csv``: the sampled trajectory (``SimResult.trajectory``, the dense
    output of ``sim.dense``), one row per sample; nothing for a run without one."""
    cols = result.trajectory
    if not cols:
        return None
    return _write_columns(cols, Path(out_dir) / "trajectory.csv")


def _write_columns(cols: dict, path: Path) -> Path:
    """``cols`` (equal-length columns, ``t_s`` among them) as a CSV at ``path``, a header row
    of their names, through :func:`~laser_station.app.files.replaced`."""
    n = len(cols["t_s"])
    with replaced(path) as part, part.open("w", newline="") as fh:
        w = csv.writer(fh)
        names = list(cols)
        w.writerow(names)
        # Integers as integers, everything else (flags included) as the shortest repr of its
        # float: str() of a Python float, which the csv module writes (C loops, not ours).
        w.writerows(zip(*(_column(cols[c], n) for c in names)))
    return path


def _column(values, n: int) -> list:
    a = np.asarray(values)
    if a.shape != (n,):
        raise ValueError(f"time series column of shape {a.shape}, expected ({n},)")
    return a.tolist() if a.dtype.kind in "iu" else a.astype(float).tolist()


def plot_jobs(result: SimResult) -> list[tuple[str, float]]:
    """The plots a run gets, as (its name in ``plots.PLOTTERS``, its cost in seconds
    measured on a year's campaign) in the order they are written: perigee/apogee altitude with
    engagements marked, elevation over time, the engagements, the ground track, the stations,
    the beam of a pulsed laser, and for a run over a day the campaign; none for a run without
    a step."""
    cols = result.timeseries
    if not cols or result.sim_steps == 0:  # a run that never stepped has nothing to draw
        return []
    jobs = [("altitude", 0.35), ("elevation", 0.55)]
    if result.engagement_intervals_s:
        jobs.append(("engagements", 0.65))
    jobs.append(("groundtrack", 0.75))
    if result.stations:
        jobs.append(("stations", 0.15))
    if any(c.startswith("temperature_K") for c in cols):
        jobs.append(("beam", 0.7))
    if result.final_t_s > LONG_RUN_S:
        jobs.append(("campaign", 0.2))
    return jobs


def write_plots(result: SimResult, out_dir: Path, only=None) -> list[Path]:
    """Write the PNG plots of :func:`plot_jobs` (those named in ``only``, if given)."""
    jobs = [name for name, _ in plot_jobs(result) if only is None or name in only]
    if not jobs:
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return [PLOTTERS[name](plt, result, out_dir) for name in jobs]


#: A time series of at least this many rows has its plots drawn by two processes (a fork,
#: where the machine has two cores or more): a year's campaign writes its outputs in about
#: half the wall time (bench/bench_campaign.py); a short run is not worth a fork.
PARALLEL_ROWS = 20000
#: The time series' cost in the units of :func:`plot_jobs` (measured with them).
_CSV_COST = 0.7


def planned_outputs(result: SimResult) -> list[str]:
    """The names of the files :func:`write_all` writes for ``result``, in its order (the
    keys of what it returns): a progress line says how many before they are written."""
    return (["summary"] + (["timeseries"] if result.timeseries else [])
            + (["trajectory"] if getattr(result, "trajectory", None) else [])
            + (["ephemeris"] if states_of(result) is not None else [])
            + (["czml"] if samples_of(result) is not None else [])
            + [name for name, _ in plot_jobs(result)])


def write_all(result: SimResult, out_dir: Path, parallel: bool | None = None) -> dict:
    """Write summary, time series, trajectory, ephemeris (``ephemeris.oem``), CZML
    (``trajectory.czml``) and plots; return {name: path}.

    ``parallel`` (None: :data:`PARALLEL_ROWS` decides): a forked child draws part of the
    plots while this process writes the time series and the rest; the files are the same
    either way (a test compares them byte for byte). A child that fails raises here.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"summary": write_summary(result, out_dir)}
    jobs = plot_jobs(result)
    if parallel is None:
        rows = len(result.timeseries["t_s"]) if result.timeseries else 0
        parallel = rows >= PARALLEL_ROWS and (os.cpu_count() or 1) > 1
    theirs = []
    if parallel and hasattr(os, "fork") and len(jobs) > 1:
        load = {"mine": _CSV_COST, "theirs": 0.0}  # greedy, the dearest plot first
        for name, cost in sorted(jobs, key=lambda job: -job[1]):
            who = min(load, key=load.get)
            load[who] += cost
            if who == "theirs":
                theirs.append(name)
    child = _fork_plots(result, out_dir, theirs) if theirs else None
    try:
        ts = write_timeseries(result, out_dir)
        traj = write_trajectory(result, out_dir)
        mine = write_plots(result, out_dir, only=[n for n, _ in jobs if n not in theirs])
    finally:
        failed = _join_plots(child) if child else None
    if failed:
        raise RuntimeError(f"the plot worker (plots {', '.join(theirs)}) failed: {failed}")
    if ts:
        paths["timeseries"] = ts
    if traj:
        paths["trajectory"] = traj
    oem = write_run_ephemeris(result, out_dir)  # ephemeris.oem: CCSDS OEM of the trajectory
    if oem:
        paths["ephemeris"] = oem
    czml = write_run_czml(result, out_dir)  # trajectory.czml: the samples for Cesium
    if czml:
        paths["czml"] = czml
    drawn = {p.stem: p for p in mine}
    drawn.update({name: out_dir / f"{name}.png" for name in theirs})
    for name, _ in jobs:
        paths[name] = drawn[name]
    return paths


def _fork_plots(result: SimResult, out_dir: Path, names) -> tuple[int, int]:
    """Fork a child that writes the plots ``names`` and exits; (its pid, the read end of the
    pipe that brings its error, if any)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401 - imported once, before the fork, for both

    read_fd, write_fd = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the child: the plots, then out without the parent's exit handlers
        os.close(read_fd)
        code = 0
        try:
            write_plots(result, out_dir, only=names)
        except BaseException as exc:  # noqa: BLE001 - reported to the parent
            os.write(write_fd, f"{type(exc).__name__}: {exc}"[:2000].encode())
            code = 1
        os._exit(code)
    os.close(write_fd)
    return pid, read_fd


def _join_plots(child) -> str | None:
    """Wait for the plot worker; its error (None if it succeeded)."""
    pid, read_fd = child
    with os.fdopen(read_fd, "rb") as fh:
        message = fh.read().decode(errors="replace")
    _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if code == 0:
        return None
    return message or f"exit status {code}"
