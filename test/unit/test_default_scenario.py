"""The default scenario (config/default.yaml, the thesis baseline) is what its comments say.

Its RAAN and argument of latitude were chosen so that the first pass goes nearly overhead the
station (60 N, 30 E) about 10 minutes after the epoch: the thesis's engagement geometry
(Karampudi 2019, Sec. 3.5: the laser fires from epsilon = 30 deg on an approaching target),
met early so that a short run shows an engagement. The schema's defaults are the same scenario,
so that ``load_scenario(None)`` (an installed wheel without config/) is the baseline too.
"""

from pathlib import Path

from laser_station.app import passes
from laser_station.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"


def test_the_first_pass_is_nearly_overhead_about_ten_minutes_after_the_epoch():
    s = load_scenario(DEFAULT)
    first = passes.predict(s, days=0.1).rows[0]
    assert 8 * 60 <= first["culmination_s"] <= 12 * 60, first
    assert first["max_elevation_deg"] > 85.0, first  # 89.7 deg: not a pass at the edge
    # The whole approach above epsilon: tens of seconds, more than one 30 s engagement.
    assert first["approach_end_s"] - first["approach_start_s"] > 30.0, first


def test_the_schema_defaults_are_the_default_scenario():
    # Every value but the name, which the file's is (output.name: "default").
    assert load_scenario(DEFAULT).output.name == "default"
    assert load_scenario(None).to_dict() == load_scenario(DEFAULT,
                                                          {"output.name": None}).to_dict()
