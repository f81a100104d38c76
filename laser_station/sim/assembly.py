"""From a scenario to the model: the one place that turns a Scenario into physics objects.

The force model's parameters (:func:`force_model`), the start state, the firing policy and the
four node roles (:func:`build_roles`) are made here and nowhere else: the in-process engine, the
reference mode, every ROS node, ``check-node``, the bag reader and the benchmarks call these.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math

import numpy as np

from laser_station.physics import ablation, catalog, fast
from laser_station.physics.atmosphere import PiecewiseExponentialAtmosphere
from laser_station.physics.constants import (
    F_EARTH_WGS84,
    J2_EARTH,
    NS_PER_S,
    MU_EARTH_m3_s2,
    OMEGA_EARTH_GMST_rad_s,
    OMEGA_EARTH_WGS84_rad_s,
    R_EARTH_WGS84_m,
)
from laser_station.physics.engagement import EngagementPolicy
from laser_station.physics.frames import EarthRotation, Site, julian_date_from_iso
from laser_station.physics.laser import (
    area_matrix_cube_m2,
    area_matrix_plate_m2,
    area_matrix_sphere_m2,
    average_intensity_from_pulses_W_m2,
    mean_projected_area_m2,
)
from laser_station.physics.nrlmsis import nrlmsis_exponential_table, read_space_weather_csv
from laser_station.physics.orbits import Elements, elements_to_state
from laser_station.physics.pulsed import PulsedLaser, TargetHeat
from laser_station.scenario import Scenario, ScenarioError
from laser_station.sim.roles import (
    DragModel,
    LaserController,
    MsisDragModel,
    OrbitStepper,
    PulsedLaserController,
    PulsedLimits,
    Tracker,
)
from laser_station.sim.stepping import StepPolicy


def initial_state(s: Scenario) -> np.ndarray:
    """Initial eci state (6,) in m and m/s from ``orbit.*``.

    With a TLE or OMM it is SGP4's TEME state at ``orbit.epoch_utc`` (the element epoch unless
    a later one was given); otherwise the osculating elements' state.
    """
    es = element_set(s)
    if es is not None:
        return catalog.teme_state(es, catalog.seconds_since_epoch_s(es, s.orbit.epoch_utc))
    o = s.orbit
    if o.semi_major_axis_km is not None:
        a_m, e = o.semi_major_axis_km * 1e3, o.eccentricity
    else:
        a_m, e = R_EARTH_WGS84_m + o.altitude_km * 1e3, 0.0
    el = Elements(a_m, e, math.radians(o.inclination_deg), math.radians(o.raan_deg),
                  math.radians(o.arg_perigee_deg), math.radians(o.true_anomaly_deg))
    r, v = elements_to_state(el)
    return np.concatenate([np.asarray(r, float), np.asarray(v, float)])


def element_set(s: Scenario) -> catalog.ElementSet | None:
    """The target's element set (``orbit.tle_line1/2`` or ``orbit.omm_file``), or None."""
    o = s.orbit
    if o.tle_line1 is not None:
        return catalog.parse_tle(o.tle_line1, o.tle_line2)
    if o.omm_file is not None:
        return catalog.read_omm(o.omm_file)
    return None


def target_summary(s: Scenario) -> dict:
    """The catalogued target beside our model of it ({} without a TLE or OMM).

    ``bstar_per_earth_radius`` is the element set's fitted B* and
    ``sgp4_ballistic_coefficient_m2_kg`` the Cd A / m it stands for (B = 2 B* / (rho0 R_E),
    :func:`~laser_station.physics.catalog.sgp4_ballistic_coefficient_m2_kg`); reported only:
    the drag we integrate uses ``ballistic_coefficient_m2_kg``, from ``debris.*``.
    """
    es = element_set(s)
    if es is None:
        return {}
    return {
        "norad_id": es.norad_id,
        "element_epoch_utc": es.epoch_utc,
        "bstar_per_earth_radius": es.bstar_per_earth_radius,
        "sgp4_ballistic_coefficient_m2_kg": catalog.sgp4_ballistic_coefficient_m2_kg(
            es.bstar_per_earth_radius),
        "ballistic_coefficient_m2_kg": (s.debris.drag_coefficient * drag_area_m2(s)
                                        / s.debris.mass_kg),
    }


def laser_intensity_W_m2(s: Scenario) -> float:
    """Average intensity at the target (W/m^2): given, or from the pulse train."""
    la = s.laser
    if la.intensity_from == "pulse":
        return float(average_intensity_from_pulses_W_m2(
            la.pulse_duration_ns * 1e-9, la.peak_intensity_W_m2, la.repetition_rate_Hz))
    return la.intensity_W_m2


def area_matrix_m2(s: Scenario) -> np.ndarray:
    """The target's area matrix G (3, 3), m^2 (Liedahl et al. 2013)."""
    d = s.debris
    if d.shape == "sphere":
        return np.asarray(area_matrix_sphere_m2(d.radius_m), float)
    if d.shape == "cube":
        return np.asarray(area_matrix_cube_m2(d.side_m), float)
    return np.asarray(area_matrix_plate_m2(d.plate_area_m2, np.asarray(d.plate_normal_eci)),
                      float)


def drag_area_m2(s: Scenario) -> float:
    """Drag reference area (m^2): given, or the shape's mean projected area."""
    d = s.debris
    if d.drag_area_m2 is not None:
        return d.drag_area_m2
    return target_area_m2(s)


def atmosphere_table(s: Scenario):
    """(base altitude m, base density kg/m^3, scale height m, scale) of the density model.

    ``nrlmsis``: NRLMSIS 2.1's daily global mean on the epoch's UTC day at that day's
    activity (the constants, or ``atmosphere.space_weather_file``'s values for the epoch day,
    held for the whole run), tabulated
    (:func:`~laser_station.physics.nrlmsis.nrlmsis_exponential_table`); the compiled
    kernels (reference mode, numerical passes) integrate drag with it, while the stepping
    engine and the drag node call NRLMSIS itself, day by day (:func:`make_drag`).
    """
    at = s.atmosphere
    if at.model == "nrlmsis":
        jd = julian_date_from_iso(s.orbit.epoch_utc)
        activity = ((at.f107_sfu, at.f107a_sfu, at.ap) if at.space_weather_file is None
                    else read_space_weather_csv(at.space_weather_file).at_time(jd))
        table = nrlmsis_exponential_table(jd, *activity)
        return (np.asarray(table.base_altitude_m, float),
                np.asarray(table.base_density_kg_m3, float),
                np.asarray(table.scale_height_m, float), 1.0)
    anchor_m = at.anchor_altitude_km * 1e3
    if at.model == "exponential":
        h_m = at.scale_height_km * 1e3
        rho0 = at.anchor_density_kg_m3 if at.anchor_density_kg_m3 is not None else float(
            PiecewiseExponentialAtmosphere.vallado().density_kg_m3(anchor_m))
        # One band: exactly ExponentialAtmosphere(rho0, anchor, H) (below the anchor the
        # kernel extrapolates its first band, as that class does).
        return np.array([anchor_m]), np.array([rho0]), np.array([h_m]), 1.0
    atm = PiecewiseExponentialAtmosphere.vallado(
        anchor_density_kg_m3=at.anchor_density_kg_m3,
        anchor_altitude_m=anchor_m if at.anchor_density_kg_m3 is not None else None)
    return (np.asarray(atm.base_altitude_m, float), np.asarray(atm.base_density_kg_m3, float),
            np.asarray(atm.scale_height_m, float), float(atm.scale))


def site(s: Scenario) -> Site:
    """The station as a WGS84 site."""
    st = s.station
    return Site.from_degrees(st.latitude_deg, st.longitude_deg, st.altitude_m)


def earth_rotation(s: Scenario) -> EarthRotation:
    """Earth rotation from the scenario epoch (UT1 = UTC)."""
    return EarthRotation(julian_date_from_iso(s.orbit.epoch_utc))


def station_geometry(s: Scenario) -> fast.StationGeometry:
    """The station's own part of the force model: its site, epsilon and laser gain Cm I G / m
    (m/s^2 along the unit line of sight)."""
    st = site(s)
    gain = (s.laser.coupling_N_per_W * laser_intensity_W_m2(s) / s.debris.mass_kg
            * area_matrix_m2(s))
    return fast.StationGeometry(laser_gain_m_s2=gain,
                                station_ecef_m=np.asarray(st.r_ecef_m, float),
                                station_up_ecef=np.asarray(st.up_ecef, float),
                                min_elevation_rad=math.radians(s.laser.min_elevation_deg))


def force_model(s: Scenario) -> fast.ForceModel:
    """The compiled force model's parameters for this scenario (at its station)."""
    rot = earth_rotation(s)
    h0, rho0, hs, scale = atmosphere_table(s)
    drag_on = s.atmosphere.model != "none"
    station = station_geometry(s)
    return fast.ForceModel(
        mu_m3_s2=MU_EARTH_m3_s2,
        j2=J2_EARTH if s.gravity.j2 else 0.0,
        r_earth_m=R_EARTH_WGS84_m,
        flattening=F_EARTH_WGS84,
        height_on_ellipsoid=s.atmosphere.height_reference == "ellipsoid",
        omega_atmosphere_rad_s=OMEGA_EARTH_WGS84_rad_s if s.atmosphere.co_rotating else 0.0,
        atm_base_altitude_m=h0, atm_base_density_kg_m3=rho0, atm_scale_height_m=hs,
        atm_scale=scale,
        ballistic_m2_kg=(s.debris.drag_coefficient * drag_area_m2(s) / s.debris.mass_kg
                         if drag_on else 0.0),
        laser_gain_m_s2=station.laser_gain_m_s2,
        station_ecef_m=station.station_ecef_m,
        station_up_ecef=station.station_up_ecef,
        theta0_rad=float(rot.theta0_rad),
        omega_earth_rad_s=OMEGA_EARTH_GMST_rad_s,
        min_elevation_rad=station.min_elevation_rad,
        perigee_target_m=perigee_target_m(s),
    )


def engagement_policy(s: Scenario) -> EngagementPolicy:
    """A fresh firing policy from ``laser.*``; a laser without force (Cm I = 0, or a pulsed
    laser without energy or pulses) never engages."""
    la = s.laser
    if la.model == "pulsed":
        fires = la.pulse_energy_J * la.repetition_rate_Hz > 0
    else:
        fires = la.coupling_N_per_W * laser_intensity_W_m2(s) > 0
    per_pass = la.max_engagements_per_pass if fires else 0
    return EngagementPolicy(la.max_engagement_s, per_pass, la.engagement_gap_s)


def perigee_target_m(s: Scenario) -> float:
    """Perigee radius of the stop rule (m): a_WGS84 + ``stop.perigee_altitude_km``."""
    return R_EARTH_WGS84_m + s.stop.perigee_altitude_km * 1e3


@dataclass
class Roles:
    """The node roles of one scenario: a tracker and a laser controller per station."""

    trackers: dict
    lasers: dict
    drag: DragModel
    orbit_stepper: OrbitStepper

    @property
    def tracker(self) -> Tracker:
        """The tracker of a one-station scenario."""
        (only,) = self.trackers.values()
        return only

    @property
    def laser(self) -> LaserController:
        """The laser controller of a one-station scenario."""
        (only,) = self.lasers.values()
        return only


def make_tracker(s: Scenario, model: fast.ForceModel | None = None) -> Tracker:
    """The tracker role of a one-station scenario (or view): its station and epsilon."""
    return Tracker(model or force_model(s), math.radians(s.laser.min_elevation_deg))


def check_reference_supported(s: Scenario, what: str) -> None:
    """Refuse, in one line, a pulsed laser where the compiled integrator runs (``what`` names
    the mode): its kernels hold the intensity model's constant force gain only."""
    for view in s.station_views():
        if view.laser.model == "pulsed":
            where = f" at station {view.station.name}" if s.is_network else ""
            raise ScenarioError(
                f"laser.model = 'pulsed'{where}; {what} integrates the laser in compiled code "
                "with the intensity model only: use simulate or run (they step the pulsed "
                "laser), or laser.model intensity")


def pulsed_laser(s: Scenario) -> PulsedLaser:
    """The pulsed laser of a one-station scenario (or view) against its target."""
    la, d = s.laser, s.debris
    mat = ablation.material(d.material)
    return PulsedLaser(
        pulse_energy_J=la.pulse_energy_J, repetition_rate_Hz=la.repetition_rate_Hz,
        wavelength_m=la.wavelength_m, aperture_m=la.aperture_m,
        beam_quality_M2=la.beam_quality_M2, zenith_transmission=la.zenith_transmission,
        pointing_jitter_rad=la.pointing_jitter_rad, fried_parameter_m=la.fried_parameter_m,
        regime=ablation.aluminium_regime(la.wavelength_m, la.pulse_duration_s),
        target_area_m2=target_area_m2(s), residual_heat_fraction=mat.residual_heat_fraction)


def target_area_m2(s: Scenario) -> float:
    """The debris' mean projected area (m^2): what a beam intercepts of it."""
    d = s.debris
    return float(mean_projected_area_m2(d.shape, radius_m=d.radius_m, side_m=d.side_m,
                                        plate_area_m2=d.plate_area_m2))


def radiating_area_m2(s: Scenario) -> float:
    """The debris' whole surface (m^2), for radiative cooling."""
    d = s.debris
    if d.shape == "sphere":
        return 4.0 * math.pi * d.radius_m ** 2
    if d.shape == "cube":
        return 6.0 * d.side_m ** 2
    return 2.0 * d.plate_area_m2


def target_heat(s: Scenario) -> TargetHeat | None:
    """A fresh thermal model of the target (at the ambient temperature) if any station's laser
    is pulsed; None for the intensity model (which has no heating)."""
    if not any(v.laser.model == "pulsed" for v in s.station_views()):
        return None
    d = s.debris
    mat = ablation.material(d.material)
    return TargetHeat(d.mass_kg, mat.specific_heat_J_kg_K, mat.emissivity, radiating_area_m2(s),
                      mat.melting_temperature_K)


def make_laser(s: Scenario) -> LaserController | PulsedLaserController:
    """The laser-controller role of a one-station scenario (or view), fresh firing policy:
    ``laser.model`` intensity (Cm I G k) or pulsed (from the hardware)."""
    if s.laser.model == "pulsed":
        return PulsedLaserController(
            engagement_policy(s), pulsed_laser(s), area_matrix_m2(s), target_heat(s),
            np.asarray(site(s).up_ecef, float), earth_rotation(s), s.integrator.fine_step_s)
    return LaserController(engagement_policy(s), s.laser.coupling_N_per_W,
                           laser_intensity_W_m2(s), area_matrix_m2(s))


def make_drag(s: Scenario, model: fast.ForceModel | None = None) -> DragModel | MsisDragModel:
    """The drag-model role: the compiled table models, or NRLMSIS 2.1 (``nrlmsis``) with the
    constant activity or the space-weather file's values for each UTC day."""
    at = s.atmosphere
    if at.model == "nrlmsis":
        weather = (None if at.space_weather_file is None
                   else read_space_weather_csv(at.space_weather_file))
        return MsisDragModel(earth_rotation(s), julian_date_from_iso(s.orbit.epoch_utc),
                             s.debris.drag_coefficient, drag_area_m2(s), s.debris.mass_kg,
                             at.f107_sfu, at.f107a_sfu, at.ap,
                             OMEGA_EARTH_WGS84_rad_s if at.co_rotating else 0.0,
                             space_weather=weather)
    return DragModel(model or force_model(s), s.debris.mass_kg)


def station_models(s: Scenario) -> list[fast.ForceModel]:
    """One force model per station (its site, epsilon and laser gain), in network order."""
    return [force_model(view) for view in s.station_views()]


def make_orbit_stepper(s: Scenario, models: list | None = None) -> OrbitStepper:
    """The orbit's stepper (the time master's dynamics) with its step policy over every
    station."""
    models = models or station_models(s)
    it = s.integrator
    timers, pulsed = [], []
    for view, model in zip(s.station_views(), models):
        pol = engagement_policy(view)
        timers.append((round(pol.max_engagement_s * NS_PER_S),
                       round(pol.engagement_gap_s * NS_PER_S), pol.max_engagements_per_pass))
        # A pulsed laser's threshold and thermal limit: events of the step policy, from the
        # same objects as its controller's (make_laser).
        pulsed.append(PulsedLimits(pulsed_laser(view), np.asarray(site(view).up_ecef, float),
                                   earth_rotation(view), model, target_heat(view),
                                   view.integrator.fine_step_s)
                      if view.laser.model == "pulsed" else None)
    policy = StepPolicy(models, round(it.step_s * NS_PER_S), round(it.fine_step_s * NS_PER_S),
                        policy=it.policy, max_ns=round(it.max_step_s * NS_PER_S),
                        drag_rtol=it.drag_rtol, timers=timers, pulsed=pulsed)
    # The hold of the events policy: each station's geometry with the target's G / m as gain.
    gains = [area_matrix_m2(view) / s.debris.mass_kg for view in s.station_views()]
    hold = fast.StationNetwork(tuple(
        m.at_station(dataclasses.replace(m.station, laser_gain_m_s2=g))
        for m, g in zip(models, gains)))
    return OrbitStepper(models[0], s.debris.mass_kg, models[0].perigee_target_m, policy,
                      hold_network=hold.packed, gain_m2_kg=gains)


def build_roles(s: Scenario) -> Roles:
    """Every station's tracker and laser controller, the drag model and the orbit stepper."""
    views, models = s.station_views(), station_models(s)
    return Roles(trackers={v.station.name: make_tracker(v, m) for v, m in zip(views, models)},
                 lasers={v.station.name: make_laser(v) for v in views},
                 drag=make_drag(s, models[0]), orbit_stepper=make_orbit_stepper(s, models))
