"""The warm-up compiles every kernel a run calls: no node compiles during the lockstep.

A kernel first compiled inside a node's first step stalls the whole graph for as long as numba
takes (7-15 s on a fresh clone, issue 18: the ``fast.stepping`` kernels were not in
``fast.warm_up``). In a fresh interpreter, after ``sim.engine.warm_up()``, runs of every model
(one station and a network, the intensity and the pulsed laser, the table and NRLMSIS, the
events and the fixed policy, a TLE target, the reference mode) must not add a compiled
signature to any dispatcher of ``laser_station.physics.fast``.
"""

import json
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.slow

_PROBE = textwrap.dedent("""
    import importlib, json, pkgutil, sys
    from numba.core.registry import CPUDispatcher
    from laser_station.physics import fast
    from laser_station.scenario import load_scenario
    from laser_station.sim import engine

    def signatures():
        out = {}
        for info in pkgutil.iter_modules(fast.__path__, fast.__name__ + "."):
            mod = importlib.import_module(info.name)
            for name, obj in vars(mod).items():
                if isinstance(obj, CPUDispatcher) and obj.__module__ == mod.__name__:
                    out[f"{mod.__name__}.{name}"] = len(obj.signatures)
        return out

    engine.warm_up()
    before = signatures()
    cases = json.loads(sys.argv[1])
    for source, overrides, reference in cases:
        s = load_scenario(source, overrides)
        (engine.simulate_reference if reference else engine.simulate)(s)
    after = signatures()
    print(json.dumps({"before": before, "after": after}))
""")

_CASES = [
    ("config/default.yaml", [], False),
    ("config/default.yaml", ["integrator.policy=fixed", "stop.max_duration_s=1500"], False),
    ("config/default.yaml", ["laser.model=pulsed", "stop.max_duration_s=1500"], False),
    ("config/default.yaml", ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150",
                            "atmosphere.f107a_sfu=150", "atmosphere.ap=15",
                            "stop.max_duration_s=1500"], False),
    ("config/default.yaml", ["gravity.j2=false", "stop.max_duration_s=1500"], False),
    ("config/examples/network.yaml", ["stop.max_duration_s=3000"], False),
    ("config/examples/tle_target.yaml", ["stop.max_duration_s=3000"], False),
    ("config/default.yaml", ["stop.max_duration_s=1500"], True),
]


def test_no_kernel_is_compiled_after_the_warm_up():
    done = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(_CASES)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    sig = json.loads(done.stdout.strip().splitlines()[-1])
    before, after = sig["before"], sig["after"]
    # The probe sees the kernels at all (a wrong module walk would compare nothing).
    assert len(before) > 20 and sum(before.values()) >= 10
    never = sorted(k for k, n in before.items() if n == 0 and after.get(k, 0) == 0)
    compiled = {k: (before.get(k, 0), n) for k, n in after.items() if n > before.get(k, 0)}
    assert not compiled, f"compiled during the runs, not by the warm-up: {compiled}"
    # Kernels that only other kernels call are compiled into them (no signature of their
    # own is needed); a public wrapper's kernel that no run reaches would show here.
    assert len(never) < len(before), never
