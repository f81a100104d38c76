"""Benchmark: the dense output (``sim.dense``) against the same run without it.

The case: a one-year campaign of the default debris with ``atmosphere.model=none`` and
``laser.coupling_N_per_W=1e-8`` (``--days``; the laser barely moves it, so it lives the year:
79,554 steps, 774 engagements). In one invocation, each the best of ``--repeats``:
``simulate`` with its time series and without samples (``output.sample_s=0``,
``output.pass_sample_s=0``), with the samples computed in one compiled call per step
(``TrajectorySampler.sample_step``: ``fast.sample_held`` / ``sample_held_los``), and with the
Python path it replaced (``sim.dense.COMPILED_SAMPLES = False``: ``TimeMaster.state_in_step``
and ``fast.look`` called per sample; ``--skip-old`` leaves it out). Wall and CPU seconds
(``time.process_time``: the machine is shared, and other jobs inflate the wall time), and
each sampled run's ratio to the run without samples. The steps and figures must be the same
in all three; the two sampled trajectories must have the same times and agree to 1 cm (the
compiled path integrates on from one sample to the next, the old one afresh from the step's
start: the same held equation). Target (``--check``): the compiled sampling adds at most 25 %
to the run's CPU time. Run: ``.venv/bin/python bench/bench_dense.py [--days N] [--repeats N]
[--skip-old] [--check]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from laser_station.scenario import load_scenario  # noqa: E402
from laser_station.sim import dense, engine  # noqa: E402
from laser_station.sim.result import Figures  # noqa: E402

DEFAULT = ROOT / "config" / "default.yaml"
NO_SAMPLES = ["output.sample_s=0", "output.pass_sample_s=0"]


def timed(s, compiled: bool, repeats: int):
    """(best wall s, best CPU s, result) of ``simulate(s)`` with the given sampling path."""
    dense.COMPILED_SAMPLES = compiled
    best_wall, best_cpu, res = float("inf"), float("inf"), None
    try:
        for _ in range(repeats):
            w0, c0 = time.perf_counter(), time.process_time()
            res = engine.simulate(s)
            best_cpu = min(best_cpu, time.process_time() - c0)
            best_wall = min(best_wall, time.perf_counter() - w0)
    finally:
        dense.COMPILED_SAMPLES = True
    return best_wall, best_cpu, res


def same_figures(a, b) -> bool:
    return all(getattr(a, f) == getattr(b, f) or (getattr(a, f) != getattr(a, f) and
                                                  getattr(b, f) != getattr(b, f))
               for f in Figures.__dataclass_fields__)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=float, default=365.25)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--skip-old", action="store_true", help="leave out the Python path")
    ap.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = ap.parse_args(argv)
    sets = ["atmosphere.model=none", "laser.coupling_N_per_W=1e-8",
            f"stop.max_duration_s={args.days * 86400.0:.0f}"]
    engine.warm_up()
    runs = {"no samples": timed(load_scenario(DEFAULT, sets + NO_SAMPLES), True, args.repeats),
            "samples, compiled (one call a step)": timed(load_scenario(DEFAULT, sets), True,
                                                          args.repeats)}
    if not args.skip_old:
        runs["samples, Python (a call a sample; before)"] = timed(
            load_scenario(DEFAULT, sets), False, max(1, args.repeats // 2))
    base_wall, base_cpu, base = runs["no samples"]
    print(f"campaign: {args.days:g} days, default debris, atmosphere none, Cm 1e-8 N/W: "
          f"{base.sim_steps} steps, {base.engagements} engagements")
    print(f"{'run':44s} {'wall s':>8s} {'cpu s':>8s} {'rows':>8s} {'cpu/none':>9s} "
          f"{'wall/none':>9s}")
    for label, (wall, cpu, res) in runs.items():
        rows = len(res.trajectory.get("t_s", ()))
        print(f"{label:44s} {wall:8.2f} {cpu:8.2f} {rows:8d} {cpu / base_cpu:9.3f} "
              f"{wall / base_wall:9.3f}")
    new = runs["samples, compiled (one call a step)"][2]
    ok = all(same_figures(base, r) and r.sim_steps == base.sim_steps for _, _, r in runs.values())
    print(f"steps and figures the same in every run: {ok}")
    if not args.skip_old:
        a, b = runs["samples, Python (a call a sample; before)"][2].trajectory, new.trajectory
        same_t = np.array_equal(a["t_s"], b["t_s"])
        dr = max(float(np.max(np.abs(a[k] - b[k]))) for k in ("x_m", "y_m", "z_m")) \
            if same_t else float("nan")
        print(f"compiled against Python samples: same times {same_t}, largest position "
              f"component difference {dr:.3g} m (target < 0.01 m)")
        ok = ok and same_t and dr < 0.01
    added = runs["samples, compiled (one call a step)"][1] / base_cpu - 1.0
    ok = ok and added <= 0.25
    print(f"the compiled samples add {100 * added:.1f} % CPU to the run (target <= 25 %): "
          f"{'met' if ok else 'MISSED'}")
    return 0 if ok or not args.check else 1


if __name__ == "__main__":
    sys.exit(main())
