"""The four node roles as plain objects: what each ROS node does, without ROS.

The in-process engine calls these objects step by step; each ROS node wraps one of them and only
converts messages. Keeping the logic here is what makes ``simulate`` and ``run`` agree.

Lockstep at step k (time ``t_k``, state ``y_k``):

1. ``Tracker.track(t_k, r, v)`` -> :class:`Track` (line of sight, NaN when below epsilon);
2. ``LaserController.command(track)`` (or ``PulsedLaserController``'s) -> laser force (N,
   eci), zero when not firing; the pulsed one also keeps its :class:`Beam` of the step;
3. ``DragModel.force(t_k, r, v)`` -> drag force (N, eci);
4. ``OrbitStepper.step_size_ns(t_k, y_k)`` and ``OrbitStepper.step(y_k, dt, forces)`` ->
   ``y_k+1`` with the summed force held constant over the step (the time master,
   ``sim.lockstep.TimeMaster``, runs it).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from laser_station.physics import fast
from laser_station.physics.engagement import EngagementPolicy
from laser_station.physics.frames import (
    EarthRotation,
    ecef_to_geodetic_bowring,
    los_elevation_rad,
)
from laser_station.physics.laser import laser_force_N
from laser_station.physics.nrlmsis import NrlmsisPoint, SpaceWeather
from laser_station.physics.pulsed import PulsedLaser, TargetHeat
from laser_station.sim.ledger import in_view, perigee_altitude_m
from laser_station.sim.stepping import StepPolicy


class Track(NamedTuple):
    """What the tracker reports at one step.

    Attributes
    ----------
    t_s : float, s
    visible : bool
        Above the minimum elevation.
    los_eci_m : (3,) ndarray, m
        Debris minus station position in eci; NaN when not visible.
    v_rel_eci_m_s : (3,) ndarray, m/s
        Debris minus station velocity in eci; NaN when not visible.
    elevation_rad : float, rad
        Elevation of the debris (also when not visible: the tracker's own geometry).
    range_m : float, m
    range_rate_m_s : float, m/s
    """

    t_s: float
    visible: bool
    los_eci_m: np.ndarray
    v_rel_eci_m_s: np.ndarray
    elevation_rad: float
    range_m: float
    range_rate_m_s: float

    @classmethod
    def received(cls, t_s: float, los_eci_m: np.ndarray, v_rel_eci_m_s: np.ndarray) -> Track:
        """The track a laser node receives: the tracker's :func:`~laser_station.sim.ledger.in_view`
        as the wire carries it (a NaN line of sight: not in view); no elevation or range."""
        visible = bool((los_eci_m == los_eci_m).all())
        return cls(t_s, visible, los_eci_m, v_rel_eci_m_s, math.nan, math.nan,
                   range_rate_m_s(los_eci_m, v_rel_eci_m_s) if visible else math.nan)

    def in_view(self) -> bool:
        """The tracker's :func:`~laser_station.sim.ledger.in_view`, as the laser controllers
        read it: reported visible, with a finite line of sight."""
        return bool(self.visible) and bool(np.all(np.isfinite(self.los_eci_m)))


_NAN3 = np.full(3, np.nan)
_ZERO3 = np.zeros(3)


def range_rate_m_s(los_eci_m: np.ndarray, v_rel_eci_m_s: np.ndarray) -> float:
    """Range rate los . v_rel / |los| (m/s); negative while the debris approaches."""
    return float(np.dot(los_eci_m, v_rel_eci_m_s) / np.linalg.norm(los_eci_m))


@dataclass
class Tracker:
    """Ground tracker: sees the debris above ``min_elevation_rad`` from the model's station.

    The geometry is ``fast.line_of_sight`` (the compiled ``frames.look_angles``: debris minus
    station position and velocity in eci, elevation above the geodetic horizon).
    """

    model: fast.ForceModel
    min_elevation_rad: float

    def track(self, t_s: float, r_eci_m: np.ndarray, v_eci_m_s: np.ndarray) -> Track:
        """Line of sight and relative velocity at ``t_s``; NaN vectors below epsilon."""
        g = fast.line_of_sight(t_s, np.concatenate((r_eci_m, v_eci_m_s)), self.model)
        el = float(g[6])
        visible = in_view(el, self.min_elevation_rad)
        if visible:
            los, vrel = g[0:3], g[3:6]
        else:
            los, vrel = _NAN3, _NAN3
        return Track(t_s, visible, los, vrel, el, float(g[7]), float(g[8]))


@dataclass
class LaserController:
    """Fires along the line of sight while the :class:`EngagementPolicy` allows it.

    The force is F = Cm I G k (Karampudi 2019 Eq. 3.4/3.5), k the unit line of sight from the
    station to the debris, so the debris is pushed away from the station.
    """

    policy: EngagementPolicy
    coupling_N_per_W: float
    intensity_W_m2: float
    G_m2: np.ndarray

    def command(self, track: Track, perigee_reached: bool = False) -> tuple[np.ndarray, bool]:
        """Laser force (N, eci) over the step that starts at ``track.t_s`` and the firing flag.

        Only the track is used: ``visible`` from its (non-NaN) line of sight, approaching from
        the range rate that the line of sight and the relative velocity give.
        """
        visible = track.in_view()
        approaching = visible and range_rate_m_s(track.los_eci_m, track.v_rel_eci_m_s) < 0.0
        firing = self.policy.update(track.t_s, visible, approaching, perigee_reached)
        if not firing:
            return _ZERO3, False
        k = track.los_eci_m / np.linalg.norm(track.los_eci_m)
        return laser_force_N(self.coupling_N_per_W, self.intensity_W_m2, self.G_m2, k), True


class Beam(NamedTuple):
    """What the pulsed laser controller reports for one step (the ``laser/beam`` topic).

    Attributes
    ----------
    fluence_J_m2 : float, J/m^2
        On the target (NaN without a track).
    spot_diameter_m : float, m
        On the target (NaN without a track).
    coupling_N_per_W : float, N/W (= N s/J)
        Cm at that fluence (NaN without a track; 0 below the ablation threshold).
    heating_power_W : float, W
        Held over the step: ``f_rep eta_res E_int`` while firing, else 0.
    temperature_K : float, K
        The target's lumped temperature at the step's start, from this station's heating.
    """

    fluence_J_m2: float
    spot_diameter_m: float
    coupling_N_per_W: float
    heating_power_W: float
    temperature_K: float


@dataclass
class PulsedLimits:
    """The ``events`` policy's event functions of a pulsed laser's two hardware limits.

    A pulsed laser fires only where its pulse's fluence on the target reaches the ablation
    threshold (below it Cm = 0 and there is no force), and only while one more fine step of
    its heating cannot take the target to its melting point (``TargetHeat.allows``), see
    :class:`PulsedLaserController`. Both change within a step (the fluence with the range and
    the elevation, the temperature with the held heating), so the time master lands a step on
    their crossings as on epsilon and culmination (issue 19: a coast step from a 5 deg rise
    to culmination jumped over the whole window above the threshold).

    :meth:`margins` is the controller's own arithmetic for a step starting at the located
    time (the tracker's ``fast.line_of_sight``, its norm, :func:`los_elevation_rad`,
    ``PulsedLaser.at``; the heat advanced from the step's start by the same float difference
    of times with the held power), so that the signs are exactly the controller's answers
    at a located step's end.

    Attributes
    ----------
    laser : PulsedLaser
    up_ecef : (3,) ndarray
        The station's geodetic up.
    rotation : EarthRotation
    model : fast.ForceModel
        The station's model (its site), as its tracker's.
    heat : TargetHeat
        The target's thermal model (copied, never advanced itself).
    fine_step_s : float, s
        The controller's ``fine_step_s`` (the duration ``TargetHeat.allows`` is asked for).
    """

    laser: PulsedLaser
    up_ecef: np.ndarray
    rotation: EarthRotation
    model: fast.ForceModel
    heat: TargetHeat
    fine_step_s: float

    def margins(self, t_s: float, y: np.ndarray, beam=None, dt_s: float = 0.0) -> list:
        """[fluence - threshold (J/m^2)] at (t_s, y (6,)), and with ``beam`` (the station's
        :class:`Beam` of the step, which started ``dt_s`` before, as the float difference
        ``t_s - t_start_s``) the heat margin ``limit - (T + max(dT/dt, 0) fine_step_s)`` (K)
        there. Each is >= 0 exactly where the controller's test passes (Cm > 0; ``allows``)."""
        los = fast.line_of_sight(t_s, y, self.model)[0:3]
        z = float(np.linalg.norm(los))
        el = los_elevation_rad(self.rotation, self.up_ecef, t_s, los)
        if not in_view(el, self.model.min_elevation_rad):
            # Not visible, no fire: a step that sets lands on epsilon (and the air mass of
            # Kasten & Young holds above the horizon only).
            return [-1.0] if beam is None else [-1.0, -1.0]
        fig = self.laser.at(z, el)
        fluence = fig.fluence_J_m2 - self.laser.regime.threshold_fluence_J_m2
        if fluence >= 0.0 and not fig.coupling_N_s_J > 0.0:
            fluence = -5e-324  # at the threshold itself Cm = 0: no force
        if beam is None:
            return [fluence]
        heat = copy.copy(self.heat)
        heat.temperature_K = beam.temperature_K
        t_K = heat.advance(dt_s, beam.heating_power_W)
        power_W = self.laser.heating_power_W(fig)
        margin_K = heat.limit_temperature_K - (
            t_K + max(heat.rate_K_s(t_K, power_W), 0.0) * self.fine_step_s)
        return [fluence, margin_K if margin_K > 0.0 else min(margin_K, -5e-324)]

    def scale_m_s2(self, t_s: float, y: np.ndarray) -> float | None:
        """The pulse train's force per unit of its direction at (t_s, y (6,)): ``f_rep Cm
        E_int / A_proj`` (N/m^2), so that ``F / m = scale (G/m) k`` (``PulsedLaser.force_N``;
        the ``s_j`` of :meth:`OrbitStepper.hold`), by the controller's arithmetic (as
        :meth:`margins`); None below epsilon, where the controller does not fire."""
        los = fast.line_of_sight(t_s, y, self.model)[0:3]
        z = float(np.linalg.norm(los))
        el = los_elevation_rad(self.rotation, self.up_ecef, t_s, los)
        if not in_view(el, self.model.min_elevation_rad):
            return None
        fig = self.laser.at(z, el)
        return (self.laser.repetition_rate_Hz * fig.coupling_N_s_J
                * (fig.intercepted_energy_J / self.laser.target_area_m2))


@dataclass
class PulsedLaserController:
    """The pulsed laser (``laser.model: pulsed``): the force from the hardware and the geometry.

    Per step, from the track alone: slant range |los|, elevation above the station's geodetic
    horizon, then :meth:`PulsedLaser.at` (spot, transmission, fluence, Cm, intercepted energy)
    and :meth:`PulsedLaser.force_N`, ``F = f_rep Cm (E_int / A_proj) G k``. It fires under the
    :class:`EngagementPolicy` and two hardware limits: no firing below the ablation threshold
    (no impulse), and none that could take the target to its melting point within one fine
    step (:meth:`TargetHeat.allows`). Firing steps are fine steps (the debris is visible and
    approaching), so the limit holds at every step's end.

    Attributes
    ----------
    policy : EngagementPolicy
    laser : PulsedLaser
    G_m2 : (3, 3) ndarray, m^2
        Area matrix of the target.
    heat : TargetHeat
        The target's temperature as this station's pulses leave it (in a network each
        station counts its own pulses; the ledger sums them all).
    up_ecef : (3,) ndarray
        The station's geodetic up.
    rotation : EarthRotation
    fine_step_s : float, s
        The lockstep's step while the laser may fire.
    """

    policy: EngagementPolicy
    laser: PulsedLaser
    G_m2: np.ndarray
    heat: TargetHeat
    up_ecef: np.ndarray
    rotation: EarthRotation
    fine_step_s: float

    def __post_init__(self):
        self._t_s = None
        self._power_W = 0.0
        self.beam = Beam(math.nan, math.nan, math.nan, 0.0, self.heat.temperature_K)

    def elevation_rad(self, t_s: float, los_eci_m: np.ndarray) -> float:
        """Elevation of the line of sight above the station's geodetic horizon (rad)."""
        return los_elevation_rad(self.rotation, self.up_ecef, t_s, los_eci_m)

    def command(self, track: Track, perigee_reached: bool = False) -> tuple[np.ndarray, bool]:
        """Laser force (N, eci) over the step that starts at ``track.t_s`` and the firing flag;
        :attr:`beam` holds the step's figures."""
        t = track.t_s
        if self._t_s is not None:
            self.heat.advance(t - self._t_s, self._power_W)
        self._t_s = t
        visible = track.in_view()
        approaching = visible and range_rate_m_s(track.los_eci_m, track.v_rel_eci_m_s) < 0.0
        fig = None
        allowed = False
        if visible:
            z = float(np.linalg.norm(track.los_eci_m))
            fig = self.laser.at(z, self.elevation_rad(t, track.los_eci_m))
            power = self.laser.heating_power_W(fig)
            force = self.laser.force_N(fig, self.G_m2, track.los_eci_m / z)

            def allowed():
                return bool(force.any()) and self.heat.allows(power, self.fine_step_s)
        firing = self.policy.update(t, visible, approaching, perigee_reached, allowed)
        self._power_W = power if firing else 0.0
        if fig is None:
            self.beam = Beam(math.nan, math.nan, math.nan, 0.0, self.heat.temperature_K)
        else:
            self.beam = Beam(fig.fluence_J_m2, fig.spot_diameter_m, fig.coupling_N_s_J,
                             self._power_W, self.heat.temperature_K)
        if not firing:
            return _ZERO3, False
        return force, True


@dataclass
class DragModel:
    """Atmospheric drag force from the compiled force model (the same formula as drag.py)."""

    model: fast.ForceModel
    mass_kg: float

    def force(self, t_s: float, r_eci_m: np.ndarray, v_eci_m_s: np.ndarray) -> np.ndarray:
        """Drag force on the debris (N, eci)."""
        return self.mass_kg * fast.drag_accel_m_s2(r_eci_m, v_eci_m_s, self.model)


@dataclass
class MsisDragModel:
    """Atmospheric drag with the NRLMSIS 2.1 density at the debris' geodetic position and UTC
    time (``nrlmsis.nrlmsis_density_kg_m3``), the co-rotating formula of ``drag.py``.

    Python per step (NRLMSIS's compiled routine through ``NrlmsisPoint``, Bowring's closed-form
    geodetic position): the stepping engine and the drag node use it; the compiled kernels
    (reference mode, pass prediction) read NRLMSIS's daily global mean, tabulated
    (``assembly.atmosphere_table``). The activity is the constants, or with ``space_weather``
    (then the constants are None) that day's values, switched at 00:00 UTC.
    """

    rotation: EarthRotation
    epoch_jd_utc: float
    drag_coefficient: float
    area_m2: float
    mass_kg: float
    f107_sfu: float
    f107a_sfu: float
    ap: float
    omega_atmosphere_rad_s: float
    space_weather: SpaceWeather | None = None

    def __post_init__(self):
        self._msis = NrlmsisPoint(self.epoch_jd_utc, self.f107_sfu, self.f107a_sfu, self.ap,
                                  space_weather=self.space_weather)

    def density_kg_m3(self, t_s: float, r_eci_m: np.ndarray) -> float:
        """NRLMSIS mass density at the debris (kg/m^3)."""
        # EarthRotation.eci_to_ecef written out for one point: R3(theta) r, as scalars (the
        # array form costs more than NRLMSIS itself in this per-step path).
        th = float(self.rotation.angle_rad(t_s))
        c, s = math.cos(th), math.sin(th)
        x, y, z = float(r_eci_m[0]), float(r_eci_m[1]), float(r_eci_m[2])
        lat, lon, alt = ecef_to_geodetic_bowring(c * x + s * y, -s * x + c * y, z)
        return self._msis.density_kg_m3(t_s, math.degrees(lat), math.degrees(lon), alt)

    def force(self, t_s: float, r_eci_m: np.ndarray, v_eci_m_s: np.ndarray) -> np.ndarray:
        """Drag force on the debris (N, eci): ``drag.drag_acceleration_m_s2`` times the mass,
        written out for one state (its array form costs twice NRLMSIS here)."""
        rho = self.density_kg_m3(t_s, r_eci_m)
        w = self.omega_atmosphere_rad_s
        x, y = float(r_eci_m[0]), float(r_eci_m[1])
        vx = float(v_eci_m_s[0]) + w * y  # v - omega x r, omega along +z
        vy = float(v_eci_m_s[1]) - w * x
        vz = float(v_eci_m_s[2])
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        k = self.mass_kg * (0.5 * rho * (self.drag_coefficient * self.area_m2 / self.mass_kg))
        return np.array([-k * speed * vx, -k * speed * vy, -k * speed * vz])


@dataclass
class OrbitStepper:
    """The debris orbit, one lockstep step at a time: gravity (+ J2) integrated with the
    forces held over the step, and what the time master reads of a state.

    Not the propagator node itself: the node (and the in-process engine) runs a
    ``sim.lockstep.TimeMaster``, which asks this object for a step's length (its
    :class:`~laser_station.sim.stepping.StepPolicy`), the step (:meth:`step`, or with the
    ``events`` policy the held forces along the lines of sight, :meth:`hold` and
    :meth:`step_held`), the stop rule's perigee (:meth:`perigee_altitude_m`) and each
    station's view (:meth:`visible`).

    ``model`` supplies gravity and the Earth (every station's model has the same); the step
    policy holds one model per station for the geometry. With the ``events`` policy the laser
    forces are held along the line of sight (:meth:`hold`): ``hold_network`` is the stations'
    models with the target's G / m as their gain, ``gain_m2_kg`` each station's G / m.
    """

    model: fast.ForceModel
    mass_kg: float
    perigee_target_m: float
    step_policy: StepPolicy
    hold_network: np.ndarray = None
    gain_m2_kg: list = None

    def step_size_ns(self, t_s: float, y: np.ndarray, looks: list | None = None) -> int:
        """Length of the next step (ns) with the ``fixed`` policy; ``looks`` as
        :meth:`StepPolicy.step_ns`."""
        return self.step_policy.step_ns(t_s, y, looks)

    def step(self, y: np.ndarray, dt_ns: int, force_eci_N: np.ndarray) -> np.ndarray:
        """State after ``dt_ns`` with ``force_eci_N`` held constant (y: (6,), m and m/s)."""
        return fast.propagate_held(y, dt_ns * 1e-9, force_eci_N / self.mass_kg, self.model)

    def drag_split(self, y: np.ndarray, other_N: np.ndarray):
        """The non-laser force as a drag part and a rest: ``F / m = f D + rest``.

        D is the model's own drag acceleration at y (``fast.drag_accel_m_s2``: the table
        density) when the model has drag, so that f is the ratio of the answered drag to it
        (1 when the drag node is the built-in table model); else ``D = -|v_rel| v_rel`` and f
        is kd (1/m). The projection on D gives f; the rest is what is left.

        Returns
        -------
        (f, shape, rest (3,) m/s^2, size): shape 1.0 for the model's drag, 0.0 for
        -|v_rel| v_rel; size the step control's scale of D per unit f, |D| for the model's
        drag and |v|^2 (the inertial speed) for the other form.
        """
        m = self.mass_kg
        ox, oy, oz = other_N.tolist()  # Python floats: numpy's scalars cost more
        ax, ay, az = ox / m, oy / m, oz / m
        shape = 0.0
        if self.model.ballistic_m2_kg > 0.0:
            d = fast.drag_accel_m_s2(y[:3], y[3:], self.model)
            dx, dy, dz = d.tolist()
            dd = dx * dx + dy * dy + dz * dz
            shape = 1.0 if dd > 0.0 else 0.0
        if not shape:
            w = self.model.omega_atmosphere_rad_s
            x0, y0, _, vx0, vy0, vz = y.tolist()
            vx, vy = vx0 + w * y0, vy0 - w * x0
            speed = math.sqrt(vx * vx + vy * vy + vz * vz)
            dx, dy, dz = -speed * vx, -speed * vy, -speed * vz
            dd = dx * dx + dy * dy + dz * dz
        f = (ax * dx + ay * dy + az * dz) / dd
        if shape:
            size = math.sqrt(dd)
        else:
            vx0, vy0, vz0 = y[3:].tolist()
            size = vx0 * vx0 + vy0 * vy0 + vz0 * vz0
        return f, shape, np.array([ax - f * dx, ay - f * dy, az - f * dz]), size

    def hold(self, t_s: float, y: np.ndarray, laser_N, kd: float, kd_rate: float, shape: float,
             rest_m_s2: np.ndarray, rest_rate_m_s3: np.ndarray,
             scale_rates=None) -> tuple[np.ndarray, list]:
        """The ``events`` policy's hold over the step from (t_s, y) (``fast.propagate_held_los``).

        Each station's laser force F_j is split into a scale along its line of sight through
        the target's area matrix, s_j = F_j . u_j / |u_j|^2 with u_j = (G/m) k_j(t_s), which
        follows k_j(t) over the step (exact for the intensity model's F = Cm I G k with a
        constant Cm I), and the rest F_j / m - s_j u_j, held; the scale changes at the rate
        ``scale_rates[j]`` (1/s times s_j's unit; a pulsed laser's Cm E_int changes along the
        pass, ``TimeMaster._scale_rates``), else it is held. The other forces (drag and any
        extra) as :meth:`drag_split` gives them, each part held to first order: the drag
        part's f + df/dt (t - t_s) times its shape at the current state, rest + d(rest)/dt
        (t - t_s).

        Returns
        -------
        (hold array, laser parts): the parts, (j, s_j, rest_j m/s^2, ds_j/dt, t_s) of each
        firing station, give :meth:`laser_at` the held forces at any later state.
        """
        m = self.mass_kg
        n = len(laser_N)
        h = np.zeros(10 + 2 * n)
        h[7], h[8], h[9] = kd, kd_rate, shape
        acc = rest_m_s2
        parts = []
        for j, f in enumerate(laser_N):
            if not (f[0] or f[1] or f[2]):
                continue
            u = self._u(t_s, y, j)
            uu = float(u @ u)
            a = f / m
            sj = float(a @ u) / uu if uu > 0.0 else 0.0
            rate = scale_rates.get(j, 0.0) if scale_rates else 0.0
            h[10 + j] = sj
            h[10 + n + j] = rate
            acc = acc + (a - sj * u)
            parts.append((j, sj, a - sj * u, rate, t_s))
        h[0:3] = acc
        h[3:6] = rest_rate_m_s3
        h[6] = t_s
        return h, parts

    def _u(self, t_s: float, y: np.ndarray, j: int) -> np.ndarray:
        """(G/m)_j k_j(t_s): station j's laser direction through the area matrix (m^2/kg)."""
        los = fast.line_of_sight(t_s, y, self.step_policy.models[j])[0:3]
        return self.gain_m2_kg[j] @ (los / np.linalg.norm(los))

    def laser_at(self, t_s: float, y: np.ndarray, n: int, parts: list) -> list:
        """Each of ``n`` stations' held laser force (N) at (t_s, y), as :meth:`hold`'s
        ``parts`` hold it (zero for a station that does not fire)."""
        out = [_ZERO3] * n
        for j, sj, rest, rate, t0_s in parts:
            out[j] = self.mass_kg * ((sj + rate * (t_s - t0_s)) * self._u(t_s, y, j) + rest)
        return out

    def step_held(self, t_s: float, y: np.ndarray, dt_ns: int, hold: np.ndarray) -> np.ndarray:
        """State after ``dt_ns`` from (t_s, y) under :meth:`hold`'s forces."""
        return fast.propagate_held_los(t_s, y, dt_ns * 1e-9, hold, self.hold_network)

    def perigee_altitude_m(self, y: np.ndarray) -> float:
        """Osculating perigee altitude r_p - a_WGS84 (m), the stop rule's
        (``ledger.perigee_altitude_m``)."""
        return perigee_altitude_m(y, self.model)

    def visible(self, t_s: float, y: np.ndarray, looks: list | None = None) -> list[bool]:
        """Per station: the debris is above its epsilon (the geometry, whatever a tracker says);
        ``looks`` as :meth:`StepPolicy.step_ns`."""
        models = self.step_policy.models
        return [in_view(look[0], m.min_elevation_rad)
                for m, look in zip(models, looks or self.step_policy.looks(t_s, y))]
