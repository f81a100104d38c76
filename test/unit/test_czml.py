"""``trajectory.czml`` (``app.czml``): a CZML document that reads back and puts the debris
where the project's Earth rotation puts it.

The structure is checked from the CZML Guide (AnalyticalGraphicsInc/czml-writer wiki, *CZML
Structure* and *Packet*): a JSON list of packets, the first ``id = "document"`` with
``version = "1.0"``; times and intervals ISO 8601; references ``id#property`` to packets of
the document. The file is read twice: by ``json`` and by czml3's own models
(``czml3.Document.load``, which validates every packet and gives back the same content).

The positions are checked against an independent rotation: skyfield's ``TEME_to_ITRF``
(skyfield 1.55, ``skyfield.sgp4lib``: Vallado et al. 2006, AIAA 2006-6753, Appendix C, its
own IAU 1982 GMST from the Julian date of each sample, with zero polar motion), which is the
rotation the module docstring names, written by someone else; the stations against skyfield's
WGS84 ``wgs84.latlon(...).itrs_xyz``.
"""

from datetime import datetime, timezone
import json
from pathlib import Path
import re

from czml3 import Document  # the library that wrote the file reads it back
import numpy as np
import pytest
from skyfield.api import wgs84  # test only: an independent geodetic-to-Earth-fixed
from skyfield.sgp4lib import TEME_to_ITRF  # test only: an independent TEME-to-Earth-fixed

from laser_station.app import czml, output, plots
from laser_station.physics.frames import Site
from laser_station.scenario import load_scenario
from laser_station.sim import engine

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
MM = 1e-3  # m
# ISO 8601 UTC date-time as czml3 writes it (the CZML Guide's example form), and an interval.
ISO_RE = r"\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?Z"
INTERVAL_RE = re.compile(rf"^{ISO_RE}/{ISO_RE}$")


def _utc(text: str) -> datetime:
    assert re.fullmatch(ISO_RE, text), text
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def _interval(text: str) -> tuple[datetime, datetime]:
    assert INTERVAL_RE.match(text), text
    a, b = text.split("/")
    return _utc(a), _utc(b)


@pytest.fixture(scope="module")
def default_run():
    # The default scenario over its first 2 h (a pass and its 30 s engagement included).
    return engine.simulate(load_scenario(DEFAULT, ["stop.max_duration_s=7200"]))


@pytest.fixture(scope="module")
def written(default_run, tmp_path_factory):
    """write_all's files without the plots (seconds of drawing this test does not look at),
    and the names planned_outputs gave for them."""
    out = tmp_path_factory.mktemp("run")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(output, "plot_jobs", lambda result: [])
        paths = output.write_all(default_run, out, parallel=False)
        planned = output.planned_outputs(default_run)
    assert list(paths) == planned and "czml" in planned
    return paths, json.loads(paths["czml"].read_text())


def test_the_document_reads_back_as_czml(default_run, written):
    paths, doc = written
    assert paths["czml"] == paths["summary"].parent / "trajectory.czml"
    # czml3's own models read the file and give back what json reads.
    assert Document.load(paths["czml"]).to_dict() == doc
    head = doc[0]
    assert (head["id"], head["version"]) == ("document", "1.0")
    assert head["name"] == default_run.scenario["output"]["name"] == "default"  # its file's
    assert head["description"].startswith(" ".join(plots.run_title(default_run).splitlines()))
    ids = [p["id"] for p in doc]
    assert len(set(ids)) == len(ids)
    assert ids[1:] == ["debris", "station/thesis_station", "beam/thesis_station"]
    # The clock: over the samples from the scenario epoch, 60 s of the run per second.
    t = np.asarray(default_run.trajectory["t_s"])
    epoch = datetime(2025, 1, 1, tzinfo=timezone.utc)  # config/default.yaml orbit.epoch_utc
    clock = head["clock"]
    start, stop = _interval(clock["interval"])
    # The ISO times carry the microsecond: within half of one of the samples' times.
    assert abs((start - epoch).total_seconds() - t[0]) <= 0.5e-6
    assert abs((stop - epoch).total_seconds() - t[-1]) <= 0.5e-6
    assert _utc(clock["currentTime"]) == start
    assert clock["multiplier"] == czml.CLOCK_MULTIPLIER == 60.0
    assert _interval(doc[1]["availability"]) == _interval(clock["interval"])
    # Every reference names a packet of this document and its position.
    for p in doc:
        for ref in p.get("polyline", {}).get("positions", {}).get("references", []):
            target, prop = ref.split("#")
            assert target in ids and prop == "position"


def test_the_samples_are_the_trajectory_rotated_to_earth_fixed(default_run, written):
    _, doc = written
    position = doc[1]["position"]
    assert position["referenceFrame"] == "FIXED"
    assert _utc(position["epoch"]) == datetime(2025, 1, 1, tzinfo=timezone.utc)
    samples = np.asarray(position["cartesian"]).reshape(-1, 4)
    traj = default_run.trajectory
    t = np.asarray(traj["t_s"])
    keep = np.concatenate(([True], np.diff(t) > 0))
    # The times are the samples' own, to the last bit (JSON carries the shortest repr).
    assert np.array_equal(samples[:, 0], t[keep]) and samples.shape[0] >= 100
    r_teme_km = np.stack([np.asarray(traj[k])[keep] for k in ("x_m", "y_m", "z_m")]) / 1e3
    jd = 2460676.5  # 2025-01-01T00:00:00 UTC (Meeus 1998 Ch. 7); UT1 = UTC, as the project
    r_itrf_km, _ = TEME_to_ITRF(np.full(t[keep].size, jd), r_teme_km, np.zeros_like(r_teme_km),
                                fraction_ut1=t[keep] / 86400.0)  # s per day (skyfield's UT1 day)
    # Within 1 mm: the project's constant GMST rate drifts ~1e-10 rad/day from skyfield's
    # polynomial, 0.1 mm over these 2 h at 6600 km.
    assert np.max(np.linalg.norm(samples[:, 1:] - r_itrf_km.T * 1e3, axis=1)) < 1 * MM
    # A rotation: the distance from the centre unchanged; the debris over the ground it is.
    assert np.allclose(np.linalg.norm(samples[:, 1:], axis=1),
                       np.linalg.norm(r_teme_km, axis=0) * 1e3, rtol=0, atol=1e-6)
    assert position["interpolationAlgorithm"] == "LAGRANGE"  # 30 s apart at most
    assert position["interpolationDegree"] == czml.LAGRANGE_DEGREE


def test_the_stations_and_the_beam(default_run, written):
    _, doc = written
    station = doc[2]
    st = default_run.scenario["station"]
    assert station["label"]["text"] == st["name"] == "thesis_station"
    assert station["position"]["referenceFrame"] == "FIXED"
    want_m = wgs84.latlon(st["latitude_deg"], st["longitude_deg"],
                          elevation_m=st["altitude_m"]).itrs_xyz.m
    assert np.linalg.norm(np.asarray(station["position"]["cartesian"]) - want_m) < 1 * MM
    # The beam is available exactly while the station fires (the ledger's intervals, to
    # the microsecond the ISO times carry).
    beam = doc[3]
    assert beam["polyline"]["arcType"] == "NONE"  # a straight line, not a geodesic
    epoch = datetime(2025, 1, 1, tzinfo=timezone.utc)
    got = [_interval(iv) for iv in beam["availability"]]
    assert len(got) == default_run.engagements == 1
    for (a, b), (ta, tb) in zip(got, default_run.engagement_intervals_s):
        assert abs((a - epoch).total_seconds() - ta) <= 0.5e-6
        assert abs((b - epoch).total_seconds() - tb) <= 0.5e-6
        assert tb - ta == pytest.approx(30.0)  # laser.max_engagement_s of the default


def test_a_networks_intervals_from_the_series_are_the_ledgers(default_run):
    """The rule for a network's stations (runs of firing rows in the time series) gives the
    one station's ledger intervals back when the run is dressed as a network of two, one of
    which never fires."""
    class Network:
        scenario = dict(default_run.scenario,
                        stations=[dict(default_run.scenario["station"], name="a"),
                                  dict(default_run.scenario["station"], name="b")])
        force = np.asarray(default_run.timeseries["laser_force_N"])
        timeseries = {"t_s": default_run.timeseries["t_s"], "laser_force_N@a": force,
                      "laser_force_N@b": np.zeros_like(force)}
        engagement_intervals_s = default_run.engagement_intervals_s
    got = czml.firing_intervals_s(Network())
    assert got["b"] == []
    assert np.array_equal(got["a"], default_run.engagement_intervals_s)


def test_a_networks_beams_are_its_stations_engagements(tmp_path):
    """A real network (config/examples/network.yaml, 5 h: six engagements at three stations):
    each station's beam intervals are as many and as long as the ledger's figures for it, and
    together they are the run's engagement intervals."""
    run = engine.simulate(load_scenario(ROOT / "config" / "examples" / "network.yaml",
                                        ["stop.max_duration_s=18000"]))
    doc = json.loads(czml.write_run_czml(run, tmp_path).read_text())
    epoch = datetime(2025, 1, 1, tzinfo=timezone.utc)  # the example's orbit.epoch_utc
    seen = []
    for name, figures in run.stations.items():
        (beam,) = [p for p in doc if p["id"] == f"beam/{name}"]
        spans = [[(t - epoch).total_seconds() for t in _interval(iv)]
                 for iv in beam["availability"]]
        assert len(spans) == figures["engagements"] >= 1, name
        assert sum(b - a for a, b in spans) == pytest.approx(figures["laser_on_time_s"],
                                                             abs=1e-5), name
        seen += spans
    assert np.allclose(sorted(seen), run.engagement_intervals_s, rtol=0, atol=0.5e-6)


def test_sparse_samples_are_joined_by_lines(tmp_path):
    t = np.array([0.0, 30.0, 630.0])
    r = np.tile([7.0e6, 0.0, 0.0], (3, 1))
    doc = json.loads(czml.write_czml(tmp_path / "x.czml", czml.czml_packets(
        t, r, "2025-01-01T00:00:00Z", "x")).read_text())
    assert doc[1]["position"]["interpolationAlgorithm"] == "LINEAR"
    assert [p["id"] for p in doc] == ["document", "debris"]  # no station, no beam


@pytest.mark.parametrize("t, r, match", [
    ([0.0, 1.0], np.zeros((3, 3)), r"shapes"),
    ([0.0], np.zeros((1, 3)), r"N >= 2"),
    ([0.0, 0.0], np.ones((2, 3)), r"strictly increasing"),
    ([0.0, 1.0], [[np.nan] * 3, [1.0] * 3], r"NaN"),
])
def test_bad_samples_are_refused_in_one_line(t, r, match):
    with pytest.raises(ValueError, match=match) as err:
        czml.czml_packets(t, r, "2025-01-01T00:00:00Z", "x")
    assert "\n" not in str(err.value)


def test_a_bad_epoch_is_named():
    with pytest.raises(ValueError, match=r"epoch_utc = 'yesterday'; expected an ISO 8601"):
        czml.czml_packets([0.0, 1.0], np.ones((2, 3)), "yesterday", "x")


def test_no_trajectory_no_file(tmp_path):
    class Steps:  # a run with steps only (an old bag, --no-record): no dense samples
        trajectory = {}
        timeseries = {"t_s": [0.0, 600.0]}
    assert czml.write_run_czml(Steps(), tmp_path) is None
    Steps.trajectory = {"t_s": np.array([5.0, 5.0]), "x_m": np.ones(2), "y_m": np.ones(2),
                        "z_m": np.ones(2)}  # one time twice: one sample
    assert czml.write_run_czml(Steps(), tmp_path) is None
    assert not list(tmp_path.iterdir())
    assert czml.samples_of(Steps()) is None


def test_the_station_site_is_the_projects_geodetic():
    # The station packet's position is frames.geodetic_to_ecef's (WGS84), as every plot's.
    site = Site.from_degrees(60.0, 30.0, 0.0)
    (station,) = [p for p in czml.czml_packets([0.0, 1.0], np.ones((2, 3)) * 7e6,
                                               "2025-01-01T00:00:00Z", "x",
                                               stations=[("s", site)])
                  if p.id == "station/s"]
    assert np.array_equal(station.to_dict()["position"]["cartesian"], site.r_ecef_m)
