"""The ground-track map of a run (``groundtrack.png``): track, stations, visibility circles.

The sub-satellite point is the eci position rotated to ecef by GMST (an ``EarthRotation``
from ``orbit.epoch_utc``, UT1 = UTC) and turned into WGS84 geodetic latitude and longitude
(``physics.passes.subsatellite_point``). The positions are the run's dense samples
(``result.trajectory``, 30 s apart, 1 s in passes) or, without them, the time series' rows;
either with two-body states every :data:`~laser_station.app.plots.FILL_STEP_S` in between
where they are further apart (a long run's thinned samples, the rows)
(``physics.orbits.kepler_propagate`` from the earlier row: over a 600 s step J2 moves the
target about 3 km off its two-body arc, 0.03 deg on the map, below a line's width).

Each pass gets its own visibility circle: where the target, at its distance from the Earth's
centre ``r`` at that pass's highest elevation, is seen at the station's epsilon: the points at
the Earth central angle ``lambda = arccos(R cos(eps) / r) - eps`` from the station, on a sphere
through the station (R its geocentric radius; ``physics.passes.visibility_half_angle_rad`` and
``ground_circle``; the legend gives the ground radii ``R lambda``). Passes whose ``r`` agree
within :data:`~laser_station.app.plots.CIRCLE_RADIUS_BIN_m` share a circle. Engagements are
the rows with ``firing`` (``firing@NAME`` in a network), in the colour of the station that
fired. Equirectangular map, coastlines from Natural Earth 1:110m (``app.coastlines``), a 30 deg
grid; beside it the same, zoomed onto the stations, stretched by 1 / cos(latitude) so that
distances on the ground look the same both ways. A run over a day draws its first day and
each later pass (:func:`pass_samples`) as the line, and every row as a dot.
"""

from __future__ import annotations

import math

import numpy as np

from laser_station.app import plots
from laser_station.sim.ledger import in_view
from laser_station.sim.result import SimResult

COLOURS = ("tab:red", "tab:orange", "magenta", "tab:brown", "tab:pink", "black")
#: Samples further apart than this (s) are not joined by a line.
MAX_JOIN_S = 120.0
#: A long run with more passes than this draws them in thin lines.
MANY_PASSES = 60
#: At most this many dots for the part of a long run drawn as dots.
MAX_DOTS = 20000


def broken(lon_deg, lat_deg):
    """The line with NaN inserted where it jumps across the antimeridian (> 180 deg)."""
    lon_deg, lat_deg = np.asarray(lon_deg, float), np.asarray(lat_deg, float)
    jump = np.flatnonzero(np.abs(np.diff(lon_deg)) > 180.0) + 1
    return np.insert(lon_deg, jump, np.nan), np.insert(lat_deg, jump, np.nan)


def filled_rows(t_s, r_eci_m, v_eci_m_s, step_s: float):
    """The rows with two-body states every ``step_s`` between each pair further apart:
    (t_s (N,), r_eci_m (3, N))."""
    from laser_station.physics.orbits import kepler_propagate
    t_s = np.asarray(t_s, float)
    dt = np.diff(t_s)
    # 1e-6: samples step_s apart to the float's last digits are not split.
    extra = np.maximum(0, np.ceil(dt / step_s - 1e-6).astype(int) - 1)
    if extra.sum() == 0:
        return t_s, r_eci_m
    row = np.repeat(np.arange(dt.size), extra)
    first = np.repeat(np.cumsum(extra) - extra, extra)
    offset_s = (np.arange(row.size) - first + 1) * step_s
    r_fill, _ = kepler_propagate(r_eci_m[:, row], v_eci_m_s[:, row], offset_s)
    t_all = np.concatenate([t_s, t_s[row] + offset_s])
    order = np.argsort(t_all, kind="stable")
    return t_all[order], np.concatenate([r_eci_m, r_fill], axis=1)[:, order]


def track_samples(result: SimResult, until_s: float):
    """(t_s, r_eci_m) up to ``until_s``: the dense samples, or the rows, filled in where they
    are further apart than :data:`~laser_station.app.plots.FILL_STEP_S` (a long run's
    samples are thinned to the memory bound: a year's are 240 s apart, more than
    :data:`MAX_JOIN_S`, and would draw no line)."""
    traj = plots.trajectory_of(result)
    src = traj if traj is not None else result.timeseries
    t = np.asarray(src["t_s"], float)
    keep = t <= until_s
    r = np.stack([np.asarray(src[k], float)[keep] for k in ("x_m", "y_m", "z_m")])
    v = np.stack([np.asarray(src[k], float)[keep] for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    return filled_rows(t[keep], r, v, plots.FILL_STEP_S)


def pass_samples(result: SimResult, after_s: float):
    """(t_s, r_eci_m) after ``after_s`` where a station sees the target above its horizon
    (elevation >= 0): the dense samples (1 s apart in a pass, 30 s before and after it), or
    the rows (every step of a pass). A long run draws these as lines beside its first day, so
    that each pass's track is there, not only its firing points."""
    traj = plots.trajectory_of(result)
    src = traj if traj is not None else result.timeseries
    keys = [f"elevation_deg{st['suffix']}" if traj is not None
            else f"geometric_elevation_deg{st['suffix']}" for st in plots.station_series(result)]
    t = np.asarray(src["t_s"], float)
    up = np.zeros(t.size, dtype=bool)
    for key in keys:
        if key in src:
            up |= np.asarray(src[key], float) >= 0.0
    keep = up & (t > after_s)
    return t[keep], np.stack([np.asarray(src[k], float)[keep] for k in ("x_m", "y_m", "z_m")])


def track_segments(t_s, lon_deg, lat_deg):
    """Line segments (M, 2, 2) between consecutive samples, none across the antimeridian or
    over a gap of more than :data:`MAX_JOIN_S`; and each one's start time (s)."""
    pts = np.stack([lon_deg, lat_deg], axis=1)
    keep = (np.abs(np.diff(lon_deg)) < 180.0) & (np.diff(t_s) <= MAX_JOIN_S)
    return np.stack([pts[:-1], pts[1:]], axis=1)[keep], np.asarray(t_s)[:-1][keep]


def pass_radii_m(result: SimResult, st: dict) -> np.ndarray:
    """The target's distance from the Earth's centre (m) at each pass's highest elevation
    (the time series' rows at or above the station's epsilon)."""
    cols = result.timeseries
    up = in_view(st["geometric"], st["eps_deg"])
    edges = np.flatnonzero(np.diff(np.concatenate(([0], up.astype(int), [0]))))
    r = np.linalg.norm(np.stack([np.asarray(cols[k], float) for k in ("x_m", "y_m", "z_m")]),
                       axis=0)
    return np.array([r[a + int(np.argmax(st["geometric"][a:b]))]
                     for a, b in zip(edges[::2], edges[1::2])])


def station_marks(result: SimResult, mean_radius_m: float) -> list[dict]:
    """Per station: name, colour, epsilon, site, its visibility circles (one per distinct pass
    radius, at most :data:`~laser_station.app.plots.MAX_CIRCLES`), their ground radii, firing."""
    from laser_station.physics import passes as pass_physics
    from laser_station.physics.frames import geodetic_to_ecef
    marks = []
    sites = plots.sites_of(result.scenario)
    for k, (st, site) in enumerate(zip(plots.station_series(result), sites)):
        lat0, lon0 = math.radians(site["latitude_deg"]), math.radians(site["longitude_deg"])
        r_site_m = float(np.linalg.norm(geodetic_to_ecef(lat0, lon0, site["altitude_m"])))
        radii = pass_radii_m(result, st)
        n_passes = radii.size
        if n_passes == 0:
            radii = np.array([mean_radius_m])
        bin_m = plots.CIRCLE_RADIUS_BIN_m
        distinct = np.unique(np.round(radii / bin_m)) * bin_m
        if distinct.size > plots.MAX_CIRCLES:
            distinct = distinct[np.linspace(0, distinct.size - 1, plots.MAX_CIRCLES).astype(int)]
        circles, ground_km = [], []
        for r_m in distinct:
            lam = float(pass_physics.visibility_half_angle_rad(
                r_m - r_site_m, math.radians(st["eps_deg"]), r_site_m))
            clat, clon = (np.degrees(a) for a in pass_physics.ground_circle(lat0, lon0, lam))
            circles.append(broken(clon, clat))
            ground_km.append(r_site_m * lam / 1e3)
        marks.append({"name": st["name"], "colour": COLOURS[k % len(COLOURS)],
                      "eps_deg": st["eps_deg"], "lat": site["latitude_deg"],
                      "lon": math.degrees(np.angle(np.exp(1j * lon0))), "circles": circles,
                      "ground_km": ground_km, "passes": n_passes, "firing": st["firing"]})
    return marks


def _circle_label(m: dict) -> str:
    lo, hi = min(m["ground_km"]), max(m["ground_km"])
    size = f"{lo:.0f} km" if hi - lo < 0.5 else f"{lo:.0f}-{hi:.0f} km"
    n = m["passes"]
    at = (f"{n} pass's range" if n == 1 else f"{n} passes' ranges" if n
          else "the mean altitude (no pass)")
    return f"{m['name']}: el >= {m['eps_deg']:g} deg at {at}, ground radius {size}"


def zoom_box(marks):
    """(lon range, lat range) around every circle, the whole longitude range if they straddle
    the antimeridian."""
    lon = np.concatenate([c[0] for m in marks for c in m["circles"]])
    lat = np.concatenate([c[1] for m in marks for c in m["circles"]])
    box_lat = (max(-90.0, np.nanmin(lat) - 8.0), min(90.0, np.nanmax(lat) + 8.0))
    if np.nanmax(lon) - np.nanmin(lon) > 180.0:
        return (-180.0, 180.0), box_lat
    return (max(-180.0, np.nanmin(lon) - 12.0), min(180.0, np.nanmax(lon) + 12.0)), box_lat


def figure_groundtrack(plt, result: SimResult):
    """The map and the zoom (module docstring); returns the figure."""
    from matplotlib.collections import LineCollection

    from laser_station.app.coastlines import coastlines_deg
    from laser_station.physics import passes as pass_physics
    from laser_station.physics.frames import EarthRotation, ecef_to_geodetic

    cols, sc = result.timeseries, result.scenario
    rotation = EarthRotation.from_iso(sc["orbit"]["epoch_utc"])
    _, unit_s, t_label = plots.time_axis([], result)
    long_run = result.final_t_s > plots.TRACK_LINE_S
    t, r = track_samples(result, plots.TRACK_LINE_S if long_run else math.inf)
    lat, lon = (np.degrees(a) for a in pass_physics.subsatellite_point(r, rotation, t))
    seg, t_seg = track_segments(t, lon, lat)
    pseg, pt_seg = np.zeros((0, 2, 2)), np.zeros(0)
    if long_run:  # and every later pass as a line (its firing points on it)
        tp, rp = pass_samples(result, plots.TRACK_LINE_S)
        if tp.size > 1:
            plat, plon = (np.degrees(a) for a in pass_physics.subsatellite_point(rp, rotation, tp))
            pseg, pt_seg = track_segments(tp, plon, plat)
    # Hundreds of passes (a year's) in lines of the first day's width fill the zoom solid.
    thin = result.passes > MANY_PASSES
    t_rows = np.asarray(cols["t_s"], float)
    r_rows = np.stack([np.asarray(cols[k], float) for k in ("x_m", "y_m", "z_m")])
    row_lat, row_lon = (np.degrees(a) for a in
                        pass_physics.subsatellite_point(r_rows, rotation, t_rows))
    mean_alt_m = float(np.mean(ecef_to_geodetic(rotation.eci_to_ecef(r_rows, t_rows))[2]))
    marks = station_marks(result, float(np.mean(np.linalg.norm(r_rows, axis=0))))
    box_lon, box_lat = zoom_box(marks)

    # Every coastline in one line, NaN between them (one artist: 130 cost a second a map).
    pieces = [broken(line[0], line[1]) for line in coastlines_deg()]
    coast_lon = np.concatenate([np.append(lo, np.nan) for lo, _ in pieces])
    coast_lat = np.concatenate([np.append(la, np.nan) for _, la in pieces])
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(17, 7.4), width_ratios=(2.0, 1.0),
                                   constrained_layout=True)
    step = max(1, t_rows.size // MAX_DOTS)
    for panel in (ax, zoom):
        panel.plot(coast_lon, coast_lat, color="0.55", lw=0.6, zorder=1)
        if long_run:  # the whole run as dots at the rows; its first day and passes as lines
            panel.scatter(row_lon[::step], row_lat[::step], c=t_rows[::step] / unit_s,
                          cmap="viridis", s=1.0 if panel is ax else 2.0, linewidths=0,
                          zorder=2)
        what = " (line: first day, then the passes)" if long_run else ""
        track = LineCollection(seg, cmap="viridis", lw=1.2 if panel is ax else 1.8, zorder=2,
                               label="ground track" + what)
        track.set_array(t_seg / unit_s)
        if long_run:
            track.set_clim(0.0, result.final_t_s / unit_s)
        panel.add_collection(track)
        if pt_seg.size:
            later = LineCollection(pseg, cmap="viridis", zorder=2,
                                   lw=(0.3 if thin else 1.2) * (1.0 if panel is ax else 1.5))
            later.set_array(pt_seg / unit_s)
            later.set_clim(0.0, result.final_t_s / unit_s)
            panel.add_collection(later)
        for m in marks:
            for k, (clon, clat) in enumerate(m["circles"]):
                panel.plot(clon, clat, color=m["colour"], lw=1.0, ls="--", zorder=3,
                           label=_circle_label(m) if k == 0 else None)
            panel.plot(m["lon"], m["lat"], "^", color=m["colour"], mec="k", ms=9, zorder=5)
            fire = m["firing"]
            if fire.any():
                big = 1.0 if fire.sum() <= 100 else 0.5  # many: smaller, the track shows
                panel.plot(row_lon[fire], row_lat[fire], "o", color=m["colour"], mec="k",
                           mew=0.3 * big, ms=(3 if panel is ax else 5) * big, zorder=4,
                           label=f"{m['name']} firing ({int(fire.sum())} rows)")
            if panel is zoom:
                panel.annotate(m["name"], (m["lon"], m["lat"]), xytext=(7, -4),
                               textcoords="offset points", fontsize=10, weight="bold", zorder=6)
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
    ax.set_title(f"ground track, mean altitude {mean_alt_m / 1e3:.0f} km"
                 + ("; line: the first day and each later pass (above the horizon), dots: every "
                    "row" if long_run else ""), fontsize=10)
    zoom.set_xlim(*box_lon)
    zoom.set_ylim(*box_lat)
    # Equal ground distances in both directions at the box's mean latitude.
    zoom.set_aspect(1.0 / max(0.2, math.cos(math.radians(0.5 * sum(box_lat)))))
    zoom.set_title("zoom: the stations", fontsize=10)
    fig.suptitle(plots.run_title(result), fontsize=10)
    fig.legend(*zoom.get_legend_handles_labels(), loc="outside lower center",
               ncols=min(3, 2 * len(marks) + 1), fontsize=8)
    fig.colorbar(track, ax=(ax, zoom), shrink=0.8, pad=0.01, label=t_label)
    return fig
