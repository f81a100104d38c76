"""A slow start is not a failure (issue 18): a node whose first answer comes 20 s late, in a
process of its own (the propagator waits and stays alive) or in the composed process (the
propagator's heartbeat stops with it), ends the run with exit 0 and the engine's figures; the
step watchdog (``answer_timeout_s`` + 5 s) applies from the first answered step on."""

import math
from pathlib import Path
import sys

import pytest

from laser_station.ros import orchestrator
from laser_station.scenario import load_scenario
from laser_station.sim import engine

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
import slow_start_node  # noqa: E402

# Short: the first pass and its engagement, then 3 h of coasting.
SCENARIO = ["stop.max_duration_s=4000"]


@pytest.fixture(scope="module")
def expected():
    return engine.simulate(load_scenario(ROOT / "config" / "default.yaml", SCENARIO),
                           record=False)


def _same_figures(got, want):
    assert got.sim_steps == want.sim_steps
    assert got.engagements == want.engagements == 1
    # run and simulate step the same arithmetic (1e-9 relative: README, test_graph.py).
    for key in ("final_perigee_altitude_km", "delta_v_laser_m_s", "laser_on_time_s",
                "final_t_s"):
        assert math.isclose(getattr(got, key), getattr(want, key), rel_tol=1e-9), key


@pytest.mark.parametrize("composed", [False, True], ids=["separate", "composed"])
def test_a_first_answer_20_s_late_is_start_up_not_silence(tmp_path, expected, composed):
    s = load_scenario(ROOT / "config" / "default.yaml", SCENARIO)
    script = Path(slow_start_node.__file__)
    if composed:
        res = orchestrator.run(s, tmp_path / "run", composed=True, node_classes={
            "tracker": f"{script}:SlowStartTracker"})
    else:
        res = orchestrator.run(s, tmp_path / "run", replace={
            "tracker": f"{sys.executable} {script} {{params}}"})
    assert res.exit_code == 0, res.error
    _same_figures(res.result, expected)
    assert res.result.wall_time_s > slow_start_node.SLEEP_S
