"""What a run produces: its figures (one type for every mode) and its per-step time series.

:class:`Figures` is the one place where the numbers of ``summary.json`` live. The stepping
engine and the propagator node both take them from :class:`~laser_station.sim.ledger.Ledger`;
the reference mode fills the same type from its events; the node graph carries them as JSON on
the latched summary topic (:meth:`Figures.to_json` / :meth:`Figures.from_json`), never as text
parsed back. :class:`SimResult` adds what a run has beside its figures (mode, wall time, the
scenario, the time series).
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields
import json
import math

import numpy as np

from laser_station.physics.constants import NS_PER_S, MU_EARTH_m3_s2, R_EARTH_WGS84_m


@dataclass
class Figures:
    """The numbers of a run's summary.

    Attributes
    ----------
    deorbited : bool
        The osculating perigee reached the target.
    deorbit_time_s : float, s
        When it did (NaN if not).
    engagements : int
        Laser-on intervals: a step with a non-zero laser force after one without (the force
        the propagator integrated, whichever node sent it).
    passes : int
        Intervals of the debris above epsilon at the station, from the orbit's geometry at the
        lockstep's states (not from what a tracker reported).
    laser_on_time_s : float, s
        Time with a non-zero laser force.
    delta_v_laser_m_s : float, m/s
        Integral of |F_laser| / m dt.
    final_t_s : float, s
        The last state's time.
    final_perigee_altitude_km : float, km
        r_p - a_WGS84 at the last state.
    sim_steps : int
        Steps (stepping) or accepted integrator steps (reference).
    engagement_intervals_s : list of [start, end], s
    stations : dict
        Per station name: ``passes``, ``engagements``, ``laser_on_time_s``,
        ``delta_v_laser_m_s`` (the totals above are their sums, see ``Ledger``).
    peak_temperature_K : float, K
        The target's highest lumped temperature under every station's pulses (a pulsed
        laser; NaN for the intensity model, which has no heating).
    """

    deorbited: bool
    deorbit_time_s: float
    engagements: int
    passes: int
    laser_on_time_s: float
    delta_v_laser_m_s: float
    final_t_s: float
    final_perigee_altitude_km: float
    sim_steps: int
    engagement_intervals_s: list = field(default_factory=list)
    stations: dict = field(default_factory=dict)
    peak_temperature_K: float = math.nan

    def to_json(self, extra: dict | None = None) -> str:
        """JSON text of the figures (NaN as null) and ``extra`` keys, for the summary topic."""
        d = {f.name: getattr(self, f.name) for f in fields(Figures)}
        d.update(extra or {})
        return json.dumps({k: (None if isinstance(v, float) and math.isnan(v) else v)
                           for k, v in d.items()})

    @classmethod
    def from_json(cls, text: str) -> tuple["Figures", dict]:
        """The inverse of :meth:`to_json`: (figures, extra keys); null floats back to NaN.

        Raises
        ------
        ValueError
            A figure is missing.
        """
        d = json.loads(text)
        # A figure with a default may be absent (a summary recorded before it existed).
        missing = [f.name for f in fields(Figures) if f.name not in d
                   and f.default is MISSING and f.default_factory is MISSING]
        if missing:
            raise ValueError(f"summary without {', '.join(missing)}")
        figs = {f.name: d.pop(f.name) for f in fields(Figures) if f.name in d}
        figs.setdefault("peak_temperature_K", None)
        for k in ("deorbit_time_s", "final_perigee_altitude_km", "peak_temperature_K"):
            figs[k] = math.nan if figs[k] is None else float(figs[k])
        return Figures(**figs), {k: (math.nan if v is None else v) for k, v in d.items()}


@dataclass
class SimResult(Figures):
    """A run: its :class:`Figures` and what else it produced."""

    mode: str = "stepping"
    wall_time_s: float = math.nan
    scenario: dict = field(default_factory=dict)
    interrupted: bool = False
    stepping_wall_s: float = math.nan  # node graph: wall time of the lockstep itself
    timeseries: dict = field(default_factory=dict)
    target: dict = field(default_factory=dict)  # a catalogued target (sim.assembly.target_summary)
    decimate_s: float = math.nan  # output.decimate_s of the time series (NaN: none)
    # The time series thinned to every stride-th row the rule keeps (output.max_rows; 1: not)
    series_stride: int = 1
    record: str | None = None  # run: "all" or "passes" (the bag's steps), "none" (no bag)
    # Figures not straight from the run (a decimated bag cut short): why, and which are not
    # exact (summary.json says so beside them).
    figures_note: str | None = None
    approximate: list = field(default_factory=list)
    # Why the run failed (its one error line; None: it did not). ``interrupted`` is for a
    # stop signal only: a failed run is not an interrupted one.
    error: str | None = None
    ros_domain_id: int | None = None  # run: the ROS_DOMAIN_ID its graph ran on
    # The sampled trajectory (sim.dense.TrajectorySampler.columns: t_s, the eci state,
    # altitude_km, elevation_deg[@NAME]; {}: none) and its summary entry (rows, cadences).
    trajectory: dict = field(default_factory=dict)
    trajectory_info: dict = field(default_factory=dict)

    @classmethod
    def of(cls, figures: Figures, **extra) -> "SimResult":
        """A result from ``figures`` and the other fields."""
        return cls(**{f.name: getattr(figures, f.name) for f in fields(Figures)}, **extra)

    def summary(self) -> dict:
        """The ``summary.json`` content."""
        dt = None if math.isnan(self.deorbit_time_s) else self.deorbit_time_s
        out = {
            "mode": self.mode,
            "deorbited": self.deorbited,
            "deorbit_time_s": dt,
            "deorbit_time_h": None if dt is None else dt / 3600.0,
            "engagements": self.engagements,
            "passes": self.passes,
            "laser_on_time_s": self.laser_on_time_s,
            "delta_v_laser_m_s": self.delta_v_laser_m_s,
            "final_t_s": self.final_t_s,
            "final_perigee_altitude_km": self.final_perigee_altitude_km,
            "sim_steps": self.sim_steps,
            "wall_time_s": self.wall_time_s,
            "interrupted": self.interrupted,
            "error": self.error,
            "steps_per_s": (self.sim_steps / self.stepping_wall_s
                            if self.stepping_wall_s > 0 else None),
            "peak_temperature_K": (None if math.isnan(self.peak_temperature_K)
                                   else self.peak_temperature_K),
            "engagement_intervals_s": self.engagement_intervals_s,
            "stations": self.stations,
            "scenario": self.scenario,
        }
        extra = {}
        if self.ros_domain_id is not None:
            extra["ros_domain_id"] = self.ros_domain_id
        if self.figures_note:
            extra["figures_note"] = self.figures_note
            extra["approximate_figures"] = list(self.approximate)
        if self.timeseries:
            extra["series"] = {"rows": len(self.timeseries["t_s"]),
                               "decimate_s": self.decimate_s,
                               "rule": SeriesRule(self.decimate_s).describe()}
            if self.series_stride > 1:
                extra["series"]["thinned"] = (
                    f"one row in {self.series_stride} of the rule's: the rows reached "
                    f"output.max_rows (the memory bound); passes are no longer kept whole")
        if self.trajectory_info:
            extra["trajectory"] = dict(self.trajectory_info)
        if self.record is not None:
            extra["record"] = self.record
        if extra:  # after the figures, before the scenario
            out = {**{k: v for k, v in out.items() if k != "scenario"}, **extra,
                   "scenario": self.scenario}
        if self.target:  # before the scenario, which stays last
            out = {**{k: v for k, v in out.items() if k != "scenario"}, "target": self.target,
                   "scenario": self.scenario}
        return out


class SeriesRule:
    """Which steps the time series keeps (``output.decimate_s``), and a ``--record passes`` bag.

    Step k is kept when any of these holds:

    - it is *active*, or the step just before or just after it is: active means a station
      sees the debris at or above its epsilon (the propagator's geometry,
      ``OrbitStepper.visible``, from which the ledger counts passes) or a laser force is not
      zero (the ledger's laser-on test);
    - it is the first step in its interval ``[n D, (n + 1) D)`` of simulated time,
      D = ``decimate_s`` (D = 0 keeps every step);
    - it is the first or the last step.

    So a pass is kept whole, with the step on either side of each edge (the boundaries stay
    sharp), and each firing step is followed by the next one (its duration is in the series).
    The rule applied to the steps it kept keeps them all: a decimated bag read back through
    it gives the same series.

    Steps are offered in time order with :meth:`push`, which decides on the step before (one
    step of look-ahead); :meth:`finish` decides on the last one (kept).

    Parameters
    ----------
    decimate_s : float, s
    """

    def __init__(self, decimate_s: float):
        self.decimate_s = float(decimate_s)
        self.every_ns = round(self.decimate_s * NS_PER_S)
        self._pending = None  # (item, active, on the grid) of the last step offered
        self._before = False  # the step before the pending one was active
        self._bin = None

    def push(self, t_ns: int, active: bool, item=None):
        """Offer step ``t_ns``; returns ``(item, keep)`` of the step before, or None (the
        first step)."""
        on_grid = True
        if self.every_ns > 0:
            b = int(t_ns) // self.every_ns
            on_grid = b != self._bin  # also the first step (no bin yet)
            self._bin = b
        out = None
        if self._pending is not None:
            item0, active0, grid0 = self._pending
            out = (item0, grid0 or active0 or bool(active) or self._before)
            self._before = active0
        self._pending = (item, bool(active), on_grid)
        return out

    def finish(self):
        """The last step offered: ``(item, True)``, or None if there is none left."""
        if self._pending is None:
            return None
        item = self._pending[0]
        self._pending = None
        return item, True

    def describe(self) -> str:
        """The rule in one sentence (for the summary)."""
        if self.every_ns == 0:
            return "every step"
        return (f"every step in a pass (a station sees the debris at or above its epsilon, or "
                f"a laser fires) and the steps just before and after; outside passes the "
                f"first step of every {self.decimate_s:g} s of simulated time; the first and "
                f"the last step")


def keep_mask(t_ns, active, decimate_s: float) -> np.ndarray:
    """:class:`SeriesRule` over a whole run: True for each step it keeps."""
    rule = SeriesRule(decimate_s)
    keep = np.zeros(len(t_ns), dtype=bool)
    for k, (t, a) in enumerate(zip(t_ns, active)):
        decided = rule.push(int(t), bool(a), k)
        if decided is not None:
            keep[decided[0]] = decided[1]
    last = rule.finish()
    if last is not None:
        keep[last[0]] = True
    return keep


class StepRecorder:
    """Collects one row per kept step (the engine and the bag reader share it).

    Per station and step: ``elevation_rad`` and ``range_m`` as the tracker reported them (NaN
    without a track), ``geometric_elevation_rad`` (the station's geometry from the state,
    always defined), the firing flag and the laser force. The steps kept are those of
    :class:`SeriesRule` with ``decimate_s``.

    Parameters
    ----------
    stations : sequence of str
        Station names. With one station the columns are ``elevation_deg``, ``range_km``,
        ``geometric_elevation_deg``; with several, each gets a suffix ``@NAME`` and
        ``firing``, ``laser_force_N`` are the network's (any station firing, |sum of forces|),
        beside each station's ``firing@NAME`` and ``laser_force_N@NAME``.
    decimate_s : float, s
        ``output.decimate_s`` (0: every step).
    max_rows : int
        ``output.max_rows``: the memory bound. When the rows kept reach it, every other one is
        dropped and from then on only every second row the rule keeps is kept (then every
        fourth, ...): :attr:`stride` says how thin the series became (1: as the rule keeps it).
        The first and the last step stay in.
    """

    def __init__(self, stations=("station",), decimate_s: float = 0.0,
                 max_rows: int = 250_000):
        self.stations = list(stations)
        self.rule = SeriesRule(decimate_s)
        self.max_rows = max(2, int(max_rows))
        self.stride = 1
        self._offered = 0  # rows the rule has kept (row i stays in while i % stride == 0)
        self.steps = 0  # steps offered (kept or not)
        self.t_s: list[float] = []
        self.y: list[np.ndarray] = []
        self.rows: list = []
        self.drag_N: list[np.ndarray] = []
        self.beams: list = []

    @property
    def decimate_s(self) -> float:
        return self.rule.decimate_s

    def add(self, t_ns: int, y, rows, drag_N, beams=None, active: bool = True):
        """One step at ``t_ns`` (integer ns): ``rows`` is one (elevation_rad, range_m,
        geometric_elevation_rad, firing, laser_N) per station; ``beams`` one
        :class:`~laser_station.sim.roles.Beam` (or None, an intensity-model station) per
        station, or None without a pulsed laser; ``active`` as :class:`SeriesRule`."""
        self.steps += 1
        decided = self.rule.push(t_ns, active, (t_ns, y, rows, drag_N, beams))
        if decided is not None and decided[1]:
            self._keep(*decided[0])

    def _keep(self, t_ns, y, rows, drag_N, beams, last: bool = False):
        if not last:
            i = self._offered
            self._offered += 1
            if i % self.stride:
                return
        self.t_s.append(t_ns / NS_PER_S)
        self.y.append(y)
        self.rows.append(rows)
        self.drag_N.append(drag_N)
        if beams is not None:
            self.beams.append(beams)
        if len(self.t_s) >= self.max_rows and not last:
            # Bounded memory (a run of millions of short steps): halve what is kept, and
            # keep half as many from here on.
            for kept in (self.t_s, self.y, self.rows, self.drag_N, self.beams):
                kept[:] = kept[::2]
            self.stride *= 2  # the rows kept were those of i % stride == 0: now of 2 stride

    def finish(self) -> None:
        """Keep the last step (called by :meth:`columns`; more steps may not follow)."""
        last = self.rule.finish()
        if last is not None:
            self._keep(*last[0], last=True)

    def columns(self) -> dict:
        """Time series columns (SI in eci, elements in km), one entry per kept step ({} for
        none)."""
        from laser_station.physics.orbits import perigee_apogee_radius_m
        self.finish()
        if not self.t_s:
            return {}
        t = np.asarray(self.t_s)
        y = np.asarray(self.y).reshape(-1, 6)
        r, v = y[:, :3].T, y[:, 3:].T
        rp, ra = perigee_apogee_radius_m(r, v)
        rn = np.linalg.norm(r, axis=0)
        energy = 0.5 * np.sum(v * v, axis=0) - MU_EARTH_m3_s2 / rn
        a = -MU_EARTH_m3_s2 / (2.0 * energy)
        e = (ra - rp) / (ra + rp)
        cols = {
            "t_s": t,
            "x_m": y[:, 0], "y_m": y[:, 1], "z_m": y[:, 2],
            "vx_m_s": y[:, 3], "vy_m_s": y[:, 4], "vz_m_s": y[:, 5],
            "a_km": a / 1e3, "e": e,
            "perigee_altitude_km": (np.asarray(rp) - R_EARTH_WGS84_m) / 1e3,
            "apogee_altitude_km": (np.asarray(ra) - R_EARTH_WGS84_m) / 1e3,
        }
        n_st = len(self.stations)
        # rows: steps x stations x (el, range, geo, firing, laser_N) -> one array per field,
        # (steps, stations) or (steps, stations, 3).
        el, rng, geo, fire, f_l = (np.array(field) for field in zip(
            *(zip(*row) for row in self.rows)))
        fire = fire.astype(bool)
        f_l = f_l.astype(float).reshape(-1, n_st, 3)
        suffix = [""] if n_st == 1 else [f"@{name}" for name in self.stations]
        for k, sfx in enumerate(suffix):
            cols[f"elevation_deg{sfx}"] = np.degrees(el[:, k])
            cols[f"range_km{sfx}"] = rng[:, k] / 1e3
            cols[f"geometric_elevation_deg{sfx}"] = np.degrees(geo[:, k])
        if n_st > 1:
            for k, sfx in enumerate(suffix):
                cols[f"firing{sfx}"] = fire[:, k].astype(int)
            for k, sfx in enumerate(suffix):
                cols[f"laser_force_N{sfx}"] = np.linalg.norm(f_l[:, k], axis=1)
        cols["firing"] = np.any(fire, axis=1).astype(int)
        cols["laser_force_N"] = np.linalg.norm(f_l.sum(axis=1), axis=1)
        cols["drag_force_N"] = np.linalg.norm(np.asarray(self.drag_N).reshape(-1, 3), axis=1)
        if self.beams:
            if len(self.beams) != len(self.t_s):
                raise ValueError(f"{len(self.beams)} beam rows for {len(self.t_s)} steps")
            nan = (np.nan,) * len(BEAM_COLUMNS)
            b = np.array([[nan if beam is None else tuple(beam) for beam in row]
                          for row in self.beams], dtype=float).reshape(-1, n_st, len(nan))
            for k, sfx in enumerate(suffix):
                for j, name in enumerate(BEAM_COLUMNS):
                    cols[f"{name}{sfx}"] = b[:, k, j]
        return cols


#: The time-series columns of a pulsed laser, per station: the fields of
#: ``laser_station.sim.roles.Beam`` in order (the ``laser/beam`` topic's names).
BEAM_COLUMNS = ("fluence_J_m2", "spot_diameter_m", "coupling_N_per_W", "heating_power_W",
                "temperature_K")
