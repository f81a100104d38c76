"""The scenario schema: defaults, overrides, and one-line refusals that name key, value, range."""

from pathlib import Path
import re
import subprocess
import sys

import pytest

from laser_station.scenario import ScenarioError, load_scenario, schema_rows, with_overrides

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"

REQUIRED_KEYS = [
    "debris.shape", "debris.mass_kg", "debris.radius_m", "debris.side_m", "orbit.epoch_utc",
    "orbit.altitude_km", "orbit.semi_major_axis_km", "orbit.eccentricity",
    "orbit.inclination_deg", "orbit.raan_deg", "orbit.arg_perigee_deg", "orbit.true_anomaly_deg",
    "station.latitude_deg", "station.longitude_deg", "station.altitude_m",
    "laser.coupling_N_per_W", "laser.intensity_W_m2", "laser.min_elevation_deg",
    "laser.max_engagement_s", "stop.perigee_altitude_km", "stop.max_duration_s",
    "output.decimate_s",
]


def test_required_keys_exist_with_units_and_descriptions():
    rows = {key: (default, unit, allowed, doc) for key, default, unit, allowed, doc
            in schema_rows()}
    for key in REQUIRED_KEYS:
        assert key in rows, key
        assert rows[key][3], f"{key} has no description"
    sections = {k.split(".")[0] for k in rows}
    assert sections == {"debris", "orbit", "station", "laser", "atmosphere", "gravity", "stop",
                        "integrator", "output"}


def test_default_yaml_is_the_thesis_baseline():
    """config/default.yaml sets exactly thesis/baseline.py's keys and values; so do the
    schema's defaults (one baseline, imported everywhere)."""
    import yaml

    from laser_station.thesis import baseline
    want = baseline.scenario()
    keys = {(sec, k) for sec, body in yaml.safe_load(DEFAULT.read_text()).items() for k in body}
    assert keys == {(sec, k) for sec, body in want.items() for k in body}  # no more, no fewer
    s, defaults = load_scenario(DEFAULT), load_scenario(None)
    for section, body in want.items():
        for key, value in body.items():
            assert s.get(f"{section}.{key}") == value, (section, key)
            assert defaults.get(f"{section}.{key}") == value, (section, key)
    # The thesis's inputs, from its text (Karampudi 2019, Sec. 3.5.4 and 4.3):
    assert s.debris.mass_kg == 0.1 and s.debris.radius_m == 0.05  # 0.1 kg, 5 cm
    assert s.orbit.altitude_km + 6378.137 == pytest.approx(6600.0, abs=1e-9)  # 1 LU
    assert s.laser.coupling_N_per_W == pytest.approx(2e-5)  # 2 dyne/W
    assert s.laser.intensity_W_m2 == pytest.approx(5e5)  # 50 W/cm^2
    assert s.laser.min_elevation_deg == 30.0 and s.laser.max_engagement_s == 30.0
    assert (s.station.latitude_deg, s.station.longitude_deg) == (60.0, 30.0)
    assert s.stop.perigee_altitude_km == 120.0
    assert s.atmosphere.anchor_density_kg_m3 == pytest.approx(1.66e-10)
    # The target radius in both readings, from the one 120 km altitude:
    assert baseline.THESIS_TARGET_PERIGEE_RADIUS_m == 6498.0e3  # the thesis (R_E = 6378 km)
    assert baseline.PHYSICAL_TARGET_PERIGEE_RADIUS_m == 6498.137e3  # WGS84


def test_overrides_apply_and_are_validated():
    s = load_scenario(DEFAULT, ["laser.min_elevation_deg=45", "gravity.j2=false",
                                "debris.shape=cube"])
    assert s.laser.min_elevation_deg == 45.0 and s.gravity.j2 is False
    assert s.debris.shape == "cube"
    s2 = with_overrides(s, {"laser.coupling_N_per_W": 4e-5})
    assert s2.laser.coupling_N_per_W == 4e-5 and s2.laser.min_elevation_deg == 45.0


@pytest.mark.parametrize("override, fragment", [
    ("laser.intensity_W_m2=-5", "laser.intensity_W_m2 = -5.0; expected a number, 0 <= value"),
    ("laser.min_elevation_deg=90", "laser.min_elevation_deg = 90.0; expected a number, 0 <= "
                                   "value < 90 deg"),
    ("debris.shape=cone", "debris.shape = 'cone'; expected one of sphere, cube, plate"),
    ("debris.mass_kg=heavy", "debris.mass_kg = 'heavy'; expected a number"),
    ("gravity.j2=1", "gravity.j2 = 1; expected true or false"),
    ("laser.max_engagements_per_pass=1.5", "laser.max_engagements_per_pass = 1.5; expected an "
                                           "integer"),
    # laser has too many keys for one line: the nearest, and where the rest are listed.
    ("laser.colour=red", "laser.colour = 'red'; unknown key; (`laser-station schema` lists"),
    ("laser.coupling_N_per_Wx=1", "laser.coupling_N_per_Wx = 1; unknown key; did you mean "
                                  "laser.coupling_N_per_W?"),
    ("lazer.coupling_N_per_W=1", "lazer.coupling_N_per_W = 1; unknown key"),
    ("orbit.epoch_utc=yesterday", "orbit.epoch_utc = 'yesterday'; expected an ISO 8601"),
    ("orbit.epoch_utc=2025-13-01", "orbit.epoch_utc = '2025-13-01'; expected an ISO 8601"),
    ("stop.perigee_altitude_km=300", "stop.perigee_altitude_km = 300.0; expected at least 1 m "
                                     "below the "
                                     "initial perigee altitude 221.863 km"),
    ("orbit.semi_major_axis_km=7000", "orbit.altitude_km = 221.863; expected null when "
                                      "orbit.semi_major_axis_km is given"),
    ("debris.plate_normal_eci=[0,0,0]", "debris.plate_normal_eci = [0, 0, 0]; expected a list "
                                        "of 3 numbers"),
    ("laser.max_engagement_s=nan", "laser.max_engagement_s = nan; expected"),
    ("output.decimate_s=-60", "output.decimate_s = -60.0; expected a number, 0 <= value <= "
                              "1e+07 s"),
    ("output.decimate_s=hourly", "output.decimate_s = 'hourly'; expected a number"),
    ("output.every_s=60", "output.every_s = 60; unknown key, output has: decimate_s"),
    # issue 19: a normal of a 400-digit component, or one whose length under- or overflows
    ("debris.plate_normal_eci=[" + "9" * 400 + ",0,0]",
     "99999...; expected a list of 3 numbers, not all zero"),
    ("debris.plate_normal_eci=[1.0e-300,0,0]", "expected a list of 3 numbers, not all zero, "
                                               "with a length between 1e-150 and 1e150"),
    ("debris.plate_normal_eci=[1e300,1e300,0]", "with a length between 1e-150 and 1e150"),
    ("debris.plate_normal_eci=[1,x,0]", "debris.plate_normal_eci = [1, 'x', 0]; expected a "
                                        "list of 3 numbers"),
])
def test_bad_values_refused_in_one_line(override, fragment):
    with pytest.raises(ScenarioError) as info:
        load_scenario(DEFAULT, [override])
    msg = str(info.value)
    assert "\n" not in msg
    assert fragment in msg, msg


def test_full_elements_replace_the_circular_start():
    s = load_scenario(DEFAULT, ["orbit.altitude_km=null", "orbit.semi_major_axis_km=7000",
                                "orbit.eccentricity=0.05"])
    assert s.orbit.semi_major_axis_km == 7000.0 and s.orbit.eccentricity == 0.05


def test_unknown_section_in_file(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("debris:\n  mass_kg: 1.0\nweather:\n  rain: true\n")
    with pytest.raises(ScenarioError, match="weather = ...; unknown section"):
        load_scenario(p)


def test_cli_exit_status_2_and_no_traceback(tmp_path):
    out = subprocess.run([sys.executable, "-m", "laser_station.cli", "simulate", str(DEFAULT),
                          "--set", "laser.intensity_W_m2=-1", "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "laser.intensity_W_m2 = -1.0" in lines[0], out.stderr
    assert not (tmp_path / "o").exists()


def test_docs_scenario_page_matches_the_schema():
    """docs/scenario.md is the schema's own listing (regenerate with laser-station schema)."""
    proc = subprocess.run([sys.executable, "-m", "laser_station.cli", "schema", "--format",
                           "markdown"], capture_output=True, text=True, cwd=ROOT)
    page = (ROOT / "docs" / "scenario.md").read_text()
    table = page[page.index("| key |"):]
    assert table == proc.stdout, "docs/scenario.md is stale: regenerate it"


NETWORK = ROOT / "config" / "examples" / "network.yaml"


def test_network_example_loads_with_per_station_views():
    s = load_scenario(NETWORK)
    assert s.station_names() == ["metsahovi", "potsdam", "mendeleevo"] and s.is_network
    pot, men = s.for_station("potsdam"), s.for_station("mendeleevo")
    assert pot.laser.intensity_W_m2 == 1.0e6 and pot.laser.min_elevation_deg == 10.0
    assert men.laser.min_elevation_deg == 20.0 and men.laser.intensity_W_m2 == 5.0e5
    assert (pot.station.latitude_deg, pot.station.longitude_deg) == (52.38, 13.07)
    assert not pot.is_network and pot.station_names() == ["potsdam"]
    assert load_scenario(s.to_dict()) == s  # the dict written into summaries loads back
    one = load_scenario(DEFAULT)
    assert one.station_names() == ["thesis_station"] and one.for_station("thesis_station") is one


@pytest.mark.parametrize("stations, fragment", [
    ([{"name": "graz lab", "latitude_deg": 47.0, "longitude_deg": 15.5}],
     "stations[0].name = 'graz lab'; expected a ROS name token"),
    ([{"name": "graz", "latitude_deg": 47.0, "longitude_deg": 15.5},
      {"name": "graz", "latitude_deg": 40.0, "longitude_deg": 16.7}],
     "stations[1].name = 'graz'; another station has this name"),
    ([{"name": "graz", "latitude_deg": 47.0}], "stations[graz].longitude_deg is missing"),
    ([{"name": "graz", "latitude_deg": 97.0, "longitude_deg": 15.5}],
     "stations[graz].latitude_deg = 97.0; expected a number, -90 <= value <= 90 deg"),
    ([{"name": "graz", "latitude_deg": 47.0, "longitude_deg": 15.5, "power_W": 3}],
     "stations[graz].power_W = 3; unknown key"),
    ([{"name": "graz", "latitude_deg": 47.0, "longitude_deg": 15.5,
       "laser": {"intensity_W_m2": -1}}],
     "stations[graz].laser.intensity_W_m2 = -1.0; expected a number, 0 <= value"),
    ([], "stations = []; expected a non-empty list"),
    ([{"name": f"s{k}", "latitude_deg": 0.0, "longitude_deg": float(k)} for k in range(64)],
     "stations = a list of 64; expected at most 63 stations"),
])
def test_bad_networks_get_one_line(stations, fragment):
    with pytest.raises(ScenarioError) as err:
        load_scenario({"stations": stations})
    assert fragment in str(err.value) and "\n" not in str(err.value)


def test_a_normal_written_as_yaml_1_1_strings_is_read_as_numbers():
    s = load_scenario(DEFAULT, ["debris.plate_normal_eci=[1e-3, 0, 2e-3]"])  # '1e-3': a str
    assert s.debris.plate_normal_eci == [1e-3, 0.0, 2e-3]


def test_the_network_bound_is_the_kernels():
    from laser_station.physics.fast import model
    from laser_station.scenario import MAX_STATIONS
    assert MAX_STATIONS == model.MAX_STATIONS
    many = [{"name": f"s{k}", "latitude_deg": 0.0, "longitude_deg": float(k)} for k in range(63)]
    assert len(load_scenario({"stations": many}).station_names()) == 63


def test_a_network_of_one_station_simulates_and_draws(tmp_path, capsys):
    """A ``stations:`` list of one is a network of one (namespaced nodes, a ``stations``
    summary) whose time series has one station's columns, unsuffixed: the plots read them so
    (they looked for ``geometric_elevation_deg@s0``, a KeyError)."""
    from laser_station import cli
    one = tmp_path / "one.yaml"
    one.write_text("stations:\n  - {name: s0, latitude_deg: 60, longitude_deg: 30}\n")
    out = tmp_path / "out"
    code = cli.main(["simulate", str(one), "--set", "stop.max_duration_s=300", "--quiet",
                     "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    assert "Traceback" not in capsys.readouterr().err
    assert {"elevation.png", "groundtrack.png", "stations.png"} <= {p.name for p in
                                                                     out.iterdir()}
    header = (out / "timeseries.csv").read_text().split("\n", 1)[0].split(",")
    assert "geometric_elevation_deg" in header and not any("@" in c for c in header)


def test_bad_network_through_the_command_line_exits_2(tmp_path):
    bad = tmp_path / "net.yaml"
    bad.write_text("stations:\n  - {name: a, latitude_deg: 1, longitude_deg: 2}\n"
                   "  - {name: a, latitude_deg: 3, longitude_deg: 4}\n")
    proc = subprocess.run([sys.executable, "-m", "laser_station.cli", "simulate", str(bad),
                           "--quiet", "--out", str(tmp_path / "o")], capture_output=True,
                          text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.strip() == ("laser-station: error: stations[1].name = 'a'; another "
                                   "station has this name (names must be unique)")
    both = tmp_path / "both.yaml"
    both.write_text("station: {latitude_deg: 10}\nstations:\n"
                    "  - {name: a, latitude_deg: 1, longitude_deg: 2}\n")
    proc = subprocess.run([sys.executable, "-m", "laser_station.cli", "simulate", str(both),
                           "--quiet"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2 and "beside a stations: list" in proc.stderr


def test_no_key_of_the_schema_says_the_engine_ignores_it():
    """Every key is used by the engine or says what uses it; a stale 'not used yet' (the
    pulsed keys said so after the engine had stepped them for weeks) misleads a user."""
    stale = re.compile(r"not (be )?used|does not use|doesn't use|not yet|ignored|pending",
                       re.IGNORECASE)
    rows = [(key, doc) for key, *_, doc in schema_rows() if stale.search(doc)]
    assert not rows, rows
    pulsed = [key for key, *_, doc in schema_rows()
              if key.startswith("laser.") and "pulsed" in doc]
    assert len(pulsed) >= 8  # the check reads the pulsed laser's keys
