"""The reference integrator: every force, adaptive DOP853, events located on the dense output.

``integrate_segment`` integrates gravity (+ J2), drag and the laser continuously (the
``MODE_FULL`` right-hand side of ``forces.py``, with the laser delta-v as a 7th component) with
DOP853 (``dop853.py``) until the first enabled event:

- g1 = elevation - epsilon (``geometry.look_kernel``), g2 = range rate, g4 = perigee radius -
  target (``geometry.perigee_radius_kernel``; only downward): state events, bracketed on the
  DOP853 dense output and hit with a re-step to the event;
- g3 = t - t_timer, g5 = t - t_end: time events, hit exactly by clipping the last step.

For a station network (``model.StationNetwork``) g1 and g2 are every station's own (its site
and epsilon), the laser term sums the firing stations' recoils and the state carries each
station's delta-v after the 7th component; a station event names its station(s).

It never steps across a density band edge (it restarts there) nor over a whole pass (the
elevation look-ahead), see its Notes. A non-zero kernel status becomes a ``RuntimeError`` with
the message of ``model.STATUS_MESSAGES``.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

from numba import njit
import numpy as np

from laser_station.physics.fast.dop853 import (
    NY,
    ATOL_TIME_s,
    dense_eval,
    dop853_step,
    initial_step,
    make_dense,
    step_factor,
)
from laser_station.physics.fast.forces import MODE_FULL, band, height_m, model_length, rhs
from laser_station.physics.fast.geometry import look_kernel, perigee_radius_kernel
from laser_station.physics.fast.model import (
    I_BALLISTIC,
    I_MIN_EL,
    I_MU,
    I_NATM,
    I_OMEGA_E,
    I_RP_TARGET,
    STATUS_MESSAGES,
    STATUS_OK,
    ForceModel,
    network_of,
    packed_of,
    state_size,
)

# Event location: bracket width on the dense output (s); far below the 1e-6 s the engine needs.
_EVENT_TIME_TOL_s = 1.0e-9
# The elevation look-ahead never shortens a step below this (s): a pass that stays above epsilon
# for less than this inside a single step can be missed (the laser would fire for < 1 s).
_ELEVATION_MIN_STEP_s = 1.0


class Event(enum.IntEnum):
    """Why a segment of the reference integration ended."""

    NONE = 0
    ELEVATION = 1  # elevation crossed epsilon (direction +1: rise, -1: set)
    RANGE_RATE = 2  # range rate crossed zero (-1: starts approaching, +1: culmination)
    TIMER = 3  # the policy timer (end of an engagement or of a gap)
    PERIGEE = 4  # osculating perigee radius fell to the target
    END = 5  # t_end reached


def event_bit(event: Event) -> int:
    """Bit of ``event`` in an event mask (``integrate_segment(events=...)``)."""
    return 1 << (int(event) - 1)


ALL_EVENTS = sum(event_bit(e) for e in Event if e != Event.NONE)

# Internal restart reason: the height crossed a density band edge.
_BAND_EDGE = 100


# --- Event functions ----------------------------------------------------------------------------

@njit(cache=True)
def _g_state(i, t, y, P, o):
    """State event i (0: elevation - epsilon, 1: range rate, 3: perigee radius - target) of
    the station whose entries start at offset ``o`` of P (the perigee is the network's)."""
    if i == 0:
        sin_el, _, _, _ = look_kernel(t, y, P, o)
        sin_el = min(1.0, max(-1.0, sin_el))
        return math.asin(sin_el) - P[o + I_MIN_EL]
    if i == 1:
        _, _, rr, _ = look_kernel(t, y, P, o)
        return rr
    return perigee_radius_kernel(y, P[I_MU]) - P[I_RP_TARGET]


@njit(cache=True)
def _side(i, g):
    # Visible is elevation >= epsilon, approaching is range rate < 0, perigee reached is
    # r_p <= target: the side of a zero follows those definitions.
    if i == 3:
        return 1 if g > 0.0 else -1
    return 1 if g >= 0.0 else -1


@njit(cache=True)
def _event_values(t, y, P, t_timer, t_end):
    g = np.empty(5)
    g[0] = _g_state(0, t, y, P, 0)
    g[1] = _g_state(1, t, y, P, 0)
    g[2] = t - t_timer
    g[3] = _g_state(3, t, y, P, 0)
    g[4] = t - t_end
    return g


# --- Event location and the integration kernel --------------------------------------------------

@njit(cache=True)
def _first_crossing(which, side_new, k0, t, h, y, F, ytmp, P, o):
    """Fraction of the step (0..1] at which ``which`` first changes, bisected on the dense output.

    ``which`` is a state event index of the station at offset ``o`` (the new side is
    ``side_new``) or ``_BAND_EDGE`` (the density band differs from ``k0``); resolved to
    ``_EVENT_TIME_TOL_s``.
    """
    xa = 0.0
    xb = 1.0
    while (xb - xa) * h > _EVENT_TIME_TOL_s:
        xm = 0.5 * (xa + xb)
        dense_eval(xm, y, F, ytmp)
        if which == _BAND_EDGE:
            crossed = band(height_m(ytmp[0], ytmp[1], ytmp[2], P), P) != k0
        else:
            crossed = _side(which, _g_state(which, t + xm * h, ytmp, P, o)) == side_new
        if crossed:
            xb = xm
        else:
            xa = xm
    return xb


@njit(cache=True)
def _start_sides(t, y, P, n_st, length, last_event, last_direction, last_stations):
    """Signs of the state events at the start of a segment: (sides, side_p).

    sides[j, 0] is station j's elevation, sides[j, 1] its range rate, side_p the perigee's.
    The event that ended the previous segment takes the side it crossed to (its value there
    is ~0 and could round to either side).
    """
    sides = np.zeros((n_st, 2), dtype=np.int64)
    for j in range(n_st):
        sides[j, 0] = _side(0, _g_state(0, t, y, P, j * length))
        sides[j, 1] = _side(1, _g_state(1, t, y, P, j * length))
    side_p = _side(3, _g_state(3, t, y, P, 0))
    if last_event == 1 or last_event == 2:
        for j in range(n_st):
            if (last_stations >> j) & 1:
                sides[j, last_event - 1] = 1 if last_direction > 0 else -1
    elif last_event == 4:
        side_p = 1 if last_direction > 0 else -1
    return sides, side_p


@njit(cache=True)
def _look_ahead(t, y, P, n_st, length, sides, h):
    """The step ``h`` (s), shortened by the elevation look-ahead.

    Below epsilon, the line of sight cannot climb faster than |v_rel| / range + omega_E, so
    no step may jump over a whole pass (of any station).
    """
    for j in range(n_st):
        if sides[j, 0] < 0:
            o = j * length
            sin_el, rng, _, vrel = look_kernel(t, y, P, o)
            gap = math.sin(P[o + I_MIN_EL]) - sin_el
            if gap > 0.0:
                h_look = gap / (vrel / rng + P[I_OMEGA_E])
                h = min(h, max(h_look, _ELEVATION_MIN_STEP_s))
    return h


@njit(cache=True)
def _first_event(t, y, t_new, y_new, h_try, P, fire, a_held, K, F, ytmp, ftmp, mask, n_st,
                 length, check_bands, sides, side_p, xbs):
    """The first event inside the accepted step from (t, y) to (t_new, y_new).

    Returns (first, first_station, x_first, side_p): the event (a state event index,
    ``_BAND_EDGE``, or -1 for none), its station, the fraction of the step at which it falls
    and the perigee's side. ``xbs[j, i]`` gets station j's crossing of event i (2.0: none).
    The dense output (F) is made on the first crossing.
    """
    # State events: the earliest sign change in the enabled set (each station's elevation
    # and range rate in station order, then the perigee; the first of equal times wins).
    first = -1
    first_station = 0
    x_first = 2.0
    have_dense = False
    for j in range(n_st):
        for i in (0, 1):
            xbs[j, i] = 2.0
            if (mask & (1 << i)) == 0:
                continue
            side_new = _side(i, _g_state(i, t_new, y_new, P, j * length))
            if side_new == sides[j, i]:
                continue
            if not have_dense:
                make_dense(t, y, t_new, y_new, h_try, P, fire, a_held, K, F, ytmp, ftmp)
                have_dense = True
            xb = _first_crossing(i, side_new, 0, t, h_try, y, F, ytmp, P, j * length)
            xbs[j, i] = xb
            if xb < x_first:
                x_first = xb
                first = i
                first_station = j
    if (mask & 8) != 0:
        side_new = _side(3, _g_state(3, t_new, y_new, P, 0))
        if side_new > 0:
            side_p = side_new
        elif side_new != side_p:
            if not have_dense:
                make_dense(t, y, t_new, y_new, h_try, P, fire, a_held, K, F, ytmp, ftmp)
                have_dense = True
            xb = _first_crossing(3, side_new, 0, t, h_try, y, F, ytmp, P, 0)
            if xb < x_first:
                x_first = xb
                first = 3
    # Density band edges: the table's density and its slope jump there, which no step may
    # straddle (stepping across them costs metres after a few orbits at rtol 1e-10).
    if check_bands:
        k0 = band(height_m(y[0], y[1], y[2], P), P)
        if band(height_m(y_new[0], y_new[1], y_new[2], P), P) != k0:
            if not have_dense:
                make_dense(t, y, t_new, y_new, h_try, P, fire, a_held, K, F, ytmp, ftmp)
                have_dense = True
            xb = _first_crossing(_BAND_EDGE, 0, k0, t, h_try, y, F, ytmp, P, 0)
            if xb < x_first:
                x_first = xb
                first = _BAND_EDGE
    return first, first_station, x_first, side_p


@njit(cache=True)
def _tied_stations(xbs, sides, first, first_station, x_first, n_st):
    """Bit mask of the stations whose event ``first`` falls at ``x_first`` from the same side
    as ``first_station``'s (identical event functions, e.g. co-sited stations)."""
    tied = 0
    for j in range(n_st):
        if xbs[j, first] == x_first and sides[j, first] == sides[first_station, first]:
            tied |= 1 << j
    return tied


@njit(cache=True)
def _integrate_segment_kernel(t0, y0, t_end, t_timer, fire, h0, rtol, atol_m, P, mask,
                              last_event, last_direction, last_stations, max_steps):
    """Adaptive DOP853 of every force from t0 to the first event; see ``integrate_segment``.

    P is a network's packed array (``model.StationNetwork``; a ForceModel's for one station),
    ``fire`` the bit mask of the stations that fire. A station event (elevation or range rate)
    is returned with the bit mask of the stations whose same event falls at the same instant
    (identical event functions, e.g. co-sited stations): usually one bit.
    """
    length = model_length(P)
    n_st = P.shape[0] // length
    n = y0.shape[0]
    a_held = np.zeros(3)
    K = np.empty((16, n))
    F = np.empty((7, n))
    y = np.empty(n)
    y_new = np.empty(n)
    ytmp = np.empty(n)
    ftmp = np.empty(n)
    y[:] = y0
    atol_v = atol_m / ATOL_TIME_s
    t = t0
    steps = 0
    rejects = 0
    # The segment ends at the earlier of t_end and the timer (steps are clipped to land on it).
    t_stop = t_end
    stop_event = 5
    if (mask & 4) != 0 and t_timer > t0 and t_timer < t_end:
        t_stop = t_timer
        stop_event = 3
    if not (t_stop > t0):
        if t0 >= t_stop:
            return t, y, stop_event, 1, 0, h0, 0, 0, 0
        return t, y, 0, 0, 0, h0, 0, 0, 3
    sides, side_p = _start_sides(t, y, P, n_st, length, last_event, last_direction,
                                 last_stations)
    xbs = np.empty((n_st, 2))
    check_bands = P[I_BALLISTIC] != 0.0 and P[I_NATM] > 1.0
    rhs(MODE_FULL, t, y, P, fire, a_held, K[0])
    h = h0
    if not (h > 0.0) or not math.isfinite(h):
        h = initial_step(MODE_FULL, t, y, K[0], P, fire, a_held, NY, rtol, atol_m, atol_v,
                          ytmp, ftmp)
    rejected = False
    while True:
        if steps >= max_steps:
            return t, y, 0, 0, 0, h, steps, rejects, 1
        if (mask & 1) != 0:  # no step may jump over a whole pass
            h = _look_ahead(t, y, P, n_st, length, sides, h)
        last = t + 1.01 * h >= t_stop
        h_try = t_stop - t if last else h
        err = dop853_step(MODE_FULL, t, y, h_try, P, fire, a_held, n, NY, K, y_new, ytmp,
                           rtol, atol_m, atol_v)
        if not math.isfinite(err):
            return t, y, 0, 0, 0, h, steps, rejects, 3
        fac = step_factor(err, rejected)
        if err > 1.0:
            rejects += 1
            h = h_try * fac
            rejected = True
            if h < 1e-12 * max(1.0, abs(t)):
                return t, y, 0, 0, 0, h, steps, rejects, 2
            continue
        steps += 1
        t_new = t_stop if last else t + h_try
        # The earliest state event or density band edge inside the step, if any.
        first, first_station, x_first, side_p = _first_event(
            t, y, t_new, y_new, h_try, P, fire, a_held, K, F, ytmp, ftmp, mask, n_st, length,
            check_bands, sides, side_p, xbs)
        if first >= 0:
            # Re-step from the start of the step to the event (a shorter step than the one just
            # accepted, so within the tolerance), for an 8th-order state at the event.
            # K[0] still holds f(t, y).
            h_ev = x_first * h_try
            dop853_step(MODE_FULL, t, y, h_ev, P, fire, a_held, n, NY, K, y_new, ytmp,
                         rtol, atol_m, atol_v)
            if first == _BAND_EDGE:
                # Restart just past the edge, in the new band; no event for the caller.
                t = t + h_ev
                y[:] = y_new
                rhs(MODE_FULL, t, y, P, fire, a_held, K[0])
                h = h_try * fac
                rejected = False
                continue
            if first == 3:
                return t + h_ev, y_new, 4, -side_p, 0, h_try * fac, steps, rejects, 0
            tied = _tied_stations(xbs, sides, first, first_station, x_first, n_st)
            direction = -sides[first_station, first]
            return t + h_ev, y_new, first + 1, direction, tied, h_try * fac, steps, rejects, 0
        t = t_new
        y[:] = y_new
        if last:
            # The clipped last step says little about the step size: keep the unclipped one.
            return t, y, stop_event, 1, 0, max(h, h_try * fac), steps, rejects, 0
        rhs(MODE_FULL, t, y, P, fire, a_held, K[0])
        h = h_try * fac
        rejected = False


# --- Python-facing API --------------------------------------------------------------------------

def event_values(t_s: float, y: np.ndarray, model: ForceModel, t_timer_s: float = math.inf,
                 t_end_s: float = math.inf) -> np.ndarray:
    """The five event functions at one state, (5,).

    g1 = elevation - epsilon (rad), g2 = range rate (m/s), g3 = t - t_timer (s),
    g4 = perigee radius - target (m), g5 = t - t_end (s).
    """
    return _event_values(float(t_s), np.asarray(y, dtype=np.float64), packed_of(model),
                         float(t_timer_s), float(t_end_s))


class SegmentResult(NamedTuple):
    """Where ``integrate_segment`` stopped.

    Attributes
    ----------
    t_s : float, s
    y : (7,) ndarray, or (7 + n,) for a network of n > 1 stations
        Position (m), velocity (m/s), accumulated laser delta-v of the summed laser
        acceleration (m/s), eci; then each station's own laser delta-v (m/s).
    event : Event
    direction : int
        +1 if the event function went from negative to positive, -1 otherwise.
    h_next_s : float, s
        Step size to start the next segment with.
    steps, rejected : int
        Accepted and rejected DOP853 steps.
    stations : tuple of int
        ELEVATION and RANGE_RATE: the station(s) whose event it is, in network order (more
        than one only when their event functions cross at the same instant, as co-sited
        stations' do); empty for the other events.
    """

    t_s: float
    y: np.ndarray
    event: Event
    direction: int
    h_next_s: float
    steps: int
    rejected: int
    stations: tuple = ()


def integrate_segment(t0_s: float, y0: np.ndarray, t_end_s: float, model,
                      firing=False, t_timer_s: float = math.inf,
                      h0_s: float = math.nan, rtol: float = 1e-10, atol_m: float = 1e-3,
                      events: int = ALL_EVENTS, last_event: Event = Event.NONE,
                      last_direction: int = 0, max_steps: int = 10_000_000,
                      last_stations=(0,)) -> SegmentResult:
    """Integrate every force with adaptive DOP853 until the first event.

    Parameters
    ----------
    t0_s : float, s
        Start time.
    y0 : (6,), (7,) or (7 + n,) array_like
        eci state (m, m/s), optionally followed by the laser delta-v accumulated so far (m/s)
        and, for a network of n > 1 stations, each station's (missing components start at 0).
    t_end_s : float, s
        End of the run (event END).
    model : ForceModel or StationNetwork (or a sequence of ForceModel)
        One station, or a network: every station's site, epsilon and laser gain.
    firing : bool or sequence of bool
        Laser on for the whole segment: one flag per station, or one for every station.
    t_timer_s : float, s
        Policy timer (event TIMER); inf for none. Ignored unless > t0_s.
    h0_s : float, s
        First step (NaN: Hairer's starting-step heuristic).
    rtol, atol_m : float
        Tolerances: relative, and absolute on position (m); velocity gets atol_m / 1000 s.
    events : int
        Mask of enabled events (``event_bit``); END is always on.
    last_event, last_direction : Event, int
        The event that ended the previous segment and its direction: its function is ~0 at t0,
        so its side is taken from the direction instead of from the rounding.
    last_stations : sequence of int
        The station(s) of ``last_event`` (``SegmentResult.stations``) when it is a station's.

    Returns
    -------
    SegmentResult

    Notes
    -----
    Events: g1 = elevation - epsilon, g2 = range rate, g4 = perigee radius - target (only
    downward), of every station for g1 and g2; g3 = t - t_timer, g5 = t - t_end. Time events
    are hit exactly (the last step is clipped); state events are bracketed to 1e-9 s on the
    DOP853 dense output and the state at the event comes from a re-step of that length. Below
    epsilon the step is capped so that the elevation cannot reach epsilon within it (never
    below 1 s), so passes are not stepped over. No step straddles a density band edge either: a
    crossing is located the same way and the integration restarts just past it (the table's
    density and slope jump there; straddling them costs metres in 6 hours at rtol 1e-10,
    restarting a few centimetres). The error norm is that of the first 7 components: a
    network's per-station delta-v components are integrated, but do not steer the step.
    """
    P, n_st = network_of(model)
    if isinstance(firing, (bool, np.bool_)):
        fire = (1 << n_st) - 1 if firing else 0
    else:
        flags = [bool(f) for f in firing]
        if len(flags) != n_st:
            raise ValueError(f"integrate_segment: {len(flags)} firing flags for {n_st} "
                             "stations; give one per station, or one bool for all")
        fire = sum(1 << j for j, f in enumerate(flags) if f)
    y0 = np.asarray(y0, dtype=np.float64)
    y = np.zeros(state_size(n_st))
    if y0.size > y.size:
        raise ValueError(f"integrate_segment: y0 has {y0.size} components; a {n_st}-station "
                         f"model takes at most {y.size}")
    y[:y0.size] = y0
    last_mask = 0
    for j in last_stations:
        last_mask |= 1 << int(j)
    t, yo, ev, direction, mask_out, h_next, steps, rejects, status = \
        _integrate_segment_kernel(
            float(t0_s), y, float(t_end_s), float(t_timer_s), fire, float(h0_s), float(rtol),
            float(atol_m), P, int(events) | event_bit(Event.END), int(last_event),
            int(last_direction), last_mask, int(max_steps))
    if status != STATUS_OK:
        raise RuntimeError(f"integrate_segment at t = {t:.6f} s: {STATUS_MESSAGES[status]}")
    stations = (() if mask_out == 0 else (0,) if mask_out == 1
                else tuple(j for j in range(n_st) if (mask_out >> j) & 1))
    return SegmentResult(float(t), yo, Event(ev), int(direction), float(h_next), int(steps),
                         int(rejects), stations)
