"""``laser-station budget``: the pulsed laser's link budget, from the hardware to the target.

For one geometry (slant range and elevation), or along the scenario's first pass over a
station, with the scenario's ``laser.*`` hardware keys (``laser.model: pulsed``'s keys; they are
used here whatever ``laser.model`` says) and the debris' size, mass and material: spot
diameter, transmission, fluence, the fraction of the pulse the target intercepts, Cm, impulse
and delta-v per pulse and per engagement, heat per pulse, and the firing time to melting. The
impulse is the one the lockstep applies, ``J = Cm (E_int / A_proj) G k``
(``pulsed.PulsedLaser.impulse_N_s``): for a sphere ``(2/3) pi R^2`` of fluence along the line
of sight, not ``pi R^2``. The equations and their sources are in ``docs/laser_model.md``
(``physics/beam.py``, ``physics/ablation.py``, ``physics/pulsed.py``); this module only reads
the scenario and tabulates.
"""

from __future__ import annotations

import math

import numpy as np

from laser_station.physics import ablation, fast
from laser_station.physics.beam import require_in_range
from laser_station.physics.pulsed import AMBIENT_TEMPERATURE_K
from laser_station.scenario import Scenario, ScenarioError
from laser_station.sim import assembly

#: The keys ``--json`` always prints (pinned).
PINNED = ("spot_diameter_m", "transmission", "fluence_J_m2", "coupling_N_per_W",
          "impulse_per_pulse_N_s", "delta_v_per_pulse_m_s")


def regime_of(s: Scenario) -> ablation.AblationRegime:
    """The ablation fit of the debris material (``debris.material``; aluminium is the one
    known) at the laser's wavelength and pulse duration (``ablation.aluminium_regime``)."""
    ablation.material(s.debris.material)
    return ablation.aluminium_regime(s.laser.wavelength_m, s.laser.pulse_duration_s)


def at(s: Scenario, range_m: float, elevation_rad: float, los_eci=None) -> dict:
    """The budget at one slant range (m) and elevation (rad) of the line of sight.

    The pulse is ``assembly.pulsed_laser(s).at`` and its impulse
    ``PulsedLaser.impulse_N_s`` (what the lockstep's pulsed laser applies at that geometry);
    the firing time to melting starts from ``pulsed.AMBIENT_TEMPERATURE_K``, which is also the
    radiative sink.

    Parameters
    ----------
    s : Scenario
    range_m : float, m
    elevation_rad : float, rad
    los_eci : (3,) array_like or None
        The line of sight, station to target, eci (any length). Needed for a plate (its
        impulse depends on the beam's direction against ``debris.plate_normal_eci``); a sphere's
        or a cube's impulse is the same along any line of sight.

    Returns
    -------
    dict
        SI values, keys named with their units (PINNED among them). ``impulse_per_pulse_N_s``
        is ``|J|``, ``impulse_along_los_N_s`` is ``J . k`` (equal for a sphere and a cube,
        whose impulse is along the line of sight); the delta-v and the mean force are of
        ``|J|``.

    Raises
    ------
    ScenarioError
        A plate without ``los_eci``.
    """
    require_in_range("range_m", range_m, 0.0, 1.0e9, "m", low_open=True)
    require_in_range("elevation_rad", elevation_rad, 0.0, 0.5 * math.pi, "rad")
    la, d = s.laser, s.debris
    mat = ablation.material(d.material)
    laser = assembly.pulsed_laser(s)
    regime = laser.regime
    fig = laser.at(range_m, elevation_rad)
    G = assembly.area_matrix_m2(s)
    if los_eci is None:
        if not np.array_equal(G, G[0, 0] * np.eye(3)):
            raise ScenarioError(
                f"debris.shape = {d.shape!r}: its impulse depends on the line of sight's "
                "direction, which a range and an elevation do not fix; omit --range-km and "
                "--elevation-deg (the budget along the first pass)")
        k = np.array([0.0, 0.0, 1.0])  # G = g I: any direction stands for the line of sight
    else:
        k = np.asarray(los_eci, dtype=float) / np.linalg.norm(los_eci)
    j_vec = laser.impulse_N_s(fig, G, k)
    impulse = float(np.linalg.norm(j_vec))
    melt_s = ablation.firing_time_limit_s(laser.heating_power_W(fig), d.mass_kg,
                                          assembly.radiating_area_m2(s), AMBIENT_TEMPERATURE_K,
                                          mat, environment_temperature_K=AMBIENT_TEMPERATURE_K)
    per_engagement = la.repetition_rate_Hz * la.max_engagement_s
    return {
        "range_m": float(range_m), "elevation_deg": math.degrees(elevation_rad),
        "spot_diameter_m": fig.spot_diameter_m, "transmission": fig.transmission,
        "fluence_J_m2": fig.fluence_J_m2, "threshold_fluence_J_m2": regime.threshold_fluence_J_m2,
        "optimum_fluence_J_m2": regime.optimum_fluence_J_m2,
        "intercepted_fraction": fig.intercepted_energy_J / la.pulse_energy_J,
        "coupling_N_per_W": fig.coupling_N_s_J, "impulse_per_pulse_N_s": impulse,
        "impulse_along_los_N_s": float(j_vec @ k),
        "delta_v_per_pulse_m_s": impulse / d.mass_kg,
        "mean_force_N": float(ablation.mean_force_N(la.repetition_rate_Hz, impulse)),
        "pulses_per_engagement": per_engagement,
        "delta_v_per_engagement_m_s": per_engagement * impulse / d.mass_kg,
        "heat_per_pulse_J": fig.heat_per_pulse_J, "firing_time_to_melting_s": float(melt_s),
    }


def along_first_pass(s: Scenario, station: str | None = None, samples: int = 7,
                     days: float = 1.0) -> tuple[dict, list[dict]]:
    """The budget at ``samples`` times of the first pass over ``station`` (default: the
    first station): (the pass, one budget per sample, AOS to LOS)."""
    from laser_station.app import passes

    pred = passes.predict(s, days=days, station=station)
    if not pred.rows:
        raise ScenarioError(f"no pass above epsilon over {', '.join(pred.stations)} within "
                            f"{days:g} days (laser off): give --range-km and --elevation-deg")
    first = pred.rows[0]
    view = s.for_station(first["station"])
    model = assembly.force_model(view)
    traj = pred.trajectory  # the orbit the pass was found on
    rows = []
    for k in range(samples):
        t = first["aos_s"] + (first["los_s"] - first["aos_s"]) * k / (samples - 1)
        r, v = traj(t)
        g = fast.line_of_sight(t, np.concatenate([r[:, 0], v[:, 0]]), model)
        row = at(view, float(g[7]), float(g[6]), los_eci=g[:3])
        row.update(t_s=t, range_rate_m_s=float(g[8]))
        rows.append(row)
    return first, rows


def format_table(rows: list[dict]) -> str:
    """A human table of budgets (one line each)."""
    head = (f"{'t (s)':>9} {'range km':>9} {'el deg':>7} {'spot m':>7} {'T':>5} "
            f"{'fluence J/cm2':>13} {'Cm N/MW':>8} {'J/pulse mN s':>12} {'dv/pulse mm/s':>13} "
            f"{'dv/eng m/s':>10} {'heat/pulse J':>12} {'melt s':>8}")
    lines = [head]
    for r in rows:
        melt = r["firing_time_to_melting_s"]
        lines.append(
            f"{r.get('t_s', float('nan')):9.1f} {r['range_m'] / 1e3:9.1f} "
            f"{r['elevation_deg']:7.2f} {r['spot_diameter_m']:7.3f} {r['transmission']:5.3f} "
            f"{r['fluence_J_m2'] / 1e4:13.3f} {r['coupling_N_per_W'] * 1e6:8.2f} "
            f"{r['impulse_per_pulse_N_s'] * 1e3:12.4f} "
            f"{r['delta_v_per_pulse_m_s'] * 1e3:13.3f} {r['delta_v_per_engagement_m_s']:10.4f} "
            f"{r['heat_per_pulse_J']:12.3f} "
            f"{'never' if math.isinf(melt) else f'{melt:.1f}':>8}")
    return "\n".join(lines)
