"""The topic contract: every topic's name, message type, frame, units, QoS and publisher.

This module is the only place where topic names, types and QoS are written; nodes, the recorder,
the orchestrator and ``check-node`` create their endpoints from these specs.
``docs/topics.md`` documents the same table for people who write their own nodes, and a test
checks every built-in node's publishers and subscriptions against it.

The lockstep rule: every message that answers step k carries, in ``header.stamp``, the stamp
t_k of the ``debris/state`` message it answers. All vectors are SI and expressed in the inertial
frame "eci" (true equator, mean equinox of date; see docs/design.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

FRAME_ECI = "eci"
CHILD_FRAME_DEBRIS = "debris"

# Lockstep streams: reliable, volatile, keep-last 10. The propagator never has more than one
# step in flight, so depth 10 cannot overflow; a late joiner never sees an old step.
QOS_LOCKSTEP = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
# Latched one-shot data (the scenario as run): reliable, transient local, depth 1.
QOS_LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
# /clock as ROS publishes it (subscribers in rclpy take it best effort, depth 1).
QOS_CLOCK = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
# The orchestrator's monitor following the lockstep streams of a run without a recorder: it
# is not in the lockstep (no node waits for it), so it keeps every message until its
# executor takes it rather than the newest 10 (reliable, volatile: history is not part of
# the QoS match, so it matches the lockstep publishers).
QOS_FOLLOW = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
QOS_DIAGNOSTICS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the contract."""

    name: str
    msg_type: str  # "package/msg/Type"
    qos: QoSProfile
    publisher: str  # role that publishes it
    frame: str
    units: str
    doc: str
    lockstep: bool = True  # one message per step, stamped with the step
    # In a station network, one per station in the station's namespace (``STATION/name``);
    # every other topic is the network's, in the root namespace.
    per_station: bool = False
    # Exists only for a station whose ``laser.model`` is pulsed.
    pulsed_only: bool = False

    def in_network(self) -> str:
        """The topic's name as a node in a station's namespace must use: its own
        (relative) for a per-station topic, the root one (absolute) for the network's."""
        return self.name if self.per_station or self.name.startswith("/") else "/" + self.name

    @property
    def type_class(self):
        """The rclpy message class."""
        pkg, _, name = self.msg_type.split("/")
        module = __import__(f"{pkg}.msg", fromlist=[name])
        return getattr(module, name)


CLOCK = TopicSpec("/clock", "rosgraph_msgs/msg/Clock", QOS_CLOCK, "propagator", "", "ns",
                  "simulation time t_k, published before each step's state", lockstep=False)
STATE = TopicSpec("debris/state", "nav_msgs/msg/Odometry", QOS_LOCKSTEP, "propagator",
                  FRAME_ECI, "m, m/s",
                  "debris position (pose.pose.position, m) and velocity (twist.twist.linear, "
                  "m/s) in eci at t_k; header.frame_id 'eci', child_frame_id 'debris'")
TRACK = TopicSpec("tracker/track", "nav_msgs/msg/Odometry", QOS_LOCKSTEP, "tracker",
                  FRAME_ECI, "m, m/s",
                  "line of sight: debris minus station position (pose.pose.position, m) and "
                  "relative velocity (twist.twist.linear, m/s), eci axes; child_frame_id = "
                  "station id; NaN position = no track (below epsilon or lost); pose "
                  "covariance = tracking error (m^2)", per_station=True)
LASER_FORCE = TopicSpec("laser/force", "geometry_msgs/msg/WrenchStamped", QOS_LOCKSTEP,
                        "laser", FRAME_ECI, "N",
                        "laser ablation force on the debris (wrench.force, N) in eci, held "
                        "over [t_k, t_k+1); zero when not firing", per_station=True)
#: The names of a ``laser/beam`` message's values, in order (``sim.roles.Beam``'s fields).
BEAM_NAMES = ("fluence_J_m2", "spot_diameter_m", "coupling_N_per_W", "heating_power_W",
              "temperature_K")
LASER_BEAM = TopicSpec("laser/beam", "sensor_msgs/msg/JointState", QOS_LOCKSTEP, "laser",
                       FRAME_ECI, "names with units",
                       "a pulsed laser's step (laser.model pulsed only): name[] = fluence_J_m2, "
                       "spot_diameter_m, coupling_N_per_W, heating_power_W, temperature_K and "
                       "position[] their values (NaN optics without a track; heating held over "
                       "[t_k, t_k+1); the target's temperature at t_k)", per_station=True,
                       pulsed_only=True)
# The dense output: one message per step taken, recorded (never awaited). Keep-last 100:
# the propagator publishes one a step and waits for the recorder's acknowledgement of the
# next state, so a reader holds one or two at most.
QOS_SAMPLES = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
TRAJECTORY = TopicSpec("debris/trajectory", "trajectory_msgs/msg/MultiDOFJointTrajectory",
                       QOS_SAMPLES, "propagator", FRAME_ECI, "m, m/s, ns",
                       "the dense output of the step from t_k (header.stamp) to t_k+1: the "
                       "trajectory sampled inside it (output.sample_s, output.pass_sample_s; "
                       "sim.dense), one point per sample in (t_k, t_k+1] (the first step's "
                       "also at t_0), at header.stamp + time_from_start; "
                       "transforms[0].translation the position (m), velocities[0].linear the "
                       "velocity (m/s), eci; joint_names ['debris']; published after the "
                       "step, before the state at t_k+1, only for a step with samples",
                       lockstep=False)
DRAG_FORCE = TopicSpec("drag/force", "geometry_msgs/msg/WrenchStamped", QOS_LOCKSTEP, "drag",
                       FRAME_ECI, "N", "atmospheric drag force on the debris (N) in eci")
RECORDER_ACK = TopicSpec("recorder/ack", "std_msgs/msg/Header", QOS_LOCKSTEP, "recorder", "",
                         "", "the recorder has every lockstep topic of step t_k (written, or "
                         "held for its record: passes rule)")
SCENARIO = TopicSpec("laser_station/scenario", "std_msgs/msg/String", QOS_LATCHED,
                     "propagator", "", "",
                     "the scenario as run (YAML), latched, so a recording is self-contained",
                     lockstep=False)
SUMMARY = TopicSpec("laser_station/summary", "std_msgs/msg/String", QOS_LATCHED, "propagator",
                    "", "SI, names with units",
                    "the run's figures at its end, one JSON object (the fields of "
                    "laser_station.sim.result.Figures, NaN as null, and stepping_wall_s), "
                    "latched", lockstep=False)
DIAGNOSTICS = TopicSpec("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", QOS_DIAGNOSTICS,
                        "every node", "", "",
                        "node status: firing, engagement count, energy, elements, step rate",
                        lockstep=False)

# What a viewer shows (``app.scene``, drawn by the recorder from the steps it records): not in
# the lockstep, at a rate of simulated time.
QOS_VIEW = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
VIZ_MARKERS = TopicSpec("viz/markers", "visualization_msgs/msg/MarkerArray", QOS_VIEW,
                        "recorder",
                        FRAME_ECI, "m",
                        "the scene for a 3D panel, every marker in eci (display frame 'eci'): "
                        "the Earth, the debris and its trail, each station, its visibility cone "
                        "at epsilon and its beam while it fires (app.scene); the first marker "
                        "is DELETEALL, so each array is the whole scene at its stamp",
                        lockstep=False)
VIZ_FIX = TopicSpec("viz/subsatellite", "sensor_msgs/msg/NavSatFix", QOS_VIEW, "recorder",
                    "debris",
                    "deg, m", "the debris' WGS84 geodetic latitude and longitude (deg) and "
                    "height (m) at the stamp, for a map panel (the ground track)",
                    lockstep=False)

VIZ_ORBIT = TopicSpec("viz/orbit", "sensor_msgs/msg/JointState", QOS_VIEW, "recorder", "",
                      "names with units", "numbers to plot: name[] = perigee_altitude_km, "
                      "apogee_altitude_km, height_km, laser_force_N (summed over the stations), "
                      "then elevation_deg@NAME per station; position[] their values",
                      lockstep=False)

VIEWER_TOPICS = (VIZ_MARKERS, VIZ_FIX, VIZ_ORBIT)

TOPICS = (CLOCK, STATE, TRAJECTORY, TRACK, LASER_FORCE, LASER_BEAM, DRAG_FORCE, RECORDER_ACK,
          SCENARIO, SUMMARY, DIAGNOSTICS, *VIEWER_TOPICS)
BY_NAME = {t.name: t for t in TOPICS}

def bag_topic(name: str) -> str:
    """A topic's name in a bag: fully qualified (``/debris/state``), as ``ros2 bag`` and
    Foxglove write and show it."""
    return name if name.startswith("/") else "/" + name


def from_bag_topic(name: str) -> str:
    """The contract's name of a bag's topic (``debris/state``, ``/clock``; a bag written
    before the names were qualified has them already)."""
    return name if name in BY_NAME or not name.startswith("/") else name[1:]


def station_topic(spec: TopicSpec, station: str | None) -> str:
    """A per-station topic's name as seen from the root: ``STATION/name``, or ``name`` for
    the one station of a scenario without a ``stations:`` list (``station`` None)."""
    return f"{station}/{spec.name}" if station else spec.name


def stations_of(s) -> list[tuple[str, str | None]]:
    """(station name, namespace or None) of a scenario's stations, in order."""
    return [(n, n if s.is_network else None) for n in s.station_names()]


def laser_topics(s) -> list[str]:
    """Each station's laser force topic, in station order (the propagator's ledger)."""
    return [station_topic(LASER_FORCE, ns) for _, ns in stations_of(s)]


def beam_topics(s) -> list[str]:
    """Each station's ``laser/beam`` topic in station order, "" for a station whose laser is
    not pulsed (it publishes none)."""
    views = dict(zip(s.station_names(), s.station_views()))
    return [station_topic(LASER_BEAM, ns) if views[n].laser.model == "pulsed" else ""
            for n, ns in stations_of(s)]


def track_topics(s) -> list[str]:
    """Each station's track topic, in station order."""
    return [station_topic(TRACK, ns) for _, ns in stations_of(s)]


def spec_of(topic: str) -> TopicSpec:
    """The contract entry of a topic name (a station's or an extra force topic included)."""
    if topic in BY_NAME:
        return BY_NAME[topic]
    for spec in (TRACK, LASER_FORCE, LASER_BEAM):
        if topic.endswith("/" + spec.name):
            return spec
    return LASER_FORCE  # an extra force topic ROLE/force: WrenchStamped like the laser's

# Which contract topics each built-in role publishes and subscribes to.
ROLE_ENDPOINTS = {
    "propagator": {"pub": (CLOCK, STATE, TRAJECTORY, SCENARIO, SUMMARY, DIAGNOSTICS),
                   "sub": (TRACK, LASER_FORCE, LASER_BEAM, DRAG_FORCE, RECORDER_ACK)},
    "tracker": {"pub": (TRACK, DIAGNOSTICS), "sub": (STATE,)},
    "laser": {"pub": (LASER_FORCE, LASER_BEAM, DIAGNOSTICS), "sub": (TRACK, STATE)},
    "drag": {"pub": (DRAG_FORCE, DIAGNOSTICS), "sub": (STATE,)},
    "recorder": {"pub": (RECORDER_ACK, DIAGNOSTICS, VIZ_MARKERS, VIZ_FIX, VIZ_ORBIT),
                 "sub": (CLOCK, STATE, TRAJECTORY, TRACK, LASER_FORCE, LASER_BEAM, DRAG_FORCE,
                         SCENARIO, SUMMARY, DIAGNOSTICS)},
}
