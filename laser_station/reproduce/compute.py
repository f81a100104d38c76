"""The runs of `laser-station reproduce`: every number of the report, computed, no files written.

Two models side by side (the thesis's published numbers are shown beside them, never used in a
computation):

- **thesis algorithm**: :func:`laser_station.thesis.algorithm.thesis_deorbit` and its Ch. 3
  figure functions, the thesis's reduced method taken literally;
- **physical simulation**: :func:`laser_station.sim.engine.simulate` (the correct area matrix, a
  real line of sight from a station on the rotating Earth, passes, J2, numerical drag), and for
  the continuous-thrust figures of Sec. 3.3 :func:`laser_station.physics.analytic.
  anti_velocity_thrust_orbit`.

Each ``section_*`` returns a JSON-ready dict; independent engine runs go to a pool of worker
processes (:class:`Runner`). The inputs are :mod:`laser_station.reproduce.cases`; the numbers
that combine sections (ratios, ranges, conditions) are :mod:`laser_station.reproduce.derived`,
which runs after :func:`compute`.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
import dataclasses
import json
import logging
import math
import multiprocessing
from pathlib import Path
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from laser_station.physics import analytic, drag, gravity, laser, orbits
from laser_station.physics.atmosphere import ExponentialAtmosphere, PiecewiseExponentialAtmosphere
from laser_station.physics.constants import (
    N_PER_W_PER_DYNE_PER_W,
    MU_EARTH_m3_s2,
    R_EARTH_WGS84_m,
    SECONDS_PER_DAY_s,
    THESIS_LU_m,
    THESIS_TU_s,
)
from laser_station.reproduce import cases
from laser_station.reproduce.formatting import fmt
from laser_station.thesis import algorithm, baseline

log = logging.getLogger("laser_station.reproduce")

R0_m = baseline.START_RADIUS_m


# --- Unit conversions of a computed time or radius (None stays None) -------------------------

def _per(x, unit):
    return None if x is None or not math.isfinite(x) else float(x) / unit


def to_TU(t_s):
    """Seconds in the thesis's time unit (None for a missing time)."""
    return _per(t_s, THESIS_TU_s)


def to_h(t_s):
    """Seconds in hours (None for a missing time)."""
    return _per(t_s, 3600.0)


def to_days(t_s):
    """Seconds in days (None for a missing time)."""
    return _per(t_s, SECONDS_PER_DAY_s)


def to_LU(r_m):
    """Metres in the thesis's length unit (None for a missing radius)."""
    return _per(r_m, THESIS_LU_m)


def first_crossing_s(t_s, x, level) -> float | None:
    """First time at which x falls to ``level`` (linear between samples), or None."""
    x = np.asarray(x, float)
    below = np.nonzero(x <= level)[0]
    if not len(below):
        return None
    k = below[0]
    if k == 0:
        return float(t_s[0])
    t0, t1, x0, x1 = t_s[k - 1], t_s[k], x[k - 1], x[k]
    return float(t0 + (t1 - t0) * (x0 - level) / (x0 - x1))


def last_finite(x):
    """The last finite sample of x, or None (a thrust orbit is NaN after its stop)."""
    x = np.asarray(x, float)
    f = x[np.isfinite(x)]
    return float(f[-1]) if len(f) else None


# --- The laser models' accelerations ---------------------------------------------------------

def physical_acceleration_m_s2(cm_dyne_W, shape: str = "sphere", *,
                               radius_m: float = baseline.RADIUS_m, side_m: float | None = None,
                               intensity_W_m2: float = baseline.INTENSITY_W_m2,
                               mass_kg: float = baseline.MASS_kg) -> float:
    """|Cm I G k / m| of a sphere or cube (:func:`laser_station.physics.laser.
    laser_acceleration_m_s2` with :func:`~laser_station.physics.laser.area_matrix`), m/s^2."""
    G = laser.area_matrix(shape, radius_m=radius_m, side_m=side_m)
    k = np.array([1.0, 0.0, 0.0])
    return float(laser.laser_acceleration_m_s2(cm_dyne_W * N_PER_W_PER_DYNE_PER_W,
                                               intensity_W_m2, G, k, mass_kg)[0])


def models() -> dict:
    """The two laser and drag models' constants that the report quotes."""
    R, m = baseline.RADIUS_m, baseline.MASS_kg
    side = float(laser.equivalent_cube_side_m(R))
    sphere = laser.area_matrix_sphere_m2(R)[0, 0]
    cube = laser.area_matrix_cube_m2(side)[0, 0]
    case = algorithm.ThesisCase()
    k = np.round(algorithm.propagation_vector(case.theta_deg, case.phi_deg, case.eps_deg),
                 12) + 0.0
    drop = case.eccentricity_drop
    return {
        "sphere_coefficient_ratio": float(laser.thesis_sphere_coefficient_m2_kg(R, m)
                                          / (sphere / m)),
        "cube_side_m": side,
        "thesis_cube_over_sphere": algorithm.thesis_coefficient_m2_kg(
            dataclasses.replace(case, shape="cube")) / algorithm.thesis_coefficient_m2_kg(case),
        "physical_cube_over_sphere": float(cube / sphere),
        "cube_drag_area_per_side2": laser.mean_projected_area_m2("cube", side_m=1.0),
        "eccentricity_drop": drop,
        "eccentricity_drop_percent": 100.0 * drop,
        "eccentricity_kept": 1.0 - drop,
        "drag_phase_percent_of_lifetime": 100.0 * (1.0 - (1.0 - drop) ** 2),
        "reference_pulse_duration_ns": case.reference_pulse_duration_ns,
        "thesis_inclination_deg": case.inclination_deg,
        "thesis_floor_radius_km": algorithm.FLOOR_RADIUS_m / 1e3,
        "propagation_vector": k.tolist(),
        "circular_speed_km_s": R0_m * orbits.mean_motion_rad_s(R0_m) / 1e3,
        "physical_dv_per_engagement_per_dyne_W_m_s":
            physical_acceleration_m_s2(1.0) * baseline.ENGAGEMENT_s,
    }


# --- The physical simulation: the engine in worker processes ---------------------------------

_BASE_SCENARIO = None


def base_scenario():
    """The default scenario (config/default.yaml, the thesis baseline), loaded once."""
    global _BASE_SCENARIO
    if _BASE_SCENARIO is None:
        from laser_station.scenario import load_scenario
        path = cases.DEFAULT_SCENARIO  # absent in an installed wheel: the schema's defaults
        _BASE_SCENARIO = load_scenario(path if path.exists() else None)
    return _BASE_SCENARIO


def _worker_init() -> None:
    from laser_station.physics import fast
    fast.warm_up()


def physical_run(overrides: dict, series: int = 0) -> dict:
    """One engine run of the thesis baseline with ``overrides``; a JSON-ready summary.

    ``series > 0`` adds the perigee radius, semi-major axis and eccentricity (osculating, from
    the state) against time, thinned to about ``series`` points, and their extremes.
    """
    from laser_station.scenario import with_overrides
    from laser_station.sim import assembly, engine
    # Every step in the series: its extremes and its thinning are of the whole run.
    s = with_overrides(base_scenario(), {**overrides, "output.decimate_s": 0.0})
    r = engine.simulate(s, record=series)
    t = None if math.isnan(r.deorbit_time_s) else float(r.deorbit_time_s)
    n = int(r.engagements)
    out = {
        "overrides": dict(overrides),
        "deorbited": bool(r.deorbited),
        "deorbit_time_s": t,
        "deorbit_time_TU": to_TU(t),
        "deorbit_time_h": to_h(t),
        "deorbit_time_days": to_days(t),
        "engagements": n,
        "first_engagement_s": (float(r.engagement_intervals_s[0][0])
                               if r.engagement_intervals_s else None),
        "passes": int(r.passes),
        "laser_on_time_s": float(r.laser_on_time_s),
        "mean_engagement_s": float(r.laser_on_time_s) / n if n else None,
        "delta_v_laser_m_s": float(r.delta_v_laser_m_s),
        "final_t_s": float(r.final_t_s),
        "final_t_days": to_days(float(r.final_t_s)),
        "final_perigee_altitude_km": float(r.final_perigee_altitude_km),
        "sim_steps": int(r.sim_steps),
        "wall_time_s": float(r.wall_time_s),
        "intensity_W_m2": float(assembly.laser_intensity_W_m2(s)),
    }
    if series and r.timeseries:
        ts = r.timeseries
        idx = _thin(len(ts["t_s"]), series)
        out["max_e"] = float(np.max(ts["e"]))
        out["min_a_m"] = float(np.min(ts["a_km"])) * 1e3
        out["series"] = _rounded_series(
            ts["t_s"][idx], (ts["perigee_altitude_km"][idx] * 1e3) + R_EARTH_WGS84_m,
            ts["a_km"][idx] * 1e3, ts["e"][idx])
    return out


def _rounded_series(t_s, rp_m, a_m, e) -> dict:
    """A history for results.json: times to 0.1 s, radii to 1 m, e to 1e-7 (figures only)."""
    return {"t_s": np.round(np.asarray(t_s, float), 1).tolist(),
            "rp_m": np.round(np.asarray(rp_m, float)).tolist(),
            "a_m": np.round(np.asarray(a_m, float)).tolist(),
            "e": np.round(np.asarray(e, float), 7).tolist()}


def _thin(n: int, points: int) -> np.ndarray:
    if n <= points:
        return np.arange(n)
    return np.unique(np.concatenate([np.linspace(0, n - 1, points).round().astype(int),
                                     [n - 1]]))


# --- The thesis algorithm --------------------------------------------------------------------

def thesis_case(**kw):
    """A ``ThesisCase`` of the baseline with ``kw`` replaced (unknown keys are an error)."""
    return dataclasses.replace(algorithm.ThesisCase(), **kw)


def thesis_run(kw: dict, series: int = 0) -> dict:
    """``thesis_deorbit`` of the baseline with ``kw``; a JSON-ready summary (``series``: as
    :func:`physical_run`, one point per phase boundary)."""
    res = algorithm.thesis_deorbit(thesis_case(**kw))
    out = {"case": dict(kw)}
    for name in ("engagements", "total_time_s", "total_time_TU", "engagement_time_s",
                 "drag_time_s", "deorbited"):
        v = getattr(res, name)
        out[name] = v.item() if isinstance(v, (np.floating, np.integer, np.bool_)) else v
    out["total_time_h"] = to_h(out["total_time_s"])
    out["total_time_days"] = to_days(out["total_time_s"])
    if series and len(res.t_s):
        idx = _thin(len(res.t_s), series)
        out["max_e"] = float(np.max(res.e))
        out["min_a_m"] = float(np.min(res.a_m))
        out["series"] = _rounded_series(res.t_s[idx], res.rp_m[idx], res.a_m[idx], res.e[idx])
    return out


# --- Jobs: one pool for every independent run ------------------------------------------------

def _job(kind: str, arg: dict, series: int):
    if kind == "physical":
        return physical_run(arg, series)
    return thesis_run(arg, series)


class Runner:
    """Runs jobs (``("physical" | "thesis", dict, series points)``) in a process pool."""

    def __init__(self, workers: int = 2, progress: bool = True):
        self.workers = workers
        self.progress = progress and sys.stderr.isatty()
        self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            self._pool.shutdown()
        return False

    def map(self, desc: str, jobs: list) -> list:
        from tqdm import tqdm
        t0 = time.perf_counter()
        if self.workers <= 1:
            _worker_init()
            out = [_job(*j) for j in tqdm(jobs, desc=desc, file=sys.stderr,
                                          disable=not self.progress)]
        else:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(
                    max_workers=self.workers, initializer=_worker_init,
                    mp_context=multiprocessing.get_context("spawn"))
            futs = [self._pool.submit(_job, *j) for j in jobs]
            with tqdm(total=len(futs), desc=desc, file=sys.stderr,
                      disable=not self.progress) as bar:
                for f in futs:
                    f.add_done_callback(lambda _f: bar.update(1))
                out = [f.result() for f in futs]
        log.info("reproduce: %s: %d runs in %.1f s", desc, len(jobs), time.perf_counter() - t0)
        return out


# --- Sec. 3.3: the continuous-thrust figures -------------------------------------------------

def section_fig_3_4() -> dict:
    """Fig 3.4: single-impulse and quasi-circular de-orbit time against delta r (Sec. 3.3)."""
    dr_km = np.array(cases.DR_FIG_3_4_km)
    acc = physical_acceleration_m_s2(baseline.COUPLING_dyne_W)
    rf = R0_m - dr_km * 1e3
    si = analytic.single_impulse_deorbit(R0_m, rf, acc)
    qc = analytic.quasi_circular_deorbit(R0_m, rf, acc)
    t_grid = np.arange(0.0, 1.5 * float(np.max(qc.time_s)) + 60.0, cases.FIG_3_4_STEP_s)
    orb = analytic.anti_velocity_thrust_orbit(R0_m, 0.0, acc, t_grid)
    th_si, th_qc = algorithm.thesis_fig_3_4(dr_km)
    # The two formulas' time ratio for a vanishing delta r (1 m), where Eq. 3.10 and 3.12 are
    # linear in delta r.
    small = (analytic.quasi_circular_deorbit(R0_m, R0_m - 1.0, acc).time_s
             / analytic.single_impulse_deorbit(R0_m, R0_m - 1.0, acc).time_s)
    return {
        "dr_km": dr_km.tolist(),
        "acceleration_m_s2": acc,
        "small_dr_time_ratio": float(small),
        "physical": {
            "single_impulse_dv_m_s": np.atleast_1d(si.delta_v_m_s).tolist(),
            "single_impulse_time_s": np.atleast_1d(si.time_s).tolist(),
            "quasi_circular_dv_m_s": np.atleast_1d(qc.delta_v_m_s).tolist(),
            "quasi_circular_time_s": np.atleast_1d(qc.time_s).tolist(),
            "numerical_perigee_time_s": [first_crossing_s(t_grid, orb.rp_m, r) for r in rf],
            "numerical_semi_major_axis_time_s": [first_crossing_s(t_grid, orb.a_m, r)
                                                 for r in rf],
        },
        "thesis": {
            "single_impulse_time_s": np.atleast_1d(th_si).astype(float).tolist(),
            "quasi_circular_time_s": np.atleast_1d(th_qc).astype(float).tolist(),
        },
    }


def section_fig_3_5_3_6() -> dict:
    """Fig 3.5 / 3.6: radius against time under continuous anti-velocity thrust, Cm 0-5."""
    out = {}
    phys_target = baseline.PHYSICAL_TARGET_PERIGEE_RADIUS_m
    for key, e0, span_tu in (("fig_3_5", 0.0, cases.FIG_3_5_SPAN_TU),
                             ("fig_3_6", cases.FIG_3_6_E0, cases.FIG_3_6_SPAN_TU)):
        t = np.linspace(0.0, span_tu * THESIS_TU_s, cases.FIG_3_5_SAMPLES)
        rows = []
        for cm in cases.CM_FIG_3_5:
            orb = analytic.anti_velocity_thrust_orbit(R0_m, e0, physical_acceleration_m_s2(cm), t)
            case = thesis_case(cm_dyne_per_W=float(cm), r0_m=R0_m, e0=e0)
            th_r = np.asarray(algorithm.thesis_continuous_thrust(case, t).r_m, float)
            p_hit = first_crossing_s(t, orb.r_m, phys_target)
            t_hit = first_crossing_s(t, th_r, case.rp_target_m)
            rows.append({
                "cm_dyne_W": cm,
                "physical_r_m": np.round(orb.r_m).tolist(),
                "physical_rp_m": np.round(orb.rp_m).tolist(),
                "physical_impact_s": orb.stop_s,
                "physical_impact_TU": to_TU(orb.stop_s),
                "physical_time_to_target_s": p_hit,
                "physical_time_to_target_TU": to_TU(p_hit),
                "physical_r_end_LU": to_LU(last_finite(orb.r_m)),
                "thesis_r_m": np.round(th_r).tolist(),
                "thesis_time_to_target_s": t_hit,
                "thesis_time_to_target_TU": to_TU(t_hit),
                "thesis_r_end_LU": to_LU(last_finite(th_r)),
            })
        out[key] = {"e0": e0, "rp0_m": R0_m, "a0_km": R0_m / (1.0 - e0) / 1e3,
                    "span_TU": span_tu, "t_s": t.tolist(), "rows": rows}
    cms = [cm for cm in cases.CM_FIG_3_5 if cm > 0]
    out["physical_acceleration_range_m_s2"] = [physical_acceleration_m_s2(min(cms)),
                                               physical_acceleration_m_s2(max(cms))]
    out["orbital_period_TU"] = to_TU(orbits.orbital_period_s(R0_m))
    return out


def section_fig_3_7() -> dict:
    """Fig 3.7: equivalent sphere and cube, radius after one hour of anti-velocity thrust."""
    side = float(laser.equivalent_cube_side_m(baseline.RADIUS_m))
    t = np.linspace(0.0, cases.FIG_3_7_SPAN_s, cases.FIG_3_7_SAMPLES)
    rows = []
    for cm in cases.CM_FIG_3_7:
        sph = analytic.anti_velocity_thrust_orbit(R0_m, 0.0, physical_acceleration_m_s2(cm), t)
        cub = analytic.anti_velocity_thrust_orbit(
            R0_m, 0.0, physical_acceleration_m_s2(cm, "cube", side_m=side), t)
        row = {"cm_dyne_W": cm}
        for kind, orb in (("sphere", sph), ("cube", cub)):
            row[f"physical_{kind}_r_end_m"] = last_finite(orb.r_m)
            row[f"physical_{kind}_r_end_LU"] = to_LU(last_finite(orb.r_m))
            row[f"physical_{kind}_impact_s"] = orb.stop_s
            row[f"physical_{kind}_impact_min"] = _per(orb.stop_s, 60.0)
            r = float(algorithm.thesis_final_radius_after(
                thesis_case(cm_dyne_per_W=float(cm), shape=kind), cases.FIG_3_7_SPAN_s))
            row[f"thesis_{kind}_r_end_m"] = r
            row[f"thesis_{kind}_r_end_LU"] = to_LU(r)
        rows.append(row)
    return {"cube_side_m": side, "cube_side_cm": side * 100.0,
            "duration_s": cases.FIG_3_7_SPAN_s, "duration_h": cases.FIG_3_7_SPAN_s / 3600.0,
            "earth_radius_LU": R_EARTH_WGS84_m / THESIS_LU_m, "rows": rows}


# --- Ch. 4: engine sweeps --------------------------------------------------------------------

def section_table_4_1(run: Runner, g: cases.Grid) -> dict:
    """Table 4.1: engagements against epsilon and Cm, station at theta = 60, phi = 30 deg."""
    keys = [(eps, cm) for eps in g.table_4_1_eps_deg for cm in g.table_4_1_cm]
    th_deg, ph_deg = cases.TABLE_4_1_STATION_deg
    phys = run.map("Table 4.1 physical", [
        ("physical", {**cases.cm_overrides(cm), "laser.min_elevation_deg": eps,
                      **cases.station_overrides(th_deg, ph_deg)}, 0) for eps, cm in keys])
    phys_base = run.map("Table 4.1 physical, baseline station", [
        ("physical", {**cases.cm_overrides(cm), "laser.min_elevation_deg": eps}, 0)
        for eps, cm in keys])
    th = run.map("Table 4.1 thesis algorithm", [
        ("thesis", {"cm_dyne_per_W": float(cm), "eps_deg": eps, "theta_deg": th_deg,
                    "phi_deg": ph_deg}, 0) for eps, cm in keys])
    return {"theta_deg": th_deg, "phi_deg": ph_deg, "latitude_deg": 90.0 - th_deg,
            "longitude_deg": ph_deg, "eps_deg": list(g.table_4_1_eps_deg),
            "cm_dyne_W": list(g.table_4_1_cm),
            "rows": [{"eps_deg": eps, "cm_dyne_W": cm, "physical": p,
                      "physical_baseline_station": q, "thesis": t}
                     for (eps, cm), p, q, t in zip(keys, phys, phys_base, th)]}


def section_table_4_2(run: Runner, intensity_W_m2: float = baseline.INTENSITY_W_m2,
                      cms=cases.CM_TABLE_4_2, series: int = cases.FULL.series_points) -> dict:
    """Table 4.2 (and Fig 4.2, 4.4, 4.6): engagements and total time against Cm."""
    phys = run.map("Table 4.2 physical", [
        ("physical", {**cases.cm_overrides(cm), "laser.intensity_W_m2": float(intensity_W_m2)},
         series) for cm in cms])
    th = run.map("Table 4.2 thesis algorithm", [
        ("thesis", {"cm_dyne_per_W": float(cm), "intensity_W_m2": float(intensity_W_m2)},
         series) for cm in cms])
    return {"intensity_W_m2": intensity_W_m2,
            "rows": [{"cm_dyne_W": cm, "physical": p, "thesis": t}
                     for cm, p, t in zip(cms, phys, th)]}


def section_table_4_3(run: Runner, series: int = cases.FULL.series_points) -> dict:
    """Table 4.3 (and Fig 4.3, 4.5, 4.7): engagements and total time against pulse duration.

    Both models read the table the same way (the thesis algorithm's READINGS): Cm = 1 dyne/W,
    50 W/cm^2 at tau = 1 ns, intensity linear in tau; the physical side gets it from the pulse
    train. A third column uses the schema's default pulse train at the baseline Cm instead.
    """
    s = base_scenario().laser
    taus = cases.TAU_TABLE_4_3
    phys = run.map("Table 4.3 physical", [
        ("physical", {**cases.tau_overrides(tau), **cases.cm_overrides(cases.TABLE_4_3_CM),
                      "laser.peak_intensity_W_m2": cases.TABLE_4_3_PEAK_W_m2,
                      "laser.repetition_rate_Hz": cases.TABLE_4_3_REP_Hz}, series)
        for tau in taus])
    alt = run.map("Table 4.3 physical, schema pulse train", [
        ("physical", {**cases.tau_overrides(tau), **cases.cm_overrides(baseline.COUPLING_dyne_W)},
         0) for tau in taus])
    th = run.map("Table 4.3 thesis algorithm", [
        ("thesis", {"cm_dyne_per_W": cases.TABLE_4_3_CM, "pulse_duration_ns": float(tau)},
         series) for tau in taus])

    def tau_for_baseline_ns(peak, rate):  # the intensity is linear in tau
        return baseline.INTENSITY_W_m2 / float(
            laser.average_intensity_from_pulses_W_m2(1e-9, peak, rate))
    return {"cm_dyne_W": cases.TABLE_4_3_CM, "peak_intensity_W_m2": cases.TABLE_4_3_PEAK_W_m2,
            "repetition_rate_Hz": cases.TABLE_4_3_REP_Hz,
            "tau_at_baseline_intensity_ns": tau_for_baseline_ns(cases.TABLE_4_3_PEAK_W_m2,
                                                                cases.TABLE_4_3_REP_Hz),
            "alt_cm_dyne_W": baseline.COUPLING_dyne_W,
            "alt_peak_intensity_W_m2": s.peak_intensity_W_m2,
            "alt_repetition_rate_Hz": s.repetition_rate_Hz,
            "alt_tau_at_baseline_intensity_ns": tau_for_baseline_ns(s.peak_intensity_W_m2,
                                                                    s.repetition_rate_Hz),
            "rows": [{"tau_ns": tau, "physical": p, "physical_schema_pulse": q, "thesis": t}
                     for tau, p, q, t in zip(taus, phys, alt, th)]}


def section_fig_4_1(run: Runner, g: cases.Grid) -> dict:
    """Fig 4.1: total de-orbit time over the station angles (theta, phi), Cm 1-6."""
    keys = [(cm, th, ph) for cm in g.fig_4_1_cm for th in g.fig_4_1_theta_deg
            for ph in g.fig_4_1_phi_deg]
    phys = run.map("Fig 4.1 physical", [
        ("physical", {**cases.cm_overrides(cm), **cases.station_overrides(th, ph)}, 0)
        for cm, th, ph in keys])
    thes = run.map("Fig 4.1 thesis algorithm", [
        ("thesis", {"cm_dyne_per_W": float(cm), "theta_deg": th, "phi_deg": ph}, 0)
        for cm, th, ph in keys])
    shape = (len(g.fig_4_1_cm), len(g.fig_4_1_theta_deg), len(g.fig_4_1_phi_deg))

    def grid(rows, key):
        return np.array([np.nan if r[key] is None else r[key] for r in rows],
                        float).reshape(shape)
    return {
        "cm_dyne_W": list(g.fig_4_1_cm), "theta_deg": list(g.fig_4_1_theta_deg),
        "phi_deg": list(g.fig_4_1_phi_deg),
        "physical_time_TU": grid(phys, "deorbit_time_TU").tolist(),
        "physical_engagements": grid(phys, "engagements").tolist(),
        "thesis_time_TU": grid(thes, "total_time_TU").tolist(),
        "thesis_engagements": grid(thes, "engagements").tolist(),
    }


def anchored_table():
    """The scenario's Vallado table, anchored as the engine's atmosphere is."""
    at = base_scenario().atmosphere
    return PiecewiseExponentialAtmosphere.vallado(
        anchor_density_kg_m3=at.anchor_density_kg_m3, anchor_altitude_m=at.anchor_altitude_km
        * 1e3)


def section_fig_4_8(run: Runner, g: cases.Grid) -> dict:
    """Fig 4.8: 10 kg sphere of radius 10 cm from 800 km, 10-minute engagements, Cm 1-6."""
    over = {"debris.mass_kg": cases.FIG_4_8_MASS_kg, "debris.radius_m": cases.FIG_4_8_RADIUS_m,
            "orbit.altitude_km": cases.FIG_4_8_ALTITUDE_km,
            "laser.max_engagement_s": cases.FIG_4_8_ENGAGEMENT_s,
            "stop.max_duration_s": cases.FIG_4_8_MAX_DURATION_s}
    phys = run.map("Fig 4.8 physical", [("physical", {**over, **cases.cm_overrides(cm)},
                                         g.series_points) for cm in g.fig_4_8_cm])
    r0 = R_EARTH_WGS84_m + cases.FIG_4_8_ALTITUDE_km * 1e3
    rho0 = float(anchored_table().density_kg_m3(cases.FIG_4_8_ALTITUDE_km * 1e3))
    thes = run.map("Fig 4.8 thesis algorithm", [
        ("thesis", {"cm_dyne_per_W": float(cm), "mass_kg": cases.FIG_4_8_MASS_kg,
                    "radius_m": cases.FIG_4_8_RADIUS_m, "r0_m": r0, "density0_kg_m3": rho0,
                    "engagement_s": cases.FIG_4_8_ENGAGEMENT_s}, g.series_points)
        for cm in g.fig_4_8_cm])
    area = laser.mean_projected_area_m2("sphere", radius_m=cases.FIG_4_8_RADIUS_m)
    b = drag.ballistic_coefficient_m2_kg(base_scenario().debris.drag_coefficient, area,
                                         cases.FIG_4_8_MASS_kg)
    return {"mass_kg": cases.FIG_4_8_MASS_kg, "radius_m": cases.FIG_4_8_RADIUS_m,
            "radius_cm": cases.FIG_4_8_RADIUS_m * 100.0,
            "area_to_mass_m2_kg": area / cases.FIG_4_8_MASS_kg,
            "density_800km_kg_m3": rho0,
            "drag_decay_m_per_day": -float(analytic.circular_decay_rate_m_s(r0, rho0, b))
            * SECONDS_PER_DAY_s,
            "altitude_km": cases.FIG_4_8_ALTITUDE_km, "engagement_s": cases.FIG_4_8_ENGAGEMENT_s,
            "engagement_min": cases.FIG_4_8_ENGAGEMENT_s / 60.0,
            "max_duration_s": cases.FIG_4_8_MAX_DURATION_s,
            "max_duration_days": cases.FIG_4_8_MAX_DURATION_s / SECONDS_PER_DAY_s,
            "rows": [{"cm_dyne_W": cm, "physical": p, "thesis": t}
                     for cm, p, t in zip(g.fig_4_8_cm, phys, thes)]}


def section_j2_wiggle() -> dict:
    """The short-period J2 terms of the osculating a and e on one orbit of the start circle.

    Two-body plus J2 (:func:`laser_station.physics.gravity.accel_gravity_m_s2`), no drag, from
    the osculating circle at the ascending node at the scenario's inclination, DOP853.
    """
    incl = math.radians(base_scenario().orbit.inclination_deg)
    r0, v0 = orbits.elements_to_state(orbits.Elements(R0_m, 0.0, incl, 0.0, 0.0, 0.0))
    period = float(orbits.orbital_period_s(R0_m))
    t = np.linspace(0.0, period, cases.J2_WIGGLE_SAMPLES)

    def rhs(_t, y):
        return np.concatenate([y[3:], gravity.accel_gravity_m_s2(y[:3], True)])
    sol = solve_ivp(rhs, (0.0, period), np.concatenate([r0, v0]), method="DOP853", rtol=1e-10,
                    atol=1e-6, t_eval=t)
    el = orbits.state_to_elements(sol.y[:3], sol.y[3:])
    return {"period_s": period, "max_e": float(np.max(el.e)),
            "a_half_range_km": float(np.max(el.a_m) - np.min(el.a_m)) / 2e3}


def section_drag_only(run: Runner) -> dict:
    """Drag-only lifetime from the 6600 km circle: numerical, analytic, the thesis."""
    s = base_scenario()
    H = s.atmosphere.scale_height_km * 1e3
    expo = f"exponential H = {fmt(s.atmosphere.scale_height_km)} km"
    variants = {
        "engine (J2, co-rotating, Vallado table, ellipsoid heights)": {},
        "engine without J2": {"gravity.j2": False},
        "engine without J2, sphere heights, non-rotating atmosphere": {
            "gravity.j2": False, "atmosphere.height_reference": "sphere",
            "atmosphere.co_rotating": False},
        f"engine without J2, sphere heights, non-rotating, {expo}": {
            "gravity.j2": False, "atmosphere.height_reference": "sphere",
            "atmosphere.co_rotating": False, "atmosphere.model": "exponential"},
    }
    base = {**cases.cm_overrides(0.0), "stop.max_duration_s": cases.DRAG_ONLY_MAX_DURATION_s}
    res = run.map("drag-only physical", [("physical", {**base, **v}, 0)
                                         for v in variants.values()])
    area = laser.mean_projected_area_m2("sphere", radius_m=s.debris.radius_m)
    b = drag.ballistic_coefficient_m2_kg(s.debris.drag_coefficient, area, s.debris.mass_kg)
    v0 = R0_m * orbits.mean_motion_rad_s(R0_m)
    f = float(drag.thesis_rotation_factor(R0_m, v0, math.radians(s.orbit.inclination_deg)))
    table = anchored_table()
    expo_atm = ExponentialAtmosphere(s.atmosphere.anchor_density_kg_m3,
                                     s.atmosphere.anchor_altitude_km * 1e3, H)
    target = baseline.PHYSICAL_TARGET_PERIGEE_RADIUS_m
    analytic_s = {
        "circular limit, Vallado table, rotating (f^2)": analytic.circular_decay_time_s(
            R0_m, target, table.density_kg_m3, b, f),
        "circular limit, Vallado table, non-rotating": analytic.circular_decay_time_s(
            R0_m, target, table.density_kg_m3, b, 1.0),
        f"circular limit, {expo}, non-rotating": analytic.circular_decay_time_s(
            R0_m, target, expo_atm.density_kg_m3, b, 1.0),
    }
    # King-Hele's eccentric theory does not apply at e0 = 0: shown at an e0 where it is valid,
    # with the same perigee, only to state its domain.
    e_kh = cases.KING_HELE_E0
    a_kh = R0_m / (1.0 - e_kh)
    zmin = analytic.KING_HELE_Z0_MIN
    kh = {"e0": e_kh, "a0_m": a_kh, "a0_km": a_kh / 1e3, "scale_height_km": H / 1e3,
          "valid": bool(analytic.king_hele_valid(e_kh, a_kh, H)),
          "valid_at_e0_0": bool(analytic.king_hele_valid(0.0, R0_m, H)),
          "z0_min": zmin, "e0_max": analytic.KING_HELE_E0_MAX,
          # smallest e0 with z0 = a0 e0 / H >= z0_min at this perigee: a0 e0 = rp e0 / (1 - e0)
          "e0_min": zmin * H / (R0_m + zmin * H),
          "lifetime_s": analytic.king_hele_lifetime_s(a_kh, e_kh, s.atmosphere.
                                                      anchor_density_kg_m3, H, b, 1.0)}
    kh["lifetime_h"] = to_h(kh["lifetime_s"])
    th = float(algorithm.thesis_drag_only_lifetime_s(thesis_case(cm_dyne_per_W=0.0)))
    return {
        "ballistic_m2_kg": b, "rotation_factor": f, "start_e0": 0.0,
        "target_radius_km": target / 1e3,
        "numerical": [{"variant": k, **r} for k, r in zip(variants, res)],
        "analytic_s": analytic_s,
        "analytic": [{"variant": k, "time_s": v, "time_h": to_h(v), "time_TU": to_TU(v),
                      "time_days": to_days(v)} for k, v in analytic_s.items()],
        "king_hele_eccentric": kh,
        "thesis_algorithm_s": th, "thesis_algorithm_h": to_h(th),
        "thesis_algorithm_TU": to_TU(th), "thesis_algorithm_days": to_days(th),
    }


def section_checks(run: Runner, g: cases.Grid) -> dict:
    """Reruns with a suspected cause of disagreement put in or taken out (Table 4.2 cases)."""
    cms = g.checks_cm
    m1 = cases.CHECK_MASS_kg
    ratio_681 = models()["sphere_coefficient_ratio"]
    phys = {
        f"physical, m = {m1:g} kg": {"debris.mass_kg": m1},
        f"physical, thesis's {ratio_681:.3f} coefficient": {
            "laser.intensity_W_m2": baseline.INTENSITY_W_m2 * ratio_681},
        f"physical, m = {m1:g} kg and {ratio_681:.3f} coefficient": {
            "debris.mass_kg": m1, "laser.intensity_W_m2": baseline.INTENSITY_W_m2 * ratio_681},
    }
    thes = {"thesis algorithm, correct coefficient": {"intensity_W_m2":
                                                      baseline.INTENSITY_W_m2 / ratio_681},
            f"thesis algorithm, m = {m1:g} kg": {"mass_kg": m1}}
    for drop in cases.CHECK_ECCENTRICITY_DROPS:
        thes[f"thesis algorithm, drag phases end at a {100 * drop:g} % e drop"] = {
            "eccentricity_drop": drop}
    out = {"cm_dyne_W": list(cms), "mass_kg": m1, "physical": {}, "thesis": {},
           "eccentricity_drops_percent": [100.0 * d for d in cases.CHECK_ECCENTRICITY_DROPS]}
    for name, over in phys.items():
        rows = run.map(f"check: {name}", [("physical", {**cases.cm_overrides(cm), **over}, 0)
                                          for cm in cms])
        out["physical"][name] = {"change": over, "rows": rows}
    for name, kw in thes.items():
        rows = run.map(f"check: {name}", [("thesis", {"cm_dyne_per_W": float(cm), **kw}, 0)
                                          for cm in cms])
        out["thesis"][name] = {"change": kw, "rows": rows}
    out["drag_only_1kg"] = run.map(f"check: drag only, m = {m1:g} kg", [
        ("physical", {**cases.cm_overrides(0.0), "debris.mass_kg": m1,
                      "stop.max_duration_s": cases.DRAG_ONLY_1KG_MAX_DURATION_s}, 0)])[0]
    t1 = float(algorithm.thesis_drag_only_lifetime_s(thesis_case(cm_dyne_per_W=0.0, mass_kg=m1)))
    out["thesis_drag_only_1kg_s"] = t1
    out["thesis_drag_only_1kg_TU"] = to_TU(t1)
    out["eq_3_35"] = _check_eq_3_35()
    # Fig 3.5 with the canonical 1 kg: radius at the end of the plotted time axis.
    t = np.array([0.0, cases.CHECK_FIG_3_5_AT_TU * THESIS_TU_s])
    out["fig_3_5_1kg_at_TU"] = cases.CHECK_FIG_3_5_AT_TU
    out["fig_3_5_1kg_r_at_end_LU"] = {
        str(cm): to_LU(last_finite(algorithm.thesis_continuous_thrust(
            thesis_case(cm_dyne_per_W=float(cm), mass_kg=m1), t).r_m))
        for cm in cases.CHECK_FIG_3_5_CM}
    # Fig 3.7 with 1 kg and with the stated mass: the thesis algorithm's radius after the hour.
    for key, mass in (("fig_3_7_1kg_r_end_LU", m1), ("fig_3_7_r_end_LU", baseline.MASS_kg)):
        out[key] = {kind: [to_LU(float(algorithm.thesis_final_radius_after(
            thesis_case(cm_dyne_per_W=float(cm), shape=kind, mass_kg=mass),
            cases.FIG_3_7_SPAN_s))) for cm in cases.CM_FIG_3_7] for kind in ("sphere", "cube")}
    # Fig 3.4 with 1 kg (the text's "spherical debris of mass 1 kg").
    si, qc = algorithm.thesis_fig_3_4(np.array([cases.DR_FIG_3_4_km[-1]]),
                                      thesis_case(mass_kg=m1))
    out["fig_3_4_1kg_s"] = {"dr_km": cases.DR_FIG_3_4_km[-1],
                            "single_impulse": float(np.ravel(si)[0]),
                            "quasi_circular": float(np.ravel(qc)[0])}
    return out


def _check_eq_3_35() -> dict:
    """Eq. 3.35 on a circle against the exact two-body change of the opposite apsis.

    After a small tangential impulse dv at radius r the burn point is the perigee and the
    apogee moves by ``(r_a - r) / dv -> 4 r / v``
    (:func:`~laser_station.physics.orbits.perigee_apogee_radius_m`).
    """
    r, dv = R0_m, cases.EQ_3_35_DV_m_s
    v = r * orbits.mean_motion_rad_s(r)
    _, ra = orbits.perigee_apogee_radius_m(np.array([r, 0.0, 0.0]), np.array([0.0, v + dv, 0.0]))
    exact = (float(ra) - r) / dv
    thesis_rate = float(algorithm.perigee_rate_m_s(r, v, r, 1.0))  # per unit v': d r_p / dv
    return {"thesis_drp_dv_s": thesis_rate, "exact_dr_dv_s": exact, "ratio": thesis_rate / exact,
            "abs_ratio": abs(thesis_rate / exact)}


# --- Everything ------------------------------------------------------------------------------

def timed(name, fn, *args):
    """``fn(*args)``, with its wall time logged under ``name``."""
    t0 = time.perf_counter()
    out = fn(*args)
    log.info("reproduce: %s: %.1f s", name, time.perf_counter() - t0)
    return out


def compute(quick: bool = False, workers: int = 2, progress: bool = True,
            grid: str = "full") -> dict:
    """Every section's numbers (no files written); ``quick`` computes a subset."""
    g = cases.grid(grid)
    t0 = time.perf_counter()
    R: dict = {"quick": quick, "grid": g.name, "inputs": cases.inputs(g), "models": models()}
    s = base_scenario()
    R["inputs"]["scenario"] = {"scale_height_km": s.atmosphere.scale_height_km,
                               "inclination_deg": s.orbit.inclination_deg,
                               "drag_coefficient": s.debris.drag_coefficient}
    R["inputs"]["units"] = {"TU_s": THESIS_TU_s, "LU_km": THESIS_LU_m / 1e3,
                            "N_per_W_per_dyne_per_W": N_PER_W_PER_DYNE_PER_W,
                            "earth_radius_km": R_EARTH_WGS84_m / 1e3,
                            "mu_m3_s2": MU_EARTH_m3_s2}
    with Runner(workers, progress) as run:
        R["fig_3_4"] = timed("Fig 3.4", section_fig_3_4)
        if not quick:
            R["fig_3_5_3_6"] = timed("Fig 3.5 and 3.6", section_fig_3_5_3_6)
            R["fig_3_7"] = timed("Fig 3.7", section_fig_3_7)
            R["table_4_1"] = section_table_4_1(run, g)
        R["table_4_2"] = section_table_4_2(run, series=0 if quick else g.series_points)
        R["table_4_3"] = section_table_4_3(run, series=0 if quick else g.series_points)
        if not quick:
            R["fig_4_1"] = section_fig_4_1(run, g)
            R["fig_4_8"] = section_fig_4_8(run, g)
            R["j2_wiggle"] = timed("J2 wiggle", section_j2_wiggle)
        R["drag_only"] = section_drag_only(run)
        R["checks"] = section_checks(run, g)
    R["compute_wall_time_s"] = time.perf_counter() - t0
    return R


# --- results.json ----------------------------------------------------------------------------

def to_json_ready(obj):
    """``obj`` with numpy scalars as Python numbers, tuples as lists, keys as strings and
    non-finite floats as None (JSON has no NaN)."""
    if isinstance(obj, dict):
        return {str(k): to_json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_json_ready(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_results(R: dict, out_dir) -> Path:
    """``out_dir/results.json``: every number of the report (and the inputs)."""
    path = Path(out_dir) / "results.json"
    path.write_text(json.dumps(to_json_ready(R), indent=1) + "\n")
    return path
