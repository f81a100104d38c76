"""The pulsed laser per step: from the hardware and the geometry to the force and the heat.

One pulse train of a ground station at one slant range and elevation, with the formulas of
``beam.py`` (spot, transmission, fluence, interception) and ``ablation.py`` (Cm of the
fluence, impulse, residual heat), written out for scalars: the lockstep evaluates them at
every tracked step, the budget at any geometry, and both take them from here. The array
functions of those modules stay the documented, validated reference; the tests hold this
module equal to them.

- :class:`PulsedLaser`: the hardware, the coupling fit and the target's size;
  :meth:`PulsedLaser.at` gives the :class:`PulseFigures` of one geometry.
- :class:`TargetHeat`: the target's lumped temperature under a piecewise constant heating
  power, and the firing limit that keeps it below the melting point.

The impulse of a pulse is the thesis's ``F = Cm I G k`` (``laser.py``) for one pulse,
``J = Cm (E_int / A_proj) G k`` (:meth:`PulsedLaser.impulse_N_s`), and the pulse train's mean
force is ``f_rep J`` (:meth:`PulsedLaser.force_N`): the lockstep and the budget both take the
impulse from there. ``E_int / A_proj`` is the fluence the target intercepts spread over its
mean projected area; when the spot covers the target it is the fluence in the beam, so the
model reduces to the intensity model; when the target is larger than the spot the impulse is
capped at the whole pulse's. ``G k`` is not ``A_proj k``: each lit element recoils along its
normal, so a sphere takes ``(2/3) pi R^2`` along the beam, not ``pi R^2``, and a cube ``s^2``,
not ``1.5 s^2``. Sources and every equation: ``docs/laser_model.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from laser_station.physics.ablation import AblationRegime, STEFAN_BOLTZMANN_W_m2_K4
from laser_station.physics.beam import (
    A_PHIPPS_LODR,
    GAUSSIAN_1E2_DIAMETER_PER_FWHM,
    KASTEN_YOUNG_1989,
    SEEING_FWHM_PER_LAMBDA_OVER_R0,
)
from laser_station.physics.laser import laser_force_N

#: The target's temperature without the laser (K): its start, and the radiative sink that keeps
#: it there (sunlight and the Earth's infrared absorbed, averaged over an orbit; a LEO
#: aluminium fragment sits at about 250-320 K). An assumption, stated in docs/laser_model.md.
AMBIENT_TEMPERATURE_K = 300.0
#: Reference wavelength of ``laser.fried_parameter_m`` (m): 500 nm, as astronomers quote r0.
FRIED_REFERENCE_WAVELENGTH_m = 5.0e-7


class PulseFigures(NamedTuple):
    """One pulse at one geometry (SI).

    Attributes
    ----------
    spot_diameter_m : float, m
        Spot on the target: diffraction, jitter and turbulence in quadrature.
    transmission : float
        One-way, by air mass.
    fluence_J_m2 : float, J/m^2
        Top-hat fluence on the target.
    intercepted_energy_J : float, J
        The part of the pulse the target's mean projected area takes.
    coupling_N_s_J : float, N s/J (= N/W)
        Cm at that fluence (0 below threshold).
    heat_per_pulse_J : float, J
        eta_res E_int, the heat the pulse leaves in the target.

    Notes
    -----
    No impulse here: it needs the target's area matrix and the beam's direction
    (:meth:`PulsedLaser.impulse_N_s`). ``Cm E_int`` would be the impulse of a flat target at
    normal incidence, not of a sphere or a cube.
    """

    spot_diameter_m: float
    transmission: float
    fluence_J_m2: float
    intercepted_energy_J: float
    coupling_N_s_J: float
    heat_per_pulse_J: float


@dataclass(frozen=True)
class PulsedLaser:
    """A ground station's pulsed laser against one target (``laser.model: pulsed``).

    Parameters
    ----------
    pulse_energy_J : float, J
    repetition_rate_Hz : float, Hz
    wavelength_m : float, m
    aperture_m : float, m
        Effective transmitter diameter D_eff.
    beam_quality_M2 : float
    zenith_transmission : float
        One-way, at the wavelength (0, 1].
    pointing_jitter_rad : float, rad
        1 sigma per axis.
    fried_parameter_m : float or None, m
        r0 at 500 nm at the zenith; None: no turbulence term.
    regime : AblationRegime
        The target material's coupling fit at this wavelength and pulse duration.
    target_area_m2 : float, m^2
        The target's mean projected area (what a beam intercepts of it).
    residual_heat_fraction : float
        eta_res of the material.
    """

    pulse_energy_J: float
    repetition_rate_Hz: float
    wavelength_m: float
    aperture_m: float
    beam_quality_M2: float
    zenith_transmission: float
    pointing_jitter_rad: float
    fried_parameter_m: float | None
    regime: AblationRegime
    target_area_m2: float
    residual_heat_fraction: float

    def at(self, range_m: float, elevation_rad: float) -> PulseFigures:
        """The pulse at slant range ``range_m`` (m) and elevation ``elevation_rad`` (rad).

        The formulas of :func:`beam.spot_diameter_m` (a = 1.7), :func:`beam.transmission`
        (Kasten & Young 1989 air mass), :func:`beam.fluence_J_m2` and
        :func:`beam.intercepted_energy_J` (top hat), :func:`ablation.coupling_coefficient_N_s_J`
        and :func:`ablation.heat_per_pulse_J`, for scalars.
        """
        lam, z = self.wavelength_m, range_m
        d_diff = A_PHIPPS_LODR * self.beam_quality_M2 * lam * z / self.aperture_m
        d_jit = 4.0 * z * self.pointing_jitter_rad
        d2 = d_diff * d_diff + d_jit * d_jit
        if self.fried_parameter_m is not None:
            zenith = 0.5 * math.pi - elevation_rad
            r0 = (self.fried_parameter_m * (lam / FRIED_REFERENCE_WAVELENGTH_m) ** 1.2
                  * math.cos(zenith) ** 0.6)
            d_turb = GAUSSIAN_1E2_DIAMETER_PER_FWHM * SEEING_FWHM_PER_LAMBDA_OVER_R0 * lam * z / r0
            d2 += d_turb * d_turb
        spot = math.sqrt(d2)
        a, b, c = KASTEN_YOUNG_1989
        air_mass = 1.0 / (math.sin(elevation_rad) + a * (math.degrees(elevation_rad) + b) ** (-c))
        trans = self.zenith_transmission ** air_mass
        spot_area = 0.25 * math.pi * spot * spot
        fluence = trans * self.pulse_energy_J / spot_area
        e_int = trans * self.pulse_energy_J * min(1.0, self.target_area_m2 / spot_area)
        return PulseFigures(spot, trans, fluence, e_int, self.coupling_N_s_J(fluence),
                            self.residual_heat_fraction * e_int)

    def coupling_N_s_J(self, fluence_J_m2: float) -> float:
        """Cm at a fluence (N s/J): the material's fit (:func:`coupling_N_s_J`). A subclass
        may put another published law here (``examples/phipps_laser``)."""
        return coupling_N_s_J(fluence_J_m2, self.regime)

    def impulse_N_s(self, figures: PulseFigures, G_m2, k_unit) -> np.ndarray:
        """The impulse one pulse gives the target, ``J = Cm (E_int / A_proj) G k``.

        The one conversion from fluence to momentum: the lockstep's force
        (:meth:`force_N`) and ``laser-station budget`` both come from here.

        Parameters
        ----------
        figures : PulseFigures
            The pulse at this geometry (:meth:`at`).
        G_m2 : (3, 3) array_like, m^2
            The target's area matrix, eci (``laser.area_matrix``).
        k_unit : (3,) array_like
            Unit line of sight, station to target, eci.

        Returns
        -------
        (3,) ndarray, N s, eci
            Along k for a sphere (``|J| = (2/3) pi R^2 Cm E_int / A_proj``) and a cube
            (``s^2 Cm E_int / A_proj``); along the plate's normal for a plate.

        Notes
        -----
        Karampudi (2019) Eq. 3.4/3.5 with the area matrix of Liedahl et al. (2013), for one
        pulse: ``F = Cm I G k`` is linear in I, so the pulse's fluence in its place gives the
        pulse's impulse (Cm in N s/J). ``E_int / A_proj`` is the beam's fluence while the spot
        covers the target; Cm is the one of the beam's fluence on every lit element (the
        lower fluence an oblique element receives does not change its Cm here).
        """
        return laser_force_N(figures.coupling_N_s_J,
                             figures.intercepted_energy_J / self.target_area_m2, G_m2, k_unit)

    def force_N(self, figures: PulseFigures, G_m2, k_unit) -> np.ndarray:
        """The pulse train's mean force ``F = f_rep J`` (N, (3,) eci; ``ablation.mean_force_N``)
        with J of :meth:`impulse_N_s` (same arguments)."""
        return self.repetition_rate_Hz * self.impulse_N_s(figures, G_m2, k_unit)

    def heating_power_W(self, figures: PulseFigures) -> float:
        """Mean heating power of the pulse train, ``f_rep eta_res E_int`` (W)."""
        return self.repetition_rate_Hz * figures.heat_per_pulse_J


def coupling_N_s_J(fluence_J_m2: float, regime: AblationRegime) -> float:
    """:func:`ablation.coupling_coefficient_N_s_J` for one fluence (N s/J): zero below the
    threshold, the logarithmic rise to ``Cm_opt`` at the optimum, the plasma fall beyond."""
    th, opt = regime.threshold_fluence_J_m2, regime.optimum_fluence_J_m2
    if fluence_J_m2 < th:
        return 0.0
    if fluence_J_m2 < opt:
        return regime.coupling_opt_N_s_J * math.log(fluence_J_m2 / th) / math.log(opt / th)
    return regime.coupling_opt_N_s_J * (opt / fluence_J_m2) ** regime.plasma_exponent


class TargetHeat:
    """The target's lumped temperature under a heating power held over each step.

    ``m c dT/dt = P - eps sigma A_rad (T^4 - T_amb^4)`` (``ablation.heating_rate_K_s``), with
    the ambient temperature as both start and radiative sink, integrated by classical
    Runge-Kutta in substeps short against the thermal time (the tests hold it to the closed
    form ``ablation.temperature_after_K``). The lockstep's laser controller and its ledger
    advance the same object, so they report the same temperatures.

    Parameters
    ----------
    mass_kg : float, kg
    specific_heat_J_kg_K : float, J/(kg K)
    emissivity : float
    radiating_area_m2 : float, m^2
        The whole surface (a sphere: 4 pi R^2).
    limit_temperature_K : float, K
        Not to be reached: the material's melting point.
    ambient_K : float, K
    """

    #: Largest substep as a fraction of the local thermal time (radiative and heating).
    SUBSTEP_FRACTION = 0.02

    def __init__(self, mass_kg: float, specific_heat_J_kg_K: float, emissivity: float,
                 radiating_area_m2: float, limit_temperature_K: float,
                 ambient_K: float = AMBIENT_TEMPERATURE_K):
        self.heat_capacity_J_K = float(mass_kg) * float(specific_heat_J_kg_K)
        self.g_W_K4 = float(emissivity) * STEFAN_BOLTZMANN_W_m2_K4 * float(radiating_area_m2)
        self.limit_temperature_K = float(limit_temperature_K)
        self.ambient_K = float(ambient_K)
        self.temperature_K = self.ambient_K
        self.peak_temperature_K = self.ambient_K

    def rate_K_s(self, temperature_K: float, power_W: float) -> float:
        """dT/dt (K/s) at ``temperature_K`` under ``power_W``."""
        ta = self.ambient_K
        return (power_W - self.g_W_K4 * (temperature_K ** 4 - ta ** 4)) / self.heat_capacity_J_K

    def allows(self, power_W: float, duration_s: float) -> bool:
        """Firing ``power_W`` for ``duration_s`` keeps the target below the limit.

        ``T + max(dT/dt, 0) duration`` bounds the temperature at the end from above (dT/dt
        falls as T rises under a constant power), so a step this bound allows cannot melt
        the target.
        """
        t = self.temperature_K
        return t + max(self.rate_K_s(t, power_W), 0.0) * duration_s < self.limit_temperature_K

    def advance(self, dt_s: float, power_W: float) -> float:
        """Hold ``power_W`` for ``dt_s``: the temperature at the end (K), also kept."""
        t = self.temperature_K
        if dt_s <= 0.0 or (power_W == 0.0 and t == self.ambient_K):
            return t
        c = self.heat_capacity_J_K
        rate = abs(self.rate_K_s(t, power_W))
        t_hi = t + rate * dt_s
        inv_time = max(4.0 * self.g_W_K4 * t_hi ** 3 / c, rate / t)
        n = max(1, math.ceil(dt_s * inv_time / self.SUBSTEP_FRACTION))
        h = dt_s / n
        f = self.rate_K_s
        for _ in range(n):
            k1 = f(t, power_W)
            k2 = f(t + 0.5 * h * k1, power_W)
            k3 = f(t + 0.5 * h * k2, power_W)
            k4 = f(t + h * k3, power_W)
            t += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
        if power_W == 0.0 and t < self.ambient_K:
            t = self.ambient_K  # cooling ends at the ambient (RK4 must not undershoot it)
        self.temperature_K = t
        self.peak_temperature_K = max(self.peak_temperature_K, t)
        return t
