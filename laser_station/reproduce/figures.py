"""The report's PNG figures (matplotlib, Agg), drawn from the computed results only."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from laser_station.physics.constants import SECONDS_PER_DAY_s
from laser_station.reproduce.formatting import fmt, fmt_g


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out_dir: Path, name: str) -> str:
    fig.tight_layout()
    fig.savefig(Path(out_dir) / name, dpi=110)
    _plt().close(fig)
    return name


def _units(R):
    u = R["inputs"]["units"]
    return u["TU_s"], u["LU_km"] * 1e3, u["earth_radius_km"] * 1e3


def _tu_label(R) -> str:
    return f"t (TU, 1 TU = {fmt(R['inputs']['units']['TU_s'], 2)} s)"


def plot_fig_3_4(R: dict, out_dir: Path) -> str:
    d, b = R["fig_3_4"], R["inputs"]["baseline"]
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    dr = d["dr_km"]
    ax.plot(dr, d["thesis"]["single_impulse_time_s"], "o--", color="C0",
            label="thesis algorithm: single impulse")
    ax.plot(dr, d["thesis"]["quasi_circular_time_s"], "s--", color="C1",
            label="thesis algorithm: quasi-circular")
    ax.plot(dr, d["physical"]["single_impulse_time_s"], "o-", color="C0", mfc="none",
            label="physical: single impulse (correct G)")
    ax.plot(dr, d["physical"]["quasi_circular_time_s"], "s-", color="C1", mfc="none",
            label="physical: quasi-circular (correct G)")
    ax.plot(dr, d["physical"]["numerical_perigee_time_s"], "^:", color="C2",
            label="physical: numerical thrust, perigee reaches r0 - dr")
    ax.plot(dr, d["physical"]["numerical_semi_major_axis_time_s"], "v:", color="C3",
            label="physical: numerical thrust, a reaches r0 - dr")
    ax.set_xlabel("delta r (km)")
    ax.set_ylabel("firing time (s)")
    ax.set_title(f"Fig 3.4: {fmt_g(b['MASS_kg'])} kg sphere, Cm = {fmt_g(b['COUPLING_dyne_W'])} "
                 f"dyne/W, from {fmt_g(b['START_RADIUS_m'] / 1e3)} km")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out_dir, "fig_3_4.png")


def plot_fig_3_5_3_6(R: dict, out_dir: Path) -> list[str]:
    plt = _plt()
    tu, lu, re = _units(R)
    target = R["inputs"]["baseline"]["PHYSICAL_TARGET_PERIGEE_RADIUS_m"]
    names = []
    for key in ("fig_3_5", "fig_3_6"):
        sec = R["fig_3_5_3_6"][key]
        title = (f"{key.replace('fig_', 'Fig ').replace('_', '.')}: "
                 + (f"circular {fmt_g(sec['rp0_m'] / 1e3)} km" if sec["e0"] == 0.0 else
                    f"e = {fmt_g(sec['e0'])}, perigee {fmt_g(sec['rp0_m'] / 1e3)} km"))
        t = np.asarray(sec["t_s"]) / tu
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
        for row in sec["rows"]:
            c = f"C{row['cm_dyne_W']}"
            lab = f"Cm = {row['cm_dyne_W']}"
            axes[0].plot(t, np.asarray(row["thesis_r_m"], float) / lu, color=c, label=lab)
            axes[1].plot(t, np.asarray(row["physical_r_m"], float) / lu, color=c, label=lab)
        for ax, name in zip(axes, ("thesis algorithm", "physical (two-body, correct G)")):
            ax.axhline(target / lu, color="k", lw=0.8, ls="--")
            ax.axhline(re / lu, color="0.5", lw=0.8, ls=":")
            ax.set_xlabel(_tu_label(R))
            ax.set_title(f"{title}: {name}", fontsize=10)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(f"radial distance (LU, 1 LU = {fmt(lu / 1e3)} km)")
        axes[0].legend(fontsize=8, title="dyne/W")
        names.append(_save(fig, out_dir, f"{key}.png"))
    return names


def plot_fig_3_7(R: dict, out_dir: Path) -> str:
    d = R["fig_3_7"]
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cm = [r["cm_dyne_W"] for r in d["rows"]]

    def col(k):
        return np.array([np.nan if r[k] is None else r[k] for r in d["rows"]], float)
    ax.plot(cm, col("thesis_sphere_r_end_LU"), "o--", color="C0", label="thesis: sphere")
    ax.plot(cm, col("thesis_cube_r_end_LU"), "s--", color="C1", label="thesis: cube")
    ax.plot(cm, col("physical_sphere_r_end_LU"), "o-", color="C0", mfc="none",
            label="physical: sphere")
    ax.plot(cm, col("physical_cube_r_end_LU"), "s-", color="C1", mfc="none",
            label="physical: cube")
    ax.axhline(d["earth_radius_LU"], color="0.5", ls=":", lw=0.8,
               label="Earth's equatorial radius (integration stops)")
    h = fmt_g(d["duration_h"])
    ax.set_xlabel("Cm (dyne/W)")
    ax.set_ylabel(f"radial distance after {h} h (LU)")
    ax.set_title(f"Fig 3.7: equivalent sphere (R = "
                 f"{fmt_g(R['inputs']['baseline']['RADIUS_m'] * 100)} cm) and cube "
                 f"(s = {fmt(d['cube_side_cm'], 2)} cm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out_dir, "fig_3_7.png")


def _edges(c):
    c = np.asarray(c, float)
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def plot_fig_4_1(R: dict, out_dir: Path) -> list[str]:
    d = R["fig_4_1"]
    plt = _plt()
    names = []
    th = np.asarray(d["theta_deg"])
    ph = np.asarray(d["phi_deg"])
    n = len(d["cm_dyne_W"])
    cols = min(n, 3)
    rows = -(-n // cols)
    eps = fmt_g(R["inputs"]["baseline"]["MIN_ELEVATION_deg"])
    for key, label in (("thesis_time_TU", "thesis algorithm"),
                       ("physical_time_TU", "physical simulation")):
        grid = np.asarray(d[key], float)
        fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.5 * rows), squeeze=False)
        for k, ax in enumerate(axes.flat):
            if k >= n:
                ax.set_visible(False)
                continue
            im = ax.pcolormesh(_edges(ph), _edges(th), grid[k], shading="flat", cmap="viridis")
            ax.set_title(f"Cm = {d['cm_dyne_W'][k]} dyne/W", fontsize=10)
            ax.set_xlabel("phi (deg, longitude)")
            ax.set_ylabel("theta (deg, colatitude)")
            fig.colorbar(im, ax=ax, label="total de-orbit time (TU)")
        fig.suptitle(f"Fig 4.1, {label}: total de-orbit time over the station angles, "
                     f"epsilon = {eps} deg")
        names.append(_save(fig, out_dir, f"fig_4_1_{key.split('_')[0]}.png"))
    return names


def plot_histories(R: dict, key: str, param: str, unit: str, out_dir: Path,
                   figs: dict) -> list[str]:
    """Fig 4.2-4.7: perigee radius, semi-major axis, eccentricity against time."""
    rows = R[key]["rows"]
    plt = _plt()
    tu, lu, _ = _units(R)
    target = R["inputs"]["baseline"]["PHYSICAL_TARGET_PERIGEE_RADIUS_m"]
    names = []
    for qty, ylabel, scale, fig_no in (("rp_m", "perigee radius r_p (LU)", lu, figs["rp"]),
                                       ("a_m", "semi-major axis a (LU)", lu, figs["a"]),
                                       ("e", "eccentricity", 1.0, figs["e"])):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=(qty != "e"))
        for k, row in enumerate(rows):
            for ax, side in zip(axes, ("thesis", "physical")):
                ser = row[side].get("series")
                if not ser or not ser.get("t_s"):
                    continue
                t = np.asarray(ser["t_s"]) / tu
                ax.plot(np.maximum(t, 1e-2), np.asarray(ser[qty]) / scale, color=f"C{k}",
                        marker="." if side == "thesis" else None, ms=4,
                        label=f"{unit.split()[0]} = {row[param]}")
        for ax, side in zip(axes, ("thesis algorithm", "physical simulation")):
            ax.set_xscale("log")
            ax.set_xlabel(_tu_label(R))
            ax.set_title(f"Fig {fig_no}, {side}", fontsize=10)
            ax.grid(alpha=0.3, which="both")
            if qty == "rp_m":
                ax.axhline(target / lu, color="k", ls="--", lw=0.8)
        axes[0].set_ylabel(ylabel)
        axes[0].legend(fontsize=8, title=unit)
        names.append(_save(fig, out_dir, f"fig_{fig_no.replace('.', '_')}.png"))
    return names


def plot_fig_4_8(R: dict, out_dir: Path) -> str:
    d = R["fig_4_8"]
    plt = _plt()
    target = R["inputs"]["baseline"]["PHYSICAL_TARGET_PERIGEE_RADIUS_m"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for k, row in enumerate(d["rows"]):
        for ax, side in zip(axes, ("thesis", "physical")):
            ser = row[side].get("series")
            if not ser or not ser.get("t_s"):
                continue
            t = np.asarray(ser["t_s"]) / SECONDS_PER_DAY_s
            ax.plot(np.maximum(t, 1e-3), np.asarray(ser["rp_m"]) / 1e3, color=f"C{k}",
                    label=f"Cm = {row['cm_dyne_W']}")
    for ax, side in zip(axes, ("thesis algorithm", "physical simulation")):
        ax.set_xscale("log")
        ax.set_xlabel("t (days)")
        ax.axhline(target / 1e3, color="k", ls="--", lw=0.8)
        ax.set_title(f"Fig 4.8, {side}: {fmt_g(d['mass_kg'])} kg, R = {fmt_g(d['radius_cm'])} "
                     f"cm, from {fmt_g(d['altitude_km'])} km", fontsize=10)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("perigee radius r_p (km)")
    axes[0].legend(fontsize=8, title="dyne/W")
    return _save(fig, out_dir, "fig_4_8.png")


def plot_drag_only(R: dict, out_dir: Path) -> str:
    d, b = R["drag_only"], R["inputs"]["baseline"]
    pub = R["derived"]["drag_only"]["published_rows"]
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    labels, vals, colors = [], [], []
    for r in d["numerical"]:
        labels.append(r["variant"].replace("engine ", "numerical ").replace(", ", ",\n", 1))
        vals.append(np.nan if r["deorbit_time_h"] is None else r["deorbit_time_h"])
        colors.append("C2")
    for a in d["analytic"]:
        labels.append(a["variant"].replace(", ", ",\n", 1))
        vals.append(a["time_h"])
        colors.append("C0")
    labels.append("thesis algorithm")
    vals.append(d["thesis_algorithm_h"])
    colors.append("C1")
    for k, name in (("tables", "tables"), ("text_days", "text, days"),
                    ("text_hours", "text, hours")):
        labels.append(f"published: {name}")
        vals.append(pub[k]["h"])
        colors.append("C3")
    y = np.arange(len(vals))
    ax.barh(y, vals, color=colors)
    ax.set_yticks(y, labels, fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel(f"drag-only time from {fmt_g(b['DENSITY0_ALTITUDE_km'])} km to a "
                  f"{fmt_g(b['TARGET_PERIGEE_ALTITUDE_km'])} km perigee (hours)")
    ax.set_title(f"Drag-only lifetime, {fmt_g(b['MASS_kg'])} kg sphere, R = "
                 f"{fmt_g(b['RADIUS_m'] * 100)} cm")
    ax.grid(alpha=0.3, axis="x", which="both")
    ax.invert_yaxis()
    return _save(fig, out_dir, "drag_only.png")


def write_figures(R: dict, out_dir: Path) -> list[str]:
    """Every PNG of the report into ``out_dir``; returns the file names."""
    names = [plot_fig_3_4(R, out_dir)]
    if not R["quick"]:
        names += plot_fig_3_5_3_6(R, out_dir)
        names.append(plot_fig_3_7(R, out_dir))
        names += plot_fig_4_1(R, out_dir)
        names += plot_histories(R, "table_4_2", "cm_dyne_W", "Cm (dyne/W)", out_dir,
                                {"rp": "4.2", "a": "4.4", "e": "4.6"})
        names += plot_histories(R, "table_4_3", "tau_ns", "tau (ns)", out_dir,
                                {"rp": "4.3", "a": "4.5", "e": "4.7"})
        names.append(plot_fig_4_8(R, out_dir))
    names.append(plot_drag_only(R, out_dir))
    return names
