"""The scenario: one validated schema for the engine, the nodes and the orchestrator.

A scenario is a YAML file with the sections ``debris``, ``orbit``, ``station``, ``laser``,
``atmosphere``, ``gravity``, ``stop``, ``integrator`` and ``output``. Every key has a default, a
unit (in its name), bounds and a one-line description, all written once
(:mod:`~laser_station.scenario.schema`); ``laser-station schema`` prints them. Unknown keys,
wrong types and values out of range are refused with a :class:`ScenarioError` whose one-line
message names the dotted key, the value and what is allowed
(:mod:`~laser_station.scenario.validation`). The defaults are the thesis baseline
(:mod:`laser_station.thesis.baseline`).

The rooms: ``schema`` (sections, fields, units, help texts, :func:`schema_rows`), ``errors``
(:class:`ScenarioError`, the one-line messages), ``validation`` (one value, the rules across
keys), ``network`` (the ``stations:`` list), ``resolve`` (a TLE or OMM through SGP4, a
space-weather file) and ``loading`` (the YAML file, ``--set``, :func:`load_scenario`,
:func:`build_scenario`, :func:`with_overrides`). The names other layers use are here.
"""

from laser_station.scenario.errors import ScenarioError, cut_text, error_line
from laser_station.scenario.loading import (
    build_scenario,
    load_scenario,
    parse_override,
    with_overrides,
)
from laser_station.scenario.network import MAX_STATIONS
from laser_station.scenario.schema import NULL_WITH_CATALOG, SECTIONS, Scenario, schema_rows
from laser_station.scenario.validation import check_pulsed_target

__all__ = [
    "MAX_STATIONS",
    "NULL_WITH_CATALOG",
    "SECTIONS",
    "Scenario",
    "ScenarioError",
    "build_scenario",
    "check_pulsed_target",
    "cut_text",
    "error_line",
    "load_scenario",
    "parse_override",
    "schema_rows",
    "with_overrides",
]
