"""NRLMSIS 2.1 through pymsis: the model's own check values, the thesis anchor, the drag role."""

from datetime import datetime, timezone
import math
from pathlib import Path

import numpy as np
import pytest

from laser_station.physics.atmosphere import PiecewiseExponentialAtmosphere
from laser_station.physics.frames import julian_date_from_iso
from laser_station.physics.nrlmsis import nrlmsis_density_kg_m3
from laser_station.scenario import load_scenario
from laser_station.sim import assembly, engine
from laser_station.sim.roles import MsisDragModel

REF = Path(__file__).resolve().parents[1] / "reference" / "nrlmsis21_check_values.txt"
MSIS = ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=150",
        "atmosphere.ap=15"]


def _rows():
    lines = [ln for ln in REF.read_text().splitlines() if not ln.startswith("#")]
    head = lines[0].split()
    return [dict(zip(head, ln.split())) for ln in lines[1:]]


def test_reference_subset_spans_the_atmosphere():
    alts = [float(r["alt"]) for r in _rows()]
    assert len(alts) == 28 and min(alts) < 1.0 and max(alts) > 400.0


@pytest.mark.parametrize("row", _rows(), ids=lambda r: f"{r['iyd']}-{r['alt']}km")
def test_density_equals_the_published_check_values(row):
    """NRLMSIS 2.1's distributed reference output (msis2.1_test_ref_dp.txt), rho in g/cm^3
    printed to 4 digits: our wrapper (dates from a Julian date, Ap held in all seven slots as
    in the check file's daily-Ap runs) gives it to the printed precision."""
    year, doy = 1900 + int(row["iyd"][:-3]), int(row["iyd"][-3:])
    day0 = datetime(year, 1, 1, tzinfo=timezone.utc)
    jd0 = julian_date_from_iso(day0.strftime("%Y-%m-%dT%H:%M:%SZ"))
    t_s = (doy - 1) * 86400.0 + float(row["sec"])
    rho = nrlmsis_density_kg_m3(jd0, t_s, float(row["glat"]), float(row["glong"]),
                                float(row["alt"]) * 1e3, float(row["f107"]),
                                float(row["f107a"]), float(row["Ap"]))
    want_kg_m3 = float(row["rho"]) * 1e3  # g/cm^3 -> kg/m^3
    assert rho == pytest.approx(want_kg_m3, rel=6e-4)  # half a unit of the 4th digit


def test_moderate_activity_brackets_the_thesis_anchor_at_222_km():
    """The thesis anchors its atmosphere at 1.66e-10 kg/m^3 at 222 km (Vallado's table scaled
    by 1.077); NRLMSIS at moderate activity (F10.7 = 150) over a day and the globe lies within
    a factor 2.5 of it, below at night and above by day (the diurnal bulge)."""
    t = np.linspace(0.0, 86400.0, 25)
    lat, lon = np.meshgrid(np.linspace(-60, 60, 5), np.linspace(-180, 150, 12))
    jd = julian_date_from_iso("2025-03-20T00:00:00Z")
    rho = np.array([nrlmsis_density_kg_m3(jd, tt, lat.ravel(), lon.ravel(),
                                          np.full(lat.size, 222e3), 150.0, 150.0, 15.0)
                    for tt in t])
    anchor = 1.66e-10
    assert anchor / 2.5 < rho.min() < anchor < rho.max() < 2.5 * anchor
    mean = float(np.exp(np.mean(np.log(rho))))
    table = float(PiecewiseExponentialAtmosphere.vallado(anchor, 222e3).density_kg_m3(222e3))
    assert table == pytest.approx(anchor, rel=1e-12)
    assert mean == pytest.approx(table, rel=0.6)


def test_drag_role_uses_the_density_at_the_debris():
    s = load_scenario(None, MSIS)
    drag = assembly.make_drag(s)
    assert isinstance(drag, MsisDragModel)
    y = assembly.initial_state(s)
    f = drag.force(100.0, y[:3], y[3:])
    rho = drag.density_kg_m3(100.0, y[:3])
    v_rel = y[3:] - np.cross([0.0, 0.0, drag.omega_atmosphere_rad_s], y[:3])
    want = -0.5 * rho * s.debris.drag_coefficient * math.pi * s.debris.radius_m ** 2 \
        * np.linalg.norm(v_rel) * v_rel
    assert np.allclose(f, want, rtol=1e-12, atol=0.0)
    assert np.dot(f, v_rel) < 0.0  # drag only removes energy


def test_higher_solar_activity_brings_the_debris_down_sooner():
    """A monotonic physical outcome: more EUV heating, a denser thermosphere, faster decay."""
    base = ["laser.coupling_N_per_W=0", "stop.max_duration_s=200000"]
    quiet = engine.simulate(load_scenario(None, base + MSIS + [
        "atmosphere.f107_sfu=70", "atmosphere.f107a_sfu=70"]), record=False)
    active = engine.simulate(load_scenario(None, base + MSIS + [
        "atmosphere.f107_sfu=250", "atmosphere.f107a_sfu=250"]), record=False)
    assert quiet.deorbited and active.deorbited
    assert active.deorbit_time_s < 0.8 * quiet.deorbit_time_s


def test_point_evaluator_equals_pymsis_calculate():
    """NrlmsisPoint calls NRLMSIS's compiled routine itself: the same numbers as pymsis's
    calculate (one float32 input row either way)."""
    from laser_station.physics.nrlmsis import NrlmsisPoint
    jd = julian_date_from_iso("2025-06-01T12:00:00Z")
    point = NrlmsisPoint(jd, 130.0, 140.0, 9.0)
    rng = np.random.default_rng(7)
    for _ in range(40):
        t, lat, lon = rng.uniform(0, 5 * 86400), rng.uniform(-80, 80), rng.uniform(-180, 180)
        alt = rng.uniform(120e3, 900e3)
        want = nrlmsis_density_kg_m3(jd, t, lat, lon, alt, 130.0, 140.0, 9.0)
        assert point.density_kg_m3(t, lat, lon, alt) == want


def test_bowring_geodetic_position_is_exact_to_centimetres():
    from laser_station.physics.frames import ecef_to_geodetic_bowring, geodetic_to_ecef
    rng = np.random.default_rng(3)
    for _ in range(500):
        lat, lon = rng.uniform(-math.pi / 2, math.pi / 2), rng.uniform(-math.pi, math.pi)
        h = rng.uniform(0.0, 1.2e6)
        la, lo, al = ecef_to_geodetic_bowring(*geodetic_to_ecef(lat, lon, h))
        assert abs(la - lat) < 2e-9 and abs(al - h) < 0.02
        assert abs(math.remainder(lo - lon, 2 * math.pi)) < 1e-12
