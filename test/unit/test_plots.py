"""The run's and the studies' figures (``app/plots.py``, ``app/groundtrack.py``,
``app/study_plots.py``), asserted on the figure objects, not on pixels.

Runs: the default scenario (events policy: steps of up to 600 s, no dense samples); the same
with fixed 10 s steps and every row kept, whose rows stand in for a run's dense samples
(``result.trajectory``: the same keys, the same states); a four-day campaign without drag and
with a weak coupling (many engagements, the campaign plot, the long-run ground track); the
network's first 20 minutes; a pulsed laser's first pass.
"""

import math
from pathlib import Path
import re

import matplotlib
import numpy as np
import pytest

from laser_station.app import groundtrack, plots, study_plots
from laser_station.physics import passes as pass_physics
from laser_station.physics.constants import R_EARTH_WGS84_m
from laser_station.physics.frames import EarthRotation, Site
from laser_station.scenario import load_scenario
from laser_station.sim import engine
from laser_station.studies import Axis, Dist

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "config" / "default.yaml"
NETWORK = ROOT / "config" / "examples" / "network.yaml"
#: A unit in parentheses or brackets ("(km)", "(deg, east)", "[m/s]", "(count)", "(-)").
UNIT = re.compile(r"\([^()]+\)|\[[^\[\]]+\]")


def _run(path, sets=()):
    return engine.simulate(load_scenario(path, list(sets)))


#: The steps alone, without dense samples (output.sample_s and pass_sample_s 0): the plots'
#: path for a run without them (an older bag, a run that switched sampling off).
NO_SAMPLES = ("output.sample_s=0", "output.pass_sample_s=0")


@pytest.fixture(scope="module")
def default_run():
    return _run(DEFAULT, NO_SAMPLES)


@pytest.fixture(scope="module")
def dense_run():
    """The default run with its dense samples: the rows of a fixed 10 s run of the same
    scenario, under the keys ``result.trajectory`` has."""
    result = _run(DEFAULT)
    fine = _run(DEFAULT, ["integrator.policy=fixed", "integrator.step_s=10",
                          "output.decimate_s=0"])
    cols = fine.timeseries
    traj = {k: np.asarray(cols[k], float) for k in
            ("t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")}
    traj["elevation_deg"] = np.asarray(cols["geometric_elevation_deg"], float)
    result.trajectory = traj
    return result


@pytest.fixture(scope="module")
def campaign_run():
    return _run(DEFAULT, ["atmosphere.model=none", "laser.coupling_N_per_W=1e-8",
                          "stop.max_duration_s=345600"])


@pytest.fixture(scope="module")
def network_run():
    return _run(NETWORK, ["stop.max_duration_s=1200"])


@pytest.fixture(scope="module")
def tle_run():
    """The catalogued target's first 10 minutes: the longest title's first line."""
    return _run(ROOT / "config" / "examples" / "tle_target.yaml", ["stop.max_duration_s=600"])


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _axes_labels_have_units(fig):
    """Every visible axes' non-empty x and y labels carry a unit; each has one at least."""
    checked = 0
    for ax in fig.axes:
        if not ax.get_visible() or (not ax.get_xticks().size and not ax.get_yticks().size):
            continue
        labels = [t for t in (ax.get_xlabel(), ax.get_ylabel()) if t]
        assert labels, f"an axes without a label: {ax.get_title()!r}"
        for text in labels:
            assert UNIT.search(text), f"no unit in the axis label {text!r}"
            checked += 1
    return checked


def _integer_ticks(axis) -> bool:
    ticks = axis.get_ticklocs()
    lo, hi = axis.get_view_interval()
    shown = ticks[(ticks >= min(lo, hi)) & (ticks <= max(lo, hi))]
    return shown.size > 0 and bool(np.all(shown == np.round(shown)))


def _title_of(fig) -> str:
    parts = [fig.get_suptitle()] + [ax.get_title() for ax in fig.axes]
    return "\n".join(parts)


def _run_figures(result):
    figs = {"altitude": plots.figure_altitude(plt, result),
            "stations": plots.figure_stations(plt, result),
            "elevation": plots.figure_elevation(plt, result),
            "groundtrack": groundtrack.figure_groundtrack(plt, result)}
    if result.engagement_intervals_s:
        figs["engagements"] = plots.figure_engagements(plt, result)
    if result.final_t_s > plots.LONG_RUN_S:
        figs["campaign"] = plots.figure_campaign(plt, result)
    return figs


@pytest.mark.parametrize("which", ["default_run", "dense_run", "campaign_run", "network_run"])
def test_every_figure_has_units_and_says_what_was_run(which, request):
    result = request.getfixturevalue(which)
    sc = result.scenario
    sites = sc["stations"] if "stations" in sc else [sc["station"]]
    for name, fig in _run_figures(result).items():
        fig.canvas.draw()
        assert _axes_labels_have_units(fig) >= 2, name
        title = _title_of(fig)
        # The run's own values, read from its scenario: the target, the laser, the station.
        assert f"{sc['debris']['mass_kg']:g} kg {sc['debris']['shape']}" in title, name
        assert f"eps {sc['laser']['min_elevation_deg']:g} deg" in title, name
        assert sites[0]["name"] in title or f"{len(sites)} stations" in title, name


def test_the_title_names_the_scenario_file_and_the_values_it_was_run_with(tmp_path,
                                                                           network_run):
    """The title's first words are the scenario's name: its file's (``output.name``, filled
    by load_scenario from the file's stem), or the name the scenario sets; then the values
    run, a network's per-station laser keys beside the common ones."""
    title = plots.run_title(network_run)
    assert title.startswith("scenario 'network': 3 stations (metsahovi, potsdam, mendeleevo)")
    # network.yaml: Cm 2e-6 N/W (0.2 dyne/W), 5e5 W/m^2 (50 W/cm^2), Potsdam's 1e6 W/m^2,
    # epsilon 10 deg, Mendeleevo's 20 deg.
    assert "Cm 0.2 dyne/W, 50 W/cm² (potsdam 100 W/cm²), eps 10 deg (mendeleevo 20 deg)" \
        in title
    for name, fig in _run_figures(network_run).items():
        assert "scenario 'network'" in _title_of(fig), name
    # A file of another name, the same scenario: that name, in every mode's result.
    copy = tmp_path / "three_ilrs_sites.yaml"
    copy.write_text(NETWORK.read_text())
    run = _run(copy, ["stop.max_duration_s=600"])
    assert run.scenario["output"]["name"] == "three_ilrs_sites"
    assert plots.run_title(run).startswith("scenario 'three_ilrs_sites': 3 stations")
    assert run.summary()["scenario"]["output"]["name"] == "three_ilrs_sites"
    # A name the scenario sets (or --set) is kept; the name travels in the scenario's dict
    # (the bag's scenario topic, a study's runs), so a loaded dict keeps it too.
    named = load_scenario(copy, ["output.name=ILRS trio"])
    assert named.output.name == "ILRS trio"
    assert load_scenario(named.to_dict()).output.name == "ILRS trio"
    assert load_scenario(None).output.name is None


def test_the_title_gives_a_pulsed_laser_and_a_catalogued_target_their_own_values(request):
    lodr = load_scenario(ROOT / "config" / "literature" / "phipps2012_lodr.yaml").to_dict()
    # phipps2012_lodr.yaml: 7.3 kJ, 10 Hz, 5 ns, 1.06 um, 13 m, epsilon 30 deg.
    assert plots.laser_text(lodr) == ("pulsed 7300 J, 10 Hz, 5 ns, 1.06 µm, aperture 13 m, "
                                      "eps 30 deg")
    # DELTA 1 DEB (06251), by its TLE and by its OMM: the catalogue number, the element
    # epoch (2006-06-25T19:46:43.98 UTC) and the start orbit from the first row (SGP4's
    # state: perigee ~380 km, inclination 58.06 deg in the element set).
    tle = request.getfixturevalue("tle_run")
    omm = _run({"orbit": {"omm_file": str(ROOT / "test" / "reference"
                                          / "delta1_deb_06251_omm.json")},
                "stop": {"perigee_altitude_km": 120.0, "max_duration_s": 600.0}})
    for run, source in ((tle, "TLE"), (omm, "OMM")):
        text = plots.orbit_text(run)
        assert text.startswith(f"NORAD 6251 ({source} of 2006-06-25), start 3"), text
        assert re.search(r"i 58\.[01] deg$", text), text
        assert "NORAD 6251" in plots.run_title(run)


@pytest.mark.parametrize("which", ["tle_run", "network_run", "default_run"])
def test_no_title_is_clipped(which, request):
    """Every title's drawn extent lies inside its figure (the TLE target's first line, 119
    characters, ran past the 9-inch altitude figure's edge); each line at most
    plots.TITLE_CHARS characters."""
    result = request.getfixturevalue(which)
    for line in plots.run_title(result).splitlines():
        assert len(line) <= plots.TITLE_CHARS, line
    for name, fig in _run_figures(result).items():
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        box = fig.bbox
        texts = [fig._suptitle] if fig._suptitle is not None else []
        texts += [ax.title for ax in fig.axes if ax.get_visible() and ax.get_title()]
        assert texts, name
        for text in texts:
            ext = text.get_window_extent(renderer)
            assert box.x0 - 0.5 <= ext.x0 and ext.x1 <= box.x1 + 0.5, (name, text.get_text())
            assert ext.y1 <= box.y1 + 0.5, (name, text.get_text())


def test_the_daily_mean_ends_where_the_run_does():
    t_s = np.arange(0.0, 3.05 * 86400.0, 60.0)
    when_d, mean = plots.daily_mean(t_s, np.ones_like(t_s))
    assert when_d[-1] < t_s[-1] / 86400.0 and when_d[0] > 0.0
    np.testing.assert_allclose(when_d[:3], [0.5, 1.5, 2.5], atol=1e-3)  # whole days: noon
    np.testing.assert_allclose(mean, 1.0)


def test_an_engagement_panel_draws_the_samples_and_the_rows(dense_run):
    """The perigee and the elevation around an engagement are the rows and the dense samples
    together: the finer of the two wherever one is (a long run's samples are thinned)."""
    fig = plots.figure_engagements(plt, dense_run)
    ax = fig.axes[0]
    (a, b), = dense_run.engagement_intervals_s[:1]
    t_rows = np.asarray(dense_run.timeseries["t_s"], float)
    t_traj = np.asarray(dense_run.trajectory["t_s"], float)
    margin = plots.ENGAGEMENT_MARGIN_S
    want = np.union1d(t_rows[(t_rows >= a - margin) & (t_rows <= b + margin)],
                      t_traj[(t_traj >= a - margin) & (t_traj <= b + margin)])
    geometric = next(line for line in ax.get_lines() if line.get_label() == "elevation (geometry)")
    np.testing.assert_allclose(geometric.get_xdata() + a, want)
    perigee = next(line for other in fig.axes for line in other.get_lines()
                   if line.get_label().startswith("perigee altitude"))
    assert perigee.get_xdata().size == want.size
    assert "first" not in fig.get_suptitle()  # all shown: the outcome line counts them


def test_a_long_runs_ground_track_draws_each_later_pass_as_a_line(campaign_run):
    """After its first day a long run's line is its passes (above a station's horizon), so
    that every firing point lies on a drawn track, not only the first day's."""
    from matplotlib.collections import LineCollection
    fig = groundtrack.figure_groundtrack(plt, campaign_run)
    first, passes = [c for c in fig.axes[0].collections if isinstance(c, LineCollection)]
    assert np.all(np.asarray(first.get_array()) <= plots.TRACK_LINE_S / 86400.0)
    t_d = np.asarray(passes.get_array())  # each segment's start, days (a 4-day run)
    later = t_d > plots.TRACK_LINE_S / 86400.0
    assert later.all()
    t_pass, _ = groundtrack.pass_samples(campaign_run, plots.TRACK_LINE_S)
    # Every later segment starts at a sample above the horizon (1e-9 d: the unit's rounding).
    assert np.min(np.abs(t_d[later][:, None] * 86400.0 - t_pass[None, :]), axis=1).max() < 1e-4
    fire_t = np.asarray(campaign_run.timeseries["t_s"])[plots.station_series(campaign_run)[0]
                                                        ["firing"]]
    late_fire = fire_t[fire_t > plots.TRACK_LINE_S]
    assert late_fire.size and np.all(np.min(np.abs(late_fire[:, None] - t_pass[None, :]),
                                            axis=1) <= 30.0)


def test_an_engagement_panel_fills_thinned_samples_in_by_two_body(dense_run):
    """A year's samples are 240 s apart outside passes: the elevation around an engagement is
    filled in every 30 s by two-body arcs, and agrees with the fine run's (10 s) geometry:
    J2 moves the target 0.5 * 2.8e-2 m/s^2 * (240 s)^2 = 0.8 km off a two-body arc (Vallado
    2013 eq. 8-25's largest J2 acceleration at 220 km), 0.1 deg at 500 km of range, the
    bound (measured: 0.011 deg)."""
    import copy
    thin = copy.copy(dense_run)
    every = {k: np.asarray(v) for k, v in dense_run.trajectory.items()}
    thin.trajectory = {k: v[::24] for k, v in every.items()}
    thin.timeseries = {k: np.asarray(v)[:1] for k, v in dense_run.timeseries.items()}
    (a, b), = dense_run.engagement_intervals_s[:1]
    st = plots.station_series(thin)[0]  # the rows (one here: the samples alone)
    near = plots.window_series(thin, st, a - 240.0, b + 240.0)
    assert np.diff(near["fill_t_s"]).max() <= plots.FILL_STEP_S + 1e-6
    assert np.diff(near["t_s"]).max() > 120.0  # the exact samples alone: up to 240 s apart
    # The fine run's state nearest each fill time, carried there by at most 5 s of two-body
    # (J2 over 5 s: 0.4 m), seen from the station.
    from laser_station.physics.frames import look_angles
    from laser_station.physics.orbits import kepler_propagate
    t_f = near["fill_t_s"]
    j = np.argmin(np.abs(every["t_s"][None, :] - t_f[:, None]), axis=1)
    r0 = np.stack([every[k][j] for k in ("x_m", "y_m", "z_m")])
    v0 = np.stack([every[k][j] for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    r, v = kepler_propagate(r0, v0, t_f - every["t_s"][j])
    site = dense_run.scenario["station"]
    want = np.degrees(look_angles(r, v, Site.from_degrees(
        site["latitude_deg"], site["longitude_deg"], site["altitude_m"]), EarthRotation.from_iso(
        dense_run.scenario["orbit"]["epoch_utc"]), t_f).elevation_rad)
    np.testing.assert_allclose(near["fill_elevation_deg"], want, atol=0.1)


def test_thinned_samples_are_filled_in_on_the_ground_track(dense_run):
    """A long run's samples thinned to 240 s (the memory bound) still draw a line: filled in
    by two-body every 30 s, as the rows are."""
    import copy
    thin = copy.copy(dense_run)
    thin.trajectory = {k: np.asarray(v)[::24] for k, v in dense_run.trajectory.items()}
    t, _ = groundtrack.track_samples(thin, math.inf)
    assert np.diff(t).max() <= plots.FILL_STEP_S + 1e-6
    assert t.size > 4 * thin.trajectory["t_s"].size


@pytest.mark.parametrize("which", ["default_run", "network_run"])
def test_count_axes_get_integer_ticks(which, request, campaign_run):
    result = request.getfixturevalue(which)
    # One or two of each a station: matplotlib's default ticks would be 0.25 apart.
    assert max(f["passes"] for f in result.stations.values()) <= 3
    fig = plots.figure_stations(plt, result)
    fig.canvas.draw()
    counts = fig.axes[0]
    assert "count" in counts.get_ylabel() and _integer_ticks(counts.yaxis)
    _axes_labels_have_units(fig)
    fig = plots.figure_campaign(plt, campaign_run)
    fig.canvas.draw()
    counts = fig.axes[0]
    assert "count" in counts.get_ylabel()
    assert _integer_ticks(counts.yaxis) and _integer_ticks(counts.xaxis)


def test_a_long_campaign_says_first_n_of_m_and_the_panels_are_a_grid(campaign_run):
    every = campaign_run.engagement_intervals_s
    assert len(every) > plots.MAX_ENGAGEMENT_PANELS  # the case this test is about
    fig = plots.figure_engagements(plt, campaign_run)
    assert f"first {plots.MAX_ENGAGEMENT_PANELS} of {len(every)}" in fig.get_suptitle()
    shown = [ax for ax in fig.axes if ax.get_visible() and ax.get_title()]
    assert len(shown) == plots.MAX_ENGAGEMENT_PANELS
    rows = {round(ax.get_position().y0, 3) for ax in shown}
    cols = {round(ax.get_position().x0, 3) for ax in shown}
    assert len(rows) >= 2 and len(cols) >= 2
    w, h = fig.get_size_inches()
    assert 0.75 <= w / h <= 2.5  # near matplotlib's default 4:3, not a 6:1 strip
    # The legend is the figure's, below the panels, not on a curve.
    assert fig.legends and not any(ax.get_legend() for ax in shown)


def test_grid_shape_fills_at_most_three_columns():
    for n in range(1, 13):
        rows, cols = plots.grid_shape(n)
        assert cols <= 3 and rows * cols >= n > (rows - 1) * cols


def _track_segments(fig):
    from matplotlib.collections import LineCollection
    ax = fig.axes[0]
    # The track; a long run's later passes are a second collection.
    return np.concatenate([np.asarray(c.get_segments()).reshape(-1, 2, 2)
                           for c in ax.collections if isinstance(c, LineCollection)])


@pytest.mark.parametrize("which", ["default_run", "dense_run", "network_run", "campaign_run"])
def test_the_ground_track_is_a_line_broken_at_the_antimeridian(which, request):
    result = request.getfixturevalue(which)
    seg = _track_segments(groundtrack.figure_groundtrack(plt, result))
    assert seg.shape[0] > 2 and seg.shape[1:] == (2, 2)
    dlon = np.abs(seg[:, 1, 0] - seg[:, 0, 0])
    assert dlon.max() < 180.0
    # A line at every step length: no segment is longer than 30 s of flight (the fill-in's
    # and the dense samples' spacing): 7.8 km/s * 30 s / 6578 km = 2.04 deg of arc, plus the
    # Earth's 0.125 deg in 30 s; 2.5 deg, however long the run's steps.
    lon, lat = np.radians(seg[..., 0]), np.radians(seg[..., 1])
    arc = np.arccos(np.clip(np.sin(lat[:, 0]) * np.sin(lat[:, 1]) + np.cos(lat[:, 0])
                            * np.cos(lat[:, 1]) * np.cos(lon[:, 1] - lon[:, 0]), -1.0, 1.0))
    assert np.degrees(arc.max()) < 2.5


def test_the_filled_track_is_two_body_between_the_rows():
    """The rows' fill-in (events policy: steps up to 600 s, rows up to ~1060 s apart outside
    passes) against a fixed 10 s run of the same scenario, the laser off (Cm 0) so that both
    fly the same orbit. A two-body arc from a row drifts from the true one by what J2 (and
    drag) accelerate it over the time since: 0.5 * a * dt^2 with the J2 acceleration's
    largest magnitude, 3 J2 mu R^2 / r^4 = 2.8e-2 m/s^2 at 220 km (over the poles; Vallado
    2013 eq. 8-25); 3e-2 m/s^2 leaves room for the drag. At 1060 s that is 17 km, 0.15 deg on
    the map: a line's width."""
    from laser_station.physics.orbits import kepler_propagate
    sets = ["laser.coupling_N_per_W=0", "stop.max_duration_s=10800"]
    coarse = _run(DEFAULT, sets)
    fine = _run(DEFAULT, sets + ["integrator.policy=fixed", "integrator.step_s=10",
                                 "output.decimate_s=0"])
    t_fill, r_fill = groundtrack.track_samples(coarse, math.inf)
    assert t_fill.size > 10 * len(coarse.timeseries["t_s"])  # filled in, not the rows
    cols = fine.timeseries
    t_fine = np.asarray(cols["t_s"], float)
    j = np.clip(np.searchsorted(t_fine, t_fill), 0, t_fine.size - 1)
    r0 = np.stack([np.asarray(cols[k], float)[j] for k in ("x_m", "y_m", "z_m")])
    v0 = np.stack([np.asarray(cols[k], float)[j] for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    # The fine run's state at each fill time: at most 10 s of two-body from its row (J2 over
    # 10 s: 0.8 m).
    r_ref, _ = kepler_propagate(r0, v0, t_fill - t_fine[j])
    gap_m = np.linalg.norm(r_fill - r_ref, axis=0)
    t_rows = np.asarray(coarse.timeseries["t_s"], float)
    since_s = t_fill - t_rows[np.searchsorted(t_rows, t_fill, side="right") - 1]
    # At the rows the two runs differ by their own steps (events vs 10 s through the drag):
    # under 150 m in 3 h (measured: 80 m), plus the 10 s two-body step (J2: 1.4 m).
    at_rows = since_s == 0.0
    assert gap_m[at_rows].max() < 150.0
    assert np.all(gap_m <= 0.5 * 3e-2 * since_s**2 + 150.0)
    assert gap_m.max() > 10.0  # it is the two-body fill, not the fine run's states


@pytest.mark.parametrize("which", ["default_run", "network_run", "campaign_run"])
def test_each_pass_has_its_circle_at_its_own_range(which, request):
    result = request.getfixturevalue(which)
    rotation = EarthRotation.from_iso(result.scenario["orbit"]["epoch_utc"])
    mean_r = float(np.mean(np.linalg.norm(np.stack(
        [np.asarray(result.timeseries[k], float) for k in ("x_m", "y_m", "z_m")]), axis=0)))
    marks = groundtrack.station_marks(result, mean_r)
    sites = plots.sites_of(result.scenario)
    for m, st, site in zip(marks, plots.station_series(result), sites):
        radii = groundtrack.pass_radii_m(result, st)
        assert m["passes"] == radii.size
        if radii.size == 0:
            continue
        lat0, lon0 = math.radians(site["latitude_deg"]), math.radians(site["longitude_deg"])
        eps = math.radians(st["eps_deg"])
        # The circle's radius from the textbook formula (Vallado 2013 eq. 11-5, the
        # Earth-central angle to the horizon at elevation eps), with the sphere through the
        # station: lambda = arccos(R cos(eps) / r) - eps.
        r_site = float(np.linalg.norm(Site.from_degrees(
            site["latitude_deg"], site["longitude_deg"], site["altitude_m"]).r_ecef_m))
        want_km = sorted({round(r_site * (math.acos(r_site * math.cos(eps) / r) - eps) / 1e3)
                          for r in np.round(radii / plots.CIRCLE_RADIUS_BIN_m)
                          * plots.CIRCLE_RADIUS_BIN_m})
        got_km = sorted(round(g) for g in m["ground_km"])
        if len(want_km) <= plots.MAX_CIRCLES:
            assert got_km == want_km
        # Each circle's points are at its central angle from the station (1e-9 rad: a
        # rotation of unit vectors in double precision).
        for (clon, clat), g_km in zip(m["circles"], m["ground_km"]):
            ok = np.isfinite(clon)
            la, lo = np.radians(clat[ok]), np.radians(clon[ok])
            central = np.arccos(np.clip(np.sin(lat0) * np.sin(la) + np.cos(lat0) * np.cos(la)
                                        * np.cos(lo - lon0), -1.0, 1.0))
            np.testing.assert_allclose(central, g_km * 1e3 / r_site, atol=1e-9)
        # Every firing row's sub-satellite point is inside its pass's circle (the largest
        # one drawn for the station, plus the circle model's 0.2 deg).
        fire = st["firing"]
        if fire.any():
            cols = result.timeseries
            r = np.stack([np.asarray(cols[k], float)[fire] for k in ("x_m", "y_m", "z_m")])
            lat, lon = pass_physics.subsatellite_point(r, rotation,
                                                       np.asarray(cols["t_s"])[fire])
            central = np.arccos(np.clip(np.sin(lat0) * np.sin(lat) + np.cos(lat0) * np.cos(lat)
                                        * np.cos(lon - lon0), -1.0, 1.0))
            assert np.all(central <= max(m["ground_km"]) * 1e3 / r_site + math.radians(0.2))


def test_dense_samples_are_what_the_altitude_and_elevation_plots_draw(dense_run):
    traj = dense_run.trajectory
    fig = plots.figure_altitude(plt, dense_run)
    ax = fig.axes[0]
    perigee = next(line for line in ax.get_lines() if line.get_label() == "perigee")
    assert perigee.get_xdata().size == traj["t_s"].size
    # The fixed run's rows are the samples: their perigee column and the plot's perigee,
    # computed from the samples' states, are the same formula on the same states
    # (1e-6 km: float rounding of a 6.5e6 m radius).
    from laser_station.physics.orbits import perigee_apogee_radius_m
    r = np.stack([traj[k] for k in ("x_m", "y_m", "z_m")])
    v = np.stack([traj[k] for k in ("vx_m_s", "vy_m_s", "vz_m_s")])
    rp, _ = perigee_apogee_radius_m(r, v)
    np.testing.assert_allclose(perigee.get_ydata(), (rp - R_EARTH_WGS84_m) / 1e3, atol=1e-9)
    fig = plots.figure_elevation(plt, dense_run)
    geometric = next(line for line in fig.axes[0].get_lines()
                     if line.get_label() == "elevation (geometry)")
    np.testing.assert_array_equal(geometric.get_ydata(), traj["elevation_deg"])


def test_the_default_run_draws_its_own_dense_samples():
    """The engine's samples (sim/dense.py) are what the default run's plots draw: 30 s apart,
    1 s in the pass, hundreds of points where the steps are 32."""
    run = _run(DEFAULT)
    traj = plots.trajectory_of(run)
    assert traj is not None and traj["t_s"].size > 10 * len(run.timeseries["t_s"])
    perigee = next(line for line in plots.figure_altitude(plt, run).axes[0].get_lines()
                   if line.get_label() == "perigee")
    assert perigee.get_xdata().size == traj["t_s"].size
    geometric = next(line for line in plots.figure_elevation(plt, run).axes[0].get_lines()
                     if line.get_label() == "elevation (geometry)")
    np.testing.assert_array_equal(geometric.get_ydata(), traj["elevation_deg"])


def test_without_dense_samples_the_plots_draw_the_steps(default_run):
    assert plots.trajectory_of(default_run) is None
    fig = plots.figure_elevation(plt, default_run)
    geometric = next(line for line in fig.axes[0].get_lines()
                     if line.get_label() == "elevation (geometry)")
    assert geometric.get_xdata().size == len(default_run.timeseries["t_s"])


def test_beam_plot_has_one_time_unit(tmp_path):
    result = _run(DEFAULT, ["laser.model=pulsed", "stop.max_duration_s=1200"])
    if not any(c.startswith("temperature_K") for c in result.timeseries):
        pytest.skip("the pulsed run has no temperature column")
    fig = plots.figure_beam(plt, result)
    fig.canvas.draw()
    _axes_labels_have_units(fig)
    xlabels = {ax.get_xlabel() for ax in fig.axes if ax.get_xlabel()}
    assert len(xlabels) == 1 and "(s)" in xlabels.pop()


# The studies' plots, from made-up outcomes (the plots read only the summary's figures).

def _outcomes(perigee_km, engagements):
    return [{"summary": {"deorbit_time_h": 3.0 + 0.5 * i, "engagements": n,
                         "delta_v_laser_m_s": 10.0 + i, "final_perigee_altitude_km": p},
             "error": None} for i, (p, n) in enumerate(zip(perigee_km, engagements))]


def test_noise_floor_of_the_final_perigee():
    # A de-orbited run stops at the target: 1e-8 km across runs is noise, 1 km is not.
    assert study_plots.noise_note("final_perigee_altitude_km", "final perigee",
                                  120.0 + 1e-8 * np.arange(5))
    assert study_plots.noise_note("final_perigee_altitude_km", "final perigee",
                                  120.0 + np.arange(5)) is None
    assert study_plots.noise_note("engagements", "engagements", np.ones(5)) is None


def test_sweep_plot_units_integer_counts_and_no_noise_panel():
    axis = Axis("laser.coupling_N_per_W", ("1e-5", "2e-5", "3e-5", "4e-5"))
    out = _outcomes(120.0 + 1e-8 * np.arange(4), [1, 2, 2, 3])
    title = study_plots.study_title("config/default.yaml", "sweep", [axis.key], 4)
    assert "'default'" in title and "laser.coupling_N_per_W (N/W)" in title
    # The scenario's output.name when it sets one (the base scenario's), else the stem.
    assert "'ILRS trio'" in study_plots.study_title("config/default.yaml", "sweep",
                                                   [axis.key], 4, name="ILRS trio")
    fig = study_plots.figure_sweep(plt, [axis], [], out, title)
    fig.canvas.draw()
    _axes_labels_have_units(fig)
    panels = fig.axes
    assert panels[0].get_xlabel() == "laser.coupling_N_per_W (N/W)"
    counts = next(ax for ax in panels if ax.get_ylabel().startswith("engagements"))
    assert _integer_ticks(counts.yaxis)
    noise = panels[3]
    assert not noise.get_lines() and "noise" in noise.texts[0].get_text()


def test_montecarlo_plot_units_and_integer_counts():
    dist = Dist("laser.coupling_N_per_W", "normal", (2e-5, 4e-6))
    rng = np.random.default_rng(1)
    runs = [{dist.key: float(v)} for v in dist.draw(rng, 30)]
    out = _outcomes(120.0 + 1e-8 * rng.random(30), rng.integers(1, 4, 30))
    fig = study_plots.figure_montecarlo(plt, [dist], runs, out, "t")
    fig.canvas.draw()
    _axes_labels_have_units(fig)
    for ax in fig.axes:
        if ax.get_visible() and ax.get_ylabel():
            assert ax.get_ylabel() == "runs (count)" and _integer_ticks(ax.yaxis)
    counts = next(ax for ax in fig.axes if ax.get_xlabel().startswith("engagements"))
    assert _integer_ticks(counts.xaxis)
    assert any("noise" in t.get_text() for ax in fig.axes for t in ax.texts)


def test_a_long_runs_elevation_shows_each_pass_peak(campaign_run):
    (st,) = plots.station_series(campaign_run)
    t_peak_s, peak_deg, fired = plots.pass_peaks(campaign_run, st)
    assert t_peak_s.size == campaign_run.passes  # the summary's count, another route
    assert np.all(peak_deg >= st["eps_deg"]) and np.all(peak_deg <= 90.0)
    # Each engagement starts in a pass that is marked fired (one engagement a pass here).
    assert fired.sum() == campaign_run.engagements
    fig = plots.figure_elevation(plt, campaign_run)
    dots = {line.get_label(): line for line in fig.axes[0].get_lines()}
    assert dots["pass peak (fired)"].get_xdata().size == fired.sum()
