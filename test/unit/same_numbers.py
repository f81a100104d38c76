"""Committed results against fresh ones: the same structure and text, the same numbers to a
tolerance (test_studies_docs, test_reproduce).

numpy's and numba's vectorised maths (sin, exp, log, FMA contraction) round differently from
one CPU to another (AVX-512 against AVX2), so a committed table is reproduced elsewhere to the
accuracy of the numerics, not to the bit. :data:`ACROSS_CPUS_REL` is that accuracy.
"""

import csv
import math
from pathlib import Path

# Relative tolerance between a committed number and the same computation on another CPU.
# The stepping engine lands its steps on the events (epsilon crossings, engagement ends, the
# perigee target) to 1 us (sim/lockstep.py: bisection to a 1000 ns bracket), and where in
# that bracket a step lands follows the event functions' last bits; the thesis algorithm's
# roots are brentq's xtol = 1e-6 s. Each engagement has two such ends, so a run's laser-on
# time and delta-v are known to 2 us over its mean engagement: 2e-6 s / 11.1 s = 1.8e-7 for
# the shortest mean engagement of the committed tables (docs/studies and docs/reproduction
# both: 11.1 s). The de-orbit time moves by less: its elasticity to delta-v is 0.06 to 0.81 in
# magnitude (measured with Cm x (1 + 1e-4) on five cases of the Cm x epsilon grid). The
# per-step DOP853 (rtol 1e-12) adds at most 1.5e-8 over the longest run's 14,562 steps
# (docs/reproduction, Fig 4.8), the thesis algorithm's solve_ivp (rtol 1e-10) less than that.
# 1e-6 keeps a factor 5 over the 1.8e-7; the committed tables on an AVX2 CPU (AMD EPYC): 2.5e-9
# (studies), 5.9e-9 (reproduction). A physical change, 1e-4 of a number or a count changed
# by one, is 100 times the tolerance.
ACROSS_CPUS_REL = 1e-6


def walk(a, b, path="results", rel=1e-9, skip=(), quanta=None, quantum=0.0):
    """Assert that two results trees hold the same numbers: every dict key on both sides
    (but ``skip``), every list the same length, strings equal, numbers within ``rel`` (NaN and
    None equal themselves). The message names the first differing path.

    ``quanta``: {key: q} for the leaves below a key that were rounded to a multiple of q: they
    may differ by q more (two values either side of a rounding boundary, one q apart);
    ``quantum``: the q of the leaves of no such key.
    """
    quanta = quanta or {}
    if isinstance(a, dict):
        assert isinstance(b, dict), f"{path}: dict against {type(b).__name__}"
        ka = {k for k in a if k not in skip}
        kb = {k for k in b if k not in skip}
        assert ka == kb, f"{path}: keys only here {sorted(ka - kb)}, only there {sorted(kb - ka)}"
        for k in sorted(ka):
            walk(a[k], b[k], f"{path}.{k}", rel, skip, quanta, quanta.get(k, quantum))
    elif isinstance(a, list):
        assert isinstance(b, list), f"{path}: list against {type(b).__name__}"
        assert len(a) == len(b), f"{path}: {len(a)} items against {len(b)}"
        for k, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{k}]", rel, skip, quanta, quantum)
    elif isinstance(a, bool) or a is None or isinstance(a, str):
        nan = isinstance(b, float) and math.isnan(b)
        assert a == b or (a is None and nan), f"{path}: {a!r} against {b!r}"
    else:
        assert isinstance(b, (int, float)) and not isinstance(b, bool) or b is None, \
            f"{path}: {a!r} against {b!r}"
        fa, fb = float(a), (math.nan if b is None else float(b))
        if math.isnan(fa) and math.isnan(fb):
            return
        assert fa == fb or abs(fa - fb) <= rel * max(abs(fa), abs(fb)) + quantum, \
            f"{path}: {a!r} against {b!r}"


def _cell(text: str):
    try:
        return float(text)
    except ValueError:
        return text  # true, false, a mode, an error, an empty cell: compared as text


def read_md_row(header: str, line: str) -> dict:
    """A Markdown table row as {column: cell} for :func:`walk`, the columns from the table's
    ``header`` line: numbers parsed, every other cell kept as text."""
    def split(row):
        return [c.strip() for c in row.strip().strip("|").split("|")]
    return dict(zip(split(header), map(_cell, split(line)), strict=True))


def read_csv_table(path: Path) -> dict:
    """A CSV file as ``{"columns": [...], "lines": {"line N": {column: cell}}}`` for
    :func:`walk`: numbers parsed, every other cell kept as text; N is the line in the file,
    zero-padded so that :func:`walk` meets the lines in the file's order."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    width = len(str(len(rows)))
    return {"columns": rows[0],
            "lines": {f"line {n:0{width}d}": dict(zip(rows[0], map(_cell, row), strict=True))
                      for n, row in enumerate(rows[1:], start=2)}}
