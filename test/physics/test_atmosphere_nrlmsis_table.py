"""NRLMSIS 2.1 tabulated for the compiled kernels: the table against the model it stands for.

``atmosphere.model: nrlmsis`` gives the reference mode and the numerical pass predictor a
piecewise-exponential table of NRLMSIS's daily global mean (physics/nrlmsis.py
``nrlmsis_exponential_table``); the stepping engine calls NRLMSIS at the debris. These tests
hold the table to the global mean, bound its error along an orbit by NRLMSIS's own diurnal and
latitudinal spread, and bound the reference's de-orbit time by the per-orbit density ratio.

Run as a script for the figures quoted in docs/atmosphere.md::

    PYTHONPATH=. .venv/bin/python test/physics/test_atmosphere_nrlmsis_table.py
"""

import math
from pathlib import Path

import numpy as np
import pytest

from laser_station.app.passes import predict
from laser_station.physics import fast
from laser_station.physics.atmosphere import (
    PiecewiseExponentialAtmosphere,
    height_above_ellipsoid_m,
)
from laser_station.physics.constants import MU_EARTH_m3_s2
from laser_station.physics.frames import julian_date_from_iso
from laser_station.physics.nrlmsis import (
    NRLMSIS_TABLE_ALTITUDE_m,
    _global_mean,
    nrlmsis_density_kg_m3,
    nrlmsis_exponential_table,
    nrlmsis_global_mean_density_kg_m3,
)
from laser_station.scenario import load_scenario, with_overrides
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
MSIS = ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=150",
        "atmosphere.ap=15"]
JD = julian_date_from_iso("2025-01-01T00:00:00Z")  # the default epoch
# Stepping vs reference on the table model: the project's tolerance for the two modes'
# de-orbit times (test/unit/test_engine.py; measured 0.02 % on the default).
MODES_REL = 5e-3


@pytest.mark.parametrize("f107, ap", [(70.0, 5.0), (150.0, 15.0), (250.0, 50.0)])
def test_table_is_the_global_mean_at_its_nodes_and_close_between(f107, ap):
    tab = nrlmsis_exponential_table(JD, f107, f107, ap)
    atm = PiecewiseExponentialAtmosphere(*tab)
    h = np.asarray(NRLMSIS_TABLE_ALTITUDE_m)
    # Nodes: the table passes through the mean it was fitted to, and each band ends on the
    # next node (continuous, so the kernels see no density jump at a band edge).
    mean = nrlmsis_global_mean_density_kg_m3(JD, f107, f107, ap, h)
    assert np.allclose(atm.density_kg_m3(h), mean, rtol=1e-12, atol=0.0)
    ends = tab.base_density_kg_m3[:-1] * np.exp(-np.diff(h) / tab.scale_height_m[:-1])
    assert np.allclose(ends, tab.base_density_kg_m3[1:], rtol=1e-12, atol=0.0)
    assert np.all(np.diff(tab.base_density_kg_m3) < 0.0)
    # Cross-check of the quadrature: an independent, 36 times denser grid (12 UT x 36
    # longitudes x 16 latitudes) gives the same mean to 1e-3 (the 96-point grid's measured
    # convergence: < 5e-4 from 100 to 1500 km at these activities).
    some = h[::8]
    dense = _global_mean(JD, f107, f107, ap, some, tuple(1.0 + 2.0 * k for k in range(12)),
                         tuple(-175.0 + 10.0 * k for k in range(36)), 16)
    assert np.allclose(atm.density_kg_m3(some), dense, rtol=1e-3, atol=0.0)
    # Between nodes: the log-linear interpolation of the mean errs by at most
    # dh^2 / 8 max|d2 ln rho / dh2|; the grid's spacing was chosen for 0.5 % above 100 km
    # (2 % below), measured on a 1 km grid. The midpoints are where that error peaks.
    mid = 0.5 * (h[:-1] + h[1:])
    err = np.log(atm.density_kg_m3(mid)
                 / nrlmsis_global_mean_density_kg_m3(JD, f107, f107, ap, mid))
    assert np.all(np.abs(err[mid > 100e3]) < 0.005), np.abs(err[mid > 100e3]).max()
    assert np.all(np.abs(err[mid < 100e3]) < 0.02), np.abs(err[mid < 100e3]).max()


def _day_of_states():
    """A day of the default orbit (laser and drag off, J2 on), every engine step."""
    s = load_scenario(DEFAULT, ["atmosphere.model=none", "laser.coupling_N_per_W=0",
                                "stop.max_duration_s=86400"])
    ts = engine.simulate(s, record=True).timeseries
    return ts["t_s"], np.stack([ts["x_m"], ts["y_m"], ts["z_m"]])


def _table_and_direct(s, t_s, r_eci_m):
    """Density of the compiled table (the reference's) and NRLMSIS at the debris (the
    stepping engine's), kg/m^3, at each state."""
    model = assembly.force_model(s)
    drag = assembly.make_drag(s)
    rho_tab = np.array([fast.density_kg_m3(r_eci_m[:, k], model) for k in range(t_s.size)])
    rho_msis = np.array([drag.density_kg_m3(t_s[k], r_eci_m[:, k]) for k in range(t_s.size)])
    return rho_tab, rho_msis


def _spread(h_m):
    """ln(<rho> / rho_max) and ln(<rho> / rho_min) of NRLMSIS over the globe and the epoch
    day (8 UT x 24 longitudes x 37 latitudes, 5 deg), at heights ``h_m``."""
    ut = np.arange(0.0, 24.0, 3.0) * 3600.0
    lon, lat = np.arange(-180.0, 180.0, 15.0), np.arange(-90.0, 90.1, 5.0)
    T, LON, LAT, H = np.meshgrid(ut, lon, lat, h_m, indexing="ij")
    rho = nrlmsis_density_kg_m3(JD, T.ravel(), LAT.ravel(), LON.ravel(), H.ravel(), 150.0,
                                150.0, 15.0).reshape(T.shape)
    mean = nrlmsis_global_mean_density_kg_m3(JD, 150.0, 150.0, 15.0, h_m)
    return (np.log(mean / rho.max(axis=(0, 1, 2))), np.log(mean / rho.min(axis=(0, 1, 2))))


def test_along_orbit_error_is_bounded_by_the_diurnal_and_latitudinal_spread():
    """Along a day of the default orbit, ln(rho_table / rho_NRLMSIS) lies within NRLMSIS's
    own spread about its global mean at that height, [ln(<rho>/max), ln(<rho>/min)] over the
    globe and the day, widened by 0.015: 0.005 for the table's interpolation (above) and 0.01
    for the 5-degree, 1-hour-LST grid finding the extremes (the extremes are flat to second
    order: 0.3 (2 pi / 24 h)^2 (1 h)^2 / 8 = 0.002) and for interpolating the spread over 5 km.

    The bound is the table's nature, not a tuning: a global mean cannot be further from a
    point than the point's own excursion from that mean. It fails if the table is at the
    wrong height (the sphere instead of the ellipsoid: +18 km at 65 deg, +0.5 in ln), the
    wrong day or the wrong model (Vallado's anchored table is +0.18 above the mean at 222 km,
    against a spread of 0.26).
    """
    s = load_scenario(DEFAULT, MSIS)
    t, r = _day_of_states()
    rho_tab, rho_msis = _table_and_direct(s, t, r)
    L = np.log(rho_tab / rho_msis)
    h = height_above_ellipsoid_m(r)
    nodes = np.arange(math.floor(h.min() / 5e3) * 5e3, h.max() + 5e3, 5e3)
    lo, hi = _spread(nodes)
    margin = 0.015
    assert np.all(L >= np.interp(h, nodes, lo) - margin)
    assert np.all(L <= np.interp(h, nodes, hi) + margin)
    # The orbit does see the diurnal variation: the test is not vacuous.
    assert L.max() - L.min() > 0.3


def _per_orbit_density_ratio(s):
    """Stepping run of ``s`` (NRLMSIS at the debris): its de-orbit time and the range
    [q_min, q_max] of q = (sum over one orbital period of rho_table dt) / (same of
    rho_NRLMSIS dt), over every window along the run."""
    res = engine.simulate(s, record=True)
    ts = res.timeseries
    t = ts["t_s"]
    r = np.stack([ts["x_m"], ts["y_m"], ts["z_m"]])
    rho_tab, rho_msis = _table_and_direct(s, t, r)
    dt = np.diff(t, append=t[-1])  # each sample holds until the next step
    ctab, cmsis = np.cumsum(rho_tab * dt), np.cumsum(rho_msis * dt)
    a_m = float(np.mean(np.linalg.norm(r, axis=0)))
    period_s = 2.0 * math.pi * math.sqrt(a_m ** 3 / MU_EARTH_m3_s2)
    k = np.arange(t.size)
    j = np.searchsorted(t, t + period_s)
    k, j = k[j < t.size], j[j < t.size]
    q = (ctab[j] - ctab[k]) / (cmsis[j] - cmsis[k])
    return res, float(q.min()), float(q.max())


def _deorbit_bound(s):
    """Stepping run (NRLMSIS at the debris) and reference (table) of ``s``, and the bound
    [lo, hi] on T_reference / T_stepping from the per-orbit density ratio."""
    stepped, q_min, q_max = _per_orbit_density_ratio(s)
    ref = engine.simulate_reference(s)
    assert stepped.deorbited and ref.deorbited
    # The same engagements, their starts to 60 s, up to 60 s before the earlier de-orbit: a
    # run's engagement that starts before that has its counterpart, within 60 s, before either
    # de-orbit; one that starts later may be fired in one run only. (With the laser and J2
    # off the last pass rises through epsilon 0.03 s before the stepping run's de-orbit and
    # 0.7 s before the reference's: on another CPU the stepping run de-orbited first.)
    tol_s = 60.0
    last = min(stepped.deorbit_time_s, ref.deorbit_time_s) - tol_s
    assert ([a for a, _ in ref.engagement_intervals_s if a < last]
            == pytest.approx([a for a, _ in stepped.engagement_intervals_s if a < last],
                             abs=tol_s))
    return stepped, ref, (1.0 - MODES_REL) / q_max, (1.0 + MODES_REL) / q_min


@pytest.mark.parametrize("laser", [True, False], ids=["laser", "drag_only"])
def test_reference_with_tabulated_nrlmsis_agrees_with_the_stepping_engine(laser):
    """The reference (table) against the stepping engine (NRLMSIS at the debris), the default
    scenario with J2 off. Drag changes the orbit at a rate proportional to the orbit-averaged
    density; if over every orbit the table's integral is a factor q in [q_min, q_max] of
    NRLMSIS's, the drag part of the decay runs q_min to q_max times as fast, so the de-orbit
    time lies in [T / q_max, T / q_min] (the laser's share only narrows it), widened by the two
    modes' own tolerance MODES_REL. q is measured along the stepping run itself (docs/
    atmosphere.md: 0.976-1.006 with the laser, 0.997-1.051 without; the bound held for seven
    orbit planes with and without the laser). J2 is off because its twice-per-orbit swing of
    the osculating perigee makes the stop rule jump (next test)."""
    extra = [] if laser else ["laser.coupling_N_per_W=0"]
    s = load_scenario(DEFAULT, MSIS + extra + ["gravity.j2=false"])
    stepped, ref, lo, hi = _deorbit_bound(s)
    assert lo <= ref.deorbit_time_s / stepped.deorbit_time_s <= hi


@pytest.mark.parametrize("laser", [True, False], ids=["laser", "drag_only"])
def test_reference_with_tabulated_nrlmsis_on_the_default_scenario(laser):
    """The default scenario as it is (J2 on). The stop rule is the osculating perigee, whose
    J2 swing dips twice per orbit: a slightly different decay moves the crossing smoothly
    until a dip misses 120 km, then by one dip spacing, half the final orbital period P/2.
    The bound of the previous test is widened by that (P/2 / T, 8-17 % here), so this only
    catches gross errors; measured: +0.22 % with the laser, -0.65 % without (docs/
    atmosphere.md; -5.7 % to +1.9 % over seven orbit planes, laser off)."""
    extra = [] if laser else ["laser.coupling_N_per_W=0"]
    s = load_scenario(DEFAULT, MSIS + extra)
    stepped, ref, lo, hi = _deorbit_bound(s)
    ts = stepped.timeseries
    a_end_m = ts["a_km"][-1] * 1e3
    jump = math.pi * math.sqrt(a_end_m ** 3 / MU_EARTH_m3_s2) / stepped.deorbit_time_s
    assert lo - jump <= ref.deorbit_time_s / stepped.deorbit_time_s <= hi + jump


def test_numerical_pass_prediction_runs_with_nrlmsis():
    """passes --propagator numerical integrates the tabulated NRLMSIS: the same passes as the
    Vallado table within the first hours (the drag differs, the geometry barely)."""
    s = load_scenario(DEFAULT, MSIS + ["laser.coupling_N_per_W=0"])
    msis = predict(s, days=0.1)
    table = predict(with_overrides(s, {"atmosphere.model": "table"}), days=0.1)
    assert len(msis.rows) == len(table.rows) >= 1
    for a, b in zip(msis.rows, table.rows):
        assert a["aos_s"] == pytest.approx(b["aos_s"], abs=5.0)


def test_reference_cli_says_its_nrlmsis_is_tabulated(tmp_path, capsys):
    from laser_station import cli
    sets = [x for kv in MSIS for x in ("--set", kv)]
    assert cli.main(["simulate", "--reference", str(DEFAULT), "--out", str(tmp_path / "r")]
                    + sets) == 0
    out = capsys.readouterr().out
    assert "note: NRLMSIS 2.1 is tabulated in the reference mode" in out
    assert "2025-01-01 (UTC)" in out
    assert cli.main(["simulate", "--reference", str(DEFAULT), "--out", str(tmp_path / "t")]) == 0
    assert "NRLMSIS" not in capsys.readouterr().out  # the table model says nothing


def _figures():  # pragma: no cover - the measurement quoted in docs/atmosphere.md
    s = load_scenario(DEFAULT, MSIS)
    t, r = _day_of_states()
    rho_tab, rho_msis = _table_and_direct(s, t, r)
    L = np.log(rho_tab / rho_msis)
    w = np.diff(t, append=t[-1])
    w = w / w.sum()
    h = height_above_ellipsoid_m(r)
    print(f"(a) one day of the default orbit, drag and laser off: {t.size} engine steps, "
          f"ellipsoid height {h.min() / 1e3:.1f}-{h.max() / 1e3:.1f} km")
    print(f"    ln(rho_table/rho_msis): RMS {np.sqrt(np.sum(w * L * L)):.4f}  "
          f"max|.| {np.abs(L).max():.4f}  mean {np.sum(w * L):+.4f}  "
          f"range {L.min():+.4f} .. {L.max():+.4f} (RMS and mean time-weighted)")
    ratio = np.sum(w * rho_tab) / np.sum(w * rho_msis)
    print(f"    day-mean density ratio table/msis {ratio:.4f}")
    lo, hi = _spread(np.array([220e3, 230e3, 240e3]))
    print(f"    NRLMSIS spread at 220/230/240 km, ln(<rho>/max) {np.round(lo, 3)}, "
          f"ln(<rho>/min) {np.round(hi, 3)}")
    def deorbit(extra, label):
        sc = load_scenario(DEFAULT, MSIS + extra)
        st, ref, lo, hi = _deorbit_bound(sc)
        ts = st.timeseries
        a, b = _table_and_direct(sc, ts["t_s"], np.stack([ts["x_m"], ts["y_m"], ts["z_m"]]))
        LL = np.log(a / b)
        ww = np.diff(ts["t_s"], append=ts["t_s"][-1])
        ww = ww / ww.sum()
        print(f"{label:34s} step {st.deorbit_time_s / 3600:8.4f} h  ref "
              f"{ref.deorbit_time_s / 3600:8.4f} h  ref/step-1 "
              f"{(ref.deorbit_time_s / st.deorbit_time_s - 1) * 100:+6.2f} %  "
              f"q-bound [{(lo - 1) * 100:+5.2f}, {(hi - 1) * 100:+5.2f}] %  "
              f"ln RMS {np.sqrt(np.sum(ww * LL * LL)):.3f} max {np.abs(LL).max():.3f}")

    print("(b) de-orbit time, stepping (NRLMSIS at the debris) vs reference (table):")
    for extra, label in (([], "default"), (["laser.coupling_N_per_W=0"], "default, laser off"),
                         (["gravity.j2=false"], "default, J2 off"),
                         (["laser.coupling_N_per_W=0", "gravity.j2=false"],
                          "default, laser off, J2 off")):
        deorbit(extra, label)
    for raan in (0.0, 45.0, 135.0, 190.0, 260.0, 325.0):
        deorbit(["laser.coupling_N_per_W=0", f"orbit.raan_deg={raan:g}"],
                f"laser off, RAAN {raan:g} deg")
    inside = []
    for raan in (79.94, 0.0, 45.0, 135.0, 190.0, 260.0, 325.0):
        for extra in ([], ["laser.coupling_N_per_W=0"]):
            sc = load_scenario(DEFAULT, MSIS + extra + ["gravity.j2=false",
                                                        f"orbit.raan_deg={raan:g}"])
            st, ref, lo, hi = _deorbit_bound(sc)
            inside.append(lo <= ref.deorbit_time_s / st.deorbit_time_s <= hi)
    print(f"J2 off, 7 RAANs x laser on/off: {sum(inside)} of {len(inside)} within the q-bound")
    for f107, ap in ((70, 5), (250, 50)):
        deorbit(["laser.coupling_N_per_W=0", f"atmosphere.f107_sfu={f107}",
                 f"atmosphere.f107a_sfu={f107}", f"atmosphere.ap={ap}"],
                f"laser off, F10.7 {f107}, Ap {ap}")


if __name__ == "__main__":
    _figures()
