"""Catalogued objects: TLE and CCSDS OMM element sets, and SGP4's state from them.

A catalogue (CelesTrak, Space-Track) publishes an object's orbit as SGP4 *mean* elements, either
as a two-line element set (TLE) or as an Orbit Mean-Elements Message (OMM, in JSON or XML). This
module checks such an element set the way a careful reader of the format would (line numbers,
lengths, the modulo-10 checksum, each numeric field; the OMM's required keywords) and gives
SGP4's osculating state in TEME, which is this project's "eci" (docs/design.md, "Frames and
time"). The propagation itself is python-sgp4's compiled copy of Vallado's reference code.

Sources
-------
- Vallado, Crawford, Hujsak and Kelso (2006), "Revisiting Spacetrack Report #3", AIAA
  2006-6753: the SGP4 theory and code used here, the TLE column layout (Appendix), the
  verification element sets ``SGP4-VER.TLE`` and their results ``tcppver.out``.
- Hoots and Roehrich (1980), "Spacetrack Report No. 3": B* = rho0 B / 2 and its reference
  density.
- CCSDS 502.0-B-3 (2023), "Orbit Data Messages", Sec. 4 (OMM): the keyword names (EPOCH,
  MEAN_MOTION, ECCENTRICITY, INCLINATION, RA_OF_ASC_NODE, ARG_OF_PERICENTER, MEAN_ANOMALY,
  BSTAR, ...), MEAN_ELEMENT_THEORY = SGP4 and REF_FRAME = TEME for these elements.

Errors are :class:`ElementSetError` (a ValueError) with the line (1 or 2) and the columns or the
OMM keyword at fault, so that a caller can name its own key in a one-line message.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
import json
import math
from pathlib import Path
import re
from typing import Any
import xml.etree.ElementTree as ET

import numpy as np
from sgp4 import omm as sgp4_omm
from sgp4.api import SGP4_ERRORS, WGS72, Satrec, jday

from laser_station.physics.constants import SECONDS_PER_DAY_s

__all__ = [
    "SGP4_RHO0_kg_m3",
    "SGP4_R_EARTH_m",
    "ElementSet",
    "ElementSetError",
    "parse_omm",
    "parse_tle",
    "read_omm",
    "seconds_since_epoch_s",
    "sgp4_ballistic_coefficient_m2_kg",
    "teme_state",
    "tle_checksum",
]

# B* reference density rho0: Hoots & Roehrich (1980) quote 2.461e-5 kg/m^2/ER with the Earth
# radius in km, i.e. 2.461e-8 kg/m^3 (about the density at SGP4's q0 = 120 km); rho0 R_E =
# 0.15696615 kg/m^2, so B [m^2/kg] = 12.741621 B* [1/ER] (Vallado & Cefola 2012, IAC-12.C1.6.12).
SGP4_RHO0_kg_m3 = 2.461e-8
# WGS72 equatorial radius, SGP4's Earth radius unit ER (Vallado et al. 2006, Sec. 4, "wgs72").
SGP4_R_EARTH_m = 6378.135e3

TLE_LINE_LENGTH = 69
_US_PER_DAY = int(SECONDS_PER_DAY_s) * 1_000_000  # an int, exact
_JD_1949_12_31 = 2433281.5  # JD of 1949-12-31 00:00 UTC, the epoch of SGP4's day count
# The ISO form of an element epoch is rounded to the microsecond: two epochs closer than this are
# the same instant (a TLE epoch has 1e-8 day = 0.864 ms steps, an OMM's are microseconds).
_SAME_INSTANT_s = 1.0e-6


class ElementSetError(ValueError):
    """A TLE or OMM that cannot be read, or that SGP4 refuses.

    Attributes
    ----------
    line : int or None
        The TLE line at fault (1 or 2); None for an OMM or a whole-set problem.
    columns : str or None
        The 1-based column or column range at fault ("69", "27-33").
    field : str or None
        The OMM keyword at fault ("MEAN_MOTION").
    """

    def __init__(self, message: str, line: int | None = None, columns: str | None = None,
                 field: str | None = None):
        super().__init__(message)
        self.line, self.columns, self.field = line, columns, field


@dataclass(frozen=True)
class ElementSet:
    """One catalogued object's SGP4 mean elements, checked and initialised.

    Attributes
    ----------
    satrec : sgp4.api.Satrec
        The initialised SGP4 record (WGS72 constants, as the catalogue fits them).
    norad_id : int or None
        Catalogue (NORAD) number; None when an OMM gives none.
    object_name : str or None
        OBJECT_NAME of an OMM; None for a bare TLE.
    epoch_utc : str
        The element epoch, ISO 8601 UTC to the microsecond with a ``Z``.
    bstar_per_earth_radius : float, 1/ER
        The fitted drag term B*.
    source : str
        ``"tle"`` or ``"omm"``.
    """

    satrec: Any
    norad_id: int | None
    object_name: str | None
    epoch_utc: str
    bstar_per_earth_radius: float
    source: str


# --- time --------------------------------------------------------------------------------------


def _utc_datetime(text: str) -> datetime:
    """Naive UTC datetime of an ISO 8601 string (``Z``, offsets; ``:60`` is the next minute)."""
    text = text.strip()
    extra = timedelta(0)
    m = re.match(r"^(.*T\d\d:\d\d):60(.*)$", text)
    if m:  # a leap second: UTC's 23:59:60 is taken as the next minute's start (UT1 has none)
        text, extra = m[1] + ":59" + m[2], timedelta(seconds=1)
    moment = datetime.fromisoformat(text.replace("z", "Z"))
    if moment.tzinfo is not None:
        moment = moment.astimezone(timezone.utc).replace(tzinfo=None)
    return moment + extra


def _iso(moment: datetime) -> str:
    return moment.isoformat(timespec="microseconds") + "Z"


def _epoch_iso_of(sat) -> str:
    """ISO form of a Satrec's epoch (jdsatepoch + jdsatepochF), rounded to the microsecond."""
    days = round(sat.jdsatepoch - _JD_1949_12_31)
    us = round(sat.jdsatepochF * _US_PER_DAY)
    return _iso(datetime(1949, 12, 31) + timedelta(days=days, microseconds=us))


def seconds_since_epoch_s(es: ElementSet, epoch_utc: str) -> float:
    """Seconds from the element epoch to ``epoch_utc`` (negative if before it).

    Parameters
    ----------
    es : ElementSet
    epoch_utc : str
        ISO 8601 UTC time.

    Returns
    -------
    float, s
        ``(JD(epoch_utc) - JD_epoch) * 86400``, computed as whole days plus day fractions
        (no float Julian date, which would resolve only ~40 us). A difference below 1 us is
        the microsecond rounding of the ISO form and returns exactly 0.

    Raises
    ------
    ValueError
        ``epoch_utc`` is not an ISO 8601 time.
    """
    t = _utc_datetime(epoch_utc)
    jd, fr = jday(t.year, t.month, t.day, t.hour, t.minute, t.second + t.microsecond * 1e-6)
    sat = es.satrec
    dt_s = ((jd - sat.jdsatepoch) + (fr - sat.jdsatepochF)) * SECONDS_PER_DAY_s
    return 0.0 if abs(dt_s) < _SAME_INSTANT_s else dt_s


# --- SGP4 --------------------------------------------------------------------------------------


def teme_state(es: ElementSet, t_s: float = 0.0) -> np.ndarray:
    """SGP4's osculating TEME state at ``t_s`` after the element epoch.

    Parameters
    ----------
    es : ElementSet
    t_s : float, s
        Time since the element epoch (tsince, here in seconds).

    Returns
    -------
    (6,) ndarray
        Position (m) and velocity (m/s) in TEME (this project's "eci").

    Raises
    ------
    ElementSetError
        SGP4 returns an error code (e.g. 6: the orbit has decayed), with its sentence, or a
        state that is not finite without one (a B* of 1e100 and more).

    Notes
    -----
    SGP4 (near Earth) or SDP4 (period >= 225 min) as chosen by the element set; this code
    reproduces the verification results of Vallado et al. (2006) to their printed 1e-8 km. The
    theory's own accuracy against precise orbits is quoted as about 1 km at epoch, growing
    1-3 km per day in LEO (Vallado & Cefola 2012). Its short-periodic terms are first order in
    J2 and truncated in eccentricity, so the osculating state is not that of an exact J2
    field: a numerical propagation from it drifts along track (docs/design.md, "Targets from
    the catalogue": 6 km/day for a circular LEO object, hundreds of km/day at e = 0.19).
    """
    err, r_km, v_km_s = es.satrec.sgp4_tsince(t_s / 60.0)
    if err != 0:
        raise ElementSetError(f"SGP4 fails {t_s:.3f} s after the element epoch: "
                              f"{SGP4_ERRORS.get(err, f'error {err}')}")
    state = np.array([*r_km, *v_km_s], dtype=float) * 1e3
    if not np.all(np.isfinite(state)):  # e.g. B* 1e308: no error code, a NaN state
        raise ElementSetError(f"SGP4 gives no finite state {t_s:.3f} s after the element "
                              f"epoch: check the drag term B* (BSTAR = "
                              f"{es.bstar_per_earth_radius:.6g} 1/ER) and the mean motion")
    return state


def sgp4_ballistic_coefficient_m2_kg(bstar_per_earth_radius: float) -> float:
    """The ballistic coefficient B = Cd A / m that a TLE's B* stands for.

    Parameters
    ----------
    bstar_per_earth_radius : float, 1/ER

    Returns
    -------
    float, m^2/kg
        ``B = 2 B* / (rho0 R_E)`` with rho0 = 2.461e-8 kg/m^3 and R_E = 6378.135 km
        (Hoots & Roehrich 1980, B* = rho0 B / 2), i.e. 12.741621 B*.

    Notes
    -----
    B* is a fitted parameter of SGP4's power-law atmosphere: it absorbs solar activity and any
    unmodelled force, may be negative, and is only a rough guide to the object's true Cd A / m.
    """
    return 2.0 * bstar_per_earth_radius / (SGP4_RHO0_kg_m3 * SGP4_R_EARTH_m)


def _initialised(sat, source: str, norad_id, object_name, epoch_utc) -> ElementSet:
    if sat.error != 0:
        raise ElementSetError(f"SGP4 refuses these elements: {SGP4_ERRORS.get(sat.error)}")
    es = ElementSet(sat, norad_id, object_name, epoch_utc, float(sat.bstar), source)
    teme_state(es, 0.0)  # an error at the epoch itself (e.g. already decayed) is raised here
    return es


# --- TLE ---------------------------------------------------------------------------------------


def tle_checksum(line: str) -> int:
    """The modulo-10 checksum of a TLE line's columns 1-68.

    Parameters
    ----------
    line : str
        A TLE line (column 69, the checksum itself, is not counted).

    Returns
    -------
    int
        ``(sum of the digits + number of '-') mod 10``; letters, blanks, '+' and '.' count 0
        (Vallado et al. 2006, Appendix; Space-Track's TLE format description).
    """
    return sum(int(c) if c.isdigit() else (c == "-") for c in line[:68]) % 10


_BLANK_COLUMNS = {1: (2, 9, 18, 33, 44, 53, 62, 64), 2: (2, 8, 17, 26, 34, 43, 52)}
_SATNUM = re.compile(r"^(?=.*\d)[ \d]{5}$|^[A-HJ-NP-Z]\d{4}$")  # digits, or Alpha-5
_DECIMAL = re.compile(r"^ *[+-]?(\d+\.?\d*|\.\d+)$")
_IMPLIED = re.compile(r"^[ +-]\d{5}[ +-]\d$")  # " 28098-4" = +0.28098e-4
_DIGITS_OR_BLANK = re.compile(r"^[ \d]*$")


def _col(line: str, a: int, b: int) -> str:
    return line[a - 1:b]


def _where(a: int, b: int) -> str:
    return f"column {a}" if a == b else f"columns {a}-{b}"


def _check_decimal(line: str, n: int, a: int, b: int, what: str, lo=None, hi=None,
                   hi_open=False) -> float:
    text = _col(line, a, b)
    if not _DECIMAL.match(text):
        raise ElementSetError(f"{_where(a, b)}: {what} {text!r} is not a number", n, f"{a}-{b}")
    value = float(text)
    if (lo is not None and value < lo) or (hi is not None and (value > hi
                                                               or (hi_open and value == hi))):
        bound = f"{lo:g} <= value {'<' if hi_open else '<='} {hi:g}"
        raise ElementSetError(f"{_where(a, b)}: {what} {text.strip()} is out of range; "
                              f"expected {bound}", n, f"{a}-{b}")
    return value


def _check_line(line: str, n: int) -> str:
    """Check one TLE line's layout; return it without trailing blanks."""
    if not isinstance(line, str):
        raise ElementSetError(f"expected the TLE's line {n} as text, got "
                              f"{type(line).__name__}", n)
    line = line.rstrip()
    odd = next((c for c in line if not " " <= c <= "~"), None)
    if odd is not None:  # sgp4 reads bytes: a two-byte character shifts every column after it
        raise ElementSetError(f"column {line.index(odd) + 1}: {odd!r} is not a printable ASCII "
                              "character (a TLE is ASCII: retype it or copy it again)", n,
                              str(line.index(odd) + 1))
    if len(line) != TLE_LINE_LENGTH:
        raise ElementSetError(f"the line is {len(line)} characters long; expected "
                              f"{TLE_LINE_LENGTH} (column 69 is the checksum): copy the whole "
                              "line", n, str(len(line)))
    if line[0] != str(n):
        hint = f" (this is line {line[0]} of a TLE)" if line[0] in "12" else ""
        raise ElementSetError(f"column 1: the line number is {line[0]!r}, expected "
                              f"'{n}'{hint}", n, "1")
    for c in _BLANK_COLUMNS[n]:
        if line[c - 1] != " ":
            raise ElementSetError(f"column {c}: {line[c - 1]!r} where the format has a blank "
                                  "(a field is shifted)", n, str(c))
    if not _SATNUM.match(_col(line, 3, 7)):
        raise ElementSetError(f"columns 3-7: satellite number {_col(line, 3, 7)!r} is not 5 "
                              "digits (or Alpha-5, a letter and 4 digits)", n, "3-7")
    if n == 1:
        if not re.match(r"^\d\d$", _col(line, 19, 20)):
            raise ElementSetError(f"columns 19-20: epoch year {_col(line, 19, 20)!r} is not two "
                                  "digits", 1, "19-20")
        yy = int(_col(line, 19, 20))
        year = 1900 + yy if yy >= 57 else 2000 + yy
        days = 366 if year % 4 == 0 and (year % 100 != 0 or year % 400 == 0) else 365
        # Day 1.0 is 1 January 00:00: a day past the year's last would read as next January.
        day = _check_decimal(line, 1, 21, 32, "epoch day of year")
        if not 1.0 <= day < days + 1.0:
            raise ElementSetError(f"columns 21-32: epoch day of year {_col(line, 21, 32)} is "
                                  f"out of range; expected 1 <= value < {days + 1} ({year} has "
                                  f"{days} days)", 1, "21-32")
        _check_decimal(line, 1, 34, 43, "first derivative of the mean motion")
        for a, b, what in ((45, 52, "second derivative of the mean motion"),
                           (54, 61, "B* drag term")):
            if not _IMPLIED.match(_col(line, a, b)):
                raise ElementSetError(f"{_where(a, b)}: {what} {_col(line, a, b)!r} is not "
                                      "in the form ' 12345-6' (mantissa, exponent)", 1,
                                      f"{a}-{b}")
        for a, b, what in ((63, 63, "ephemeris type"), (65, 68, "element set number")):
            if not _DIGITS_OR_BLANK.match(_col(line, a, b)):
                raise ElementSetError(f"{_where(a, b)}: {what} {_col(line, a, b)!r} is not "
                                      "a number", 1, f"{a}-{b}")
    else:
        _check_decimal(line, 2, 9, 16, "inclination (deg)", 0.0, 180.0)
        _check_decimal(line, 2, 18, 25, "right ascension of the node (deg)", 0.0, 360.0)
        if not re.match(r"^\d{7}$", _col(line, 27, 33)):
            raise ElementSetError(f"columns 27-33: eccentricity {_col(line, 27, 33)!r} is not "
                                  "7 digits (a leading decimal point is implied)", 2, "27-33")
        _check_decimal(line, 2, 35, 42, "argument of perigee (deg)", 0.0, 360.0)
        _check_decimal(line, 2, 44, 51, "mean anomaly (deg)", 0.0, 360.0)
        n_rev_day = _check_decimal(line, 2, 53, 63, "mean motion (rev/day)", 0.0, 20.0)
        if n_rev_day == 0.0:
            raise ElementSetError("columns 53-63: mean motion 0 rev/day; expected a positive "
                                  "value", 2, "53-63")
        if not _DIGITS_OR_BLANK.match(_col(line, 64, 68)):
            raise ElementSetError(f"columns 64-68: revolution number {_col(line, 64, 68)!r} is "
                                  "not a number", 2, "64-68")
    if not line[68].isdigit():
        raise ElementSetError(f"column 69: checksum {line[68]!r} is not a digit", n, "69")
    want = tle_checksum(line)
    if int(line[68]) != want:
        raise ElementSetError(f"column 69: checksum {line[68]}, but columns 1-68 give {want} "
                              "(digits summed, '-' counts 1, modulo 10): the line is damaged or "
                              "mistyped", n, "69")
    return line


def parse_tle(line1: str, line2: str) -> ElementSet:
    """Check a two-line element set and initialise SGP4 from it.

    Parameters
    ----------
    line1, line2 : str
        The TLE's two lines (69 characters each; trailing blanks and newlines are dropped).

    Returns
    -------
    ElementSet

    Raises
    ------
    ElementSetError
        The first problem found, with its line and columns: a length other than 69, the line
        number in column 1, a field out of its columns or not a number, the checksum in column
        69, different satellite numbers on the two lines, or SGP4 refusing the elements.

    Notes
    -----
    Layout: Vallado et al. (2006), Appendix ("TLE format"). Eccentricity and the implied-
    exponent fields (n-ddot/6, B*) carry an implied leading decimal point. The two-digit epoch
    year is 1957-2056 (57-99 -> 19xx). Parsing and initialisation are python-sgp4's
    ``Satrec.twoline2rv`` with WGS72, the constants the catalogue fits the elements with.
    """
    l1, l2 = _check_line(line1, 1), _check_line(line2, 2)
    if _col(l1, 3, 7) != _col(l2, 3, 7):
        raise ElementSetError(f"columns 3-7: satellite number {_col(l2, 3, 7)!r}, but line 1 "
                              f"has {_col(l1, 3, 7)!r} (the two lines are of different "
                              "objects)", 2, "3-7")
    sat = Satrec.twoline2rv(l1, l2, WGS72)
    return _initialised(sat, "tle", int(sat.satnum), None, _epoch_iso_of(sat))


# --- OMM ---------------------------------------------------------------------------------------

_OMM_REQUIRED = {
    "EPOCH": "the element epoch, ISO 8601 UTC",
    "MEAN_MOTION": "mean motion, rev/day",
    "ECCENTRICITY": "eccentricity",
    "INCLINATION": "inclination, deg",
    "RA_OF_ASC_NODE": "right ascension of the ascending node, deg",
    "ARG_OF_PERICENTER": "argument of pericenter, deg",
    "MEAN_ANOMALY": "mean anomaly, deg",
    "BSTAR": "SGP4 drag term, 1/ER",
}
# Keywords SGP4 does not propagate with (or only records), with the value a TLE leaves them at.
_OMM_OPTIONAL = {"MEAN_MOTION_DOT": 0.0, "MEAN_MOTION_DDOT": 0.0, "NORAD_CAT_ID": 0,
                 "CLASSIFICATION_TYPE": "U", "OBJECT_ID": "", "EPHEMERIS_TYPE": 0,
                 "ELEMENT_SET_NO": 999, "REV_AT_EPOCH": 0}
_OMM_MUST_BE = {"MEAN_ELEMENT_THEORY": "SGP4", "REF_FRAME": "TEME", "CENTER_NAME": "EARTH",
                "TIME_SYSTEM": "UTC"}


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _omm_records(text: str) -> list[dict]:
    """The element sets of an OMM text: a JSON list/object, or XML ``<segment>`` elements."""
    start = text.lstrip()[:1]
    if start in ("[", "{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ElementSetError(f"is not valid JSON (line {exc.lineno}: {exc.msg})") from None
        except RecursionError:  # arrays in arrays thousands deep: no OMM is nested so
            raise ElementSetError("is JSON nested too deep to read; expected an OMM object "
                                  "or a list of them") from None
        records = [data] if isinstance(data, dict) else data
        if not isinstance(records, list) or not all(isinstance(r, dict) for r in records):
            raise ElementSetError("JSON is not an OMM: expected an object of OMM keywords or "
                                  "a list of them (as CelesTrak's FORMAT=json)")
        return records
    if start == "<":
        try:
            root = ET.fromstring(text)
        except ET.ParseError as exc:
            raise ElementSetError(f"is not well-formed XML ({exc})") from None
        except RecursionError:
            raise ElementSetError("is XML nested too deep to read; expected an OMM with "
                                  "<segment> elements") from None
        records = []
        for seg in root.iter():
            if _local(seg.tag) == "segment":
                records.append({_local(e.tag): (e.text or "").strip() for e in seg.iter()
                                if len(e) == 0 and (e.text or "").strip()})
        return records
    raise ElementSetError("is neither JSON nor XML: expected a CCSDS OMM as CelesTrak or "
                          "Space-Track export it (FORMAT=json or FORMAT=xml)")


def _shown(value, limit: int = 40) -> str:
    """``repr(value)``, cut to ``limit`` characters (a 400-digit number stays one line)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _omm_number(fields: dict, name: str, lo=None, hi=None, hi_open=False) -> float:
    value = fields[name]
    if isinstance(value, bool):  # JSON true would read as 1
        raise ElementSetError(f"{name} = {value!r} is not a number", field=name)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ElementSetError(f"{name} = {_shown(value)} is not a number", field=name) from None
    except OverflowError:  # an integer of hundreds of digits
        x = math.inf
    if not math.isfinite(x) or (lo is not None and x < lo) or (
            hi is not None and (x > hi or (hi_open and x == hi))):
        bound = ("a finite number" if lo is None else
                 f"{lo:g} <= value {'<' if hi_open else '<='} {hi:g}")
        raise ElementSetError(f"{name} = {_shown(value)} is out of range; expected {bound}",
                              field=name)
    return x


# The bookkeeping integers, with the range SGP4's record holds (C integers; a catalogue
# number is at most Alpha-5's Z9999 = 339999).
_OMM_INTEGERS = {"NORAD_CAT_ID": 339_999, "EPHEMERIS_TYPE": 9, "ELEMENT_SET_NO": 2**31 - 1,
                 "REV_AT_EPOCH": 2**31 - 1}
# The first catalogued object (Sputnik 1, 1957-10-04); SGP4 counts days from 1949-12-31.
_FIRST_EPOCH = datetime(1957, 1, 1)


def parse_omm(text: str) -> ElementSet:
    """Check a CCSDS OMM (JSON or XML) holding one object and initialise SGP4 from it.

    Parameters
    ----------
    text : str
        The message: CelesTrak's or Space-Track's JSON (a list of objects of OMM keywords,
        values numbers or strings) or XML (``<omm>`` ... ``<segment>`` with ``<metadata>``,
        ``<meanElements>``, ``<tleParameters>``; namespaces are ignored).

    Returns
    -------
    ElementSet

    Raises
    ------
    ElementSetError
        With ``field`` set where one keyword is at fault: not JSON or XML, not exactly one
        element set, a required keyword missing (EPOCH, MEAN_MOTION, ECCENTRICITY,
        INCLINATION, RA_OF_ASC_NODE, ARG_OF_PERICENTER, MEAN_ANOMALY, BSTAR), a value that is
        no number or out of range, a MEAN_ELEMENT_THEORY other than SGP4 (or REF_FRAME other
        than TEME, CENTER_NAME other than EARTH, TIME_SYSTEM other than UTC), or SGP4 refusing
        the elements.

    Notes
    -----
    Keywords and units: CCSDS 502.0-B-3, Sec. 4 (MEAN_MOTION rev/day, angles deg, BSTAR 1/ER,
    MEAN_MOTION_DOT rev/day^2, MEAN_MOTION_DDOT rev/day^3). MEAN_MOTION_DOT and _DDOT, which
    SGP4 does not propagate with, default to 0, as do the bookkeeping keywords. Initialisation
    is python-sgp4's ``sgp4.omm.initialize`` with WGS72; it holds the epoch as days since
    1949-12-31 in one float, i.e. to about 0.3 us.
    """
    records = _omm_records(text)
    if len(records) != 1:
        raise ElementSetError(f"holds {len(records)} element sets; expected one (export one "
                              "object, e.g. by its catalogue number)" if records else
                              "holds no element set (no OMM keywords found)")
    fields = {str(k).strip().upper(): v for k, v in records[0].items()}
    for name, meaning in _OMM_REQUIRED.items():
        if fields.get(name) in (None, ""):
            raise ElementSetError(f"lacks {name} ({meaning}), which SGP4 needs", field=name)
    for name, want in _OMM_MUST_BE.items():
        if name in fields and str(fields[name]).strip().upper() != want:
            raise ElementSetError(f"{name} = {fields[name]!r}; expected {want!r} (SGP4 mean "
                                  "elements)", field=name)
    try:
        epoch = _utc_datetime(str(fields["EPOCH"]))
    except (ValueError, OverflowError):
        raise ElementSetError(f"EPOCH = {_shown(fields['EPOCH'])} is not an ISO 8601 UTC time",
                              field="EPOCH") from None
    if epoch < _FIRST_EPOCH:
        raise ElementSetError(f"EPOCH = {_shown(fields['EPOCH'])} is out of range; expected "
                              "1957 or later (no catalogued object is older)", field="EPOCH")
    _omm_number(fields, "MEAN_MOTION", 0.0, 20.0)
    if float(fields["MEAN_MOTION"]) == 0.0:
        raise ElementSetError("MEAN_MOTION = 0; expected a positive value (rev/day)",
                              field="MEAN_MOTION")
    _omm_number(fields, "ECCENTRICITY", 0.0, 1.0, hi_open=True)
    _omm_number(fields, "INCLINATION", 0.0, 180.0)
    for name in ("RA_OF_ASC_NODE", "ARG_OF_PERICENTER", "MEAN_ANOMALY"):
        _omm_number(fields, name, -360.0, 360.0)
    _omm_number(fields, "BSTAR")
    init = dict(_OMM_OPTIONAL)
    init.update({k: v for k, v in fields.items() if v not in (None, "")})
    # Unused by SGP4, yet bounded as a TLE's columns hold them (ndot/2 is +-.99999999 in
    # 34-43, nddot/6 +-.99999e+-9 in 45-52): 1e308 rev/day^2 is no element set.
    _omm_number(init, "MEAN_MOTION_DOT", -1.0, 1.0)
    _omm_number(init, "MEAN_MOTION_DDOT", -1.0e9, 1.0e9)
    for name, hi in _OMM_INTEGERS.items():
        value = init[name]
        if isinstance(value, float) and value.is_integer():
            value = int(value)  # 25544.0 or 1e20: a whole number written as a float
        m = re.fullmatch(r"\s*([+-]?\d+)(\.0*)?\s*", str(value))
        if isinstance(value, bool) or m is None:
            raise ElementSetError(f"{name} = {_shown(init[name])} is not an integer; expected "
                                  f"0 <= value <= {hi}", field=name)
        digits = m[1].lstrip("+")
        if len(digits) > 20 or not 0 <= int(digits) <= hi:
            raise ElementSetError(f"{name} = {_shown(init[name])} is out of range; expected "
                                  f"0 <= value <= {hi}", field=name)
        init[name] = int(digits)
    init["OBJECT_ID"] = str(init["OBJECT_ID"])
    init["CLASSIFICATION_TYPE"] = str(init["CLASSIFICATION_TYPE"]).strip()
    if not re.fullmatch(r"[!-~]", init["CLASSIFICATION_TYPE"]):  # sgp4 holds one character
        raise ElementSetError(f"CLASSIFICATION_TYPE = {_shown(fields['CLASSIFICATION_TYPE'])}; "
                              "expected one character (U: unclassified, as a TLE's column 8)",
                              field="CLASSIFICATION_TYPE")
    init["EPOCH"] = epoch.strftime("%Y-%m-%dT%H:%M:%S.%f")  # the form sgp4.omm reads
    sat = Satrec()
    sgp4_omm.initialize(sat, init, WGS72)
    name = fields.get("OBJECT_NAME")
    return _initialised(sat, "omm", init["NORAD_CAT_ID"] if "NORAD_CAT_ID" in fields else None,
                        str(name) if name not in (None, "") else None, _iso(epoch))


def read_omm(path: str | Path) -> ElementSet:
    """:func:`parse_omm` of a file.

    Raises
    ------
    ElementSetError
        The file does not exist or cannot be read, or :func:`parse_omm`'s reasons.
    """
    p = Path(path)
    if not p.is_file():
        raise ElementSetError("does not exist (expected a CCSDS OMM file, JSON or XML)")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ElementSetError(f"cannot be read ({exc})") from None
    return parse_omm(text)
