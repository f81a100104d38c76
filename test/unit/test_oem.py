"""``ephemeris.oem`` (``app.oem``): a CCSDS OEM that an independent reader reads back.

The reader below is written from the text of CCSDS 502.0-B-2 (*Orbit Data Messages*, Blue Book
Issue 2, 2009), not from ``app.oem``: Sec. 5.2 (the OEM's header, metadata and data lines,
Tables 5-2 and 5-3), Sec. 7 (KVN: ``KEYWORD = value``, COMMENT lines, blank lines allowed, the
epoch format of Sec. 7.5.10) and Annex A (the reference frames). It checks what the standard
says a reader may rely on and rejects what it forbids; a detector test feeds it broken files.

A second reader is a library: ``oem`` (PyPI, Brad Sease, MIT; pinned in requirements-test.txt),
which parses KVN and XML OEMs of versions 1.0-3.0 into numpy states and astropy epochs.

The states are compared with what was given to the digits written: a value written with ``d``
decimals differs from the float it stands for by at most half a unit of the last digit
(``0.5 * 10**-d``), plus the error of reading the decimal string back into a float64 (half an
ulp of the value; a few ulps allowed).
"""

from datetime import datetime, timedelta
from pathlib import Path
import re
import warnings

import numpy as np
from oem import OrbitEphemerisMessage  # the second reader: oem (PyPI, B. Sease), test only
import pytest

from laser_station.app import oem, output
from laser_station.physics.constants import MU_EARTH_m3_s2
from laser_station.scenario import load_scenario
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"

# --- a reader from CCSDS 502.0-B-2 ------------------------------------------------------------

# Sec. 7.5.10: YYYY-MM-DDThh:mm:ss[.d->d][Z] or YYYY-DDDThh:mm:ss[.d->d][Z].
EPOCH_RE = re.compile(r"^\d{4}-(\d{2}-\d{2}|\d{3})T\d{2}:\d{2}:\d{2}(\.\d+)?Z?$")
NUMBER_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
HEADER_REQUIRED = ("CREATION_DATE", "ORIGINATOR")  # Table 5-2
META_REQUIRED = ("OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM",
                 "START_TIME", "STOP_TIME")  # Table 5-3
META_OPTIONAL = ("REF_FRAME_EPOCH", "USEABLE_START_TIME", "USEABLE_STOP_TIME",
                 "INTERPOLATION", "INTERPOLATION_DEGREE")
# Annex A (the frames a REF_FRAME may name) and the time systems of Annex A's Table A-2.
FRAMES = {"EME2000", "GCRF", "GRC", "ICRF", "ITRF2000", "ITRF-93", "ITRF-97", "MCI", "TDR",
          "TEME", "TOD"}
TIME_SYSTEMS = {"GMST", "GPS", "MET", "MRT", "SCLK", "TAI", "TCB", "TDB", "TCG", "TT", "UT1",
                "UTC"}


class OemError(ValueError):
    """The text is not an OEM as CCSDS 502.0-B-2 defines it."""


def _epoch(text: str) -> datetime:
    if not EPOCH_RE.match(text):
        raise OemError(f"epoch {text!r} is not in the format of Sec. 7.5.10")
    return datetime.fromisoformat(text.rstrip("Z"))


def read_oem(text: str) -> dict:
    """{"version", "header", "segments": [{"meta", "epochs", "states" (N, 6), "decimals"}]}."""
    lines = [(i + 1, ln.strip()) for i, ln in enumerate(text.splitlines()) if ln.strip()]
    if not lines or not re.match(r"^CCSDS_OEM_VERS\s*=\s*\d+\.\d+$", lines[0][1]):
        raise OemError("the first line must be CCSDS_OEM_VERS = version (Table 5-2)")
    out = {"version": lines[0][1].split("=")[1].strip(), "header": {}, "segments": []}
    where, seg = "header", None
    for no, ln in lines[1:]:
        if ln.startswith("COMMENT"):
            if where == "data" and seg["epochs"]:
                raise OemError(f"line {no}: COMMENT only at the start of the data (Sec. 5.2.4)")
            continue
        if ln == "META_START":
            if where == "meta":
                raise OemError(f"line {no}: META_START inside the metadata")
            seg = {"meta": {}, "epochs": [], "states": [], "decimals": []}
            out["segments"].append(seg)
            where = "meta"
        elif ln == "META_STOP":
            if where != "meta":
                raise OemError(f"line {no}: META_STOP without META_START")
            missing = [k for k in META_REQUIRED if k not in seg["meta"]]
            if missing:
                raise OemError(f"metadata lacks {missing} (Table 5-3)")
            where = "data"
        elif where in ("header", "meta"):
            key, eq, value = ln.partition("=")
            key, value = key.strip(), value.strip()
            allowed = HEADER_REQUIRED if where == "header" else META_REQUIRED + META_OPTIONAL
            if not eq or key not in allowed or not value:
                raise OemError(f"line {no}: {ln!r} is no {where} keyword = value")
            (out["header"] if where == "header" else seg["meta"])[key] = value
        else:
            fields = ln.split()
            if len(fields) not in (7, 10) or not all(NUMBER_RE.match(f) for f in fields[1:]):
                raise OemError(f"line {no}: {ln!r} is no 'epoch x y z vx vy vz [ax ay az]'")
            seg["epochs"].append(fields[0])
            seg["states"].append([float(f) for f in fields[1:7]])
            seg["decimals"].append([len(f.partition(".")[2]) for f in fields[1:7]])
    if where == "meta":
        raise OemError("the metadata is not closed by META_STOP")
    missing = [k for k in HEADER_REQUIRED if k not in out["header"]]
    if missing or not out["segments"]:
        raise OemError(f"header lacks {missing} or no segment (Table 5-2)")
    for seg in out["segments"]:
        meta = seg["meta"]
        if meta["REF_FRAME"] not in FRAMES or meta["TIME_SYSTEM"] not in TIME_SYSTEMS:
            raise OemError(f"REF_FRAME {meta['REF_FRAME']!r} or TIME_SYSTEM "
                           f"{meta['TIME_SYSTEM']!r} not of Annex A")
        times = [_epoch(e) for e in seg["epochs"]]
        if not times:
            raise OemError("a segment without data lines")
        start, stop = _epoch(meta["START_TIME"]), _epoch(meta["STOP_TIME"])
        if any(b <= a for a, b in zip(times, times[1:])):
            raise OemError("the data lines' epochs do not increase (Sec. 5.2.4)")
        if times[0] < start or times[-1] > stop:
            raise OemError("a data line's epoch outside START_TIME..STOP_TIME")
        seg["times"] = times
        seg["states"] = np.array(seg["states"])
        seg["decimals"] = np.array(seg["decimals"])
    return out


def within_written_digits(read, given, decimals) -> np.ndarray:
    """|read - given| <= half a unit of the last digit written (+ 4 ulp of the float read)."""
    tol = 0.5 * 10.0 ** (-decimals.astype(float)) + 4.0 * np.spacing(np.abs(given))
    return np.abs(read - given) <= tol


def read_with_library(path):
    """The file through ``oem``'s ``OrbitEphemerisMessage.open``."""
    with warnings.catch_warnings():
        # oem 0.4.5 leaves one handle of the file it sniffs to the garbage collector.
        warnings.simplefilter("ignore", ResourceWarning)
        # astropy warns once its pinned leap-second table (astropy-iers-data) is past its
        # expiry date; the epochs here are 2025 and after 2016's last leap second, which every
        # table since 2017 holds, so an expired table reads them the same.
        warnings.filterwarnings("ignore", message=".*leap-second.*expired.*")
        return OrbitEphemerisMessage.open(str(path))


def check_with_library(path, t_s, given_km, epoch: datetime) -> None:
    """``oem`` reads the states back to the digits written and the epochs to 1 us."""
    msg = read_with_library(path)
    assert msg.version == "2.0"
    assert msg.header["ORIGINATOR"] == "laser_station"
    (seg,) = msg.segments
    assert (seg.metadata["REF_FRAME"], seg.metadata["TIME_SYSTEM"],
            seg.metadata["CENTER_NAME"]) == ("TEME", "UTC", "EARTH")
    states = msg.states
    assert len(states) == len(t_s)
    got_km = np.array([np.concatenate([s.position, s.velocity]) for s in states])
    decimals = np.array([oem.POSITION_DECIMALS_km] * 3 + [oem.VELOCITY_DECIMALS_km_s] * 3)
    assert within_written_digits(got_km, given_km, np.broadcast_to(decimals, got_km.shape)).all()
    # The library's epochs (astropy Time, UTC), as UTC calendar strings: no leap-second table.
    elapsed_s = np.array([(datetime.fromisoformat(s.epoch.utc.isot) - epoch).total_seconds()
                          for s in states])
    assert np.all(np.abs(elapsed_s - np.asarray(t_s)) <= 0.5e-6 + 1e-9)


# --- synthetic states ---------------------------------------------------------------------------


def _synthetic(n=200, seed=7):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.5e-6 + 1e-6, 90.0, n))  # steps down to ~1.5 us apart
    r = rng.uniform(-7.5e6, 7.5e6, (n, 3))
    v = rng.uniform(-8e3, 8e3, (n, 3))
    return t, r, v


def test_synthetic_states_read_back_to_the_digits_written(tmp_path):
    t, r, v = _synthetic()
    epoch = "2025-01-01T00:00:00Z"
    path = oem.write_oem(tmp_path / "e.oem", t, r, v, epoch, object_name="DEBRIS",
                         object_id="UNKNOWN", creation_date=datetime(2026, 1, 2, 3, 4, 5))
    msg = read_oem(path.read_text())
    assert msg["version"] == "2.0"
    assert msg["header"] == {"CREATION_DATE": "2026-01-02T03:04:05.000000",
                             "ORIGINATOR": "laser_station"}
    (seg,) = msg["segments"]
    assert seg["meta"]["REF_FRAME"] == "TEME" and seg["meta"]["TIME_SYSTEM"] == "UTC"
    assert seg["meta"]["CENTER_NAME"] == "EARTH"
    assert (seg["decimals"][:, :3] == oem.POSITION_DECIMALS_km).all()
    assert (seg["decimals"][:, 3:] == oem.VELOCITY_DECIMALS_km_s).all()
    given_km = np.hstack([r, v]) / 1e3
    assert within_written_digits(seg["states"], given_km, seg["decimals"]).all()
    # 1 mm and 1 um/s, what the issue asks, are more than the digits written.
    assert 0.5 * 10.0 ** -oem.POSITION_DECIMALS_km * 1e3 < 1e-3  # m
    assert 0.5 * 10.0 ** -oem.VELOCITY_DECIMALS_km_s * 1e3 < 1e-6  # m/s
    # Epochs: the scenario epoch plus t_s, written to the microsecond (rounding: 0.5 us).
    elapsed_s = np.array([(e - datetime(2025, 1, 1)).total_seconds() for e in seg["times"]])
    assert np.all(np.abs(elapsed_s - t) <= 0.5e-6 + 1e-9)
    assert seg["meta"]["START_TIME"] == seg["epochs"][0]
    assert seg["meta"]["STOP_TIME"] == seg["epochs"][-1]
    # Up to 90 s apart: no interpolation is promised.
    assert "INTERPOLATION" not in seg["meta"]
    check_with_library(path, t, given_km, datetime(2025, 1, 1))


def test_dense_samples_name_their_interpolation(tmp_path):
    t = np.arange(0.0, 600.0, 30.0)
    r = np.tile([7.0e6, 0.0, 0.0], (t.size, 1))
    v = np.tile([0.0, 7.5e3, 0.0], (t.size, 1))
    path = oem.write_oem(tmp_path / "e.oem", t, r, v, "2025-01-01T00:00:00Z")
    (seg,) = read_oem(path.read_text())["segments"]
    assert seg["meta"]["INTERPOLATION"] == "HERMITE"
    assert int(seg["meta"]["INTERPOLATION_DEGREE"]) == 5


def test_an_epoch_with_an_offset_and_a_leap_second(tmp_path):
    t = np.array([0.0, 1.25, 7200.0])
    r = np.tile([7.0e6, 0.0, 0.0], (3, 1))
    v = np.tile([0.0, 7.5e3, 0.0], (3, 1))
    # 23:59:60 of 2016-12-31 is the next minute's start, as julian_date_from_iso takes it.
    path = oem.write_oem(tmp_path / "leap.oem", t, r, v, "2016-12-31T23:59:60Z")
    seg = read_oem(path.read_text())["segments"][0]
    assert seg["epochs"][:2] == ["2017-01-01T00:00:00.000000", "2017-01-01T00:00:01.250000"]
    assert "leap second" not in path.read_text()  # starts after it
    path = oem.write_oem(tmp_path / "span.oem", t, r, v, "2016-12-31T23:00:00+00:00")
    text = path.read_text()
    assert "COMMENT The run spans the leap second 2016-12-31T23:59:60 UTC" in text
    assert read_oem(text)["segments"][0]["epochs"][-1] == "2017-01-01T01:00:00.000000"
    path = oem.write_oem(tmp_path / "zone.oem", t, r, v, "2025-01-01T02:00:00+02:00")
    assert read_oem(path.read_text())["segments"][0]["epochs"][0] == "2025-01-01T00:00:00.000000"


@pytest.mark.parametrize("t, r, v, match", [
    ([0.0, 1.0], np.zeros((3, 3)), np.zeros((2, 3)), r"shapes"),
    ([0.0, 0.0], np.ones((2, 3)), np.ones((2, 3)), r"strictly increasing"),
    ([0.0, 1e-7], np.ones((2, 3)), np.ones((2, 3)), r"at least 1 us apart"),
    ([0.0, 1.0], [[np.nan] * 3, [1.0] * 3], np.ones((2, 3)), r"NaN"),
])
def test_bad_states_are_refused_in_one_line(tmp_path, t, r, v, match):
    with pytest.raises(ValueError, match=match):
        oem.write_oem(tmp_path / "bad.oem", t, r, v, "2025-01-01T00:00:00Z")
    assert not list(tmp_path.iterdir())  # nothing written, no .part left


def test_a_bad_epoch_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"epoch_utc = 'yesterday'; expected an ISO 8601"):
        oem.write_oem(tmp_path / "bad.oem", [0.0], [[7e6, 0, 0]], [[0, 7.5e3, 0]], "yesterday")


# --- the detector: the reader rejects what the standard forbids ---------------------------------


def _good_text(tmp_path) -> str:
    t = np.arange(0.0, 300.0, 30.0)
    r = np.tile([7.0e6, 1.0, 2.0], (t.size, 1))
    v = np.tile([3.0, 7.5e3, 4.0], (t.size, 1))
    return oem.write_oem(tmp_path / "good.oem", t, r, v, "2025-01-01T00:00:00Z").read_text()


# Each corruption, and whether oem 0.4.5 rejects it too (it accepts an unknown frame or time
# system, a late COMMENT and a STOP_TIME before the last epoch).
@pytest.mark.parametrize("corrupt, library_too", [
    (lambda s: s.replace("REF_FRAME = TEME\n", ""), True),  # a required key gone
    (lambda s: s.replace("REF_FRAME = TEME", "REF_FRAME = NOT_A_FRAME"), False),
    (lambda s: s.replace("TIME_SYSTEM = UTC", "TIME_SYSTEM = LOCAL"), False),
    (lambda s: s.replace("CCSDS_OEM_VERS = 2.0\n", ""), True),
    (lambda s: s.replace("META_STOP\n", ""), True),
    (lambda s: s.replace("ORIGINATOR = laser_station\n", ""), True),
    (lambda s: s.rstrip("\n").rsplit(" ", 1)[0] + "\n", True),  # a data line lacks z_dot
    (lambda s: s.replace("2025-01-01T00:01:00.000000 7000", "2025-01-01T00:00:00.000000 7000"),
     True),  # two epochs the same
    (lambda s: s.replace("2025-01-01T00:01:00.000000 7000", "2025-01-01 00:01:00 7000"), True),
    (lambda s: s.replace("7000.0000000", "7OOO.0000000", 1), True),
    (lambda s: s + "COMMENT too late\n", False),
    (lambda s: s.replace("STOP_TIME = 2025-01-01T00:04:30", "STOP_TIME = 2025-01-01T00:04:00"),
     False),
])
def test_the_readers_reject_a_corrupted_file(tmp_path, corrupt, library_too):
    good = _good_text(tmp_path)
    read_oem(good)  # the file as written passes both
    read_with_library(tmp_path / "good.oem")
    bad = corrupt(good)
    assert bad != good
    with pytest.raises(OemError):
        read_oem(bad)
    if library_too:
        (tmp_path / "bad.oem").write_text(bad)
        with pytest.raises((KeyError, ValueError)):
            read_with_library(tmp_path / "bad.oem")


# --- a run's ephemeris.oem ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def default_run():
    # The default scenario over its first 2 h (a pass and its firing included).
    return engine.simulate(load_scenario(DEFAULT, ["stop.max_duration_s=7200"]))


def test_a_run_writes_its_states_to_ephemeris_oem(default_run, tmp_path):
    paths = output.write_all(default_run, tmp_path, parallel=False)
    assert paths["ephemeris"] == tmp_path / "ephemeris.oem"
    msg = read_oem(paths["ephemeris"].read_text())
    (seg,) = msg["segments"]
    meta = seg["meta"]
    assert msg["header"]["ORIGINATOR"] == "laser_station"
    assert (meta["REF_FRAME"], meta["TIME_SYSTEM"], meta["CENTER_NAME"]) == (
        "TEME", "UTC", "EARTH")
    assert (meta["OBJECT_NAME"], meta["OBJECT_ID"]) == ("DEBRIS", "UNKNOWN")
    traj = getattr(default_run, "trajectory", None) or default_run.timeseries
    t = np.asarray(traj["t_s"])
    keep = np.concatenate(([True], np.diff(t) > 0))
    given_m = np.column_stack([np.asarray(traj[k])[keep] for k in (
        "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")])
    assert len(seg["epochs"]) == keep.sum() >= 2
    assert within_written_digits(seg["states"], given_m / 1e3, seg["decimals"]).all()
    epoch = datetime.fromisoformat(default_run.scenario["orbit"]["epoch_utc"].rstrip("Z"))
    elapsed_s = np.array([(e - epoch).total_seconds() for e in seg["times"]])
    assert np.all(np.abs(elapsed_s - t[keep]) <= 0.5e-6 + 1e-9)
    assert seg["times"][-1] - seg["times"][0] == timedelta(seconds=round(t[-1] - t[0], 6))
    check_with_library(paths["ephemeris"], t[keep], given_m / 1e3, epoch)


def test_the_states_give_back_the_runs_orbit(default_run, tmp_path):
    """A cross-check of units and digits: the semi-major axis from the file's km and km/s by
    vis-viva equals the time series' ``a_km`` (from the engine's SI state). The rounding of
    the file (0.05 mm, 0.05 um/s) moves a by |da/dr| dr + |da/dv| dv = 2 (a/r)^2 dr
    + 2 a^2 v / mu dv < 0.2 mm at 7000 km; 1 mm allowed."""
    path = oem.write_run_ephemeris(default_run, tmp_path)
    (seg,) = read_oem(path.read_text())["segments"]
    r_m = np.linalg.norm(seg["states"][:, :3], axis=1) * 1e3
    v_m_s = np.linalg.norm(seg["states"][:, 3:], axis=1) * 1e3
    a_m = 1.0 / (2.0 / r_m - v_m_s**2 / MU_EARTH_m3_s2)
    series = default_run.timeseries
    t_file = np.array([(e - seg["times"][0]).total_seconds() for e in seg["times"]])
    t_file += float(np.asarray(oem.states_of(default_run)[0]["t_s"])[0])
    t_series = np.asarray(series["t_s"])
    # The file's samples at the steps' times (all of them without a dense trajectory).
    common, i_file, i_series = np.intersect1d(np.round(t_file, 6), np.round(t_series, 6),
                                              return_indices=True)
    if common.size == 0:
        pytest.skip("the dense samples share no time with the steps")
    assert np.allclose(a_m[i_file], np.asarray(series["a_km"])[i_series] * 1e3, rtol=0,
                       atol=1e-3)


def test_no_states_no_file(tmp_path):
    class Empty:
        timeseries = {}
        trajectory = None
    assert oem.write_run_ephemeris(Empty(), tmp_path) is None
    assert not list(tmp_path.iterdir())
