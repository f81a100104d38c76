"""Loading a scenario: the YAML file (with its limits), ``--set`` overrides, the steps.

:func:`load_scenario` reads a file or a mapping and the overrides into ``{dotted_key:
value}``; :func:`build_scenario` makes the Scenario from it in four steps: every key against
the schema (:mod:`~laser_station.scenario.validation`, the ``stations:`` list by
:mod:`~laser_station.scenario.network`), a catalogued orbit resolved
(:mod:`~laser_station.scenario.resolve`), the rules across keys, the space-weather file
resolved. :func:`with_overrides` rebuilds a Scenario with keys replaced (a study's runs).
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any

import yaml

from laser_station.scenario.errors import ScenarioError, cut_text, short_repr
from laser_station.scenario.network import parse_stations
from laser_station.scenario.resolve import resolve_orbit, resolve_space_weather
from laser_station.scenario.schema import (
    CATALOG_KEYS,
    ELEMENT_KEYS,
    METADATA,
    SECTIONS,
    Scenario,
    allowed_text,
)
from laser_station.scenario.validation import check_rules, check_value, is_null

# Text keys whose null a ROS parameter file writes as "", refused so in a scenario or --set.
_BLANK_IS_NOT_NULL = ("orbit.tle_line1", "orbit.tle_line2", "orbit.omm_file",
                      "atmosphere.space_weather_file")
# Paths read relative to the scenario file's folder.
_FILE_KEYS = (("orbit", "omm_file"), ("atmosphere", "space_weather_file"))


#: A scenario file or a --set value larger than this is refused before it is parsed (the
#: largest real one, a 20-station network, is about 4 kB).
MAX_SCENARIO_BYTES = 1_000_000


class _ScenarioLoader(yaml.SafeLoader):
    """YAML without anchors and aliases (a scenario needs none; an alias bomb would expand
    into gigabytes when the scenario is walked) and with a bounded depth."""

    MAX_DEPTH = 50

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed in "
                                              "a scenario", event.start_mark)
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > self.MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested more than "
                                                  f"{self.MAX_DEPTH} levels deep",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _load_yaml(text: str):
    return yaml.load(text, Loader=_ScenarioLoader)  # noqa: S506 - a SafeLoader subclass


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``section.key=value``; the value is read as YAML (``30``, ``true``, ``null``)."""
    if "=" not in text:
        raise ScenarioError(f"--set {short_repr(text, 80)}; expected section.key=value")
    if len(text) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"--set {short_repr(text, 40)}: {len(text)} characters; at most "
                            f"{MAX_SCENARIO_BYTES}")
    key, raw = text.split("=", 1)
    key = key.strip()
    try:
        value = _load_yaml(raw) if raw.strip() else ""
    except yaml.composer.ComposerError as exc:
        raise ScenarioError(f"--set {short_repr(key, 60)}: {exc.problem}") from None
    except (yaml.YAMLError, ValueError, RecursionError):  # ValueError: a date-like non-date
        value = raw
    return key, value


def load_scenario(source: str | Path | dict | None = None,
                  overrides: list[str] | dict | None = None) -> Scenario:
    """Read, merge and validate a scenario.

    Parameters
    ----------
    source : path, dict or None
        A YAML file, an already parsed mapping, or None for the schema defaults. A file
        that sets no ``output.name`` is named after itself (its stem: ``default`` for
        ``config/default.yaml``).
    overrides : list of "section.key=value" strings, or a {dotted_key: value} dict
        Applied after the file (``--set``).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        One line naming the key, the value and what is allowed.
    """
    if source is None:
        data = {}
    elif isinstance(source, dict):
        data = source
    else:
        path = Path(source)
        if not path.is_file():
            raise ScenarioError(f"scenario file {short_repr(str(path), 120)} does not exist")
        size = path.stat().st_size
        if size > MAX_SCENARIO_BYTES:
            raise ScenarioError(f"scenario file {short_repr(str(path), 120)} is {size} bytes; a "
                                f"scenario is at most {MAX_SCENARIO_BYTES}")
        try:
            data = _load_yaml(path.read_text()) or {}
        except yaml.composer.ComposerError as exc:
            line = getattr(getattr(exc, "problem_mark", None), "line", None)
            where = f" (line {line + 1})" if line is not None else ""
            raise ScenarioError(f"scenario file {short_repr(str(path), 120)}{where}: "
                                f"{exc.problem}") from None
        except UnicodeDecodeError:
            raise ScenarioError(f"scenario file {short_repr(str(path), 120)} is not UTF-8 "
                                "text") from None
        except (ValueError, OverflowError) as exc:  # a date-like value that is no date
            raise ScenarioError(f"scenario file {short_repr(str(path), 120)}: "
                                f"{short_repr(str(exc), 120)}") from None
        except (yaml.YAMLError, RecursionError) as exc:
            line = getattr(getattr(exc, "problem_mark", None), "line", None)
            where = f" (line {line + 1})" if line is not None else ""
            raise ScenarioError(f"scenario file {short_repr(str(path), 120)} is not valid "
                                f"YAML{where}") from None
    if not isinstance(data, dict):
        raise ScenarioError("scenario: expected a mapping of sections "
                            f"({', '.join(SECTIONS)}), got {type(data).__name__}")
    flat: dict[str, Any] = {}
    if "stations" in data:
        flat["stations"] = data["stations"]
    for section, body in data.items():
        if section == "stations":
            continue
        if section not in SECTIONS:
            raise ScenarioError(f"{section} = ...; unknown section, expected one of "
                                f"{', '.join(SECTIONS)}, stations")
        if body is None:
            continue
        if not isinstance(body, dict):
            raise ScenarioError(f"{cut_text(section)} = {short_repr(body)}; expected a mapping of "
                                "keys")
        for key, value in body.items():
            if (section, key) in _FILE_KEYS and isinstance(value, str) and value \
                    and source is not None and not isinstance(source, dict) \
                    and not Path(value).expanduser().is_absolute():
                value = str(Path(source).parent / value)  # beside the scenario file
            flat[f"{section}.{key}"] = value
    if source is not None and not isinstance(source, dict) and "output.name" not in flat:
        flat["output.name"] = Path(source).stem  # the plots' titles say which file was run
    if isinstance(overrides, dict):
        flat.update(overrides)
    else:
        for text in overrides or []:
            key, value = parse_override(text)
            flat[key] = value
    for key in _BLANK_IS_NOT_NULL:
        value = flat.get(key)
        if isinstance(value, str) and not value.strip():
            # A ROS parameter file writes null text as "" (build_scenario reads it back so);
            # written by a person it is a file or line left out by mistake, not null.
            raise ScenarioError(f"{key} = {value!r}; expected "
                                f"{allowed_text(METADATA[key]).replace(' or null', '')}, or "
                                "null (not an empty string)")
    return build_scenario(flat)


def build_scenario(flat: dict[str, Any]) -> Scenario:
    """Validate ``{dotted_key: value}`` over the defaults, resolve a catalogued orbit, check
    the rules across keys and resolve a space-weather file (each refusal one line)."""
    scenario, given = _checked_keys(flat)
    scenario, hp_km = resolve_orbit(scenario, given)
    check_rules(scenario, given, hp_km)
    return resolve_space_weather(scenario)


def _checked_keys(flat: dict[str, Any]) -> tuple[Scenario, set[str]]:
    """Every key of ``flat`` checked against the schema: the Scenario over the defaults, and
    the keys counted as given."""
    values: dict[str, dict[str, Any]] = {s: {} for s in SECTIONS}
    flat = dict(flat)
    stations = parse_stations(flat.pop("stations")) if "stations" in flat else ()
    if stations:
        given = sorted(k for k in flat if k.startswith("station."))
        if given:
            raise ScenarioError(f"{given[0]} = {short_repr(flat[given[0]])}; expected no "
                                "station section beside a stations: list (one or the other)")
    if any(not is_null(flat.get(f"orbit.{k}")) for k in CATALOG_KEYS):
        # With an element set the orbit elements are not used: left null (as to_dict writes
        # them, and NaN in a ROS parameter file) they count as not given.
        flat = {k: v for k, v in flat.items()
                if not (k.startswith("orbit.") and k[6:] in ELEMENT_KEYS and is_null(v))}
    for key, value in flat.items():
        if key not in METADATA:
            section = key.split(".", 1)[0]
            given = f"{cut_text(key, 80)} = {short_repr(value, 40)}; unknown key"
            if section in SECTIONS:
                names = [f.name for f in fields(SECTIONS[section])]
                keys = ", ".join(names)
                if len(keys) > 150:  # a long section: the nearest names, and where the rest are
                    import difflib
                    near = difflib.get_close_matches(key.split(".", 1)[1], names, n=3)
                    keys = (f"did you mean {' or '.join(f'{section}.{n}' for n in near)}? "
                            if near else "") + "(`laser-station schema` lists every key)"
                    raise ScenarioError(f"{given}; {keys}")
                raise ScenarioError(f"{given}, {section} has: {keys}")
            raise ScenarioError(f"{given}, expected section.key with a section in "
                                f"{', '.join(SECTIONS)}")
        section, name = key.split(".", 1)
        values[section][name] = check_value(key, value, METADATA[key])
    scenario = Scenario(**{sec: SECTIONS[sec](**v) for sec, v in values.items()},
                        stations=stations)
    return scenario, set(flat)


def with_overrides(s: Scenario, flat: dict[str, Any]) -> Scenario:
    """A copy of ``s`` with ``{dotted_key: value}`` replaced and validated again."""
    d = s.to_dict()
    base = {f"{sec}.{k}": v for sec, body in d.items() if sec != "stations"
            for k, v in body.items()}
    if "stations" in d:
        base["stations"] = d["stations"]
    if s.orbit.semi_major_axis_km is not None:
        base.pop("orbit.altitude_km")
    base = {k: v for k, v in base.items()  # null elements of a TLE/OMM target: the defaults
            if not (k.startswith("orbit.") and k[6:] in ELEMENT_KEYS and v is None)}
    new_set = any(f"orbit.{k}" in flat for k in CATALOG_KEYS)
    if new_set and "orbit.epoch_utc" not in flat:
        # Another element set: its own epoch (the old one was filled from the old set, or
        # given for it), unless the override gives one.
        base.pop("orbit.epoch_utc", None)
    base.update(flat)
    return build_scenario(base)


