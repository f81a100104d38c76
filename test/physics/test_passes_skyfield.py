"""``laser-station passes --propagator sgp4`` against an independent prediction: skyfield.

Three public element sets, each over the three stations of ``config/examples/network.yaml``
(epsilon 10, 10 and 20 deg) for one day from the element epoch:

- ISS (25544), epoch 2018-07-03, from skyfield's own tests (``test/reference/iss_25544_2018.tle``,
  provenance there);
- DELTA 1 DEB (06251, perigee 377 km) and 28057 (sun-synchronous, 820 km), epoch 2006-06-25/26,
  from the SGP4 verification set (``test/reference/sgp4_ver_subset.tle``, provenance there).

Ours: :func:`laser_station.app.passes.predict` (the CLI's code) on a scenario with the TLE.
Theirs: ``EarthSatellite.find_events`` of skyfield 1.55, ``load.timescale(builtin=True)`` (its
bundled IERS tables; nothing is downloaded).

How the frames meet
-------------------
- Both run the same SGP4 (python-sgp4) on the same UTC time argument (skyfield passes
  ``t.whole`` and the UTC fraction, we the UTC Julian date), so the TEME states are the same.
- We rotate TEME to Earth-fixed by GMST (IAU 1982) of *UT1 = UTC*, no polar motion. Skyfield goes
  TEME -> GCRS -> ITRS through its full Earth orientation (precession, IAU 2000A nutation,
  GAST), which composes back to the same GMST-1982 rotation of TEME (``skyfield.sgp4lib.TEME``
  is defined that way), but evaluated at the *real UT1* from its IERS table; polar motion is off
  in skyfield too (no polar-motion table is loaded). Both use WGS84 geodetic stations and the
  ellipsoid normal for elevation, geometric positions (no light time, no refraction).
- So the one model difference is UT1 - UTC: 0.072 s on 2018-07-03 and 0.196 s on
  2006-06-25/26, i.e. the station sits ``omega_E R_E cos(lat) |UT1 - UTC|`` <= 56 m east or west
  of where skyfield puts it (at 52.4 deg, Potsdam). That changes an elevation by at most
  56 m / range: <= 0.003 deg at epsilon (range >= 1300 km) and <= 0.0086 deg at a culmination
  (range >= 375 km, below the lowest perigee here, 06251's 377 km);
  :func:`test_residual_is_ut1_minus_utc` shows that this is all of the residual.
- Skyfield's ``find_events`` stops refining when its bracket is under half a second and returns
  the bracket's end, so its rise and set times lie up to 0.5 s after the true crossing, and its
  culmination within 0.5 s of the maximum (an elevation error <= el'' (0.5 s)^2 / 2 < 0.001 deg
  here). Ours are exact to 1e-6 s on SGP4's states.

Hence AOS/LOS agree within 0.5 s and the maximum elevation within 0.01 deg. Measured (worst of
the 45 passes): AOS 0.14 s, LOS 0.19 s, maximum elevation 0.0042 deg; with UT1 = UTC imposed on
skyfield, its elevation at our AOS, LOS and culmination is epsilon or our maximum to 2e-6 deg.
"""

import math
from pathlib import Path
import re

import numpy as np
import pytest
from skyfield.api import EarthSatellite, load, wgs84
import yaml

from laser_station.app import passes
from laser_station.physics.constants import OMEGA_EARTH_GMST_rad_s, R_EARTH_WGS84_m
from laser_station.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "test" / "reference"
NETWORK = ROOT / "config" / "examples" / "network.yaml"

AOS_LOS_TOL_s = 0.5  # skyfield's find_events bracket (module docstring)
MAX_ELEVATION_TOL_deg = 0.01  # UT1 - UTC over the culmination range, plus skyfield's sampling


def _tle(path: Path, norad: str) -> tuple[str, str]:
    """Lines 1 and 2 (69 columns: the verification file appends its run's times) of one set."""
    lines = [ln[:69] for ln in path.read_text().splitlines() if ln[:2] in ("1 ", "2 ")]
    for l1, l2 in zip(lines[::2], lines[1::2]):
        if l1[2:7] == norad:
            return l1, l2
    raise KeyError(norad)


TARGETS = {
    "iss_25544": (REF / "iss_25544_2018.tle", "25544"),
    "delta1_deb_06251": (REF / "sgp4_ver_subset.tle", "06251"),
    "sun_sync_28057": (REF / "sgp4_ver_subset.tle", "28057"),
}


def _scenario(target: str):
    l1, l2 = _tle(*TARGETS[target])
    d = yaml.safe_load(NETWORK.read_text())
    d["orbit"] = {"tle_line1": l1, "tle_line2": l2}  # epoch: the element epoch
    return load_scenario(d), (l1, l2)


def _skyfield_passes(sat, top, t0, t1, eps_deg):
    """[(rise_s, set_s, culmination_s, max_alt_deg)] of full passes, s from t0."""
    t, ev = sat.find_events(top, t0, t1, altitude_degrees=eps_deg)
    sec = (t.tt - t0.tt) * 86400.0
    alt = (sat - top).at(t).altaz()[0].degrees
    out, rise, best = [], None, None
    for s_, e_, a_ in zip(sec, ev, alt):
        if e_ == 0:
            rise, best = s_, None
        elif e_ == 1 and rise is not None and (best is None or a_ > best[1]):
            best = (s_, a_)
        elif e_ == 2 and rise is not None:
            out.append((rise, s_, best[0], best[1]))
            rise = None
    return out


@pytest.fixture(scope="module")
def timescale():
    return load.timescale(builtin=True)


def _stations(s):
    return [(v.station.name, v.station, v.laser.min_elevation_deg) for v in s.station_views()]


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_sgp4_passes_match_skyfield_find_events(target, timescale):
    s, (l1, l2) = _scenario(target)
    prediction = passes.predict(s, days=1.0, propagator="sgp4")
    sat = EarthSatellite(l1, l2, ts=timescale)
    t0 = timescale.tt_jd(sat.epoch.tt)
    t1 = timescale.tt_jd(sat.epoch.tt + 1.0)
    # The bound of the module docstring, from skyfield's own UT1 - UTC at this epoch.
    lat_min = min(abs(st.latitude_deg) for _, st, _ in _stations(s))
    shift_m = OMEGA_EARTH_GMST_rad_s * R_EARTH_WGS84_m * math.cos(math.radians(lat_min)) \
        * abs(float(t0.dut1))
    assert math.degrees(shift_m / 375e3) < MAX_ELEVATION_TOL_deg, shift_m  # lowest perigee
    total = 0
    for name, st, eps_deg in _stations(s):
        top = wgs84.latlon(st.latitude_deg, st.longitude_deg, st.altitude_m)
        theirs = _skyfield_passes(sat, top, t0, t1, eps_deg)
        ours = [r for r in prediction.rows if r["station"] == name and not r["cut"]]
        assert len(ours) == len(theirs), (name, [r["aos_s"] for r in ours], theirs)
        for r, (rise, set_, _, max_alt) in zip(ours, theirs):
            where = f"{target} over {name}, AOS {r['aos_utc']}"
            assert abs(r["aos_s"] - rise) <= AOS_LOS_TOL_s, (where, r["aos_s"], rise)
            assert abs(r["los_s"] - set_) <= AOS_LOS_TOL_s, (where, r["los_s"], set_)
            assert abs(r["max_elevation_deg"] - max_alt) <= MAX_ELEVATION_TOL_deg, (
                where, r["max_elevation_deg"], max_alt)
            total += 1
    assert total >= 10, total


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_residual_is_ut1_minus_utc(target):
    """With UT1 = UTC imposed on skyfield, its elevation at our times is ours to 1e-5 deg.

    A constant Delta T = TT - UTC (32.184 s + the leap seconds) makes skyfield's UT1 equal UTC,
    our convention; what is left is round-off and the two root finders' tolerances.
    """
    s, (l1, l2) = _scenario(target)
    prediction = passes.predict(s, days=1.0, propagator="sgp4")
    builtin = load.timescale(builtin=True)
    epoch = EarthSatellite(l1, l2, ts=builtin).epoch
    tt_minus_utc_s = round(float(epoch.delta_t + epoch.dut1), 3)  # TT - UT1 + UT1 - UTC
    ts = load.timescale(delta_t=tt_minus_utc_s)
    sat = EarthSatellite(l1, l2, ts=ts)
    t0 = sat.epoch
    assert abs(float(t0.dut1)) < 1e-9
    for name, st, eps_deg in _stations(s):
        top = wgs84.latlon(st.latitude_deg, st.longitude_deg, st.altitude_m)
        rows = [r for r in prediction.rows if r["station"] == name]
        for key, expected in (("aos_s", None), ("los_s", None), ("culmination_s", "max")):
            # whole + fraction: a single float64 TT Julian date resolves only 40 us
            t = ts.tt_jd(t0.whole, t0.tt_fraction + np.array([r[key] for r in rows]) / 86400.0)
            alt = np.atleast_1d((sat - top).at(t).altaz()[0].degrees)
            want = np.array([r["max_elevation_deg"] if expected else eps_deg for r in rows])
            assert np.max(np.abs(alt - want), initial=0.0) < 1e-5, (target, name, key)



def test_skyfield_stays_a_test_only_dependency():
    uses = [p for p in (ROOT / "laser_station").rglob("*.py")
            if re.search(r"^\s*(from|import)\s+skyfield\b", p.read_text(), re.M)]
    assert not uses, uses
    assert "skyfield" not in (ROOT / "requirements.txt").read_text()
    assert "skyfield==" in (ROOT / "requirements-test.txt").read_text()
