# The DLR Stuttgart ground-based laser station of
#   S. Scharring and J. Kaestel, "Can the Orbital Debris Disease Be Cured Using Lasers?",
#   Aerospace 10(7) (2023) 633, doi:10.3390/aerospace10070633 (preprint: preprints.org
#   202305.1802). German Aerospace Center (DLR), Institute of Technical Physics, Stuttgart.
#
# PROVENANCE. Only the abstract and the start of the introduction could be read here (the
# search corpus holds no more of the paper). Tags as in phipps2012_lodr.yaml:
#   [verified]   read in the source (abstract / introduction);
#   [secondhand] taken from a third-party text (named in docs/literature.md) that says it
#                follows the DLR design; not read in the paper: UNVERIFIED;
#   [recalled]   from memory, not found in any text here: UNVERIFIED;
#   [chosen]     our choice, with the reason.
#
# From the source [verified] (abstract): a coherently coupled 100 kJ laser at 1030 nm with
# 5 ns pulses, fired in an optimised elevation range; the pulse frequency should stay below
# 10 Hz to prevent fragment meltdown; 10-40 cm fragments need about 100 to 400 station passes
# with head-on irradiation; objects over 2 m far more than 1000; small networks of globally
# distributed sites. (Introduction:) crowding at the altitudes around the sun-synchronous orbit.
# Secondhand [UNVERIFIED]: a 4.0 m transmitter, M^2 = 1.2, 70 % atmospheric transmission.
#
# Chosen by us (not tuned to any published result):
#   - repetition rate 10 Hz: the abstract's upper bound, so that our melt limit is tested at it;
#   - orbit: 800 km circular, 98.6 deg (sun-synchronous: the crowded band the introduction
#     names); RAAN and phase 0;
#   - station: Potsdam, the German ILRS laser-ranging site of config/examples/network.yaml
#     (the paper's sites are not known here);
#   - epsilon 30 deg (their "optimised elevation angle range" was not read); one engagement of
#     at most 300 s per pass, i.e. the whole approach (the engine fires only while the debris
#     approaches the station, our stand-in for their head-on irradiation);
#   - pointing jitter 0 and no turbulence blur (their beam-propagation model was not read);
#   - debris: an aluminium sphere of 20 cm diameter (middle of their 10-40 cm), mass from the
#     same mu = 10 kg/m^2 areal density as phipps2012_lodr.yaml (m = mu pi R^2 = 0.314 kg; a
#     solid Al sphere of that size is 11.3 kg; docs/literature.md has both). Their fragment
#     shapes and masses were not read;
#   - de-orbited at a 200 km perigee; bare Vallado table.
#
# Run: laser-station budget config/literature/scharring2023_dlr.yaml
#      laser-station budget config/literature/scharring2023_dlr.yaml --range-km 1000 --elevation-deg 90
# De-orbit: laser-station simulate config/literature/scharring2023_dlr.yaml   (the stepping
#      engine and the graph step the pulsed laser; measured 2026-12-22: 4 engagements, the
#      perigee at 200 km after 29.6 h, peak 920 K; docs/literature.md)
debris:
  shape: sphere                # [chosen] the source's shapes not read; a sphere has no attitude
  radius_m: 0.1                 # [chosen] 20 cm diameter, inside the [verified] 10-40 cm
  mass_kg: 0.314159             # [chosen] mu = 10 kg/m^2 times pi R^2 (as the LODR file)
  material: aluminium           # [chosen]

orbit:
  epoch_utc: "2025-01-01T00:00:00Z"   # [chosen]
  altitude_km: 800.0            # [chosen] near the [verified] crowded sun-synchronous band
  inclination_deg: 98.6         # [chosen] sun-synchronous at 800 km
  raan_deg: 0.0                 # [chosen]
  true_anomaly_deg: 0.0         # [chosen]

station:
  name: potsdam                 # [chosen] ILRS site of config/examples/network.yaml
  latitude_deg: 52.38           # [chosen] ILRS coordinates, rounded (network.yaml)
  longitude_deg: 13.07          # [chosen]
  altitude_m: 148.0             # [chosen]

laser:
  model: pulsed                 # [verified] pulsed, ground-based
  pulse_energy_J: 1.0e5         # [verified] 100 kJ
  repetition_rate_Hz: 10.0      # [verified] the abstract's upper bound ("less than 10 Hz")
  pulse_duration_s: 5.0e-9      # [verified] 5 ns
  wavelength_m: 1.03e-6         # [verified] 1030 nm
  aperture_m: 4.0               # [secondhand] 4.0 m transmitter
  beam_quality_M2: 1.2          # [secondhand] M^2 = 1.2 ("coherently coupled" is [verified])
  zenith_transmission: 0.7      # [secondhand] 70 % (not stated there as the zenith value)
  pointing_jitter_rad: 0.0      # [chosen] their jitter not read
  fried_parameter_m: null       # [chosen] no turbulence blur; their model not read
  min_elevation_deg: 30.0       # [chosen] their elevation range not read
  max_engagement_s: 300.0       # [chosen] the whole approach half of a pass
  max_engagements_per_pass: 1   # [chosen]

atmosphere:
  model: table
  anchor_density_kg_m3: null    # [chosen] the bare Vallado 2013 table

stop:
  perigee_altitude_km: 200.0    # [chosen]
  max_duration_s: 864000.0      # [chosen] 10 days
