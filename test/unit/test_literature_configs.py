"""config/literature/*.yaml: published ground-station designs as scenarios (docs/literature.md).

Every file must load, be a pulsed aluminium scenario, say where each of its laser and debris
values comes from, carry the values its source states (where the source could be read here)
and give a finite, positive link budget at the 1000 km design range.

No published per-pulse or per-pass figure is asserted. The DLR abstract's figures (100-400
passes, below 10 Hz) are results of their whole simulation, not formula consequences of inputs
it states; LODR's per-pulse figures could be read only secondhand (docs/literature.md, "What
could be read") and do not close under the paper's own link equation, so they are compared in
docs/literature.md, not pinned here.
"""

import csv
import importlib.util
import math
from pathlib import Path
import re

import pytest
from same_numbers import ACROSS_CPUS_REL, read_md_row, walk  # test/unit/same_numbers.py
import yaml

from laser_station.app import budget
from laser_station.physics import beam
from laser_station.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
LITERATURE = ROOT / "config" / "literature"
FILES = sorted(LITERATURE.glob("*.yaml"))
REFERENCE_CSV = ROOT / "test" / "reference" / "laser_removal_literature.csv"
TAGS = ("[verified]", "[secondhand]", "[recalled]", "[chosen]")
# The pulsed hardware a literature file must state itself (no silent project default).
HARDWARE = ("pulse_energy_J", "repetition_rate_Hz", "pulse_duration_s", "wavelength_m",
            "aperture_m", "beam_quality_M2", "zenith_transmission", "pointing_jitter_rad")
DESIGN_RANGE_m = 1000e3  # LODR's design range; every file is judged there, overhead
OVERHEAD_rad = 0.5 * math.pi
SPOT_CONSTANT_A = 1.7  # beam.A_PHIPPS_LODR, written out: the test must fail if it changes


def ids(path):
    return path.stem


def reference_rows():
    with REFERENCE_CSV.open() as f:
        return {row["key"]: row for row in csv.DictReader(
            line for line in f if not line.startswith("#"))}


def test_there_are_at_least_two_designs():
    assert len(FILES) >= 2, [p.name for p in FILES]


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_loads_as_a_pulsed_aluminium_scenario(path):
    s = load_scenario(path)
    assert s.laser.model == "pulsed"
    assert s.debris.material == "aluminium"


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_header_cites_the_source_and_every_laser_and_debris_value_is_tagged(path):
    text = path.read_text()
    lines = text.splitlines()
    header = "\n".join(ln for ln in lines[:next(i for i, ln in enumerate(lines)
                                                if not ln.startswith("#"))])
    assert re.search(r"doi:10\.\d{4,}/\S+", header), "the header names no DOI"
    assert "PROVENANCE" in header and "Chosen by us" in header
    for tag in TAGS:
        assert tag in header, f"the header does not define {tag}"
    data = yaml.safe_load(text)
    for key in HARDWARE:
        assert key in data["laser"], f"laser.{key} is left to the project default"
    section = None
    for ln in lines:
        if ln and not ln.startswith((" ", "#")):
            section = ln.rstrip(":").strip()
        elif section in ("laser", "debris") and re.match(r"\s+\w+:", ln):
            assert any(tag in ln for tag in TAGS), f"{section}: no provenance tag in {ln!r}"


def test_the_dlr_file_carries_the_values_of_its_abstract():
    """Scharring & Kaestel 2023's abstract, as kept verbatim in the project's reference table
    (rows dlr_*): 100 kJ, 1030 nm, 5 ns, at most 10 Hz. Exact: these are inputs, not results."""
    ref = reference_rows()
    s = load_scenario(LITERATURE / "scharring2023_dlr.yaml")
    assert ref["dlr_pulse_energy"]["unit"] == "kJ"
    assert s.laser.pulse_energy_J == float(ref["dlr_pulse_energy"]["value"]) * 1e3
    assert ref["dlr_wavelength"]["unit"] == "nm"
    assert s.laser.wavelength_m == pytest.approx(float(ref["dlr_wavelength"]["value"]) * 1e-9,
                                                 rel=1e-12)
    assert ref["dlr_pulse_duration"]["unit"] == "ns"
    assert s.laser.pulse_duration_s == pytest.approx(
        float(ref["dlr_pulse_duration"]["value"]) * 1e-9, rel=1e-12)
    assert s.laser.repetition_rate_Hz <= float(ref["dlr_max_repetition_rate"]["value"])


def test_the_lodr_file_keeps_what_its_abstract_states():
    """Phipps et al. 2012, abstract and keywords: a multi-kilojoule repetitively pulsed laser on
    the ground, adaptive optics (no residual turbulence blur), debris in the 400-2000 km band."""
    s = load_scenario(LITERATURE / "phipps2012_lodr.yaml")
    assert 1e3 <= s.laser.pulse_energy_J < 1e5
    assert s.laser.repetition_rate_Hz > 0.0
    assert s.laser.fried_parameter_m is None
    assert 400.0 <= s.orbit.altitude_km <= 2000.0


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_budget_at_the_design_range_is_finite_and_positive(path):
    s = load_scenario(path)
    b = budget.at(s, DESIGN_RANGE_m, OVERHEAD_rad)
    for key in ("spot_diameter_m", "transmission", "fluence_J_m2", "coupling_N_per_W",
                "impulse_per_pulse_N_s", "delta_v_per_pulse_m_s", "heat_per_pulse_J"):
        assert math.isfinite(b[key]) and b[key] > 0.0, (key, b[key])
    # Both designs ablate at their design range: a value entered in the wrong unit (nm for m,
    # kJ for J) would put the fluence orders of magnitude off and fail here.
    assert b["threshold_fluence_J_m2"] < b["fluence_J_m2"] < 100.0 * b["optimum_fluence_J_m2"]
    assert b["firing_time_to_melting_s"] > 0.0


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_fluence_is_the_phipps_link_equation(path):
    """The fluence every comparison in docs/literature.md rests on is Phipps et al.'s link
    equation phi = 4 E T D^2 / (pi M^4 a^2 lambda^2 z^2), a = 1.7 (docs/laser_model.md B1, B9):
    with no jitter and no turbulence, as these files set, budget.at must give exactly it. T is
    T_zenith^AM with Kasten & Young's air mass at the zenith (AM = 0.99971, not 1), so T exceeds
    T_zenith by |ln T_zenith| (1 - AM) relative: 1.0e-4 at T_zenith = 0.7, below 5e-4 for any
    T_zenith >= 0.18; against the same T the two fluences agree to rounding (rtol 1e-12)."""
    s = load_scenario(path)
    la = s.laser
    if la.pointing_jitter_rad != 0.0 or la.fried_parameter_m is not None:
        pytest.skip("jitter or turbulence set: the spot is not the diffraction spot alone")
    b = budget.at(s, DESIGN_RANGE_m, OVERHEAD_rad)
    assert b["transmission"] == pytest.approx(la.zenith_transmission, rel=5e-4)
    expected = (4.0 * la.pulse_energy_J * b["transmission"] * la.aperture_m ** 2
                / (math.pi * la.beam_quality_M2 ** 2 * SPOT_CONSTANT_A ** 2  # (M^2)^2 = M^4
                   * la.wavelength_m ** 2 * DESIGN_RANGE_m ** 2))
    assert b["fluence_J_m2"] == pytest.approx(expected, rel=1e-12)
    assert beam.fluence_J_m2(la.pulse_energy_J, b["spot_diameter_m"], b["transmission"]) \
        == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("path", FILES, ids=ids)
def test_a_first_pass_is_found_and_ablates(path):
    """`laser-station budget FILE` (no --range-km) works: the chosen orbit and station give a
    pass within the first day, above threshold at its culmination."""
    s = load_scenario(path)
    first, rows = budget.along_first_pass(s, samples=7)
    assert first["max_elevation_deg"] >= s.laser.min_elevation_deg
    assert all(math.isfinite(r["fluence_J_m2"]) and r["fluence_J_m2"] > 0.0 for r in rows)
    best = max(rows, key=lambda r: r["fluence_J_m2"])
    assert best["impulse_per_pulse_N_s"] > 0.0


@pytest.mark.slow  # every literature campaign: about 4 s
def test_the_deorbit_table_is_what_the_engine_gives():
    """docs/literature.md's de-orbit table, rerun row by row (scripts/literature_runs.py)."""
    spec = importlib.util.spec_from_file_location(
        "literature_runs", ROOT / "scripts" / "literature_runs.py")
    runs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(runs)
    doc = (ROOT / "docs" / "literature.md").read_text()
    block = doc.split(runs.START)[1].split(runs.END)[0]
    header, _, *rows = block.strip().splitlines()
    assert len(rows) == len(runs.CASES)
    # The table prints one decimal (peak T none): a number within ACROSS_CPUS_REL of a
    # rounding boundary prints either way on another CPU (DLR 20 cm, mu 10: delta-v
    # 356.95014, 3.8e-7 above 356.95), so each may differ by one unit of its last digit.
    for case, line in zip(runs.CASES, rows):
        walk(read_md_row(header, runs.row(*case)), read_md_row(header, line), case[0],
             rel=ACROSS_CPUS_REL, quanta={"peak T (K)": 1.0}, quantum=0.1)
