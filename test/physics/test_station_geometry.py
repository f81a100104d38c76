"""A force model is the common model at one station (``fast.StationGeometry``).

The station's own part (site, epsilon, laser gain) is a type of its own; a model moved to
another station keeps everything else, packs as if built there, and a network accepts models
that differ in that part only.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from laser_station.physics import fast
from laser_station.scenario import load_scenario
from laser_station.sim import assembly

NETWORK = load_scenario(Path(__file__).resolve().parents[2] / "config" / "examples"
                        / "network.yaml")


def test_a_station_model_is_the_common_model_at_that_station():
    models = assembly.station_models(NETWORK)
    assert len(models) == 3
    first = models[0]
    for view, model in zip(NETWORK.station_views(), models):
        g = assembly.station_geometry(view)
        assert isinstance(model.station, fast.StationGeometry)
        moved = first.at_station(g)
        # Built at the station, or moved there: the same kernel argument, every bit.
        assert np.array_equal(moved.packed, model.packed)
        assert np.array_equal(moved.station.station_ecef_m, model.station_ecef_m)
        assert moved.min_elevation_rad == model.min_elevation_rad
    # The stations do differ in their geometry (else the check above could not fail).
    assert not np.array_equal(models[1].station_ecef_m, models[2].station_ecef_m)


def test_a_network_may_differ_in_the_station_only():
    models = assembly.station_models(NETWORK)
    net = fast.StationNetwork(models)
    assert net.n_stations == 3
    other = replace(models[1], ballistic_m2_kg=models[1].ballistic_m2_kg * 2.0 + 1e-3)
    with pytest.raises(ValueError, match="ballistic_m2_kg"):
        fast.StationNetwork([models[0], other])
    # Any station geometry on the common model is accepted, the gain of the events' hold too.
    hold = [m.at_station(replace(m.station, laser_gain_m_s2=np.eye(3) * 1e-3)) for m in models]
    assert fast.StationNetwork(hold).n_stations == 3
