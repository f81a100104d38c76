"""The input corpus of issue 19: the scenario fuzz extended to the surface added since issue 13.

Generated cases over TLE lines, OMM files (JSON and XML), ``stations:`` lists, the pulsed
laser's keys, NRLMSIS activity and space-weather files, ``sweep``/``montecarlo`` arguments,
``passes`` and ``budget`` arguments and odd ``--out``/``--csv`` paths, each one command line
run in process (``cli.main``). Every case must end either accepted or as one line
``laser-station: error: ...`` of at most 300 characters with exit 2 (argparse's own refusal of
a flag's type ends in its ``laser-station CMD: error:`` line, exit 2), never a traceback, a
warning or a second line. A case the corpus knows to be nonsense must be refused (and the line
must name what it refuses); a case it knows to be valid must be accepted.

Validation without stepping where that suffices: ``simulate`` steps at most 60 simulated
seconds (enough to build every model the run needs) and writes nothing; a study and ``run``
are stopped where they would start their runs; ``passes`` and ``budget`` compute for real over
short spans.
"""

from dataclasses import replace
import json
from pathlib import Path
import re

import pytest

from laser_station import cli, studies
from laser_station.commands import common
from laser_station.physics.catalog import tle_checksum
from laser_station.scenario import MAX_STATIONS
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
TLE_EXAMPLE = ROOT / "config" / "examples" / "tle_target.yaml"
NETWORK = ROOT / "config" / "examples" / "network.yaml"
REF = ROOT / "test" / "reference"
OMM_JSON = json.loads((REF / "delta1_deb_06251_omm.json").read_text())[0]
OMM_XML = (REF / "delta1_deb_06251_omm.xml").read_text()
# 06251 DELTA 1 DEB, SGP4-VER.TLE (test/reference/sgp4_ver_subset.tle)
LINE1 = "1 06251U 62025E   06176.82412014  .00008885  00000-0  12808-3 0  3985"
LINE2 = "2 06251  58.0579  54.0425 0030035 139.1568 221.1854 15.56387291  6774"

BAD, OK, ANY = "bad", "ok", "any"  # must be refused; must be accepted; either
ERROR = re.compile(r"^laser-station: error: ")
ARGPARSE_ERROR = re.compile(r"^laser-station [a-z-]+: error: argument ")


class Case:
    """One command line: ``argv`` (``{w}`` is the case's folder), the files it needs there
    (name -> text or bytes), what it must give, and what a refusal's line must contain."""

    def __init__(self, group, expect, argv, files=None, names=()):
        self.group, self.expect, self.argv = group, expect, list(argv)
        self.files, self.names = files or {}, tuple(names)


CASES: list[Case] = []


def case(*args, **kw):
    CASES.append(Case(*args, **kw))


def simulate(*argv, scenario=DEFAULT):
    return ["simulate", str(scenario), *argv, "--quiet", "--out", "{w}/out"]


# --- TLE lines ---------------------------------------------------------------------------------

def with_checksum(line: str) -> str:
    return line[:68] + str(tle_checksum(line))


def put(line: str, a: int, b: int, text: str, checksum: bool = True) -> str:
    """``line`` with columns a-b (1-based, inclusive) replaced by ``text`` right-justified."""
    new = line[:a - 1] + text.rjust(b - a + 1)[-(b - a + 1):] + line[b:]
    return with_checksum(new) if checksum else new


def tle(line1=LINE1, line2=LINE2, expect=BAD, names=()):
    case("tle", expect, simulate("--set", f"orbit.tle_line1={line1}", "--set",
                                 f"orbit.tle_line2={line2}", scenario=TLE_EXAMPLE), names=names)


tle(expect=OK)
for text, names in (("", "orbit.tle_line1"), ("   ", "orbit.tle_line1"),
                    ("null", "orbit.tle_line1"), ("1", "orbit.tle_line1"),
                    (LINE1[:68], "orbit.tle_line1"), (LINE1 + "0", "orbit.tle_line1"),
                    (LINE2, "orbit.tle_line1"), ("x" * 69, "orbit.tle_line1"),
                    ("9" * 69, "orbit.tle_line1"), ("9" * 5000, "orbit.tle_line1"),
                    (LINE1.replace(" ", "\t"), "orbit.tle_line1"),
                    (LINE1.replace("U", "Ü"), "orbit.tle_line1")):
    tle(line1=text, names=[names])
for text in ("", "   ", "0", LINE2[:60], LINE1, "2" * 69):
    tle(line2=text, names=["orbit.tle_line2"])
for k in range(10):  # every wrong checksum digit
    if str(k) != LINE1[68]:
        tle(line1=LINE1[:68] + str(k), names=["orbit.tle_line1", "checksum"])
    if str(k) != LINE2[68]:
        tle(line2=LINE2[:68] + str(k), names=["orbit.tle_line2", "checksum"])
# Mean motion, rev/day (columns 53-63): out of range, or an orbit far past the schema's.
for text, expect in (("0.00000000", BAD), ("0.01000000", BAD), ("0.10000000", BAD),
                     ("20.00000001", BAD), ("25.00000000", BAD), ("99.99999999", BAD),
                     ("-15.5638729", BAD), ("1.5638729e1", BAD), ("nan", BAD), ("inf", BAD),
                     ("17.00000000", BAD), ("15.56387291", OK), ("14.00000000", OK)):
    tle(line2=put(LINE2, 53, 63, text), expect=expect, names=["orbit.tle_line2"])
# The epoch (columns 19-32): day 366.5 of a common year, day 0, past any year.
for text, expect in (("06366.50000000", BAD), ("06365.99999999", OK), ("04366.50000000", OK),
                     ("06000.00000000", BAD), ("06000.50000000", BAD), ("06367.00000000", BAD),
                     ("06999.99999999", BAD), ("00366.50000000", OK), ("99366.50000000", BAD),
                     ("57001.00000000", ANY), ("56366.99999999", ANY), ("0617.682412014", OK),
                     ("06176.8241201x", BAD), ("-6176.82412014", BAD)):
    tle(line1=put(LINE1, 19, 32, text), expect=expect, names=["orbit.tle_line1"])
# Huge and odd numbers in every field.
for a, b, text in ((34, 43, "9.99999999"), (34, 43, "-.99999999"), (45, 52, " 99999+9"),
                   (45, 52, "-99999-9"), (54, 61, " 99999+9"), (54, 61, "-99999+9"),
                   (54, 61, "99999999"), (63, 63, "x"), (65, 68, "9x99")):
    tle(line1=put(LINE1, a, b, text), expect=ANY, names=["orbit.tle_line1"])
for a, b, text, expect in ((9, 16, "180.0001", BAD), (9, 16, "999.9999", BAD),
                           (9, 16, "180.0000", ANY), (18, 25, "360.0001", BAD),
                           (27, 33, "9999999", BAD), (27, 33, "0000000", OK),
                           (27, 33, "9.99999", BAD), (35, 42, "-10.0000", BAD),
                           (44, 51, "999.9999", BAD), (64, 68, "99999", OK),
                           (3, 7, "06252", BAD), (3, 7, "Z9999", BAD), (3, 7, "I0000", BAD)):
    tle(line2=put(LINE2, a, b, text), expect=expect, names=["orbit.tle_line2"])
for text in ("00000", "A0251", "Z9999"):  # the same (Alpha-5) number on both lines
    tle(line1=put(LINE1, 3, 7, text), line2=put(LINE2, 3, 7, text), expect=ANY)
case("tle", BAD, simulate("--set", f"orbit.tle_line1={LINE1}", scenario=DEFAULT),
     names=["orbit."])
case("tle", BAD, simulate("--set", "orbit.tle_line2=null", scenario=TLE_EXAMPLE),
     names=["orbit.tle_line2"])
case("tle", BAD, simulate("--set", "orbit.altitude_km=400", scenario=TLE_EXAMPLE),
     names=["orbit.altitude_km"])
for epoch, expect in (("2006-06-25T19:46:43Z", BAD), ("2006-06-26T00:00:00Z", OK),
                      ("2106-06-26T00:00:00Z", ANY), ("9999-12-31T23:59:59Z", ANY),
                      ("0001-01-01T00:00:00Z", BAD)):
    case("tle", expect, simulate("--set", f"orbit.epoch_utc={epoch}", scenario=TLE_EXAMPLE),
         names=["orbit.epoch_utc"])

# --- OMM files, JSON and XML -------------------------------------------------------------------

OMM_SCENARIO = "orbit:\n  omm_file: {name}\nstop:\n  perigee_altitude_km: 120.0\n"


def omm(text, name="o.json", expect=BAD, names=("orbit.omm_file",), scenario=None):
    files = {name: text, "s.yaml": scenario or OMM_SCENARIO.format(name=name)}
    case("omm", expect, ["simulate", "{w}/s.yaml", "--quiet", "--out", "{w}/out"],
         files=files, names=names)


def omm_json(**fields):
    record = dict(OMM_JSON)
    for key, value in fields.items():
        if value is _DROP:
            record.pop(key)
        else:
            record[key] = value
    return json.dumps([record])


def omm_xml(field, text):
    return re.sub(rf"<{field}>[^<]*</{field}>", f"<{field}>{text}</{field}>", OMM_XML)


_DROP = object()
HUGE = int("9" * 400)
omm(omm_json(), expect=OK)
omm(OMM_XML, "o.xml", expect=OK)
NUMERIC = ("MEAN_MOTION", "ECCENTRICITY", "INCLINATION", "RA_OF_ASC_NODE", "ARG_OF_PERICENTER",
           "MEAN_ANOMALY", "BSTAR", "MEAN_MOTION_DOT", "MEAN_MOTION_DDOT")
COUNTERS = ("NORAD_CAT_ID", "ELEMENT_SET_NO", "REV_AT_EPOCH", "EPHEMERIS_TYPE")
for field in NUMERIC + COUNTERS:
    # Nonsense in any number: huge digits, a bool, text, a list, a mapping, 1e308.
    for value in (HUGE, -HUGE, True, False, "abc", [1], {"a": 1}, 1e308, -1e308, "NaN",
                  "Infinity", "1e400"):
        omm(omm_json(**{field: value}), names=["orbit.omm_file", field])
    for value in ("9" * 400, "true", "nan", "-inf", "1e400", "0x10", "1,5"):
        omm(omm_xml(field, value), "o.xml", names=["orbit.omm_file", field])
for field in ("EPOCH", "MEAN_MOTION", "ECCENTRICITY", "INCLINATION", "BSTAR"):
    omm(omm_json(**{field: _DROP}), names=["orbit.omm_file", field])
    omm(omm_json(**{field: None}), names=["orbit.omm_file", field])
    omm(omm_json(**{field: ""}), names=["orbit.omm_file", field])
for epoch, expect in (("0001-01-01T00:00:00", BAD), ("1956-12-31T23:59:59", BAD),
                      ("9999-12-31T23:59:59", ANY), ("2006-02-30T00:00:00", BAD),
                      ("2006-06-25T25:00:00", BAD), ("2006-06-25", ANY), ("yesterday", BAD),
                      ("2006-06-25T19:46:43.980096+05:00", ANY), ("-2006-06-25T00:00:00", BAD),
                      ("2006-06-25T19:46:60", ANY), ("2006-366T00:00:00", BAD),
                      ("1957-10-04T19:28:34", ANY), ("2006-06-25T19:46:43." + "9" * 400, ANY),
                      ("\x00", BAD), (20060625, ANY), (True, BAD), (None, BAD)):
    omm(omm_json(EPOCH=epoch), expect=expect, names=["orbit.omm_file", "EPOCH"])
    if isinstance(epoch, str) and epoch.isprintable():
        omm(omm_xml("EPOCH", epoch), "o.xml", expect=expect, names=["orbit.omm_file", "EPOCH"])
for field, value in (("MEAN_ELEMENT_THEORY", "SDP4"), ("REF_FRAME", "GCRF"),
                     ("CENTER_NAME", "MOON"), ("TIME_SYSTEM", "TAI"), ("MEAN_MOTION", 0),
                     ("MEAN_MOTION", 0.01), ("MEAN_MOTION", 20.5), ("ECCENTRICITY", 1.0),
                     ("ECCENTRICITY", 0.99), ("INCLINATION", 180.5), ("NORAD_CAT_ID", -1),
                     ("NORAD_CAT_ID", 340000), ("NORAD_CAT_ID", 1.5), ("EPHEMERIS_TYPE", 10)):
    omm(omm_json(**{field: value}), names=["orbit.omm_file"])
for value, expect in (("UU", BAD), ("é", BAD), (5.5, BAD), (True, BAD), ([], BAD), ("U", OK),
                      ("C", OK), ("", OK)):  # sgp4 took one character only (a TypeError)
    omm(omm_json(CLASSIFICATION_TYPE=value), expect=expect,
        names=["orbit.omm_file", "CLASSIFICATION_TYPE"])
    if isinstance(value, str) and value:
        omm(omm_xml("CLASSIFICATION_TYPE", value), "o.xml", expect=expect,
            names=["orbit.omm_file", "CLASSIFICATION_TYPE"])
# Structure: deep nesting, empty, several element sets, not a file, not text.
for name, text in (("deep.json", "[" * 100_000 + "]" * 100_000),
                   ("deep2.json", '{"a":' * 50_000 + "1" + "}" * 50_000),
                   ("deep.xml", "<a>" * 100_000 + "</a>" * 100_000), ("empty.json", ""),
                   ("blank.json", "   \n"), ("list.json", "[]"), ("obj.json", "{}"),
                   ("num.json", "[1, 2]"), ("two.json", json.dumps([OMM_JSON, OMM_JSON])),
                   ("null.json", "null"), ("str.json", '"OMM"'), ("bad.json", "[{"),
                   ("bad.xml", "<omm><segment>"), ("empty.xml", "<omm/>"),
                   ("bom.json", "\ufeff" + omm_json()), ("latin.json", b"[{\"EPOCH\": \"\xe9\"}]"),
                   ("nul.json", "\x00" * 100), ("entity.xml", '<!DOCTYPE a [<!ENTITY b "c">]>'
                                                             "<a>&b;</a>"),
                   ("tle.txt", f"{LINE1}\n{LINE2}\n"), ("yaml.json", "EPOCH: 2006-06-25")):
    expect = OK if name == "bom.json" else BAD
    omm(text, name, expect=expect)
for path in ("{w}", "/dev/null", "/proc/self/mem", "/nonexistent/o.json", "/dev/full"):
    omm("", "x.json", scenario=OMM_SCENARIO.format(name=path))
case("omm", BAD, simulate("--set", "orbit.omm_file=''", scenario=DEFAULT),
     names=["orbit.omm_file"])
case("omm", BAD, simulate("--set", f"orbit.omm_file={REF / 'delta1_deb_06251_omm.json'}",
                          scenario=TLE_EXAMPLE), names=["orbit.omm_file"])

# --- stations: lists ---------------------------------------------------------------------------


def site(k, **extra):
    return {"name": f"s{k}", "latitude_deg": 40.0 + k % 40, "longitude_deg": -170.0 + 5 * k,
            **extra}


def network(stations, expect=BAD, names=("stations",), extra=""):
    text = json.dumps({"stations": stations}) + "\n"  # JSON is YAML
    if extra:
        text = extra + text
    case("stations", expect, ["simulate", "{w}/n.yaml", "--quiet", "--out", "{w}/out"],
         files={"n.yaml": text}, names=names)


for n, expect in ((0, BAD), (1, OK), (2, OK), (MAX_STATIONS, OK), (MAX_STATIONS + 1, BAD),
                  (100, BAD)):
    network([site(k) for k in range(n)], expect=expect)
for key, value, expect in (("latitude_deg", 90.0, OK), ("latitude_deg", 90.001, BAD),
                           ("latitude_deg", -91, BAD), ("latitude_deg", "nan", BAD),
                           ("latitude_deg", "x", BAD), ("latitude_deg", HUGE, BAD),
                           ("latitude_deg", None, BAD), ("latitude_deg", [1], BAD),
                           ("latitude_deg", True, BAD), ("longitude_deg", 360.0, OK),
                           ("longitude_deg", 360.5, BAD), ("longitude_deg", -181, BAD),
                           ("longitude_deg", "1e400", BAD), ("altitude_m", -501, BAD),
                           ("altitude_m", 9001, BAD), ("altitude_m", 8848, OK),
                           ("min_elevation_deg", 90, BAD), ("min_elevation_deg", -1, BAD),
                           ("min_elevation_deg", 0, OK), ("name", "", BAD),
                           ("name", "1abc", BAD), ("name", "a__b", BAD), ("name", "a/b", BAD),
                           ("name", "a b", BAD), ("name", 5, BAD), ("name", None, BAD),
                           ("name", "x" * 1000, ANY), ("name", "ÿ", BAD), ("colour", "red", BAD),
                           ("laser", "strong", BAD), ("laser", {"power_W": 1}, BAD),
                           ("laser", {"coupling_N_per_W": -1}, BAD),
                           ("laser", {"coupling_N_per_W": 1e-5}, OK),
                           ("laser", {"model": "pulsed"}, OK),
                           ("laser", {"model": "phaser"}, BAD),
                           ("laser", {"min_elevation_deg": 95}, BAD)):
    network([site(0, **{key: value}), site(1)], expect=expect,
            names=["stations[", key] if expect == BAD and key != "name" else ["stations["])
network([site(0), site(0)], names=["stations[", "name"])  # a duplicate name
network([site(0), dict(site(1), name="s0")], names=["stations[", "name"])
network([{"name": "s0", "latitude_deg": 10}], names=["longitude_deg"])
network([{"name": "s0", "longitude_deg": 10}], names=["latitude_deg"])
network([site(0), 5], names=["stations[1]"])
network([site(0), [1, 2]], names=["stations[1]"])
network([site(0), None], names=["stations[1]"])
for value in ("{}", '"metsahovi"', "5", "null", "[[]]"):
    case("stations", BAD, ["simulate", "{w}/n.yaml", "--quiet", "--out", "{w}/out"],
         files={"n.yaml": f"stations: {value}\n"}, names=["stations"])
network([site(0)], extra="station:\n  latitude_deg: 10\n", names=["station"])
case("stations", BAD, simulate("--set", "stations=[]", scenario=NETWORK), names=["stations"])
case("stations", BAD, simulate("--set", "station.latitude_deg=10", scenario=NETWORK),
     names=["station"])

# --- the pulsed laser --------------------------------------------------------------------------

PULSED = ("--set", "laser.model=pulsed")
for key, value, expect in (("pulse_energy_J", "0", BAD), ("pulse_energy_J", "-1", BAD),
                           ("pulse_energy_J", "1e7", OK), ("pulse_energy_J", "1.0e8", BAD),
                           ("pulse_energy_J", "1e-300", OK), ("pulse_energy_J", ".nan", BAD),
                           ("pulse_duration_s", "1e-15", OK), ("pulse_duration_s", "1e-16", BAD),
                           ("pulse_duration_s", "1e-3", ANY), ("pulse_duration_s", "1", BAD),
                           ("wavelength_m", "1064", BAD), ("wavelength_m", "1e-8", BAD),
                           ("wavelength_m", "2e-5", OK), ("wavelength_m", "1.0e-7", OK),
                           ("aperture_m", "0", BAD), ("aperture_m", "100", OK),
                           ("aperture_m", "0.01", OK), ("aperture_m", "1000", BAD),
                           ("beam_quality_M2", "0.5", BAD), ("beam_quality_M2", "100", OK),
                           ("zenith_transmission", "0", BAD), ("zenith_transmission", "1", OK),
                           ("zenith_transmission", "1.0001", BAD),
                           ("zenith_transmission", "1e-300", ANY),
                           ("pointing_jitter_rad", "1e-3", OK), ("pointing_jitter_rad", "0", OK),
                           ("pointing_jitter_rad", "-1e-9", BAD),
                           ("fried_parameter_m", "1e-3", OK), ("fried_parameter_m", "1e-4", BAD),
                           ("fried_parameter_m", "10", OK), ("fried_parameter_m", "null", OK),
                           ("repetition_rate_Hz", "1e9", BAD), ("repetition_rate_Hz", "0", OK),
                           ("repetition_rate_Hz", "1e6", ANY), ("max_engagement_s", "1e5", OK),
                           ("min_elevation_deg", "0", OK), ("min_elevation_deg", "89.99", OK)):
    case("pulsed", expect, simulate(*PULSED, "--set", f"laser.{key}={value}"),
         names=[f"laser.{key}"])
for key, value, expect in (("debris.radius_m", "100", BAD), ("debris.radius_m", "17", OK),
                           ("debris.radius_m", "18", BAD), ("debris.mass_kg", "1e-9", OK),
                           ("debris.mass_kg", "1e5", OK), ("debris.material", "steel", BAD),
                           ("debris.material", "Aluminium", BAD)):
    case("pulsed", expect, simulate(*PULSED, "--set", f"{key}={value}"), names=[key])
for shape, key, value, expect in (("cube", "debris.side_m", "100", BAD),
                                  ("cube", "debris.side_m", "1", OK),
                                  ("plate", "debris.plate_area_m2", "1e4", BAD),
                                  ("plate", "debris.plate_area_m2", "1", OK),
                                  ("plate", "debris.plate_normal_eci", "[0, 0, 0]", BAD),
                                  ("plate", "debris.plate_normal_eci", "[1.0e-300, 0, 0]", BAD),
                                  ("plate", "debris.plate_normal_eci", f"[{HUGE}, 0, 0]", BAD),
                                  ("plate", "debris.plate_normal_eci", "[0, 1e-3, 1]", OK)):
    case("pulsed", expect, simulate(*PULSED, "--set", f"debris.shape={shape}", "--set",
                                    f"{key}={value}"), names=[key])
# The pulsed model's domain (physics.ablation refused it mid-run: ZeroDivisionError for a
# 1e-300 m sphere, ValueError for 1e7 Hz or a heating power past 1e9 W).
for argv, expect, names in (
        (["debris.radius_m=1e-300"], BAD, ["debris.radius_m", "at least"]),
        (["debris.radius_m=1e-6"], OK, []),
        (["debris.shape=cube", "debris.side_m=1e-300"], BAD, ["debris.side_m"]),
        (["debris.shape=plate", "debris.plate_area_m2=1e-300"], BAD, ["debris.plate_area_m2"]),
        (["laser.repetition_rate_Hz=1e7"], BAD, ["laser.repetition_rate_Hz", "1e+06 Hz"]),
        (["laser.repetition_rate_Hz=1e6", "laser.pulse_energy_J=1000"], OK, []),
        (["laser.repetition_rate_Hz=1000", "laser.pulse_energy_J=1e7"], BAD,
         ["laser.pulse_energy_J", "laser.repetition_rate_Hz", "mean power"])):
    case("pulsed", expect, simulate(*PULSED, *sum((["--set", a] for a in argv), [])),
         names=names)
    budget_argv = ["budget", str(DEFAULT), "--range-km", "500", "--elevation-deg", "45"]
    case("budget", expect, budget_argv + sum((["--set", a] for a in argv), []), names=names)
case("pulsed", BAD, ["simulate", "{w}/n.yaml", "--quiet", "--out", "{w}/out"],
     files={"n.yaml": "laser:\n  model: pulsed\nstations:\n  - {name: a, latitude_deg: 60, "
            "longitude_deg: 25, laser: {repetition_rate_Hz: 5.0e6}}\n"},
     names=["stations[a].laser.repetition_rate_Hz"])
case("pulsed", BAD, simulate(*PULSED, "--set", "laser.pulse_duration_ns=2e8", "--set",
                             "laser.repetition_rate_Hz=10"), names=["duty cycle"])
case("pulsed", OK, simulate("--set", "laser.min_elevation_deg=5", scenario=NETWORK))

# --- NRLMSIS: activity values and space-weather files ------------------------------------------

MSIS = ("--set", "atmosphere.model=nrlmsis")


def activity(f107, f107a, ap, expect, names=("atmosphere.",)):
    argv = list(MSIS)
    for key, value in (("f107_sfu", f107), ("f107a_sfu", f107a), ("ap", ap)):
        if value is not None:
            argv += ["--set", f"atmosphere.{key}={value}"]
    case("nrlmsis", expect, simulate(*argv), names=names)


activity(150, 150, 4, OK)
activity(60, 60, 0, OK)
activity(400, 300, 400, OK)
activity(60, 300, 0, OK)
activity(400, 60, 400, OK)
for key, values in (("f107", ("59.9", "400.1", "1000", "1e-9", "-5", ".nan", ".inf", "1e400",
                              str(HUGE), "true", "[150]", "'150'")),
                    ("f107a", ("59.9", "300.1", "320", "1e6", "-5", ".nan", "x")),
                    ("ap", ("-1", "400.1", "1e9", ".nan", "-.inf", "{}", "yes"))):
    for value in values:
        args = {"f107": 150, "f107a": 150, "ap": 4, key: value}
        expect = OK if value == "'150'" else BAD  # a quoted number reads as one
        activity(args["f107"], args["f107a"], args["ap"], expect,
                 names=[f"atmosphere.{ {'f107': 'f107_sfu', 'f107a': 'f107a_sfu'}.get(key, key)}"])
activity(None, 150, 4, BAD)
activity(150, None, None, BAD)
activity(None, None, None, BAD)
SW_HEAD = "DATE,AP_AVG,F10.7_OBS,F10.7_OBS_CENTER81,F10.7_DATA_TYPE\n"


def sw_file(text, expect=BAD, stop_s=None, names=("atmosphere.space_weather_file",)):
    argv = [*MSIS, "--set", "atmosphere.space_weather_file={w}/sw.csv"]
    if stop_s is not None:
        argv += ["--set", f"stop.max_duration_s={stop_s}"]
    case("nrlmsis", expect, simulate(*argv), files={"sw.csv": text}, names=names)


def sw_days(f107="150.0", f107a="150.0", ap="4", kind="OBS", first=-3, last=6):
    import datetime as dt
    day0 = dt.date(2025, 1, 1)
    return "".join(f"{day0 + dt.timedelta(days=d)},{ap},{f107},{f107a},{kind}\n"
                   for d in range(first, last + 1))


sw_file(SW_HEAD + sw_days(), expect=OK)
sw_file(SW_HEAD + sw_days(kind="PRD"), expect=OK)
for f107, f107a, ap in (("150", "1e6", "4"), ("150", "150", "1e9"), ("-5", "-5", "4"),
                        ("150", "150", "-1e9"), ("1e400", "150", "4"), ("nan", "150", "4"),
                        ("150", "inf", "4"), ("x", "150", "4"), ("150", "150", "4e"),
                        ("150", "59", "4"), ("401", "401", "4"), ("150", "150", "401"),
                        ("9" * 400, "150", "4"), ("", "", "")):
    sw_file(SW_HEAD + sw_days(f107, f107a, ap))
for text in ("", "\n\n", SW_HEAD, "DATE,AP,F10.7_OBS\n2025-01-01,3,150\n",
             SW_HEAD + "2025-01-01,4\n", SW_HEAD + "not a date,4,150,150,OBS\n",
             SW_HEAD + "2025-02-30,4,150,150,OBS\n",
             SW_HEAD + sw_days()[::-1], SW_HEAD + sw_days(first=1),
             SW_HEAD + sw_days(last=-1), SW_HEAD + sw_days(kind="PRM"),
             SW_HEAD + sw_days() + sw_days(), b"\xff\xfe" + SW_HEAD.encode("utf-16-le"),
             SW_HEAD + '"2025-01-01,4,150,150,OBS\n', "\x00" * 1000):
    sw_file(text)
sw_file(SW_HEAD + sw_days(last=1), stop_s="1e6")
sw_file(SW_HEAD + sw_days(), stop_s="86400", expect=OK)
for path in ("{w}", "/dev/null", "/nonexistent/sw.csv", "/proc/self/mem", "''"):
    case("nrlmsis", BAD, simulate(*MSIS, "--set", f"atmosphere.space_weather_file={path}"),
         names=["atmosphere.space_weather_file"])
case("nrlmsis", BAD, simulate(*MSIS, "--set", "atmosphere.f107_sfu=150", "--set",
                              f"atmosphere.space_weather_file={ROOT}/test/data/"
                              "sw_format_fixture.csv"), names=["atmosphere.f107_sfu"])

# --- sweep and montecarlo arguments ------------------------------------------------------------


def study(command, *argv, expect=BAD, names=()):
    case("study", expect, [command, str(DEFAULT), *argv, "--quiet", "--out", "{w}/out"],
         names=names)


for spec, expect, names in (
        ("debris.mass_kg=1e308:-1e308:3", BAD, ["--grid", "debris.mass_kg", "1e+308"]),
        ("debris.mass_kg=-1e308:1e308:5", BAD, ["--grid", "debris.mass_kg"]),
        ("debris.mass_kg=1.7976931348623157e308:-1.7976931348623157e308:2", BAD,
         ["--grid", "debris.mass_kg"]),
        ("laser.min_elevation_deg=20:30:3", OK, []),
        ("laser.min_elevation_deg=30:20:3", OK, []),
        ("laser.min_elevation_deg=20:20:1", OK, []),
        ("laser.min_elevation_deg=20:30:0", BAD, ["--grid"]),
        ("laser.min_elevation_deg=20:30:-1", BAD, ["--grid"]),
        ("laser.min_elevation_deg=20:30:10001", BAD, ["--grid"]),
        ("laser.min_elevation_deg=20:30:1.5", BAD, ["--grid"]),
        (f"laser.min_elevation_deg=20:30:{HUGE}", BAD, ["--grid"]),
        ("laser.min_elevation_deg=nan:30:3", BAD, ["--grid"]),
        ("laser.min_elevation_deg=20:inf:3", BAD, ["--grid"]),
        ("laser.min_elevation_deg=1e400:1:3", BAD, ["--grid"]),
        ("laser.min_elevation_deg=20:30", ANY, ["--grid"]),
        ("laser.min_elevation_deg=20:30:3:4", BAD, ["--grid"]),
        ("laser.min_elevation_deg=a:b:c", BAD, ["--grid"]),
        ("laser.min_elevation_deg=::", BAD, ["--grid"]),
        ("laser.min_elevation_deg=", BAD, ["--grid"]),
        ("laser.min_elevation_deg=,,", BAD, ["--grid"]),
        ("laser.min_elevation_deg", BAD, ["--grid"]),
        ("=20,30", BAD, ["--grid"]),
        ("laser.min_elevation_deg=20,,30", OK, []),
        ("laser.min_elevation_deg=20,95", BAD, ["--grid", "laser.min_elevation_deg"]),
        ("laser.min_elevation_deg=20,[1,2]", BAD, ["--grid", "laser.min_elevation_deg"]),
        ("laser.min_elevation_deg=20,.nan", BAD, ["--grid", "laser.min_elevation_deg"]),
        ("laser.min_elevation_deg=20," + "9" * 400, BAD, ["--grid"]),
        ("laser.no_such_key=1,2", BAD, ["--grid", "laser.no_such_key"]),
        ("no_section=1,2", BAD, ["--grid", "no_section"]),
        ("laser.model=pulsed,intensity", OK, []),
        ("laser.model=pulsed,phaser", BAD, ["--grid", "laser.model"]),
        ("orbit.tle_line1=x,y", BAD, ["--grid", "orbit."]),
        ("atmosphere.model=nrlmsis", BAD, ["--grid", "atmosphere."]),
        ("stop.perigee_altitude_km=120,300", BAD, ["--grid", "stop.perigee_altitude_km"])):
    study("sweep", "--grid", spec, expect=expect, names=names)
study("sweep", "--grid", "laser.min_elevation_deg=20,30", "--grid",
      "laser.min_elevation_deg=40", names=["--grid", "twice"])
study("sweep", "--grid", "laser.min_elevation_deg=0:80:100", "--grid",
      "laser.coupling_N_per_W=0:1e-3:100", "--grid", "debris.mass_kg=1:2:11", names=["--grid"])
for spec, expect, names in (
        ("laser.coupling_N_per_W=normal:2e-5:4e-6", ANY, ["--vary"]),
        ("laser.coupling_N_per_W=uniform:1e-5:3e-5", OK, []),
        ("laser.coupling_N_per_W=lognormal:-11:0.1", OK, []),
        ("debris.mass_kg=uniform:-1e308:1e308", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=uniform:-1.7e308:1.7e308", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=normal:0:1e308", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=normal:1e308:1e308", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=lognormal:1000:1", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=lognormal:0:1000", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=lognormal:-1000:1", BAD, ["--vary", "debris.mass_kg"]),
        ("debris.mass_kg=normal:0.1:0", OK, []),
        ("debris.mass_kg=normal:0.1:-0", OK, []),
        ("debris.mass_kg=lognormal:-2:-0.0", OK, []),
        ("debris.mass_kg=normal:0.1:-1", BAD, ["--vary"]),
        ("debris.mass_kg=uniform:2:1", BAD, ["--vary"]),
        ("debris.mass_kg=uniform:1:1", BAD, ["--vary"]),
        ("debris.mass_kg=uniform:nan:1", BAD, ["--vary"]),
        ("debris.mass_kg=normal:inf:1", BAD, ["--vary"]),
        ("debris.mass_kg=normal:1e400:1", BAD, ["--vary"]),
        (f"debris.mass_kg=normal:{HUGE}:1", BAD, ["--vary"]),
        ("debris.mass_kg=weibull:1:2", BAD, ["--vary", "weibull"]),
        ("debris.mass_kg=normal:1", BAD, ["--vary"]),
        ("debris.mass_kg=normal:1:2:3", BAD, ["--vary"]),
        ("debris.mass_kg=normal", BAD, ["--vary"]),
        ("debris.mass_kg=", BAD, ["--vary"]),
        ("debris.mass_kg", BAD, ["--vary"]),
        ("=normal:1:2", BAD, ["--vary"]),
        ("laser.model=normal:1:2", BAD, ["--vary", "laser.model"]),
        ("laser.max_engagements_per_pass=uniform:1:3", BAD,
         ["--vary", "laser.max_engagements_per_pass"]),
        ("debris.shape=uniform:0:1", BAD, ["--vary", "debris.shape"]),
        ("no.key=normal:1:2", BAD, ["--vary", "no.key"])):
    study("montecarlo", "--vary", spec, "--samples", "5", expect=expect, names=names)
for seed, expect in (("-1", BAD), ("0", OK), (str(2**63 - 1), OK), (str(2**63), BAD),
                     (str(2**64), BAD), (str(10**30), BAD), (str(HUGE), BAD), ("1.5", BAD),
                     ("x", BAD), ("", BAD)):
    study("montecarlo", "--vary", "laser.coupling_N_per_W=uniform:1e-5:3e-5", "--samples",
          "3", "--seed", seed, expect=expect, names=["--seed"])
for samples, expect in (("0", BAD), ("-1", BAD), ("1", OK), ("100001", BAD),
                        (str(10**20), BAD), (str(HUGE), BAD), ("2.5", BAD), ("nan", BAD)):
    study("montecarlo", "--vary", "laser.coupling_N_per_W=uniform:1e-5:3e-5", "--samples",
          samples, expect=expect, names=["--samples"])
for workers, expect in (("0", BAD), ("-1", BAD), ("1", OK), ("1025", BAD), (str(HUGE), BAD)):
    study("sweep", "--grid", "laser.min_elevation_deg=20,30", "--workers", workers,
          expect=expect, names=["--workers"])
GRID = ("--grid", "laser.min_elevation_deg=20,30")
for role, expect in (("../x", BAD), ("../../../evil", BAD), ("/abs", BAD), ("a b", BAD),
                     ("", BAD), ("tracker", OK), ("srp", OK), ("9lives", BAD),
                     ("nowhere/tracker", BAD)):
    study("sweep", *GRID, "--graph", "--replace", f"{role}=true", expect=expect,
          names=["role"] if role else ["--replace"])
study("sweep", *GRID, "--graph", "--replace", "tracker=", names=["--replace"])
study("sweep", *GRID, "--graph", "--replace", "tracker", names=["--replace"])
study("sweep", *GRID, "--replace", "tracker=true", names=["--replace"])
study("montecarlo", "--vary", "laser.coupling_N_per_W=uniform:1e-5:3e-5", "--samples", "2",
      "--graph", "--replace", "../x=true", names=["role"])
case("study", BAD, ["sweep", str(NETWORK), *GRID, "--graph", "--replace", "nowhere/laser=true",
                    "--quiet", "--out", "{w}/out"], names=["role"])
case("study", OK, ["sweep", str(NETWORK), *GRID, "--graph", "--replace", "potsdam/laser=true",
                   "--quiet", "--out", "{w}/out"])
study("sweep", *GRID, "--set", "laser.min_elevation_deg=95", names=["laser.min_elevation_deg"])

# --- passes ------------------------------------------------------------------------------------


def passes(*argv, scenario=DEFAULT, expect=BAD, names=()):
    case("passes", expect, ["passes", str(scenario), *argv], names=names)


for days, expect in (("0.05", OK), ("0", BAD), ("-1", BAD), ("nan", BAD), ("inf", BAD),
                     ("-inf", BAD), ("1e9", BAD), ("1e400", BAD), ("1e-300", ANY),
                     (str(HUGE), BAD), ("x", BAD), ("", BAD)):
    passes("--days", days, expect=expect, names=["--days"])
for station, expect in (("nowhere", BAD), ("", BAD), ("x" * 1000, BAD), ("potsdam", OK),
                        ("metsahovi/tracker", BAD), ("\x00", BAD)):
    passes("--days", "0.05", "--station", station, scenario=NETWORK, expect=expect,
           names=["--station"])
passes("--days", "0.05", "--station", "nowhere", names=["--station"])
passes("--days", "0.05", "--propagator", "sgp4", names=["--propagator"])
passes("--days", "0.05", "--propagator", "sgp4", scenario=TLE_EXAMPLE, expect=OK)
passes("--days", "0.05", "--propagator", "kepler", names=["--propagator"])
passes("--days", "0.05", "--set", "laser.min_elevation_deg=90", names=["laser.min_elevation_deg"])

# --- budget ------------------------------------------------------------------------------------


def budget(*argv, scenario=DEFAULT, expect=BAD, names=()):
    case("budget", expect, ["budget", str(scenario), *argv], names=names)


for rng, el, expect, names in (
        ("500", "45", OK, []), ("1e5", "90", OK, []), ("1e-300", "1e-300", ANY, []),
        ("0", "45", BAD, ["--range-km"]), ("-1", "45", BAD, ["--range-km"]),
        ("nan", "45", BAD, ["--range-km"]), ("inf", "45", BAD, ["--range-km"]),
        ("1e5.1", "45", BAD, ["--range-km"]), ("100001", "45", BAD, ["--range-km"]),
        (str(HUGE), "45", BAD, ["--range-km"]), ("500", "0", BAD, ["--elevation-deg"]),
        ("500", "-1", BAD, ["--elevation-deg"]), ("500", "90.5", BAD, ["--elevation-deg"]),
        ("500", "nan", BAD, ["--elevation-deg"]), ("500", "-inf", BAD, ["--elevation-deg"]),
        ("500", "x", BAD, ["--elevation-deg"])):
    budget("--range-km", rng, "--elevation-deg", el, expect=expect, names=names)
    budget("--range-km", rng, "--elevation-deg", el, "--json", expect=expect, names=names)
budget("--range-km", "500", names=["--range-km"])
budget("--elevation-deg", "45", names=["--elevation-deg"])
budget("--range-km", "500", "--elevation-deg", "45", "--station", "nowhere", names=["--station"])
budget("--station", "nowhere", names=["--station"])
budget("--range-km", "500", "--elevation-deg", "45", "--station", "mendeleevo", scenario=NETWORK,
       expect=OK)
budget(expect=OK)
budget("--json", expect=OK)
for key, value, expect in (("debris.mass_kg", "1e5", OK), ("debris.radius_m", "100", BAD),
                           ("debris.mass_kg", "1e-9", OK), ("laser.pulse_energy_J", "1e7", OK),
                           ("laser.pointing_jitter_rad", "1e-3", OK),
                           ("laser.zenith_transmission", "1e-300", ANY),
                           ("laser.wavelength_m", "2e-5", OK), ("laser.aperture_m", "0.01", OK),
                           ("laser.fried_parameter_m", "1e-3", OK),
                           ("laser.pulse_duration_s", "1e-15", OK),
                           ("laser.pulse_duration_s", "1e-3", ANY),
                           ("laser.beam_quality_M2", "100", OK)):
    for rng, el in (("500", "45"), ("1e5", "1e-3"), ("1e-3", "90")):
        budget("--range-km", rng, "--elevation-deg", el, "--json", "--set", f"{key}={value}",
               expect=expect if rng == "500" else ANY, names=[key])
budget("--range-km", "500", "--elevation-deg", "45", "--set", "debris.shape=plate",
       names=["debris.shape", "--range-km"])

# --- output paths ------------------------------------------------------------------------------

FILES = {"a_file": "x\n", "sub/keep": ""}
ODD = (("{w}/a_file", BAD), ("{w}/a_file/under", BAD), ("/proc/x", BAD), ("/proc/x/y", BAD),
       ("/dev/full", BAD), ("/dev/null", BAD), ("/dev/null/x", BAD), ("{w}/" + "x" * 300, BAD),
       ("{w}/" + "x" * 300 + "/y", BAD), ("{w}", OK),
       ("{w}/sub", OK), ("{w}/new/deeper", OK), ("{w}/spaced name's", OK))
for out, expect in ODD:
    names = ["--out"]
    case("out", expect, ["simulate", str(DEFAULT), "--quiet", "--set",
                         "stop.max_duration_s=60", "--out", out], files=FILES, names=names)
    case("out", expect, ["sweep", str(DEFAULT), *GRID, "--quiet", "--out", out], files=FILES,
         names=names)
    case("out", expect, ["montecarlo", str(DEFAULT), "--vary",
                         "laser.coupling_N_per_W=uniform:1e-5:3e-5", "--samples", "2",
                         "--quiet", "--out", out], files=FILES, names=names)
    case("out", expect, ["run", str(DEFAULT), "--quiet", "--out", out], files=FILES,
         names=names)
    # report: the bag is missing (exit 1) once --out is fine
    case("out", BAD if expect == BAD else "failed", ["report", "{w}/no_bag", "--out", out],
         files=FILES, names=names)
for csv, expect in (("{w}/a_file", OK), ("{w}/new.csv", OK), ("{w}/new/dir/p.csv", OK),
                    ("{w}", BAD), ("{w}/sub", BAD), ("{w}/a_file/p.csv", BAD),
                    ("/proc/x.csv", BAD), ("/proc/x/p.csv", BAD), ("/dev/full", BAD),
                    ("/dev/null", BAD), ("", BAD), ("/", BAD), ("{w}/" + "x" * 300, BAD)):
    case("out", expect, ["passes", str(DEFAULT), "--days", "0.05", "--csv", csv], files=FILES,
         names=["--csv"])


# --- the check ---------------------------------------------------------------------------------

class _StartedError(Exception):
    """A study or a graph run got as far as starting its runs: accepted."""


@pytest.fixture
def stubbed(monkeypatch):
    """Validation without long stepping: simulate steps at most 60 s and writes nothing; a
    study or a graph run stops where it would start; one parser for every case."""
    real = engine.simulate

    def short(s, **kw):
        return real(replace(s, stop=replace(s.stop, max_duration_s=min(
            s.stop.max_duration_s, 60.0))), **kw)

    def started(*args, **kw):
        raise _StartedError

    from laser_station.ros import orchestrator
    parser = cli.build_parser()  # 6 ms to build; parse_args leaves it as it was
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    monkeypatch.setattr(engine, "simulate", short)
    monkeypatch.setattr(common, "write_results", lambda result, out_dir: {})
    monkeypatch.setattr(studies, "run_study", started)
    monkeypatch.setattr(orchestrator, "run", started)


def _outcome(c: Case, folder: Path, capsys) -> tuple[int, list[str]]:
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in c.files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, errors="surrogatepass")
    argv = [a.replace("{w}", str(folder)) for a in c.argv]
    try:
        code = cli.main(argv)
    except _StartedError:
        code = 0
    except Exception as exc:  # a traceback (a warning too: the suite makes them errors)
        capsys.readouterr()
        return -1, [f"raised {type(exc).__name__}: {str(exc)[:200]}"]
    except SystemExit as exc:  # argparse: a flag's value of the wrong type
        code = exc.code
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and ARGPARSE_ERROR.match(err[-1]), (argv, err)
        return code, err[-1:]
    return code, capsys.readouterr().err.strip().splitlines()


GROUPS = sorted({c.group for c in CASES})


@pytest.mark.slow  # about 520 cases: 5-7 s
@pytest.mark.parametrize("group", GROUPS)
def test_every_case_is_accepted_or_one_line(group, stubbed, tmp_path, capsys):
    """Each case of the group: accepted, or one line, exit 2; never a traceback or a
    warning (the suite turns warnings into errors), nonsense never accepted."""
    problems = []
    for k, c in enumerate(c for c in CASES if c.group == group):
        code, err = _outcome(c, tmp_path / str(k), capsys)
        shown = [a[:100] for a in c.argv] + [f"{n}: {str(t)[:90]!r}" for n, t in
                                              c.files.items() if n != "s.yaml"]
        refused = code == 2 and len(err) == 1 and len(err[0]) <= 300 and (
            ERROR.match(err[0]) or ARGPARSE_ERROR.match(err[0]))
        if c.expect == "failed":  # a step the engine or the reader refuses: exit 1, one line
            good = code == 1 and len(err) == 1 and ERROR.match(err[0]) and len(err[0]) <= 300
        elif c.expect == OK:
            good = code == 0
        elif c.expect == BAD:
            good = refused and all(n in err[0] for n in c.names)
        else:
            good = code == 0 or refused
        if not good:
            problems.append(f"{shown}: exit {code}, stderr {[e[:300] for e in err[-3:]]}")
    assert not problems, f"{len(problems)} cases:\n" + "\n".join(problems)


def test_the_corpus_has_400_cases_and_every_group():
    assert len(CASES) >= 400, len(CASES)
    assert set(GROUPS) == {"tle", "omm", "stations", "pulsed", "nrlmsis", "study", "passes",
                           "budget", "out"}


# --- issue 19's study reproducers, as they were reported (fast) ----------------------------------

@pytest.mark.parametrize("argv, fragment", [
    (["--graph", "--replace", "../x=true", "--quiet", "--grid", "laser.min_elevation_deg=20,30"],
     "role '../x': expected a ROS name"),
    (["--grid", "debris.mass_kg=1e308:-1e308:3", "--quiet"],
     "--grid run debris.mass_kg=1e+308: debris.mass_kg = 1e+308; expected a number, 0 < value"),
])
def test_the_reported_study_commands_are_one_line_exit_2(argv, fragment, stubbed, tmp_path,
                                                         capsys):
    """Exit 1 with nothing said (a role name that leaves --out: every run failed, quietly);
    numpy's overflow warnings and an error naming nan (the grid's linspace overflowed)."""
    code = cli.main(["sweep", str(DEFAULT), *argv, "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and fragment in err[0], err
    assert "nan" not in err[0] and not (tmp_path / "s").exists()


def test_a_quiet_study_whose_runs_fail_says_so_in_one_line(tmp_path, monkeypatch, capsys):
    """--quiet drops the summary, not the reason for exit 1."""
    monkeypatch.setattr(studies, "plot_sweep", lambda *args: None)

    def refused(s, **kw):
        raise engine.StepError(12.5, "the held drag changes too fast")

    monkeypatch.setattr(engine, "simulate", refused)
    code = cli.main(["sweep", str(DEFAULT), "--grid", "laser.min_elevation_deg=20,30",
                     "--workers", "1", "--out", str(tmp_path / "f"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and len(err[0]) <= 300, err
    assert err[0].startswith("laser-station: error: 2 of 2 runs failed") and \
        "run 0 (laser.min_elevation_deg=20)" in err[0] and "held drag" in err[0], err
