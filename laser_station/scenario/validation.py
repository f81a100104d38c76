"""The scenario's validation: one value against its schema entry, and the rules across keys.

:func:`check_value` reads and normalises one value (numbers YAML 1.1 reads as strings, a
pasted TLE line's newline) or refuses it in one line naming the key, the value and what is
allowed; :func:`check_rules` holds what no single key can say (circular start or full
elements, the stop below the start, duty cycles, NRLMSIS's activity, the pulsed model's
domain, :func:`check_pulsed_target`).
"""

from __future__ import annotations

from dataclasses import replace
import math
import re
from typing import Any

from laser_station.physics.laser import mean_projected_area_m2
from laser_station.scenario.errors import ScenarioError, short_repr
from laser_station.scenario.schema import (
    ACTIVITY_KEYS,
    R_EARTH_WGS84_km,
    Scenario,
    allowed_text,
)

_TEXT_KINDS = ("str", "datetime", "tle", "path")
#: The UTC days that ended with a leap second, 23:59:60 (IERS Bulletin C; none since 2016).
LEAP_SECOND_DAYS = frozenset((
    "1972-06-30", "1972-12-31", "1973-12-31", "1974-12-31", "1975-12-31", "1976-12-31",
    "1977-12-31", "1978-12-31", "1979-12-31", "1981-06-30", "1982-06-30", "1983-06-30",
    "1985-06-30", "1987-12-31", "1989-12-31", "1990-12-31", "1992-06-30", "1993-06-30",
    "1994-06-30", "1995-12-31", "1997-06-30", "1998-12-31", "2005-12-31", "2008-12-31",
    "2012-06-30", "2015-06-30", "2016-12-31"))


def is_null(value: Any) -> bool:
    """None, "" and NaN: what a scenario, ``--set`` or a ROS parameter file writes as null."""
    return value is None or value == "" or (isinstance(value, float) and math.isnan(value))


def check_value(key: str, value: Any, m: dict) -> Any:
    """Validate and normalise one value, or raise a one-line ScenarioError."""
    def fail():
        raise ScenarioError(f"{key} = {short_repr(value, 80)}; expected {allowed_text(m)}")

    kind = m["kind"]
    if value is None or (kind in _TEXT_KINDS and m["nullable"] and is_null(value)):
        # "" and NaN stand for null in a text key: a ROS parameter file writes null as NaN.
        if m["nullable"]:
            return None
        fail()
    if kind == "bool":
        if not isinstance(value, bool):
            fail()
        return value
    if kind in _TEXT_KINDS:
        if not isinstance(value, str) or not value.strip():
            if kind == "datetime" and hasattr(value, "isoformat"):
                value = value.isoformat()  # YAML parses unquoted timestamps itself
            else:
                fail()
        if m["choices"] and value not in m["choices"]:
            fail()
        if kind == "datetime":
            from laser_station.physics.frames import julian_date_from_iso
            try:
                julian_date_from_iso(value)
            except (ValueError, OverflowError):  # OverflowError: year 1 minus an offset
                fail()
            leap = re.search(r"(\d{4}-\d{2}-\d{2})T(\d{2}):(\d{2}):60", value)
            if leap and not (leap.group(2, 3) == ("23", "59") and leap.group(1) in LEAP_SECOND_DAYS
                             and re.search(r"(Z|[+-]00:?00)$", value)):
                raise ScenarioError(f"{key} = {short_repr(value, 80)}; second 60 exists only at "
                                    "23:59:60 UTC of a day that had a leap second (IERS "
                                    "Bulletin C; the last was 2016-12-31)")
        if kind == "tle":
            return value.rstrip()  # a pasted line's newline or trailing blanks
        return value
    if kind == "vector3":
        if (not isinstance(value, (list, tuple)) or len(value) != 3
                or not all(isinstance(x, (int, float, str)) and not isinstance(x, bool)
                           and not (isinstance(x, str) and len(x) > 100) for x in value)):
            fail()
        try:  # a string: YAML 1.1 reads 1e-3 (no point) as one, as in a number key
            vector = [float(x) for x in value]
        except (ValueError, OverflowError):  # no number; an integer of hundreds of digits
            fail()
        if not all(math.isfinite(x) for x in vector) or not any(vector):
            fail()
        # Normalised as v / |v|: |v| must neither underflow to 0 nor overflow to inf.
        norm = math.hypot(*vector)
        if not 1e-150 < norm < 1e150:
            raise ScenarioError(f"{key} = {short_repr(value, 80)}; expected {allowed_text(m)}, "
                                "with a length between 1e-150 and 1e150 (it gives a direction "
                                "only: write it as, e.g., [1, 0, 0])")
        return vector
    if isinstance(value, str):
        # YAML 1.1 reads 5.0e5 (no exponent sign) as a string: accept numbers written so.
        if len(value) > 100:  # no number is written with more digits than that
            fail()
        try:
            value = float(value) if kind == "float" else int(value)
        except ValueError:
            fail()
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail()
    if kind == "int":
        if isinstance(value, float):
            if not value.is_integer():
                fail()
            value = int(value)
        if abs(value) > 2**63:  # beyond any range of the schema, and of a ROS parameter
            fail()
    else:
        try:
            value = float(value)
        except OverflowError:  # an integer of hundreds of digits
            fail()
    if not math.isfinite(value):
        fail()
    lo, hi = m["lo"], m["hi"]
    if lo is not None and (value < lo or (m["lo_open"] and value == lo)):
        fail()
    if hi is not None and (value > hi or (m["hi_open"] and value == hi)):
        fail()
    return value


def check_rules(s: Scenario, given: set[str], hp_km: float | None = None) -> None:
    """Rules across keys; ``hp_km``: the start's perigee altitude where an element set gave it."""
    o = s.orbit
    if hp_km is not None:
        rp_km = hp_km + R_EARTH_WGS84_km
    elif o.semi_major_axis_km is not None:
        if "orbit.altitude_km" in given and o.altitude_km is not None:
            raise ScenarioError(f"orbit.altitude_km = {o.altitude_km!r}; expected null when "
                                "orbit.semi_major_axis_km is given (circular start or full "
                                "elements, not both)")
        a_km = o.semi_major_axis_km
        rp_km = a_km * (1.0 - o.eccentricity)
    elif o.altitude_km is not None:
        if o.eccentricity != 0.0:
            raise ScenarioError(f"orbit.eccentricity = {o.eccentricity!r}; expected 0 with "
                                "orbit.altitude_km (give orbit.semi_major_axis_km for an "
                                "eccentric orbit)")
        rp_km = R_EARTH_WGS84_km + o.altitude_km
    else:
        raise ScenarioError("orbit.altitude_km = None; expected a number of km, or give "
                            "orbit.semi_major_axis_km")
    hp_km = rp_km - R_EARTH_WGS84_km
    # At least a metre below: the start's perigee from its state carries rounding, and a
    # target at the start altitude would "de-orbit" at t = 0.
    if hp_km <= s.stop.perigee_altitude_km + 1e-3:
        raise ScenarioError(f"stop.perigee_altitude_km = {s.stop.perigee_altitude_km!r}; "
                            f"expected at least 1 m below the initial perigee altitude "
                            f"{hp_km:.3f} km")
    la = s.laser
    # A pulse train cannot be on for more than all of the time (duty cycle tau f <= 1).
    for tau_s, key in ((la.pulse_duration_ns * 1e-9, "laser.pulse_duration_ns"),
                       (la.pulse_duration_s, "laser.pulse_duration_s")):
        if tau_s * la.repetition_rate_Hz > 1.0:
            raise ScenarioError(f"{key} = {getattr(la, key.split('.')[1])!r} with "
                                f"laser.repetition_rate_Hz = {la.repetition_rate_Hz!r}; "
                                f"expected a duty cycle tau f <= 1 (here "
                                f"{tau_s * la.repetition_rate_Hz:.3g})")
    ig = s.integrator
    if ig.policy == "fixed" and ig.fine_step_s > la.max_engagement_s / 10.0:
        raise ScenarioError(f"integrator.fine_step_s = {ig.fine_step_s!r}; expected at most "
                            f"laser.max_engagement_s / 10 = {la.max_engagement_s / 10.0:g} s "
                            "with integrator.policy fixed (a coarser step cannot resolve an "
                            "engagement: the line of sight is held over it); or use "
                            "integrator.policy events")
    at = s.atmosphere
    if at.model == "nrlmsis":
        given = [k for k in ACTIVITY_KEYS if getattr(at, k) is not None]
        if at.space_weather_file is not None and given:
            raise ScenarioError(
                f"atmosphere.{given[0]} = {getattr(at, given[0])!r}; expected null with "
                "atmosphere.space_weather_file (the file gives F10.7, F10.7a and Ap for each "
                f"day): drop {', '.join('atmosphere.' + k for k in given)} or the file")
        missing = [k for k in ACTIVITY_KEYS if getattr(at, k) is None]
        if at.space_weather_file is None and missing:
            raise ScenarioError(f"atmosphere.{missing[0]} = None; expected a number with "
                                "atmosphere.model nrlmsis (give atmosphere.f107_sfu, "
                                "f107a_sfu and ap: the run's solar and geomagnetic activity, "
                                "or atmosphere.space_weather_file)")
    if la.model == "pulsed" or any(st.laser.get("model") == "pulsed" for st in s.stations):
        check_pulsed_target(s)
    if s.integrator.fine_step_s > s.integrator.step_s:
        raise ScenarioError(f"integrator.fine_step_s = {s.integrator.fine_step_s!r}; expected "
                            f"<= integrator.step_s = {s.integrator.step_s!r} s")


#: The pulsed laser model's target: its mean projected area at most this (physics.beam's
#: target_area_m2; its surface, four times that for a convex body by Cauchy's formula, is
#: then within physics.ablation's radiating_area_m2 <= 1e4 m^2).
PULSED_MAX_PROJECTED_m2 = 1.0e3
#: ... and at least this: a micrometre grain (a sphere of radius 1e-300 m has an area of 0,
#: and the fluence it intercepts per unit area divided by zero).
PULSED_MIN_PROJECTED_m2 = 1.0e-12
#: The pulsed model's repetition rate and mean laser power at most these (physics.ablation's
#: domain: repetition_rate_Hz <= 1e6 Hz, heating_power_W <= 1e9 W, which a target heated by
#: every joule of E f stays within; the schema's repetition_rate_Hz reaches 1e9 for
#: intensity_from: pulse). LODR's 10 kJ at 10 Hz is 1e5 W.
PULSED_MAX_RATE_Hz = 1.0e6
PULSED_MAX_POWER_W = 1.0e9
_SIZE_KEYS = {"sphere": "debris.radius_m", "cube": "debris.side_m",
              "plate": "debris.plate_area_m2"}


def check_pulsed_target(s: Scenario) -> None:
    """A one-line ScenarioError if the debris or a laser is outside the pulsed laser model
    (``laser.model: pulsed`` and ``laser-station budget``): the target's size (naming its size
    key), the repetition rate or the mean power E f of ``laser`` or a station's laser."""
    d = s.debris
    projected = mean_projected_area_m2(d.shape, radius_m=d.radius_m, side_m=d.side_m,
                                       plate_area_m2=d.plate_area_m2)
    if not PULSED_MIN_PROJECTED_m2 <= projected <= PULSED_MAX_PROJECTED_m2:
        key = _SIZE_KEYS[d.shape]
        bound = (f"at most {PULSED_MAX_PROJECTED_m2:g}" if projected > 1.0 else
                 f"at least {PULSED_MIN_PROJECTED_m2:g}")
        raise ScenarioError(f"{key} = {s.get(key)!r}; expected a target the pulsed laser model "
                            f"covers, {bound} m^2 mean projected area (this {d.shape}: "
                            f"{projected:.4g} m^2)")
    lasers = [("laser.", s.laser, {})] + [(f"stations[{st.name}].laser.",
                                           replace(s.laser, **st.laser), st.laser)
                                          for st in s.stations]
    for prefix, la, own in lasers:
        # The key that set each value: the station's override, or laser.*.
        rate_key, energy_key = (("laser." if n not in own else prefix) + n
                                for n in ("repetition_rate_Hz", "pulse_energy_J"))
        if la.repetition_rate_Hz > PULSED_MAX_RATE_Hz:
            raise ScenarioError(f"{rate_key} = {la.repetition_rate_Hz!r}; expected at most "
                                f"{PULSED_MAX_RATE_Hz:g} Hz with the pulsed laser model (its "
                                "ablation and heating domain)")
        if la.pulse_energy_J * la.repetition_rate_Hz > PULSED_MAX_POWER_W:
            raise ScenarioError(f"{energy_key} = {la.pulse_energy_J!r} with "
                                f"{rate_key} = {la.repetition_rate_Hz!r}; "
                                f"expected a mean power E f of at most {PULSED_MAX_POWER_W:g} W "
                                f"with the pulsed laser model (here "
                                f"{la.pulse_energy_J * la.repetition_rate_Hz:.3g} W)")
