"""The default run through the real node graph: its dense output and its viewer topics.

The propagator samples each step as the in-process engine does (``sim.dense``) and publishes
the samples on ``debris/trajectory``; the recorder records them in every mode and draws the
viewer's topics from them. Read here with rosbags (an independent reader of the bag):

- ``run``'s trajectory (from the bag) is the engine's, column for column, to the last bit:
  the same held integrations of the same steps, the same doubles over DDS; the ephemeris the
  same file less its creation date;
- the bag holds a ``viz/markers`` array at least every 120 s and a ``viz/subsatellite`` point
  at least every 60 s of simulated time, from t = 0 to the run's end (the default scenario
  is recorded with ``--record passes``: the quiet intervals start after a day);
- the scene moves (the debris marker at the trajectory's position of its time), shows the
  station's cone in every array and the beam exactly in the arrays drawn while it fires.
"""

from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from laser_station.ros import orchestrator
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario
from laser_station.sim import engine

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    s = load_scenario(DEFAULT)
    res = orchestrator.run(RunPlan(s, tmp_path_factory.mktemp("dense") / "default"))
    assert res.exit_code == 0, res.error
    return s, res, engine.simulate(s)


def _bag(path: Path) -> dict:
    """{topic: [(log time ns, message)]} read with rosbags."""
    out = {}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, t_ns, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t_ns, reader.deserialize(raw, conn.msgtype)))
    return out


def _ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


def test_run_trajectory_is_the_engines(default_run):
    s, res, sim = default_run
    assert res.result.record == "passes"  # the default scenario's: the samples all kept
    run_traj = res.result.trajectory
    assert list(run_traj) == list(sim.trajectory)
    for name in sim.trajectory:
        np.testing.assert_array_equal(run_traj[name], sim.trajectory[name], err_msg=name)
    assert len(run_traj["t_s"]) > 500  # 30 s apart over 3.7 h, 1 s in the pass
    assert res.result.trajectory_info == sim.trajectory_info
    import tempfile

    from laser_station.app.czml import write_run_czml
    from laser_station.app.oem import write_run_ephemeris
    with tempfile.TemporaryDirectory() as tmp:
        oem = write_run_ephemeris(sim, Path(tmp)).read_text().splitlines()
        czml = write_run_czml(sim, Path(tmp)).read_text()
    ours = (res.out_dir / "ephemeris.oem").read_text().splitlines()
    assert [x for x in ours if not x.startswith("CREATION_DATE")] == \
        [x for x in oem if not x.startswith("CREATION_DATE")]
    assert (res.out_dir / "trajectory.czml").read_text() == czml


def test_bag_has_markers_every_120_s_and_map_points_every_60_s(default_run):
    s, res, _ = default_run
    topics = _bag(res.bag_path)
    end_ns = round(res.result.final_t_s * 1e9)
    for topic, every_s in (("/viz/markers", 120.0), ("/viz/subsatellite", 60.0)):
        t = np.array(sorted({t for t, _ in topics[topic]}), dtype=np.int64)
        assert t[0] == 0, topic
        gaps_s = np.diff(np.append(t, end_ns)) / 1e9
        assert gaps_s.max() <= every_s, (topic, gaps_s.max())
    # The samples themselves: every step's, at their step's stamp.
    samples = topics["/debris/trajectory"]
    assert len(samples) >= 20
    assert all(_ns(m.header.stamp) == t for t, m in samples)


def test_scene_moves_shows_the_cone_and_the_beam_while_firing(default_run):
    s, res, sim = default_run
    topics = _bag(res.bag_path)
    traj = sim.trajectory
    at = {round(t * 1e9): k for k, t in enumerate(traj["t_s"])}
    intervals = [(round(a * 1e9), round(b * 1e9)) for a, b in res.result.engagement_intervals_s]
    assert len(intervals) == 1  # the default: one engagement

    def firing(t_ns):  # strictly inside an engagement (its ends may show either)
        return any(a < t_ns < b for a, b in intervals)

    def edge(t_ns):
        return any(t_ns in (a, b) for a, b in intervals)

    drawn, beams = [], 0
    for t_ns, arr in topics["/viz/markers"]:
        kinds = {m.ns for m in arr.markers[1:]}
        assert {"earth", "debris", "cone", "station"} <= kinds, t_ns
        debris = next(m for m in arr.markers if m.ns == "debris").pose.position
        if t_ns in at:  # a sample's time (the others are steps where the firing changes)
            k = at[t_ns]
            np.testing.assert_allclose([debris.x, debris.y, debris.z],
                                       [traj["x_m"][k], traj["y_m"][k], traj["z_m"][k]],
                                       rtol=0, atol=1e-6)
        drawn.append((debris.x, debris.y, debris.z))
        if not edge(t_ns):
            assert ("beam" in kinds) == firing(t_ns), t_ns
        beams += "beam" in kinds
    assert beams >= 1
    # The debris moves: consecutive arrays 120 s apart are hundreds of km apart (7.8 km/s).
    steps_m = np.linalg.norm(np.diff(np.array(drawn), axis=0), axis=1)
    assert np.median(steps_m) > 500e3
