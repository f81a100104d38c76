"""Writing a run's results: ``summary.json``, ``timeseries.csv``, ``trajectory.csv`` and PNG
plots."""

from __future__ import annotations

import csv
from datetime import datetime, timezone
import json
import math
import os
from pathlib import Path
import sys

import numpy as np

from laser_station.app.files import replaced, save_figure
from laser_station.app.oem import write_run_ephemeris
from laser_station.physics.constants import SECONDS_PER_DAY_s
from laser_station.sim.ledger import in_view
from laser_station.sim.result import SimResult

TIMESERIES_COLUMNS = (
    "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "a_km", "e",
    "perigee_altitude_km", "apogee_altitude_km", "elevation_deg", "range_km",
    "geometric_elevation_deg", "firing",
    "laser_force_N", "drag_force_N",
)


def new_run_dir(root: str | Path = "runs", label: str = "simulate") -> Path:
    """A new, empty folder ``root/<UTC time>-<label>`` (suffixed if it exists)."""
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    base = Path(root) / f"{stamp}-{label}"
    path, n = base, 1
    while path.exists():
        n += 1
        path = Path(f"{base}-{n}")
    path.mkdir(parents=True)
    return path


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_summary(result: SimResult, out_dir: Path) -> Path:
    """Write ``summary.json`` (NaN written as null)."""
    path = Path(out_dir) / "summary.json"
    summary = result.summary()
    for key, value in summary.items():
        if isinstance(value, float) and math.isnan(value):
            summary[key] = None
    text = json.dumps(summary, indent=2, default=_json_default) + "\n"
    with replaced(path) as part:
        part.write_text(text)
    return path


def write_timeseries(result: SimResult, out_dir: Path) -> Path | None:
    """Write ``timeseries.csv``, one row per step (nothing for a run without a time series)."""
    cols = result.timeseries
    if not cols:
        return None
    path = Path(out_dir) / "timeseries.csv"
    n = len(cols["t_s"])
    with replaced(path) as part, part.open("w", newline="") as fh:
        w = csv.writer(fh)
        names = list(cols)  # TIMESERIES_COLUMNS for one station; per-station columns in a network
        w.writerow(names)
        # Integers as integers, everything else (flags included) as the shortest repr of its
        # float: str() of a Python float, which the csv module writes (C loops, not ours).
        w.writerows(zip(*(_column(cols[c], n) for c in names)))
    return path


def write_trajectory(result: SimResult, out_dir: Path) -> Path | None:
    """Write ``trajectory.csv``: the sampled trajectory (``SimResult.trajectory``, the dense
    output of ``sim.dense``), one row per sample; nothing for a run without one."""
    cols = result.trajectory
    if not cols:
        return None
    path = Path(out_dir) / "trajectory.csv"
    n = len(cols["t_s"])
    with replaced(path) as part, part.open("w", newline="") as fh:
        w = csv.writer(fh)
        names = list(cols)
        w.writerow(names)
        w.writerows(zip(*(_column(cols[c], n) for c in names)))
    return path


def _column(values, n: int) -> list:
    a = np.asarray(values)
    if a.shape != (n,):
        raise ValueError(f"time series column of shape {a.shape}, expected ({n},)")
    return a.tolist() if a.dtype.kind in "iu" else a.astype(float).tolist()


#: A run longer than this (simulated time) is plotted against days, with the campaign plot.
LONG_RUN_S = SECONDS_PER_DAY_s


def time_axis(t_s, result: SimResult) -> tuple[np.ndarray, float, str]:
    """(time in the plots' unit, seconds per unit, axis label): days for a run over two days,
    hours otherwise."""
    if result.final_t_s > 2.0 * LONG_RUN_S:
        return np.asarray(t_s) / SECONDS_PER_DAY_s, SECONDS_PER_DAY_s, "time since epoch (days)"
    return np.asarray(t_s) / 3600.0, 3600.0, "time since epoch (h)"


def plot_jobs(result: SimResult) -> list[tuple[str, float]]:
    """The plots a run gets, as (name of its ``_plot_NAME`` function, its cost in seconds
    measured on a year's campaign) in the order they are written: perigee/apogee altitude with
    engagements marked, elevation over time, the engagements, the ground track, the stations,
    the beam of a pulsed laser, and for a run over a day the campaign; none for a run without
    a step."""
    cols = result.timeseries
    if not cols or result.sim_steps == 0:  # a run that never stepped has nothing to draw
        return []
    jobs = [("altitude", 0.35), ("elevation", 0.55)]
    if result.engagement_intervals_s:
        jobs.append(("engagements", 0.65))
    jobs.append(("groundtrack", 0.75))
    if result.stations:
        jobs.append(("stations", 0.15))
    if any(c.startswith("temperature_K") for c in cols):
        jobs.append(("beam", 0.7))
    if result.final_t_s > LONG_RUN_S:
        jobs.append(("campaign", 0.2))
    return jobs


def write_plots(result: SimResult, out_dir: Path, only=None) -> list[Path]:
    """Write the PNG plots of :func:`plot_jobs` (those named in ``only``, if given)."""
    jobs = [name for name, _ in plot_jobs(result) if only is None or name in only]
    if not jobs:
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plotters = globals()
    return [plotters[f"_plot_{name}"](plt, result, out_dir) for name in jobs]


def _plot_altitude(plt, result: SimResult, out_dir: Path) -> Path:
    """``altitude.png``: perigee and apogee altitude, engagements marked, the target."""
    cols = result.timeseries
    t_h, unit_s, t_label = time_axis(cols["t_s"], result)
    spans = [(a / unit_s, b / unit_s) for a, b in result.engagement_intervals_s]
    target_km = result.scenario["stop"]["perigee_altitude_km"]

    fig, ax = plt.subplots(figsize=(9, 5), constrained_layout=True)
    if result.final_t_s > 20.0 * LONG_RUN_S:
        # Over days the osculating values swing by ~20 km each orbit (J2): a light band, and
        # each day's time mean drawn over it (each row weighted by the time to the next: the
        # rows of a pass are dense, those outside one per output.decimate_s).
        day = np.floor(t_h).astype(int)
        held_s = np.diff(np.asarray(cols["t_s"], float), append=cols["t_s"][-1])
        total = np.bincount(day, weights=held_s)
        has = total > 0
        for key, colour, name in (("apogee_altitude_km", "tab:blue", "apogee"),
                                  ("perigee_altitude_km", "tab:red", "perigee")):
            ax.plot(t_h, cols[key], color=colour, lw=0.5, alpha=0.3)
            mean = np.bincount(day, weights=held_s * np.asarray(cols[key], float))[has]
            ax.plot(np.flatnonzero(has) + 0.5, mean / total[has], color=colour, lw=1.6,
                    label=f"{name} (daily mean; band: osculating)")
    else:
        lw = 1.2 if unit_s == 3600.0 else 0.8
        ax.plot(t_h, cols["apogee_altitude_km"], color="tab:blue", lw=lw, label="apogee")
        ax.plot(t_h, cols["perigee_altitude_km"], color="tab:red", lw=lw, label="perigee")
    ax.axhline(target_km, color="k", ls="--", lw=0.8, label=f"target {target_km:g} km")
    if len(spans) > 50 or unit_s > 3600.0:
        # Too many or too short to shade at this scale: a tick at the foot of the plot for
        # each engagement (their density shows), a dot on the perigee where each started.
        starts = np.array([a for a, _ in spans])
        if starts.size:
            ax.vlines(starts, 0.0, 0.04, color="tab:orange", lw=0.6,
                      alpha=1.0 if starts.size <= 100 else 0.4,
                      transform=ax.get_xaxis_transform(),
                      label=f"engagement ({starts.size})")
            if starts.size <= 100:
                ax.plot(starts, np.interp(starts, t_h, cols["perigee_altitude_km"]), ".",
                        color="tab:orange", ms=4)
    else:
        for k, (a, b) in enumerate(spans):
            ax.axvspan(a, max(b, a + 1e-4), color="tab:orange", alpha=0.5,
                       label="engagement" if k == 0 else None)
            ax.axvline(a, color="tab:orange", lw=0.8)
    ax.set_xlabel(t_label)
    ax.set_ylabel("altitude above the equatorial radius (km)")
    ax.set_title(_title(result))
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    path = Path(out_dir) / "altitude.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def _plot_elevation(plt, result: SimResult, out_dir: Path) -> Path:
    """``elevation.png``: each station's geometric and tracked elevation, firing marked."""
    t_h, _, t_label = time_axis(result.timeseries["t_s"], result)
    stations = station_series(result)
    fig, axes = plt.subplots(len(stations), 1, figsize=(9, 1.0 + 3.0 * len(stations)),
                             squeeze=False, sharex=True, constrained_layout=True)
    for ax, st in zip(axes[:, 0], stations):
        ax.plot(t_h, st["geometric"], color="tab:gray", lw=0.8, label="elevation (geometry)")
        ax.plot(t_h, st["tracked"], color="tab:blue", lw=1.4, label="tracked")
        firing = st["firing"]
        ax.plot(t_h[firing], st["tracked"][firing], ".", color="tab:orange", ms=3,
                label="firing")
        ax.axhline(st["eps_deg"], color="k", ls="--", lw=0.8,
                   label=f"epsilon {st['eps_deg']:g} deg")
        ax.set_ylim(-90, 90)
        ax.set_ylabel(f"elevation at {st['name']} (deg)")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    axes[-1, 0].set_xlabel(t_label)
    axes[0, 0].set_title(f"{result.engagements} engagements, laser on "
                         f"{result.laser_on_time_s:.1f} s")
    path = Path(out_dir) / "elevation.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def _rising_edges(flags: np.ndarray) -> np.ndarray:
    """Indices where a boolean series turns true (the first row counts if it is true)."""
    f = np.asarray(flags, dtype=bool)
    return np.flatnonzero(f & ~np.concatenate(([False], f[:-1])))


def campaign_series(result: SimResult) -> list[dict]:
    """Per station, from the time series: pass starts (the first row at or above epsilon),
    engagement starts (the first firing row), and the cumulative laser delta-v (m/s) at each
    row, the integral of |F_laser| / m over each row's step to the next.

    The series rule keeps every row of a pass and those beside it, so the edges and each
    firing step's length are the run's own, decimated or not: the last cumulative value is the
    station's ``delta_v_laser_m_s``.
    """
    cols, sc = result.timeseries, result.scenario
    t = np.asarray(cols["t_s"], float)
    dt = np.diff(t, append=t[-1])
    mass_kg = sc["debris"]["mass_kg"]
    out = []
    for st, sfx in zip(station_series(result), _suffixes(sc)):
        force = np.asarray(cols[f"laser_force_N{sfx}"])
        out.append({"name": st["name"],
                    "pass_starts_s": t[_rising_edges(in_view(st["geometric"], st["eps_deg"]))],
                    "engagement_starts_s": t[_rising_edges(st["firing"])],
                    "delta_v_m_s": np.cumsum(force * dt / mass_kg)})
    return out


def _plot_campaign(plt, result: SimResult, out_dir: Path) -> Path:
    """``campaign.png`` (a run over a day): passes and engagements per day (every station's),
    and each station's cumulative laser delta-v against time (``campaign_series``)."""
    t_s = np.asarray(result.timeseries["t_s"], float)
    days = max(1, int(math.ceil(result.final_t_s / SECONDS_PER_DAY_s)))
    per = campaign_series(result)

    def per_day(key):
        starts = np.concatenate([p[key] for p in per])
        return np.bincount(np.floor(starts / SECONDS_PER_DAY_s).astype(int), minlength=days)[:days]

    passes, engaged = per_day("pass_starts_s"), per_day("engagement_starts_s")
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 7.5), constrained_layout=True)
    x = np.arange(days)
    w = 0.42 if days <= 60 else 1.0
    if days <= 60:
        ax1.bar(x - w / 2, passes, w, color="tab:gray", label="passes (above epsilon)")
        ax1.bar(x + w / 2, engaged, w, color="tab:orange", label="engagements")
    else:  # a bar per day side by side is unreadable: passes behind (one filled staircase),
        # engagements in front (one narrow line a day): a patch per day cost a second a year
        ax1.stairs(passes, np.arange(days + 1) - 0.5, fill=True, color="tab:gray",
                   label="passes (above epsilon)")
        px_per_day = 0.85 * 10.0 * 110.0 / days  # the axes' width in pixels at dpi 110
        ax1.vlines(x, 0, engaged, color="tab:orange", label="engagements",
                   lw=max(0.5, 0.6 * px_per_day * 72.0 / 110.0))
    ax1.set_xlim(-0.6, days - 0.4)
    ax1.xaxis.get_major_locator().set_params(integer=True)
    ax1.set_xlabel("day since epoch (each day's passes and engagements by their start)")
    ax1.set_ylabel("per day")
    ax1.yaxis.get_major_locator().set_params(integer=True)
    ax1.set_title(f"{result.passes} passes, {result.engagements} engagements in "
                  f"{result.final_t_s / SECONDS_PER_DAY_s:.1f} days")
    ax1.legend(loc="upper right", fontsize=8)
    ax1.grid(axis="y", alpha=0.3)
    t_d = t_s / SECONDS_PER_DAY_s
    scale, unit = (1.0, "m/s") if result.delta_v_laser_m_s >= 1.0 else (1e3, "mm/s")
    for p in per:
        ax2.plot(t_d, p["delta_v_m_s"] * scale, lw=1.4, drawstyle="steps-post",
                 label=f"{p['name']}: {p['delta_v_m_s'][-1] * scale:.4g} {unit}")
    ax2.set_xlabel("time since epoch (days)")
    ax2.set_ylabel(f"cumulative laser delta-v ({unit})")
    ax2.set_title(f"laser delta-v per station (total {result.delta_v_laser_m_s * scale:.4g} "
                  f"{unit})")
    ax2.legend(loc="upper left", fontsize=8)
    ax2.grid(alpha=0.3)
    path = Path(out_dir) / "campaign.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def _plot_beam(plt, result: SimResult, out_dir: Path) -> Path:
    """``beam.png`` (a pulsed laser): fluence with the ablation threshold and optimum and Cm
    over each tracked interval, and the target's temperature with the melting point."""
    from laser_station.physics import ablation
    cols, sc = result.timeseries, result.scenario
    t_h, unit_s, t_label = time_axis(cols["t_s"], result)
    la = sc["laser"]
    regime = ablation.aluminium_regime(la["wavelength_m"], la["pulse_duration_s"])
    melt = ablation.material(sc["debris"]["material"]).melting_temperature_K
    t_s = np.asarray(cols["t_s"])
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), constrained_layout=True)
    shown = 0
    for site, sfx in zip(_sites(sc), _suffixes(sc)):
        if f"temperature_K{sfx}" not in cols:
            continue
        label = site["name"]
        fire = np.asarray(cols[f"firing{sfx}"]).astype(bool)
        phi = np.asarray(cols[f"fluence_J_m2{sfx}"]) / 1e4
        cm = np.asarray(cols[f"coupling_N_per_W{sfx}"]) * 1e6
        # One curve per tracked interval, against the time since its start.
        tracked = np.isfinite(phi)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], tracked.astype(int), [0]))))
        for a, b in zip(edges[::2], edges[1::2]):
            x = t_s[a:b] - t_s[a]
            text = f"{label}, pass at {t_s[a] / 3600.0:.2f} h" if shown < 8 else None
            line, = axes[0].plot(x, phi[a:b], lw=1.0, label=text)
            on = fire[a:b]
            axes[0].plot(x[on], phi[a:b][on], ".", ms=3, color=line.get_color())
            axes[1].plot(x, cm[a:b], lw=1.0, color=line.get_color())
            axes[1].plot(x[on], cm[a:b][on], ".", ms=3, color=line.get_color())
            shown += 1
        axes[2].plot(t_h, cols[f"temperature_K{sfx}"], lw=1.0, label=f"{label}'s pulses")
    axes[0].axhline(regime.threshold_fluence_J_m2 / 1e4, color="k", ls="--", lw=0.8,
                    label="ablation threshold")
    axes[0].axhline(regime.optimum_fluence_J_m2 / 1e4, color="tab:green", ls=":", lw=0.8,
                    label="optimum")
    axes[0].set_ylabel("fluence on target (J/cm²)")
    axes[1].set_ylabel("Cm (N/MW)")
    axes[1].set_xlabel("time since the start of the track (s); dots: firing")
    axes[2].axhline(melt, color="tab:red", ls="--", lw=0.8, label=f"melting {melt:.0f} K")
    axes[2].set_ylabel("target temperature (K)")
    axes[2].set_xlabel(t_label)
    peak = result.peak_temperature_K
    axes[0].set_title(f"pulsed laser: peak target temperature {peak:.0f} K")
    for ax in (axes[0], axes[2]):
        ax.legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    path = Path(out_dir) / "beam.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def station_series(result: SimResult) -> list[dict]:
    """Per station: name, epsilon (deg), geometric and tracked elevation (deg), firing flags."""
    cols, sc = result.timeseries, result.scenario
    out = []
    for st, sfx in zip(_sites(sc), _suffixes(sc)):
        eps = st.get("laser", {}).get("min_elevation_deg", sc["laser"]["min_elevation_deg"])
        out.append({"name": st["name"], "eps_deg": eps,
                    "geometric": np.asarray(cols[f"geometric_elevation_deg{sfx}"]),
                    "tracked": np.asarray(cols[f"elevation_deg{sfx}"]),
                    "firing": np.asarray(cols[f"firing{sfx}"]).astype(bool)})
    return out


def _sites(sc: dict) -> list[dict]:
    """The scenario dict's stations: its ``stations:`` list, or its one ``station``."""
    return list(sc["stations"]) if "stations" in sc else [sc["station"]]


def _suffixes(sc: dict) -> list[str]:
    """Each station's time-series column suffix: ``@NAME``, none for a single station (also
    a ``stations:`` list of one, a network of one), as
    :class:`~laser_station.sim.result.StepRecorder` names them."""
    sites = _sites(sc)
    return [""] if len(sites) == 1 else [f"@{st['name']}" for st in sites]


def _plot_engagements(plt, result: SimResult, out_dir: Path) -> Path:
    """One panel per engagement (at most 6): elevation and perigee around it, firing shaded."""
    cols = result.timeseries
    t = np.asarray(cols["t_s"])
    spans = result.engagement_intervals_s[:6]
    # Fixed margins (inches): a constrained layout of the panels and their twins cost half
    # a second.
    width_in = 4.2 * len(spans)
    fig, axes = plt.subplots(1, len(spans), figsize=(width_in, 4.2), squeeze=False)
    axes_in = (width_in - 0.75 - 0.75 - 1.45 * (len(spans) - 1)) / len(spans)
    fig.subplots_adjust(left=0.75 / width_in, right=1.0 - 0.75 / width_in, bottom=0.13,
                        top=0.92, wspace=1.45 / axes_in)
    stations = station_series(result)
    for k, (a, b) in enumerate(spans):
        ax = axes[0, k]
        sel = (t >= a - 240.0) & (t <= b + 240.0)
        k0 = int(np.searchsorted(t, a))
        # The station that fired at the start of this engagement (the first one if several).
        st = next((st for st in stations if k0 < len(t) and st["firing"][k0]), stations[0])
        ax.plot(t[sel] - a, st["geometric"][sel], color="tab:gray",
                label=f"elevation at {st['name']} (deg)")
        ax.plot(t[sel] - a, st["tracked"][sel], color="tab:blue", label="tracked (deg)")
        ax.axhline(st["eps_deg"], color="k", ls="--", lw=0.8)
        ax.axvspan(0.0, b - a, color="tab:orange", alpha=0.4, label="firing")
        ax.set_xlabel(f"time from engagement start (s), t0 = {a / 3600.0:.3f} h")
        ax.set_ylabel("elevation (deg)")
        ax.set_ylim(-10, 90)
        ax2 = ax.twinx()
        ax2.plot(t[sel] - a, np.asarray(cols["perigee_altitude_km"])[sel], color="tab:red",
                 label="perigee (km)")
        ax2.set_ylabel("perigee altitude (km)", color="tab:red")
        ax.set_title(f"engagement {k + 1}: {b - a:.1f} s")
        if k == 0:
            ax.legend(loc="upper left", fontsize=8)
    path = Path(out_dir) / "engagements.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def _plot_groundtrack(plt, result: SimResult, out_dir: Path) -> Path:
    """``groundtrack.png``: the sub-satellite track, the stations and their visibility circles.

    The sub-satellite point is the time series' eci position rotated to ecef by GMST (an
    ``EarthRotation`` from ``orbit.epoch_utc``, UT1 = UTC) and turned into WGS84 geodetic
    latitude and longitude (``physics.passes.subsatellite_point``). Each station's circle is
    where the target, at its mean distance from the Earth's centre over the run ``r``, is seen
    at the station's epsilon: the points at the Earth central angle
    ``lambda = arccos(R cos(eps) / r) - eps`` from the station, on a sphere through the station
    (R its geocentric radius; ``physics.passes.visibility_half_angle_rad`` and
    ``ground_circle``; the ground radius in the legend is ``R lambda``). The sphere and the
    geodetic latitudes put the circle within about 0.2 deg of the true contour. Engagements are
    the steps with ``firing`` (``firing@NAME`` in a network), marked in the colour of the station
    that fired. Equirectangular map, coastlines from Natural Earth 1:110m (``app.coastlines``),
    a 30 deg grid; beside it the same, zoomed onto the stations (the box drawn on the map),
    stretched by 1 / cos(latitude) so that distances on the ground look the same both ways.
    """
    from matplotlib.collections import LineCollection

    from laser_station.app.coastlines import coastlines_deg
    from laser_station.physics import passes as pass_physics
    from laser_station.physics.frames import EarthRotation, ecef_to_geodetic, geodetic_to_ecef

    cols, sc = result.timeseries, result.scenario
    t = np.asarray(cols["t_s"], float)
    r = np.stack([np.asarray(cols[k], float) for k in ("x_m", "y_m", "z_m")])
    rotation = EarthRotation.from_iso(sc["orbit"]["epoch_utc"])
    lat, lon = (np.degrees(a) for a in pass_physics.subsatellite_point(r, rotation, t))
    mean_alt_m = float(np.mean(ecef_to_geodetic(rotation.eci_to_ecef(r, t))[2]))
    mean_radius_m = float(np.mean(np.linalg.norm(r, axis=0)))
    sites = _sites(sc)

    step = max(1, t.size // 20000)  # a readable track needs no more points than that
    pts = np.stack([lon[::step], lat[::step]], axis=1)
    keep = np.abs(np.diff(pts[:, 0])) < 180.0  # no segment across the antimeridian
    seg = np.stack([pts[:-1], pts[1:]], axis=1)[keep]
    t_seg_h = t[::step][:-1][keep] / 3600.0
    # Points more than two minutes apart (a decimated campaign: a year keeps a row every few
    # minutes outside passes) would be drawn as chords across the map: dots instead, one
    # artist (a segment each cost a second on a year's map).
    dots = t.size > 1 and float(np.median(np.diff(t[::step]))) > 120.0

    def broken(lon_deg, lat_deg):  # NaN where a line jumps across the antimeridian
        jump = np.flatnonzero(np.abs(np.diff(lon_deg)) > 180.0) + 1
        return np.insert(lon_deg, jump, np.nan), np.insert(lat_deg, jump, np.nan)

    colours = ["tab:red", "tab:orange", "magenta", "tab:brown", "tab:pink", "black"]
    marks = []  # (name, colour, eps_deg, lat, lon, circle lon, circle lat, radius km, firing)
    for k, (st, site) in enumerate(zip(station_series(result), sites)):
        lat0, lon0 = math.radians(site["latitude_deg"]), math.radians(site["longitude_deg"])
        r_site_m = float(np.linalg.norm(geodetic_to_ecef(lat0, lon0, site["altitude_m"])))
        lam = float(pass_physics.visibility_half_angle_rad(
            mean_radius_m - r_site_m, math.radians(st["eps_deg"]), r_site_m))
        clat, clon = (np.degrees(a) for a in pass_physics.ground_circle(lat0, lon0, lam))
        marks.append((st["name"], colours[k % len(colours)], st["eps_deg"],
                      site["latitude_deg"], math.degrees(np.angle(np.exp(1j * lon0))),
                      *broken(clon, clat), r_site_m * lam / 1e3, st["firing"]))
    # The second panel zooms onto the stations and their circles.
    circ_lon = np.concatenate([m[5] for m in marks])
    circ_lat = np.concatenate([m[6] for m in marks])
    box_lat = (max(-90.0, np.nanmin(circ_lat) - 8.0), min(90.0, np.nanmax(circ_lat) + 8.0))
    if np.nanmax(circ_lon) - np.nanmin(circ_lon) > 180.0:
        box_lon = (-180.0, 180.0)  # the circles straddle the antimeridian: no zoom in lon
    else:
        box_lon = (max(-180.0, np.nanmin(circ_lon) - 12.0),
                   min(180.0, np.nanmax(circ_lon) + 12.0))

    # Every coastline in one line, NaN between them (one artist: 130 cost a second a map).
    pieces = [broken(line[0], line[1]) for line in coastlines_deg()]
    coast_lon = np.concatenate([np.append(lo, np.nan) for lo, _ in pieces])
    coast_lat = np.concatenate([np.append(la, np.nan) for _, la in pieces])
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(17, 7.0), width_ratios=(2.0, 1.0),
                                   constrained_layout=True)
    for panel in (ax, zoom):
        panel.plot(coast_lon, coast_lat, color="0.55", lw=0.6, zorder=1)
        if dots:
            track = panel.scatter(pts[:, 0], pts[:, 1], c=t[::step] / 3600.0, cmap="viridis",
                                  s=0.6 if panel is ax else 1.5, linewidths=0, zorder=2)
        else:
            track = LineCollection(seg, cmap="viridis", lw=1.0 if panel is ax else 1.6,
                                   zorder=2)
            track.set_array(t_seg_h)
            panel.add_collection(track)
        for name, c, eps_deg, slat, slon, clon, clat, radius_km, fire in marks:
            panel.plot(clon, clat, color=c, lw=1.4, ls="--", zorder=3,
                       label=f"{name}: el >= {eps_deg:g} deg (radius {radius_km:.0f} km)")
            panel.plot(slon, slat, "^", color=c, mec="k", ms=9, zorder=5)
            if fire.any():
                panel.plot(lon[fire], lat[fire], "o", color=c, mec="none",
                           ms=3 if panel is ax else 5, zorder=4, label=f"{name} firing")
            if panel is zoom:
                panel.annotate(name, (slon, slat), xytext=(7, -4), textcoords="offset points",
                               fontsize=10, weight="bold", zorder=6)
        panel.grid(alpha=0.3)
        panel.set_xlabel("longitude (deg, east)")
        panel.set_ylabel("geodetic latitude (deg)")
    ax.set_xlim(-180, 180)
    ax.set_ylim(-90, 90)
    ax.set_aspect("equal")
    ax.set_xticks(np.arange(-180, 181, 30))
    ax.set_yticks(np.arange(-90, 91, 30))
    ax.add_patch(plt.Rectangle((box_lon[0], box_lat[0]), box_lon[1] - box_lon[0],
                               box_lat[1] - box_lat[0], fill=False, ec="k", lw=0.8, zorder=6))
    ax.set_title(f"ground track over {t[-1] / 3600.0:.2f} h, mean altitude "
                 f"{mean_alt_m / 1e3:.0f} km; {result.engagements} engagements")
    zoom.set_xlim(*box_lon)
    zoom.set_ylim(*box_lat)
    # Equal ground distances in both directions at the box's mean latitude.
    zoom.set_aspect(1.0 / max(0.2, math.cos(math.radians(0.5 * sum(box_lat)))))
    zoom.set_title("the stations: visibility at the mean altitude, engagements")
    fig.legend(*zoom.get_legend_handles_labels(), loc="outside lower center",
               ncols=min(4, len(marks)), fontsize=9)
    fig.colorbar(track, ax=(ax, zoom), shrink=0.8, pad=0.01, label="time since epoch (h)")
    path = Path(out_dir) / "groundtrack.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def _plot_stations(plt, result: SimResult, out_dir: Path) -> Path:
    """``stations.png``: per station, passes and engagements, and the laser's delta-v.

    From the summary's ``stations`` mapping ({name: {passes, engagements, laser_on_time_s,
    delta_v_laser_m_s}}, ``result.stations``).
    """
    names = list(result.stations)
    fig_of = [result.stations[n] for n in names]
    x = np.arange(len(names))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(max(9.0, 4.0 + 2.4 * len(names)), 4.6),
                                   constrained_layout=True)
    w = 0.38
    bars = ax1.bar(x - w / 2, [f["passes"] for f in fig_of], w, color="tab:gray",
                   label="passes (above epsilon)")
    ax1.bar_label(bars, fontsize=9)
    bars = ax1.bar(x + w / 2, [f["engagements"] for f in fig_of], w, color="tab:orange",
                   label="engagements")
    ax1.bar_label(bars, fontsize=9)
    ax1.set_ylabel("count")
    ax1.yaxis.get_major_locator().set_params(integer=True)
    ax1.set_title("passes and engagements")
    ax1.legend(loc="upper right", fontsize=8)
    ax1.margins(y=0.15)
    dv = [f["delta_v_laser_m_s"] for f in fig_of]
    bars = ax2.bar(x, dv, 0.55, color="tab:red")
    ax2.bar_label(bars, labels=[f"{d:.3g} m/s\n{f['laser_on_time_s']:.0f} s on"
                                for d, f in zip(dv, fig_of)], fontsize=9)
    ax2.set_ylabel("laser delta-v (m/s)")
    ax2.set_title(f"laser delta-v (total {result.delta_v_laser_m_s:.3g} m/s)")
    ax2.margins(y=0.2)
    for ax in (ax1, ax2):
        ax.set_xticks(x, names)
        ax.grid(axis="y", alpha=0.3)
    path = Path(out_dir) / "stations.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def _title(result: SimResult) -> str:
    d = result.scenario["debris"]
    la = result.scenario["laser"]
    what = (f"{d['mass_kg']:g} kg {d['shape']}, Cm {la['coupling_N_per_W'] * 1e5:g} dyne/W, "
            f"eps {la['min_elevation_deg']:g} deg")
    _, unit_s, _ = time_axis([], result)
    unit = "days" if unit_s > 3600.0 else "h"
    if result.deorbited:
        return f"{what}: de-orbited after {result.deorbit_time_s / unit_s:.2f} {unit}"
    return f"{what}: not de-orbited ({result.final_t_s / unit_s:.2f} {unit})"


#: A time series of at least this many rows has its plots drawn by two processes (a fork,
#: where the machine has two cores or more): a year's campaign writes its outputs in about
#: half the wall time (bench/bench_campaign.py); a short run is not worth a fork.
PARALLEL_ROWS = 20000
#: The time series' cost in the units of :func:`plot_jobs` (measured with them).
_CSV_COST = 0.7


def planned_outputs(result: SimResult) -> list[str]:
    """The names of the files :func:`write_all` writes for ``result``, in its order (the
    keys of what it returns): a progress line says how many before they are written."""
    return (["summary"] + (["timeseries"] if result.timeseries else [])
            + [name for name, _ in plot_jobs(result)])


def write_all(result: SimResult, out_dir: Path, parallel: bool | None = None) -> dict:
    """Write summary, time series, ephemeris (``ephemeris.oem``) and plots; return {name: path}.

    ``parallel`` (None: :data:`PARALLEL_ROWS` decides): a forked child draws part of the
    plots while this process writes the time series and the rest; the files are the same
    either way (a test compares them byte for byte). A child that fails raises here.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"summary": write_summary(result, out_dir)}
    jobs = plot_jobs(result)
    if parallel is None:
        rows = len(result.timeseries["t_s"]) if result.timeseries else 0
        parallel = rows >= PARALLEL_ROWS and (os.cpu_count() or 1) > 1
    theirs = []
    if parallel and hasattr(os, "fork") and len(jobs) > 1:
        load = {"mine": _CSV_COST, "theirs": 0.0}  # greedy, the dearest plot first
        for name, cost in sorted(jobs, key=lambda job: -job[1]):
            who = min(load, key=load.get)
            load[who] += cost
            if who == "theirs":
                theirs.append(name)
    child = _fork_plots(result, out_dir, theirs) if theirs else None
    try:
        ts = write_timeseries(result, out_dir)
        traj = write_trajectory(result, out_dir)
        mine = write_plots(result, out_dir, only=[n for n, _ in jobs if n not in theirs])
    finally:
        failed = _join_plots(child) if child else None
    if failed:
        raise RuntimeError(f"the plot worker (plots {', '.join(theirs)}) failed: {failed}")
    if ts:
        paths["timeseries"] = ts
    if traj:
        paths["trajectory"] = traj
    oem = write_run_ephemeris(result, out_dir)  # ephemeris.oem: CCSDS OEM of the trajectory
    if oem:
        paths["ephemeris"] = oem
    drawn = {p.stem: p for p in mine}
    drawn.update({name: out_dir / f"{name}.png" for name in theirs})
    for name, _ in jobs:
        paths[name] = drawn[name]
    return paths


def _fork_plots(result: SimResult, out_dir: Path, names) -> tuple[int, int]:
    """Fork a child that writes the plots ``names`` and exits; (its pid, the read end of the
    pipe that brings its error, if any)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401 - imported once, before the fork, for both

    read_fd, write_fd = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:  # the child: the plots, then out without the parent's exit handlers
        os.close(read_fd)
        code = 0
        try:
            write_plots(result, out_dir, only=names)
        except BaseException as exc:  # noqa: BLE001 - reported to the parent
            os.write(write_fd, f"{type(exc).__name__}: {exc}"[:2000].encode())
            code = 1
        os._exit(code)
    os.close(write_fd)
    return pid, read_fd


def _join_plots(child) -> str | None:
    """Wait for the plot worker; its error (None if it succeeded)."""
    pid, read_fd = child
    with os.fdopen(read_fd, "rb") as fh:
        message = fh.read().decode(errors="replace")
    _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if code == 0:
        return None
    return message or f"exit status {code}"
