"""Benchmark: the in-process stepping engine on the default scenario.

Targets: the stepping engine finishes the default scenario within 2 s on this machine (issue
2); with ``laser.model: pulsed`` and ``atmosphere.model: nrlmsis`` a step costs under 3x a step
of the intensity + table run, measured in the same invocation (issue 10).
Baseline measured in the same invocation: a bare loop of the same number of per-step propagator
calls (``fast.propagate_held``) with no tracker, laser or drag work, i.e. the floor that the
node-role logic adds to. Run: ``.venv/bin/python bench/bench_engine.py [--check]``.
"""

import argparse
from pathlib import Path
import sys
import time

import numpy as np

from laser_station.physics import fast
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[1]


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = ap.parse_args(argv)

    s = load_scenario(ROOT / "config" / "default.yaml")
    t0 = time.perf_counter()
    first = engine.simulate(s, record=False)  # includes numba cache load / compile
    cold_s = time.perf_counter() - t0
    wall_s, res = best_of(lambda: engine.simulate(s, record=True), args.repeats)
    wall_norec_s, _ = best_of(lambda: engine.simulate(s, record=False), args.repeats)

    model = assembly.force_model(s)
    y0 = assembly.initial_state(s)
    a = np.zeros(3)
    steps = res.sim_steps

    def bare():
        y = y0
        for _ in range(steps):
            y = fast.propagate_held(y, 10.0, a, model)
        return y

    bare_s, _ = best_of(bare, args.repeats)
    ref_s, ref = best_of(lambda: engine.simulate_reference(s, record=False),
                         max(1, args.repeats // 2))

    print(f"default scenario: {steps} steps, de-orbit {res.deorbit_time_s / 3600:.4f} h, "
          f"{res.engagements} engagement(s)")
    print(f"{'run':44s} {'wall (s)':>10s} {'us/step':>10s}")
    print(f"{'stepping engine, first call (cold)':44s} {cold_s:10.3f}")
    print(f"{'stepping engine, with time series (best)':44s} {wall_s:10.3f} "
          f"{wall_s / steps * 1e6:10.1f}")
    print(f"{'stepping engine, no time series (best)':44s} {wall_norec_s:10.3f} "
          f"{wall_norec_s / steps * 1e6:10.1f}")
    print(f"{'baseline: bare propagate_held loop':44s} {bare_s:10.3f} "
          f"{bare_s / steps * 1e6:10.1f}")
    print(f"{'reference mode (continuous DOP853)':44s} {ref_s:10.3f}")
    print(f"engine / bare-propagator ratio: {wall_s / bare_s:.1f}x "
          f"(the per-step cost of tracker + laser + drag + recording)")
    print(f"stepping vs reference de-orbit time: "
          f"{(res.deorbit_time_s / ref.deorbit_time_s - 1) * 100:+.4f} %")
    # NRLMSIS 2.1 drag (pymsis, Python per step) and the pulsed laser against the intensity
    # model and the table, per step (their runs take different numbers of steps), same process.
    msis_keys = ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150",
                 "atmosphere.f107a_sfu=150", "atmosphere.ap=15"]
    per_table = wall_norec_s / steps
    print(f"{'intensity + table is the baseline':44s} {'':10s} {per_table * 1e6:10.1f}")
    ratios = {}
    for label, extra in [("nrlmsis drag", msis_keys),
                         ("pulsed laser", ["laser.model=pulsed"]),
                         ("pulsed + nrlmsis", ["laser.model=pulsed"] + msis_keys),
                         ("pulsed 1 kJ + nrlmsis (4 h, longer)",
                          ["laser.model=pulsed", "laser.pulse_energy_J=1000"] + msis_keys)]:
        other = load_scenario(ROOT / "config" / "default.yaml", extra)
        engine.simulate(other, record=False)  # pymsis's first call loads its parameter file
        o_s, o_res = best_of(lambda sc=other: engine.simulate(sc, record=False), args.repeats)
        per = o_s / o_res.sim_steps
        ratios[label] = per / per_table
        print(f"{'stepping engine, ' + label:44s} {o_s:10.3f} {per * 1e6:10.1f}  "
              f"{per / per_table:5.2f}x  ({o_res.sim_steps} steps, de-orbit "
              f"{o_res.deorbit_time_s / 3600:.3f} h)")
    worst = max(ratios["pulsed + nrlmsis"], ratios["pulsed 1 kJ + nrlmsis (4 h, longer)"])
    ok = wall_s <= 2.0 and first.deorbited and worst < 3.0
    print(f"targets: default scenario within 2 s; pulsed + nrlmsis per step under 3x the "
          f"intensity + table run (issue 10): {worst:.2f}x -> {'met' if ok else 'MISSED'}")
    return 0 if ok or not args.check else 1


if __name__ == "__main__":
    sys.exit(main())
