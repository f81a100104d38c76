"""The commands that print a table: ``passes`` (the predicted passes over each station),
``budget`` (the pulsed laser's link budget) and ``schema`` (every scenario key)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from laser_station.commands import common
from laser_station.scenario import (
    ScenarioError,
    check_pulsed_target,
    cut_text,
    load_scenario,
    schema_rows,
)


def passes(args) -> int:
    """``laser-station passes``: the table on stdout, and the CSV file if asked."""
    from laser_station.app import passes

    scenario = load_scenario(args.scenario, args.overrides)
    part = None if args.csv is None else common.csv_target(args.csv)
    try:
        try:
            prediction = passes.predict(scenario, days=args.days, station=args.station,
                                        propagator=args.propagator)
        except RuntimeError as exc:
            common.error(exc)
            return common.EXIT_FAILED
        print(passes.format_table(prediction))
        if part is not None:
            part.close()
            try:
                passes.write_csv(prediction, part.name)
                common.publish(Path(part.name), args.csv)
            except OSError as exc:  # a full disk: the file is not left half-written
                common.error(f"--csv {cut_text(str(args.csv))}: writing failed "
                             f"({exc.strerror or exc}); nothing was written")
                return common.EXIT_FAILED
            part = None
            print(f"wrote: {args.csv}")
    finally:
        if part is not None:
            part.close()
            Path(part.name).unlink(missing_ok=True)
    return common.EXIT_OK


def budget(args) -> int:
    """``laser-station budget``: the table (or JSON) at one geometry or along the first
    pass."""
    from laser_station.app import budget

    scenario = load_scenario(args.scenario, args.overrides)
    check_pulsed_target(scenario)  # the budget is the pulsed laser's, whatever laser.model
    names = scenario.station_names()
    if args.station is not None and args.station not in names:
        raise ScenarioError(f"--station {cut_text(args.station, 60)!r}; expected one of the "
                            f"scenario's stations: {cut_text(', '.join(names), 160)}")
    if (args.range_km is None) != (args.elevation_deg is None):
        raise ScenarioError("--range-km and --elevation-deg go together (or neither: along "
                            "the first pass)")
    if args.range_km is not None:
        # At least a metre: at 1e-300 km the spot's area underflowed to 0 (ZeroDivisionError).
        if not (math.isfinite(args.range_km) and 1.0e-3 <= args.range_km <= 1.0e5):
            raise ScenarioError(f"--range-km {args.range_km!r}; expected 0 < value <= 1e5 km "
                                "(and at least 0.001 km)")
        if not (math.isfinite(args.elevation_deg) and 0.0 < args.elevation_deg <= 90.0):
            raise ScenarioError(f"--elevation-deg {args.elevation_deg!r}; expected "
                                "0 < value <= 90 deg")
        view = scenario.for_station(args.station or scenario.station_names()[0])
        rows = [budget.at(view, args.range_km * 1e3, math.radians(args.elevation_deg))]
        pass_info = None
    else:
        pass_info, rows = budget.along_first_pass(scenario, args.station)
    if args.json:
        best = max(rows, key=lambda r: r["delta_v_per_pulse_m_s"])
        out = dict(best)
        if pass_info is not None:
            out.update(station=pass_info["station"], pass_aos_s=pass_info["aos_s"],
                       pass_los_s=pass_info["los_s"], along_pass=rows)
        print(json.dumps(_json_safe(out), indent=2, allow_nan=False))
    else:
        if pass_info is not None:
            print(f"first pass over {pass_info['station']}: AOS {pass_info['aos_utc']}, "
                  f"max elevation {pass_info['max_elevation_deg']:.1f} deg")
        print(budget.format_table(rows))
    return common.EXIT_OK


def _json_safe(value):
    """``value`` with every non-finite float as None (JSON has no NaN or Infinity: a target
    that never melts has no time to melting)."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) or getattr(getattr(value, "dtype", None), "kind", "") == "f":
        x = float(value)  # a numpy float as well
        return x if math.isfinite(x) else None
    return value


def schema(args) -> int:
    """``laser-station schema``: every scenario key, as text or a markdown table."""
    rows = list(schema_rows())
    if args.format == "markdown":
        print("| key | default | unit | allowed | meaning |")
        print("| --- | --- | --- | --- | --- |")
        for key, default, unit, allowed, doc in rows:
            print(f"| `{key}` | `{json.dumps(default)}` | {unit} | {allowed} | {doc} |")
    else:
        for key, default, unit, allowed, doc in rows:
            print(f"{key} = {json.dumps(default)}  [{unit or '-'}]  {doc}; {allowed}")
    return common.EXIT_OK

