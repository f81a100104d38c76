"""Worked link budget of a LODR-like ground station, computed by physics.beam and physics.ablation.

Run from the repository root:  .venv/bin/python scripts/laser_link_budget.py
Its output is pasted in docs/laser_model.md ("Worked link budget").

The station is the issue's LODR-like ground design (the shape of Phipps et al. 2012's ground
system): 1.064 um, 5 ns, 10 kJ pulses at 10 Hz, a 10 m director, M^2 = 2, a = 1.7. The numbers
that could not be checked against the paper (pulse energy, transmission, jitter) are marked
"assumed" in the output. The target is the thesis's: an aluminium sphere of 5 cm radius and
0.1 kg (Karampudi 2019, Sec. 3.3.3). The impulse of ``ablation`` is that of a disc of the
sphere's cross-section facing the beam (Cm E_int); the sphere itself takes 2/3 of it along
the beam (the area matrix, ``pulsed.PulsedLaser.impulse_N_s``: what ``laser-station budget``
and the lockstep apply), printed beside it for the top hat.
"""

import math

import numpy as np

from laser_station.physics import ablation, beam
from laser_station.physics.laser import area_matrix_sphere_m2
from laser_station.physics.pulsed import PulsedLaser

# The station (issue 10's LODR-like design; "assumed" where no source value was checked).
WAVELENGTH_M = 1.064e-6
PULSE_ENERGY_J = 1.0e4  # assumed: "~10 kJ per pulse", not checked against Phipps et al. 2012
REP_RATE_HZ = 10.0  # the DLR meltdown bound, Scharring & Kaestel 2023 ("less than 10 Hz")
APERTURE_M = 10.0
M2 = 2.0
T_ZENITH = 0.8  # assumed one-way zenith transmission of a good site at 1 um
JITTER_RAD = 1.0e-7  # assumed 0.1 urad per axis
R0_500NM_M = 0.1  # a median site's r0 at 500 nm, used only for the uncorrected line

# The target (Karampudi 2019's baseline sphere).
RADIUS_M = 0.05
MASS_KG = 0.1
T_START_K = 290.0
T_ENV_K = 0.0  # deep-space sink (the conservative side for melting is a warm sink; see docs)


def line(label, value, unit, note=""):
    print(f"  {label:44s} {value:>12.5g} {unit:8s} {note}")


def budget(range_m, elevation_rad, title, r0_500nm_m=None, jitter_rad=0.0):
    al = ablation.MATERIALS["aluminium"]
    regime = al.regime("1064nm_5ns")
    print(title)
    zenith = math.pi / 2 - elevation_rad
    r0 = (None if r0_500nm_m is None
          else beam.fried_parameter_m(r0_500nm_m, WAVELENGTH_M, 5e-7, zenith))
    d_diff = beam.diffraction_spot_diameter_m(WAVELENGTH_M, range_m, APERTURE_M, M2)
    d_s = beam.spot_diameter_m(WAVELENGTH_M, range_m, APERTURE_M, M2,
                               jitter_1sigma_rad=jitter_rad, r0_m=r0)
    am = beam.air_mass(elevation_rad)
    t = beam.transmission(T_ZENITH, elevation_rad)
    line("range z", range_m / 1e3, "km")
    line("elevation", math.degrees(elevation_rad), "deg")
    line("air mass (Kasten & Young 1989)", am, "")
    line("one-way transmission T", t, "", "T_zenith = 0.8 assumed")
    line("diffraction spot a M^2 lambda z / D", d_diff, "m")
    if jitter_rad:
        line("jitter term 4 z sigma", beam.jitter_spot_diameter_m(range_m, jitter_rad), "m",
             "sigma = 0.1 urad assumed")
    if r0 is not None:
        line("r0 at 1064 nm and this zenith angle", r0, "m", "0.1 m at 500 nm")
        line("turbulence term 1.70 x 0.98 lambda z / r0",
             beam.turbulence_spot_diameter_m(WAVELENGTH_M, range_m, r0), "m", "no AO")
    line("spot diameter d_s", d_s, "m")
    phi = beam.fluence_J_m2(PULSE_ENERGY_J, d_s, t)
    line("fluence, top hat 4 T E / (pi d_s^2)", phi / 1e4, "J/cm^2")
    line("fluence, Gaussian peak", beam.fluence_J_m2(PULSE_ENERGY_J, d_s, t, "gaussian") / 1e4,
         "J/cm^2")
    line("phi_th / phi_opt (Al, 1064 nm, 5 ns)", regime.threshold_fluence_J_m2 / 1e4, "J/cm^2",
         f"/ {regime.optimum_fluence_J_m2 / 1e4:.3g} J/cm^2")
    area = math.pi * RADIUS_M ** 2
    for profile in beam.PROFILES:
        e_int = beam.intercepted_energy_J(PULSE_ENERGY_J, d_s, area, t, profile)
        j = ablation.pulse_impulse_N_s(t * PULSE_ENERGY_J, d_s, area, regime, profile)
        cm_eff = j / e_int if e_int > 0 else 0.0
        q = ablation.heat_per_pulse_J(e_int, al.residual_heat_fraction)
        p_heat = REP_RATE_HZ * q
        print(f"  -- {profile} profile, disc facing the beam, the 5 cm sphere's section "
              f"(A = {area:.4g} m^2), {MASS_KG} kg")
        line("intercepted energy per pulse", e_int, "J")
        line("effective Cm = J / E_int", cm_eff * 1e6, "N/MW")
        line("impulse per pulse J", j * 1e3, "mN s")
        if profile == "top_hat":
            line("on the sphere, along the beam (as budget)",
                 sphere_impulse_N_s(range_m, elevation_rad, r0_500nm_m, jitter_rad) * 1e3,
                 "mN s", "(2/3) pi R^2, area matrix")
        line("delta-v per pulse J / m", ablation.delta_v_per_pulse_m_s(j, MASS_KG) * 1e3,
             "mm/s")
        line("mean force at 10 Hz", ablation.mean_force_N(REP_RATE_HZ, j), "N")
        line("heat per pulse eta_res E_int", q, "J", "eta_res = 0.2")
        line("equilibrium temperature, continuous firing",
             ablation.equilibrium_temperature_K(p_heat, al.emissivity, 4 * area, T_ENV_K), "K",
             "eps = 0.1")
        line("firing time to 933.47 K from 290 K",
             ablation.firing_time_limit_s(p_heat, MASS_KG, 4 * area, T_START_K, al, T_ENV_K),
             "s")
    print()


def sphere_impulse_N_s(range_m, elevation_rad, r0_500nm_m, jitter_rad):
    """|J| of one top-hat pulse on the sphere, the lockstep's and the budget's impulse."""
    al = ablation.MATERIALS["aluminium"]
    laser = PulsedLaser(PULSE_ENERGY_J, REP_RATE_HZ, WAVELENGTH_M, APERTURE_M, M2, T_ZENITH,
                        jitter_rad, r0_500nm_m, al.regime("1064nm_5ns"),
                        math.pi * RADIUS_M ** 2, al.residual_heat_fraction)
    k = np.array([0.0, 0.0, 1.0])  # the sphere's G is isotropic: any line of sight
    j = laser.impulse_N_s(laser.at(range_m, elevation_rad), area_matrix_sphere_m2(RADIUS_M), k)
    return float(np.linalg.norm(j))


def main():
    print("LODR-like ground station: 1.064 um, 5 ns, 10 kJ (assumed), 10 Hz, D = 10 m, "
          "M^2 = 2, a = 1.7\n")
    budget(1.0e6, math.pi / 2, "A. 1000 km overhead, diffraction only (AO-corrected, no jitter)")
    budget(1.0e6, math.pi / 2, "B. as A with 0.1 urad jitter", jitter_rad=JITTER_RAD)
    z = beam.slant_range_m(math.radians(30.0), 8.0e5)
    budget(z, math.radians(30.0), "C. 800 km altitude at 30 deg elevation, with jitter",
           jitter_rad=JITTER_RAD)
    budget(1.0e6, math.pi / 2, "D. as A but uncorrected turbulence, r0 = 0.1 m at 500 nm",
           r0_500nm_m=R0_500NM_M)
    # The energy this station would need to put Phipps's optimum on target at 1000 km, top hat.
    al = ablation.MATERIALS["aluminium"]
    d = beam.diffraction_spot_diameter_m(WAVELENGTH_M, 1.0e6, APERTURE_M, M2)
    e_opt = al.regime("1064nm_5ns").optimum_fluence_J_m2 * math.pi * d * d / 4 / T_ZENITH
    print(f"pulse energy for phi_opt at 1000 km overhead (top hat): {e_opt / 1e3:.4g} kJ")


if __name__ == "__main__":
    main()
