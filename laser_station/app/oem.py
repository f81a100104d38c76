"""A run's trajectory as a CCSDS Orbit Ephemeris Message (OEM), KVN: ``ephemeris.oem``.

The OEM is the CCSDS standard ephemeris (CCSDS 502.0-B-2, *Orbit Data Messages*, Blue Book
Issue 2, 2009, Sec. 5 and 7) that Orekit, GMAT and STK load. This module writes version 2.0 of
the message: the version those tools have read for longest, and all that is needed here
(version 3.0, CCSDS 502.0-B-3 of 2023, adds optional header keys such as MESSAGE_ID; a 3.0
reader reads a 2.0 message). One segment: a header (``CCSDS_OEM_VERS``, ``CREATION_DATE``,
``ORIGINATOR``), the metadata between ``META_START`` and ``META_STOP`` (502.0-B-2 Table 5-3)
and one data line per state, ``epoch x y z x_dot y_dot z_dot`` in km and km/s (Sec. 5.2.4).

Frame and time. The project's "eci" is TEME, the true equator, mean equinox of date frame of
SGP4 (docs/design.md "Frames and time"), so ``REF_FRAME = TEME`` (502.0-B-2 Annex A lists it)
and no rotation is applied. ``TIME_SYSTEM = UTC``; the epochs are the scenario epoch plus
``t_s`` on a calendar of 86400 s days, the time scale the engine's Earth rotation reads (it
takes UT1 = UTC, |UT1 - UTC| < 0.9 s). A run across the end of a day that had a leap second
(``scenario.validation.LEAP_SECOND_DAYS``) is labelled the same way: its epochs after the leap
second are 1 s later than the UTC of the elapsed SI time, and a COMMENT in the file says so.
An epoch given as ``23:59:60`` is the next minute's start, as in
:func:`laser_station.physics.frames.julian_date_from_iso`.
"""

from __future__ import annotations

from datetime import date, datetime, timedelta, timezone
import math
import os
from pathlib import Path

import numpy as np

from laser_station.app.files import replaced
from laser_station.physics.constants import SECONDS_PER_DAY_s
from laser_station.physics.frames import utc_datetime_from_iso
from laser_station.scenario.validation import LEAP_SECOND_DAYS

#: The message version written (CCSDS 502.0-B-2: version 2.0).
OEM_VERSION = "2.0"
ORIGINATOR = "laser_station"
#: Digits after the decimal point: 1e-7 km = 0.1 mm and 1e-10 km/s = 0.1 um/s, so the rounding
#: error of a written state (half the last digit) is 0.05 mm and 0.05 um/s.
POSITION_DECIMALS_km = 7
VELOCITY_DECIMALS_km_s = 10
#: The largest sample spacing for which the file names an interpolation: Hermite of degree 5
#: (three samples, positions and velocities) over 60 s of a low orbit errs by far less than a
#: millimetre; over the time series' 600 s steps it would not, and the file names none.
INTERPOLATION_MAX_SPACING_s = 60.0
INTERPOLATION = "HERMITE"
INTERPOLATION_DEGREE = 5
# The microsecond epochs of 502.0-B-2 Sec. 7.5.10: "YYYY-MM-DDThh:mm:ss.d->d".
_EPOCH_FORMAT = "%Y-%m-%dT%H:%M:%S.%f"


def epoch_datetime(epoch_utc: str) -> datetime:
    """The scenario epoch ``epoch_utc`` (ISO 8601 UTC) as a naive UTC ``datetime``
    (``frames.utc_datetime_from_iso``: a ``Z`` or numeric offset is converted to UTC,
    ``hh:mm:60`` (a leap second) is the next minute's start). Raises ValueError naming the
    value and what is allowed.
    """
    try:
        return utc_datetime_from_iso(epoch_utc)
    except (TypeError, ValueError):
        raise ValueError(f"epoch_utc = {epoch_utc!r}; expected an ISO 8601 UTC date-time such "
                         f"as '2025-03-20T00:00:00Z'") from None


def epoch_strings(epoch_utc: str, t_s) -> list[str]:
    """OEM epochs (UTC, microseconds) of the times ``t_s`` (s since ``epoch_utc``)."""
    start = epoch_datetime(epoch_utc)
    # float64 t_s of a year resolves 4 ns: rounding to the microsecond is exact enough.
    return [(start + timedelta(microseconds=round(t * 1e6))).strftime(_EPOCH_FORMAT)
            for t in np.asarray(t_s, dtype=float).tolist()]


def leap_seconds_within(start: datetime, stop: datetime) -> list[str]:
    """The leap seconds (``YYYY-MM-DDT23:59:60``) whose day ends within [start, stop)."""
    out = []
    for day in sorted(LEAP_SECOND_DAYS):
        end = datetime.combine(date.fromisoformat(day), datetime.min.time()) + timedelta(days=1)
        if start < end <= stop:
            out.append(f"{day}T23:59:60")
    return out


def creation_now() -> datetime:
    """Now (UTC, naive), or the time ``SOURCE_DATE_EPOCH`` gives (s since 1970, the
    reproducible-builds convention), so that two writes of one run can be the same bytes."""
    fixed = os.environ.get("SOURCE_DATE_EPOCH")
    if fixed:
        try:
            return datetime(1970, 1, 1) + timedelta(seconds=int(fixed))
        except ValueError:
            raise ValueError(f"SOURCE_DATE_EPOCH = {fixed!r}; expected whole seconds since "
                             f"1970-01-01T00:00:00Z") from None
    return datetime.now(timezone.utc).replace(tzinfo=None)


def write_oem(path, t_s, r_eci_m, v_eci_m_s, epoch_utc: str, object_name: str = "DEBRIS",
              object_id: str = "UNKNOWN", comments=(), creation_date: datetime | None = None
              ) -> Path:
    """Write the states as a CCSDS OEM (KVN, version 2.0) onto ``path``.

    Parameters
    ----------
    path : str or Path
        The file (written through :func:`laser_station.app.files.replaced`).
    t_s : (N,) array_like, s
        Times since the scenario epoch, strictly increasing, N >= 1.
    r_eci_m : (N, 3) array_like, m
        Positions in eci (TEME of date).
    v_eci_m_s : (N, 3) array_like, m/s
        Velocities in eci (TEME of date).
    epoch_utc : str
        The scenario epoch, ISO 8601 UTC.
    object_name, object_id : str
        ``OBJECT_NAME`` and ``OBJECT_ID`` (502.0-B-2 recommends the international
        designator for the latter; "UNKNOWN" when there is none).
    comments : sequence of str
        Extra COMMENT lines of the metadata (the source of the states, say).
    creation_date : datetime, optional
        ``CREATION_DATE`` (UTC; default :func:`creation_now`).

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    Data lines are ``epoch x y z vx vy vz`` in km and km/s with
    :data:`POSITION_DECIMALS_km` and :data:`VELOCITY_DECIMALS_km_s` digits after the point
    (0.1 mm, 0.1 um/s). ``INTERPOLATION = HERMITE`` of degree 5 is named only when no two
    samples are more than :data:`INTERPOLATION_MAX_SPACING_s` apart.

    Raises
    ------
    ValueError
        Shapes that do not match, no state, a non-finite state or epochs that do not
        increase, each named in one line.
    """
    t = np.asarray(t_s, dtype=float)
    r = np.asarray(r_eci_m, dtype=float)
    v = np.asarray(v_eci_m_s, dtype=float)
    n = t.shape[0] if t.ndim == 1 else -1
    if n < 1 or r.shape != (n, 3) or v.shape != (n, 3):
        raise ValueError(f"t_s, r_eci_m, v_eci_m_s of shapes {t.shape}, {r.shape}, {v.shape}; "
                         f"expected (N,), (N, 3), (N, 3) with N >= 1")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(r)) and np.all(np.isfinite(v))):
        raise ValueError("t_s, r_eci_m, v_eci_m_s hold NaN or inf; expected finite states")
    epochs = epoch_strings(epoch_utc, t)
    if len(set(epochs)) != n or np.any(np.diff(t) <= 0.0):
        raise ValueError(f"t_s = {t.tolist()[:5]}...; expected strictly increasing times, "
                         f"at least 1 us apart")
    created = creation_date or creation_now()
    spacing_s = float(np.max(np.diff(t))) if n > 1 else math.inf
    lines = [f"CCSDS_OEM_VERS = {OEM_VERSION}",
             f"CREATION_DATE = {created.strftime(_EPOCH_FORMAT)}",
             f"ORIGINATOR = {ORIGINATOR}",
             "", "META_START",
             *metadata_comments(epochs[0], epochs[-1], comments),
             f"OBJECT_NAME = {object_name}",
             f"OBJECT_ID = {object_id}",
             "CENTER_NAME = EARTH",
             "REF_FRAME = TEME",
             "TIME_SYSTEM = UTC",
             f"START_TIME = {epochs[0]}",
             f"STOP_TIME = {epochs[-1]}"]
    if spacing_s <= INTERPOLATION_MAX_SPACING_s:
        lines += [f"INTERPOLATION = {INTERPOLATION}",
                  f"INTERPOLATION_DEGREE = {INTERPOLATION_DEGREE}"]
    lines += ["META_STOP", ""]
    p, q = POSITION_DECIMALS_km, VELOCITY_DECIMALS_km_s
    r_km, v_km_s = r / 1e3, v / 1e3
    lines += [f"{e} {x:.{p}f} {y:.{p}f} {z:.{p}f} {vx:.{q}f} {vy:.{q}f} {vz:.{q}f}"
              for e, (x, y, z), (vx, vy, vz) in zip(epochs, r_km.tolist(), v_km_s.tolist())]
    path = Path(path)
    with replaced(path) as part:
        part.write_text("\n".join(lines) + "\n")
    return path


def metadata_comments(start: str, stop: str, extra=()) -> list[str]:
    """The metadata's COMMENT lines: the frame, the time scale, a leap second spanned."""
    day_s = f"{SECONDS_PER_DAY_s:.0f}"
    text = ["TEME: true equator, mean equinox of date (the frame of SGP4), the",
            "laser_station eci frame; states are as integrated, not rotated.",
            f"Epochs: the scenario epoch plus the simulated time on {day_s} s days",
            "(UT1 = UTC is assumed for Earth rotation, |UT1 - UTC| < 0.9 s).",
            *extra]
    for leap in leap_seconds_within(datetime.fromisoformat(start), datetime.fromisoformat(stop)):
        text += [f"The run spans the leap second {leap} UTC: epochs after it are 1 s later",
                 f"than the UTC of the elapsed SI time (the {day_s} s day scale above)."]
    return [f"COMMENT {line}" for line in text]


def states_of(result) -> tuple[dict, str] | None:
    """The states to write and their source: ``result.trajectory`` (the dense samples) if the
    run has one, else its time series (the kept steps); None without either."""
    trajectory = getattr(result, "trajectory", None)
    if trajectory and len(trajectory.get("t_s", ())) > 0:
        return trajectory, "the dense-output samples of the integration (trajectory)"
    series = getattr(result, "timeseries", None)
    if series and len(series.get("t_s", ())) > 0:
        return series, "the kept integration steps (timeseries.csv)"
    return None


def write_run_ephemeris(result, out_dir) -> Path | None:
    """``ephemeris.oem`` of a run's trajectory in ``out_dir`` (None: no states to write).

    Rows at the same time as the row before (a step kept twice) are written once.
    """
    found = states_of(result)
    if found is None:
        return None
    cols, source = found
    t = np.asarray(cols["t_s"], dtype=float)
    keep = np.concatenate(([True], np.diff(t) > 0.0))
    r = np.column_stack([np.asarray(cols[k], dtype=float)[keep] for k in ("x_m", "y_m", "z_m")])
    v = np.column_stack([np.asarray(cols[k], dtype=float)[keep]
                         for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    target = getattr(result, "target", None) or {}
    norad = target.get("norad_id")
    return write_oem(Path(out_dir) / "ephemeris.oem", t[keep], r, v,
                     result.scenario["orbit"]["epoch_utc"],
                     object_name=f"NORAD {norad}" if norad else "DEBRIS",
                     object_id=str(norad) if norad else "UNKNOWN",
                     comments=(f"States: {source}.",))
