"""Every number from one source (issue 20): no module of ``laser_station/`` types a physical or
baseline number that has a home elsewhere.

The homes
---------
- ``physics/constants.py``: the physical constants (WGS84, EGM96, GMST, the day, the Julian
  dates of J2000 and of the Unix epoch, the thesis's canonical units).
- ``thesis/baseline.py``: the thesis baseline's inputs and what it derives from them
  (221.863 km, 1.66e-10 kg/m^3, 6498 km, ...).
- ``physics/atmosphere.py``: the rows of Vallado's Table 8-4 (the ``_VALLADO_*`` tuples), so
  37.105 km, the 200 km band's scale height, is written there and nowhere else.
- ``scenario/schema.py``: the scenario defaults it derives, written there as expressions of the
  homes above, never as literals: the WGS84 radius in km (6378.137), the equal-mass cube's side
  (0.0805996 m), the one-band scale height (37.105 km).

The homed values are every public module-level number (and tuple of numbers) of the first two,
every numeric literal in their source (298.257223563, 876600.0, ...), the table's literals and
the schema's derived defaults. A value is homed if its shortest decimal form has at least
:data:`MIN_DIGITS` significant digits: 2.0, 30.0, 0.5 or 1e3 are everywhere and mean a
different thing each time, and a value matched by its digits alone cannot tell them apart.
The exceptions are :data:`SHORT`, numbers of fewer digits that have a name and were typed
beside it (the day, the baseline's anchor density).

What counts as a stray
----------------------
- a numeric literal (int or float, either sign) whose digits are a homed value's, in the same
  or another SI prefix (6378137.0 m and 6378.137 km; 86400 s and 86_400_000_000 us), or a
  homed value rounded to fewer digits, at least :data:`MIN_DIGITS` (1.0826e-3 for J2,
  298.257 for 1/f, 849.27 for the time unit);
- the same inside a string constant that is not documentation: help texts, error messages,
  table notes and the literal parts of f-strings ("starts at 221.863 km" must be
  ``f"starts at {START_ALTITUDE_km} km"``, as the scenario schema's descriptions are).

Docstrings (a module's, a class's, a function's, and a bare string after an assignment, the
attribute docstrings Sphinx reads) and comments are documentation and are not scanned: they
quote a source's equation or table (``GMST = 67310.54841 s + ...``, Vallado's 1.66e-10 kg/m^3)
and cannot be formatted from a value. Everything a run prints or writes is scanned.

:data:`ALLOWED` lists the few strays that must stay, each with its reason; an entry that no
longer matches anything fails too, so the list cannot outlive its reasons.
"""

import ast
from decimal import ROUND_HALF_EVEN, Context, Decimal
import math
from pathlib import Path
import re
import textwrap

import pytest

from laser_station.physics import constants
from laser_station.scenario import schema
from laser_station.thesis import baseline

PKG = Path(__file__).resolve().parents[1] / "laser_station"

#: Home modules whose public module-level numbers and source literals are homed.
HOME_MODULES = {"physics/constants.py": constants, "thesis/baseline.py": baseline}
#: Tables whose literals are homed where they are written: {module: name prefix of the tuples}.
HOME_TABLES = {"physics/atmosphere.py": "_VALLADO_"}
#: Derived values homed in the module that derives them (from the homes, as expressions).
HOME_DERIVED = {"scenario/schema.py": (schema, ("R_EARTH_WGS84_km", "CUBE_SIDE_m",
                                                 "SCALE_HEIGHT_km"))}
#: Significant digits from which a value is homed by its digits alone.
MIN_DIGITS = 4
#: Homed values of fewer digits: {value: its name}.
SHORT = {86400.0: "constants.SECONDS_PER_DAY_s", 1.66e-10: "baseline.DENSITY0_kg_m3"}
#: The literals issue 20 found typed more than once; each must be homed.
NAMED_IN_ISSUE = (6378.137, 6378137.0, 0.0805996, 37.105, 221.863, 1.66e-10, 2440587.5,
                  86400.0)
#: Strays that stay: {(module, the number as :func:`strays` reports it): reason}.
ALLOWED = {
    ("thesis/published.py", "849.27"):
        "the time unit as the thesis prints it, shown beside constants.THESIS_TU_s, computed",
    ("thesis/published.py", "6498"):
        "the thesis's own text, quoted (its target radius in Sec. 4.2-4.3 beside the other "
        "radii it prints); a record of what was published, not a value of this model",
}

# A number in text: not part of a word, a version or a dotted name ("v1.2", "x2", "3.11.4").
_NUMBER = re.compile(r"(?<![\w.])(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w]|\.\d)")


def _decimal(x) -> Decimal | None:
    """The number's shortest decimal form, normalised and without sign (None: 0, inf, NaN)."""
    if isinstance(x, bool) or not isinstance(x, (int, float, str)):
        return None
    if isinstance(x, float) and not math.isfinite(x):
        return None
    d = Decimal(repr(x) if isinstance(x, float) else x).copy_abs().normalize()
    return d if d else None


def _key(d: Decimal) -> tuple:
    """Significant digits and the exponent mod 3: the number in any SI prefix."""
    _, digits, exp = d.as_tuple()
    return "".join(map(str, digits)), exp % 3


def _digits(d: Decimal) -> int:
    return len(d.as_tuple().digits)


def _numbers_of(value) -> list:
    if isinstance(value, (tuple, list)):
        return [x for v in value for x in _numbers_of(v)]
    return [value] if isinstance(value, (int, float)) and not isinstance(value, bool) else []


def _literals(tree: ast.AST) -> list:
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, (int, float)) and not isinstance(n.value, bool)]


def homed_values(root: Path = PKG) -> dict:
    """{(digits, exp mod 3): set of home modules} of every homed value and of its roundings to
    :data:`MIN_DIGITS` or more digits."""
    candidates = []  # (value, home)
    for rel, module in HOME_MODULES.items():
        for name, value in vars(module).items():
            if not name.startswith("_"):
                candidates += [(x, rel) for x in _numbers_of(value)]
        candidates += [(x, rel) for x in _literals(ast.parse((root / rel).read_text()))]
    for rel, prefix in HOME_TABLES.items():
        for node in ast.parse((root / rel).read_text()).body:
            if (isinstance(node, ast.Assign) and len(node.targets) == 1
                    and isinstance(node.targets[0], ast.Name)
                    and node.targets[0].id.startswith(prefix)):
                candidates += [(x, rel) for x in _literals(node.value)]
    for rel, (module, names) in HOME_DERIVED.items():
        candidates += [(getattr(module, n), rel) for n in names]
    homed = {}
    for value, home in candidates:
        d = _decimal(value)
        if d is None or not (_digits(d) >= MIN_DIGITS or float(d) in SHORT):
            continue
        homed.setdefault(_key(d), set()).add(home)
        for n in range(MIN_DIGITS, _digits(d)):
            r = Context(prec=n, rounding=ROUND_HALF_EVEN).plus(d).normalize()
            if _digits(r) >= MIN_DIGITS:
                homed.setdefault(_key(r), set()).add(home)
    return homed


def _docstrings(tree: ast.AST) -> set:
    """ids of the string constants that are documentation: every bare string statement."""
    return {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr)
            and isinstance(n.value, ast.Constant) and isinstance(n.value.value, str)}


def strays(root: Path, homed: dict) -> list:
    """(module, line, number as written, its homes) of every homed number outside its homes
    in the modules under ``root`` (docstrings and comments not scanned)."""
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        source = path.read_text()
        lines = source.splitlines()
        tree = ast.parse(source, filename=str(path))
        docs = _docstrings(tree)
        for node in ast.walk(tree):
            if not isinstance(node, ast.Constant) or id(node) in docs:
                continue
            if isinstance(node.value, str):
                texts = _NUMBER.findall(node.value)
            elif isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
                texts = [repr(node.value)]
            else:
                continue
            for text in texts:
                d = _decimal(text)
                homes = homed.get(_key(d), set()) if d is not None else set()
                if homes and rel not in homes:
                    span = range(node.lineno, (node.end_lineno or node.lineno) + 1)
                    line = next((k for k in span if text in lines[k - 1]), node.lineno)
                    found.append((rel, line, text, sorted(homes)))
    return found


HOMED = homed_values()


@pytest.mark.parametrize("value", NAMED_IN_ISSUE)
def test_the_issues_literals_are_homed(value):
    assert _key(_decimal(value)) in HOMED, value


def test_the_homes_have_their_values():
    """Each home contributes: a home whose values were lost would scan nothing."""
    every = set().union(*HOMED.values())
    assert every == set(HOME_MODULES) | set(HOME_TABLES) | set(HOME_DERIVED)
    assert len(HOMED) > 150, len(HOMED)  # measured 209 keys (the values and their roundings)


def test_no_stray_numbers():
    found = [f for f in strays(PKG, HOMED) if (f[0], f[2]) not in ALLOWED]
    assert not found, "numbers typed outside their home (use the name):\n" + "\n".join(
        f"laser_station/{rel}:{line}: {text} (home: {', '.join(homes)})"
        for rel, line, text, homes in found)


def test_every_allowed_stray_is_still_there():
    found = {(f[0], f[2]) for f in strays(PKG, HOMED)}
    assert set(ALLOWED) <= found, set(ALLOWED) - found


def test_the_scanner_finds_a_stray(tmp_path):
    """A module typing homed numbers: the scanner reports each one, and only those."""
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "stray.py").write_text(textwrap.dedent('''
        """Module docstring: 221.863 km and 86400 s are documentation, not scanned."""
        import argparse


        def days(t_s):
            """Days (t_s / 86400)."""
            return t_s / 86400.0


        def parser():
            p = argparse.ArgumentParser()
            p.add_argument("--altitude", help="the start, "
                           "221.863 km by default")  # the number on the second line
            p.add_argument("--x", help=f"{2.0:g} and 30 s and 0.5 are trivial, {days(1)}")
            return p


        RADIUS_km = 6378.137  # WGS84 in km: a homed value in another prefix
        J2 = -1.0826e-3  # a rounding of the homed J2, with a sign
        MU = 3.986e14  # a rounding to exactly MIN_DIGITS digits
        US_PER_DAY = 86_400_000_000
        NOT_HOMED = (1.2345678, 6378.135e3, 37.1)  # other values, SGP4's WGS72, too short
    '''))
    found = [(rel, line, text) for rel, line, text, _ in strays(tmp_path, HOMED)]
    assert sorted(found) == sorted([
        ("sub/stray.py", 8, "86400.0"),
        ("sub/stray.py", 14, "221.863"),
        ("sub/stray.py", 19, "6378.137"),
        ("sub/stray.py", 20, "0.0010826"),
        ("sub/stray.py", 21, "398600000000000.0"),
        ("sub/stray.py", 22, "86400000000"),
    ]), found


def test_the_scanner_flags_a_home_outside_itself(tmp_path):
    """The homes' own literals are strays anywhere else (the rule is not 'never in a home')."""
    for rel in HOME_MODULES:
        (tmp_path / Path(rel).name).write_text((PKG / rel).read_text())
    found = {text for _, _, text, _ in strays(tmp_path, HOMED)}
    assert {"6378137.0", "86400.0", "1.66e-10", "2440587.5"} <= found, found
