"""The run's PNG plots: altitude, elevation, engagements, ground track, stations, beam, campaign.

Each ``plot_NAME(plt, result, out_dir)`` draws one figure with :func:`figure_NAME` (which
returns the matplotlib figure, for the tests) and writes ``NAME.png``. Curves of the orbit
(altitude, elevation, the ground track) come from ``result.trajectory``, the integrator's
dense output sampled every 30 s (1 s in passes), when the run has one; otherwise from the time
series (one row per step), the ground track then filled in by two-body propagation between
the rows (``physics.orbits.kepler_propagate``) so that it is a line at every step length.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from laser_station.app.files import save_figure
from laser_station.physics.constants import R_EARTH_WGS84_m, SECONDS_PER_DAY_s
from laser_station.sim.ledger import in_view
from laser_station.sim.result import SimResult

#: A run longer than this (simulated time) is plotted against days, with the campaign plot.
LONG_RUN_S = SECONDS_PER_DAY_s
#: The engagements plot shows at most this many (its title says "first N of M").
MAX_ENGAGEMENT_PANELS = 6
#: Ground-track fill-in cadence between the time series' rows without a trajectory (s): a
#: 7.6 km/s target moves 2 deg of longitude in 30 s, smooth at the map's scale.
FILL_STEP_S = 30.0
#: A run longer than this draws the ground track's first day as a line, the rest as dots.
TRACK_LINE_S = SECONDS_PER_DAY_s
#: Passes whose radius at closest approach agree within this share one visibility circle (m):
#: 2 km moves the circle by about 0.02 deg at 500 km, below a line's width on the map.
CIRCLE_RADIUS_BIN_m = 2000.0
#: At most this many visibility circles per station (evenly chosen over the passes).
MAX_CIRCLES = 12


def time_axis(t_s, result: SimResult) -> tuple[np.ndarray, float, str]:
    """(time in the plots' unit, seconds per unit, axis label): days for a run over two days,
    hours otherwise."""
    if result.final_t_s > 2.0 * LONG_RUN_S:
        return np.asarray(t_s) / SECONDS_PER_DAY_s, SECONDS_PER_DAY_s, "time since epoch (days)"
    return np.asarray(t_s) / 3600.0, 3600.0, "time since epoch (h)"


def trajectory_of(result: SimResult) -> dict | None:
    """The run's dense samples (``result.trajectory``), None if it has none (older bags,
    ``--no-record``) or fewer than two."""
    traj = getattr(result, "trajectory", None) or {}
    if len(traj.get("t_s", ())) < 2:
        return None
    return traj


def sites_of(sc: dict) -> list[dict]:
    """The scenario dict's stations: its ``stations:`` list, or its one ``station``."""
    return list(sc["stations"]) if "stations" in sc else [sc["station"]]


def suffixes_of(sc: dict) -> list[str]:
    """Each station's time-series column suffix: ``@NAME``, none for a single station (also
    a ``stations:`` list of one, a network of one), as
    :class:`~laser_station.sim.result.StepRecorder` names them."""
    sites = sites_of(sc)
    return [""] if len(sites) == 1 else [f"@{st['name']}" for st in sites]


def station_series(result: SimResult) -> list[dict]:
    """Per station: name, epsilon (deg), geometric and tracked elevation (deg), firing flags,
    its column suffix."""
    cols, sc = result.timeseries, result.scenario
    out = []
    for st, sfx in zip(sites_of(sc), suffixes_of(sc)):
        eps = st.get("laser", {}).get("min_elevation_deg", sc["laser"]["min_elevation_deg"])
        out.append({"name": st["name"], "eps_deg": eps, "suffix": sfx,
                    "geometric": np.asarray(cols[f"geometric_elevation_deg{sfx}"]),
                    "tracked": np.asarray(cols[f"elevation_deg{sfx}"]),
                    "firing": np.asarray(cols[f"firing{sfx}"]).astype(bool)})
    return out


#: A title's lines are at most this many characters: the narrowest run figure (8 in, an
#: engagements grid of one) holds about 105 at the titles' 10 pt.
TITLE_CHARS = 100


def wrapped(parts: list[str], sep: str, width: int = TITLE_CHARS) -> str:
    """``sep.join(parts)``, a new line before a part that would take a line past ``width``
    characters (a part longer than that keeps its own line)."""
    lines = []
    for part in parts:
        if lines and len(lines[-1]) + len(sep) + len(part) <= width:
            lines[-1] += sep + part
        else:
            if lines:
                lines[-1] += sep.rstrip()
            lines.append(part)
    return "\n".join(lines)


def laser_values(la: dict) -> list[tuple[str, str]]:
    """A laser's key values as (prefix, value) pairs, the text ``prefix + value``: Cm and the
    intensity at the target (the intensity model), or the pulse energy, rate, duration,
    wavelength and aperture (pulsed); and epsilon."""
    from laser_station.physics.laser import average_intensity_from_pulses_W_m2
    if la["model"] == "pulsed":
        out = [("pulsed ", f"{la['pulse_energy_J']:g} J"),
               ("", f"{la['repetition_rate_Hz']:g} Hz"),
               ("", f"{la['pulse_duration_s'] * 1e9:.3g} ns"),
               ("", f"{la['wavelength_m'] * 1e6:.4g} µm"),
               ("aperture ", f"{la['aperture_m']:g} m")]
    else:
        intensity_W_m2 = (la["intensity_W_m2"] if la["intensity_from"] == "direct" else float(
            average_intensity_from_pulses_W_m2(la["pulse_duration_ns"] * 1e-9,
                                               la["peak_intensity_W_m2"],
                                               la["repetition_rate_Hz"])))
        out = [("Cm ", f"{la['coupling_N_per_W'] * 1e5:g} dyne/W"),
               ("", f"{intensity_W_m2 / 1e4:.4g} W/cm²")]
    return out + [("eps ", f"{la['min_elevation_deg']:g} deg")]


def laser_text(sc: dict) -> str:
    """The laser's key values (:func:`laser_values`); in a network each value followed by the
    stations whose own laser keys give another, e.g. ``eps 10 deg (mendeleevo 20 deg)``."""
    base = laser_values(sc["laser"])
    own = [(st["name"], laser_values({**sc["laser"], **st.get("laser", {})}))
           for st in sites_of(sc)]
    if any(len(v) != len(base) or v[0][0] != base[0][0] for _, v in own):
        # Stations of both models: each station's laser in full.
        return wrapped([f"{n}: " + ", ".join(p + x for p, x in v) for n, v in own], "; ")
    parts = []
    for k, (prefix, value) in enumerate(base):
        other = [f"{n} {v[k][1]}" for n, v in own if v[k][1] != value]
        parts.append(prefix + value + (f" ({', '.join(other)})" if other else ""))
    return wrapped(parts, ", ")


def orbit_text(result: SimResult) -> str:
    """The orbit: the altitude or elements and the inclination; a catalogued target's
    catalogue number and element epoch, with its start perigee x apogee and inclination (the
    time series' first row)."""
    o, cols = result.scenario["orbit"], result.timeseries
    if o.get("tle_line1") or o.get("omm_file"):
        target = getattr(result, "target", None) or {}
        source = "TLE" if o.get("tle_line1") else "OMM"
        text = (f"NORAD {target['norad_id']} ({source} of "
                f"{str(target['element_epoch_utc'])[:10]})" if "norad_id" in target
                else f"catalogued target ({source})")
        if len(cols.get("t_s", ())):
            r = np.array([float(cols[k][0]) for k in ("x_m", "y_m", "z_m")])
            v = np.array([float(cols[k][0]) for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
            h = np.cross(r, v)
            inc_deg = math.degrees(math.acos(max(-1.0, min(1.0, h[2] / np.linalg.norm(h)))))
            text += (f", start {float(cols['perigee_altitude_km'][0]):.0f} x "
                     f"{float(cols['apogee_altitude_km'][0]):.0f} km, i {inc_deg:.1f} deg")
        return text
    if o.get("altitude_km") is not None:
        return f"{o['altitude_km']:g} km, i {o['inclination_deg']:g} deg"
    return (f"a {o['semi_major_axis_km']:g} km, e {o['eccentricity']:g}, "
            f"i {o['inclination_deg']:g} deg")


def run_title(result: SimResult) -> str:
    """What was run: the scenario's name (``output.name``: its file's, unless it sets one),
    the stations, the target and its orbit; the laser's key values; the outcome; each line
    at most :data:`TITLE_CHARS` long (a line that would be longer is broken between its
    parts, so that no title is clipped)."""
    from laser_station.scenario import cut_text
    sc = result.scenario
    name = (sc.get("output") or {}).get("name")
    names = [s["name"] for s in sites_of(sc)]
    listed = ", ".join(names[:4]) + (", ..." if len(names) > 4 else "")
    where = f"station {names[0]}" if len(names) == 1 else f"{len(names)} stations ({listed})"
    d = sc["debris"]
    what = wrapped([(f"scenario '{cut_text(name, 40)}': " if name else "") + where,
                    f"{d['mass_kg']:g} kg {d['shape']}, {orbit_text(result)}"], "; ")
    _, unit_s, _ = time_axis([], result)
    unit = "days" if unit_s > 3600.0 else "h"
    if result.deorbited:
        outcome = f"de-orbited after {result.deorbit_time_s / unit_s:.2f} {unit}"
    else:
        outcome = f"not de-orbited in {result.final_t_s / unit_s:.2f} {unit}"
    n = result.engagements
    return f"{what}\n{laser_text(sc)}\n{outcome}, {n} engagement{'' if n == 1 else 's'}"


def _save(plt, fig, out_dir: Path, name: str) -> Path:
    path = Path(out_dir) / f"{name}.png"
    save_figure(fig, path)
    plt.close(fig)
    return path


def daily_mean(t_s, values) -> tuple[np.ndarray, np.ndarray]:
    """(each day's mean time in days, each day's time mean of ``values``): each sample
    weighted by the time to the next (the rows of a pass are dense, those outside one per
    decimate_s). A day the run covers in part is placed at the mean of its own samples'
    times, not at noon, so that the curve ends where the run does."""
    t_s = np.asarray(t_s, float)
    day = np.floor(t_s / SECONDS_PER_DAY_s).astype(int)
    held_s = np.diff(t_s, append=t_s[-1])
    total = np.bincount(day, weights=held_s)
    has = total > 0
    mean = np.bincount(day, weights=held_s * np.asarray(values, float))[has] / total[has]
    when_s = np.bincount(day, weights=held_s * t_s)[has] / total[has]
    return when_s / SECONDS_PER_DAY_s, mean


def perigee_apogee_series(result: SimResult) -> tuple[np.ndarray, dict]:
    """(t_s, {"perigee_altitude_km", "apogee_altitude_km"}): osculating, above the equatorial
    radius, from the dense samples where the run has them, else the time series' rows."""
    from laser_station.physics.orbits import perigee_apogee_radius_m
    traj = trajectory_of(result)
    if traj is None:
        cols = result.timeseries
        return np.asarray(cols["t_s"], float), {
            k: np.asarray(cols[k], float) for k in ("perigee_altitude_km", "apogee_altitude_km")}
    r = np.stack([np.asarray(traj[k], float) for k in ("x_m", "y_m", "z_m")])
    v = np.stack([np.asarray(traj[k], float) for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    rp_m, ra_m = perigee_apogee_radius_m(r, v)
    return np.asarray(traj["t_s"], float), {
        "perigee_altitude_km": (rp_m - R_EARTH_WGS84_m) / 1e3,
        "apogee_altitude_km": (ra_m - R_EARTH_WGS84_m) / 1e3}


def figure_altitude(plt, result: SimResult):
    """Perigee and apogee altitude (osculating, above the equatorial radius), engagements
    marked, the target; from the dense samples where the run has them."""
    t_src, series = perigee_apogee_series(result)
    t_h, unit_s, t_label = time_axis(t_src, result)
    spans = [(a / unit_s, b / unit_s) for a, b in result.engagement_intervals_s]
    target_km = result.scenario["stop"]["perigee_altitude_km"]

    fig, ax = plt.subplots(figsize=(9, 5.4), constrained_layout=True)
    if result.final_t_s > 20.0 * LONG_RUN_S:
        # Over days the osculating values swing by ~20 km each orbit (J2): a light band, and
        # each day's time mean drawn over it.
        for key, colour, name in (("apogee_altitude_km", "tab:blue", "apogee"),
                                  ("perigee_altitude_km", "tab:red", "perigee")):
            ax.plot(t_h, series[key], color=colour, lw=0.5, alpha=0.3)
            ax.plot(*daily_mean(t_src, series[key]), color=colour, lw=1.6,
                    label=f"{name} (daily mean; band: osculating)")
    else:
        lw = 1.2 if unit_s == 3600.0 else 0.8
        ax.plot(t_h, series["apogee_altitude_km"], color="tab:blue", lw=lw, label="apogee")
        ax.plot(t_h, series["perigee_altitude_km"], color="tab:red", lw=lw, label="perigee")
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
                ax.plot(starts, np.interp(starts, t_h, series["perigee_altitude_km"]), ".",
                        color="tab:orange", ms=4)
    else:
        for k, (a, b) in enumerate(spans):
            ax.axvspan(a, max(b, a + 1e-4), color="tab:orange", alpha=0.5,
                       label="engagement" if k == 0 else None)
            ax.axvline(a, color="tab:orange", lw=0.8)
    ax.set_xlabel(t_label)
    ax.set_ylabel("osculating altitude above the equatorial radius (km)")
    ax.set_title(run_title(result), fontsize=10)
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", fontsize=9,
               ncols=4 if max(map(len, labels)) < 25 else 2)
    return fig


def plot_altitude(plt, result: SimResult, out_dir: Path) -> Path:
    """``altitude.png``: :func:`figure_altitude`."""
    return _save(plt, figure_altitude(plt, result), out_dir, "altitude")


def figure_elevation(plt, result: SimResult):
    """Each station's geometric elevation (dense samples if any) and tracked elevation (the
    steps), firing marked."""
    t_h, unit_s, t_label = time_axis(result.timeseries["t_s"], result)
    traj = trajectory_of(result)
    stations = station_series(result)
    fig, axes = plt.subplots(len(stations), 1, figsize=(9, 1.6 + 2.4 * len(stations)),
                             squeeze=False, sharex=True, constrained_layout=True)
    long_run = unit_s > 3600.0  # over two days the curves would fill the panel: pass peaks
    for ax, st in zip(axes[:, 0], stations):
        key = f"elevation_deg{st['suffix']}"
        if long_run:
            t_peak_s, peak_deg, fired = pass_peaks(result, st)
            ms = 3 if t_peak_s.size > 200 else 6  # a few passes: dots that show
            ax.plot(t_peak_s[~fired] / unit_s, peak_deg[~fired], ".", color="tab:gray", ms=ms,
                    label="pass peak (no firing)")
            ax.plot(t_peak_s[fired] / unit_s, peak_deg[fired], ".", color="tab:orange", ms=ms,
                    label="pass peak (fired)")
        elif traj is not None and key in traj:
            ax.plot(np.asarray(traj["t_s"], float) / unit_s, traj[key], color="tab:gray",
                    lw=0.8, label="elevation (geometry)")
        else:
            ax.plot(t_h, st["geometric"], color="tab:gray", lw=0.8,
                    label="elevation (geometry)")
        if not long_run:
            ax.plot(t_h, st["tracked"], ".", color="tab:blue", ms=2, label="tracked (steps)")
            firing = st["firing"]
            ax.plot(t_h[firing], st["tracked"][firing], ".", color="tab:orange", ms=4,
                    label="firing")
        ax.axhline(st["eps_deg"], color="k", ls="--", lw=0.8, label="epsilon (the station's)")
        ax.set_ylim(*((0, 90) if long_run else (-90, 90)))
        ax.set_yticks(np.arange(0 if long_run else -90, 91, 30))
        what = "pass peak elevation" if long_run else "elevation"
        ax.set_ylabel(f"{what} at {st['name']} (deg)\nepsilon {st['eps_deg']:g} deg")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(t_label)
    axes[0, 0].set_title(run_title(result) + f", laser on {result.laser_on_time_s:.1f} s",
                         fontsize=10)
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncols=4,
               fontsize=9)
    return fig


def pass_peaks(result: SimResult, st: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each pass of a station (the time series' rows at or above its epsilon): the time (s)
    and geometric elevation (deg) of its highest row, and whether a laser fired in it."""
    t = np.asarray(result.timeseries["t_s"], float)
    up = in_view(st["geometric"], st["eps_deg"])
    edges = np.flatnonzero(np.diff(np.concatenate(([0], up.astype(int), [0]))))
    spans = list(zip(edges[::2], edges[1::2]))
    top = np.array([a + int(np.argmax(st["geometric"][a:b])) for a, b in spans], dtype=int)
    fired = np.array([bool(st["firing"][a:b].any()) for a, b in spans], dtype=bool)
    return t[top], st["geometric"][top], fired


def plot_elevation(plt, result: SimResult, out_dir: Path) -> Path:
    """``elevation.png``: :func:`figure_elevation`."""
    return _save(plt, figure_elevation(plt, result), out_dir, "elevation")


def grid_shape(n: int) -> tuple[int, int]:
    """(rows, cols) for ``n`` panels: at most 3 columns, as few rows as that allows."""
    cols = min(3, max(1, n))
    return int(math.ceil(n / cols)), cols


#: The engagements plot shows this much time (s) before each engagement and after it.
ENGAGEMENT_MARGIN_S = 240.0


STATE_KEYS = ("x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")


def window_series(result: SimResult, st: dict, a_s: float, b_s: float) -> dict:
    """Around an engagement, from ``a_s`` to ``b_s``: the time series' rows and the dense
    samples together, in time order, each exact at its own time (``t_s``, ``elevation_deg``
    at station ``st``, ``perigee_altitude_km``); the samples are thinned in a long run, the
    rows are every step of a pass, so together they draw the pass and the firing at the finer
    of the two. And the elevation filled in where these are more than
    :data:`FILL_STEP_S` apart (``fill_t_s``, ``fill_elevation_deg``): two-body arcs from the
    earlier state (``groundtrack.filled_rows``; over a thinned year's 240 s, J2 moves the
    target under 1 km off its arc, some 0.05 deg at the ranges below epsilon). The perigee is
    not filled: a two-body arc holds it constant, where J2 swings it."""
    from laser_station.app.groundtrack import filled_rows
    from laser_station.physics.frames import EarthRotation, Site, look_angles
    cols = result.timeseries
    t = np.asarray(cols["t_s"], float)
    sel = (t >= a_s) & (t <= b_s)
    parts = [(t[sel], st["geometric"][sel], np.asarray(cols["perigee_altitude_km"])[sel],
              np.stack([np.asarray(cols[k], float)[sel] for k in STATE_KEYS]))]
    traj = trajectory_of(result)
    key = f"elevation_deg{st['suffix']}"
    if traj is not None and key in traj:
        tt, perigee = perigee_apogee_series(result)
        near = (tt >= a_s) & (tt <= b_s)
        parts.append((tt[near], np.asarray(traj[key], float)[near],
                      perigee["perigee_altitude_km"][near],
                      np.stack([np.asarray(traj[k], float)[near] for k in STATE_KEYS])))
    t_all = np.concatenate([p[0] for p in parts])
    t_all, first = np.unique(t_all, return_index=True)  # sorted; a row kept over a sample
    elevation = np.concatenate([p[1] for p in parts])[first]
    states = np.concatenate([p[3] for p in parts], axis=1)[:, first]
    out = {"t_s": t_all, "elevation_deg": elevation,
           "perigee_altitude_km": np.concatenate([p[2] for p in parts])[first],
           "fill_t_s": t_all, "fill_elevation_deg": elevation}
    if t_all.size > 1 and np.diff(t_all).max() > FILL_STEP_S:
        t_f, r_f = filled_rows(t_all, states[:3], states[3:], FILL_STEP_S)
        site = next(s for s in sites_of(result.scenario) if s["name"] == st["name"])
        look = look_angles(r_f, np.zeros_like(r_f),  # the elevation needs no velocity
                           Site.from_degrees(site["latitude_deg"], site["longitude_deg"],
                                             site["altitude_m"]),
                           EarthRotation.from_iso(result.scenario["orbit"]["epoch_utc"]), t_f)
        filled = np.degrees(np.asarray(look.elevation_rad, float))
        known = np.isin(t_f, t_all)  # the exact values where there are some
        filled[known] = np.interp(t_f[known], t_all, elevation)
        out.update(fill_t_s=t_f, fill_elevation_deg=filled)
    return out


def figure_engagements(plt, result: SimResult):
    """The first engagements (at most :data:`MAX_ENGAGEMENT_PANELS`) in a grid: elevation and
    perigee around each (:func:`window_series`), the tracked elevation at the steps, firing
    shaded; the title says "first N of M" when there are more."""
    cols = result.timeseries
    t = np.asarray(cols["t_s"], float)
    every = result.engagement_intervals_s
    spans = every[:MAX_ENGAGEMENT_PANELS]
    rows_n, cols_n = grid_shape(len(spans))
    fig, axes = plt.subplots(rows_n, cols_n, figsize=(max(8.0, 4.6 * cols_n), 1.8 + 3.4 * rows_n),
                             squeeze=False, constrained_layout=True)
    stations = station_series(result)
    _, unit_s, _ = time_axis([], result)
    unit = "days" if unit_s > 3600.0 else "h"
    margin_s = ENGAGEMENT_MARGIN_S
    twin0 = None
    for k, (a, b) in enumerate(spans):
        ax = axes.ravel()[k]
        sel = (t >= a - margin_s) & (t <= b + margin_s)
        k0 = int(np.searchsorted(t, a))
        # The station that fired at the start of this engagement (the first one if several).
        st = next((st for st in stations if k0 < len(t) and st["firing"][k0]), stations[0])
        near = window_series(result, st, a - margin_s, b + margin_s)
        ax.plot(near["fill_t_s"] - a, near["fill_elevation_deg"], color="tab:gray",
                label="elevation (geometry)")
        ax.plot(t[sel] - a, st["tracked"][sel], ".-", color="tab:blue", ms=3,
                label="tracked (steps)")
        ax.axhline(st["eps_deg"], color="k", ls="--", lw=0.8, label="epsilon")
        ax.axvspan(0.0, b - a, color="tab:orange", alpha=0.4, label="firing")
        for c, d in every:  # another engagement (another station's) moving the same perigee
            if (c, d) != (a, b) and d >= a - margin_s and c <= b + margin_s:
                ax.axvspan(max(c, a - margin_s) - a, min(d, b + margin_s) - a, color="tab:orange",
                           alpha=0.15, hatch="//", label="another engagement")
        ax.set_xlabel("time from engagement start (s)")
        ax.set_ylabel(f"elevation at {st['name']} (deg)")
        ax.set_ylim(-10, 90)
        ax2 = ax.twinx()
        twin0 = ax2 if k == 0 else twin0
        ax2.plot(near["t_s"] - a, near["perigee_altitude_km"], color="tab:red",
                 label="perigee altitude (osculating)")
        ax2.set_ylabel("perigee altitude (km)", color="tab:red")
        ax2.ticklabel_format(useOffset=False, axis="y")
        ax.set_title(f"{k + 1}: {b - a:.1f} s at {st['name']}, "
                     f"start {a / unit_s:.3f} {unit} after the epoch", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(spans):]:
        ax.set_visible(False)
    if len(every) > len(spans):  # the outcome line of the title counts them otherwise
        fig.suptitle(f"{run_title(result)}\nfirst {len(spans)} of {len(every)} engagements",
                     fontsize=10)
    else:
        fig.suptitle(run_title(result), fontsize=10)
    seen = {}  # each label once, from whichever panel has it ("another engagement": some)
    for ax in [*axes.ravel()[:len(spans)], twin0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen), loc="outside lower center", ncols=3, fontsize=9)
    return fig


def plot_engagements(plt, result: SimResult, out_dir: Path) -> Path:
    """``engagements.png``: :func:`figure_engagements`."""
    return _save(plt, figure_engagements(plt, result), out_dir, "engagements")


def figure_stations(plt, result: SimResult):
    """Per station, passes and engagements, and the laser's delta-v.

    From the summary's ``stations`` mapping ({name: {passes, engagements, laser_on_time_s,
    delta_v_laser_m_s}}, ``result.stations``).
    """
    names = list(result.stations)
    fig_of = [result.stations[n] for n in names]
    x = np.arange(len(names))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(max(9.0, 4.0 + 2.4 * len(names)), 5.0),
                                   constrained_layout=True)
    w = 0.38
    bars = ax1.bar(x - w / 2, [f["passes"] for f in fig_of], w, color="tab:gray",
                   label="passes (above epsilon)")
    ax1.bar_label(bars, fontsize=9)
    bars = ax1.bar(x + w / 2, [f["engagements"] for f in fig_of], w, color="tab:orange",
                   label="engagements")
    ax1.bar_label(bars, fontsize=9)
    ax1.set_ylabel("count (passes, engagements)")
    ax1.yaxis.get_major_locator().set_params(integer=True)
    ax1.set_title("passes and engagements")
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
        ax.set_xlim(-0.7, len(names) - 0.3)  # one station: bars of a usual width, not the panel's
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(run_title(result), fontsize=10)
    fig.legend(*ax1.get_legend_handles_labels(), loc="outside lower center", ncols=2,
               fontsize=9)
    return fig


def plot_stations(plt, result: SimResult, out_dir: Path) -> Path:
    """``stations.png``: :func:`figure_stations`."""
    return _save(plt, figure_stations(plt, result), out_dir, "stations")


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
    for st in station_series(result):
        force = np.asarray(cols[f"laser_force_N{st['suffix']}"])
        out.append({"name": st["name"],
                    "pass_starts_s": t[_rising_edges(in_view(st["geometric"], st["eps_deg"]))],
                    "engagement_starts_s": t[_rising_edges(st["firing"])],
                    "delta_v_m_s": np.cumsum(force * dt / mass_kg)})
    return out


def figure_campaign(plt, result: SimResult):
    """A run over a day: passes and engagements per day (every station's), each station's
    cumulative laser delta-v, and the perigee, against days (``campaign_series``)."""
    cols = result.timeseries
    t_s = np.asarray(cols["t_s"], float)
    days = max(1, int(math.ceil(result.final_t_s / SECONDS_PER_DAY_s)))
    per = campaign_series(result)

    def per_day(key):
        starts = np.concatenate([p[key] for p in per])
        return np.bincount(np.floor(starts / SECONDS_PER_DAY_s).astype(int), minlength=days)[:days]

    passes, engaged = per_day("pass_starts_s"), per_day("engagement_starts_s")
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(10, 10), sharex=True,
                                        constrained_layout=True)
    x = np.arange(days)
    w = 0.42 if days <= 60 else 1.0
    if days <= 60:
        ax1.bar(x - w / 2, passes, w, color="tab:gray", label="passes (above epsilon)")
        ax1.bar(x + w / 2, engaged, w, color="tab:orange", label="engagements")
    else:  # a bar per day side by side is unreadable (and a patch per day cost a second a
        # year): engagements one filled staircase, passes its outline over it, so that a day
        # with as many engagements as passes still shows both
        edges = np.arange(days + 1) - 0.5
        ax1.stairs(engaged, edges, fill=True, color="tab:orange", label="engagements")
        ax1.stairs(passes, edges, color="0.25", lw=0.9, label="passes (above epsilon)")
    ax1.set_xlim(-0.6, days - 0.4)
    ax1.xaxis.get_major_locator().set_params(integer=True)
    ax1.set_ylabel("count per day (by start)")
    ax1.yaxis.get_major_locator().set_params(integer=True)
    ax1.set_title(f"{result.passes} passes, {result.engagements} engagements in "
                  f"{result.final_t_s / SECONDS_PER_DAY_s:.1f} days", fontsize=10)
    ax1.margins(y=0.25)  # room for the legend above the counts
    ax1.legend(loc="upper right", fontsize=8, ncols=2)
    ax1.grid(axis="y", alpha=0.3)
    t_d = t_s / SECONDS_PER_DAY_s
    scale, unit = (1.0, "m/s") if result.delta_v_laser_m_s >= 1.0 else (1e3, "mm/s")
    for p in per:
        ax2.plot(t_d, p["delta_v_m_s"] * scale, lw=1.4, drawstyle="steps-post",
                 label=f"{p['name']}: {p['delta_v_m_s'][-1] * scale:.4g} {unit}")
    ax2.set_ylabel(f"cumulative laser delta-v ({unit})")
    ax2.set_title(f"laser delta-v per station (total {result.delta_v_laser_m_s * scale:.4g} "
                  f"{unit})", fontsize=10)
    ax2.legend(loc="upper left", fontsize=8)
    ax2.grid(alpha=0.3)
    t_src, series = perigee_apogee_series(result)
    perigee_km = series["perigee_altitude_km"]
    ax3.plot(t_src / SECONDS_PER_DAY_s, perigee_km, color="tab:red", lw=0.5, alpha=0.3,
             label="perigee (osculating)")
    ax3.plot(*daily_mean(t_src, perigee_km), color="tab:red", lw=1.6,
             label="perigee (daily mean)")
    target_km = result.scenario["stop"]["perigee_altitude_km"]
    ax3.axhline(target_km, color="k", ls="--", lw=0.8, label=f"target {target_km:g} km")
    ax3.set_ylabel("osculating perigee altitude (km)")
    ax3.set_xlabel("time since epoch (days)")
    ax3.legend(loc="best", fontsize=8)
    ax3.grid(alpha=0.3)
    fig.suptitle(run_title(result), fontsize=10)
    return fig


def plot_campaign(plt, result: SimResult, out_dir: Path) -> Path:
    """``campaign.png``: :func:`figure_campaign`."""
    return _save(plt, figure_campaign(plt, result), out_dir, "campaign")


def figure_beam(plt, result: SimResult):
    """A pulsed laser: fluence with the ablation threshold and optimum, Cm, and the target's
    temperature with the melting point, each against the time since the start of its track
    (every panel in the same unit; the legend gives each track's start since the epoch)."""
    from laser_station.physics import ablation
    cols, sc = result.timeseries, result.scenario
    la = sc["laser"]
    regime = ablation.aluminium_regime(la["wavelength_m"], la["pulse_duration_s"])
    melt = ablation.material(sc["debris"]["material"]).melting_temperature_K
    t_s = np.asarray(cols["t_s"])
    fig, axes = plt.subplots(3, 1, figsize=(9, 9.5), sharex=True, constrained_layout=True)
    shown = 0
    for st in station_series(result):
        sfx = st["suffix"]
        if f"temperature_K{sfx}" not in cols:
            continue
        fire = np.asarray(cols[f"firing{sfx}"]).astype(bool)
        phi = np.asarray(cols[f"fluence_J_m2{sfx}"]) / 1e4
        cm = np.asarray(cols[f"coupling_N_per_W{sfx}"]) * 1e6
        temp = np.asarray(cols[f"temperature_K{sfx}"])
        tracked = np.isfinite(phi)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], tracked.astype(int), [0]))))
        for a, b in zip(edges[::2], edges[1::2]):
            x = t_s[a:b] - t_s[a]
            text = (f"{st['name']}, track from {t_s[a] / 3600.0:.2f} h after the epoch"
                    if shown < 8 else None)
            line, = axes[0].plot(x, phi[a:b], lw=1.0, label=text)
            on = fire[a:b]
            axes[0].plot(x[on], phi[a:b][on], ".", ms=3, color=line.get_color())
            axes[1].plot(x, cm[a:b], lw=1.0, color=line.get_color())
            axes[1].plot(x[on], cm[a:b][on], ".", ms=3, color=line.get_color())
            axes[2].plot(x, temp[a:b], lw=1.0, color=line.get_color())
            shown += 1
    axes[0].axhline(regime.threshold_fluence_J_m2 / 1e4, color="k", ls="--", lw=0.8,
                    label="ablation threshold")
    axes[0].axhline(regime.optimum_fluence_J_m2 / 1e4, color="tab:green", ls=":", lw=0.8,
                    label="optimum")
    axes[0].set_ylabel("fluence on target (J/cm²)")
    axes[1].set_ylabel("Cm (N/MW)")
    axes[2].axhline(melt, color="tab:red", ls="--", lw=0.8, label=f"melting {melt:.0f} K")
    axes[2].set_ylabel("target temperature (K)")
    axes[2].set_xlabel("time since the start of each track (s); dots: firing")
    peak = result.peak_temperature_K
    axes[0].set_title(f"pulsed laser: peak target temperature {peak:.0f} K"
                      + (f"; first 8 of {shown} tracks named" if shown > 8 else ""),
                      fontsize=10)
    for ax in (axes[0], axes[2]):
        ax.legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(run_title(result), fontsize=10)
    return fig


def plot_beam(plt, result: SimResult, out_dir: Path) -> Path:
    """``beam.png``: :func:`figure_beam`."""
    return _save(plt, figure_beam(plt, result), out_dir, "beam")


def plot_groundtrack(plt, result: SimResult, out_dir: Path) -> Path:
    """``groundtrack.png``: :func:`laser_station.app.groundtrack.figure_groundtrack`."""
    from laser_station.app.groundtrack import figure_groundtrack
    return _save(plt, figure_groundtrack(plt, result), out_dir, "groundtrack")


#: The plots by name (``NAME.png``), as :func:`laser_station.app.output.plot_jobs` names them.
PLOTTERS = {"altitude": plot_altitude, "elevation": plot_elevation,
            "engagements": plot_engagements, "groundtrack": plot_groundtrack,
            "stations": plot_stations, "beam": plot_beam, "campaign": plot_campaign}
