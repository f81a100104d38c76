"""``convert.track_problem``: which tracks a consumer refuses (issue 13, docs/reliability.md).

A valid track (finite, non-zero line of sight, finite relative velocity, frame "eci") and a
valid "no track" (NaN in all three components of the position, the contract's) pass; anything
else is one clause naming the field and its value.
"""

import math

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from laser_station.ros import convert

NAN3 = np.full(3, np.nan)
LOS_m = np.array([120e3, -80e3, 310e3])  # a line of sight of a few hundred km
VREL_m_s = np.array([-2.1e3, 6.5e3, 0.4e3])
T_NS = 560 * convert.NS_PER_S


def _track(los=LOS_m, vrel=VREL_m_s, frame="eci", t_ns=T_NS):
    msg = convert.track_msg(t_ns, "thesis_station", np.asarray(los, float),
                            np.asarray(vrel, float))
    msg.header.frame_id = frame
    return msg


@pytest.mark.parametrize("los, vrel", [
    (LOS_m, VREL_m_s),  # a track
    (NAN3, NAN3),  # no track, as the built-in tracker sends it
    (NAN3, VREL_m_s),  # no track: the velocity of a NaN position is not read
    (NAN3, [math.inf, 0.0, 0.0]),
    ([1e-3, 0.0, 0.0], [0.0, 0.0, 0.0]),  # short, but not zero
])
def test_valid_tracks_and_no_tracks_pass(los, vrel):
    assert convert.track_problem(_track(los, vrel), T_NS) is None
    assert convert.track_problem(_track(los, vrel), None) is None


@pytest.mark.parametrize("los, vrel, fragment", [
    ([math.inf, 0.0, 0.0], VREL_m_s,
     "non-finite line of sight pose.pose.position = (inf, 0, 0) m"),
    ([1.0, -math.inf, 2.0], VREL_m_s, "(1, -inf, 2) m"),
    ([math.nan, 1.0, 2.0], VREL_m_s, "(nan, 1, 2) m (no track is NaN in all three)"),
    (LOS_m, [0.0, math.nan, 0.0], "non-finite relative velocity twist.twist.linear = (0, nan, 0) "
                                  "m/s"),
    (LOS_m, [math.inf, 0.0, 0.0], "twist.twist.linear = (inf, 0, 0) m/s"),
    ([0.0, 0.0, 0.0], VREL_m_s, "zero line of sight"),
    ([-0.0, 0.0, -0.0], [0.0, 0.0, 0.0], "zero line of sight"),
])
def test_non_finite_or_zero_values_are_refused_by_field_and_value(los, vrel, fragment):
    problem = convert.track_problem(_track(los, vrel), T_NS)
    assert problem is not None and fragment in problem, problem
    assert convert.track_values_problem(_track(los, vrel)) == problem


def test_frame_and_stamp_are_refused_by_field_and_value():
    assert convert.track_problem(_track(frame="map"), T_NS) == (
        "header.frame_id 'map', expected 'eci'")
    assert convert.track_problem(_track(NAN3, NAN3, frame="map"), None) is not None  # also none
    assert convert.track_problem(_track(t_ns=T_NS + 1), T_NS) == (
        f"header.stamp {T_NS + 1} ns, expected the step's stamp {T_NS} ns")
    assert convert.track_problem(_track(t_ns=T_NS + 1), None) is None  # the pairing judges it
    long = convert.track_problem(_track(frame="x" * 500), None)
    assert len(long) < 80  # a long frame id is cut: the error line stays one line


_finite = st.floats(-1e8, 1e8, allow_nan=False)
_any = st.floats(allow_nan=True, allow_infinity=True)


@given(st.tuples(_finite, _finite, _finite), st.tuples(_finite, _finite, _finite))
def test_every_finite_non_zero_track_passes(los, vrel):
    problem = convert.track_problem(_track(los, vrel), T_NS)
    assert (problem is None) == any(c != 0.0 for c in los), problem


@given(st.tuples(_any, _any, _any), st.tuples(_any, _any, _any))
def test_a_track_passes_only_if_finite_or_all_nan(los, vrel):
    problem = convert.track_values_problem(_track(los, vrel))
    all_nan = all(math.isnan(c) for c in los)
    track = all(math.isfinite(c) for c in (*los, *vrel)) and any(c != 0.0 for c in los)
    assert (problem is None) == (all_nan or track), (los, vrel, problem)
