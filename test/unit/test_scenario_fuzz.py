"""Fuzzing the scenario input (issue 13): whatever a person types after ``--set KEY=`` or puts
in a scenario file, the answer is a scenario or one short line, never a traceback.

Hypothesis draws a key of the schema (or a misspelt one) and a value text from a corpus of the
ways input goes wrong: huge integers, exponents past the float range, deep nesting, long
strings, control characters, NaN and infinities, dates out of range, lists and mappings where
a number belongs. ``load_scenario`` must either accept it or raise ``ScenarioError`` with one
line of at most 300 characters that names the key; the command line must print exactly that
one line and exit 2.
"""

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from laser_station import cli
from laser_station.scenario import ScenarioError, load_scenario, schema_rows

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
KEYS = [row[0] for row in schema_rows()]

_BAD_TEXTS = st.one_of(
    st.integers(min_value=-10**500, max_value=10**500).map(str),
    st.sampled_from(["1e400", "-1e400", ".nan", ".inf", "-.inf", "nan", "0x1p9999", "1e-400",
                     "0001-01-01T00:00:00+01:00", "9999-12-31T23:59:60Z", "12:34:60Z",
                     "2025-13-01T00:00:00Z", "[1, 2", "{a: 1}", "[]", "{}", "null", "~",
                     "true", "yes", "'", '"', "\\x00", "&a [1]", "*a", "!!python/object:os.system",
                     "[[[[[[[[[[]]]]]]]]]]", "- - - -", ": :", "%YAML 1.1", "@", "`"]),
    st.integers(min_value=1, max_value=300).map(lambda n: "[" * n + "]" * n),
    st.integers(min_value=1, max_value=200_000).map(lambda n: "x" * n),
    st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=40),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=5).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
_KEYS = st.one_of(st.sampled_from(KEYS),
                  st.sampled_from(KEYS).map(lambda k: k + "x"),
                  st.text(alphabet="abcdefghij._", min_size=1, max_size=20))


def _check_message(exc: ScenarioError) -> str:
    text = str(exc)
    assert "\n" not in text and len(text) <= 300 - len("laser-station: error: "), text[:400]
    return text


@pytest.mark.slow  # 400 examples: about 5 s
@settings(max_examples=400, deadline=None)
@given(key=_KEYS, text=_BAD_TEXTS)
def test_any_override_is_a_scenario_or_one_short_line(key, text):
    try:
        load_scenario(DEFAULT, [f"{key}={text}"])
    except ScenarioError as exc:
        _check_message(exc)


@settings(max_examples=60, deadline=None)
@given(key=st.sampled_from(KEYS), text=_BAD_TEXTS)
def test_a_file_with_any_value_is_a_scenario_or_one_short_line(key, text, tmp_path_factory):
    section, name = key.split(".", 1)
    path = tmp_path_factory.mktemp("fuzz") / "s.yaml"
    path.write_text(f"{section}:\n  {name}: {text}\n", errors="surrogatepass")
    try:
        load_scenario(path)
    except ScenarioError as exc:
        _check_message(exc)


@pytest.mark.parametrize("text", [
    f"debris.mass_kg={10**400}", "orbit.epoch_utc=0001-01-01T00:00:00+01:00",
    "laser.intensity_W_m2=" + "[" * 5000 + "]" * 5000, "debris.shape=" + "x" * 100_000,
    "no_such_section.key=1", "laser.coupling_N_per_W", "=5"])
def test_command_line_prints_one_line_and_exits_2(text, tmp_path, capsys):
    code = cli.main(["simulate", str(DEFAULT), "--set", text, "--quiet", "--out",
                     str(tmp_path / "x")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and len(err[0]) <= 300, err
    assert err[0].startswith("laser-station: error: ")
    assert not (tmp_path / "x").exists()


def test_alias_bomb_and_huge_file_are_refused_at_once(tmp_path):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\ndebris:\n  shape: *a8\n")
    with pytest.raises(ScenarioError, match="aliases"):
        load_scenario(bomb)
    big = tmp_path / "big.yaml"
    big.write_text("debris:\n  shape: " + "y" * 2_000_000 + "\n")
    with pytest.raises(ScenarioError, match="at most 1000000"):
        load_scenario(big)
