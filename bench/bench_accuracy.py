"""Benchmark: the stepping engine against the reference mode on random scenarios (issue 11).

Each case draws an orbit (circular or mildly eccentric, 250-700 km), a station under its ground
track, Cm, epsilon, J2 on or off, from a seeded generator; case 0 is the issue's ill-conditioned
one (no J2, Cm = 5 dyne/W on the default scenario, where a step that cannot land on the
engagement's start cost 20 %). Both the ``events`` and the ``fixed`` step policies are run
against the reference (continuous DOP853, located events) in the same invocation.

The cases, their reference figures and tolerances are the data file
``test/data/engine_cases.yaml`` (its header has the rule), which the test suite reads too
(test/reference/test_accuracy_suite.py runs the cases marked ``suite``); this bench runs them
all with both policies against the reference mode run afresh. ``--write-cases N`` draws N
cases with :func:`draw_cases` (the seeded generator the file's cases came from) and writes the
file anew with the reference mode's figures of today.

Targets: with ``events``, the de-orbit time within the file's ``deorbit_rtol`` (0.1 %) of the
reference (the final perigee within ``perigee_atol_m``, 100 m, where the run does not de-orbit)
and equal engagement counts, in every case.
Run: ``.venv/bin/python bench/bench_accuracy.py [--cases N] [--check]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from laser_station.scenario import load_scenario  # noqa: E402
from laser_station.sim import engine  # noqa: E402

DEFAULT = ROOT / "config" / "default.yaml"
CASES_FILE = ROOT / "test" / "data" / "engine_cases.yaml"
# The targets a new file is written with (the file's own are the ones checked).
DEORBIT_RTOL = 1e-3
PERIGEE_ATOL_m = 100.0
REPRODUCE = {"deorbit_rtol": 1e-7, "perigee_atol_m": 1e-3}  # see the file's header
SUITE = (0, 1, 3, 7)  # the cases the test suite runs (case 0 the ill-conditioned one)


def load_cases(path: Path = CASES_FILE) -> list[dict]:
    """The verification cases of the data file (its header describes the fields)."""
    return yaml.safe_load(path.read_text())["cases"]


def draw_cases(n: int, seed: int = 11) -> list[tuple[str, list[str]]]:
    """``n`` (name, --set overrides) cases drawn at random; case 0 is the ill-conditioned one
    (the generator of the data file's cases)."""
    out = [("ill-conditioned: no J2, 5 dyne/W", ["gravity.j2=false",
                                                 "laser.coupling_N_per_W=5e-5"])]
    rng = np.random.default_rng(seed)
    while len(out) < n:
        k = len(out)
        inc = float(rng.uniform(35.0, 98.0))
        alt = float(rng.uniform(250.0, 700.0))
        sets = [f"orbit.inclination_deg={inc:.3f}",
                f"orbit.raan_deg={rng.uniform(0.0, 360.0):.3f}",
                f"orbit.true_anomaly_deg={rng.uniform(0.0, 360.0):.3f}",
                f"station.latitude_deg={rng.uniform(-0.9, 0.9) * min(inc, 180.0 - inc):.3f}",
                f"station.longitude_deg={rng.uniform(-180.0, 180.0):.3f}",
                f"laser.min_elevation_deg={rng.uniform(10.0, 40.0):.2f}",
                f"laser.coupling_N_per_W={10 ** rng.uniform(-6.0, -4.3):.3e}",
                f"gravity.j2={'true' if rng.random() < 0.7 else 'false'}",
                "stop.max_duration_s=172800"]
        if rng.random() < 0.3:  # mildly eccentric: elements instead of a circular start
            e = float(rng.uniform(0.001, 0.03))
            sets += ["orbit.altitude_km=null",
                     f"orbit.semi_major_axis_km={6378.137 + alt + 50.0:.3f}",
                     f"orbit.eccentricity={e:.4f}",
                     f"orbit.arg_perigee_deg={rng.uniform(0.0, 360.0):.2f}"]
        else:
            sets.append(f"orbit.altitude_km={alt:.3f}")
        out.append((f"case {k}: {alt:.0f} km, i {inc:.0f} deg", sets))
    return out


def compare(case: dict, policy: str = "events") -> dict:
    """The stepping engine with ``policy`` beside the reference mode run afresh on one case of
    the data file, by the file's rule and tolerances."""
    sets, tol = case["overrides"], case["tolerance"]
    s = load_scenario(DEFAULT, sets + [f"integrator.policy={policy}"])
    t0 = time.perf_counter()
    step = engine.simulate(s, record=False)
    wall = time.perf_counter() - t0
    ref = engine.simulate_reference(load_scenario(DEFAULT, sets))
    out = {"steps": step.sim_steps, "wall_s": wall, "deorbited": step.deorbited,
           "ref_deorbited": ref.deorbited, "engagements": step.engagements,
           "ref_engagements": ref.engagements}
    if step.deorbited and ref.deorbited:
        out["deorbit_rel"] = step.deorbit_time_s / ref.deorbit_time_s - 1.0
    out["perigee_m"] = (step.final_perigee_altitude_km - ref.final_perigee_altitude_km) * 1e3
    out["ok"] = (step.deorbited == ref.deorbited and step.engagements == ref.engagements
                 and (abs(out["deorbit_rel"]) <= tol["deorbit_rtol"] if step.deorbited
                      else abs(out["perigee_m"]) <= tol["perigee_atol_m"]))
    return out


_HEADER = """\
# Engine verification cases: the stepping engine (integrator.policy events) against the
# reference mode (continuous DOP853 with located events, engine.simulate_reference), read by
# test/reference/test_accuracy_suite.py (the cases with suite: true) and bench/bench_accuracy.py
# (all of them), as python-sgp4 drives its checks from one official file.
#
# Each case: name; overrides (--set of config/default.yaml); suite (the test suite runs it);
# reference: the reference mode's figures (deorbited, deorbit_time_s or null, the final
# perigee altitude in km, engagements); tolerance: the rule a run of the stepping engine meets,
# against the reference: the same deorbited and engagements, and the de-orbit time within
# deorbit_rtol (relative) of the reference's or, without a de-orbit, the final perigee within
# perigee_atol_m (m); source: where the reference figures come from.
#
# reproduce: how closely the reference mode run afresh gives each case's reference figures
# (the test suite checks it): its de-orbit time within deorbit_rtol, or, without a de-orbit,
# its final perigee within perigee_atol_m. Measured: changing the debris mass by 1e-12
# (relative; last bits, as another CPU's libm would) moved the suite cases' reference de-orbit
# times by at most 1.5e-10 and their final perigees by at most 2.4e-7 m; the bounds are 600
# and 4000 times that.
#
# The overrides were drawn by bench/bench_accuracy.py's draw_cases (seed 11; case 0 the
# ill-conditioned one of issue 11: no J2, Cm = 5 dyne/W, where a step that could not land on
# the engagement's start cost 20 %). Written by bench/bench_accuracy.py --write-cases.
"""


def write_cases(n: int, path: Path = CASES_FILE) -> None:
    """Draw ``n`` cases and write the data file with the reference mode's figures of today."""
    import subprocess
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip() or "unknown"
    out = []
    for k, (name, sets) in enumerate(draw_cases(n)):
        ref = engine.simulate_reference(load_scenario(DEFAULT, sets))
        out.append({
            "name": name, "overrides": sets, "suite": k in SUITE,
            "reference": {"deorbited": bool(ref.deorbited),
                          "deorbit_time_s": (float(ref.deorbit_time_s) if ref.deorbited
                                             else None),
                          "final_perigee_altitude_km": float(ref.final_perigee_altitude_km),
                          "engagements": int(ref.engagements)},
            "tolerance": {"deorbit_rtol": DEORBIT_RTOL, "perigee_atol_m": PERIGEE_ATOL_m},
            "source": f"laser_station reference mode (engine.simulate_reference, DOP853 rtol "
                      f"1e-10, located events) at commit {commit}, {time.strftime('%Y-%m-%d')}"})
        print(f"{name}: {out[-1]['reference']}", flush=True)
    path.write_text(_HEADER + yaml.safe_dump({"reproduce": REPRODUCE, "cases": out},
                                             sort_keys=False, width=99))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=None, help="the file's first N (all)")
    ap.add_argument("--check", action="store_true", help="exit 1 if a case misses")
    ap.add_argument("--write-cases", type=int, metavar="N",
                    help=f"draw N cases and write {CASES_FILE.relative_to(ROOT)} anew")
    args = ap.parse_args(argv)
    engine.simulate(load_scenario(DEFAULT), record=False)  # compile / load the kernels
    if args.write_cases:
        write_cases(args.write_cases)
        return 0
    cases = load_cases()[:args.cases]
    bad = 0
    totals = {"events": 0, "fixed": 0}
    print(f"{'case':34s} {'policy':6s} {'steps':>7s} {'de-orbit err':>12s} {'perigee m':>10s} "
          f"{'eng':>7s}  ok")
    for case in cases:
        name = case["name"]
        for policy in ("events", "fixed"):
            r = compare(case, policy)
            totals[policy] += r["steps"]
            err = f"{r['deorbit_rel'] * 100:+.4f} %" if "deorbit_rel" in r else "-"
            print(f"{name:34s} {policy:6s} {r['steps']:7d} {err:>12s} {r['perigee_m']:10.1f} "
                  f"{r['engagements']:3d}/{r['ref_engagements']:<3d}  "
                  f"{'yes' if r['ok'] else 'NO'}")
            if policy == "events" and not r["ok"]:
                bad += 1
    print(f"steps in all: events {totals['events']}, fixed {totals['fixed']} "
          f"({totals['fixed'] / max(totals['events'], 1):.1f}x fewer with events)")
    print(f"events policy: {len(cases) - bad} of {len(cases)} cases within the file's "
          f"tolerances with equal engagements -> {'met' if not bad else 'MISSED'}")
    return 1 if bad and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
