"""Benchmark: the node graph's steps per second and wall time, separate processes and composed.

In one invocation:
- baseline: a bare lockstep echo of the same shape (bench/echo_node.py: one stepper, a tracker,
  a laser that pairs track and state, a drag replier and a raw recorder that acknowledges; the
  same message types, QoS and executor loop), each its own process, before and after;
- the default scenario through ``laser_station.ros.orchestrator.run``, recording MCAP, with
  separate processes (the default) and ``composed`` (every node in one process);
- the same with the thesis stepping (``integrator.policy=fixed``, 1,601 steps);
- the issue's campaign case (30 days at 600 km, 500 W/m^2, 7,724 steps) in both modes
  (``--no-campaign`` skips it);
- the default scenario six times on one warm graph (``orchestrator.WarmGraph``: the node
  processes kept from run to run; what ``sweep --graph`` runs on).
Targets: the separate graph at >= 60 % of the echo's rate and >= 500 steps/s (issue 3, on the
thesis stepping, ``integrator.policy=fixed``: 1,601 steps, where a rate means something), the
default scenario within 60 s wall (issue 3) and, on the warm graph, within 2x its stepping
time (issue 11: the median of the runs after the first; a run that starts its processes spends
over a second on that, against 0.1-0.3 s of stepping with the events policy), composed >= 3x
the separate processes' steps/s (issue 11: on the 30-day run; on the thesis stepping with
``--no-campaign``), the 30-day run under 60 s through separate processes.
Run: ``.venv/bin/python bench/bench_graph.py [--check]``.
"""

import argparse
from pathlib import Path
import subprocess
import sys
import tempfile
import time

import numpy as np

from laser_station.ros import domain_lock, orchestrator, processes
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ["orbit.altitude_km=600", "laser.intensity_W_m2=500", "stop.max_duration_s=2592000"]


def echo_rate(rounds: int) -> float:
    # A domain id no other run on the machine holds (the runs of other people included).
    domain_id, lock = domain_lock.claim_domain_id()
    try:
        return _echo_rate(rounds, domain_id)
    finally:
        if lock is not None:
            lock.close()


def _echo_rate(rounds: int, domain_id: int) -> float:
    env = processes.node_env(domain_id, Path(tempfile.mkdtemp()) / "log")
    cmd = [sys.executable, str(ROOT / "bench" / "echo_node.py")]
    repliers = [subprocess.Popen(cmd + [r], env=env, stdout=subprocess.DEVNULL)
                for r in ("tracker", "laser", "drag", "recorder")]
    try:
        out = subprocess.run(cmd + ["stepper", str(rounds)], env=env, capture_output=True,
                             text=True, timeout=300).stdout
    finally:
        for p in repliers:
            p.terminate()
            p.wait()
    n, dt = next(line.split()[1:] for line in out.splitlines() if line.startswith("ROUNDS"))
    return int(n) / float(dt)


def graph_run(overrides, composed: bool, viz: bool = True):
    """One run: (result, seconds of the whole ``run`` call: bag read and outputs included)."""
    s = load_scenario(ROOT / "config" / "default.yaml", overrides)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.monotonic()
        res = orchestrator.run(RunPlan(s, Path(tmp) / "graph", composed=composed, viz=viz))
        call_s = time.monotonic() - t0
    if res.exit_code != 0:
        raise SystemExit(f"graph run failed ({'composed' if composed else 'separate'}): "
                         f"{res.error}")
    return res.result, call_s


def warm_runs(n: int = 6):
    """The default scenario ``n`` times on one warm graph (``orchestrator.WarmGraph``: the
    node processes of the first run kept for the next, each node built anew from each run's
    parameter file). Returns [(result, call seconds)]: the first run starts the processes."""
    s = load_scenario(ROOT / "config" / "default.yaml", [])
    out = []
    with tempfile.TemporaryDirectory() as tmp, orchestrator.WarmGraph() as g:
        for i in range(n):
            t0 = time.monotonic()
            res = orchestrator.run(RunPlan(s, Path(tmp) / f"warm{i}", graph=g))
            if res.exit_code != 0:
                raise SystemExit(f"warm graph run {i} failed: {res.error}")
            out.append((res.result, time.monotonic() - t0))
        if g.starts != 1:
            raise SystemExit(f"the warm graph started its processes {g.starts} times")
    return out


def line(label: str, r, call_s: float) -> str:
    return (f"{label:44s} {r.sim_steps:8d} {r.sim_steps / r.stepping_wall_s:9.0f} "
            f"{r.stepping_wall_s:10.2f} {r.wall_time_s:8.2f} {call_s:8.2f} "
            f"{r.wall_time_s / r.stepping_wall_s:6.2f}")


#: The viewer's cost is measured on the thesis stepping (``integrator.policy: fixed``, 10 s /
#: 0.5 s): the default scenario with enough steps (about 1,800) for a steps/s to mean something.
VIZ_CASE = ["integrator.policy=fixed"]


def viz_cost() -> bool:
    """Steps/s of the same run with the recorder drawing the viewer's topics and without
    (``viz=False``), separate processes, four times each, alternating. Issue 12: under 10 %,
    on the medians (the best of each is printed too: the machine is noisy)."""
    rates = {True: [], False: []}
    walls = []
    for viz in (True, False) * 4:
        r, _ = graph_run(VIZ_CASE, composed=False, viz=viz)
        rates[viz].append(r.sim_steps / r.stepping_wall_s)
        walls.append((r.wall_time_s, r.stepping_wall_s, r.sim_steps))
    med = {k: float(np.median(v)) for k, v in rates.items()}
    cost = 1.0 - med[True] / med[False]
    best = 1.0 - max(rates[True]) / max(rates[False])
    print(f"viewer topics ({' '.join(VIZ_CASE)}, {walls[0][2]} steps, separate processes): "
          f"with {', '.join(f'{x:.0f}' for x in rates[True])} steps/s, without "
          f"{', '.join(f'{x:.0f}' for x in rates[False])}; cost {cost * 100:.1f} % on the "
          f"medians (target < 10 %), {best * 100:.1f} % best against best")
    wall, stepping, _ = min(walls, key=lambda w: w[0] / w[1])
    print(f"  the same runs' whole wall time / stepping time: best {wall / stepping:.2f}x "
          f"({wall:.2f} s / {stepping:.2f} s; issue 11's <= 2x, on the stepping it was set "
          f"for)")
    return cost < 0.10


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2000)
    ap.add_argument("--no-campaign", action="store_true", help="skip the 30-day runs")
    ap.add_argument("--viz-only", action="store_true",
                    help="only the viewer node's cost (with and without it, same run)")
    ap.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = ap.parse_args(argv)
    if args.viz_only:
        ok = viz_cost()
        return 0 if ok or not args.check else 1
    echo = echo_rate(args.rounds)
    sep, sep_call = graph_run([], composed=False)
    comp, comp_call = graph_run([], composed=True)
    # Steps per second on a run with enough steps to mean something (the default scenario
    # takes 63 with the events policy): the thesis stepping, issue 3's case.
    sep_f, sep_f_call = graph_run(VIZ_CASE, composed=False)
    comp_f, comp_f_call = graph_run(VIZ_CASE, composed=True)
    echo2 = echo_rate(args.rounds)  # again, after: the machine is noisy
    echo_best = max(echo, echo2)
    rate_sep = sep_f.sim_steps / sep_f.stepping_wall_s
    rate_comp = comp_f.sim_steps / comp_f.stepping_wall_s
    print(f"{'run':44s} {'steps/s':>9s}")
    print(f"{'baseline: bare lockstep echo, 4 repliers (first)':44s} {echo:9.0f}")
    print(f"{'baseline: bare lockstep echo, 4 repliers (again)':44s} {echo2:9.0f}")
    print()
    print(f"{'run (MCAP recorder)':44s} {'steps':>8s} {'steps/s':>9s} {'stepping s':>10s} "
          f"{'wall s':>8s} {'call s':>8s} {'wall/stepping':>6s}")
    print(line("default scenario, separate processes", sep, sep_call))
    print(line("default scenario, composed", comp, comp_call))
    print(line(f"same, {' '.join(VIZ_CASE)}, separate", sep_f, sep_f_call))
    print(line(f"same, {' '.join(VIZ_CASE)}, composed", comp_f, comp_f_call))
    warm = warm_runs()
    print(line("default scenario, warm graph: first run", *warm[0]))
    for r, call_s in warm[1:]:
        print(line("default scenario, warm graph: next run", r, call_s))
    warm_ratio = float(np.median([r.wall_time_s / r.stepping_wall_s for r, _ in warm[1:]]))
    camp = None
    if not args.no_campaign:
        camp = (graph_run(CAMPAIGN, composed=False), graph_run(CAMPAIGN, composed=True))
        print(line("30-day campaign, separate processes", *camp[0]))
        print(line("30-day campaign, composed", *camp[1]))
    print("(wall s: the run's wall_time_s, start to every node stopped; call s: the whole run() "
          "call, the bag read back and the outputs written)")
    print()
    print(f"separate graph / echo (best echo), {' '.join(VIZ_CASE)}: "
          f"{rate_sep / echo_best * 100:.0f} %  (target >= 60 %), {rate_sep:.0f} steps/s "
          f"(target >= 500)")
    ratio = rate_comp / rate_sep
    print(f"composed / separate steps per second, {' '.join(VIZ_CASE)}: {ratio:.2f}x")
    if camp is not None:
        (cs, _), (cc, _) = camp
        ratio = (cc.sim_steps / cc.stepping_wall_s) / (cs.sim_steps / cs.stepping_wall_s)
        print(f"composed / separate steps per second, 30-day campaign: {ratio:.2f}x  "
              f"(target >= 3x, on this run)")
    print(f"default scenario, separate: whole run {sep.wall_time_s:.2f} s = "
          f"{sep.wall_time_s / sep.stepping_wall_s:.2f}x its stepping {sep.stepping_wall_s:.2f} s"
          f" (a run that starts its processes; target <= 60 s)")
    print(f"default scenario, composed: whole run {comp.wall_time_s:.2f} s = "
          f"{comp.wall_time_s / comp.stepping_wall_s:.2f}x its stepping "
          f"{comp.stepping_wall_s:.2f} s")
    print(f"default scenario, warm graph (separate processes kept from run to run): whole run "
          f"/ stepping {warm_ratio:.2f}x, the median of {len(warm) - 1} runs after the first "
          f"(target <= 2x; a run that starts its processes: the separate line above)")
    if camp is not None:
        (cs, cs_call), (cc, cc_call) = camp
        print(f"30-day campaign: {cs.sim_steps} steps; separate {cs.wall_time_s:.1f} s wall "
              f"({cs_call:.1f} s with outputs), composed {cc.wall_time_s:.1f} s wall "
              f"({cc_call:.1f} s) (issue 11: under 60 s separate)")
    viz_ok = viz_cost()
    ok = (rate_sep >= 0.6 * echo_best and rate_sep >= 500 and sep.wall_time_s <= 60
          and warm_ratio <= 2 and ratio >= 3 and viz_ok
          and (camp is None or camp[0][0].wall_time_s <= 60))
    print("targets: " + ("all met" if ok else "NOT all met"))
    return 0 if ok or not args.check else 1


if __name__ == "__main__":
    sys.exit(main())
