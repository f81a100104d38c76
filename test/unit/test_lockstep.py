"""The lockstep's plain objects without DDS: barrier, pairing, ledger, time master, errors."""

import math

import numpy as np
import pytest

from laser_station import cli
from laser_station.physics.constants import NS_PER_S
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine
from laser_station.sim.barrier import StepBarrier
from laser_station.sim.ledger import Ledger, crossing_time_s
from laser_station.sim.lockstep import StepError, TimeMaster
from laser_station.sim.pairing import StampPairing
from laser_station.sim.result import Figures, SimResult
from laser_station.sim.roles import DragModel

SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200"]


# --- StepBarrier -------------------------------------------------------------------------------

def test_barrier_completes_on_one_answer_per_topic_and_ignores_others():
    b = StepBarrier(["laser/force", "drag/force"], ["recorder/ack"], resend_s=1.0,
                    timeout_s=5.0)
    b.open(10 * NS_PER_S, now_s=100.0)
    assert not b.offer_force("laser/force", 0, np.ones(3))  # an earlier step's answer
    assert not b.offer_force("srp/force", 10 * NS_PER_S, np.ones(3))  # not a force topic
    assert b.offer_force("drag/force", 10 * NS_PER_S, np.full(3, 2.0))
    assert not b.offer_force("drag/force", 10 * NS_PER_S, np.full(3, 9.0))  # a repeat
    assert b.missing() == ["laser/force", "recorder/ack"] and not b.complete
    assert b.offer_force("laser/force", 10 * NS_PER_S, np.ones(3))
    assert not b.offer_ack("recorder/ack", 9 * NS_PER_S)
    assert b.offer_ack("recorder/ack", 10 * NS_PER_S)
    assert b.complete and b.missing() == []
    assert list(b.ordered_forces()) == ["laser/force", "drag/force"]  # the summing order
    assert b.ordered_forces()["drag/force"][0] == 2.0  # the first answer counts
    b.open(20 * NS_PER_S, now_s=101.0)
    assert not b.complete and b.missing() == ["laser/force", "drag/force", "recorder/ack"]


def test_barrier_resends_then_times_out_on_wall_time():
    b = StepBarrier(["laser/force"], [], resend_s=1.0, timeout_s=3.0)
    b.open(0, now_s=50.0)
    assert b.poll(50.9) == "wait"
    assert b.poll(51.1) == "resend"
    b.resent(51.1)
    assert b.resends == 1 and b.poll(52.0) == "wait"  # the resend restarts the resend clock
    assert b.poll(52.2) == "resend"
    b.resent(52.2)
    assert b.poll(53.1) == "timeout"  # 3 s after the step was first sent, whatever resends
    b.offer_force("laser/force", 0, np.zeros(3))
    assert b.poll(60.0) == "wait"  # complete: nothing to resend


def test_barrier_resends_the_first_step_sooner():
    """At start-up a message can be lost while endpoints still match: the first step is resent
    after ``first_resend_s``, every later one after ``resend_s``."""
    b = StepBarrier(["laser/force"], [], resend_s=1.0, timeout_s=5.0, first_resend_s=0.1)
    b.open(0, now_s=10.0)
    assert b.poll(10.05) == "wait" and b.poll(10.15) == "resend"
    b.resent(10.15)
    assert b.poll(10.3) == "resend"
    b.offer_force("laser/force", 0, np.zeros(3))
    b.open(NS_PER_S, now_s=11.0)
    assert b.poll(11.5) == "wait" and b.poll(12.1) == "resend"


def test_barrier_gives_the_first_step_its_start_up_timeout():
    """Start-up (a node loading or compiling at its first message) counts against
    ``first_timeout_s``; every later step times out after ``timeout_s``."""
    b = StepBarrier(["laser/force"], [], resend_s=1.0, timeout_s=5.0, first_timeout_s=60.0)
    b.open(0, now_s=0.0)
    assert b.step_timeout_s == 60.0
    assert b.poll(20.0) != "timeout" and b.poll(60.5) == "timeout"
    b.offer_force("laser/force", 0, np.zeros(3))
    b.open(NS_PER_S, now_s=21.0)
    assert b.step_timeout_s == 5.0
    assert b.poll(25.9) != "timeout" and b.poll(26.1) == "timeout"
    assert StepBarrier(["f"], [], resend_s=1.0, timeout_s=5.0).first_timeout_s == 5.0


# --- StampPairing ------------------------------------------------------------------------------

def test_pairing_pairs_by_stamp_in_either_order_and_drops_older_halves():
    p = StampPairing()
    assert p.add(0, 5, "track5") is None
    assert p.add(1, 7, "state7") is None  # track 7 still to come
    assert p.add(0, 7, "track7") == ("track7", "state7")
    assert p.answered(7) and not p.answered(5)
    assert p.add(1, 5, "state5") is None  # older than the last pair: never answered now
    assert p.add(1, 7, "state7 again") is None and p.answered(7)  # a resend: answer again
    assert p.add(1, 9, "state9") is None
    assert p.add(0, 9, "track9") == ("track9", "state9")
    assert all(not half for half in p._halves)  # nothing older is kept


_TRACK, _STATE = 0, 1
S = NS_PER_S


def test_a_track_of_no_step_is_a_stray_at_once_in_either_order():
    """Off by 1 ns either way, arriving before or after the step's state: found as soon as
    both are held, with the two stamps."""
    p = StampPairing(reference=_STATE)
    assert p.add(_STATE, 0, "state0") is None and p.stray() is None
    assert p.add(_TRACK, 1, "track 1 ns late") is None
    assert p.stray() == (1, 0)  # the step in flight is unanswered: no later step exists
    p = StampPairing(reference=_STATE)
    assert p.add(_TRACK, 10 * S + 1, "track") is None
    assert p.stray() is None  # no state yet: it may be its step's
    assert p.add(_STATE, 10 * S, "state") is None
    assert p.stray() == (10 * S + 1, 10 * S)
    p = StampPairing(reference=_STATE)
    assert p.add(_STATE, 0, "s0") is None and p.add(_TRACK, 0, "t0") == ("t0", "s0")
    assert p.add(_TRACK, 10 * S - 1, "track 1 ns early") is None
    assert p.stray() is None  # later than the answered step: perhaps the next step's
    assert p.add(_STATE, 10 * S, "s10") is None
    assert p.stray() == (10 * S - 1, 10 * S)
    p = StampPairing(reference=_STATE)
    for t in (0, 10 * S):
        assert p.add(_STATE, t, "s") is None and p.add(_TRACK, t, "t") is not None
    assert p.add(_TRACK, 5 * S, "between two steps") is None
    assert p.stray() == (5 * S, 10 * S)  # older than the latest step, and no step's
    p = StampPairing(reference=_STATE)
    assert p.add(_TRACK, -1, "1 ns before the first step") is None and p.stray() is None
    assert p.add(_STATE, 0, "s0") is None
    assert p.stray() == (-1, 0)  # this node sees every step: -1 ns is none of them


def test_a_track_older_than_the_steps_remembered_is_not_judged():
    p = StampPairing(reference=_STATE, keep=4)
    for t in range(1, 7):
        assert p.add(_STATE, t * S, "s") is None and p.add(_TRACK, t * S, "t") is not None
    assert p.add(_TRACK, 2 * S + 1, "older than the 4 steps remembered") is None
    assert p.stray() is None
    assert p.add(_TRACK, 4 * S + 1, "within them") is None
    assert p.stray() == (4 * S + 1, 6 * S)


def test_healthy_tracks_are_never_strays():
    """Tracks before their states, resent steps answered twice, late duplicates of an
    earlier step (past the steps remembered too): none is a stray."""
    p = StampPairing(reference=_STATE)
    for k in range(1, 100):
        t = 10 * k * S
        if k % 2:
            assert p.add(_TRACK, t, "track") is None and p.stray() is None
            assert p.add(_STATE, t, "state") is not None
        else:
            assert p.add(_STATE, t, "state") is None and p.stray() is None
            assert p.add(_TRACK, t, "track") is not None
        assert p.stray() is None
        assert p.add(_STATE, t, "resent") is None and p.add(_TRACK, t, "again") is None
        if k > 1:
            assert p.add(_TRACK, t - 10 * S, "a late duplicate") is None
        assert p.stray() is None
    assert p.add(_TRACK, 10 * S, "a duplicate of step 1, 98 steps late") is None
    assert p.stray() is None
    assert StampPairing().add(_TRACK, 1, "x") is None and StampPairing().stray() is None


# --- Ledger and TimeMaster ---------------------------------------------------------------------

def test_ledger_counts_laser_intervals_passes_and_interpolates_the_crossing():
    led = Ledger(mass_kg=2.0, target_altitude_m=100.0)
    f = np.array([0.0, 3.0, 4.0])  # |F| = 5 N
    zero = np.zeros(3)
    seq = [(200.0, False, zero), (190.0, True, f), (180.0, True, f), (170.0, True, zero),
           (160.0, False, f), (150.0, True, zero), (90.0, True, None)]
    t_ns = 0
    for hp, vis, force in seq:
        led.observe(t_ns, hp, [vis])
        if force is not None:
            led.step(t_ns, NS_PER_S, [force])
            t_ns += NS_PER_S
    fig = led.figures()
    assert fig.engagements == 2 and fig.engagement_intervals_s == [[1.0, 3.0], [4.0, 5.0]]
    assert fig.laser_on_time_s == 3.0
    assert fig.delta_v_laser_m_s == pytest.approx(3 * 5.0 / 2.0 * 1.0, rel=1e-15)
    assert fig.passes == 2  # visible from step 1 to 3, and again from step 5
    assert fig.sim_steps == 6 and fig.final_t_s == 6.0
    assert fig.deorbited and fig.deorbit_time_s == pytest.approx(
        crossing_time_s(5.0, 150.0, 6.0, 90.0, 100.0))
    assert fig.deorbit_time_s == pytest.approx(5.0 + 50.0 / 60.0)


def test_figures_round_trip_through_the_summary_json():
    fig = Figures(deorbited=False, deorbit_time_s=math.nan, engagements=3, passes=4,
                  laser_on_time_s=1.5, delta_v_laser_m_s=0.25, final_t_s=9.0,
                  final_perigee_altitude_km=math.nan, sim_steps=12,
                  engagement_intervals_s=[[1.0, 2.5]])
    back, extra = Figures.from_json(fig.to_json({"stepping_wall_s": 0.5}))
    assert extra == {"stepping_wall_s": 0.5}
    assert math.isnan(back.deorbit_time_s) and math.isnan(back.final_perigee_altitude_km)
    assert (back.engagements, back.passes, back.sim_steps) == (3, 4, 12)
    assert back.engagement_intervals_s == [[1.0, 2.5]]
    with pytest.raises(ValueError, match="without passes"):
        Figures.from_json('{"deorbited": true, "deorbit_time_s": 1, "engagements": 1, '
                          '"laser_on_time_s": 0, "delta_v_laser_m_s": 0, "final_t_s": 1, '
                          '"final_perigee_altitude_km": 1, "sim_steps": 1, '
                          '"engagement_intervals_s": []}')
    r = SimResult.of(back, mode="run")
    assert r.summary()["deorbit_time_s"] is None and r.summary()["passes"] == 4


def test_engine_counts_equal_the_laser_policy_on_the_default_scenario(monkeypatch):
    """The Ledger's engagements and passes are the policy's on a normal run (one definition):
    the engine's own loop (``engine.simulate``), its roles kept to read the policy after."""
    s = load_scenario(None, ["laser.max_engagements_per_pass=3", "laser.engagement_gap_s=5",
                             "laser.min_elevation_deg=10", "laser.coupling_N_per_W=2e-6",
                             "stop.max_duration_s=20000"])
    made = []
    monkeypatch.setattr(engine, "build_roles",
                        lambda sc: made.append(assembly.build_roles(sc)) or made[-1])
    fig = engine.simulate(s, record=False)
    assert len(made) == 1
    policy = made[0].laser.policy
    assert fig.engagements >= 3 and fig.passes >= 2
    assert fig.engagements == policy.engagements
    assert fig.passes == policy.passes


class _NanStepper:
    """An orbit stepper whose integrator fails (as fast.propagate_held does: NaN)."""

    def __init__(self, real):
        self.real = real
        self.mass_kg, self.perigee_target_m, self.model = (real.mass_kg, real.perigee_target_m,
                                                           real.model)

    def __getattr__(self, name):
        return getattr(self.real, name)

    def step(self, y, dt_ns, force):
        return np.full(6, np.nan)

    def step_held(self, t_s, y, dt_ns, hold):
        return np.full(6, np.nan)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled coast", "python"])
def test_time_master_refuses_a_non_finite_force_and_a_failed_integration(compiled,
                                                                         monkeypatch):
    from laser_station.physics.fast import stepping
    from laser_station.sim import stepping as sim_stepping
    monkeypatch.setattr(sim_stepping, "COMPILED_COAST", compiled)
    s = load_scenario(None)
    orbit = assembly.make_orbit_stepper(s)
    tm = TimeMaster(orbit, assembly.initial_state(s), 10**12)
    with pytest.raises(StepError, match=r"t = 0\.000 s failed: the drag force is not finite") \
            as err:
        tm.advance({"laser": np.zeros(3), "drag": np.array([0.0, np.inf, 0.0])}, ["laser"])
    assert err.value.culprit == "drag" and tm.t_ns == 0 and tm.steps == 0
    bad = TimeMaster(_NanStepper(orbit), assembly.initial_state(s), 10**12)
    # The compiled steps integrate in the kernel: it fails the way the integrator does.
    real = stepping.end_of_coast
    monkeypatch.setattr(stepping, "end_of_coast",
                        lambda *a: (np.full(6, np.nan), *real(*a)[1:2], 0))
    with pytest.raises(StepError, match="non-finite state") as err:
        bad.advance({"laser": np.zeros(3), "drag": np.zeros(3)}, ["laser"])
    assert err.value.culprit is None and np.all(np.isfinite(bad.y))


def test_simulate_stops_with_one_line_naming_the_time_and_the_force(monkeypatch, tmp_path,
                                                                   capsys):
    real = DragModel.force

    def broken(self, t_s, r, v):
        return np.full(3, np.nan) if t_s >= 300.0 else real(self, t_s, r, v)

    monkeypatch.setattr(DragModel, "force", broken)
    with pytest.raises(StepError, match=r"step at t = \d+\.\d{3} s failed: the drag force") \
            as failed:
        engine.simulate(load_scenario(None, SHORT))
    assert failed.value.t_s >= 300.0  # the first step at or after the drag broke
    code = cli.main(["simulate", "config/default.yaml", "--quiet", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == cli.EXIT_FAILED
    assert len(err) == 1 and err[0].startswith("laser-station: error: step at t = ")
    assert "drag force is not finite" in err[0]
