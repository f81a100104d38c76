"""The plots of a study: ``sweep.png`` (a varied key or two) and ``montecarlo.png``.

Every axis names its key with the unit the scenario schema gives it
(``scenario.schema.schema_rows``), count figures (engagements, passes) get integer ticks, and a
figure whose spread over the runs is below its noise floor (:data:`NOISE_FLOOR`) is said in a
note, not plotted: a de-orbited run stops at the target perigee, so its "final perigee
altitude" is the stop altitude in every run, to within the event location's precision.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from laser_station.app.files import save_figure
from laser_station.studies import PLOT_FIGURES, figure_array, numeric

#: Figures that count things: integer ticks on their axes.
COUNT_FIGURES = frozenset({"engagements", "passes"})
#: Below this spread over the runs (in the figure's unit) a figure is numerical noise, not a
#: result: 1 m of final perigee (the stop event is located to ~1e-6 of a 60 s step, ~ mm of
#: altitude), 1 s of de-orbit time, 1 micrometre/s of laser delta-v (1e-9 of the default
#: run's 1 m/s, the integrator's relative tolerance).
NOISE_FLOOR = {"final_perigee_altitude_km": 1e-3, "deorbit_time_h": 1.0 / 3600.0,
               "delta_v_laser_m_s": 1e-6}
#: What each distribution's two parameters are (``--vary KEY=DIST:A:B``).
PARAM_NAMES = {"normal": ("mean", "sd"), "uniform": ("low", "high"),
               "lognormal": ("mu of ln x", "sigma of ln x")}
#: The unit of each figure with a noise floor (the suffix of its name).
FLOOR_UNIT = {"final_perigee_altitude_km": "km", "deorbit_time_h": "h",
              "delta_v_laser_m_s": "m/s"}


def key_label(key: str) -> str:
    """``key (unit)`` from the scenario schema; ``key (-)`` for a key without a unit."""
    from laser_station.scenario.schema import schema_rows
    units = {k: u for k, _, u, _, _ in schema_rows()}
    return f"{key} ({units.get(key) or '-'})"


def figure_label(name: str, label: str) -> str:
    """A figure's axis label with its unit (counts say so)."""
    return f"{label} (count)" if name in COUNT_FIGURES else label


def noise_note(name: str, label: str, y) -> str | None:
    """The note that replaces a panel whose finite values spread less than the noise floor
    (None: plot it)."""
    ok = np.asarray(y, float)
    ok = ok[np.isfinite(ok)]
    floor = NOISE_FLOOR.get(name)
    if floor is None or ok.size < 2 or np.ptp(ok) >= floor:
        return None
    unit = FLOOR_UNIT[name]
    return (f"{label}:\n{np.median(ok):.6g} {unit} in every run\n(spread {np.ptp(ok):.2g} "
            f"{unit}, below the noise floor {floor:.3g} {unit}:\nnot a result, not plotted)")


def _math_multiplier(ax) -> None:
    """A numeric axis's common factor as x10^n (matplotlib writes "1e-5" at its end, easy
    to read as a tick)."""
    for axis in (ax.xaxis, ax.yaxis):
        fmt = axis.get_major_formatter()
        if hasattr(fmt, "set_useMathText"):
            fmt.set_useMathText(True)


def _note(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def figure_sweep(plt, axes, runs, outcomes, title: str = ""):
    """One varied key: a line plot per figure; two: heat maps of the de-orbit time and the
    laser delta-v; None for more (the table has them)."""
    if len(axes) not in (1, 2):
        return None
    if len(axes) == 1:
        ax0 = axes[0]
        x = numeric(ax0.values)
        fig, panels = plt.subplots(2, 2, figsize=(10, 7.5), constrained_layout=True)
        for ax, (name, label) in zip(panels.ravel(), PLOT_FIGURES):
            y = figure_array(outcomes, name)
            note = noise_note(name, label, y)
            if note:
                _note(ax, note)
                continue
            pos = x if x is not None else np.arange(len(ax0.values))
            ax.plot(pos, y, "o-", color="tab:blue")
            bad = ~np.isfinite(y)
            if bad.any():
                ax.plot(pos[bad], np.zeros(bad.sum()), "x", color="tab:red",
                        transform=ax.get_xaxis_transform(), label="no value (not de-orbited "
                        "or failed)")
                ax.legend(fontsize=8)
            if x is None:
                ax.set_xticks(pos, ax0.values, rotation=30)
            ax.set_xlabel(key_label(ax0.key))
            ax.set_ylabel(figure_label(name, label))
            if name in COUNT_FIGURES:
                ax.yaxis.get_major_locator().set_params(integer=True)
            ax.ticklabel_format(useOffset=False, axis="y")
            _math_multiplier(ax)
            ax.grid(alpha=0.3)
    else:
        a, b = axes
        fig, panels = plt.subplots(1, 2, figsize=(12, 5.4), constrained_layout=True)
        for ax, (name, label) in zip(panels, (PLOT_FIGURES[0], PLOT_FIGURES[2])):
            z = figure_array(outcomes, name).reshape(len(a.values), len(b.values))
            im = ax.imshow(np.ma.masked_invalid(z), origin="lower", aspect="auto",
                           cmap="viridis")
            ax.set_xticks(range(len(b.values)), b.values, rotation=30)
            ax.set_yticks(range(len(a.values)), a.values)
            ax.set_xlabel(key_label(b.key))
            ax.set_ylabel(key_label(a.key))
            for i in range(z.shape[0]):
                for j in range(z.shape[1]):
                    text = "-" if not np.isfinite(z[i, j]) else f"{z[i, j]:.3g}"
                    light = np.isfinite(z[i, j]) and im.norm(z[i, j]) > 0.6
                    ax.text(j, i, text, ha="center", va="center",
                            fontsize=9 if z.size <= 36 else 7, color="k" if light else "w")
            fig.colorbar(im, ax=ax, label=label)
            ax.set_title(f"{label}; '-': none (not de-orbited or failed)", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def plot_sweep(path: Path, axes, runs, outcomes, title: str = "") -> Path | None:
    """Write ``path`` from :func:`figure_sweep` (None if it draws nothing)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = figure_sweep(plt, axes, runs, outcomes, title)
    if fig is None:
        return None
    save_figure(fig, path)
    plt.close(fig)
    return Path(path)


def figure_montecarlo(plt, dists, runs, outcomes, title: str = ""):
    """Histograms of the sampled values and of the figures, with the 5/50/95th percentiles;
    a note for a figure that is numerical noise (:func:`noise_note`)."""
    panels = [(d.key, np.array([r[d.key] for r in runs]), key_label(d.key)) for d in dists]
    drawn_from = {d.key: f"drawn: {d.kind}, " + ", ".join(
        f"{what} {v:g}" for what, v in zip(PARAM_NAMES[d.kind], d.params)) for d in dists}
    panels += [(name, figure_array(outcomes, name), figure_label(name, label))
               for name, label in PLOT_FIGURES]
    cols = 3
    rows_n = math.ceil(len(panels) / cols)
    fig, axs = plt.subplots(rows_n, cols, figsize=(4.2 * cols, 0.8 + 3.4 * rows_n),
                            squeeze=False, constrained_layout=True)
    for ax, (name, x, label) in zip(axs.ravel(), panels):
        note = noise_note(name, label, x)
        if note:
            _note(ax, note)
            continue
        ok = x[np.isfinite(x)]
        if ok.size:
            whole = np.all(ok == np.round(ok)) and np.ptp(ok) <= 60
            bins = (np.arange(ok.min() - 0.5, ok.max() + 1.5) if whole
                    else min(40, max(5, int(math.sqrt(ok.size)) * 2)))  # a count: a bar each
            ax.hist(ok, bins=bins, color="tab:blue", alpha=0.8)
            for q, ls in zip(np.percentile(ok, [5, 50, 95]), (":", "-", ":")):
                ax.axvline(q, color="k", ls=ls, lw=0.9)
        missing = x.size - ok.size
        ax.set_xlabel(label, fontsize=9)
        heading = [drawn_from[name]] if name in drawn_from else []
        if missing:
            heading.append(f"{missing} of {x.size} without a value")
        if heading:
            ax.set_title("; ".join(heading), fontsize=9)
        ax.set_ylabel("runs (count)")
        ax.yaxis.get_major_locator().set_params(integer=True)
        if name in COUNT_FIGURES:
            ax.xaxis.get_major_locator().set_params(integer=True)
        _math_multiplier(ax)
        ax.grid(alpha=0.3)
    for ax in axs.ravel()[len(panels):]:
        ax.set_visible(False)
    fig.suptitle((title + "\n" if title else "") + "lines: 5th, 50th, 95th percentile",
                 fontsize=10)
    return fig


def plot_montecarlo(path: Path, dists, runs, outcomes, title: str = "") -> Path:
    """Write ``path`` from :func:`figure_montecarlo`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = figure_montecarlo(plt, dists, runs, outcomes, title)
    save_figure(fig, path)
    plt.close(fig)
    return Path(path)


def study_title(scenario_path, command: str, keys, n_runs: int, overrides=(),
                name: str | None = None) -> str:
    """What a study ran: the scenario's name (``name``: its ``output.name``; without one its
    file's stem), the varied keys with units, the run count, and the ``--set`` overrides."""
    name = name or Path(scenario_path).stem
    varied = ", ".join(key_label(k) for k in keys)
    text = f"{command} of scenario '{name}' over {varied}: {n_runs} runs"
    if overrides:
        text += f"\nwith {', '.join(overrides)}"
    return text
