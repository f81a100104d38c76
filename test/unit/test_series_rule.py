"""The time series' decimation (``output.decimate_s``, ``sim.result.SeriesRule``).

Every step in a pass (or firing) is kept with the steps beside it, one step per interval
outside, the first and the last; the kept rows are the full series' rows, value for value; the
rule keeps everything it kept (so a ``--record passes`` bag reads back to the same series); and
the figures never depend on it.
"""

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from laser_station.app import output
from laser_station.physics.constants import NS_PER_S
from laser_station.scenario import load_scenario
from laser_station.sim import engine
from laser_station.sim.result import SeriesRule, keep_mask

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
S = NS_PER_S


def steps(*spans):
    """Stamps (ns) from (start_s, end_s, step_s) spans, end excluded."""
    return [round(t * S) for a, b, h in spans for t in np.arange(a, b, h)]


def test_a_pass_is_kept_whole_with_its_edges():
    t = steps((0, 1000, 10), (1000, 1100, 0.5), (1100, 3000, 10))
    active = [1020 * S <= x < 1080 * S for x in t]
    keep = keep_mask(t, active, 600.0)
    first, last = active.index(True), len(active) - 1 - active[::-1].index(True)
    assert all(keep[k] for k in range(first - 1, last + 2))  # the pass and a step each side
    assert not keep[first - 2] and not keep[last + 2]
    kept_t = np.array(t)[keep] / S
    # Outside: the first step of each 600 s interval, and the first and the last step.
    assert set(kept_t[(kept_t < 1019.5) | (kept_t > 1080.5)]) == {0.0, 600.0, 1200.0, 1800.0,
                                                                   2400.0, 2990.0}


def test_first_and_last_step_are_kept_even_far_from_a_pass():
    t = steps((5, 1000, 10))  # no step on a multiple of the interval
    keep = keep_mask(t, [False] * len(t), 300.0)
    assert keep[0] and keep[-1]
    assert list(np.array(t)[keep] / S) == [5.0, 305.0, 605.0, 905.0, 995.0]


def test_decimate_s_zero_keeps_every_step():
    t = steps((0, 100, 10))
    assert keep_mask(t, [False] * len(t), 0.0).all()
    assert SeriesRule(0.0).describe() == "every step"


def test_a_single_active_step_and_one_at_either_end():
    t = steps((0, 200, 10))
    for k in (0, 7, len(t) - 1):
        active = [j == k for j in range(len(t))]
        keep = keep_mask(t, active, 1e6)
        expected = {0, len(t) - 1} | {j for j in (k - 1, k, k + 1) if 0 <= j < len(t)}
        assert set(np.flatnonzero(keep)) == expected, k


def test_online_decisions_look_one_step_ahead():
    rule = SeriesRule(1e6)
    assert rule.push(0, False, "a") is None
    assert rule.push(10, False, "b") == ("a", True)  # the first
    assert rule.push(20, False, "c") == ("b", False)
    assert rule.push(30, True, "d") == ("c", True)  # before a pass
    assert rule.push(40, False, "e") == ("d", True)
    assert rule.push(50, False, "f") == ("e", True)  # after it
    assert rule.finish() == ("f", True) and rule.finish() is None


@settings(max_examples=200, deadline=None)
@given(dts=st.lists(st.integers(1, 40), min_size=1, max_size=150),
       active=st.lists(st.booleans(), min_size=150, max_size=150),
       decimate=st.integers(0, 200))
def test_rule_properties(dts, active, decimate):
    """On random steps and passes: what is kept keeps itself (idempotent), active steps and
    their neighbours are kept, and no gap between kept rows outside passes exceeds the
    interval plus one step."""
    t = np.cumsum([0] + dts) * S // 4
    act = np.array(active[:len(t)])
    keep = keep_mask(t, act, decimate / 4)
    assert keep[0] and keep[-1]
    near = act | np.r_[act[1:], False] | np.r_[False, act[:-1]]
    assert np.all(keep[near])
    again = keep_mask(t[keep], act[keep], decimate / 4)
    assert again.all()
    if decimate:
        gaps = np.diff(t[keep])
        assert gaps.max() <= decimate * S // 4 + max(dts) * S // 4


@pytest.fixture(scope="module")
def runs():
    """The default scenario over 3 h, every step and decimated (a pass with an engagement),
    with the fixed step policy's 10 s steps: many rows outside the pass to decimate."""
    sets = ["stop.max_duration_s=10800", "laser.coupling_N_per_W=1e-6", "integrator.policy=fixed"]
    full = engine.simulate(load_scenario(DEFAULT, sets + ["output.decimate_s=0"]))
    dec = engine.simulate(load_scenario(DEFAULT, sets + ["output.decimate_s=900"]))
    return full, dec


def test_decimated_series_is_a_subset_of_the_full_one_value_for_value(runs):
    full, dec = runs
    f, d = full.timeseries, dec.timeseries
    assert set(f) == set(d) and len(f["t_s"]) == full.sim_steps + 1
    assert 50 < len(d["t_s"]) < len(f["t_s"]) / 3
    idx = np.searchsorted(f["t_s"], d["t_s"])
    assert np.array_equal(f["t_s"][idx], d["t_s"])
    for name in f:
        np.testing.assert_array_equal(np.asarray(f[name])[idx], d[name], err_msg=name)
    # Every row in a pass or firing, and the rows beside them, are in the decimated series.
    eps = dec.scenario["laser"]["min_elevation_deg"]
    active = (f["geometric_elevation_deg"] >= eps) | (f["laser_force_N"] > 0)
    assert active.sum() > 20 and f["firing"].sum() > 0
    near = active | np.r_[active[1:], False] | np.r_[False, active[:-1]]
    assert set(np.flatnonzero(near)) <= set(idx)


def test_figures_do_not_depend_on_decimation(runs):
    full, dec = runs
    for name in ("engagements", "passes", "sim_steps", "laser_on_time_s", "delta_v_laser_m_s",
                 "final_t_s", "final_perigee_altitude_km", "engagement_intervals_s",
                 "stations"):
        assert getattr(full, name) == getattr(dec, name), name
    assert dec.summary()["series"]["decimate_s"] == 900.0


def test_campaign_series_gives_the_runs_own_counts_and_delta_v(runs):
    """Pass and engagement starts and the cumulative delta-v from the decimated series are
    the ledger's (the rule keeps pass edges and each firing step's successor)."""
    full, dec = runs
    for r in (full, dec):
        (st_,) = output.campaign_series(r)
        figs = r.stations[st_["name"]]
        assert len(st_["pass_starts_s"]) == figs["passes"]
        assert len(st_["engagement_starts_s"]) == figs["engagements"]
        assert st_["delta_v_m_s"][-1] == pytest.approx(figs["delta_v_laser_m_s"], rel=1e-12)
    assert list(output.campaign_series(full)[0]["engagement_starts_s"]) == [
        a for a, _ in full.engagement_intervals_s]


@pytest.mark.slow  # a campaign's plots: about 5 s
def test_campaign_png_only_for_a_run_over_a_day(runs, tmp_path):
    long = engine.simulate(load_scenario(DEFAULT, [
        "orbit.altitude_km=600", "laser.intensity_W_m2=500", "stop.max_duration_s=104000"]))
    names = {p.name for p in output.write_all(long, tmp_path / "long").values()}
    assert "campaign.png" in names and long.passes >= 4
    assert (tmp_path / "long" / "campaign.png").stat().st_size > 30_000
    names = {p.name for p in output.write_all(runs[1], tmp_path / "short").values()}
    assert "campaign.png" not in names and "altitude.png" in names
