"""`laser-station simulate` end to end: the files a person reads and looks at."""

import csv
import json
from pathlib import Path
import subprocess
import sys

import pytest

from laser_station.app.output import TIMESERIES_COLUMNS
from laser_station.ros import domain_lock

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


def run_cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "laser_station.cli", *args],
                          capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "run"
    # A strong laser (10 dyne/W) brings the perigee down in the first pass: a short run.
    proc = run_cli("simulate", str(DEFAULT), "--set", "laser.coupling_N_per_W=1e-4",
                   "--set", "stop.max_duration_s=7200", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_summary_has_the_promised_fields(short_run):
    out, proc = short_run
    summary = json.loads((out / "summary.json").read_text())
    for key in ("deorbited", "deorbit_time_s", "engagements", "laser_on_time_s",
                "delta_v_laser_m_s", "final_perigee_altitude_km", "sim_steps", "wall_time_s",
                "scenario"):
        assert key in summary, key
    assert summary["scenario"]["laser"]["coupling_N_per_W"] == 1e-4
    assert summary["deorbited"] is True and summary["engagements"] >= 1
    assert summary["final_perigee_altitude_km"] <= 120.0
    # the printed summary is the same run
    assert '"engagements": %d' % summary["engagements"] in proc.stdout


def test_timeseries_columns_and_rows(short_run):
    out, _ = short_run
    with (out / "timeseries.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == TIMESERIES_COLUMNS
    summary = json.loads((out / "summary.json").read_text())
    # The steps output.decimate_s keeps, stated in the summary; the last is the final state.
    series = summary["series"]
    assert len(rows) - 1 == series["rows"] < summary["sim_steps"] + 1
    assert series["decimate_s"] == 600.0 and "600 s" in series["rule"]
    last = dict(zip(rows[0], rows[-1]))
    assert float(last["perigee_altitude_km"]) == pytest.approx(
        summary["final_perigee_altitude_km"], abs=1e-9)


def test_every_step_with_decimate_s_zero(tmp_path):
    out = tmp_path / "all"
    proc = run_cli("simulate", str(DEFAULT), "--set", "laser.coupling_N_per_W=1e-4", "--set",
                   "stop.max_duration_s=7200", "--set", "output.decimate_s=0", "--quiet",
                   "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    with (out / "timeseries.csv").open() as fh:
        rows = sum(1 for _ in fh) - 1
    assert rows == summary["series"]["rows"] == summary["sim_steps"] + 1
    assert summary["series"]["rule"] == "every step"


def test_plots_written(short_run):
    out, _ = short_run
    for name in ("altitude.png", "elevation.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name


def test_default_out_dir_under_runs(tmp_path):
    proc = run_cli("simulate", str(DEFAULT), "--set", "laser.coupling_N_per_W=1e-4",
                   "--set", "stop.max_duration_s=3600", "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    runs = list((tmp_path / "runs").iterdir())
    assert len(runs) == 1 and (runs[0] / "summary.json").is_file()


def test_reference_mode_cli(tmp_path):
    proc = run_cli("simulate", str(DEFAULT), "--reference", "--set",
                   "laser.coupling_N_per_W=1e-4", "--set", "stop.max_duration_s=7200",
                   "--out", str(tmp_path / "ref"), "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "ref"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mode"] == "reference" and summary["deorbited"] is True
    # issue 21: a reference run writes the series, the sampled trajectory and the plots
    with (out / "timeseries.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == TIMESERIES_COLUMNS and len(rows) - 1 == summary["series"]["rows"]
    last = dict(zip(rows[0], rows[-1]))
    assert float(last["t_s"]) == pytest.approx(summary["final_t_s"], abs=1e-9)  # whole ns
    assert float(last["perigee_altitude_km"]) == pytest.approx(
        summary["final_perigee_altitude_km"], abs=1e-9)
    fired = [r for r in rows[1:] if r[rows[0].index("firing")] == "1"]
    assert fired and all(float(r[rows[0].index("laser_force_N")]) > 0.0 for r in fired)
    with (out / "trajectory.csv").open() as fh:
        traj = list(csv.reader(fh))
    assert traj[0][:8] == ["t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s",
                           "altitude_km"] and traj[0][8] == "elevation_deg"
    assert len(traj) - 1 == summary["trajectory"]["rows"] > 0.9 * summary["final_t_s"] / 30.0
    for name in ("altitude.png", "elevation.png", "groundtrack.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name


def test_schema_lists_every_key():
    proc = run_cli("schema")
    assert proc.returncode == 0
    assert "laser.min_elevation_deg = 30.0" in proc.stdout


@pytest.mark.parametrize("command", ["simulate", "run"])
@pytest.mark.parametrize("sets, fragment", [
    (["laser.model=pulsed", "laser.pulse_energy_J=-5"], "laser.pulse_energy_J = -5.0; expected"),
    (["laser.model=pulsed", "laser.wavelength_m=1064"], "laser.wavelength_m = 1064.0; expected"),
    (["laser.model=pulsed", "laser.zenith_transmission=1.2"],
     "laser.zenith_transmission = 1.2; expected"),
    (["laser.model=pulsed", "debris.material=steel"],
     "debris.material = 'steel'; expected one of aluminium"),
    (["laser.model=pulsd"], "laser.model = 'pulsd'; expected one of intensity, pulsed"),
    (["atmosphere.model=nrlmsis"], "atmosphere.f107_sfu"),
    # issue 19: past NRLMSIS's domain no exponential band fits ("ValueError"); a target past
    # the pulsed model's 1000 m^2 was accepted
    (["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=1000", "atmosphere.f107a_sfu=150",
      "atmosphere.ap=15"], "atmosphere.f107_sfu = 1000.0; expected a number, 60 <= value <= 400"),
    (["atmosphere.model=nrlmsis", "atmosphere.f107_sfu=150", "atmosphere.f107a_sfu=310",
      "atmosphere.ap=15"], "atmosphere.f107a_sfu = 310.0; expected a number, 60 <= value <= 300"),
    (["laser.model=pulsed", "debris.mass_kg=1e5", "debris.radius_m=100"],
     "debris.radius_m = 100.0; expected a target the pulsed laser model covers, at most 1000 m^2"),
])
def test_bad_pulsed_or_nrlmsis_input_is_one_line_exit_2(tmp_path, command, sets, fragment):
    """The mistakes a new user makes with the pulsed laser and NRLMSIS: one line, exit 2,
    before any node starts."""
    args = [command, str(DEFAULT), "--quiet", "--out", str(tmp_path / "x")]
    for x in sets:
        args += ["--set", x]
    proc = run_cli(*args)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert not (tmp_path / "x" / "logs").exists()  # nothing was started


@pytest.mark.parametrize("extra, fragment", [
    (["--record", "some"], "--record 'some'; expected one of all, passes"),
    (["--record", "all", "--no-record"], "--record all with --no-record"),
])
def test_bad_record_value_is_one_line_exit_2(tmp_path, extra, fragment):
    proc = run_cli("run", str(DEFAULT), "--quiet", "--out", str(tmp_path / "x"), *extra)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert not (tmp_path / "x" / "logs").exists()  # nothing was started


def test_bad_record_value_for_a_recorder_node_is_one_line_exit_2(tmp_path):
    domain_id, lock = domain_lock.claim_domain_id()  # no other run's, should it start
    try:
        proc = run_cli("node", "recorder", str(DEFAULT), "--record", "every", "--domain-id",
                       str(domain_id), "--out", str(tmp_path / "n"))
    finally:
        lock.close()
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--record 'every'; expected one of all, passes" in lines[0]


# --- issue 19: flags and output paths that are nonsense: one line, exit 2, nothing written ----

NETWORK = ROOT / "config" / "examples" / "network.yaml"
VARY = ["--vary", "laser.coupling_N_per_W=uniform:1e-5:2e-5", "--samples", "2"]


def _one_error_line(capsys, code, want_code, *fragments):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == want_code and "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("laser-station: error: "), err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("args, fragments", [
    (["montecarlo", str(DEFAULT), *VARY, "--seed", "-1"],
     ["--seed -1; expected an integer 0 <= N < 2**63"]),
    (["run", str(DEFAULT), "--domain-id", "-1"], ["--domain-id -1; expected 0 <= N <= 232"]),
    (["run", str(DEFAULT), "--domain-id", "233"], ["--domain-id 233; expected 0 <= N <= 232"]),
    (["run", str(DEFAULT), "--domain-id", "100000"], ["--domain-id 100000; expected"]),
    (["node", "tracker", str(DEFAULT), "--domain-id", "233"], ["--domain-id 233"]),
    (["check-node", "tracker", "--domain-id", "-1"], ["--domain-id -1"]),
    (["check-node", "tracker", "--timeout", "0"], ["--timeout 0.0; expected 0 < SECONDS"]),
    (["check-node", "tracker", "--timeout", "nan"], ["--timeout nan; expected 0 < SECONDS"]),
    (["check-node", "nowhere/tracker", "--scenario", str(NETWORK)],
     ["role 'nowhere/tracker'", "metsahovi"]),
    (["check-node", "tracker", "--scenario", str(NETWORK)],
     ["role 'tracker' in a station network; expected STATION/tracker", "metsahovi/tracker"]),
    (["budget", str(DEFAULT), "--station", "nowhere", "--range-km", "500", "--elevation-deg",
      "45"], ["--station 'nowhere'; expected one of the scenario's stations: thesis_station"]),
    (["budget", str(NETWORK), "--station", "nowhere"], ["--station 'nowhere'", "metsahovi"]),
    (["budget", str(DEFAULT), "--set", "debris.mass_kg=1e5", "--set", "debris.radius_m=100"],
     ["debris.radius_m = 100.0", "at most 1000 m^2 mean projected area"]),
])
def test_bad_flags_are_one_line_exit_2(tmp_path, capsys, monkeypatch, args, fragments):
    from laser_station import cli
    monkeypatch.chdir(tmp_path)  # a default output folder would be made here
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    _one_error_line(capsys, cli.main(args), 2, *fragments)
    assert list(tmp_path.iterdir()) == []  # nothing was made


def test_node_refuses_a_ros_domain_id_out_of_range(tmp_path, capsys, monkeypatch):
    from laser_station import cli
    monkeypatch.chdir(tmp_path)
    for value, fragment in (("300", "ROS_DOMAIN_ID 300; expected 0 <= N <= 232"),
                            ("x1", "ROS_DOMAIN_ID 'x1'; expected an integer")):
        monkeypatch.setenv("ROS_DOMAIN_ID", value)
        _one_error_line(capsys, cli.main(["node", "tracker", str(DEFAULT)]), 2, fragment)
    assert list(tmp_path.iterdir()) == []


def test_budget_json_is_json_when_the_target_never_melts(capsys):
    from laser_station import cli
    code = cli.main(["budget", str(DEFAULT), "--set", "laser.model=pulsed", "--set",
                     "laser.pulse_energy_J=1", "--range-km", "500", "--elevation-deg", "45",
                     "--json"])
    out = capsys.readouterr().out

    def no_constant(name):
        raise AssertionError(f"{name} is not JSON")
    data = json.loads(out, parse_constant=no_constant)
    assert code == 0 and None in data.values(), data


def _file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("keep me\n")
    return f


@pytest.mark.parametrize("make_args, fragment", [
    (lambda f, d: ["simulate", str(DEFAULT), "--out", str(f)], "--out {f} is a file"),
    (lambda f, d: ["simulate", str(DEFAULT), "--out", str(f / "sub")],
     "--out {f}/sub: {f} is a file"),
    (lambda f, d: ["sweep", str(DEFAULT), "--grid", "laser.coupling_N_per_W=1e-5,2e-5",
                   "--out", str(f)], "--out {f} is a file"),
    (lambda f, d: ["montecarlo", str(DEFAULT), *VARY, "--out", str(f)], "--out {f} is a file"),
    (lambda f, d: ["run", str(DEFAULT), "--out", str(f)], "--out {f} is a file"),
    (lambda f, d: ["simulate", str(DEFAULT), "--out", "/proc/x"], "--out /proc/x cannot be "
                                                                  "written"),
    (lambda f, d: ["report", str(d / "bag"), "--out", "/proc/x"], "--out /proc/x cannot be "
                                                                  "written"),
    (lambda f, d: ["passes", str(DEFAULT), "--csv", "/proc/x.csv"], "--csv /proc/x.csv cannot "
                                                                    "be written"),
    (lambda f, d: ["passes", str(DEFAULT), "--csv", "/dev/full"], "--csv /dev/full is not a "
                                                                  "regular file"),
    (lambda f, d: ["passes", str(DEFAULT), "--csv", str(d)], "--csv {d} is a folder"),
    (lambda f, d: ["passes", str(DEFAULT), "--csv", str(f / "p.csv")],
     "--csv {f}/p.csv: {f} is a file"),
], ids=["simulate_file", "simulate_under_a_file", "sweep_file", "montecarlo_file", "run_file",
        "simulate_proc", "report_proc", "passes_proc", "passes_dev_full", "passes_folder",
        "passes_under_a_file"])
def test_an_unusable_output_path_is_one_line_exit_2(tmp_path, capsys, monkeypatch, make_args,
                                                    fragment):
    from laser_station import cli
    monkeypatch.chdir(tmp_path)
    f, d = _file(tmp_path), tmp_path / "folder"
    d.mkdir()
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code = cli.main(make_args(f, d))
    _one_error_line(capsys, code, 2, fragment.format(f=f, d=d))
    assert f.read_text() == "keep me\n"
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing made or left
