# The thesis's baseline (Karampudi 2019, Sec. 3-4; docs/thesis_model.md):
# a 0.1 kg sphere of radius 5 cm on a circular orbit of radius 6600 km (1 LU), Cm = 2 dyne/W,
# 50 W/cm^2 at the target, epsilon = 30 deg, 30 s engagements, a station at 60 N 30 E
# (theta = phi = 30 deg), de-orbited when the perigee reaches 120 km (6498 km radius).
# Every key, its unit and range: `laser-station schema`.
debris:
  shape: sphere
  mass_kg: 0.1
  radius_m: 0.05
  drag_coefficient: 2.2

orbit:
  epoch_utc: "2025-01-01T00:00:00Z"
  altitude_km: 221.863          # 6600 km - 6378.137 km
  inclination_deg: 65.0
  # RAAN and phase put the first pass nearly overhead the station about 10 minutes after the
  # epoch (test/unit/test_default_scenario.py checks it).
  raan_deg: 79.94
  true_anomaly_deg: 32.37       # circular: argument of latitude

station:
  name: thesis_station
  latitude_deg: 60.0
  longitude_deg: 30.0
  altitude_m: 0.0

laser:
  coupling_N_per_W: 2.0e-5      # 2 dyne/W
  intensity_from: direct
  intensity_W_m2: 5.0e5         # 50 W/cm^2
  min_elevation_deg: 30.0
  max_engagement_s: 30.0
  max_engagements_per_pass: 1

atmosphere:
  model: table                  # Vallado 2013 Table 8-4, scaled through the anchor below
  anchor_density_kg_m3: 1.66e-10
  anchor_altitude_km: 222.0
  co_rotating: true

gravity:
  j2: true

stop:
  perigee_altitude_km: 120.0
  max_duration_s: 432000.0      # 5 days

integrator:
  step_s: 10.0
  fine_step_s: 0.5
