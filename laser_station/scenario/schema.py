"""The scenario schema: its sections as frozen dataclasses, every key written once.

Each key has a default, a unit (in its name), bounds and a one-line description (the field's
metadata, :data:`METADATA`); ``laser-station schema`` prints them (:func:`schema_rows`). The
defaults are the thesis baseline (:mod:`laser_station.thesis.baseline`), and the numbers the
help texts quote are formatted from their sources.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Any

from laser_station.physics.atmosphere import PiecewiseExponentialAtmosphere
from laser_station.physics.constants import R_EARTH_WGS84_m, SECONDS_PER_DAY_s
from laser_station.physics.laser import equivalent_cube_side_m
from laser_station.thesis.baseline import (
    DRAG_COEFFICIENT,
    EPOCH_UTC,
    MAX_ENGAGEMENTS_PER_PASS,
    STATION_NAME,
    ARGUMENT_OF_LATITUDE_deg,
    COUPLING_dyne_W,
    COUPLING_N_per_W,
    DENSITY0_ALTITUDE_km,
    DENSITY0_kg_m3,
    ENGAGEMENT_s,
    FINE_STEP_s,
    INCLINATION_deg,
    INTENSITY_W_cm2,
    INTENSITY_W_m2,
    MASS_kg,
    MAX_DURATION_s,
    MIN_ELEVATION_deg,
    RAAN_deg,
    RADIUS_m,
    START_ALTITUDE_km,
    START_RADIUS_m,
    STATION_LATITUDE_deg,
    STATION_LONGITUDE_deg,
    STEP_s,
    TARGET_PERIGEE_ALTITUDE_km,
)

#: The WGS84 equatorial radius in the scenario's km (6378.137): perigee and apogee altitudes
#: are ``r_p - a`` (docs/design.md, "Altitude").
R_EARTH_WGS84_km = R_EARTH_WGS84_m / 1e3
#: The default cube: the sphere's equal-mass, equal-density cube, to the thesis's 7 decimals
#: of a metre (8.05996 cm, Sec. 3.3.5).
CUBE_SIDE_m = round(float(equivalent_cube_side_m(RADIUS_m)), 7)
#: The default scale height of the one-band atmosphere: Vallado's Table 8-4 band at the
#: thesis's anchor altitude (37.105 km, the 200 km band).
SCALE_HEIGHT_km = float(PiecewiseExponentialAtmosphere.vallado().local_scale_height_m(
    DENSITY0_ALTITUDE_km * 1e3)) / 1e3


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
    side_m: float = _p(CUBE_SIDE_m, "m", "cube side (default: the equal-mass, equal-density cube "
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
                            f"equatorial radius ({START_ALTITUDE_km:g} km = the thesis's "
                            f"{START_RADIUS_m / 1e3:g} km radius)", lo=80.0,
                            hi=1.0e5, nullable=True, kind="float")
    semi_major_axis_km: float = _p(None, "km", "full elements: semi-major axis (replaces "
                                   "orbit.altitude_km)", lo=R_EARTH_WGS84_km, hi=1.0e6,
                                   nullable=True, kind="float")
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

    # 1 dyne = 1e-5 N
    coupling_N_per_W: float = _p(COUPLING_N_per_W, "N/W", "momentum coupling Cm "
                                 f"({COUPLING_dyne_W:g} dyne/W = {COUPLING_dyne_W:g}e-5 N/W)",
                                 lo=0.0, hi=1.0e-2)
    intensity_from: str = _p("direct", "", "direct: laser.intensity_W_m2; pulse: pulse duration "
                             "x peak intensity x repetition rate", choices=("direct", "pulse"))
    intensity_W_m2: float = _p(INTENSITY_W_m2, "W/m^2", "average intensity at the target "
                               f"({INTENSITY_W_cm2:g} W/cm^2)",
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
                                   f"{DENSITY0_kg_m3:g} kg/m^3 at {DENSITY0_ALTITUDE_km:g} km)",
                                   lo=0.0, hi=1000.0)
    scale_height_km: float = _p(SCALE_HEIGHT_km, "km", "scale height (model: exponential)",
                                lo=0.1, hi=1000.0)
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
                                    f"perigee altitude (r_p - {R_EARTH_WGS84_km:.10g} km) "
                                    "reaches this; not below 80 km (the model is not one of "
                                    "re-entry)", lo=80.0, hi=1.0e5)
    max_duration_s: float = _p(MAX_DURATION_s, "s", "give up after this simulated time "
                               f"({MAX_DURATION_s / SECONDS_PER_DAY_s:g} days)",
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
    max_step_s: float = _p(600.0, "s", "events: the longest step", lo=1.0e-3, hi=SECONDS_PER_DAY_s)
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
    sample_s: float = _p(30.0, "s", "trajectory.csv: the trajectory sampled every this much "
                         "simulated time from the integrator's solution inside each step "
                         "(not from the step ends; the steps do not change); 0: none outside "
                         "passes", lo=0.0, hi=1.0e7)
    pass_sample_s: float = _p(1.0, "s", "trajectory.csv inside passes (a station sees the "
                              "debris at or above its epsilon): one sample per this much "
                              "simulated time; 0: only the sample_s cadence there too",
                              lo=0.0, hi=1.0e7)
    name: str = _p(None, "", "the scenario's name in the plots' titles and summary.json; null: "
                   "the scenario file's name without .yaml (none without a file)",
                   nullable=True, kind="str")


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
METADATA = {f"{s}.{f.name}": f.metadata for s, cls in SECTIONS.items() for f in fields(cls)}

#: The orbit's elements (``orbit.*``), unused and null with a catalogued target.
ELEMENT_KEYS = ("altitude_km", "semi_major_axis_km", "eccentricity", "inclination_deg",
                "raan_deg", "arg_perigee_deg", "true_anomaly_deg")
#: The ``orbit.*`` keys of a catalogued target's element set (a TLE or an OMM file).
CATALOG_KEYS = ("tle_line1", "tle_line2", "omm_file")
#: Keys a catalogued target leaves null although the schema gives them a number (the node
#: parameters of these carry no range: null travels as NaN).
NULL_WITH_CATALOG = tuple(f"orbit.{k}" for k in ELEMENT_KEYS)
#: NRLMSIS's activity keys (``atmosphere.*``), or a space-weather file instead.
ACTIVITY_KEYS = ("f107_sfu", "f107a_sfu", "ap")


def schema_rows():
    """Yield (dotted_key, default, unit, allowed, description) for every key, in order."""
    for section, cls in SECTIONS.items():
        for f in fields(cls):
            m = f.metadata
            default = f.default_factory() if callable(f.default_factory) else f.default
            yield f"{section}.{f.name}", default, m["unit"], allowed_text(m), m["doc"]


def allowed_text(m) -> str:
    """What a key allows, from its schema entry ``m`` (the end of its error line)."""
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
