# LODR: the ground-based laser orbital debris removal station of
#   C. R. Phipps, K. L. Baker, S. B. Libby, D. A. Liedahl, S. S. Olivier, L. D. Pleasance,
#   A. Rubenchik, J. E. Trebes, E. V. George, B. Marcovici, J. P. Reilly, M. T. Valley,
#   "Removing orbital debris with lasers", Advances in Space Research 49 (2012) 1283-1300,
#   doi:10.1016/j.asr.2012.02.003 (preprint arXiv:1110.3835).
#
# PROVENANCE. The paper's body (its equations and parameter tables) could NOT be read here:
# the search corpus holds its abstract, keywords and first page only. Every tag below says how
# far a value can be trusted (docs/literature.md has the queries and excerpts):
#   [verified]   read in the source itself (abstract, keywords or first page);
#   [secondhand] attributed to Phipps et al. 2012 by a third-party text (named in
#                docs/literature.md), not read in the paper: UNVERIFIED;
#   [recalled]   from memory of the literature, not found in any text here: UNVERIFIED;
#   [chosen]     our choice, with the reason; not from the source.
#
# From the source [verified]: a ground-based, high-power, repetitively pulsed, multi-kilojoule
# laser; debris larger than about 1 cm in the 400-2000 km band; adaptive optics and phase
# conjugation (keywords) -> laser.fried_parameter_m: null (turbulence corrected).
# Secondhand [UNVERIFIED]: 1.06 um, 5 ns, a 13 m adaptive-optics beam director, 7.3 kJ per
# pulse, phi_opt = 53 kJ/m^2 for 5 ns on Al (their Eq. 3), Cm = 75 N/MW (their Fig. 3),
# eta_c = 0.3, areal density mu = 10 kg/m^2, about 1000 pulses per pass. These same secondhand
# numbers do not close under the paper's own link equation (Eq. 1): 7.3 kJ through 13 m at
# 1000 km gives 12.1 J/cm^2 x T, i.e. 53 kJ/m^2 only with T = 0.44 (docs/literature.md).
#
# Chosen by us (not tuned to any published result):
#   - orbit: 800 km circular, 98.6 deg (sun-synchronous), inside the paper's 400-2000 km band
#     and in the most crowded shell; RAAN and phase 0 (any: the first pass over the station
#     comes within the first day);
#   - station: the Uhuru site on Kilimanjaro, the equatorial high-altitude site the ORION study
#     (Phipps et al. 1996, Laser and Particle Beams 14, 1-44: abstract, verified) proposed to cut
#     turbulence and absorption; LODR's own site is not known here. Coordinates recalled;
#   - epsilon 30 deg (the thesis's value; the paper's is not known here);
#   - one engagement per pass of at most 100 s: with 10 Hz that is the ~1000 pulses per pass
#     attributed (secondhand) to the paper; the engine fires only while the debris approaches;
#   - repetition rate 10 Hz: the project's LODR-like default (recalled as LODR's order);
#   - zenith transmission 0.8: the project's default; the paper's T_eff was not read;
#   - pointing jitter 0: the paper's link equation (Eq. 1, as used in docs/laser_model.md)
#     has no jitter term; docs/literature.md shows the 0.1 urad case beside it;
#   - debris: an aluminium sphere of 5 cm diameter (middle of 1-10 cm) with the secondhand
#     areal density mu = 10 kg/m^2, m = mu pi R^2 = 19.6 g (a hollow shell: a solid Al sphere
#     of that size is 177 g; docs/literature.md has both);
#   - de-orbited at a 200 km perigee (re-entry within days there); bare Vallado table (the
#     thesis's density anchor at 222 km is the thesis's, not this study's).
#
# Run: laser-station budget config/literature/phipps2012_lodr.yaml
#      laser-station budget config/literature/phipps2012_lodr.yaml --range-km 1000 --elevation-deg 90
# De-orbit: laser-station simulate config/literature/phipps2012_lodr.yaml   (the stepping
#      engine and the graph step the pulsed laser; measured 2026-12-22: 4 engagements, the
#      perigee at 200 km after 50.9 h, peak 927 K; docs/literature.md)
debris:
  shape: sphere                # [chosen] the source's shapes not read; a sphere has no attitude
  radius_m: 0.025               # [chosen] 5 cm diameter
  mass_kg: 0.019635             # [secondhand] mu = 10 kg/m^2 times pi R^2
  material: aluminium           # [chosen] the one material the ablation fit knows

orbit:
  epoch_utc: "2025-01-01T00:00:00Z"   # [chosen]
  altitude_km: 800.0            # [chosen] inside the [verified] 400-2000 km band
  inclination_deg: 98.6         # [chosen] sun-synchronous at 800 km
  raan_deg: 0.0                 # [chosen]
  true_anomaly_deg: 0.0         # [chosen]

station:
  name: uhuru                   # [chosen] ORION's proposed site type (Phipps et al. 1996)
  latitude_deg: -3.0758         # [recalled] Uhuru peak, Kilimanjaro
  longitude_deg: 37.3533        # [recalled]
  altitude_m: 5895.0            # [recalled]

laser:
  model: pulsed                 # [verified] repetitively pulsed, ground-based
  pulse_energy_J: 7300.0        # [secondhand] 7.3 kJ ("multi-kilojoule" is [verified])
  repetition_rate_Hz: 10.0      # [chosen] project default; LODR's own value not read
  pulse_duration_s: 5.0e-9      # [secondhand] 5 ns
  wavelength_m: 1.06e-6         # [secondhand] 1.06 um (Nd)
  aperture_m: 13.0              # [secondhand] 13 m adaptive-optics beam director
  beam_quality_M2: 2.0          # [recalled] M^2 = 2 in Phipps's link equation
  zenith_transmission: 0.8      # [chosen] project default; the paper's T_eff not read
  pointing_jitter_rad: 0.0      # [chosen] Eq. 1 has no jitter term
  fried_parameter_m: null       # [verified] adaptive optics (keywords): no residual blur
  min_elevation_deg: 30.0       # [chosen] the thesis's epsilon
  max_engagement_s: 100.0       # [chosen] 10 Hz x 100 s = the [secondhand] ~1000 pulses/pass
  max_engagements_per_pass: 1   # [chosen]

atmosphere:
  model: table
  anchor_density_kg_m3: null    # [chosen] the bare Vallado 2013 table

stop:
  perigee_altitude_km: 200.0    # [chosen]
  max_duration_s: 864000.0      # [chosen] 10 days
