"""Turning a recording (rosbag2, MCAP or sqlite3) back into a run's summary, series and plots.

The bag is self-contained: the scenario as run (``laser_station/scenario``), every lockstep topic
of every step (``--record all``) or of the steps the time series keeps (``--record passes``,
:class:`~laser_station.sim.result.SeriesRule`), the run's figures (``laser_station/summary``)
and ``/diagnostics``; the recorder notes its mode in the bag's ``custom_data``
(:data:`RECORD_KEY`, :data:`STEPS_KEY`). The time series takes the line of sight from the
recorded ``tracker/track`` messages (what the run's tracker said, whichever node it was) and
keeps the steps of the same rule as ``simulate``; the figures come from the summary, or, for a
bag cut short (a crash, Ctrl-C), from the recorded steps replayed through the propagator's own
:class:`~laser_station.sim.ledger.Ledger`. A ``passes`` bag keeps every step of every pass
and the steps beside it, so its passes, engagements, laser-on time and delta-v replay exactly;
what needs every step (the target's cooling between passes, a de-orbit crossing between kept
steps) is replayed approximately, and the result says so (``figures_note``,
``approximate``).
"""

from __future__ import annotations

import math
from pathlib import Path
from struct import error as struct_error

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
import yaml

from laser_station.physics.constants import NS_PER_S
from laser_station.physics.frames import los_elevation_rad
from laser_station.ros import contract
from laser_station.scenario import Scenario, cut_text, load_scenario
from laser_station.sim import assembly
from laser_station.sim.dense import sampler_of_points
from laser_station.sim.ledger import Ledger
from laser_station.sim.result import Figures, SimResult, StepRecorder
from laser_station.sim.roles import Beam


class BagError(RuntimeError):
    """The folder is not a laser_station recording."""


#: custom_data keys of the bag's metadata (strings): the recorder's mode ("all" or "passes"),
#: the decimation it applied (s) and how many steps it acknowledged (kept or not).
RECORD_KEY, DECIMATE_KEY, STEPS_KEY = ("laser_station.record", "laser_station.decimate_s",
                                       "laser_station.steps")


def _vec(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z], dtype=np.float64)


def _ns(stamp) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def read_bag(path: str | Path) -> dict:
    """Every message of a laser_station bag, by topic, deserialised.

    A bag left behind by a crash (an MCAP file without its summary and footer, or cut off
    anywhere) is read up to its last complete chunk, straight from the file's records; a
    sqlite3 bag without its metadata.yaml, its committed messages from its tables; the
    result then says so in ``partial`` (the reason, or None for a whole bag).

    Returns
    -------
    dict with ``scenario`` (dict), ``summary`` (JSON text or None), ``states`` {t_ns: (6,)},
    ``samples`` {t_ns: (6,)} (the dense output, ``debris/trajectory``), ``forces`` {topic:
    {t_ns: (3,)}}, ``tracks`` {topic: {t_ns: (los (3,), v_rel (3,))}}, ``clock`` [t_ns],
    ``diagnostics`` {node name: [{key: value}, ...]}, ``counts`` {topic: messages}, ``custom`` (the
    metadata's custom_data: {} for a bag written before the recorder kept any),
    ``partial`` and ``missing`` ({topic: messages the bag's index counts but that could not
    be read}: a hole in a closed bag; {} for a whole one).
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"bag {_quote(path)} does not exist")
    out = no_messages()
    # The viewer's topics are for people (docs/foxglove.md): counted, not deserialised.
    viewer = {contract.bag_topic(t.name) for t in contract.VIEWER_TOPICS}
    out["custom"] = _custom_data(path)
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        reader = AnyReader([path], default_typestore=store)
        reader.open()
    except Exception as exc:  # noqa: BLE001 - rosbags raises several types for damaged bags
        mcaps = sorted(path.glob("*.mcap")) if path.is_dir() else (
            [path] if path.suffix == ".mcap" else [])
        dbs = sorted(path.glob("*.db3")) if path.is_dir() else (
            [path] if path.suffix == ".db3" else [])
        if not (mcaps or dbs):
            raise BagError(f"bag {_quote(path)} cannot be read: {cut_text(exc)}") from None
        out["partial"] = f"the bag was not closed ({cut_text(exc)}): read up to its last " \
                         + ("complete record" if mcaps else "committed message")
        for mcap_path in mcaps:
            _read_mcap_records(mcap_path, store, viewer, out)
        for db in dbs if not mcaps else ():
            _read_sqlite3_rows(db, store, viewer, out, path)
        # A bag with its metadata.yaml was closed: what its counts hold and did not read is
        # a hole (damage), not a crash's cut at the end.
        written = {k: n for k, n in _written_counts(path).items() if k not in (
            contract.from_bag_topic(v) for v in viewer)}
        out["missing"] = {k: n - out["counts"].get(k, 0) for k, n in written.items()
                          if n > out["counts"].get(k, 0)}
    else:
        written = {}  # topic -> messages the bag's index says it holds
        try:
            for conn in reader.connections:
                name = contract.from_bag_topic(conn.topic)
                if conn.topic in viewer:
                    out["counts"][name] = out["counts"].get(name, 0) + conn.msgcount
                else:
                    written[name] = written.get(name, 0) + conn.msgcount
            for conn, _, raw in reader.messages(
                    connections=[c for c in reader.connections if c.topic not in viewer]):
                take_message(out, contract.from_bag_topic(conn.topic), conn.msgtype,
                      reader.deserialize(raw, conn.msgtype))
        except Exception as exc:  # noqa: BLE001 - a damaged chunk inside a closed bag
            raise BagError(f"bag {_quote(path)} is damaged: {cut_text(exc)}") from None
        finally:
            reader.close()
        # A closed bag's damaged chunk can read as no messages at all (zeroed bytes parse as
        # empty records; the writer keeps no checksum): the index's counts tell.
        out["missing"] = {k: n - out["counts"].get(k, 0) for k, n in written.items()
                          if n > out["counts"].get(k, 0)}
    if out["scenario"] is None:
        raise BagError(f"bag {_quote(path)} has no {contract.SCENARIO.name} message: not a "
                       "laser_station recording" + (" (or cut off before it)"
                                                     if out["partial"] else ""))
    return out


def _quote(path) -> str:
    return repr(cut_text(path))


def _read_mcap_records(path: Path, store, viewer, out: dict) -> None:
    """The messages of an MCAP file read record by record (no summary needed), until the
    file ends or a record is damaged (a crash's cut: what came before it is kept)."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader
    schemas, channels = {}, {}
    with path.open("rb") as fh:
        try:
            for record in StreamReader(fh, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = (record.topic, record.schema_id)
                elif isinstance(record, Message):
                    topic, schema_id = channels[record.channel_id]
                    name = contract.from_bag_topic(topic)
                    if topic in viewer:
                        out["counts"][name] = out["counts"].get(name, 0) + 1
                        continue
                    msgtype = schemas[schema_id]
                    take_message(out, name, msgtype,
                                 store.deserialize_cdr(record.data, msgtype))
        except (McapError, EOFError, struct_error, KeyError, ValueError, OSError):
            return  # the cut: everything before it is read


def _read_sqlite3_rows(db: Path, store, viewer, out: dict, bag: Path) -> None:
    """The committed messages of a sqlite3 bag without its metadata.yaml (a recorder killed:
    the recorder commits every second), straight from its tables in time order. Opening it
    rolls back the transaction the crash left open (its ``-journal``), as any sqlite3 open
    does."""
    import sqlite3
    try:
        con = sqlite3.connect(f"file:{db}", uri=True)
        try:
            topics = {i: (name, kind) for i, name, kind in con.execute(
                "SELECT id, name, type FROM topics")}
            rows = con.execute("SELECT topic_id, data FROM messages ORDER BY timestamp, id")
            for topic_id, data in rows:
                topic, msgtype = topics[topic_id]
                name = contract.from_bag_topic(topic)
                if topic in viewer:
                    out["counts"][name] = out["counts"].get(name, 0) + 1
                    continue
                take_message(out, name, msgtype, store.deserialize_cdr(data, msgtype))
        finally:
            con.close()
    except (sqlite3.Error, KeyError, IndexError, ValueError, struct_error) as exc:
        if out["scenario"] is None:  # else: what came before the damage is kept
            raise BagError(f"bag {_quote(bag)} cannot be read: {cut_text(exc)}") from None


def no_messages() -> dict:
    """What :func:`take_message` files messages into, empty: by topic, as :func:`read_bag`
    returns them."""
    return {"scenario": None, "summary": None, "states": {}, "samples": {}, "forces": {},
            "tracks": {}, "beams": {}, "clock": [], "diagnostics": {}, "counts": {},
            "custom": {}, "partial": None, "missing": {}}


def take_message(out: dict, topic: str, msgtype: str, msg) -> None:
    """File one message of ``topic`` (the contract's name) into ``out``: deserialised from a
    bag, or an rclpy message as a subscription gets it (the same fields)."""
    out["counts"][topic] = out["counts"].get(topic, 0) + 1
    if topic == contract.SCENARIO.name:
        out["scenario"] = yaml.safe_load(msg.data)
    elif topic == contract.SUMMARY.name:
        out["summary"] = msg.data
    elif topic == contract.STATE.name:
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        out["states"][_ns(msg.header.stamp)] = np.array([p.x, p.y, p.z, v.x, v.y, v.z])
    elif topic == contract.TRAJECTORY.name:
        t0_ns = _ns(msg.header.stamp)
        for point in msg.points:
            if not (point.transforms and point.velocities):
                continue
            p, v = point.transforms[0].translation, point.velocities[0].linear
            out["samples"][t0_ns + _ns(point.time_from_start)] = np.array(
                [p.x, p.y, p.z, v.x, v.y, v.z])
    elif contract.spec_of(topic) is contract.TRACK:
        out["tracks"].setdefault(topic, {})[_ns(msg.header.stamp)] = (
            _vec(msg.pose.pose.position), _vec(msg.twist.twist.linear))
    elif topic == contract.CLOCK.name:
        out["clock"].append(_ns(msg.clock))
    elif topic == contract.DIAGNOSTICS.name:
        for st in msg.status:
            out["diagnostics"].setdefault(st.name.lstrip("/"), []).append(
                {"message": st.message, **{kv.key: kv.value for kv in st.values}})
    elif contract.spec_of(topic) is contract.LASER_BEAM:
        by = dict(zip(msg.name, msg.position))
        out["beams"].setdefault(topic, {})[_ns(msg.header.stamp)] = Beam(
            *(float(by.get(n, math.nan)) for n in contract.BEAM_NAMES))
    elif msgtype == contract.LASER_FORCE.msg_type:
        out["forces"].setdefault(topic, {})[_ns(msg.header.stamp)] = _vec(msg.wrench.force)


def _written_counts(path: Path) -> dict:
    """{topic: messages} as a closed rosbag2 folder's metadata.yaml counts them ({} without
    one)."""
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        out = {}
        for entry in meta["rosbag2_bagfile_information"]["topics_with_message_count"]:
            name = contract.from_bag_topic(entry["topic_metadata"]["name"])
            out[name] = out.get(name, 0) + int(entry["message_count"])
        return out
    except (OSError, KeyError, TypeError, ValueError, AttributeError, yaml.YAMLError):
        return {}


def _custom_data(path: Path) -> dict:
    """The ``custom_data`` of a rosbag2 folder's metadata.yaml ({} if it has none)."""
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        return dict(meta["rosbag2_bagfile_information"].get("custom_data") or {})
    except (OSError, KeyError, TypeError, AttributeError, yaml.YAMLError):
        return {}


def result_from_bag(path: str | Path, wall_time_s: float = math.nan,
                    interrupted: bool = False) -> SimResult:
    """A SimResult (mode "run") from a recording: the same summary, series and plots.

    A bag recorded with ``--record passes`` and cut short (no summary) gives its figures
    replayed from the kept steps with ``figures_note`` and ``approximate`` saying which are
    not exact (``sim_steps`` is the recorder's count of the steps it acknowledged).
    """
    data = read_bag(path)
    s = load_scenario(data["scenario"])
    stamps, tracks, laser_f, drag_f, beams = steps_of(s, data)
    record = data["custom"].get(RECORD_KEY, "all")
    rec = series_of(s, stamps, data["states"], tracks, laser_f, drag_f, beams)
    extra, note, approximate = {}, None, []
    hole = _hole(data, stamps)
    lost_steps = any(k != contract.SUMMARY.name and k != contract.DIAGNOSTICS.name
                     for k in data["missing"])
    if hole and lost_steps and data["summary"] is None:
        # Replayed, the steps before the hole would be taken for the whole campaign.
        raise BagError(f"bag {_quote(path)} has a hole: {hole}, and the run's summary is "
                       "unreadable too: its figures cannot be told from the steps read")
    if data["summary"] is not None:
        fig, extra = Figures.from_json(data["summary"])
    else:  # no summary (a bag cut short): the recorded steps through the propagator's Ledger
        fig = replay_figures(s, stamps, data["states"], laser_f, beams)
        interrupted = interrupted or not (fig.deorbited or fig.final_t_s >= s.stop.max_duration_s)
        if record == "passes":
            fig, note, approximate = _decimated_replay(fig, data["custom"], beams)
    if hole:
        note = (f"the bag has a hole: {hole}; "
                + (("the figures are the run's own (its summary)"
                    + ("; the time series lacks the steps lost" if lost_steps else ""))
                   if data["summary"] is not None else
                   "the figures are replayed from every recorded step (the summary was lost)")
                + ("; " + note if note else ""))
    if data["partial"]:
        note = data["partial"] + ("; " + note if note else "")
    return SimResult.of(fig, mode="run", wall_time_s=wall_time_s, scenario=s.to_dict(),
                        target=assembly.target_summary(s),
                        interrupted=interrupted,
                        stepping_wall_s=float(extra.get("stepping_wall_s", math.nan)),
                        timeseries=rec.columns(), decimate_s=s.output.decimate_s,
                        series_stride=rec.stride,
                        record=record, figures_note=note, approximate=approximate,
                        **trajectory_of(s, data))


def trajectory_of(s: Scenario, data: dict) -> dict:
    """``trajectory`` and ``trajectory_info`` of a run from its published samples
    (``debris/trajectory``; :func:`take_message`'s ``data``) and its last state: the run's
    own sampled trajectory (``sim.dense.sampler_of_points``); {} without samples (a bag
    recorded before the propagator published them, or ``output.sample_s`` and
    ``pass_sample_s`` 0)."""
    if not data["samples"]:
        return {}
    orbit = assembly.make_orbit_stepper(s)
    states = data["states"]
    last = None
    if states:
        t_last = max(states)
        last = (t_last, states[t_last])
    sampler = sampler_of_points(orbit.step_policy.models, s.station_names(),
                                s.output.sample_s, s.output.pass_sample_s, s.output.max_rows,
                                data["samples"], last)
    return {"trajectory": sampler.columns(), "trajectory_info": sampler.describe()}


def steps_of(s: Scenario, data: dict) -> tuple:
    """The whole steps among filed messages (:func:`take_message`'s ``data``): (their
    stamps in order, per station {t_ns: track}, per station {t_ns: laser force}, {t_ns: drag
    force}, per station {t_ns: Beam} or None for a station without a pulsed laser, or None
    without any). A step is whole with its state, its drag and every station's laser force
    and beam; a track may be missing (NaN in the series)."""
    laser_f = [data["forces"].get(t, {}) for t in contract.laser_topics(s)]
    drag_f = data["forces"].get(contract.DRAG_FORCE.name, {})
    beams = [data["beams"].get(t, {}) if t else None for t in contract.beam_topics(s)]
    stamps = sorted(t for t in data["states"] if t in drag_f and all(t in f for f in laser_f)
                    and all(b is None or t in b for b in beams))
    tracks = [data["tracks"].get(t, {}) for t in contract.track_topics(s)]
    if all(b is None for b in beams):
        beams = None
    return stamps, tracks, laser_f, drag_f, beams


def _hole(data: dict, stamps) -> str | None:
    """What a closed bag's hole lost (messages its index counts but that did not read), and
    where among the steps read; None for a whole bag."""
    missing = data["missing"]
    if not missing:
        return None
    shown = sorted(missing.items(), key=lambda kv: (kv[0] != contract.STATE.name, kv[0]))
    what = ", ".join(f"{n} {k}" for k, n in shown[:3]) + (", ..." if len(shown) > 3 else "")
    total = sum(missing.values())
    where = f"; {len(stamps)} steps read"
    if len(stamps) > 1:
        gaps = np.diff(np.array(stamps, dtype=np.int64))
        k = int(np.argmax(gaps))
        where += (f", t = {stamps[0] / NS_PER_S:.0f} s to {stamps[-1] / NS_PER_S:.0f} s, the "
                  f"widest gap {stamps[k] / NS_PER_S:.0f} s to {stamps[k + 1] / NS_PER_S:.0f} s")
    return f"{total} recorded messages unreadable ({what}{where})"


def _decimated_replay(fig: Figures, custom: dict, beams) -> tuple[Figures, str, list]:
    """The figures replayed from a ``--record passes`` bag without its summary: the step
    count from the recorder, what is not exact named, and the sentence that says so."""
    approximate = []
    if beams is not None:
        approximate.append("peak_temperature_K")  # the cooling between passes in one step
    if fig.deorbited:
        approximate.append("deorbit_time_s")  # the crossing may fall between kept steps
    steps = custom.get(STEPS_KEY)
    if steps is not None and int(steps) > 0:
        fig.sim_steps = int(steps) - 1  # states acknowledged, less the first
    else:
        approximate.append("sim_steps")  # the recorded steps only
    note = ("figures replayed from a bag recorded with --record passes and cut short (no "
            "summary): passes, engagements, laser-on time and delta-v are exact (every step in "
            "a pass and the steps beside it are in the bag)"
            + (f"; approximate: {', '.join(approximate)}" if approximate else ""))
    return fig, note, approximate


def series_of(s: Scenario, stamps, states, tracks, laser_f, drag_f, beams=None) -> StepRecorder:
    """The time series: per station, elevation and range from its recorded tracks (NaN
    without a track) and the geometric elevation from the state and the station; the steps
    of ``output.decimate_s``'s rule, as ``simulate`` keeps them."""
    names = s.station_names()
    rec = StepRecorder(names, s.output.decimate_s, s.output.max_rows)
    if not stamps:
        return rec
    nan3, zero = np.full(3, np.nan), np.zeros(3)
    per_station = []
    for view, trk in zip(s.station_views(), tracks):
        los = [trk.get(t, (nan3, nan3))[0] for t in stamps]
        up, rotation = assembly.site(view).up_ecef, assembly.earth_rotation(view)
        # The tracker's elevation from its line of sight, by the one formula (NaN: no track).
        el = [los_elevation_rad(rotation, up, t_ns / NS_PER_S, k) for t_ns, k in zip(stamps, los)]
        range_m = np.linalg.norm(np.array(los).T, axis=0)
        per_station.append((assembly.make_tracker(view), el, range_m))
    orbit = assembly.make_orbit_stepper(s)
    for k, t_ns in enumerate(stamps):
        y = states[t_ns]
        t = t_ns / NS_PER_S  # as the time master has it
        rows = []
        fired = False
        for (tracker, el, range_m), forces in zip(per_station, laser_f):
            f_l = forces.get(t_ns, zero)
            on = bool(np.any(f_l != 0.0))
            fired = fired or on
            geo = tracker.track(t, y[:3], y[3:]).elevation_rad
            rows.append((float(el[k]), float(range_m[k]), geo, on, f_l))
        active = fired or any(orbit.visible(t, y))
        rec.add(t_ns, y, rows, drag_f.get(t_ns, zero),
                None if beams is None else [None if b is None else b[t_ns] for b in beams],
                active)
    return rec


def replay_figures(s: Scenario, stamps, states, laser_f, beams=None) -> Figures:
    """The figures of recorded steps, from the same :class:`Ledger` the propagator keeps.

    ``laser_f``: one {t_ns: force} per station, in the scenario's station order; ``beams``:
    one {t_ns: Beam} per station (None for a station without a pulsed laser), or None.
    """
    orbit = assembly.make_orbit_stepper(s)
    ledger = Ledger(orbit.mass_kg, orbit.perigee_target_m - orbit.model.r_earth_m,
                    s.station_names(), assembly.target_heat(s) if beams is not None else None)
    for k, t_ns in enumerate(stamps):
        if k:
            a = stamps[k - 1]
            ledger.step(a, t_ns - a, [f[a] for f in laser_f],
                        None if beams is None else [None if b is None else b[a] for b in beams])
        y = states[t_ns]
        ledger.observe(t_ns, orbit.perigee_altitude_m(y), orbit.visible(t_ns / NS_PER_S, y))
    return ledger.figures()
