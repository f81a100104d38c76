"""docs/studies.md's committed examples are what its commands give today (tables compared)."""

from pathlib import Path
import re

import pytest
from same_numbers import ACROSS_CPUS_REL, read_csv_table, walk  # test/unit/same_numbers.py

from laser_station import cli

ROOT = Path(__file__).resolve().parents[2]
PAGE = (ROOT / "docs" / "studies.md").read_text()
COMMANDS = [c.replace("\\\n", " ").split() for c in
            re.findall(r"^laser-station (?:sweep|montecarlo) config/.*?--out docs/studies/\S+",
                       PAGE, flags=re.S | re.M)]


def test_page_has_both_examples():
    assert [c[1] for c in COMMANDS] == ["sweep", "montecarlo"]


@pytest.mark.parametrize("argv", COMMANDS, ids=[c[-1] for c in COMMANDS])
def test_committed_table_is_reproduced(argv, tmp_path, monkeypatch):
    """Every cell of the committed results.csv: text as it is, numbers to ACROSS_CPUS_REL
    (they were computed on another CPU)."""
    monkeypatch.chdir(ROOT)
    out = argv.index("--out")
    committed = ROOT / argv[out + 1] / "results.csv"
    args = argv[1:out] + ["--out", str(tmp_path / "again"), "--quiet"]
    assert cli.main(args) == 0
    walk(read_csv_table(tmp_path / "again" / "results.csv"), read_csv_table(committed),
         str(committed.relative_to(ROOT)), rel=ACROSS_CPUS_REL)


@pytest.mark.parametrize("column, change", [
    ("deorbit_time_s", lambda cell: repr(float(cell) * (1.0 + 1e-4))),  # 1.3 s of 3.7 h
    ("delta_v_laser_m_s", lambda cell: repr(float(cell) * (1.0 - 1e-4))),
    ("engagements", lambda cell: str(int(cell) + 1)),
    ("deorbited", lambda cell: "false"),
])
def test_the_comparison_reports_a_physical_change(column, change, tmp_path):
    """The committed table against itself with one cell of line 8 changed by a physical
    amount: the comparison names that line and column (and passes the table unchanged)."""
    committed = ROOT / "docs" / "studies" / "cm_epsilon" / "results.csv"
    lines = committed.read_bytes().decode().split("\r\n")
    cells = lines[7].split(",")
    i = lines[0].split(",").index(column)
    cells[i] = change(cells[i])
    lines[7] = ",".join(cells)
    changed = tmp_path / "results.csv"
    changed.write_bytes("\r\n".join(lines).encode())
    walk(read_csv_table(committed), read_csv_table(committed), rel=ACROSS_CPUS_REL)
    with pytest.raises(AssertionError, match=rf"results\.csv\.lines\.line 0*8\.{column}: "):
        walk(read_csv_table(changed), read_csv_table(committed), "results.csv",
             rel=ACROSS_CPUS_REL)
