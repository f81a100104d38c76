"""A catalogued target from a TLE or an OMM: the scenario keys, their refusals, the summary.

The element sets are those of test/reference/ (SGP4 verification set, Vallado et al. 2006).
"""

import json
import math
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from laser_station.physics import catalog
from laser_station.scenario import ScenarioError, build_scenario, load_scenario, with_overrides
from laser_station.sim import assembly, engine

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "test" / "reference"
DEFAULT = ROOT / "config" / "default.yaml"
EXAMPLE = ROOT / "config" / "examples" / "tle_target.yaml"
OMM_JSON = REF / "delta1_deb_06251_omm.json"
# 06251 DELTA 1 DEB, SGP4-VER.TLE (test/reference/sgp4_ver_subset.tle)
LINE1 = "1 06251U 62025E   06176.82412014  .00008885  00000-0  12808-3 0  3985"
LINE2 = "2 06251  58.0579  54.0425 0030035 139.1568 221.1854 15.56387291  6774"
EPOCH = "2006-06-25T19:46:43.980096Z"
TLE = {"orbit.tle_line1": LINE1, "orbit.tle_line2": LINE2}
ELEMENTS = ("altitude_km", "semi_major_axis_km", "eccentricity", "inclination_deg", "raan_deg",
            "arg_perigee_deg", "true_anomaly_deg")


def test_tle_target_starts_on_sgp4_at_the_element_epoch():
    s = load_scenario(None, TLE)
    assert s.orbit.epoch_utc == EPOCH  # the run's epoch, for the Earth rotation too
    assert all(getattr(s.orbit, k) is None for k in ELEMENTS)  # not used, not pretended
    es = catalog.parse_tle(LINE1, LINE2)
    assert np.array_equal(assembly.initial_state(s), catalog.teme_state(es, 0.0))
    rot = assembly.earth_rotation(s)
    assert rot.theta0_rad == assembly.earth_rotation(
        load_scenario(None, {"orbit.epoch_utc": EPOCH})).theta0_rad


def test_a_later_epoch_is_reached_with_sgp4():
    s = load_scenario(None, {**TLE, "orbit.epoch_utc": "2006-06-25T20:46:43.980096Z"})
    es = catalog.parse_tle(LINE1, LINE2)
    # tsince from whole days and day fractions: 3600 s to ~1e-11 s
    assert np.allclose(assembly.initial_state(s), catalog.teme_state(es, 3600.0), rtol=0,
                       atol=1e-6)


def test_the_scenario_round_trips_as_summary_json_and_as_ros_parameters():
    """to_dict (summary.json, the bag) and a ROS parameter file (every key, null as NaN) load
    back into the same scenario: null elements and the filled epoch are not "given" twice."""
    s = load_scenario(None, TLE)
    assert load_scenario(s.to_dict()) == s
    assert build_scenario(_as_a_node_reads_it(s)) == s
    plain = load_scenario(DEFAULT)  # and a scenario without a TLE: its TLE keys NaN
    assert build_scenario(_as_a_node_reads_it(plain)) == plain
    assert with_overrides(s, {"laser.coupling_N_per_W": 0.0}).orbit == s.orbit


def _as_a_node_reads_it(s) -> dict:
    """Every key as ros/nodes/base.py reads it back from the parameter file: null is written
    as NaN and comes back None only for nullable float keys."""
    from dataclasses import fields

    from laser_station.scenario import SECTIONS
    flat = {}
    for sec, cls in SECTIONS.items():
        for f in fields(cls):
            v = getattr(getattr(s, sec), f.name)
            if v is None and not (f.metadata["kind"] == "float" and f.metadata["nullable"]):
                v = math.nan
            flat[f"{sec}.{f.name}"] = v
    return flat


def test_omm_json_and_xml_load_as_the_tle():
    by_tle = load_scenario(None, TLE)
    for name in ("delta1_deb_06251_omm.json", "delta1_deb_06251_omm.xml"):
        s = load_scenario(None, {"orbit.omm_file": str(REF / name)})
        assert s.orbit.epoch_utc == EPOCH
        assert np.array_equal(assembly.initial_state(s), assembly.initial_state(by_tle))
        assert assembly.target_summary(s) == assembly.target_summary(by_tle)


def test_omm_path_is_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "elements.json").write_text(OMM_JSON.read_text())
    (tmp_path / "s.yaml").write_text("orbit:\n  omm_file: elements.json\n")
    s = load_scenario(tmp_path / "s.yaml")
    assert s.orbit.omm_file == str(tmp_path / "elements.json")


def test_target_summary_beside_our_ballistic_coefficient():
    s = load_scenario(None, TLE)
    t = assembly.target_summary(s)
    assert t["norad_id"] == 6251 and t["element_epoch_utc"] == EPOCH
    assert t["bstar_per_earth_radius"] == 0.12808e-3
    assert t["sgp4_ballistic_coefficient_m2_kg"] == pytest.approx(12.741621 * 0.12808e-3)
    # ours, from debris.*: Cd pi R^2 / m = 2.2 pi 0.05^2 / 0.1
    assert t["ballistic_coefficient_m2_kg"] == pytest.approx(2.2 * math.pi * 0.05**2 / 0.1)
    assert assembly.target_summary(load_scenario(DEFAULT)) == {}


def test_summary_has_the_target_only_with_a_tle():
    short = {"stop.max_duration_s": 60.0}
    with_tle = engine.simulate(load_scenario(None, {**TLE, **short}), record=False).summary()
    assert with_tle["target"]["norad_id"] == 6251
    assert list(with_tle)[-2:] == ["target", "scenario"]
    assert "target" not in engine.simulate(load_scenario(DEFAULT, short), record=False).summary()
    ref = engine.simulate_reference(load_scenario(None, {**TLE, **short})).summary()
    assert ref["target"] == with_tle["target"]


def test_example_scenario_is_a_catalogued_object_over_the_thesis_station():
    s = load_scenario(EXAMPLE)
    assert assembly.target_summary(s)["norad_id"] == 6251
    base = load_scenario(DEFAULT)
    assert (s.station, s.laser, s.debris) == (base.station, base.laser, base.debris)


def _bad(line: str, column: int, char: str) -> str:
    return line[:column - 1] + char + line[column:]


def _checksummed(line: str) -> str:
    return line[:68] + str(catalog.tle_checksum(line))


SLOW_LINE2 = _checksummed(LINE2[:52] + " 0.01000000" + LINE2[63:])  # 0.01 rev/day
DAY_366_OF_2006 = _checksummed(LINE1[:18] + "06366.50000000" + LINE1[32:])
DAY_366_OF_2004 = _checksummed(LINE1[:18] + "04366.50000000" + LINE1[32:])

BAD = [
    ({"orbit.tle_line2": _bad(LINE2, 69, "5")},
     "orbit.tle_line2 = '2 06251 ", "column 69: checksum 5, but columns 1-68 give 4"),
    ({"orbit.tle_line2": LINE1},
     "orbit.tle_line2 = '1 06251U", "column 1: the line number is '1', expected '2'"),
    ({"orbit.altitude_km": 300.0},
     "orbit.altitude_km = 300.0; expected none of these with a TLE", "remove it"),
    ({"orbit.tle_line2": None},
     "orbit.tle_line2 = None; expected the TLE's other line", "a TLE is two lines"),
    ({"orbit.epoch_utc": "2006-06-25T00:00:00Z"},
     "orbit.epoch_utc = '2006-06-25T00:00:00Z'; expected at or after the TLE's element epoch "
     "2006-06-25T19:46:43.980096Z", "leave orbit.epoch_utc out"),
    ({"orbit.tle_line1": None, "orbit.tle_line2": None, "orbit.omm_file": "no/such.json"},
     "orbit.omm_file = 'no/such.json'; does not exist", "CCSDS OMM"),
    ({"orbit.omm_file": str(OMM_JSON)},
     "orbit.omm_file = ", "expected null with a TLE"),
    ({"orbit.tle_line1": LINE1[:-1]},
     "orbit.tle_line1 = ", "the line is 68 characters long; expected 69"),
    ({"orbit.tle_line2": "2 06252" + LINE2[7:68] + "5"},
     "orbit.tle_line2 = ", "columns 3-7: satellite number '06252', but line 1 has '06251'"),
    ({"orbit.tle_line2": _bad(LINE2, 30, "x")},
     "orbit.tle_line2 = ", "columns 27-33: eccentricity '003x035' is not 7 digits"),
    ({"orbit.tle_line1": _bad(LINE1, 25, ":")},
     "orbit.tle_line1 = ", "columns 21-32: epoch day of year '176.:2412014' is not a number"),
    ({"stop.perigee_altitude_km": 400.0},
     "stop.perigee_altitude_km = 400.0; expected at least 1 m below the initial perigee "
     "altitude 382.380 km",
     ""),
    # issue 19: an empty line or a nonsense mean motion or epoch day
    ({"orbit.tle_line1": ""}, "orbit.tle_line1 = ''; expected a TLE line of 69 characters",
     "or null (not an empty string)"),
    ({"orbit.tle_line1": None, "orbit.tle_line2": None, "orbit.omm_file": ""},
     "orbit.omm_file = ''; expected a file path, or null", "not an empty string"),
    ({"orbit.tle_line2": SLOW_LINE2}, "orbit.tle_line2 = '2 06251 ",
     "perigee altitude is 902,095 km, expected at most 100000 km"),
    ({"orbit.tle_line1": DAY_366_OF_2006}, "orbit.tle_line1 = '1 06251U",
     "columns 21-32: epoch day of year 366.50000000 is out of range; expected "
     "1 <= value < 366 (2006 has 365 days)"),
]


@pytest.mark.parametrize("override, start, fragment", BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_catalogue_input_refused_in_one_line(override, start, fragment):
    with pytest.raises(ScenarioError) as info:
        load_scenario(None, {**TLE, **override})
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(start) and fragment in msg, msg


def test_default_yaml_plus_a_tle_names_every_element_it_sets():
    with pytest.raises(ScenarioError) as info:
        load_scenario(DEFAULT, TLE)
    assert str(info.value).startswith("orbit.altitude_km = 221.863, orbit.inclination_deg = "
                                      "65.0, orbit.raan_deg = 79.94, orbit.true_anomaly_deg = "
                                      "32.37; expected none of these with a TLE"), info.value


def test_omm_without_mean_motion(tmp_path):
    data = json.loads(OMM_JSON.read_text())
    del data[0]["MEAN_MOTION"]
    (tmp_path / "o.json").write_text(json.dumps(data))
    with pytest.raises(ScenarioError, match=r"^orbit\.omm_file = '.*o\.json'; lacks MEAN_MOTION "
                                            r"\(mean motion, rev/day\), which SGP4 needs$"):
        load_scenario(None, {"orbit.omm_file": str(tmp_path / "o.json")})


def test_omm_of_another_theory_or_of_many_objects(tmp_path):
    data = json.loads(OMM_JSON.read_text())
    (tmp_path / "two.json").write_text(json.dumps(data * 2))
    with pytest.raises(ScenarioError, match="holds 2 element sets; expected one"):
        load_scenario(None, {"orbit.omm_file": str(tmp_path / "two.json")})
    xml = (REF / "delta1_deb_06251_omm.xml").read_text().replace(">SGP4<", ">SGP4-XP<")
    (tmp_path / "xp.xml").write_text(xml)
    with pytest.raises(ScenarioError, match="MEAN_ELEMENT_THEORY = 'SGP4-XP'; expected 'SGP4'"):
        load_scenario(None, {"orbit.omm_file": str(tmp_path / "xp.xml")})


def _simulate(tmp_path, *sets):
    """``laser-station simulate`` of a scenario of defaults with ``--set`` items."""
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text("stop:\n  max_duration_s: 600.0\n")
    args = [a for item in sets for a in ("--set", item)]
    return subprocess.run([sys.executable, "-m", "laser_station.cli", "simulate", str(scenario),
                           *args, "--out", str(tmp_path / "out"), "--quiet"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


@pytest.fixture(scope="module")
def no_mean_motion(tmp_path_factory):
    data = json.loads(OMM_JSON.read_text())
    del data[0]["MEAN_MOTION"]
    path = tmp_path_factory.mktemp("omm") / "no_mean_motion.json"
    path.write_text(json.dumps(data))
    return path


CLI_BAD = [
    (["orbit.tle_line1=" + LINE1, "orbit.tle_line2=" + _bad(LINE2, 69, "5")],
     "orbit.tle_line2 = ", "column 69: checksum"),
    (["orbit.tle_line1=" + LINE1, "orbit.tle_line2=" + LINE1],
     "orbit.tle_line2 = ", "column 1: the line number is '1', expected '2'"),
    (["orbit.tle_line1=" + LINE1, "orbit.tle_line2=" + LINE2, "orbit.altitude_km=300"],
     "orbit.altitude_km = 300.0; ", "expected none of these with a TLE"),
    (["orbit.tle_line1=" + LINE1], "orbit.tle_line2 = None; ", "a TLE is two lines"),
    (["orbit.tle_line1=" + LINE1, "orbit.tle_line2=" + LINE2,
      "orbit.epoch_utc=2006-06-01T00:00:00Z"],
     # YAML reads the time itself; the schema gives it back in ISO form
     "orbit.epoch_utc = '2006-06-01T00:00:00+00:00'; ", "expected at or after the TLE's element"),
    (["orbit.omm_file=no_such_file.json"],
     "orbit.omm_file = 'no_such_file.json'; ", "does not exist"),
    (["orbit.omm_file={no_mean_motion}"], "orbit.omm_file = ", "lacks MEAN_MOTION"),
]


@pytest.mark.parametrize("sets, start, fragment", CLI_BAD,
                         ids=["checksum", "line1_as_line2", "tle_and_altitude", "line1_alone",
                              "epoch_before", "omm_missing", "omm_no_mean_motion"])
def test_cli_refuses_bad_catalogue_input_with_exit_2(tmp_path, no_mean_motion, sets, start,
                                                     fragment):
    proc = _simulate(tmp_path, *[s.format(no_mean_motion=no_mean_motion) for s in sets])
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].startswith("laser-station: error: " + start) and fragment in lines[0], \
        lines[0]
    assert not (tmp_path / "out").exists()


def test_overriding_the_element_set_takes_the_new_sets_epoch():
    """with_overrides swapping the TLE (a sweep over targets) re-derives the epoch from the new
    element set, unless the override gives one."""
    s = load_scenario(None, TLE)
    line1 = "1 28057U 03049A   06177.78615833  .00000060  00000-0  35940-4 0  1836"
    line2 = "2 28057  98.4283 247.6961 0000884  88.1964 271.9322 14.35478080140550"
    other = with_overrides(s, {"orbit.tle_line1": line1, "orbit.tle_line2": line2})
    assert other.orbit.epoch_utc.startswith("2006-06-26T18:52:")  # day 177.786 of 2006
    assert with_overrides(s, {"laser.coupling_N_per_W": 0.0}).orbit.epoch_utc == EPOCH
    later = with_overrides(s, {"orbit.tle_line1": line1, "orbit.tle_line2": line2,
                               "orbit.epoch_utc": "2006-06-27T00:00:00Z"})
    assert later.orbit.epoch_utc == "2006-06-27T00:00:00Z"


# --- issue 19: nonsense element sets are one line, never a traceback or a default orbit -------

def test_day_366_of_a_leap_year_is_its_last_day():
    s = load_scenario(None, {**TLE, "orbit.tle_line1": DAY_366_OF_2004})
    assert s.orbit.epoch_utc == "2004-12-31T12:00:00.000000Z"


def _omm_with(tmp_path, **fields) -> Path:
    data = json.loads(OMM_JSON.read_text())
    data[0].update(fields)
    path = tmp_path / "o.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("fields, fragment", [
    ({"MEAN_MOTION": int("1" * 400)},
     "MEAN_MOTION = 1111111111111111111111111111111111111111... is out of range; expected "
     "0 <= value <= 20"),
    ({"MEAN_MOTION": True}, "MEAN_MOTION = True is not a number"),
    ({"MEAN_MOTION": 0.01}, "the start's perigee altitude is 902,095 km, expected at most"),
    ({"BSTAR": int("9" * 400)}, "BSTAR = 9999999999999999999999999999999999999999... is out "
                                "of range; expected a finite number"),
    ({"NORAD_CAT_ID": 10**20}, "NORAD_CAT_ID = 100000000000000000000 is out of range; "
                               "expected 0 <= value <= 339999"),
    ({"ELEMENT_SET_NO": 1e30}, "ELEMENT_SET_NO = 1e+30 is out of range; expected 0 <= value "
                               "<= 2147483647"),
    ({"REV_AT_EPOCH": 10**25}, "REV_AT_EPOCH = 10000000000000000000000000 is out of range"),
    ({"REV_AT_EPOCH": "12x"}, "REV_AT_EPOCH = '12x' is not an integer; expected 0 <= value"),
    ({"EPOCH": "0001-01-01T00:00:00"}, "EPOCH = '0001-01-01T00:00:00' is out of range; "
                                       "expected 1957 or later"),
    ({"EPOCH": "9999-12-31T23:59:59-14:00"}, "EPOCH = '9999-12-31T23:59:59-14:00' is not an "
                                             "ISO 8601 UTC time"),
], ids=["mean_motion_400_digits", "mean_motion_true", "mean_motion_0.01", "bstar_400_digits",
        "norad_1e20", "element_set_1e30", "rev_1e25", "rev_not_integer", "epoch_year_1",
        "epoch_year_10000"])
def test_nonsense_omm_fields_refused_in_one_line(tmp_path, fields, fragment):
    path = _omm_with(tmp_path, **fields)
    with pytest.raises(ScenarioError) as info:
        load_scenario(None, {"orbit.omm_file": str(path)})
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("orbit.omm_file = ") and fragment in msg, msg


def test_an_omm_nested_deep_is_one_line(tmp_path):
    for text, what in (("[" * 100_000 + "]" * 100_000, "is JSON nested too deep"),
                       ("<a>" * 100_000 + "</a>" * 100_000, "holds no element set")):
        path = tmp_path / "deep.txt"
        path.write_text(text)
        with pytest.raises(ScenarioError) as info:
            load_scenario(None, {"orbit.omm_file": str(path)})
        msg = str(info.value)
        assert "\n" not in msg and msg.startswith("orbit.omm_file = "), msg
        assert what in msg, msg


@pytest.mark.parametrize("yaml_text, sets, start", [
    ("orbit:\n  omm_file: ''\n", [], "orbit.omm_file = ''; expected a file path"),
    ("stop:\n  max_duration_s: 600.0\n", ["orbit.omm_file="], "orbit.omm_file = ''"),
    ("orbit:\n  tle_line1: ''\n  tle_line2: ''\n", [], "orbit.tle_line1 = ''; expected a TLE"),
], ids=["omm_file_in_yaml", "omm_file_by_set", "tle_lines_in_yaml"])
def test_cli_refuses_an_empty_element_set_key(tmp_path, capsys, yaml_text, sets, start):
    from laser_station import cli
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml_text)
    args = ["simulate", str(scenario), *[a for x in sets for a in ("--set", x)], "--quiet",
            "--out", str(tmp_path / "out")]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("laser-station: error: " + start), err
    assert not (tmp_path / "out").exists()
