"""The roles of a run's graph and what each is given: names, topics, command lines and the
per-node entries of the parameter file.

A role is a built-in node (``recorder``, ``tracker``, ``laser``, ``drag``, ``propagator``), a
station's (``NAME/tracker``, ``NAME/laser`` in a network) or an extra force node (``ROLE`` with
the topic ``ROLE/force``).
"""

from __future__ import annotations

from pathlib import Path
import re
import shlex
import sys

from laser_station.physics.constants import SECONDS_PER_DAY_s
from laser_station.ros import contract
from laser_station.ros.errors import RunError
from laser_station.scenario import SECTIONS, Scenario

BUILTIN_ROLES = ("recorder", "tracker", "laser", "drag", "propagator")


STATION_ROLES = ("tracker", "laser")


def station_roles(s: Scenario) -> list[str]:
    """The per-station roles of a scenario: ``tracker``, ``laser`` for one station without a
    ``stations:`` list; ``NAME/tracker``, ``NAME/laser`` for each station of a network."""
    return [f"{ns}/{r}" if ns else r for _, ns in contract.stations_of(s) for r in STATION_ROLES]


def graph_roles(s: Scenario, record: bool) -> list[str]:
    """Every built-in role of the scenario's graph, in start order."""
    return (["recorder"] if record else []) + station_roles(s) + ["drag", "propagator"]


def role_topic(role: str) -> str:
    """The topic a role must offer before the run starts (``ROLE/force`` for an extra force
    node)."""
    ns, _, base = role.rpartition("/")
    topic = {"tracker": contract.TRACK.name, "laser": contract.LASER_FORCE.name,
             "drag": contract.DRAG_FORCE.name, "recorder": contract.RECORDER_ACK.name,
             "propagator": contract.STATE.name}.get(base)
    if topic is None:
        return f"{role}/force"
    return f"{ns}/{topic}" if ns else topic


def station_args(role: str) -> list[str]:
    """ROS arguments that put a station role's node in its namespace under its role name,
    with the network's state topic from the root (for nodes written for one station)."""
    ns, _, base = role.rpartition("/")
    if not ns:
        return []
    return ["-r", f"__ns:=/{ns}", "-r", f"__node:={base}",
            "-r", f"{contract.STATE.name}:={contract.STATE.in_network()}"]


def builtin_command(role: str, params_file: Path) -> list[str]:
    """The command line of a built-in node (the venv's python, not a resolved symlink)."""
    base = role.rpartition("/")[2]
    return [sys.executable, "-m", f"laser_station.ros.nodes.{base}", "--ros-args",
            "--params-file", str(params_file), "-r", f"__node:={base}", *station_args(role)]


RECORD_MODES = ("all", "passes")


def default_record(s: Scenario) -> str:
    """``--record``'s default: ``passes`` for a run longer than a day, else ``all``."""
    return "passes" if s.stop.max_duration_s > SECONDS_PER_DAY_s else "all"


def params_for(s: Scenario, out_dir: Path, record: bool, storage: str,
               extra_force_topics: list[str], record_mode: str | None = None,
               viz: bool = True, first_step_timeout_s: float = 60.0) -> dict:
    """Per-node entries of the parameter file: {node key: (sections, extra[, scenario])}.

    ``record_mode``: the recorder's ``all`` or ``passes`` (None: :func:`default_record`).
    ``viz``: the recorder draws the viewer's topics (``viz/markers``, ``viz/subsatellite``).
    ``first_step_timeout_s``: how long the propagator waits for the first step's answers
    (start-up: ``run``'s ``connect_timeout_s``), where later steps get ``answer_timeout_s``.

    A network's station nodes get their station's one-station view under their fully
    qualified name (``/NAME/tracker``), so a node written for one station works in a network.
    """
    sections = tuple(SECTIONS)
    force_topics = contract.laser_topics(s) + [contract.DRAG_FORCE.name] + list(
        extra_force_topics)
    beams = contract.beam_topics(s)
    lockstep = ([contract.CLOCK.name, contract.STATE.name] + contract.track_topics(s)
                + force_topics + [b for b in beams if b])
    extra_roles = {t.split("/")[0]: (sections, {}) for t in extra_force_topics
                   if t.endswith("/force") and t.count("/") == 1}
    stations = {}
    for name, ns in contract.stations_of(s):
        for r in STATION_ROLES:
            stations[f"/{ns}/{r}" if ns else r] = (sections, {}, s.for_station(name))
    return {
        "propagator": (sections, {"force_topics": force_topics,
                                  "laser_force_topics": contract.laser_topics(s),
                                  "beam_topics": beams,
                                  "ack_topics": [contract.RECORDER_ACK.name] if record
                                  else [""],
                                  "peer_topics": contract.track_topics(s),
                                  "first_step_timeout_s": float(first_step_timeout_s)}),
        **stations,
        "drag": (sections, {}),
        "recorder": (sections, {"bag_path": str(out_dir / "bag"), "storage": storage,
                                "lockstep_topics": lockstep,
                                "record": record_mode or default_record(s),
                                "viz": bool(viz)}),
        # An extra force node ROLE (topic ROLE/force) gets the scenario under its own name.
        **{r: v for r, v in extra_roles.items() if r not in BUILTIN_ROLES},
    }


#: A role is a node name, or a station's: it names the node's log file inside OUT/logs, so it
#: may hold nothing that leaves that folder.
ROLE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}(/[A-Za-z][A-Za-z0-9_]{0,62})?")


#: What a ``--replace``/``check-node`` command may hold in braces.
_PLACEHOLDER = re.compile(r"\{(params|python)\}")
#: A command's program that means this interpreter, as ``{python}`` does.
BARE_PYTHON = ("python", "python3")


def command_of(template: str, params_file: Path) -> list[str]:
    """A ``--replace``/``check-node`` command line, split as a shell would, without running
    one: ``{params}`` becomes the parameter file, ``{python}`` this interpreter (quoted, so a
    space or a quote in a path stays one argument), and so does a bare ``python`` or
    ``python3`` as the program: the venv's python, not a resolved symlink of it, and not
    whatever python the PATH holds (the venv need not be on it: only its python has rclpy
    and the message packages)."""
    values = {"params": str(params_file), "python": sys.executable}
    try:
        cmd = shlex.split(_PLACEHOLDER.sub(lambda m: shlex.quote(values[m[1]]), template))
    except ValueError as exc:  # an unclosed quote
        raise RunError(f"command {template[:80]!r}: {exc}") from None
    if cmd and cmd[0] in BARE_PYTHON:
        cmd[0] = sys.executable
    return cmd


def expand_roles(s: Scenario, names) -> list[str]:
    """``--replace``/``--external`` role names: ``tracker`` or ``laser`` in a network means
    every station's; ``NAME/tracker`` one station's (unknown stations are an error)."""
    out = []
    stations = station_roles(s)
    for name in names:
        if not ROLE_NAME.fullmatch(name):
            raise RunError(f"role {name[:60]!r}: expected a ROS name (letters, digits and _, "
                           "starting with a letter), or STATION/tracker, STATION/laser")
        if s.is_network and name in STATION_ROLES:
            out += [r for r in stations if r.endswith("/" + name)]
        elif "/" in name and name.rpartition("/")[2] in STATION_ROLES and name not in stations:
            raise RunError(f"role {name!r}: no such station role; this scenario has "
                           f"{', '.join(stations)}")
        else:
            out.append(name)
    return out


def composed_command(roles, params_file: Path, status_file: Path,
                     node_classes: dict | None = None) -> list[str]:
    """The command line of the composed process hosting ``roles``."""
    classes = [a for role, spec in (node_classes or {}).items()
               for a in ("--class", f"{role}={spec}")]
    return [sys.executable, "-m", "laser_station.ros.composed", "--status", str(status_file),
            *classes, *roles, "--ros-args", "--params-file", str(params_file)]
