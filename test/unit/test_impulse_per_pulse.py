"""One impulse per pulse (issue 18): the budget reports the impulse the stepping engine applies.

Both take it from ``PulsedLaser.impulse_N_s``, ``J = Cm (E_int / A_proj) G k``. The facet sums
check that formula against the model it comes from (every lit element takes the fluence
``phi |n.k|`` per unit area and recoils along its inward normal; Liedahl et al. 2013,
Karampudi 2019 Eq. 3.4/3.5): a sphere takes ``(2/3) pi R^2`` of fluence along the beam, not the
``pi R^2`` it intercepts. Then ``laser-station budget --json`` at a firing step's range and
elevation is held to the force the engine applied at that step.
"""

import json
import math
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from laser_station.app import budget
from laser_station.physics import fast
from laser_station.scenario import ScenarioError, load_scenario
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
PULSED = ["laser.model=pulsed"]
SHAPES = {"sphere": [], "cube": ["debris.shape=cube"],
          "plate": ["debris.shape=plate", "debris.plate_normal_eci=[0.6, 0.0, 0.8]"]}


def cli(*args):
    return subprocess.run([sys.executable, "-m", "laser_station.cli", *args],
                          capture_output=True, text=True, cwd=ROOT)


def _set(shape):
    """The command line's overrides of a shape's scenario."""
    return [a for kv in PULSED + SHAPES[shape] for a in ("--set", kv)]


def _pulse(shape):
    """The default pulsed laser at 500 km, 60 deg (the spot covers the target there)."""
    s = load_scenario(DEFAULT, PULSED + SHAPES[shape])
    la = assembly.pulsed_laser(s)
    fig = la.at(500e3, math.radians(60.0))
    assert 0.25 * math.pi * fig.spot_diameter_m ** 2 > la.target_area_m2
    assert fig.coupling_N_s_J > 0.0
    # While the spot covers the target, E_int / A_proj is the beam's fluence.
    assert fig.intercepted_energy_J / la.target_area_m2 == pytest.approx(fig.fluence_J_m2,
                                                                       rel=1e-14)
    return s, la, fig


def _facet_impulse(normals, areas, cm, fluence, k):
    """Sum over lit facets (n . k < 0) of Cm phi |n . k| dA along -n."""
    nk = normals @ k
    lit = nk < 0.0
    return -(cm * fluence * (-nk[lit]) * areas[lit]) @ normals[lit]


def _random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


K_DIRECTIONS = [np.array([0.0, 0.0, 1.0]), np.array([0.48, -0.6, 0.64]),
                np.array([1.0, 2.0, -2.0]) / 3.0]


@pytest.mark.parametrize("k", K_DIRECTIONS)
def test_sphere_impulse_is_the_lit_hemisphere_summed(k):
    """Midpoint sum over (theta, phi): the impulse is along k and (2/3) Cm phi pi R^2.

    The integrand vanishes as (n.k)^2 at the terminator, so the midpoint rule converges as
    h^2: 600 x 1200 cells are good to 2.2e-6 (3.5e-5 at 150 x 300, 8.8e-6 at 300 x 600);
    2e-5 is the band.
    """
    s, la, fig = _pulse("sphere")
    r = s.debris.radius_m
    n_th, n_ph = 600, 1200
    th = (np.arange(n_th) + 0.5) * math.pi / n_th
    ph = (np.arange(n_ph) + 0.5) * 2.0 * math.pi / n_ph
    th, ph = np.meshgrid(th, ph, indexing="ij")
    normals = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)],
                       axis=-1).reshape(-1, 3)
    areas = (r * r * np.sin(th) * (math.pi / n_th) * (2.0 * math.pi / n_ph)).ravel()
    summed = _facet_impulse(normals, areas, fig.coupling_N_s_J, fig.fluence_J_m2, k)
    j = la.impulse_N_s(fig, assembly.area_matrix_m2(s), k)
    along = fig.coupling_N_s_J * fig.fluence_J_m2 * (2.0 / 3.0) * math.pi * r * r
    assert j == pytest.approx(along * k, rel=1e-14, abs=1e-14 * along)
    assert summed == pytest.approx(j, rel=2e-5, abs=2e-5 * along)
    # The energy it intercepts is phi pi R^2: Cm E_int (a disc facing the beam) is 1.5 times
    # the sphere's impulse, which the facet sum rules out.
    assert np.linalg.norm(summed) == pytest.approx(
        2.0 / 3.0 * fig.coupling_N_s_J * fig.intercepted_energy_J, rel=2e-5)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_cube_and_plate_impulse_are_their_lit_faces_summed(seed):
    """Exact sums: a tumbled cube's three lit faces give Cm phi s^2 k; a plate's lit face
    gives Cm phi A (n.k) n, along its normal."""
    rng = np.random.default_rng(seed)
    k = rng.normal(size=3)
    k /= np.linalg.norm(k)
    s, la, fig = _pulse("cube")
    side = s.debris.side_m
    b = _random_rotation(rng)  # its rows: the face normals, in eci
    normals = np.concatenate([b, -b])
    summed = _facet_impulse(normals, np.full(6, side * side), fig.coupling_N_s_J,
                            fig.fluence_J_m2, k)
    j = la.impulse_N_s(fig, assembly.area_matrix_m2(s), k)
    scale = fig.coupling_N_s_J * fig.fluence_J_m2 * side * side
    assert j == pytest.approx(summed, rel=1e-13, abs=1e-13 * scale)
    assert j == pytest.approx(scale * k, rel=1e-13, abs=1e-13 * scale)

    s, la, fig = _pulse("plate")
    n = np.asarray(s.debris.plate_normal_eci)
    a = s.debris.plate_area_m2
    summed = _facet_impulse(np.stack([n, -n]), np.full(2, a), fig.coupling_N_s_J,
                            fig.fluence_J_m2, k)
    j = la.impulse_N_s(fig, assembly.area_matrix_m2(s), k)
    scale = fig.coupling_N_s_J * fig.fluence_J_m2 * a
    assert j == pytest.approx(summed, rel=1e-13, abs=1e-13 * scale)
    assert j == pytest.approx(scale * (n @ k) * n, rel=1e-13, abs=1e-13 * scale)


def _firing_step(shape):
    """An engine run with the pulsed laser and the middle one of its firing steps."""
    s = load_scenario(DEFAULT, PULSED + SHAPES[shape])
    ts = engine.simulate(s).timeseries
    fire = np.flatnonzero(ts["firing"] == 1)
    assert fire.size >= 3, shape
    i = fire[fire.size // 2]
    assert ts["laser_force_N"][i] > 0.0
    return s, ts, i


@pytest.mark.parametrize("shape", ["sphere", "cube"])
def test_budget_json_gives_the_force_the_engine_applied(shape):
    s, ts, i = _firing_step(shape)
    proc = cli("budget", str(DEFAULT), *_set(shape), "--range-km", repr(float(ts["range_km"][i])),
               "--elevation-deg", repr(float(ts["elevation_deg"][i])), "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    f_engine = ts["laser_force_N"][i]
    f_rep = s.laser.repetition_rate_Hz
    assert out["fluence_J_m2"] == pytest.approx(ts["fluence_J_m2"][i], rel=1e-12)
    assert out["coupling_N_per_W"] == pytest.approx(ts["coupling_N_per_W"][i], rel=1e-12)
    assert out["mean_force_N"] == pytest.approx(f_engine, rel=1e-9)
    assert out["impulse_per_pulse_N_s"] * f_rep == pytest.approx(f_engine, rel=1e-9)
    assert out["impulse_along_los_N_s"] == pytest.approx(out["impulse_per_pulse_N_s"],
                                                         rel=1e-14)
    assert out["delta_v_per_pulse_m_s"] == pytest.approx(
        f_engine / f_rep / s.debris.mass_kg, rel=1e-9)
    # Both are 2/3 of Cm phi A_proj f_rep (sphere: (2/3) pi R^2 of pi R^2; cube: s^2 of the
    # mean 1.5 s^2), the spot covering the target at this range.
    assert out["fluence_J_m2"] * assembly.target_area_m2(s) == pytest.approx(
        out["intercepted_fraction"] * s.laser.pulse_energy_J, rel=1e-12)
    assert f_engine == pytest.approx(2.0 / 3.0 * out["coupling_N_per_W"] * out["fluence_J_m2"]
                                     * assembly.target_area_m2(s) * f_rep, rel=1e-12)


def test_plate_budget_needs_the_line_of_sight_and_then_gives_the_engine_force():
    s, ts, i = _firing_step("plate")
    y = np.array([ts[c][i] for c in ("x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")])
    g = fast.line_of_sight(ts["t_s"][i], y, assembly.force_model(s))
    assert g[7] == pytest.approx(ts["range_km"][i] * 1e3, rel=1e-12)
    b = budget.at(s, float(g[7]), float(g[6]), los_eci=g[:3])
    assert b["mean_force_N"] == pytest.approx(ts["laser_force_N"][i], rel=1e-9)
    # Along its normal, so less of it along the line of sight: (n.k)^2 against |n.k|.
    n, k = np.asarray(s.debris.plate_normal_eci), g[:3] / g[7]
    assert b["impulse_along_los_N_s"] == pytest.approx(
        b["impulse_per_pulse_N_s"] * abs(n @ k), rel=1e-12)
    assert b["impulse_along_los_N_s"] < 0.99 * b["impulse_per_pulse_N_s"]
    # A range and an elevation do not fix the direction: one line, exit 2.
    proc = cli("budget", str(DEFAULT), *_set("plate"), "--range-km", "500",
               "--elevation-deg", "60")
    assert proc.returncode == 2, proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "debris.shape = 'plate'" in lines[0], proc.stderr
    with pytest.raises(ScenarioError, match="omit --range-km"):
        budget.at(s, 500e3, math.radians(60.0))
