"""Benchmark: a campaign of a year (issue 11), the events step policy against the fixed one.

The issue's case: the default debris raised to 600 km with ``laser.intensity_W_m2=500``, one
year (``--days``). In one invocation: the reference mode (accuracy), ``simulate`` with the
``events`` policy including its outputs (summary, series, plots) and without, and the
``fixed`` policy (the stepping before issue 11; ``--skip-fixed`` leaves it out, it takes
minutes). Targets: events at most 1/10 of fixed's steps, final perigee within 100 m of the
reference and equal engagements, ``simulate`` with outputs under 10 s, in this process and
as a fresh ``laser-station simulate`` command.
Run: ``.venv/bin/python bench/bench_campaign.py [--days N] [--skip-fixed] [--check]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from laser_station.app import output  # noqa: E402
from laser_station.scenario import load_scenario  # noqa: E402
from laser_station.sim import engine  # noqa: E402

DEFAULT = ROOT / "config" / "default.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=float, default=365.0)
    ap.add_argument("--skip-fixed", action="store_true")
    ap.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = ap.parse_args(argv)
    sets = ["orbit.altitude_km=600", "laser.intensity_W_m2=500",
            f"stop.max_duration_s={args.days * 86400.0:.0f}"]
    engine.simulate(load_scenario(DEFAULT), record=False)  # compile / load the kernels
    t0 = time.perf_counter()
    ref = engine.simulate_reference(load_scenario(DEFAULT, sets))
    ref_s = time.perf_counter() - t0
    s = load_scenario(DEFAULT, sets)
    t0 = time.perf_counter()
    ev = engine.simulate(s, record=True)
    with tempfile.TemporaryDirectory() as out:
        output.write_all(ev, Path(out))
        csv_mb = (Path(out) / "timeseries.csv").stat().st_size / 1e6
    with_out_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    engine.simulate(s, record=False)
    bare_s = time.perf_counter() - t0
    dhp_m = (ev.final_perigee_altitude_km - ref.final_perigee_altitude_km) * 1e3
    print(f"campaign: {args.days:g} days at 600 km, 500 W/m^2; reference {ref_s:.1f} s, "
          f"{ref.engagements} engagements, final perigee {ref.final_perigee_altitude_km:.4f} km")
    print(f"events: {ev.sim_steps} steps, {ev.engagements} engagements, perigee "
          f"{dhp_m:+.1f} m from the reference; simulate {bare_s:.2f} s, with outputs "
          f"{with_out_s:.2f} s (timeseries.csv {csv_mb:.0f} MB)")
    # What a user runs: the command line in a fresh process (imports, the compiled kernels
    # loaded from their cache, the scenario, the run, every output).
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "laser_station.cli", "simulate", str(DEFAULT), "--quiet",
               "--out", out] + [a for kv in sets for a in ("--set", kv)]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
        cli_s = time.perf_counter() - t0
    print(f"command line: laser-station simulate ... --quiet {cli_s:.2f} s wall (a fresh "
          f"process, outputs included)")
    ok = (ev.engagements == ref.engagements and abs(dhp_m) <= 100.0 and with_out_s < 10.0
          and cli_s < 10.0)
    if not args.skip_fixed:
        t0 = time.perf_counter()
        fx = engine.simulate(load_scenario(DEFAULT, sets + ["integrator.policy=fixed"]),
                             record=False)
        fixed_s = time.perf_counter() - t0
        fdhp = (fx.final_perigee_altitude_km - ref.final_perigee_altitude_km) * 1e3
        print(f"fixed: {fx.sim_steps} steps, {fx.engagements} engagements, perigee "
              f"{fdhp:+.1f} m from the reference; simulate {fixed_s:.1f} s")
        print(f"steps fixed / events: {fx.sim_steps / ev.sim_steps:.1f}x; wall "
              f"{fixed_s / bare_s:.1f}x")
        ok = ok and ev.sim_steps * 10 <= fx.sim_steps
    print(f"targets: <= 1/10 of fixed's steps, within 100 m, equal engagements, simulate "
          f"with outputs under 10 s (in process and on the command line) -> "
          f"{'met' if ok else 'MISSED'}")
    return 1 if args.check and not ok else 0


if __name__ == "__main__":
    sys.exit(main())
