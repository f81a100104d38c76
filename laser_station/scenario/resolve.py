"""Resolving what a scenario names outside itself, after its keys are validated.

:func:`resolve_orbit`: a catalogued target's TLE or OMM through SGP4
(:mod:`laser_station.physics.catalog`): its effective epoch, its element keys null and the
start's perigee altitude (which :func:`~laser_station.scenario.validation.check_rules` holds
the stop against). :func:`resolve_space_weather`: NRLMSIS's space-weather file, read and
checked to cover the run. Both refuse bad input in one line, at load time
(:func:`~laser_station.scenario.loading.build_scenario` calls them).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from laser_station.physics.constants import R_EARTH_WGS84_m
from laser_station.scenario.errors import ScenarioError, cut_text, short_repr
from laser_station.scenario.schema import (
    ACTIVITY_KEYS,
    CATALOG_KEYS,
    ELEMENT_KEYS,
    METADATA,
    Scenario,
    allowed_text,
)


def resolve_orbit(s: Scenario, given: set[str]) -> tuple[Scenario, float | None]:
    """Check a TLE or OMM target; return the scenario with its effective epoch and the start
    state's perigee altitude (km); without one, ``s`` and None.

    The element keys become null (they are not used); ``orbit.epoch_utc`` becomes the element
    epoch unless it was given, in which case it must not be before it.
    """
    if all(getattr(s.orbit, k) is None for k in CATALOG_KEYS):
        return s, None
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
    extra = [f"orbit.{k}" for k in ELEMENT_KEYS if f"orbit.{k}" in given]
    if extra:
        raise ScenarioError(", ".join(f"{k} = {short_repr(s.get(k))}" for k in extra)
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
            raise ScenarioError(f"orbit.omm_file = {short_repr(o.omm_file, 160)}; "
                                f"{cut_text(str(exc))}") from None
        if exc.line is None:
            raise ScenarioError(f"orbit.tle_line1, orbit.tle_line2: {exc}") from None
        key = f"orbit.tle_line{exc.line}"
        raise ScenarioError(f"{key} = {short_repr(s.get(key))}; {cut_text(str(exc))}") from None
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
        raise ScenarioError(f"orbit.epoch_utc = {short_repr(epoch)}; "
                            f"{cut_text(str(exc))}") from None
    rp_m, _ = perigee_apogee_radius_m(y0[:3], y0[3:])
    hp_km = (float(rp_m) - R_EARTH_WGS84_m) / 1e3
    lo_km, hi_km = METADATA["orbit.altitude_km"]["lo"], METADATA["orbit.altitude_km"]["hi"]
    # Past the top: a mean motion of hundredths of a revolution a day; below 80 km: 17 rev/day
    # (a perigee under the ground was named only as stop.perigee_altitude_km's fault).
    if not lo_km <= hp_km <= hi_km:
        key = "orbit.tle_line2" if tle else "orbit.omm_file"
        bound = (f"at most {hi_km:g} km" if hp_km > hi_km else
                 f"at least {lo_km:g} km (the model is not one of re-entry)")
        raise ScenarioError(f"{key} = {short_repr(s.get(key))}; the start's perigee altitude is "
                            f"{hp_km:,.0f} km, expected {bound} (as orbit.altitude_km): check "
                            "the mean motion")
    orbit = replace(o, epoch_utc=epoch, **{k: None for k in ELEMENT_KEYS},
                    **({} if tle else {"omm_file": omm_file}))
    return replace(s, orbit=orbit), hp_km


def resolve_space_weather(s: Scenario) -> Scenario:
    """With ``atmosphere.model: nrlmsis`` and a space-weather file: read it, check that it has
    values for every UTC day from the epoch to ``stop.max_duration_s``, and return the
    scenario with the file's absolute path (the nodes may start elsewhere)."""
    at = s.atmosphere
    if at.model != "nrlmsis" or at.space_weather_file is None:
        return s
    from laser_station.physics.frames import julian_date_from_iso
    from laser_station.physics.nrlmsis import SpaceWeatherError, read_space_weather_csv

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
    for key, value in zip(ACTIVITY_KEYS, weather.at_time(jd)):
        m = METADATA[f"atmosphere.{key}"]
        if not m["lo"] <= value <= m["hi"]:
            raise ScenarioError(f"{where}; its {key} on the epoch day is {value:g}, expected "
                                f"{allowed_text(m).replace(' or null', '')} (as "
                                f"atmosphere.{key}: NRLMSIS's domain)")
    return replace(s, atmosphere=replace(at, space_weather_file=path))
