"""``laser-station passes``: the predicted passes of a scenario's target over its stations.

The scenario is read here (stations, epsilon per station, epoch, start state, element set) and
handed to :mod:`laser_station.physics.passes`, which finds the passes. Two propagators, laser
off throughout:

- ``numerical``: our own model (gravity + J2 + drag as the scenario sets them) from
  ``assembly.initial_state``, integrated by the reference integrator ``fast.integrate_segment``
  and interpolated between 10 s nodes (:func:`~laser_station.physics.passes.numerical_trajectory`);
  it ends early where the perigee reaches ``stop.perigee_altitude_km``;
- ``sgp4``: the catalogue's own theory on the target's TLE or OMM (``orbit.tle_line1`` and
  ``orbit.tle_line2``, or ``orbit.omm_file``), what operators plan with.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from datetime import datetime, timedelta
import logging
import math
from pathlib import Path

from laser_station.physics import passes as pass_physics
from laser_station.physics.constants import JD_J2000_day, SECONDS_PER_DAY_s
from laser_station.physics.frames import julian_date_from_iso
from laser_station.scenario import Scenario, ScenarioError
from laser_station.sim import assembly

_log = logging.getLogger(__name__)

PROPAGATORS = ("numerical", "sgp4")
MAX_DAYS = 30.0
CSV_COLUMNS = (
    "station", "aos_utc", "aos_s", "culmination_utc", "culmination_s", "max_elevation_deg",
    "los_utc", "los_s", "duration_s", "approach_start_s", "approach_end_s",
    "min_elevation_deg", "cut",
)
_J2000 = datetime(2000, 1, 1, 12, 0, 0)


@dataclass(frozen=True)
class Prediction:
    """The passes of one prediction and what they were computed from.

    Attributes
    ----------
    rows : list of dict
        One per pass, in AOS order, keys :data:`CSV_COLUMNS` (times in s since the epoch, UTC
        strings, degrees).
    epoch_utc : str
        The scenario epoch, ``t_s = 0``.
    propagator : str
        ``"numerical"`` or ``"sgp4"``.
    stations : list of str
        The stations searched.
    t_end_s : float, s
        End of the search (earlier than asked if the perigee target was reached).
    perigee_reached_s : float, s
        When the numerical propagation reached the perigee target (NaN if it did not).
    trajectory : callable(t_s) -> (r_eci_m (3, N), v_eci_m_s (3, N)) or None
        The trajectory the passes were found on (for a caller that needs the geometry).
    """

    rows: list
    epoch_utc: str
    propagator: str
    stations: list
    t_end_s: float
    perigee_reached_s: float = math.nan
    trajectory: object = None


def station_choice(s: Scenario, station: str | None) -> list[str]:
    """The stations to search: all, or the one named (a one-line error naming the others)."""
    names = s.station_names()
    if station is None:
        return names
    if station not in names:
        raise ScenarioError(f"--station {station!r} is not a station of the scenario; "
                            f"expected one of: {', '.join(names)}")
    return [station]


def satrec_of(s: Scenario):
    """The SGP4 record of the scenario's catalogued target (TLE or OMM), or None."""
    es = assembly.element_set(s)
    return None if es is None else es.satrec


def predict(s: Scenario, days: float = 1.0, station: str | None = None,
            propagator: str = "numerical",
            step_s: float = pass_physics.DEFAULT_STEP_s) -> Prediction:
    """Every pass over the chosen stations in the first ``days`` days after the epoch.

    Raises
    ------
    ScenarioError
        Unknown station, bad ``days`` or propagator, or ``sgp4`` without a TLE or OMM.
    RuntimeError
        The propagation failed (the integrator's or SGP4's message).
    """
    if not (isinstance(days, (int, float)) and 0.0 < days <= MAX_DAYS):
        raise ScenarioError(f"--days {days!r}; expected 0 < value <= {MAX_DAYS:g} days")
    if propagator not in PROPAGATORS:
        raise ScenarioError(f"--propagator {propagator!r}; expected one of: "
                            f"{', '.join(PROPAGATORS)}")
    names = station_choice(s, station)
    t_end_s = float(days) * SECONDS_PER_DAY_s
    epoch_jd = julian_date_from_iso(s.orbit.epoch_utc)
    rotation = assembly.earth_rotation(s)
    reached = math.nan
    if propagator == "sgp4":
        satrec = satrec_of(s)
        if satrec is None:
            raise ScenarioError("--propagator sgp4 needs a catalogued target: set "
                                "orbit.tle_line1 and orbit.tle_line2 (or orbit.omm_file), or "
                                "use --propagator numerical")
        state_at = pass_physics.sgp4_trajectory(satrec, epoch_jd)
    else:
        model = assembly.station_models(s)[0]  # the laser gain is unused: the laser is off
        state_at = pass_physics.numerical_trajectory(
            model, assembly.initial_state(s), t_end_s, node_step_s=step_s,
            rtol=s.integrator.reference_rtol)
        if state_at.t_end_s < t_end_s:
            reached = t_end_s = state_at.t_end_s
            _log.debug("the perigee reaches %g km at t = %.1f s (laser off): no passes after that",
                      s.stop.perigee_altitude_km, reached)
    rows = []
    for name in names:
        view = s.for_station(name)
        eps_deg = view.laser.min_elevation_deg
        found = pass_physics.find_passes(state_at, assembly.site(view), rotation,
                                         math.radians(eps_deg), 0.0, t_end_s, step_s=step_s)
        rows += [_row(name, p, eps_deg, epoch_jd) for p in found]
    rows.sort(key=lambda r: (r["aos_s"], r["station"]))
    return Prediction(rows, s.orbit.epoch_utc, propagator, names, t_end_s, reached, state_at)


def utc_of(epoch_jd_utc: float, t_s: float) -> str:
    """ISO 8601 UTC (to the millisecond, ``Z``) of ``t_s`` after a Julian-date epoch.

    The Julian date carries the epoch to about 40 microseconds (``julian_date_from_iso``).
    """
    moment = _J2000 + timedelta(days=epoch_jd_utc - JD_J2000_day, seconds=t_s)
    return moment.isoformat(timespec="milliseconds") + "Z"


def _row(name: str, p: pass_physics.Pass, eps_deg: float, epoch_jd: float) -> dict:
    cut = {(True, True): "", (False, True): "start", (True, False): "end",
           (False, False): "both"}[(p.rise_found, p.set_found)]
    return {
        "station": name,
        "aos_utc": utc_of(epoch_jd, p.aos_s), "aos_s": p.aos_s,
        "culmination_utc": utc_of(epoch_jd, p.culmination_s), "culmination_s": p.culmination_s,
        "max_elevation_deg": math.degrees(p.max_elevation_rad),
        "los_utc": utc_of(epoch_jd, p.los_s), "los_s": p.los_s,
        "duration_s": p.los_s - p.aos_s,
        "approach_start_s": p.approach_start_s, "approach_end_s": p.approach_end_s,
        "min_elevation_deg": eps_deg, "cut": cut,
    }


def write_csv(prediction: Prediction, path: str | Path) -> Path:
    """Write the rows as CSV (:data:`CSV_COLUMNS`; times to the microsecond)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_COLUMNS)
        w.writeheader()
        for row in prediction.rows:
            w.writerow({k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in row.items()})
    return path


def format_table(prediction: Prediction) -> str:
    """The passes as a fixed-width text table, with a header line saying what was searched."""
    p = prediction
    lines = [f"passes over {', '.join(p.stations)} from {p.epoch_utc} for "
             f"{p.t_end_s / 3600.0:.2f} h (propagator {p.propagator}, laser off, "
             "elevation above each station's epsilon)"]
    if not math.isnan(p.perigee_reached_s):
        lines.append(f"note: the perigee reaches the stop altitude at t = "
                     f"{p.perigee_reached_s:.1f} s; no passes are predicted after that")
    width = max([len("station")] + [len(r["station"]) for r in p.rows])
    head = (f"{'station':<{width}}  {'AOS (UTC)':<24} {'AOS (s)':>10}  {'culmination (UTC)':<24} "
            f"{'max el (deg)':>12}  {'LOS (UTC)':<24} {'LOS (s)':>10}  {'dur (s)':>7}  "
            f"{'approaching (s)':<21}")
    lines += [head.rstrip(), "-" * len(head.rstrip())]
    for r in p.rows:
        app = ("-" if math.isnan(r["approach_start_s"]) else
               f"{r['approach_start_s']:.1f}-{r['approach_end_s']:.1f}")
        cut = f"  (cut at the window's {r['cut']})" if r["cut"] else ""
        lines.append(
            f"{r['station']:<{width}}  {r['aos_utc']:<24} {r['aos_s']:>10.1f}  "
            f"{r['culmination_utc']:<24} {r['max_elevation_deg']:>12.2f}  {r['los_utc']:<24} "
            f"{r['los_s']:>10.1f}  {r['duration_s']:>7.1f}  {app:<21}{cut}".rstrip())
    if not p.rows:
        lines.append("(no passes)")
    lines.append(f"{len(p.rows)} passes")
    return "\n".join(lines)
