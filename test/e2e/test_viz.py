"""The viewer's topics in a real run's bag, read with the independent ``mcap`` reader and
rclpy's deserialiser: the scene follows the recorded trajectory (the debris marker where the
state or the dense-output sample of its time says, a beam exactly while the laser fires), the
map point is its geodetic position, ``report`` still reads the bag, and ``--no-viz`` leaves
them out. The recorder draws the cadence from the samples (``debris/trajectory``) and the
firing changes from the steps, so a marker's time is a step's or a sample's."""

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import NavSatFix
from visualization_msgs.msg import Marker, MarkerArray

from laser_station.app.scene import Scene
from laser_station.ros import bag, contract, orchestrator
from laser_station.ros.cdr import (
    force_from_cdr,
    stamp_ns_from_cdr,
    state_from_cdr,
    trajectory_from_cdr,
)
from laser_station.ros.orchestrator import RunPlan
from laser_station.scenario import load_scenario

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
# Steps of at most 20 s: enough arrays and map points to compare (the events policy would take
# a few dozen steps of minutes).
SHORT = ["laser.coupling_N_per_W=1e-4", "stop.max_duration_s=7200", "integrator.max_step_s=20"]


def read(bag_dir: Path) -> dict:
    from mcap.reader import make_reader
    out = {}
    with next(bag_dir.glob("*.mcap")).open("rb") as fh:
        for _, channel, message in make_reader(fh).iter_messages():
            out.setdefault(contract.from_bag_topic(channel.topic), []).append(
                (message.log_time, message.data))
    return out


def positions(topics: dict) -> dict:
    """{t_ns: state (6,)} of every step and every sample of the bag."""
    out = {}
    for _, d in topics["debris/trajectory"]:
        out.update(trajectory_from_cdr(d)[1])
    out.update({stamp_ns_from_cdr(d): state_from_cdr(d) for _, d in topics["debris/state"]})
    return out


def held(topics: dict, topic: str, value):
    """``held(t_ns)``: the values a drawing at t_ns may show of a step topic: the step's own
    at a step's stamp, and the one held over the step that ends at t_ns or contains it (a
    sample at a step's end is the end of that step's integration)."""
    by_step = {stamp_ns_from_cdr(d): value(d) for _, d in topics[topic]}
    stamps = sorted(by_step)

    def at(t_ns):
        out = [by_step[t_ns]] if t_ns in by_step else []
        before = [k for k in stamps if k < t_ns]
        if before:
            out.append(by_step[before[-1]])
        return out
    return at


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    s = load_scenario(DEFAULT, SHORT)
    root = tmp_path_factory.mktemp("viz")
    # each claims a free domain id
    on = orchestrator.run(RunPlan(s, root / "on", record_mode="all"))
    off = orchestrator.run(RunPlan(s, root / "off", record_mode="all", viz=False))
    assert on.exit_code == 0 and off.exit_code == 0, (on.error, off.error)
    return s, on, off


def test_scene_follows_the_recorded_trajectory(runs):
    s, on, _ = runs
    topics = read(on.bag_path)
    states = positions(topics)
    firing = {stamp_ns_from_cdr(d): any(force_from_cdr(d)) for _, d in topics["laser/force"]}
    fired_at = held(topics, "laser/force", lambda d: any(force_from_cdr(d)))
    arrays = [(t, deserialize_message(d, MarkerArray)) for t, d in topics["viz/markers"]]
    assert len(arrays) >= 5
    beams = 0
    for log_ns, arr in arrays:
        first, rest = arr.markers[0], arr.markers[1:]
        assert first.action == Marker.DELETEALL
        stamp = rest[0].header.stamp.sec * 10**9 + rest[0].header.stamp.nanosec
        assert stamp == log_ns and stamp in states
        assert {m.header.frame_id for m in arr.markers} == {"eci"}
        debris = next(m for m in rest if m.ns == "debris")
        p = debris.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], states[stamp][:3], rtol=0, atol=1e-6)
        has_beam = any(m.ns == "beam" for m in rest)
        assert has_beam in fired_at(stamp), stamp
        beams += has_beam
        assert {m.ns for m in rest} >= {"earth", "debris", "station", "label", "cone"}
    assert beams >= 1  # the short run fires: a beam is drawn at least at its start
    # A beam's start and end are drawn: an array at the first firing step and at the first
    # step after the engagement.
    fire_steps = sorted(t for t, f in firing.items() if f)
    drawn = {t for t, _ in arrays}
    assert fire_steps[0] in drawn
    after = min(t for t in firing if t > fire_steps[-1])
    assert after in drawn


def test_map_point_is_the_states_geodetic_position(runs):
    s, on, _ = runs
    topics = read(on.bag_path)
    states = positions(topics)
    scene = Scene.of(s)
    fixes = [deserialize_message(d, NavSatFix) for _, d in topics["viz/subsatellite"]]
    assert len(fixes) >= 10
    for fix in fixes:
        t_ns = fix.header.stamp.sec * 10**9 + fix.header.stamp.nanosec
        lat, lon, h = scene.subsatellite(t_ns / 1e9, states[t_ns])
        assert (fix.latitude, fix.longitude) == pytest.approx((lat, lon), abs=1e-12)
        assert fix.altitude == pytest.approx(h, abs=1e-6) and 100e3 < h < 400e3
        assert fix.header.frame_id == "debris"


def test_report_reads_the_bag_and_no_viz_leaves_the_topics_out(runs):
    _, on, off = runs
    a, b = bag.result_from_bag(on.bag_path), bag.result_from_bag(off.bag_path)
    assert a.sim_steps == b.sim_steps == on.result.sim_steps
    assert a.deorbit_time_s == b.deorbit_time_s
    topics_off = read(off.bag_path)
    assert "viz/markers" not in topics_off and "viz/subsatellite" not in topics_off
    assert len(topics_off["debris/state"]) == len(read(on.bag_path)["debris/state"])


def test_orbit_numbers_are_the_states_and_the_laser_force(runs):
    """viz/orbit: perigee/apogee from the recorded state (the summary's convention), the
    laser force's magnitude of the same step, the station's elevation from the geometry."""
    from sensor_msgs.msg import JointState

    from laser_station.physics.constants import R_EARTH_WGS84_m
    from laser_station.physics.orbits import perigee_apogee_radius_m
    s, on, _ = runs
    topics = read(on.bag_path)
    states = positions(topics)
    forces = {stamp_ns_from_cdr(d): np.linalg.norm(force_from_cdr(d))
              for _, d in topics["laser/force"]}
    force_at = held(topics, "laser/force", lambda d: np.linalg.norm(force_from_cdr(d)))
    msgs = [deserialize_message(d, JointState) for _, d in topics["viz/orbit"]]
    assert msgs and list(msgs[0].name) == ["perigee_altitude_km", "apogee_altitude_km",
                                           "height_km", "laser_force_N",
                                           f"elevation_deg@{s.station.name}"]
    drawn = {}  # t_ns -> laser forces drawn at that time
    for m in msgs:
        t_ns = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        y = states[t_ns]
        rp, ra = perigee_apogee_radius_m(y[:3], y[3:])
        assert m.position[0] == pytest.approx((rp - R_EARTH_WGS84_m) / 1e3, abs=1e-9)
        assert m.position[1] == pytest.approx((ra - R_EARTH_WGS84_m) / 1e3, abs=1e-9)
        assert any(m.position[3] == pytest.approx(f, rel=1e-12, abs=0)
                   for f in force_at(t_ns)), t_ns
        assert -90.0 <= m.position[4] <= 90.0
        drawn.setdefault(t_ns, []).append(m.position[3])
    # Every firing step has its sample with its own force (the force plot shows each
    # engagement whole).
    firing = [t for t, f in forces.items() if f > 0]
    assert firing
    for t_ns in firing:
        assert any(f == pytest.approx(forces[t_ns], rel=1e-12, abs=0)
                   for f in drawn.get(t_ns, ())), t_ns


def test_foxglove_layout_names_what_the_bag_has(runs):
    """docs/foxglove/laser_station.json: every topic it shows is in a real run's bag, and
    every plotted message path resolves in that topic's messages (the layout itself was
    written against Foxglove's layout format; this holds it to the recording)."""
    import json
    import re

    from rosbags.typesys import Stores, get_typestore
    _, on, _ = runs
    layout = json.loads((ROOT / "docs" / "foxglove" / "laser_station.json").read_text())
    topics = read(on.bag_path)
    with next(on.bag_path.glob("*.mcap")).open("rb") as fh:
        from mcap.reader import make_reader
        channels = make_reader(fh).get_summary().channels.values()
        types = {contract.from_bag_topic(c.topic): make_reader_schema(on.bag_path, c)
                 for c in channels}
    store = get_typestore(Stores.ROS2_JAZZY)
    shown = []
    for cfg in layout["configById"].values():
        shown += [t for t in cfg.get("topics", {})]
        shown += [cfg[k] for k in ("followTopic", "topicToRender") if k in cfg]
        for path in cfg.get("paths", []):
            m = re.fullmatch(r"(/[\w/]+)\.([\w.]+?)(?:\[(\d+)\])?", path["value"])
            assert m, path
            topic, field, index = m.group(1), m.group(2), m.group(3)
            shown.append(topic)
            name = contract.from_bag_topic(topic)
            msg = store.deserialize_cdr(topics[name][0][1], types[name])
            value = msg
            for part in field.split("."):
                value = getattr(value, part)
            if index is not None:
                assert int(index) < len(value), path
    assert shown
    for t in shown:
        assert contract.from_bag_topic(t) in topics, t


def make_reader_schema(bag_path, channel):
    """The message type of a channel (rosbags' name: package/msg/Type)."""
    import yaml
    meta = yaml.safe_load((bag_path / "metadata.yaml").read_text())
    for tm in meta["rosbag2_bagfile_information"]["topics_with_message_count"]:
        if tm["topic_metadata"]["name"] == channel.topic:
            return tm["topic_metadata"]["type"]
    raise KeyError(channel.topic)
