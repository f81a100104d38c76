"""atmosphere.space_weather_file: CelesTrak's SW-All.csv read into NRLMSIS's daily inputs.

The fixture test/data/sw_format_fixture.csv is a format fixture (invented, plausible values in
CelesTrak's 31 columns; see test/data/README.md): 2024-12-01 to 2025-01-15, the last five days
predicted (PRD), a radio burst of 452.3 sfu on 2024-12-20, two monthly (PRM) rows.
"""

import csv
from datetime import date
from pathlib import Path
import subprocess
import sys
import warnings

import numpy as np
import pytest

from laser_station.physics.frames import julian_date_from_iso
from laser_station.physics.nrlmsis import (
    NrlmsisPoint,
    SpaceWeatherError,
    nrlmsis_density_kg_m3,
    read_space_weather_csv,
)
from laser_station.scenario import ScenarioError, load_scenario
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
FIXTURE = ROOT / "test" / "data" / "sw_format_fixture.csv"
MSIS = ["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=150",
        "atmosphere.ap=15"]
FILE = ["atmosphere.model=nrlmsis", f"atmosphere.space_weather_file={FIXTURE}"]
UNIX0 = date(1970, 1, 1)


def _rows(path=FIXTURE):
    with open(path, newline="") as fh:
        return {r["DATE"]: r for r in csv.DictReader(fh)}


def _day(iso):
    return (date.fromisoformat(iso) - UNIX0).days


def test_reader_applies_nrlmsis_conventions():
    """Day D: F10.7 observed on D - 1 (not the adjusted flux), the 81-day F10.7 centred on D
    and the daily Ap of D, as in the file's own columns."""
    sw = read_space_weather_csv(FIXTURE)
    rows = _rows()
    f107, f107a, ap = sw.on_day(_day("2025-01-01"))
    assert f107 == float(rows["2024-12-31"]["F10.7_OBS"]) != float(rows["2025-01-01"]["F10.7_OBS"])
    assert f107 != float(rows["2024-12-31"]["F10.7_ADJ"])
    assert f107a == float(rows["2025-01-01"]["F10.7_OBS_CENTER81"])
    assert ap == float(rows["2025-01-01"]["AP_AVG"]) == 47.0  # a storm day in the fixture
    # The file's first date serves only the next day; PRD days are used, PRM rows are not.
    assert sw.day_range == (_day("2024-12-02"), _day("2025-01-15"))
    assert sw.on_day(_day("2025-01-15"))[2] == float(rows["2025-01-15"]["AP_AVG"])
    # A radio burst (452.3 sfu on 2024-12-20) is no EUV proxy: the next day gets the 81-day
    # mean instead (pymsis's rule: F10.7 > 400 sfu).
    assert float(rows["2024-12-20"]["F10.7_OBS"]) == 452.3
    assert sw.on_day(_day("2024-12-21"))[0] == float(rows["2024-12-20"]["F10.7_OBS_CENTER81"])


def test_reader_equals_pymsis_reading_the_same_file(monkeypatch):
    """pymsis 0.13's own reader of SW-All.csv (utils.get_f107_ap, pointed at the fixture
    without downloading) gives the same F10.7, F10.7a and daily Ap for every day."""
    from pymsis import utils
    monkeypatch.setattr(utils, "_SPACE_WEATHER", utils._SpaceWeatherState(FIXTURE))
    days = np.arange(np.datetime64("2024-12-02"), np.datetime64("2025-01-16"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pymsis warns about the fixture's predicted days
        f107, f107a, ap = utils.get_f107_ap(days + np.timedelta64(12, "h"))
    sw = read_space_weather_csv(FIXTURE)
    ours = np.array([sw.on_day(int(d)) for d in days.astype(int)])
    assert np.array_equal(ours[:, 0], f107)
    assert np.array_equal(ours[:, 1], f107a)
    assert np.array_equal(ours[:, 2], ap[:, 0])


def test_point_switches_the_activity_at_midnight_utc():
    sw = read_space_weather_csv(FIXTURE)
    jd = julian_date_from_iso("2024-12-31T23:00:00Z")
    point = NrlmsisPoint(jd, space_weather=sw)
    for t_s, day in ((3599.0, "2024-12-31"), (3601.0, "2025-01-01"), (90000.0, "2025-01-02")):
        f107, f107a, ap = sw.on_day(_day(day))
        want = nrlmsis_density_kg_m3(jd, t_s, 40.0, 10.0, 250e3, f107, f107a, ap)
        assert point.density_kg_m3(t_s, 40.0, 10.0, 250e3) == want
    # The two days' activities differ, so the densities do (Ap 47 on 2025-01-01).
    assert point.density_kg_m3(3599.0, 40.0, 10.0, 250e3) != point.density_kg_m3(
        3601.0, 40.0, 10.0, 250e3)


def _constant_file(tmp_path, f107=150.0, f107a=150.0, ap=15):
    """A file in the fixture's format whose every day has the given activity."""
    lines = FIXTURE.read_text().splitlines()
    head = lines[0].split(",")
    out = [lines[0]]
    for line in lines[1:]:
        row = dict(zip(head, line.split(",")))
        if row["F10.7_DATA_TYPE"] == "PRM":
            continue
        row.update({"F10.7_OBS": f"{f107:.1f}", "F10.7_OBS_CENTER81": f"{f107a:.1f}",
                    "AP_AVG": str(ap), "F10.7_DATA_TYPE": "OBS"})
        out.append(",".join(row[h] for h in head))
    path = tmp_path / "sw_constant.csv"
    path.write_text("\n".join(out) + "\n")
    return path


def test_a_file_of_the_constants_gives_the_constants_density_and_run(tmp_path):
    path = _constant_file(tmp_path)
    const = load_scenario(DEFAULT, MSIS)
    filed = load_scenario(DEFAULT, ["atmosphere.model=nrlmsis",
                                    f"atmosphere.space_weather_file={path}"])
    a, b = assembly.make_drag(const), assembly.make_drag(filed)
    y = assembly.initial_state(const)
    for t_s in (0.0, 5000.0, 90000.0, 200000.0):
        assert a.density_kg_m3(t_s, y[:3]) == b.density_kg_m3(t_s, y[:3])
    assert np.array_equal(assembly.atmosphere_table(const)[1],
                          assembly.atmosphere_table(filed)[1])
    ra, rb = engine.simulate(const, record=False), engine.simulate(filed, record=False)
    assert ra.deorbited and ra.deorbit_time_s == rb.deorbit_time_s


def test_the_table_uses_the_epoch_days_values():
    s = load_scenario(DEFAULT, FILE)
    f107, f107a, ap = read_space_weather_csv(FIXTURE).on_day(_day("2025-01-01"))
    c = load_scenario(DEFAULT, ["atmosphere.model=nrlmsis", f"atmosphere.f107_sfu={f107}",
                                f"atmosphere.f107a_sfu={f107a}", f"atmosphere.ap={ap}"])
    assert np.array_equal(assembly.atmosphere_table(s)[1], assembly.atmosphere_table(c)[1])


def test_the_path_is_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "sw.csv").write_text(FIXTURE.read_text())
    scen = tmp_path / "s.yaml"
    scen.write_text("atmosphere:\n  model: nrlmsis\n  space_weather_file: sw.csv\n")
    s = load_scenario(scen)
    assert s.atmosphere.space_weather_file == str(tmp_path / "sw.csv")


def test_file_and_constants_together_is_refused():
    with pytest.raises(ScenarioError, match=r"^atmosphere.f107_sfu = 150.0; expected null with "
                       r"atmosphere.space_weather_file .*: drop atmosphere.f107_sfu, "
                       r"atmosphere.f107a_sfu, atmosphere.ap or the file$"):
        load_scenario(DEFAULT, MSIS + [f"atmosphere.space_weather_file={FIXTURE}"])
    with pytest.raises(ScenarioError, match=r"^atmosphere.ap = 9.0; expected null"):
        load_scenario(DEFAULT, FILE + ["atmosphere.ap=9"])


@pytest.mark.parametrize("epoch, missing, needs", [
    ("2025-01-14T00:00:00Z", "2025-01-16", "2025-01-14 to 2025-01-19"),
    ("2024-12-01T06:00:00Z", "2024-12-01", "2024-12-01 to 2024-12-06"),
])
def test_dates_outside_the_file_name_the_file_the_date_and_its_range(epoch, missing, needs):
    with pytest.raises(ScenarioError) as exc:
        load_scenario(DEFAULT, FILE + [f"orbit.epoch_utc={epoch}"])
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(f"atmosphere.space_weather_file = {str(FIXTURE)!r}; has no values "
                          f"for {missing}; its days run from 2024-12-02 to 2025-01-15")
    assert f"the run needs {needs}: extend the file or shorten stop.max_duration_s" in msg


@pytest.mark.parametrize("text, error", [
    (None, "no such file"),
    ("", "is empty"),
    ("DATE,AP,F10.7_OBS,F10.7_OBS_CENTER81\n2025-01-01,3,150,150\n",
     "has no column AP_AVG in its header"),
    ("DATE,AP_AVG,F10.7_OBS,F10.7_OBS_CENTER81\n2025-01-01,3,150,150\n2025-01-02,x,150,150\n",
     "line 3: AP_AVG = 'x' is not a number"),
    ("DATE,AP_AVG,F10.7_OBS,F10.7_OBS_CENTER81\n2025-01-02,3,150,150\n2025-01-01,3,150,150\n",
     "line 3: DATE = '2025-01-01' does not follow 2025-01-02"),
    ("DATE,AP_AVG,F10.7_OBS,F10.7_OBS_CENTER81\n01/02/2025,3,150,150\n",
     "line 2: DATE = '01/02/2025' is not a date YYYY-MM-DD"),
])
def test_bad_files_are_one_line_errors(tmp_path, text, error):
    path = tmp_path / "sw.csv"
    if text is not None:
        path.write_text(text)
    with pytest.raises(SpaceWeatherError, match=error):
        read_space_weather_csv(path)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(DEFAULT, ["atmosphere.model=nrlmsis",
                                f"atmosphere.space_weather_file={path}"])
    assert str(exc.value).startswith(f"atmosphere.space_weather_file = {str(path)!r}; {error}")
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("ap, f107, f107a, fragment", [
    (3, 150, 1e6, "its f107a_sfu on the epoch day is 1e+06, expected a number, 60 <= value "
                  "<= 300 sfu (as atmosphere.f107a_sfu: NRLMSIS's domain)"),
    (1e9, 150, 150, "its ap on the epoch day is 1e+09"),
    (3, -5, -5, "its f107_sfu on the epoch day is -5"),
], ids=["f107a_1e6", "ap_1e9", "both_minus_5"])
def test_a_file_past_nrlmsis_domain_on_the_epoch_day_is_one_line(tmp_path, ap, f107, f107a,
                                                                 fragment):
    """Issue 19: such a file's day ended in 'ValueError: ... no exponential band fits'."""
    path = tmp_path / "sw.csv"
    days = [f"2024-12-{d}" for d in range(28, 32)] + [f"2025-01-{d:02d}" for d in range(1, 11)]
    path.write_text("DATE,AP_AVG,F10.7_OBS,F10.7_OBS_CENTER81\n"
                    + "".join(f"{day},{ap},{f107},{f107a}\n" for day in days))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(DEFAULT, [*FILE[:1], f"atmosphere.space_weather_file={path}"])
    msg = str(exc.value)
    assert msg.startswith(f"atmosphere.space_weather_file = {str(path)!r}; ") and fragment in msg
    assert "\n" not in msg


def test_cli_exits_2_with_one_line_for_a_bad_file(tmp_path):
    bad = tmp_path / "sw.csv"
    bad.write_text("DATE,AP_AVG\n2025-01-01,3\n")
    out = subprocess.run([sys.executable, "-m", "laser_station.cli", "simulate", str(DEFAULT),
                          "--set", "atmosphere.model=nrlmsis", "--set",
                          f"atmosphere.space_weather_file={bad}", "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "has no column F10.7_OBS" in lines[0], out.stderr
