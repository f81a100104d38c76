"""A progress bar for long runs: simulated time, perigee, engagements and the time left."""

from __future__ import annotations

import math
import sys

from laser_station.physics.constants import SECONDS_PER_DAY_s
from laser_station.scenario import Scenario


class PerigeeProgress:
    """tqdm bar over the run, shown only on a terminal (``simulate`` and ``run``).

    A run ends at the perigee target or at ``stop.max_duration_s``, whichever comes first, so
    the bar's fraction is the larger of the simulated time over the time limit and the perigee
    descent so far (the lowest perigee reached: J2 and the laser geometry make it go up and
    down) over the descent to the target. Beside it: the simulated time reached (hours, days
    beyond two days) and the limit, the perigee, the engagements and tqdm's estimate of the
    wall time left from the mean rate of that fraction.

    At the end (:meth:`finish`, from the run's figures) the bar shows the final time, perigee
    and engagements and why the run ended: 100 % at a de-orbit or at the time limit; an
    interrupted run (Ctrl-C, a stop signal) keeps the fraction it reached and says
    "interrupted", since a full bar would claim a campaign that did not happen. Then
    :meth:`phase` adds what the command is doing after the stepping ("reading the bag",
    "writing outputs (N files)") to that final text. Off a terminal nothing is drawn.
    """

    def __init__(self, scenario: Scenario, enabled: bool = True, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = enabled and self.stream.isatty()
        from laser_station.physics.constants import R_EARTH_WGS84_m
        from laser_station.physics.orbits import perigee_apogee_radius_m
        from laser_station.sim.assembly import initial_state
        # Whatever the orbit is given as (circular, elements, a TLE): the start state's
        # perigee. In numpy, not the compiled kernel: loading that took 0.6 s here, before a
        # run's launcher could start.
        y0 = initial_state(scenario)
        self.hp0_km = (float(perigee_apogee_radius_m(y0[:3], y0[3:])[0])
                       - R_EARTH_WGS84_m) / 1e3
        self.target_km = scenario.stop.perigee_altitude_km
        self.t_max_s = scenario.stop.max_duration_s
        self.bar = None
        self.best_km = 0.0  # the largest descent so far
        self.fraction = 0.0
        self.final_text = None  # the status at the end (:meth:`finish`)

    def __enter__(self):
        if self.enabled:
            from tqdm import tqdm
            # The status text is the bar's description (tqdm puts ", " before a postfix).
            self.bar = tqdm(total=1000, desc="starting", file=self.stream, leave=True,
                            bar_format="{percentage:3.0f}%|{bar}| {desc} "
                            "[{elapsed}, ETA {remaining}]")
        return self

    def status(self, t_s: float, perigee_altitude_m: float, engagements: int | None) -> str:
        """The text beside the bar."""
        def when(x_s):
            if x_s > 2 * SECONDS_PER_DAY_s:
                return f"{x_s / SECONDS_PER_DAY_s:.2f} d"
            return f"{x_s / 3600.0:.2f} h"
        text = (f"t = {when(t_s)} of {when(self.t_max_s).replace('.00', '')}, perigee "
                f"{perigee_altitude_m / 1e3:.1f} km (target {self.target_km:g})")
        if engagements is not None:
            text += f", {engagements} engagement{'' if engagements == 1 else 's'}"
        return text

    def update(self, t_s: float, perigee_altitude_m: float,
               engagements: int | None = None) -> None:
        """Called by the engine every few hundred steps, by ``run`` at each propagator status."""
        if not math.isfinite(perigee_altitude_m):
            perigee_altitude_m = self.hp0_km * 1e3
        self.best_km = max(self.best_km, self.hp0_km - perigee_altitude_m / 1e3)
        descent = self.best_km / max(self.hp0_km - self.target_km, 1e-9)
        self.fraction = min(1.0, max(self.fraction, t_s / self.t_max_s, descent))
        if self.bar is None:
            return
        self.bar.n = round(1000 * self.fraction)
        self.bar.set_description_str(self.status(t_s, perigee_altitude_m, engagements),
                                     refresh=True)

    def finish(self, figures, interrupted: bool = False) -> None:
        """The run has ended: its final time, perigee and engagements from ``figures`` (a
        :class:`~laser_station.sim.result.Figures`), 100 % unless ``interrupted``."""
        perigee_m = figures.final_perigee_altitude_km * 1e3
        if math.isfinite(perigee_m):
            self.best_km = max(self.best_km, self.hp0_km - perigee_m / 1e3)
        self.fraction = 1.0 if not interrupted else min(1.0, max(
            self.fraction, figures.final_t_s / self.t_max_s,
            self.best_km / max(self.hp0_km - self.target_km, 1e-9)))
        why = ("interrupted" if interrupted else "de-orbited" if figures.deorbited
               else "time limit reached")
        self.final_text = (self.status(figures.final_t_s,
                                       figures.final_perigee_altitude_km * 1e3,
                                       figures.engagements) + f": {why}")
        if self.bar is None:
            return
        self.bar.n = round(1000 * self.fraction)
        self.bar.set_description_str(self.final_text, refresh=True)

    def phase(self, text: str) -> None:
        """What the command does after the stepping (``"writing outputs (11 files)"``),
        after the final status."""
        if self.bar is None:
            return
        self.bar.set_description_str(
            text if self.final_text is None else f"{self.final_text}; {text}", refresh=True)

    def note(self, text: str) -> None:
        """A line for a person above the bar (or alone, without one)."""
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        return False
