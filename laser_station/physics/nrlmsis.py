"""NRLMSIS 2.1: the empirical atmosphere at given solar and geomagnetic activity.

:func:`nrlmsis_density_kg_m3` and :class:`NrlmsisPoint` (one point a call) evaluate the
empirical model through pymsis at given activity: constants, or a CelesTrak space-weather
file's values for each UTC day (:func:`read_space_weather_csv`, :class:`SpaceWeather`).
:func:`nrlmsis_exponential_table` tabulates its daily global mean
(:func:`nrlmsis_global_mean_density_kg_m3`) as a continuous piecewise-exponential table for
the compiled kernels (docs/atmosphere.md). The static models (Vallado's Table 8-4) and the
altitude are in ``atmosphere.py``.
"""

import functools
import math

import numpy as np

from laser_station.physics._arrays import frozen as _frozen
from laser_station.physics.atmosphere import ExponentialTable
from laser_station.physics.constants import JD_UNIX_EPOCH_day, SECONDS_PER_DAY_s


def nrlmsis_density_kg_m3(epoch_jd_utc: float, t_s, lat_deg, lon_deg, alt_m, f107_sfu: float,
                          f107a_sfu: float, ap: float):
    """Total mass density of NRLMSIS 2.1 (Emmert et al. 2021) through pymsis, kg/m^3.

    ``rho = msis.calculate(date, lon, lat, alt, f107, f107a, ap)[..., MASS_DENSITY]``: the
    empirical model's total mass density (including anomalous oxygen) at geodetic position and
    UTC time, with the solar and geomagnetic activity given as constants.

    Parameters
    ----------
    epoch_jd_utc : float, day
        Julian date (UTC) of t_s = 0.
    t_s : float or (N,) array_like, s
        Time since the epoch.
    lat_deg, lon_deg : float or (N,) array_like, deg
        Geodetic latitude and longitude (WGS84).
    alt_m : float or (N,) array_like, m
        Height above the WGS84 ellipsoid.
    f107_sfu : float or (N,) array_like, sfu (1e-22 W m^-2 Hz^-1)
        Daily F10.7 of the previous day.
    f107a_sfu : float or (N,) array_like, sfu
        81-day centred average F10.7.
    ap : float or (N,) array_like
        Daily geomagnetic Ap (used for all seven of NRLMSIS's Ap slots).

    Returns
    -------
    float or (N,) ndarray, kg/m^3

    Notes
    -----
    Emmert, J. T. et al. (2021), NRLMSIS 2.0: A whole-atmosphere empirical model of
    temperature and neutral species densities, Earth and Space Science 8, e2020EA001321; pymsis
    (Lucas et al., SWxTREC) wraps the model's Fortran, version 2.1. Valid from the ground to
    the exobase (about 1000 km). The activity is given (constants, or per point, e.g. from
    :meth:`SpaceWeather.values_at`), so it runs offline (pymsis would otherwise look the
    indices up for each date).
    """
    from pymsis import msis

    t, lat, lon, alt_km, f107, f107a, ap_ = np.broadcast_arrays(
        np.atleast_1d(np.asarray(t_s, dtype=float)), np.asarray(lat_deg, dtype=float),
        np.asarray(lon_deg, dtype=float), np.asarray(alt_m, dtype=float) / 1e3,
        np.asarray(f107_sfu, dtype=float), np.asarray(f107a_sfu, dtype=float),
        np.asarray(ap, dtype=float))
    scalar = all(np.ndim(x) == 0 for x in (t_s, lat_deg, lon_deg, alt_m))
    t, lat, lon, alt_km, f107, f107a, ap_ = (np.ravel(x)
                                             for x in (t, lat, lon, alt_km, f107, f107a, ap_))
    # Julian date -> numpy datetime64 (microseconds) on the UTC time scale.
    unix_s = (epoch_jd_utc - JD_UNIX_EPOCH_day) * SECONDS_PER_DAY_s + t
    dates = (unix_s * 1e6).astype("int64").astype("datetime64[us]")
    out = msis.calculate(dates, lon, lat, alt_km, f107s=f107, f107as=f107a,
                         aps=np.repeat(ap_[:, None], 7, axis=1), version=2.1)
    rho = np.asarray(out[..., msis.Variable.MASS_DENSITY], dtype=float).reshape(t.shape)
    return float(rho[0]) if scalar else rho


class NrlmsisPoint:
    """NRLMSIS 2.1 density at one point at a time, for a stepping loop (about 10 us a call).

    The same model as :func:`nrlmsis_density_kg_m3` with the activity fixed at construction
    (constants, or a :class:`SpaceWeather` file's values for each UTC day); it fills pymsis's
    input row itself and calls its compiled NRLMSIS 2.1 routine directly
    (``pymsis.msis.msis21f.pymsiscalc``, pymsis 0.13.0, pinned), skipping ``calculate``'s array
    preparation, which costs several times the model itself. A test holds the two equal.

    Parameters
    ----------
    epoch_jd_utc : float, day
        Julian date (UTC) of t_s = 0.
    f107_sfu, f107a_sfu, ap : float or None
        As in :func:`nrlmsis_density_kg_m3`; None with ``space_weather``.
    space_weather : SpaceWeather or None
        Per-day activity instead of the constants: the row is refilled when the UTC day of
        the call changes (the day's values apply from 00:00 to 24:00 UTC).

    Raises
    ------
    SpaceWeatherError
        A call on a day the file has no values for.
    """

    def __init__(self, epoch_jd_utc: float, f107_sfu: float | None = None,
                 f107a_sfu: float | None = None, ap: float | None = None,
                 space_weather: "SpaceWeather | None" = None):
        from pymsis import msis
        self._sw = space_weather
        # UTC seconds of the epoch since 1970, split into whole days: the day of year and the
        # seconds of day (whole seconds, as pymsis passes them) follow for any t_s.
        self._unix0_s = (epoch_jd_utc - JD_UNIX_EPOCH_day) * SECONDS_PER_DAY_s
        self._row = np.zeros((1, 14), dtype=np.float32, order="F")
        self._day = None
        if space_weather is not None:
            if not (f107_sfu is None and f107a_sfu is None and ap is None):
                raise ValueError("give the activity constants or space_weather, not both")
            f107_sfu, f107a_sfu, ap = space_weather.at_time(epoch_jd_utc)
        # One ordinary call initialises the model's switches (and checks the inputs).
        nrlmsis_density_kg_m3(epoch_jd_utc, 0.0, 0.0, 0.0, 300e3, f107_sfu, f107a_sfu, ap)
        self._calc = msis.msis21f.pymsiscalc
        self._rho = int(msis.Variable.MASS_DENSITY)
        self._row[0, 5], self._row[0, 6], self._row[0, 7:] = f107_sfu, f107a_sfu, ap

    def density_kg_m3(self, t_s: float, lat_deg: float, lon_deg: float, alt_m: float) -> float:
        """Mass density (kg/m^3) at ``t_s`` (s since the epoch) and a geodetic position."""
        import datetime as _dt
        unix_s = math.floor(self._unix0_s + t_s)
        day, sec = divmod(unix_s, _SECONDS_PER_DAY)
        row = self._row
        if day != self._day:
            self._day = day
            row[0, 0] = (_dt.date(1970, 1, 1) + _dt.timedelta(days=day)).timetuple().tm_yday
            if self._sw is not None:
                row[0, 5], row[0, 6], row[0, 7:] = self._sw.on_day(day)
        row[0, 1] = sec
        row[0, 2], row[0, 3], row[0, 4] = lon_deg, lat_deg, alt_m / 1e3
        out = self._calc(row[:, 0], row[:, 1], row[:, 2], row[:, 3], row[:, 4], row[:, 5],
                         row[:, 6], row[:, 7:])
        return float(out[0, self._rho])


_SECONDS_PER_DAY = int(SECONDS_PER_DAY_s)  # an int: the day and second counts stay ints


def _unix_day(epoch_jd_utc: float, t_s: float = 0.0) -> int:
    """UTC day number since 1970-01-01 of ``t_s`` after the epoch (as NrlmsisPoint counts)."""
    unix_s = (epoch_jd_utc - JD_UNIX_EPOCH_day) * SECONDS_PER_DAY_s + t_s
    return math.floor(unix_s) // _SECONDS_PER_DAY


def _iso_day(unix_day: int) -> str:
    import datetime as _dt
    return (_dt.date(1970, 1, 1) + _dt.timedelta(days=int(unix_day))).isoformat()


class SpaceWeatherError(ValueError):
    """A space-weather file cannot be read or has no values for a day (message: one line)."""


# CelesTrak SW-All.csv columns that NRLMSIS needs (Kelso, CelesTrak "Space Weather Data",
# https://celestrak.org/SpaceData/SpaceWeather-Format.php).
_SW_COLUMNS = ("DATE", "AP_AVG", "F10.7_OBS", "F10.7_OBS_CENTER81")


class SpaceWeather:
    """NRLMSIS's activity inputs for each UTC day, from a CelesTrak space-weather file.

    For UTC day D the inputs are NRLMSIS's convention (Picone et al. 2002, NRLMSISE-00, kept
    by Emmert et al. 2021; pymsis ``utils.get_f107_ap``): the daily F10.7 of day D - 1
    (``F10.7_OBS``, the observed flux, not the 1-AU adjusted one), the 81-day average F10.7
    centred on D (``F10.7_OBS_CENTER81``) and the daily Ap of D (``AP_AVG``). Build it with
    :func:`read_space_weather_csv`.

    Attributes
    ----------
    path : str
        The file read.
    first_day : int
        UTC day number (days since 1970-01-01) of index 0.
    f107_sfu, f107a_sfu, ap : (D,) ndarray (read-only)
        The inputs of day ``first_day + i``, NaN where the file has none (index 0's F10.7,
        whose previous day is not in the file, days missing from the file, negative Ap).
    """

    def __init__(self, path: str, first_day: int, f107_sfu, f107a_sfu, ap):
        self.path = str(path)
        self.first_day = int(first_day)
        self.f107_sfu, self.f107a_sfu, self.ap = _frozen(f107_sfu), _frozen(f107a_sfu), \
            _frozen(ap)
        ok = np.isfinite(self.f107_sfu) & np.isfinite(self.f107a_sfu) & np.isfinite(self.ap)
        ok.setflags(write=False)
        self._complete = ok
        if not ok.any():
            raise SpaceWeatherError("has no day with F10.7 of the previous day, the 81-day "
                                    "F10.7 and Ap all given")

    @property
    def day_range(self) -> tuple[int, int]:
        """First and last UTC day numbers with all three inputs."""
        idx = np.flatnonzero(self._complete)
        return self.first_day + int(idx[0]), self.first_day + int(idx[-1])

    def _range_text(self) -> str:
        lo, hi = self.day_range
        return (f"its days run from {_iso_day(lo)} to {_iso_day(hi)} (F10.7 is the previous "
                "day's, so the file's first date serves only the next)")

    def on_day(self, unix_day: int) -> tuple[float, float, float]:
        """(F10.7 of the previous day sfu, 81-day F10.7 sfu, Ap) for UTC day ``unix_day``.

        Raises
        ------
        SpaceWeatherError
            The file has no values for that day (the message names the date and the range).
        """
        i = int(unix_day) - self.first_day
        if not (0 <= i < self._complete.size and self._complete[i]):
            raise SpaceWeatherError(f"has no values for {_iso_day(unix_day)}; "
                                    + self._range_text())
        return float(self.f107_sfu[i]), float(self.f107a_sfu[i]), float(self.ap[i])

    def at_time(self, epoch_jd_utc: float, t_s: float = 0.0) -> tuple[float, float, float]:
        """:meth:`on_day` of the UTC day ``t_s`` seconds after the epoch (JD UTC)."""
        return self.on_day(_unix_day(epoch_jd_utc, t_s))

    def check_covers(self, epoch_jd_utc: float, duration_s: float) -> None:
        """Check that every UTC day from the epoch to ``duration_s`` after it has values.

        Raises
        ------
        SpaceWeatherError
            The first day without values (the message names it, the file's range and the
            span asked for).
        """
        first, last = _unix_day(epoch_jd_utc), _unix_day(epoch_jd_utc, duration_s)
        for day in range(first, last + 1):
            try:
                self.on_day(day)
            except SpaceWeatherError as exc:
                raise SpaceWeatherError(f"{exc}; the run needs {_iso_day(first)} to "
                                        f"{_iso_day(last)}") from None

    def values_at(self, epoch_jd_utc: float, t_s):
        """(f107_sfu, f107a_sfu, ap) arrays at times ``t_s`` (s since the epoch), for
        :func:`nrlmsis_density_kg_m3`; shapes as ``np.atleast_1d(t_s)``."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        vals = np.array([self.at_time(epoch_jd_utc, float(x)) for x in t.ravel()])
        vals = vals.reshape(t.shape + (3,))
        return vals[..., 0], vals[..., 1], vals[..., 2]


def read_space_weather_csv(path) -> SpaceWeather:
    """Read a CelesTrak space-weather file (``SW-All.csv`` format) into NRLMSIS's daily inputs.

    Parameters
    ----------
    path : str or os.PathLike
        A CSV file with a header row naming at least ``DATE`` (YYYY-MM-DD), ``AP_AVG``,
        ``F10.7_OBS`` and ``F10.7_OBS_CENTER81`` (columns found by name, in any order);
        ``F10.7_DATA_TYPE`` (OBS, INT, PRD, PRM) is read where present.

    Returns
    -------
    SpaceWeather
        Day D holds F10.7 of D - 1, the 81-day F10.7 centred on D and Ap of D.

    Raises
    ------
    SpaceWeatherError
        The file is missing, not such a CSV, has a column missing, a value that is no number,
        or dates that do not increase (one line naming the line and the field).

    Notes
    -----
    The conventions are pymsis 0.13's (``pymsis.utils._load_f107_ap_data``, the reader of the
    same file; a test holds the two equal): monthly predictions (``PRM`` rows) are skipped; a
    negative Ap or an empty field means no value; an observed F10.7 <= 0 or > 400 sfu (a solar
    radio burst) is replaced by the day's 81-day average. Predicted (``PRD``) and interpolated
    (``INT``) days are used as the file gives them. pymsis's reader is not called: it keeps the
    file in process-wide state, picks columns by position, warns through ``warnings`` and would
    download CelesTrak's file for dates beyond a default one. The file is read once per (path,
    modification time, size).
    """
    import os
    p = os.path.abspath(os.path.expanduser(os.fspath(path)))
    try:
        st = os.stat(p)
    except OSError:
        raise SpaceWeatherError("no such file") from None
    return _read_space_weather_cached(p, st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=8)
def _read_space_weather_cached(path: str, mtime_ns: int, size: int) -> SpaceWeather:
    import csv
    import datetime as _dt

    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise SpaceWeatherError(f"cannot be read as a CSV file ({type(exc).__name__})") \
            from None
    if not rows:
        raise SpaceWeatherError("is empty; expected CelesTrak's SW-All.csv format (a header "
                                f"row with {', '.join(_SW_COLUMNS)})")
    head = [h.strip().upper() for h in rows[0]]
    missing = [c for c in _SW_COLUMNS if c not in head]
    if missing:
        raise SpaceWeatherError(f"has no column {missing[0]} in its header; expected "
                                f"CelesTrak's SW-All.csv format ({', '.join(_SW_COLUMNS)})")
    i_date, i_ap, i_f, i_fa = (head.index(c) for c in _SW_COLUMNS)
    i_type = head.index("F10.7_DATA_TYPE") if "F10.7_DATA_TYPE" in head else None
    epoch = _dt.date(1970, 1, 1)

    def number(line_no, row, i):
        text = row[i].strip() if i < len(row) else ""
        if not text:
            return math.nan
        try:
            value = float(text)
        except ValueError:
            raise SpaceWeatherError(f"line {line_no}: {head[i]} = {text!r} is not a number") \
                from None
        if not math.isfinite(value):
            raise SpaceWeatherError(f"line {line_no}: {head[i]} = {text!r} is not a number")
        return value

    days, ap, f107, f107a = [], [], [], []
    for line_no, row in enumerate(rows[1:], start=2):
        if not row or not any(x.strip() for x in row):
            continue
        kind = row[i_type].strip().upper() if i_type is not None and i_type < len(row) else ""
        if kind == "PRM":
            continue  # a monthly prediction stands for a month, not for its first day
        try:
            day = (_dt.date.fromisoformat(row[i_date].strip()) - epoch).days
        except (ValueError, IndexError):
            raise SpaceWeatherError(f"line {line_no}: DATE = "
                                    f"{row[i_date] if i_date < len(row) else ''!r} is not a "
                                    "date YYYY-MM-DD") from None
        if days and day <= days[-1]:
            raise SpaceWeatherError(f"line {line_no}: DATE = {row[i_date].strip()!r} does not "
                                    f"follow {_iso_day(days[-1])}; expected increasing dates")
        a, f, fa = number(line_no, row, i_ap), number(line_no, row, i_f), number(line_no, row,
                                                                              i_fa)
        if f <= 0.0 or f > 400.0:  # pymsis: a radio burst or a fill value, not the EUV proxy
            f = fa
        days.append(day)
        ap.append(a if a >= 0.0 else math.nan)
        f107.append(f)
        f107a.append(fa)
    if not days:
        raise SpaceWeatherError("has no daily rows under its header")
    first = days[0]
    n = days[-1] - first + 1
    idx = np.asarray(days) - first
    full = {k: np.full(n, math.nan) for k in ("ap", "f107", "f107a")}
    full["ap"][idx], full["f107"][idx], full["f107a"][idx] = ap, f107, f107a
    # NRLMSIS reads the previous day's F10.7: day D gets row D - 1's value.
    prev_f107 = np.full(n, math.nan)
    prev_f107[1:] = full["f107"][:-1]
    return SpaceWeather(path, first, prev_f107, full["f107a"], full["ap"])


# Base altitudes (km) of the NRLMSIS table: spacing sized so that the log-linear
# interpolation between nodes of the global mean errs by < 0.5 % above 100 km and < 2 % below
# (measured against a 1-km grid at F10.7 = 70, 150 and 250 sfu; the spacing is
# sqrt(8 * 0.005 / |d2 ln(rho)/dh2|), tightest at 105-125 km where the scale height triples).
_NRLMSIS_TABLE_ALTITUDE_km = np.concatenate([
    np.arange(0.0, 100.0, 5.0), np.arange(100.0, 140.0, 2.0), np.arange(140.0, 200.0, 5.0),
    np.arange(200.0, 300.0, 10.0), np.arange(300.0, 1000.0, 25.0),
    np.arange(1000.0, 1500.1, 50.0)])
NRLMSIS_TABLE_ALTITUDE_m = _frozen(_NRLMSIS_TABLE_ALTITUDE_km, 1.0e3)
"""Base altitudes of :func:`nrlmsis_exponential_table`, m: 101 nodes from 0 to 1500 km (every
5 km to 100 km, 2 km to 140 km, 5 km to 200 km, 10 km to 300 km, 25 km to 1000 km, 50 km to
1500 km)."""

# The daily global mean's quadrature: UT 06:00 and 18:00, 8 longitudes 45 deg apart, 6
# Gauss-Legendre nodes in sin(latitude) (area weights). Against 12 UT x 36 lon x 16 lat it
# errs by < 5e-4 from 100 to 1500 km at F10.7 = 70, 150 and 250 sfu.
_MEAN_UT_h = (6.0, 18.0)
_MEAN_LON_deg = tuple(-157.5 + 45.0 * k for k in range(8))
_MEAN_N_LAT = 6


def nrlmsis_global_mean_density_kg_m3(epoch_jd_utc: float, f107_sfu: float, f107a_sfu: float,
                                      ap: float, altitude_m):
    """NRLMSIS 2.1's density averaged over the globe and the UTC day of the epoch, kg/m^3.

    ``<rho>(h) = (1/2) sum_i w_i (1/(U M)) sum_{u,m} rho(t_u, phi_i, lambda_m, h)``: an
    area-weighted mean over latitude (Gauss-Legendre nodes x_i = sin(phi_i), weights w_i,
    sum w_i = 2), a uniform mean over longitude and over UT times of the epoch's UTC day, so
    over local solar time (LST = UT + lambda / 15 deg/h).

    Parameters
    ----------
    epoch_jd_utc : float, day
        Julian date (UTC) of any time on the day to average over.
    f107_sfu, f107a_sfu, ap : float
        As in :func:`nrlmsis_density_kg_m3` (held for the day).
    altitude_m : float or (K,) array_like, m
        Heights above the WGS84 ellipsoid.

    Returns
    -------
    float or (K,) ndarray, kg/m^3
        The arithmetic mean (drag is linear in the density).

    Notes
    -----
    UT 06:00 and 18:00 with longitudes -157.5 + 45 k deg (k = 0..7) and 6 latitudes; converged
    to < 5e-4 against a 12 x 36 x 16 grid from 100 to 1500 km at F10.7 = 70-250 sfu.
    """
    return _global_mean(epoch_jd_utc, f107_sfu, f107a_sfu, ap, altitude_m, _MEAN_UT_h,
                        _MEAN_LON_deg, _MEAN_N_LAT)


def _global_mean(epoch_jd_utc, f107_sfu, f107a_sfu, ap, altitude_m, ut_h, lon_deg, n_lat):
    h_m = np.asarray(altitude_m, dtype=float)
    day0_jd = math.floor(epoch_jd_utc - 0.5) + 0.5  # 00:00 UTC of the epoch's day
    x, w = np.polynomial.legendre.leggauss(n_lat)
    ut, lon, lat, alt = np.meshgrid(np.asarray(ut_h, float) * 3600.0, np.asarray(lon_deg, float),
                                    np.degrees(np.arcsin(x)), np.ravel(h_m), indexing="ij")
    weight = np.broadcast_to((w / 2.0)[None, None, :, None], ut.shape)
    rho = nrlmsis_density_kg_m3(day0_jd, ut.ravel(), lat.ravel(), lon.ravel(), alt.ravel(),
                                f107_sfu, f107a_sfu, ap).reshape(ut.shape)
    mean = np.sum(rho * weight, axis=(0, 1, 2)) / (ut.shape[0] * ut.shape[1])
    return float(mean[0]) if h_m.ndim == 0 else mean.reshape(h_m.shape)


def nrlmsis_exponential_table(epoch_jd_utc: float, f107_sfu: float, f107a_sfu: float,
                              ap: float, altitude_m=NRLMSIS_TABLE_ALTITUDE_m) -> ExponentialTable:
    """A continuous piecewise-exponential table through NRLMSIS 2.1's daily global mean.

    ``rho_k = <rho>(h_k)`` (:func:`nrlmsis_global_mean_density_kg_m3` on the epoch's UTC day)
    and ``H_k = (h_{k+1} - h_k) / ln(rho_k / rho_{k+1})``, so band k ends exactly on
    ``rho_{k+1}`` and the table interpolates ln <rho> linearly between nodes; the last band
    keeps the scale height of the one below it.

    Parameters
    ----------
    epoch_jd_utc : float, day
        Julian date (UTC) of the scenario epoch: the table is the mean over its UTC day.
    f107_sfu, f107a_sfu, ap : float
        That day's activity, as in :func:`nrlmsis_density_kg_m3`.
    altitude_m : (K,) array_like, m
        Base altitudes, strictly increasing, K >= 2 (default :data:`NRLMSIS_TABLE_ALTITUDE_m`).

    Returns
    -------
    ExponentialTable
        For :class:`PiecewiseExponentialAtmosphere` (scale 1) or the compiled force model.

    Raises
    ------
    ValueError
        Fewer than two altitudes, not increasing, or a mean density that does not decrease.

    Notes
    -----
    A tabulated NRLMSIS is a static, spherically symmetric atmosphere: it has the model's
    altitude profile, solar-activity and seasonal level on that day, but none of its diurnal,
    latitudinal or day-to-day variation (docs/atmosphere.md measures what that costs along an
    orbit). With the default grid the interpolation errs by < 0.5 % of the mean above 100 km.
    Results are cached per (day, activity, grid): the fit costs about 0.1 s (9700 NRLMSIS
    calls).
    """
    h = np.asarray(altitude_m, dtype=float)
    if h.ndim != 1 or h.size < 2 or np.any(np.diff(h) <= 0.0) or not np.all(np.isfinite(h)):
        raise ValueError("altitude_m must be a 1-D array of at least two finite, strictly "
                         "increasing heights")
    day0_jd = math.floor(epoch_jd_utc - 0.5) + 0.5
    return _table_cached(day0_jd, float(f107_sfu), float(f107a_sfu), float(ap), tuple(h))


@functools.lru_cache(maxsize=16)
def _table_cached(day0_jd, f107_sfu, f107a_sfu, ap, h_tuple) -> ExponentialTable:
    h = np.asarray(h_tuple)
    rho = nrlmsis_global_mean_density_kg_m3(day0_jd, f107_sfu, f107a_sfu, ap, h)
    ratio = rho[:-1] / rho[1:]
    if not np.all(ratio > 1.0):
        k = int(np.flatnonzero(~(ratio > 1.0))[0])
        raise ValueError(f"the NRLMSIS mean density does not decrease from {h[k]:.0f} m to "
                         f"{h[k + 1]:.0f} m; no exponential band fits")
    hs = np.diff(h) / np.log(ratio)
    return ExponentialTable(_frozen(h), _frozen(rho), _frozen(np.append(hs, hs[-1])))
