"""`laser-station reproduce`: every quantitative result of the seed thesis, recomputed.

Two models are run side by side, and the thesis's own published numbers
(:mod:`laser_station.thesis.published`) are shown beside them, never used in a computation:
the thesis's reduced algorithm (:mod:`laser_station.thesis.algorithm`) and the physical
simulation (:func:`laser_station.sim.engine.simulate`, and for the continuous-thrust figures
:func:`laser_station.physics.analytic.anti_velocity_thrust_orbit`).

:func:`reproduce` writes ``OUT/REPORT.md`` (tables and PNG figures) and ``OUT/results.json``
(every number in the report). The package:

- :mod:`~laser_station.reproduce.cases`: the experiments' inputs and the two grids;
- :mod:`~laser_station.reproduce.compute`: the runs, the process pool, results.json;
- :mod:`~laser_station.reproduce.derived`: ratios, ranges and conditions the prose quotes;
- :mod:`~laser_station.reproduce.figures`: matplotlib;
- :mod:`~laser_station.reproduce.report` and :mod:`~laser_station.reproduce.prose`: the text,
  formatted (:mod:`~laser_station.reproduce.formatting`) from the results only.

Regenerate the committed reports with ``laser-station reproduce --out docs/reproduction`` and
``python -m laser_station.reproduce --grid reduced --out docs/reproduction/reduced``. Nothing in
here imports ROS.
"""

from __future__ import annotations

import logging
from pathlib import Path
import platform
import time

from laser_station.reproduce import compute, derived, figures, report
from laser_station.thesis.published import PUBLISHED

log = logging.getLogger("laser_station.reproduce")


def reproduce(out_dir: str | Path, quick: bool = False, workers: int = 2,
              progress: bool = True, grid: str = "full", write_figures: bool = True) -> dict:
    """Compute everything and write ``out_dir/REPORT.md``, ``results.json`` and the figures.

    Parameters
    ----------
    out_dir : path
        Created if missing.
    quick : bool
        Fig 3.4, Tables 4.2 and 4.3 and the drag-only lifetime only.
    workers : int
        Worker processes for the engine runs (1: in this process).
    progress : bool
        Progress bars on a terminal.
    grid : {"full", "reduced"}
        The thesis's sweeps, or a subset of the costly ones (:data:`cases.REDUCED`).
    write_figures : bool
        Draw the PNGs (the report links them either way).

    Returns
    -------
    dict
        The results, as written to results.json.
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    R = compute.compute(quick, workers, progress, grid)
    R["derived"] = derived.derive(R)
    R["workers"] = workers
    R["platform"] = {"machine": platform.machine(), "python": platform.python_version()}
    R["figures"] = (compute.timed("figures", figures.write_figures, R, out_dir)
                    if write_figures else [])
    R["wall_time_s"] = time.perf_counter() - t0
    R["published"] = PUBLISHED
    report.write_report(R, out_dir)
    compute.write_results(R, out_dir)
    log.info("reproduce: wrote %s and %s (%.0f s)", out_dir / "REPORT.md",
             out_dir / "results.json", time.perf_counter() - t0)
    return R
