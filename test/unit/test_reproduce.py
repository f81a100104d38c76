"""`laser-station reproduce`: the pieces by hand, a full-mode run on the reduced grid against the
committed results, and every number of the reports traced to results.json or published.py.

Regenerate the committed reports when the code changes their numbers:
``laser-station reproduce --out docs/reproduction`` and
``python -m laser_station.reproduce --grid reduced --no-figures --out docs/reproduction/reduced``.
"""

import json
import math
from pathlib import Path
import re
import subprocess
import sys
import time

import numpy as np
import pytest
import same_numbers  # test/unit/same_numbers.py
from same_numbers import ACROSS_CPUS_REL

from laser_station import reproduce
from laser_station.reproduce import cases, compute, derived, formatting
from laser_station.thesis import baseline
from laser_station.thesis.published import PUBLISHED

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs" / "reproduction"
REDUCED = DOCS / "reduced"
MU = 3.986004418e14  # m^3/s^2, WGS84
R0 = 6600.0e3  # m, the thesis's start radius


# --- Pieces against values worked by hand ----------------------------------------------------

def test_sphere_and_cube_acceleration():
    # 2e-5 N/W x 5e5 W/m^2 x (2/3) pi (0.05 m)^2 / 0.1 kg = 10 x 5.23599e-3 / 0.1
    assert compute.physical_acceleration_m_s2(2.0) == pytest.approx(0.5235988, rel=1e-6)
    # cube of side 8.05996 cm: 10 N/m^2 x 6.49630e-3 m^2 / 0.1 kg
    assert compute.physical_acceleration_m_s2(2.0, "cube", side_m=0.0805996) == \
        pytest.approx(0.649630, rel=1e-5)


def test_fig_3_4_single_impulse_by_hand():
    # v1 = sqrt(mu / 6600 km) = 7771.3 m/s; dv = v1 (1 - sqrt(2 x 6500 / 13100)) = 29.71 m/s
    v1 = math.sqrt(MU / R0)
    dv = v1 * (1.0 - math.sqrt(2.0 * 6500.0 / 13100.0))
    assert v1 == pytest.approx(7771.3, abs=0.1)
    assert dv == pytest.approx(29.71, abs=0.01)
    d = compute.section_fig_3_4()
    assert d["physical"]["single_impulse_time_s"][-1] == pytest.approx(dv / 0.5235988,
                                                                       rel=1e-6)  # 56.76 s
    # the two estimates' ratio for a vanishing delta r is 2 (Eq. 3.10 against 3.12)
    assert d["small_dr_time_ratio"] == pytest.approx(2.0, rel=1e-6)


def test_thesis_fig_3_4_is_the_physical_time_over_0681():
    # The thesis's printed coefficient cbrt(9/96) pi R^2 / m is 0.6814 of (2/3) pi R^2 / m, so
    # its single-impulse time at dr = 100 km is 56.76 s / 0.68142 = 83.30 s.
    m = compute.models()
    assert m["sphere_coefficient_ratio"] == pytest.approx(0.68142, abs=1e-5)
    # cube against sphere: s^2 / ((2/3) pi R^2) = 6.4963e-3 / 5.23599e-3 = 1.2407; / 0.68142
    assert m["physical_cube_over_sphere"] == pytest.approx(1.2407, abs=1e-4)
    assert m["thesis_cube_over_sphere"] == pytest.approx(1.2407 / 0.68142, abs=1e-3)
    d = compute.section_fig_3_4()
    assert d["thesis"]["single_impulse_time_s"][-1] == pytest.approx(83.30, abs=0.02)


def test_eq_3_35_is_minus_half_of_the_exact_apsis_change():
    # a circle: 4 a v r v' / (mu (1 - 2 - 1)) = -2 r v' / v, against the exact 4 r / v
    e = compute._check_eq_3_35()
    v = math.sqrt(MU / R0)
    assert e["thesis_drp_dv_s"] == pytest.approx(-2.0 * R0 / v, rel=1e-12)
    assert e["exact_dr_dv_s"] == pytest.approx(4.0 * R0 / v, rel=1e-6)  # dv = 1 mm/s
    assert e["ratio"] == pytest.approx(-0.5, rel=1e-6)


def test_first_crossing_interpolates():
    assert compute.first_crossing_s([0.0, 1.0, 2.0], [10.0, 8.0, 6.0], 7.0) == 1.5
    assert compute.first_crossing_s([0.0, 1.0], [10.0, 9.0], 5.0) is None


def test_station_angles():
    assert cases.station_overrides(30.0, 30.0) == {"station.latitude_deg": 60.0,
                                                   "station.longitude_deg": 30.0}


def test_fmt_renderings_and_tables():
    fmt = formatting.fmt
    assert fmt(None) == "-" and fmt(float("nan")) == "-"
    assert [fmt(x) for x in (3, 550.4, 21.93, 7.456, 0.0123)] == \
        ["3", "550", "21.9", "7.46", "0.0123"]
    assert {"0.68", "0.681", "0.6814"} <= formatting.renderings(0.68142)
    assert formatting.renderings(-1699.4) >= {"1699"} and formatting.renderings(None) == set()
    text = "## T\n\n" + formatting.md_table(["a", "b"], [["1", "2"], ["3", "4"]]) + "\n\nx\n"
    assert formatting.parse_md_table(text, "## T") == [["1", "2"], ["3", "4"]]


def test_the_reduced_grid_is_a_subset_of_the_full_one():
    full, red = cases.FULL, cases.REDUCED
    for name in ("table_4_1_cm", "table_4_1_eps_deg", "fig_4_1_cm", "fig_4_1_theta_deg",
                 "fig_4_1_phi_deg", "fig_4_8_cm", "checks_cm"):
        assert set(getattr(red, name)) < set(getattr(full, name)) or \
            set(getattr(red, name)) == set(getattr(full, name)), name
    # the baseline station must be on both grids (the report quotes the map there)
    assert baseline.STATION_THETA_deg in red.fig_4_1_theta_deg
    assert baseline.STATION_PHI_deg in red.fig_4_1_phi_deg
    with pytest.raises(ValueError, match="expected one of"):
        cases.grid("tiny")


def test_changing_an_input_changes_table_4_2():
    with compute.Runner(workers=1, progress=False) as run:
        base = compute.section_table_4_2(run, cms=(1,), series=False)["rows"][0]
        weak = compute.section_table_4_2(run, intensity_W_m2=2.0e5, cms=(1,),
                                         series=False)["rows"][0]
    assert weak["physical"]["intensity_W_m2"] == 2.0e5
    assert weak["physical"]["deorbit_time_s"] > base["physical"]["deorbit_time_s"]
    assert weak["thesis"]["engagements"] > base["thesis"]["engagements"]
    assert weak["thesis"]["total_time_s"] != base["thesis"]["total_time_s"]


# --- Walking results.json --------------------------------------------------------------------

# Leaves that differ between two runs of the same code: timing and the machine.
VOLATILE = ("wall_time_s", "compute_wall_time_s", "workers", "platform", "figures")


# Leaves rounded before they are written (reproduce/compute.py: the histories' times to 0.1 s,
# radii to 1 m, e to 1e-7): across CPUs a value near a rounding boundary may land either side.
ROUNDED = {"t_s": 0.1, "rp_m": 1.0, "a_m": 1.0, "e": 1e-7, "physical_r_m": 1.0,
           "physical_rp_m": 1.0, "thesis_r_m": 1.0}


def walk(a, b, path="results", rel=1e-9):
    """same_numbers.walk without the volatile leaves: two runs on this machine."""
    same_numbers.walk(a, b, path, rel, skip=VOLATILE)


def walk_committed(fresh, committed, path="results"):
    """A fresh run against a committed file, which may come from another CPU: numbers to
    ACROSS_CPUS_REL, rounded leaves to one rounding step more."""
    same_numbers.walk(fresh, committed, path, ACROSS_CPUS_REL, skip=VOLATILE, quanta=ROUNDED)


def test_walk_finds_a_dropped_row_a_changed_number_and_a_missing_key():
    a = {"rows": [{"t": 1.0, "n": 2}, {"t": float("nan"), "n": None}], "wall_time_s": 3.0}
    walk(a, json.loads(json.dumps({**a, "rows": [a["rows"][0], {"t": None, "n": None}],
                                   "wall_time_s": 9.0})))
    with pytest.raises(AssertionError, match="2 items against 1"):
        walk(a, {"rows": a["rows"][:1]})
    with pytest.raises(AssertionError, match=r"rows\[0\]\.t"):
        walk(a, {"rows": [{"t": 1.0 + 1e-6, "n": 2}, a["rows"][1]]})
    with pytest.raises(AssertionError, match="only here"):
        walk(a, {"rows": [{"t": 1.0}, a["rows"][1]]})
    # against a committed file: a 1e-4 change is still found, and a rounded e one rounding
    # step off passes, two steps off do not
    with pytest.raises(AssertionError, match=r"rows\[0\]\.t"):
        walk_committed({"rows": [{"t": 1.0 + 1e-4, "n": 2}, a["rows"][1]]}, a)
    walk_committed({"series": {"e": [0.029015]}}, {"series": {"e": [0.0290149]}})
    with pytest.raises(AssertionError, match=r"series\.e\[0\]"):
        walk_committed({"series": {"e": [0.0290151]}}, {"series": {"e": [0.0290149]}})


# --- Every number of a report has a source ---------------------------------------------------

# Names that carry numbers: "Fig 3.4", "Table 4.2's", "Eq. 3.44-3.49", "Sec. 3.3.3, 4.3 and 4.3".
_REF = r"\d+(?:\.\d+)*"
NAMES = re.compile(rf"\b(?:Figs?\.?|Tables?|Eq\.|Sec\.|Ch\.)\s+{_REF}"
                   rf"(?:(?:\s*(?:,|-|/)\s*|\s+(?:and|to)\s+){_REF})*")
# Citations (author and year) and the formulas' own constants.
CITATIONS = ("Karampudi (2019)", "Vallado's (2013)", "Vallado Table 8-4")
FORMULAS = ("cbrt(9/96)", "(2/3)", "cbrt(4 pi / 3)", "4 r dv / v")
NUMBER = re.compile(r"(?<![\w^])(?<!\d\.)\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w]|\.\d)")
# Histories and maps: the report prints none of their values (only derived extremes).
NOT_PRINTED = ("series", "t_s", "physical_r_m", "physical_rp_m", "thesis_r_m")
FIG_4_1_MAPS = ("physical_time_TU", "physical_engagements", "thesis_time_TU",
                "thesis_engagements")


def _leaves(obj, skip=()):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k in skip:
                continue
            try:
                yield float(k)  # numeric keys (Cm of a published mapping)
            except ValueError:
                pass
            yield from _leaves(v, skip)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            yield from _leaves(v, skip)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield obj


def _strings(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _strings(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            yield from _strings(v)
    elif isinstance(obj, str):
        yield obj


def unsourced_numbers(text: str, results: dict) -> list[str]:
    """The number tokens of ``text`` that are no formatted value of results.json or of
    published.py (after removing published strings, names, citations, formulas, dates)."""
    allowed = set()
    maps = {k: v for k, v in results.items() if k != "fig_4_1"}
    if "fig_4_1" in results:
        maps["fig_4_1"] = {k: v for k, v in results["fig_4_1"].items() if k not in FIG_4_1_MAPS}
    for x in _leaves(maps, NOT_PRINTED):
        allowed |= formatting.renderings(x)
    for x in _leaves(PUBLISHED):
        allowed |= formatting.renderings(x)
    for s in sorted(set(_strings(PUBLISHED)), key=len, reverse=True):
        if len(s) > 12:  # notes, cases, sources: the thesis's words, verbatim
            text = text.replace(s, " ")
    for s in set(_strings(results)):
        for date in re.findall(r"\d{4}-\d\d-\d\d", s):
            text = text.replace(date, " ")
    for s in CITATIONS + FORMULAS:
        text = text.replace(s, " ")
    text = NAMES.sub(" ", text)
    text = re.sub(r"(?<!\w)x(?=\d)", "x ", text)  # ratios print as "x0.46"
    out = []
    for mt in NUMBER.finditer(text):
        if mt.group() not in allowed:
            out.append(f"{mt.group()!r} in ...{text[max(0, mt.start() - 60):mt.end() + 20]}...")
    return out


def test_the_source_check_catches_a_typed_number():
    res = {"a": 7.456, "inputs": {"x": 120.0}}
    assert unsourced_numbers("takes 7.46 h from 120 km (Table 4.2, Eq. 3.44-3.49)", res) == []
    assert len(unsourced_numbers("takes 7.46 h, about 41.3 minutes", res)) == 1
    assert len(unsourced_numbers("ratio x0.47 to x3.42", {"r": [0.47, 3.42]})) == 0


def _check_inputs(res: dict):
    """results.json's inputs are the constants of thesis/baseline.py and reproduce/cases.py."""
    for mod, key in ((baseline, "baseline"), (cases, "cases")):
        got = res["inputs"][key]
        assert got, key
        for name, value in got.items():
            want = getattr(mod, name)
            want = list(want) if isinstance(want, tuple) else want
            assert json.loads(json.dumps(want)) == value, f"{key}.{name}"


# --- Full mode on the reduced grid -----------------------------------------------------------

@pytest.fixture(scope="module")
def reduced_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "reduced"
    t0 = time.perf_counter()
    reproduce.reproduce(out, grid="reduced", workers=2, progress=False)
    return out, time.perf_counter() - t0


@pytest.mark.slow  # the reduced reproduction: about 11 s
def test_reduced_full_mode_writes_everything(reduced_run):
    # No wall-time bound: a timed unit test fails on a loaded machine (88 s beside two busy
    # loops and other work, 11 s idle); speed belongs to bench/.
    out, _ = reduced_run
    names = json.loads((out / "results.json").read_text())["figures"]
    assert len(names) == 14
    for name in ["REPORT.md", "results.json"] + names:
        assert (out / name).is_file(), name
    text = (out / "REPORT.md").read_text()
    for heading in ("## Fig 3.4", "## Fig 3.5 and 3.6", "## Fig 3.7", "## Table 4.1",
                    "## Table 4.2", "## Table 4.3", "## Fig 4.1", "## Fig 4.2 to 4.7",
                    "## Fig 4.8", "## Drag-only lifetime", "## Readings", "## Disagreements"):
        assert heading in text


@pytest.mark.slow  # the reduced reproduction: about 11 s
def test_the_committed_reduced_results_are_current(reduced_run):
    """Every number of docs/reproduction/reduced/results.json against a fresh run (to
    ACROSS_CPUS_REL: the committed one may come from another CPU)."""
    out, _ = reduced_run
    walk_committed(json.loads((out / "results.json").read_text()),
                   json.loads((REDUCED / "results.json").read_text()))


def _without_series(obj, drop=("series",)):
    """The histories are thinned to a grid-dependent number of points: leave them out."""
    if isinstance(obj, dict):
        return {k: _without_series(v, drop) for k, v in obj.items() if k not in drop}
    if isinstance(obj, list):
        return [_without_series(v, drop) for v in obj]
    return obj


def _subset(full: dict, red: dict) -> dict:
    """The committed full-grid results restricted to the reduced grid's points."""
    sub = {k: v for k, v in full.items() if k in red}
    g = red["inputs"]["grid"]
    sub["inputs"] = {**full["inputs"], "grid": red["inputs"]["grid"]}
    t41 = full["table_4_1"]
    sub["table_4_1"] = {**t41, "eps_deg": g["table_4_1_eps_deg"], "cm_dyne_W": g["table_4_1_cm"],
                        "rows": [r for r in t41["rows"] if r["eps_deg"] in g["table_4_1_eps_deg"]
                                 and r["cm_dyne_W"] in g["table_4_1_cm"]]}
    f41 = full["fig_4_1"]
    ix = [np.flatnonzero(np.isin(f41[k], g[gk])) for k, gk in (
        ("cm_dyne_W", "fig_4_1_cm"), ("theta_deg", "fig_4_1_theta_deg"),
        ("phi_deg", "fig_4_1_phi_deg"))]
    sub["fig_4_1"] = {k: (np.asarray(v, dtype=object)[np.ix_(*ix)].tolist() if k in FIG_4_1_MAPS
                          else [v[i] for i in ix[("cm_dyne_W", "theta_deg", "phi_deg").index(k)]])
                      for k, v in f41.items()}
    f48 = full["fig_4_8"]
    sub["fig_4_8"] = {**f48, "rows": [r for r in f48["rows"] if r["cm_dyne_W"] in g["fig_4_8_cm"]]}
    ch = full["checks"]
    keep = [i for i, cm in enumerate(ch["cm_dyne_W"]) if cm in g["checks_cm"]]
    sub["checks"] = {**ch, "cm_dyne_W": g["checks_cm"]}
    for side in ("physical", "thesis"):
        sub["checks"][side] = {n: {**c, "rows": [c["rows"][i] for i in keep]}
                               for n, c in ch[side].items()}
    return sub


@pytest.mark.slow  # the reduced reproduction: about 11 s
def test_the_committed_full_results_are_current_at_the_reduced_points(reduced_run):
    """docs/reproduction/results.json (full grid) against the fresh run wherever both ran the
    same case: every section that does not depend on the grid, and the grid's points of those
    that do. (The derived ratios and ranges over a whole grid, and the text, differ.)"""
    out, _ = reduced_run
    red = json.loads((out / "results.json").read_text())
    full = json.loads((DOCS / "results.json").read_text())
    assert full["grid"] == "full" and not full["quick"]
    sub = _subset(full, red)
    for key in red:
        if key in ("derived", "grid") or key in VOLATILE:
            continue
        walk_committed(_without_series(red[key]), _without_series(sub[key]), f"results.{key}")


@pytest.mark.slow  # the reduced reproduction: about 11 s
@pytest.mark.parametrize("where", ["fresh", "committed reduced", "committed full"])
def test_every_number_in_the_report_comes_from_results_or_published(where, reduced_run):
    folder = {"fresh": reduced_run[0], "committed reduced": REDUCED,
              "committed full": DOCS}[where]
    res = json.loads((folder / "results.json").read_text())
    bad = unsourced_numbers((folder / "REPORT.md").read_text(), res)
    assert not bad, "numbers typed by hand:\n" + "\n".join(bad)
    _check_inputs(res)


@pytest.mark.slow  # the reduced reproduction: about 11 s
def test_the_readings_fields_are_all_filled(reduced_run):
    res = json.loads((reduced_run[0] / "results.json").read_text())
    from laser_station.reproduce import prose
    for name, text in prose.algorithm_readings(res):
        assert "{" not in text and "}" not in text, name
    assert derived.readings_values(res).keys() == res["derived"]["readings"].keys()


# --- The command line, --quick ---------------------------------------------------------------

@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "quick"
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "laser_station.cli", "reproduce", "--quick",
                           "--out", str(out)], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    return out, time.perf_counter() - t0


@pytest.mark.slow  # the reduced reproduction: about 11 s
def test_quick_writes_its_subset_and_every_number_has_a_source(quick_report, reduced_run):
    out, wall = quick_report
    assert wall < 120.0
    for name in ("REPORT.md", "results.json", "fig_3_4.png", "drag_only.png"):
        assert (out / name).is_file(), name
    text = (out / "REPORT.md").read_text()
    for heading in ("## Fig 3.4", "## Table 4.2", "## Table 4.3", "## Drag-only lifetime",
                    "## Readings", "## Disagreements"):
        assert heading in text
    assert "## Fig 4.1" not in text
    res = json.loads((out / "results.json").read_text())
    assert unsourced_numbers(text, res) == []
    # the sections quick mode shares with the full mode are the same numbers (quick mode
    # keeps no histories, nor their extremes)
    red = json.loads((reduced_run[0] / "results.json").read_text())
    for key in ("fig_3_4", "table_4_2", "table_4_3", "drag_only", "models"):
        walk(res[key], _without_series(red[key], ("series", "max_e", "min_a_m")), key)
