"""A station network: the ``stations:`` list, each station its site and its laser's overrides.

:func:`parse_stations` reads the list into StationSpecs or refuses it in one line;
``Scenario.for_station`` (:mod:`laser_station.scenario.schema`) makes a station's view.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import re
from typing import Any

from laser_station.scenario.errors import ScenarioError, short_repr
from laser_station.scenario.schema import Laser, Station
from laser_station.scenario.validation import check_value

# A ROS name token (design.ros2.docs "Topic and Service name mapping"): letters, digits and
# underscores, not starting with a digit, no double underscore.
_ROS_TOKEN = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class StationSpec:
    """One station of a ``stations:`` network: its site and its laser's overrides.

    Attributes
    ----------
    station : Station
        Name (a ROS name token, the namespace of its nodes), latitude, longitude, altitude.
    laser : dict
        ``laser.*`` keys that differ for this station's laser (``min_elevation_deg`` may also
        be given at the station's top level).
    """

    station: Station
    laser: dict

    @property
    def name(self) -> str:
        return self.station.name

    def to_dict(self) -> dict:
        d = {f.name: getattr(self.station, f.name) for f in fields(Station)}
        if self.laser:
            d["laser"] = dict(self.laser)
        return d


#: The most stations a network may have: the engine's kernels hold one bit per station in a
#: 64-bit event mask (``laser_station.physics.fast.model``; not imported here, it loads numba).
MAX_STATIONS = 63


def parse_stations(value: Any) -> tuple:
    """The ``stations:`` list as StationSpecs, or a one-line ScenarioError."""
    if not isinstance(value, (list, tuple)) or not value:
        raise ScenarioError(f"stations = {short_repr(value)}; expected a non-empty list of "
                            "stations (name, latitude_deg, longitude_deg, altitude_m)")
    if len(value) > MAX_STATIONS:
        raise ScenarioError(f"stations = a list of {len(value)}; expected at most "
                            f"{MAX_STATIONS} stations (the engine's event masks hold one bit "
                            "per station)")
    station_keys = {f.name: f.metadata for f in fields(Station)}
    laser_keys = {f.name: f.metadata for f in fields(Laser)}
    specs, seen = [], set()
    for k, item in enumerate(value):
        where = f"stations[{k}]"
        if not isinstance(item, dict):
            raise ScenarioError(f"{where} = {short_repr(item)}; expected a mapping with name, "
                                "latitude_deg, longitude_deg, altitude_m")
        name = item.get("name")
        if not isinstance(name, str) or not _ROS_TOKEN.match(name) or "__" in name:
            raise ScenarioError(f"{where}.name = {short_repr(name)}; expected a ROS name token "
                                "(letters, digits, underscores; starting with a letter)")
        if name in seen:
            raise ScenarioError(f"{where}.name = {short_repr(name)}; another station has this "
                                "name (names must be unique)")
        seen.add(name)
        where = f"stations[{name}]"
        site, laser = {}, {}
        for key, v in item.items():
            if key == "laser":
                if not isinstance(v, dict):
                    raise ScenarioError(f"{where}.laser = {short_repr(v)}; expected a mapping of "
                                        "laser keys")
                for lk, lv in v.items():
                    if lk not in laser_keys:
                        raise ScenarioError(f"{where}.laser.{lk} = {short_repr(lv)}; unknown key, "
                                            f"laser has: {', '.join(laser_keys)}")
                    laser[lk] = check_value(f"{where}.laser.{lk}", lv, laser_keys[lk])
            elif key == "min_elevation_deg":
                laser[key] = check_value(f"{where}.{key}", v, laser_keys[key])
            elif key in station_keys:
                site[key] = check_value(f"{where}.{key}", v, station_keys[key])
            else:
                raise ScenarioError(f"{where}.{key} = {short_repr(v)}; unknown key, a station "
                                    f"has: {', '.join(station_keys)}, min_elevation_deg, "
                                    "laser")
        for key in ("latitude_deg", "longitude_deg"):
            if key not in site:
                raise ScenarioError(f"{where}.{key} is missing; every station needs "
                                    "latitude_deg and longitude_deg")
        specs.append(StationSpec(Station(**site), laser))
    return tuple(specs)
