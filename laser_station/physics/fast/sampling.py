"""A lockstep step's dense output, compiled: the trajectory sampled inside the step.

``sim.dense.TrajectorySampler`` keeps, after each step, the states at the times of a regular
grid inside it (docs/design.md, "Dense output"): every multiple of ``sample_ns`` from the
epoch, and every multiple of ``pass_ns`` where a station sees the debris at or above its
epsilon (tried only in a step that starts or ends in view). :func:`sample_step` does a step's
whole work in one call: the grid times, the state at each from the step's own held equation
(``held.held_kernel``: gravity + J2 and the step's held forces, the same equation and
tolerances as the step), every station's elevation there (``geometry.look``'s), the keep rule,
and the rows written into the sampler's buffers. A Python call per sample (each integrated
afresh from the step's start, then ``look`` per station) cost a one-year campaign of 79,554
steps 2.6 times its stepping; the Python around a call per step with numpy arrays still cost
25 us a step.

The states are integrated on from one grid time to the next (the first from the step's
start), each piece with the step's DOP853 and tolerances (rtol 1e-12, atol 1e-6 m); a sample
at the step's end is the step's own end state, not integrated again. Integrating on differs
from integrating afresh from the step's start by micrometres, and by up to millimetres where
a step crosses a band edge of the density table, whose slope jumps there (a DOP853 step across
one loses its order, bench/README.md "Band edges"; measured 7 mm on the phipps2012 run's
600 s coasting steps at 250 and 300 km); the two are equally close to the continuous
reference (test/unit/test_dense_output.py).

Times are integer nanoseconds; a sample's time in seconds is ``t_ns / 1e9`` rounded once, as
Python's ``int / int`` (:func:`seconds_of_ns`), so that the elevation is ``look``'s at the
row's own ``t_s``.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from laser_station.physics.fast.forces import MODE_HELD, MODE_HELD_LOS, model_length
from laser_station.physics.fast.geometry import look_kernel
from laser_station.physics.fast.held import held_kernel
from laser_station.physics.fast.model import I_MIN_EL

_NS_PER_S = 1_000_000_000
_EXACT_NS = 2**53  # below it an int64 converts to float64 exactly


@njit(cache=True)
def seconds_of_ns(t_ns):
    """t_ns / 1e9 (s) rounded once, as Python's ``int / int`` (correctly rounded), t_ns >= 0.

    Below 2^53 ns both operands convert exactly and the division rounds once. Above, with
    q = t_ns // 1e9 >= 2^23 s and r the remainder: q + r / 1e9 differs from the exact
    quotient by at most 2^-54 (the rounding of r / 1e9 < 1), while the exact quotient lies at
    least ulp * 2^8 / 1e9 >= 4.8e-16 s from a rounding midpoint (its numerator over 1e9 =
    2^9 5^9 keeps the factor 2^9 an odd midpoint lacks), so both round to the same double.
    """
    if t_ns < _EXACT_NS:
        return t_ns / 1e9
    q = t_ns // _NS_PER_S
    r = t_ns - q * _NS_PER_S
    return q + r / 1e9


@njit(cache=True)
def _sample(los, t0_s, t0_ns, t1_ns, y1, a_held, P, S, sample_ns, pass_ns, maybe_pass,
            max_rows, from_ns, y_from, rows, T, Y, EL):
    mode = MODE_HELD_LOS if los else MODE_HELD
    t_base = t0_s if los else 0.0  # the fixed policy's held equation has no time in it
    cap = T.shape[0]
    m = EL.shape[1]
    length = model_length(S)
    use_pass = maybe_pass and pass_ns > 0
    # The next multiple of each cadence after from_ns (the sorted union of the two grids)
    nc = (from_ns // sample_ns + 1) * sample_ns if sample_ns > 0 else t1_ns + 1
    npass = (from_ns // pass_ns + 1) * pass_ns if use_pass else t1_ns + 1
    y = y_from.copy()
    y_from_ns = from_ns
    while True:
        t = min(nc, npass)
        if t > t1_ns:
            return rows, -1
        on_coarse = t == nc
        if on_coarse:
            nc += sample_ns
        if t == npass:
            npass += pass_ns
        if t == t1_ns:
            yk = y1  # the step's own end state
        else:
            yk = held_kernel(mode, t_base + (y_from_ns - t0_ns) * 1e-9, y, (t - y_from_ns) * 1e-9,
                             a_held, P)
        y[:] = yk
        y_from_ns = t
        t_s = seconds_of_ns(t)
        seen = False
        for j in range(m):
            sin_el, _, _, _ = look_kernel(t_s, y, S, j * length)
            el = math.asin(min(1.0, max(-1.0, sin_el)))
            EL[rows, j] = el  # written ahead; kept only if the row is
            if el >= S[j * length + I_MIN_EL]:  # in_view's test
                seen = True
        if on_coarse or seen:
            T[rows] = t
            Y[rows, :] = y
            rows += 1
            if rows >= max_rows or rows >= cap:
                y_from[:] = y
                return rows, t


def sample_step(los: bool, t0_s: float, t0_ns: int, t1_ns: int, y1: np.ndarray,
                held: np.ndarray, P: np.ndarray, stations: np.ndarray, sample_ns: int,
                pass_ns: int, maybe_pass: bool, max_rows: int, from_ns: int,
                y_from: np.ndarray, rows: int, T: np.ndarray, Y: np.ndarray,
                EL: np.ndarray) -> tuple[int, int]:
    """The samples of one lockstep step, written into the rows ``rows`` on of T, Y, EL.

    Parameters
    ----------
    los : bool
        The step's equation: True for ``held.propagate_held_los``'s (the ``events`` policy;
        ``held`` its hold), False for ``held.propagate_held``'s (the ``fixed`` policy; ``held``
        its acceleration, m/s^2).
    t0_s, t0_ns : float s, int ns
        The step's start (its time in seconds as the step's own integration took it).
    t1_ns : int, ns
        The step's end; ``y1`` (6,) (m, m/s) its end state.
    held : float64 ndarray
        The held forces of the step (``los``).
    P : float64 ndarray
        The step's packed model (``fixed``) or hold network (``events``).
    stations : float64 ndarray
        The stations' packed network (``model.StationNetwork.packed``, a ForceModel's
        ``packed`` for one): each one's elevation and epsilon.
    sample_ns, pass_ns : int, ns
        The two cadences (0: none); the pass grid is tried only with ``maybe_pass``.
    max_rows : int
        Stop when the rows reach it (the caller thins them and resumes).
    from_ns : int, ns; y_from : (6,) float64
        Resume after this time from this state (t0_ns and the step's start state at first);
        ``y_from`` is overwritten with the state at the returned time.
    rows : int
        Rows already in the buffers.
    T : (cap,) int64; Y : (cap, 6) float64; EL : (cap, n_stations) float64
        The buffers: time (ns), eci state (m, m/s), each station's elevation (rad, above its
        geodetic horizon, ``geometry.look``'s).

    Returns
    -------
    (rows, stop_ns)
        The rows now in the buffers, and -1 when the step is done, or the time of the last
        row when the rows reached ``max_rows`` or the buffers' length: call again with
        ``from_ns = stop_ns`` and the returned ``y_from`` after thinning or growing them.

    Notes
    -----
    A grid time is kept when it is on the ``sample_ns`` grid, or on the ``pass_ns`` grid with
    a station at or above its epsilon there (``sim.ledger.in_view``); every grid time is
    integrated (the pieces run through the ones not kept).
    """
    rows, stop = _sample(bool(los), float(t0_s), int(t0_ns), int(t1_ns), y1, held, P,
                         stations, int(sample_ns), int(pass_ns), bool(maybe_pass),
                         int(max_rows), int(from_ns), y_from, int(rows), T, Y, EL)
    return int(rows), int(stop)
