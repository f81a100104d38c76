"""The scenario: one validated schema for the engine, the nodes and the orchestrator.

A scenario is a YAML file with the sections ``debris``, ``orbit``, ``station``, ``laser``,
``atmosphere``, ``gravity``, ``stop``, ``integrator`` and ``output``. Every key has a default, a
unit (in its name), bounds and a one-line description, all written once here;
``laser-station schema`` prints them. Unknown keys, wrong types and values out of range are
refused with a :class:`ScenarioError` whose one-line message names the dotted key, the value and
what is allowed. The defaults are the thesis baseline (:mod:`laser_station.thesis.baseline`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
import math
from pathlib import Path
import re
from typing import Any

import yaml

from laser_station.thesis.baseline import (
    DRAG_COEFFICIENT,
    EPOCH_UTC,
    MAX_ENGAGEMENTS_PER_PASS,
    STATION_NAME,
    ARGUMENT_OF_LATITUDE_deg,
    COUPLING_N_per_W,
    DENSITY0_ALTITUDE_km,
    DENSITY0_kg_m3,
    ENGAGEMENT_s,
    FINE_STEP_s,
    INCLINATION_deg,
    INTENSITY_W_m2,
    MASS_kg,
    MAX_DURATION_s,
    MIN_ELEVATION_deg,
    RAAN_deg,
    RADIUS_m,
    START_ALTITUDE_km,
    STATION_LATITUDE_deg,
    STATION_LONGITUDE_deg,
    STEP_s,
    TARGET_PERIGEE_ALTITUDE_km,
)


class ScenarioError(ValueError):
    """A scenario key is unknown, of the wrong type or out of range (message: one line)."""


def _p(default, unit: str, doc: str, *, lo=None, hi=None, lo_open=False, hi_open=False,
       choices=None, nullable=False, kind=None):
    """A schema entry: a dataclass field whose metadata carries unit, bounds and description."""
    meta = dict(unit=unit, doc=doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                choices=choices, nullable=nullable, kind=kind or type(default).__name__)
    if isinstance(default, list):
        return field(default_factory=lambda: list(default), metadata=meta)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class Debris:
    """The debris object."""

    shape: str = _p("sphere", "", "target shape", choices=("sphere", "cube", "plate"))
    mass_kg: float = _p(MASS_kg, "kg", "mass", lo=0.0, lo_open=True, hi=1.0e5)
    radius_m: float = _p(RADIUS_m, "m", "sphere radius", lo=0.0, lo_open=True, hi=100.0)
    side_m: float = _p(0.0805996, "m", "cube side (default: the equal-mass, equal-density cube "
                       "of the default sphere, cbrt(4 pi / 3) R)", lo=0.0, lo_open=True, hi=100.0)
    plate_area_m2: float = _p(0.01, "m^2", "flat plate area (one face)", lo=0.0, lo_open=True,
                              hi=1.0e4)
    plate_normal_eci: list = _p([1.0, 0.0, 0.0], "", "flat plate normal in eci (held fixed)",
                                kind="vector3")
    drag_coefficient: float = _p(DRAG_COEFFICIENT, "", "drag coefficient Cd", lo=0.0, hi=10.0)
    drag_area_m2: float = _p(None, "m^2", "drag reference area; null: from the shape (sphere "
                             "pi R^2, tumbling cube 1.5 s^2, tumbling plate A/2)", lo=0.0,
                             lo_open=True, hi=1.0e4, nullable=True, kind="float")
    material: str = _p("aluminium", "", "debris material (ablation and thermal constants, "
                       "laser.model pulsed)", choices=("aluminium",))


@dataclass(frozen=True)
class Orbit:
    """The initial orbit, in the inertial frame "eci" (true equator, mean equinox of date).

    Either elements (``altitude_km`` or ``semi_major_axis_km`` and the angles) or a catalogued
    object's element set (``tle_line1`` + ``tle_line2``, or ``omm_file``), whose start state is
    SGP4's TEME state (:mod:`laser_station.physics.catalog`); with an element set the element
    keys are null and ``epoch_utc`` is the effective epoch (the element epoch if not given).
    """

    epoch_utc: str = _p(EPOCH_UTC, "", "scenario epoch, ISO 8601 UTC (with a TLE or OMM: "
                        "default its element epoch; a later one is reached with SGP4)",
                        kind="datetime")
    altitude_km: float = _p(START_ALTITUDE_km, "km", "circular start: altitude above the "
                            "equatorial "
                            "radius (221.863 km = the thesis's 6600 km radius)", lo=80.0,
                            hi=1.0e5, nullable=True, kind="float")
    semi_major_axis_km: float = _p(None, "km", "full elements: semi-major axis (replaces "
                                   "orbit.altitude_km)", lo=6378.137, hi=1.0e6, nullable=True,
                                   kind="float")
    eccentricity: float = _p(0.0, "", "full elements: eccentricity", lo=0.0, hi=1.0,
                             hi_open=True)
    inclination_deg: float = _p(INCLINATION_deg, "deg", "inclination", lo=0.0, hi=180.0)
    raan_deg: float = _p(RAAN_deg, "deg", "right ascension of the ascending node (default: a "
                         "first pass nearly overhead the default station)", lo=-360.0, hi=360.0)
    arg_perigee_deg: float = _p(0.0, "deg", "argument of perigee (circular: 0)", lo=-360.0,
                                hi=360.0)
    true_anomaly_deg: float = _p(ARGUMENT_OF_LATITUDE_deg, "deg", "true anomaly (circular: "
                                 "argument of "
                                 "latitude)", lo=-360.0, hi=360.0)
    tle_line1: str = _p(None, "", "catalogued target: the TLE's line 1 (with orbit.tle_line2; "
                        "the start is SGP4's TEME state, no other orbit.* elements)",
                        nullable=True, kind="tle")
    tle_line2: str = _p(None, "", "catalogued target: the TLE's line 2", nullable=True,
                        kind="tle")
    omm_file: str = _p(None, "", "catalogued target: a CCSDS OMM file, JSON or XML as CelesTrak "
                       "or Space-Track export it (instead of a TLE; relative to the scenario "
                       "file's folder)", nullable=True, kind="path")


@dataclass(frozen=True)
class Station:
    """The ground station (WGS84 geodetic)."""

    name: str = _p(STATION_NAME, "", "station id (child frame of the track)", kind="str")
    latitude_deg: float = _p(STATION_LATITUDE_deg, "deg", "geodetic latitude", lo=-90.0, hi=90.0)
    longitude_deg: float = _p(STATION_LONGITUDE_deg, "deg", "longitude, east positive", lo=-180.0,
                              hi=360.0)
    altitude_m: float = _p(0.0, "m", "height above the WGS84 ellipsoid", lo=-500.0, hi=9000.0)


@dataclass(frozen=True)
class Laser:
    """The pulsed laser and its engagement policy."""

    coupling_N_per_W: float = _p(COUPLING_N_per_W, "N/W", "momentum coupling Cm (2 dyne/W = 2e-5 "
                                 "N/W)",
                                 lo=0.0, hi=1.0e-2)
    intensity_from: str = _p("direct", "", "direct: laser.intensity_W_m2; pulse: pulse duration "
                             "x peak intensity x repetition rate", choices=("direct", "pulse"))
    intensity_W_m2: float = _p(INTENSITY_W_m2, "W/m^2", "average intensity at the target (50 "
                               "W/cm^2)",
                               lo=0.0, hi=1.0e12)
    pulse_duration_ns: float = _p(5.0, "ns", "pulse duration tau (intensity_from: pulse)",
                                  lo=0.0, hi=1.0e9)
    peak_intensity_W_m2: float = _p(1.0e13, "W/m^2", "peak intensity at the target "
                                    "(intensity_from: pulse)", lo=0.0, hi=1.0e20)
    repetition_rate_Hz: float = _p(10.0, "Hz", "pulse repetition rate (intensity_from: pulse)",
                                   lo=0.0, hi=1.0e9)
    min_elevation_deg: float = _p(MIN_ELEVATION_deg, "deg", "epsilon: fire only above this "
                                  "elevation",
                                  lo=0.0, hi=90.0, hi_open=True)
    max_engagement_s: float = _p(ENGAGEMENT_s, "s", "longest single engagement", lo=0.0,
                                 lo_open=True,
                                 hi=1.0e5)
    max_engagements_per_pass: int = _p(MAX_ENGAGEMENTS_PER_PASS, "", "engagements allowed in one "
                                       "pass", lo=0, hi=1000)
    engagement_gap_s: float = _p(10.0, "s", "pause between engagements of one pass", lo=0.0,
                                 hi=1.0e5)
    # The laser from its hardware (docs/laser_model.md). The defaults are a LODR-like ground
    # station (Phipps et al. 2012): 10 kJ, 5 ns pulses at 1.064 um from a 10 m aperture.
    model: str = _p("intensity", "", "intensity: a given intensity at the target times Cm (the "
                    "thesis); pulsed: from the hardware below, Cm from the fluence "
                    "(laser-station budget, simulate and run: docs/laser_model.md)",
                    choices=("intensity", "pulsed"))
    pulse_energy_J: float = _p(1.0e4, "J", "pulsed: energy of one pulse at the laser", lo=0.0,
                               lo_open=True, hi=1.0e7)
    pulse_duration_s: float = _p(5.0e-9, "s", "pulsed: pulse duration", lo=1.0e-15, hi=1.0e-3)
    wavelength_m: float = _p(1.064e-6, "m", "pulsed: wavelength, in metres (1.064e-6, not "
                             "1064)", lo=1.0e-7, hi=2.0e-5)
    aperture_m: float = _p(10.0, "m", "pulsed: effective transmitter (beam director) diameter",
                           lo=0.01, hi=100.0)
    beam_quality_M2: float = _p(2.0, "", "pulsed: beam quality M^2", lo=1.0, hi=100.0)
    zenith_transmission: float = _p(0.8, "", "pulsed: one-way atmospheric transmission at the "
                                    "zenith, at the wavelength", lo=0.0, lo_open=True, hi=1.0)
    pointing_jitter_rad: float = _p(1.0e-7, "rad", "pulsed: 1-sigma pointing jitter per axis",
                                    lo=0.0, hi=1.0e-3)
    fried_parameter_m: float = _p(None, "m", "pulsed: Fried parameter r0 at 500 nm at the "
                                  "zenith (turbulence); null: none (adaptive optics)",
                                  lo=1.0e-3, hi=10.0, nullable=True, kind="float")


@dataclass(frozen=True)
class Atmosphere:
    """Atmospheric density and drag."""

    model: str = _p("table", "", "table: Vallado 2013 Table 8-4 piecewise exponential; "
                    "exponential: one scale height; nrlmsis: NRLMSIS 2.1 (pymsis) with the "
                    "three activity keys below or atmosphere.space_weather_file (stepping "
                    "engine and graph; simulate --reference and passes: its daily global mean "
                    "on the epoch day, tabulated); none: no drag",
                    choices=("table", "exponential", "nrlmsis", "none"))
    # NRLMSIS's domain: outside these its daily global mean density stops decreasing with
    # height between 90 and 140 km at some Ap and season (no exponential band fits; f107 1000
    # or 1e-9, or f107a 320 with f107 60, do; probed on 24 days of 2025 at Ap 0 and 400).
    f107_sfu: float = _p(None, "sfu", "nrlmsis: daily F10.7 solar flux (previous day)",
                         lo=60.0, hi=400.0, nullable=True, kind="float")
    f107a_sfu: float = _p(None, "sfu", "nrlmsis: 81-day average F10.7", lo=60.0, hi=300.0,
                          nullable=True, kind="float")
    ap: float = _p(None, "", "nrlmsis: daily geomagnetic Ap index", lo=0.0, hi=400.0,
                   nullable=True, kind="float")
    space_weather_file: str = _p(None, "", "nrlmsis: a CelesTrak SW-All.csv file giving F10.7 "
                                 "(previous day), its 81-day centred mean and Ap for each UTC "
                                 "day, instead of the three keys above (relative to the "
                                 "scenario file's folder)", nullable=True, kind="path")
    anchor_density_kg_m3: float = _p(DENSITY0_kg_m3, "kg/m^3", "scale the model to pass through "
                                     "this "
                                     "density (null: the bare table)", lo=0.0, lo_open=True,
                                     hi=10.0, nullable=True, kind="float")
    anchor_altitude_km: float = _p(DENSITY0_ALTITUDE_km, "km", "altitude of the anchor density "
                                   "(the thesis: "
                                   "1.66e-10 kg/m^3 at 222 km)", lo=0.0, hi=1000.0)
    scale_height_km: float = _p(37.105, "km", "scale height (model: exponential)", lo=0.1,
                                hi=1000.0)
    co_rotating: bool = _p(True, "", "the atmosphere rotates with the Earth")
    height_reference: str = _p("ellipsoid", "", "density altitude above the WGS84 ellipsoid or "
                               "the equatorial sphere (the thesis)",
                               choices=("ellipsoid", "sphere"))


@dataclass(frozen=True)
class Gravity:
    """The gravity field."""

    j2: bool = _p(True, "", "include the J2 zonal term (EGM96)")


@dataclass(frozen=True)
class Stop:
    """When the run ends."""

    perigee_altitude_km: float = _p(TARGET_PERIGEE_ALTITUDE_km, "km", "de-orbited when the "
                                    "perigee altitude "
                                    "(r_p - 6378.137 km) reaches this; not below 80 km "
                                    "(the model is not one of re-entry)", lo=80.0, hi=1.0e5)
    max_duration_s: float = _p(MAX_DURATION_s, "s", "give up after this simulated time (5 days)",
                               lo=0.0, lo_open=True, hi=1.0e9)


@dataclass(frozen=True)
class Integrator:
    """Time stepping of the lockstep engine and tolerance of the reference mode."""

    policy: str = _p("events", "", "events: steps land on every event (epsilon crossings, "
                     "culminations, engagement timers, the perigee target) and grow elsewhere "
                     "as the held forces allow; fixed: step_s far from visibility, fine_step_s "
                     "near and inside it (the thesis's stepping)", choices=("events", "fixed"))
    step_s: float = _p(STEP_s, "s", "fixed: coarse step, far from visibility; events: the "
                       "first step", lo=1.0e-3, hi=600.0)
    fine_step_s: float = _p(FINE_STEP_s, "s", "fixed: fine step near and inside the visibility "
                            "cone; events: the longest step while a pulsed laser fires",
                            lo=1.0e-3, hi=600.0)
    max_step_s: float = _p(600.0, "s", "events: the longest step", lo=1.0e-3, hi=86400.0)
    drag_rtol: float = _p(1.0e-3, "", "events: the largest error of the held drag (and any "
                          "extra force) over one step, relative to its impulse, from the "
                          "first-order hold's second derivative", lo=1.0e-8, hi=0.1)
    reference_rtol: float = _p(1.0e-10, "", "relative tolerance of the reference mode",
                               lo=1.0e-14, hi=1.0e-3)


# Ten rows an orbit outside passes (docs/design.md, "Long runs: the time series and the bag").
DECIMATE_s = 600.0


@dataclass(frozen=True)
class Output:
    """What a run writes beside its figures (which never depend on it)."""

    decimate_s: float = _p(DECIMATE_s, "s", "time series outside passes: one row per this "
                           "much simulated time (every step in a pass, with the steps just "
                           "before and after, and the first and last step, are always kept); "
                           "0: every step", lo=0.0, hi=1.0e7)
    max_rows: int = _p(250_000, "", "the time series' memory bound: when the rows kept "
                       "reach it, every other one is dropped and from then on only every "
                       "second one is kept (summary.json's series says so)", lo=1000,
                       hi=100_000_000)


@dataclass(frozen=True)
class Scenario:
    """A whole scenario. Build it with :func:`load_scenario`."""

    debris: Debris = field(default_factory=Debris)
    orbit: Orbit = field(default_factory=Orbit)
    station: Station = field(default_factory=Station)
    laser: Laser = field(default_factory=Laser)
    atmosphere: Atmosphere = field(default_factory=Atmosphere)
    gravity: Gravity = field(default_factory=Gravity)
    stop: Stop = field(default_factory=Stop)
    integrator: Integrator = field(default_factory=Integrator)
    output: Output = field(default_factory=Output)
    # A station network (the ``stations:`` list); empty: the one ``station`` section.
    stations: tuple = ()

    def to_dict(self) -> dict:
        """Nested plain dict of every key (what ``summary.json`` records as run).

        With a network, ``stations`` is the list as given and ``station`` is left out, so the
        dict loads back into the same scenario.
        """
        out = {f.name: {g.name: getattr(getattr(self, f.name), g.name)
                        for g in fields(getattr(self, f.name))}
               for f in fields(self) if f.name in SECTIONS}
        if self.stations:
            out.pop("station")
            out["stations"] = [st.to_dict() for st in self.stations]
        return out

    @property
    def is_network(self) -> bool:
        """The scenario has a ``stations:`` list (namespaced topics, one node pair each)."""
        return bool(self.stations)

    def station_names(self) -> list[str]:
        """Names of the network's stations, in order (one for the ``station`` section)."""
        return [st.name for st in self.stations] or [self.station.name]

    def for_station(self, name: str) -> "Scenario":
        """The one-station view of station ``name``: its ``station.*`` and its laser."""
        if not self.stations:
            if name != self.station.name:
                raise KeyError(name)
            return self
        spec = next((st for st in self.stations if st.name == name), None)
        if spec is None:
            raise KeyError(name)
        return replace(self, station=spec.station, laser=replace(self.laser, **spec.laser),
                       stations=())

    def station_views(self) -> list["Scenario"]:
        """:meth:`for_station` of every station, in order."""
        return [self.for_station(n) for n in self.station_names()]

    def get(self, dotted_key: str) -> Any:
        """Value of ``section.key``."""
        section, key = dotted_key.split(".", 1)
        return getattr(getattr(self, section), key)


SECTIONS = {f.name: f.default_factory for f in fields(Scenario) if f.name != "stations"}
#: Each dotted key's schema entry (unit, bounds, kind, description).
_METADATA = {f"{s}.{f.name}": f.metadata for s, cls in SECTIONS.items() for f in fields(cls)}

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


def _parse_stations(value: Any) -> tuple:
    """The ``stations:`` list as StationSpecs, or a one-line ScenarioError."""
    if not isinstance(value, (list, tuple)) or not value:
        raise ScenarioError(f"stations = {_short(value)}; expected a non-empty list of "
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
            raise ScenarioError(f"{where} = {_short(item)}; expected a mapping with name, "
                                "latitude_deg, longitude_deg, altitude_m")
        name = item.get("name")
        if not isinstance(name, str) or not _ROS_TOKEN.match(name) or "__" in name:
            raise ScenarioError(f"{where}.name = {_short(name)}; expected a ROS name token "
                                "(letters, digits, underscores; starting with a letter)")
        if name in seen:
            raise ScenarioError(f"{where}.name = {_short(name)}; another station has this name "
                                "(names must be unique)")
        seen.add(name)
        where = f"stations[{name}]"
        site, laser = {}, {}
        for key, v in item.items():
            if key == "laser":
                if not isinstance(v, dict):
                    raise ScenarioError(f"{where}.laser = {_short(v)}; expected a mapping of "
                                        "laser keys")
                for lk, lv in v.items():
                    if lk not in laser_keys:
                        raise ScenarioError(f"{where}.laser.{lk} = {_short(lv)}; unknown key, "
                                            f"laser has: {', '.join(laser_keys)}")
                    laser[lk] = _check(f"{where}.laser.{lk}", lv, laser_keys[lk])
            elif key == "min_elevation_deg":
                laser[key] = _check(f"{where}.{key}", v, laser_keys[key])
            elif key in station_keys:
                site[key] = _check(f"{where}.{key}", v, station_keys[key])
            else:
                raise ScenarioError(f"{where}.{key} = {_short(v)}; unknown key, a station has: "
                                    f"{', '.join(station_keys)}, min_elevation_deg, laser")
        for key in ("latitude_deg", "longitude_deg"):
            if key not in site:
                raise ScenarioError(f"{where}.{key} is missing; every station needs "
                                    "latitude_deg and longitude_deg")
        specs.append(StationSpec(Station(**site), laser))
    return tuple(specs)


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


#: An error is one line of at most this many characters (a value in it is cut).
ERROR_LINE_CHARS = 300


def error_line(message) -> str:
    """``laser-station: error: MESSAGE`` as one line of at most :data:`ERROR_LINE_CHARS`
    (what every command prints on stderr when it fails)."""
    prefix = "laser-station: error: "
    return prefix + cut_text(message, ERROR_LINE_CHARS - len(prefix) - 3)


def cut_text(text, limit: int = 120) -> str:
    """A name, a path or a message on one line, cut to ``limit`` characters: the one helper
    that keeps every error line short (the scenario's, a bag's, a study's)."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit] + "..."


def schema_rows():
    """Yield (dotted_key, default, unit, allowed, description) for every key, in order."""
    for section, cls in SECTIONS.items():
        for f in fields(cls):
            m = f.metadata
            default = f.default_factory() if callable(f.default_factory) else f.default
            yield f"{section}.{f.name}", default, m["unit"], _allowed(m), m["doc"]


def _allowed(m) -> str:
    parts = []
    if m["choices"]:
        parts.append("one of " + ", ".join(m["choices"]))
    elif m["kind"] == "bool":
        parts.append("true or false")
    elif m["kind"] == "vector3":
        parts.append("a list of 3 numbers, not all zero")
    elif m["kind"] == "datetime":
        parts.append("an ISO 8601 UTC time such as 2025-01-01T00:00:00Z")
    elif m["kind"] == "str":
        parts.append("a non-empty string")
    elif m["kind"] == "tle":
        parts.append("a TLE line of 69 characters (checksum in column 69)")
    elif m["kind"] == "path":
        parts.append("a file path")
    else:
        what = "an integer" if m["kind"] == "int" else "a number"
        lo, hi = m["lo"], m["hi"]
        if lo is not None and hi is not None:
            parts.append(f"{what}, {lo:g} {'<' if m['lo_open'] else '<='} value "
                         f"{'<' if m['hi_open'] else '<='} {hi:g}")
        elif lo is not None:
            parts.append(f"{what} {'>' if m['lo_open'] else '>='} {lo:g}")
        else:
            parts.append(what)
        if m["unit"]:
            parts[-1] += f" {m['unit']}"
    if m["nullable"]:
        parts.append("or null")
    return " ".join(parts)


_TEXT_KINDS = ("str", "datetime", "tle", "path")
#: The UTC days that ended with a leap second, 23:59:60 (IERS Bulletin C; none since 2016).
LEAP_SECOND_DAYS = frozenset((
    "1972-06-30", "1972-12-31", "1973-12-31", "1974-12-31", "1975-12-31", "1976-12-31",
    "1977-12-31", "1978-12-31", "1979-12-31", "1981-06-30", "1982-06-30", "1983-06-30",
    "1985-06-30", "1987-12-31", "1989-12-31", "1990-12-31", "1992-06-30", "1993-06-30",
    "1994-06-30", "1995-12-31", "1997-06-30", "1998-12-31", "2005-12-31", "2008-12-31",
    "2012-06-30", "2015-06-30", "2016-12-31"))


def _is_null(value: Any) -> bool:
    return value is None or value == "" or (isinstance(value, float) and math.isnan(value))


def _check(key: str, value: Any, m: dict) -> Any:
    """Validate and normalise one value, or raise a one-line ScenarioError."""
    def fail():
        raise ScenarioError(f"{key} = {_short(value, 80)}; expected {_allowed(m)}")

    kind = m["kind"]
    if value is None or (kind in _TEXT_KINDS and m["nullable"] and _is_null(value)):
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
                raise ScenarioError(f"{key} = {_short(value, 80)}; second 60 exists only at "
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
            raise ScenarioError(f"{key} = {_short(value, 80)}; expected {_allowed(m)}, with a "
                                "length between 1e-150 and 1e150 (it gives a direction only: "
                                "write it as, e.g., [1, 0, 0])")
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
        raise ScenarioError(f"--set {_short(text, 80)}; expected section.key=value")
    if len(text) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"--set {_short(text, 40)}: {len(text)} characters; at most "
                            f"{MAX_SCENARIO_BYTES}")
    key, raw = text.split("=", 1)
    key = key.strip()
    try:
        value = _load_yaml(raw) if raw.strip() else ""
    except yaml.composer.ComposerError as exc:
        raise ScenarioError(f"--set {_short(key, 60)}: {exc.problem}") from None
    except (yaml.YAMLError, ValueError, RecursionError):  # ValueError: a date-like non-date
        value = raw
    return key, value


def load_scenario(source: str | Path | dict | None = None,
                  overrides: list[str] | dict | None = None) -> Scenario:
    """Read, merge and validate a scenario.

    Parameters
    ----------
    source : path, dict or None
        A YAML file, an already parsed mapping, or None for the schema defaults.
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
            raise ScenarioError(f"scenario file {_short(str(path), 120)} does not exist")
        size = path.stat().st_size
        if size > MAX_SCENARIO_BYTES:
            raise ScenarioError(f"scenario file {_short(str(path), 120)} is {size} bytes; a "
                                f"scenario is at most {MAX_SCENARIO_BYTES}")
        try:
            data = _load_yaml(path.read_text()) or {}
        except yaml.composer.ComposerError as exc:
            line = getattr(getattr(exc, "problem_mark", None), "line", None)
            where = f" (line {line + 1})" if line is not None else ""
            raise ScenarioError(f"scenario file {_short(str(path), 120)}{where}: "
                                f"{exc.problem}") from None
        except UnicodeDecodeError:
            raise ScenarioError(f"scenario file {_short(str(path), 120)} is not UTF-8 "
                                "text") from None
        except (ValueError, OverflowError) as exc:  # a date-like value that is no date
            raise ScenarioError(f"scenario file {_short(str(path), 120)}: "
                                f"{_short(str(exc), 120)}") from None
        except (yaml.YAMLError, RecursionError) as exc:
            line = getattr(getattr(exc, "problem_mark", None), "line", None)
            where = f" (line {line + 1})" if line is not None else ""
            raise ScenarioError(f"scenario file {_short(str(path), 120)} is not valid "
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
            raise ScenarioError(f"{cut_text(section)} = {_short(body)}; expected a mapping of "
                                "keys")
        for key, value in body.items():
            if (section, key) in _FILE_KEYS and isinstance(value, str) and value \
                    and source is not None and not isinstance(source, dict) \
                    and not Path(value).expanduser().is_absolute():
                value = str(Path(source).parent / value)  # beside the scenario file
            flat[f"{section}.{key}"] = value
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
                                f"{_allowed(_METADATA[key]).replace(' or null', '')}, or "
                                "null (not an empty string)")
    return build_scenario(flat)


def build_scenario(flat: dict[str, Any]) -> Scenario:
    """Validate ``{dotted_key: value}`` over the defaults and check cross-key rules."""
    known = {f"{s}.{f.name}": f.metadata for s, cls in SECTIONS.items() for f in fields(cls)}
    values: dict[str, dict[str, Any]] = {s: {} for s in SECTIONS}
    flat = dict(flat)
    stations = _parse_stations(flat.pop("stations")) if "stations" in flat else ()
    if stations:
        given = sorted(k for k in flat if k.startswith("station."))
        if given:
            raise ScenarioError(f"{given[0]} = {_short(flat[given[0]])}; expected no station "
                                "section beside a stations: list (one or the other)")
    if any(not _is_null(flat.get(f"orbit.{k}")) for k in _CATALOG_KEYS):
        # With an element set the orbit elements are not used: left null (as to_dict writes
        # them, and NaN in a ROS parameter file) they count as not given.
        flat = {k: v for k, v in flat.items()
                if not (k.startswith("orbit.") and k[6:] in _ELEMENT_KEYS and _is_null(v))}
    for key, value in flat.items():
        if key not in known:
            section = key.split(".", 1)[0]
            given = f"{cut_text(key, 80)} = {_short(value, 40)}; unknown key"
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
        values[section][name] = _check(key, value, known[key])
    scenario = Scenario(**{sec: SECTIONS[sec](**v) for sec, v in values.items()},
                        stations=stations)
    hp_km = None
    if any(getattr(scenario.orbit, k) is not None for k in _CATALOG_KEYS):
        scenario, hp_km = _catalog_orbit(scenario, set(flat))
    _cross_checks(scenario, set(flat), hp_km)
    return _space_weather(scenario)


# Text keys whose null a ROS parameter file writes as "", refused so in a scenario or --set.
_BLANK_IS_NOT_NULL = ("orbit.tle_line1", "orbit.tle_line2", "orbit.omm_file",
                      "atmosphere.space_weather_file")
# Paths read relative to the scenario file's folder.
_FILE_KEYS = (("orbit", "omm_file"), ("atmosphere", "space_weather_file"))
_ELEMENT_KEYS = ("altitude_km", "semi_major_axis_km", "eccentricity", "inclination_deg",
                 "raan_deg", "arg_perigee_deg", "true_anomaly_deg")
_CATALOG_KEYS = ("tle_line1", "tle_line2", "omm_file")
# Keys a catalogued target leaves null although the schema gives them a number (the node
# parameters of these carry no range: null travels as NaN).
NULL_WITH_CATALOG = tuple(f"orbit.{k}" for k in _ELEMENT_KEYS)


def _catalog_orbit(s: Scenario, given: set[str]) -> tuple[Scenario, float]:
    """Check a TLE or OMM target; return the scenario with its effective epoch and the start
    state's perigee altitude (km).

    The element keys become null (they are not used); ``orbit.epoch_utc`` becomes the element
    epoch unless it was given, in which case it must not be before it.
    """
    from laser_station.physics import catalog
    from laser_station.physics.orbits import perigee_apogee_radius_m

    o = s.orbit
    tle = o.tle_line1 is not None or o.tle_line2 is not None
    if tle and o.omm_file is not None:
        raise ScenarioError(f"orbit.omm_file = {o.omm_file!r}; expected null with a TLE "
                            "(orbit.tle_line1, orbit.tle_line2): one element set, a TLE or an "
                            "OMM file, not both")
    for key, other in (("tle_line2", "tle_line1"), ("tle_line1", "tle_line2")):
        if tle and getattr(o, key) is None:
            raise ScenarioError(f"orbit.{key} = None; expected the TLE's other line as well "
                                f"(orbit.{other} is given, and a TLE is two lines)")
    source = "a TLE (orbit.tle_line1, orbit.tle_line2)" if tle else "an OMM (orbit.omm_file)"
    extra = [f"orbit.{k}" for k in _ELEMENT_KEYS if f"orbit.{k}" in given]
    if extra:
        raise ScenarioError(", ".join(f"{k} = {_short(s.get(k))}" for k in extra)
                            + f"; expected none of these with {source}: the start state is "
                            f"SGP4's, remove {'it' if len(extra) == 1 else 'them'}")
    try:
        if tle:
            es = catalog.parse_tle(o.tle_line1, o.tle_line2)
        else:
            omm_file = str(Path(o.omm_file).expanduser().absolute())
            es = catalog.read_omm(omm_file)
    except catalog.ElementSetError as exc:
        if not tle:
            raise ScenarioError(f"orbit.omm_file = {_short(o.omm_file, 160)}; "
                                f"{cut_text(str(exc))}") from None
        if exc.line is None:
            raise ScenarioError(f"orbit.tle_line1, orbit.tle_line2: {exc}") from None
        key = f"orbit.tle_line{exc.line}"
        raise ScenarioError(f"{key} = {_short(s.get(key))}; {cut_text(str(exc))}") from None
    epoch = es.epoch_utc
    dt_s = 0.0
    if "orbit.epoch_utc" in given:
        epoch = o.epoch_utc
        dt_s = catalog.seconds_since_epoch_s(es, epoch)
        if dt_s < 0.0:
            raise ScenarioError(f"orbit.epoch_utc = {epoch!r}; expected at or after the "
                                f"{'TLE' if tle else 'OMM'}'s element epoch {es.epoch_utc} "
                                "(SGP4 carries the object forward, not back; leave "
                                "orbit.epoch_utc out to start at the element epoch)")
    try:
        y0 = catalog.teme_state(es, dt_s)
    except catalog.ElementSetError as exc:
        raise ScenarioError(f"orbit.epoch_utc = {_short(epoch)}; {cut_text(str(exc))}") from None
    rp_m, _ = perigee_apogee_radius_m(y0[:3], y0[3:])
    hp_km = (float(rp_m) - 6378.137e3) / 1e3
    lo_km, hi_km = _METADATA["orbit.altitude_km"]["lo"], _METADATA["orbit.altitude_km"]["hi"]
    # Past the top: a mean motion of hundredths of a revolution a day; below 80 km: 17 rev/day
    # (a perigee under the ground was named only as stop.perigee_altitude_km's fault).
    if not lo_km <= hp_km <= hi_km:
        key = "orbit.tle_line2" if tle else "orbit.omm_file"
        bound = (f"at most {hi_km:g} km" if hp_km > hi_km else
                 f"at least {lo_km:g} km (the model is not one of re-entry)")
        raise ScenarioError(f"{key} = {_short(s.get(key))}; the start's perigee altitude is "
                            f"{hp_km:,.0f} km, expected {bound} (as orbit.altitude_km): check "
                            "the mean motion")
    orbit = replace(o, epoch_utc=epoch, **{k: None for k in _ELEMENT_KEYS},
                    **({} if tle else {"omm_file": omm_file}))
    return replace(s, orbit=orbit), hp_km


def _cross_checks(s: Scenario, given: set[str], hp_km: float | None = None) -> None:
    """Rules across keys; ``hp_km``: the start's perigee altitude where an element set gave it."""
    o = s.orbit
    if hp_km is not None:
        rp_km = hp_km + 6378.137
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
        rp_km = 6378.137 + o.altitude_km
    else:
        raise ScenarioError("orbit.altitude_km = None; expected a number of km, or give "
                            "orbit.semi_major_axis_km")
    hp_km = rp_km - 6378.137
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
        given = [k for k in _ACTIVITY_KEYS if getattr(at, k) is not None]
        if at.space_weather_file is not None and given:
            raise ScenarioError(
                f"atmosphere.{given[0]} = {getattr(at, given[0])!r}; expected null with "
                "atmosphere.space_weather_file (the file gives F10.7, F10.7a and Ap for each "
                f"day): drop {', '.join('atmosphere.' + k for k in given)} or the file")
        missing = [k for k in _ACTIVITY_KEYS if getattr(at, k) is None]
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


_ACTIVITY_KEYS = ("f107_sfu", "f107a_sfu", "ap")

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
    from laser_station.physics.laser import mean_projected_area_m2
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


def _space_weather(s: Scenario) -> Scenario:
    """With ``atmosphere.model: nrlmsis`` and a space-weather file: read it, check that it has
    values for every UTC day from the epoch to ``stop.max_duration_s``, and return the
    scenario with the file's absolute path (the nodes may start elsewhere)."""
    at = s.atmosphere
    if at.model != "nrlmsis" or at.space_weather_file is None:
        return s
    from laser_station.physics.atmosphere import SpaceWeatherError, read_space_weather_csv
    from laser_station.physics.frames import julian_date_from_iso

    path = str(Path(at.space_weather_file).expanduser().absolute())
    where = f"atmosphere.space_weather_file = {at.space_weather_file!r}"
    try:
        weather = read_space_weather_csv(path)
    except SpaceWeatherError as exc:
        raise ScenarioError(f"{where}; {exc}") from None
    jd = julian_date_from_iso(s.orbit.epoch_utc)
    try:
        weather.check_covers(jd, s.stop.max_duration_s)
    except SpaceWeatherError as exc:
        raise ScenarioError(f"{where}; {exc}: extend the file or shorten "
                            "stop.max_duration_s") from None
    # The epoch day's values make the tabulated NRLMSIS: within the keys' bounds, as given.
    for key, value in zip(_ACTIVITY_KEYS, weather.at_time(jd)):
        m = _METADATA[f"atmosphere.{key}"]
        if not m["lo"] <= value <= m["hi"]:
            raise ScenarioError(f"{where}; its {key} on the epoch day is {value:g}, expected "
                                f"{_allowed(m).replace(' or null', '')} (as "
                                f"atmosphere.{key}: NRLMSIS's domain)")
    return replace(s, atmosphere=replace(at, space_weather_file=path))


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
            if not (k.startswith("orbit.") and k[6:] in _ELEMENT_KEYS and v is None)}
    new_set = any(f"orbit.{k}" in flat for k in _CATALOG_KEYS)
    if new_set and "orbit.epoch_utc" not in flat:
        # Another element set: its own epoch (the old one was filled from the old set, or
        # given for it), unless the override gives one.
        base.pop("orbit.epoch_utc", None)
    base.update(flat)
    return build_scenario(base)


