"""The progress bar of simulate and run (``laser_station.progress``): on a terminal only."""

import io
from pathlib import Path

from laser_station.progress import PerigeeProgress
from laser_station.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_bar_shows_time_perigee_engagements_and_eta():
    s = load_scenario(DEFAULT, ["orbit.altitude_km=600", "stop.max_duration_s=31536000"])
    out = Terminal()
    with PerigeeProgress(s, stream=out) as bar:
        bar.update(3.0 * 86400.0, 599.0e3, 14)
        # The larger of the time and the descent fractions: 3 of 365 days.
        assert bar.fraction == 3.0 / 365.0
        bar.update(4.0 * 86400.0, 600.0e3, 15)  # the perigee back up: the lowest counts
        assert abs(bar.best_km - 1.0) < 1e-9 and bar.fraction == 4.0 / 365.0
    text = out.getvalue()
    assert "t = 4.00 d of 365 d, perigee 600.0 km (target 120), 15 engagements" in text
    assert "ETA" in text


def test_descent_drives_the_bar_when_it_is_further_along():
    s = load_scenario(DEFAULT)  # 221.9 km down to 120 km within 5 days
    with PerigeeProgress(s, stream=Terminal()) as bar:
        bar.update(3600.0, 170.0e3, 1)
        assert abs(bar.fraction - (221.863 - 170.0) / (221.863 - 120.0)) < 1e-6
        assert bar.status(3600.0, 170.0e3, 1).startswith("t = 1.00 h of 5 d, perigee 170.0")


def test_no_bar_without_a_terminal():
    out = io.StringIO()
    with PerigeeProgress(load_scenario(DEFAULT), stream=out) as bar:
        bar.update(100.0, 200.0e3, 0)
    assert bar.bar is None and out.getvalue() == ""


def _figures(**values):
    from laser_station.sim.result import Figures
    base = dict(deorbited=False, deorbit_time_s=float("nan"), engagements=0, passes=0,
                laser_on_time_s=0.0, delta_v_laser_m_s=0.0, final_t_s=0.0,
                final_perigee_altitude_km=float("nan"), sim_steps=0)
    return Figures(**{**base, **values})


def _last_state(text: str) -> str:
    """The bar as a terminal shows it last: tqdm redraws it after a carriage return."""
    return [part for part in text.replace("\n", "\r").split("\r") if part.strip()][-1]


def test_the_end_shows_100_percent_the_final_perigee_and_engagements():
    s = load_scenario(DEFAULT)  # 5 days at most, target 120 km
    out = Terminal()
    fig = _figures(final_t_s=7200.0, sim_steps=40, deorbited=True, deorbit_time_s=7200.0,
                  engagements=1, passes=1, final_perigee_altitude_km=119.6)
    with PerigeeProgress(s, stream=out) as bar:
        bar.update(1800.0, 221.0e3, 0)  # the last update came long before the end
        assert bar.fraction < 0.05
        bar.finish(fig)
        bar.phase("writing outputs (8 files)")
    last = _last_state(out.getvalue())
    assert last.startswith("100%"), last
    assert "t = 2.00 h of 5 d, perigee 119.6 km (target 120), 1 engagement: de-orbited" in last
    assert last.rstrip().split(" [")[0].endswith("; writing outputs (8 files)"), last


def test_an_interrupted_run_keeps_its_fraction_and_says_so():
    s = load_scenario(DEFAULT)
    out = Terminal()
    fig = _figures(final_t_s=43200.0, sim_steps=90, deorbited=False, engagements=0,
                  final_perigee_altitude_km=221.0)
    with PerigeeProgress(s, stream=out) as bar:
        bar.update(36000.0, 221.5e3, 0)
        bar.finish(fig, interrupted=True)
        # 12 h of the 5 days (the perigee barely down): the time fraction, not a full bar.
        assert bar.fraction == 43200.0 / (5 * 86400.0)
    last = _last_state(out.getvalue())
    assert last.startswith(" 10%"), last
    assert "perigee 221.0 km (target 120), 0 engagements: interrupted" in last


def test_no_bar_without_a_terminal_at_the_end_either():
    out = io.StringIO()
    with PerigeeProgress(load_scenario(DEFAULT), stream=out) as bar:
        bar.finish(_figures(final_t_s=60.0, engagements=0, final_perigee_altitude_km=221.0))
        bar.phase("writing outputs (3 files)")
    assert out.getvalue() == ""


def test_default_simulate_ends_its_bar_at_100_percent_and_counts_what_it_writes(
        tmp_path, monkeypatch, capsys):
    """The default scenario through ``laser-station simulate``'s own function, its stderr a
    terminal: the bar's last state is 100 % with summary.json's final perigee and engagement
    count, and the "writing outputs" count is the number of files written."""
    import argparse
    import json
    import re

    from laser_station.commands.simulate import simulate

    terminal = Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    out = tmp_path / "run"
    args = argparse.Namespace(scenario=DEFAULT, overrides=[], out=out, reference=False,
                              quiet=False)
    assert simulate(args, release=lambda: None) == 0
    summary = json.loads((out / "summary.json").read_text())
    last = _last_state(terminal.getvalue())
    assert last.startswith("100%"), last
    n = summary["engagements"]
    assert (f"perigee {summary['final_perigee_altitude_km']:.1f} km (target 120), {n} "
            f"engagement{'' if n == 1 else 's'}: de-orbited") in last, last
    said = int(re.search(r"writing outputs \((\d+) files\)", last).group(1))
    written = [p for p in out.iterdir() if p.is_file()]
    wrote_line = [line for line in capsys.readouterr().out.splitlines()
                  if line.startswith("wrote: ")][-1]
    assert said == len(written) == len(wrote_line.split(", ")), (said, written, wrote_line)


def test_planned_outputs_are_what_write_all_writes(tmp_path):
    """The count the bar shows is the files :func:`output.write_all` returns, in its order."""
    from laser_station.app import output
    from laser_station.sim import engine
    s = load_scenario(DEFAULT, ["stop.max_duration_s=7200"])
    result = engine.simulate(s)
    assert output.planned_outputs(result) == list(output.write_all(result, tmp_path))
