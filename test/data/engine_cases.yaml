# Engine verification cases: the stepping engine (integrator.policy events) against the
# reference mode (continuous DOP853 with located events, engine.simulate_reference), read by
# test/reference/test_accuracy_suite.py (the cases with suite: true) and bench/bench_accuracy.py
# (all of them), as python-sgp4 drives its checks from one official file.
#
# Each case: name; overrides (--set of config/default.yaml); suite (the test suite runs it);
# reference: the reference mode's figures (deorbited, deorbit_time_s or null, the final
# perigee altitude in km, engagements); tolerance: the rule a run of the stepping engine meets,
# against the reference: the same deorbited and engagements, and the de-orbit time within
# deorbit_rtol (relative) of the reference's or, without a de-orbit, the final perigee within
# perigee_atol_m (m); source: where the reference figures come from.
#
# reproduce: how closely the reference mode run afresh gives each case's reference figures
# (the test suite checks it): its de-orbit time within deorbit_rtol, or, without a de-orbit,
# its final perigee within perigee_atol_m. Measured: changing the debris mass by 1e-12
# (relative; last bits, as another CPU's libm would) moved the suite cases' reference de-orbit
# times by at most 1.5e-10 and their final perigees by at most 2.4e-7 m; the bounds are 600
# and 4000 times that.
#
# The overrides were drawn by bench/bench_accuracy.py's draw_cases (seed 11; case 0 the
# ill-conditioned one of issue 11: no J2, Cm = 5 dyne/W, where a step that could not land on
# the engagement's start cost 20 %). Written by bench/bench_accuracy.py --write-cases.
reproduce:
  deorbit_rtol: 1.0e-07
  perigee_atol_m: 0.001
cases:
- name: 'ill-conditioned: no J2, 5 dyne/W'
  overrides:
  - gravity.j2=false
  - laser.coupling_N_per_W=5e-5
  suite: true
  reference:
    deorbited: true
    deorbit_time_s: 771.5248725632476
    final_perigee_altitude_km: 120.00000241577253
    engagements: 1
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 1: 475 km, i 43 deg'
  overrides:
  - orbit.inclination_deg=43.100
  - orbit.raan_deg=216.539
  - orbit.true_anomaly_deg=10.328
  - station.latitude_deg=-27.314
  - station.longitude_deg=154.156
  - laser.min_elevation_deg=12.11
  - laser.coupling_N_per_W=1.662e-06
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=474.675
  suite: true
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 449.18020214085186
    engagements: 9
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 2: 480 km, i 58 deg'
  overrides:
  - orbit.inclination_deg=58.247
  - orbit.raan_deg=238.623
  - orbit.true_anomaly_deg=99.111
  - station.latitude_deg=-37.957
  - station.longitude_deg=103.694
  - laser.min_elevation_deg=30.11
  - laser.coupling_N_per_W=7.431e-06
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=480.126
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 422.01044086046517
    engagements: 5
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 3: 342 km, i 97 deg'
  overrides:
  - orbit.inclination_deg=96.798
  - orbit.raan_deg=199.343
  - orbit.true_anomaly_deg=174.105
  - station.latitude_deg=-21.974
  - station.longitude_deg=32.974
  - laser.min_elevation_deg=17.06
  - laser.coupling_N_per_W=2.311e-05
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=6770.166
  - orbit.eccentricity=0.0145
  - orbit.arg_perigee_deg=99.77
  suite: true
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 220.59322592447324
    engagements: 2
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 4: 653 km, i 40 deg'
  overrides:
  - orbit.inclination_deg=40.236
  - orbit.raan_deg=154.782
  - orbit.true_anomaly_deg=53.169
  - station.latitude_deg=12.556
  - station.longitude_deg=-107.202
  - laser.min_elevation_deg=37.04
  - laser.coupling_N_per_W=2.340e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=7081.312
  - orbit.eccentricity=0.0110
  - orbit.arg_perigee_deg=168.81
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 618.4619491396704
    engagements: 3
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 5: 564 km, i 92 deg'
  overrides:
  - orbit.inclination_deg=92.086
  - orbit.raan_deg=122.155
  - orbit.true_anomaly_deg=6.076
  - station.latitude_deg=-53.831
  - station.longitude_deg=178.717
  - laser.min_elevation_deg=23.79
  - laser.coupling_N_per_W=1.495e-05
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=6991.949
  - orbit.eccentricity=0.0255
  - orbit.arg_perigee_deg=211.64
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 378.9355642138245
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 6: 393 km, i 54 deg'
  overrides:
  - orbit.inclination_deg=54.449
  - orbit.raan_deg=32.125
  - orbit.true_anomaly_deg=62.161
  - station.latitude_deg=-46.594
  - station.longitude_deg=122.085
  - laser.min_elevation_deg=23.99
  - laser.coupling_N_per_W=1.645e-06
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=6820.956
  - orbit.eccentricity=0.0028
  - orbit.arg_perigee_deg=215.42
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 411.58300769839065
    engagements: 7
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 7: 262 km, i 91 deg'
  overrides:
  - orbit.inclination_deg=91.433
  - orbit.raan_deg=289.849
  - orbit.true_anomaly_deg=68.461
  - station.latitude_deg=-64.900
  - station.longitude_deg=-173.534
  - laser.min_elevation_deg=18.79
  - laser.coupling_N_per_W=1.722e-05
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=262.125
  suite: true
  reference:
    deorbited: true
    deorbit_time_s: 60766.24576226054
    final_perigee_altitude_km: 119.99999953311496
    engagements: 3
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 8: 392 km, i 49 deg'
  overrides:
  - orbit.inclination_deg=48.684
  - orbit.raan_deg=92.931
  - orbit.true_anomaly_deg=352.188
  - station.latitude_deg=38.646
  - station.longitude_deg=-57.353
  - laser.min_elevation_deg=23.08
  - laser.coupling_N_per_W=3.422e-06
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=6819.969
  - orbit.eccentricity=0.0030
  - orbit.arg_perigee_deg=145.45
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 408.42447671483734
    engagements: 6
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 9: 630 km, i 50 deg'
  overrides:
  - orbit.inclination_deg=50.441
  - orbit.raan_deg=267.051
  - orbit.true_anomaly_deg=196.486
  - station.latitude_deg=14.661
  - station.longitude_deg=69.220
  - laser.min_elevation_deg=33.43
  - laser.coupling_N_per_W=3.774e-05
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=630.351
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 460.9337722416315
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 10: 449 km, i 44 deg'
  overrides:
  - orbit.inclination_deg=44.048
  - orbit.raan_deg=283.063
  - orbit.true_anomaly_deg=322.091
  - station.latitude_deg=20.553
  - station.longitude_deg=-167.253
  - laser.min_elevation_deg=20.78
  - laser.coupling_N_per_W=1.893e-06
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=6877.546
  - orbit.eccentricity=0.0081
  - orbit.arg_perigee_deg=128.60
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 438.818351297454
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 11: 642 km, i 39 deg'
  overrides:
  - orbit.inclination_deg=38.836
  - orbit.raan_deg=229.090
  - orbit.true_anomaly_deg=57.509
  - station.latitude_deg=-0.121
  - station.longitude_deg=-151.679
  - laser.min_elevation_deg=28.33
  - laser.coupling_N_per_W=2.476e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=7069.810
  - orbit.eccentricity=0.0171
  - orbit.arg_perigee_deg=229.31
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 573.4676697756955
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 12: 540 km, i 55 deg'
  overrides:
  - orbit.inclination_deg=55.462
  - orbit.raan_deg=126.744
  - orbit.true_anomaly_deg=47.037
  - station.latitude_deg=-18.448
  - station.longitude_deg=-37.703
  - laser.min_elevation_deg=37.38
  - laser.coupling_N_per_W=1.573e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=539.554
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 527.0422246159212
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 13: 658 km, i 96 deg'
  overrides:
  - orbit.inclination_deg=95.694
  - orbit.raan_deg=252.088
  - orbit.true_anomaly_deg=24.030
  - station.latitude_deg=46.497
  - station.longitude_deg=66.015
  - laser.min_elevation_deg=14.32
  - laser.coupling_N_per_W=6.172e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=658.265
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 580.6761759155737
    engagements: 7
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 14: 612 km, i 80 deg'
  overrides:
  - orbit.inclination_deg=80.274
  - orbit.raan_deg=273.750
  - orbit.true_anomaly_deg=96.213
  - station.latitude_deg=41.866
  - station.longitude_deg=-90.299
  - laser.min_elevation_deg=14.14
  - laser.coupling_N_per_W=4.610e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=null
  - orbit.semi_major_axis_km=7040.220
  - orbit.eccentricity=0.0186
  - orbit.arg_perigee_deg=216.90
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 482.8297958750315
    engagements: 7
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 15: 530 km, i 50 deg'
  overrides:
  - orbit.inclination_deg=50.109
  - orbit.raan_deg=128.611
  - orbit.true_anomaly_deg=264.488
  - station.latitude_deg=-18.903
  - station.longitude_deg=107.566
  - laser.min_elevation_deg=22.45
  - laser.coupling_N_per_W=8.720e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=530.155
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 487.8135403824476
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 16: 691 km, i 51 deg'
  overrides:
  - orbit.inclination_deg=51.230
  - orbit.raan_deg=34.580
  - orbit.true_anomaly_deg=116.973
  - station.latitude_deg=4.529
  - station.longitude_deg=-169.668
  - laser.min_elevation_deg=14.65
  - laser.coupling_N_per_W=2.284e-05
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=690.722
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 526.9725920924293
    engagements: 6
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 17: 590 km, i 92 deg'
  overrides:
  - orbit.inclination_deg=91.813
  - orbit.raan_deg=107.562
  - orbit.true_anomaly_deg=232.152
  - station.latitude_deg=-25.385
  - station.longitude_deg=89.944
  - laser.min_elevation_deg=21.54
  - laser.coupling_N_per_W=1.822e-06
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=589.986
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 577.7421891161138
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 18: 502 km, i 82 deg'
  overrides:
  - orbit.inclination_deg=81.915
  - orbit.raan_deg=281.859
  - orbit.true_anomaly_deg=161.234
  - station.latitude_deg=9.701
  - station.longitude_deg=-157.477
  - laser.min_elevation_deg=26.65
  - laser.coupling_N_per_W=2.426e-05
  - gravity.j2=false
  - stop.max_duration_s=172800
  - orbit.altitude_km=501.819
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 412.5152464552261
    engagements: 3
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
- name: 'case 19: 647 km, i 66 deg'
  overrides:
  - orbit.inclination_deg=66.254
  - orbit.raan_deg=38.989
  - orbit.true_anomaly_deg=315.252
  - station.latitude_deg=-15.352
  - station.longitude_deg=-147.253
  - laser.min_elevation_deg=28.58
  - laser.coupling_N_per_W=5.934e-06
  - gravity.j2=true
  - stop.max_duration_s=172800
  - orbit.altitude_km=646.601
  suite: false
  reference:
    deorbited: false
    deorbit_time_s: null
    final_perigee_altitude_km: 624.0090603712499
    engagements: 4
  tolerance:
    deorbit_rtol: 0.001
    perigee_atol_m: 100.0
  source: laser_station reference mode (engine.simulate_reference, DOP853 rtol 1e-10, located events)
    at commit 5ab3e0c, 2026-12-22
