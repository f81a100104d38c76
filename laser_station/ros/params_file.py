"""The ROS 2 parameter file of a run: a scenario's keys, node by node.

Scenario keys become ROS parameters with the same dotted names (``laser.min_elevation_deg``);
a null travels as NaN or "" (ROS parameters have no null). The file has the
``node_name: ros__parameters:`` layout; the nodes declare and read the same keys
(``nodes/base.py``). Plain YAML: writing one needs no rclpy.
"""

from __future__ import annotations

from dataclasses import fields
import math

import yaml

from laser_station.scenario import SECTIONS, Scenario


def to_param(value, kind):
    """A scenario value as a ROS parameter value (``kind``: the schema field's kind)."""
    if value is None:
        # ROS parameters have no null: NaN for numbers, "" for text (the schema reads both
        # back as null), so a key keeps its type whether or not a scenario sets it.
        return "" if kind in ("str", "datetime", "tle", "path") else math.nan
    if kind == "float":
        return float(value)
    return value


def scenario_parameters(s: Scenario, sections) -> dict:
    """{section: {key: ROS parameter value}} for the given sections, and ``stations``: the
    network as YAML text ("" without one; ROS parameters hold no list of mappings)."""
    out = {"stations": yaml.safe_dump(s.to_dict()["stations"]) if s.is_network else ""}
    for section in sections:
        body = {}
        for f in fields(SECTIONS[section]):
            body[f.name] = to_param(getattr(getattr(s, section), f.name), f.metadata["kind"])
        out[section] = body
    return out


def write_params_file(path, s: Scenario, nodes: dict) -> None:
    """Write a ROS 2 parameter file: ``{node_name: {ros__parameters: ...}}``.

    Parameters
    ----------
    path : path-like
    s : Scenario
    nodes : {node_name: (sections, extra_parameters_dict) or (sections, extra, scenario)}
        A third item is the node's own scenario (a station's one-station view).
    """
    doc = {}
    for name, (sections, extra, *own) in nodes.items():
        params = scenario_parameters(own[0] if own else s, sections)
        params.update(extra or {})
        doc[name] = {"ros__parameters": params}
    with open(path, "w") as fh:
        yaml.dump(doc, fh, Dumper=_NoAliasDumper, sort_keys=False)


class _NoAliasDumper(yaml.SafeDumper):
    """rcl's parameter-file parser refuses YAML aliases: write every value out."""

    def ignore_aliases(self, data):
        return True
