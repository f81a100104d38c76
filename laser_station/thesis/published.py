"""The thesis's published numbers as data (Karampudi 2019, MSc thesis, Wichita State University).

One entry of :data:`PUBLISHED` per table or figure, keyed ``"table_4_1"``, ``"fig_3_4"`` and so
on; each has ``"source"`` (where in the thesis), ``"note"`` (what the numbers mean, and where the
thesis disagrees with itself) and ``"approximate"`` (True when the values are read from a figure
or from the text describing a curve, not printed as numbers). Units are in the key names, in the
thesis's own units where it uses them (TU = 849.27 s, LU = 6600 km, Cm in dyne/W, tau in ns).

Taken from the reconstructed model page (docs/thesis_model.md) and checked against the thesis's
text (Karampudi 2019, the MSc thesis cited there); where the two sources or the thesis's own
statements disagree, the comment and the note say so.

These values are only ever shown *beside* computed values (the thesis's algorithm in
:mod:`laser_station.thesis.algorithm` and the physical simulation); nothing is fitted to them.
"""

from laser_station.physics.constants import THESIS_TU_s
from laser_station.thesis import baseline

PUBLISHED = {
    "units": {
        "source": "Karampudi 2019, Sec. 3.3.3",
        "LU_km": 6600.0,
        "TU_s": 849.27,  # printed; sqrt(LU^3 / mu) = constants.THESIS_TU_s = 849.27 s
        "MU_kg": 1.0,  # "1 MU equal to 1 kg (mass of the debris)", although the debris is 0.1 kg
        "note": "Canonical units. The MU sentence calls 1 kg 'the mass of the debris', while "
                "Sec. 3.3.3, 3.5.4 and 4.3 state 0.1 kg.",
        "approximate": False,
    },
    "baseline": {
        "source": "Karampudi 2019, Sec. 3.5.4 and 4.3",
        # The stated inputs are written once, in thesis/baseline.py.
        "mass_kg": baseline.MASS_kg,
        "radius_m": baseline.RADIUS_m,
        "r0_km": baseline.START_RADIUS_m / 1e3,
        "rp_target_km": baseline.THESIS_TARGET_PERIGEE_RADIUS_m / 1e3,
        "density0_kg_m3": baseline.DENSITY0_kg_m3,
        "intensity_W_cm2": baseline.INTENSITY_W_cm2,
        "engagement_s": baseline.ENGAGEMENT_s,
        "eps_deg": baseline.MIN_ELEVATION_deg,
        "theta_deg": baseline.STATION_THETA_deg,
        "phi_deg": baseline.STATION_PHI_deg,
        "orbital_speed_km_s": 7.14,  # Sec. 3.5.4 (and Ch. 5); Sec. 4.3 says 7.77 (correct: 7.771)
        "note": "The stated inputs. 0.1 kg and 5 cm give 191 kg/m^3, not aluminium's 2700 as "
                "claimed (Sec. 3.3.2-3.3.3). Sec. 3.5.4 gives the speed at 6600 km as 7.14 km/s, "
                "Sec. 4.3 as 7.77 km/s; the circular speed is 7.771 km/s. The target is 6498 km "
                "in Sec. 4.2-4.3, '0.98 LU (6500 km)' in Sec. 3.3.3 (0.98 LU is 6468 km) and "
                "6478 km in Ch. 5. Sec. 4.3 also quotes '120 kJ laser energy'.",
        "approximate": False,
    },
    "fig_3_4": {
        "source": "Karampudi 2019, Fig. 3.4 and Sec. 3.3.2 text",
        "case": "sphere R = 5 cm, Cm = 2 dyne/W, I = 50 W/cm^2, from the 6600 km circle",
        "dr_km": 100.0,
        "quasi_circular_time_s": 300.0,
        "single_impulse_time_s": 200.0,
        "cube_quasi_circular_time_s": 120.0,
        "t_axis_s": (0.0, 350.0),
        "dr_axis_km": (20.0, 100.0),
        "note": "Read from the text describing the curves: 'would de-orbit ... in 300 seconds' "
                "(quasi-circular), 'would take 200 sec' (Hohmann-like), a cube 'would take 120 "
                "seconds'. The text says a 1 kg debris, the caption 0.1 kg. The two formulas "
                "(Eq. 3.10, 3.12) give a time ratio of 2 for small dr, not the 1.5 quoted.",
        "approximate": True,
    },
    "fig_3_5": {
        "source": "Karampudi 2019, Fig. 3.5 and Sec. 3.3.3",
        "case": "sphere R = 5 cm, m = 0.1 kg, Cm = 0..5 dyne/W, continuous anti-velocity "
                "thrust from the 6600 km circle, laser on for 5 TU",
        "cm_dyne_per_W": (0, 1, 2, 3, 4, 5),
        "target_LU": 0.98,
        "t_axis_TU": (0.0, 4.0),
        "r_axis_LU": (0.975, 1.0),
        "note": "Only the axes, the target line and the ordering of the curves (higher Cm, "
                "faster descent; Cm = 0 stays at 1 LU) can be read from the text.",
        "approximate": True,
    },
    "fig_3_6": {
        "source": "Karampudi 2019, Fig. 3.6 and Sec. 3.3.4",
        "case": "e = 0.1, perigee 6600 km, apogee 8066.3 km, Cm = 0..5, anti-velocity thrust",
        "e0": 0.1,
        "rp0_km": 6600.0,
        "ra0_km": 8066.3,  # e = 0.1 with rp = 6600 km gives ra = 8066.7 km
        "cm_dyne_per_W": (0, 1, 2, 3, 4, 5),
        "t_axis_TU": (0.0, 8.0),
        "r_axis_LU": (1.0, 1.3),
        "note": "The text says the laser fires 'for 5 hours' (21 TU) but the plot spans 8 TU. "
                "Only the ordering of the curves can be read.",
        "approximate": True,
    },
    "fig_3_7": {
        "source": "Karampudi 2019, Fig. 3.7 and Sec. 3.3.5",
        "case": "sphere R = 5 cm vs equivalent cube s = 8.05996 cm, 1 h of anti-velocity "
                "thrust from the 6600 km circle, Cm = 1..10 dyne/W",
        "cm_dyne_per_W": tuple(range(1, 11)),
        "cube_side_cm": 8.05996,
        "final_radius_range_LU": (0.82, 1.0),
        "final_radius_LU": {1: 0.98, 10: 0.82},  # the note's "about 0.98" and "about 0.82"
        "note": "The final radius falls from about 0.98 LU (Cm = 1) to about 0.82 LU (Cm = 10), "
                "read from the axis range; 'nearly same for both the shapes'. Radii below "
                "0.966 LU are below the Earth's surface.",
        "approximate": True,
    },
    "fig_4_1": {
        "source": "Karampudi 2019, Fig. 4.1 and Sec. 4.2",
        "case": "eps = 30 deg, theta 0..60 deg, phi 0..60 deg, Cm = 1..6",
        "total_time_range_TU": {1: (40, 50), 2: (30, 44), 3: (28, 36), 4: (22, 34),
                                5: (20, 30), 6: (20, 28)},
        "note": "Colour-bar ranges, read from the garbled labels of the extracted text: rough. "
                "For Cm = 6 they disagree with Table 4.2 (2 TU at theta = phi = 30 deg).",
        "approximate": True,
    },
    "table_4_1": {
        "source": "Karampudi 2019, Table 4.1 (Sec. 4.2)",
        "cm_dyne_per_W": (1, 2, 3, 4, 5, 6),
        "eps_deg": {30: (17, 10, 7, 5, 4, 4), 45: (18, 10, 7, 6, 5, 4), 60: (19, 11, 8, 6, 5, 4)},
        "theta_deg": 60.0,  # "setting the theta and phi angles at 60 and 30"
        "phi_deg": 30.0,
        "note": "Number of engagements. The text says eps was varied with theta = 60 deg and "
                "phi = 30 deg, whereas Table 4.2 uses 30/30/30; its eps = 30 column differs "
                "from Table 4.2 for Cm = 1..5 (17/18, 10/13, 7/8, 5/6, 4/5). Trend: larger eps, "
                "more (or equal) engagements.",
        "approximate": False,
    },
    "table_4_2": {
        "source": "Karampudi 2019, Table 4.2 (Sec. 4.3)",
        "cm_dyne_per_W": (0, 1, 2, 3, 4, 5, 6),
        "engagements": (None, 18, 13, 8, 6, 5, 4),
        "total_time_TU": (550, 48, 20, 10, 6, 4, 2),
        "eps_deg": 30.0,
        "note": "eps = theta = phi = 30 deg. The text's hours disagree with the TU: Cm = 1 "
                "'almost 9 hours' (48 TU = 11.3 h), Cm = 3 '7 hours' (10 TU = 2.4 h); Cm = 4..6 "
                "'less than 5 hours' is consistent. Cm = 0 is drag only (see drag_only).",
        "approximate": False,
    },
    "table_4_3": {
        "source": "Karampudi 2019, Table 4.3 (Sec. 4.3)",
        "tau_ns": (0, 1, 2, 3, 4, 5, 6, 7, 8),
        "engagements": (None, 18, 10, 8, 5, 4, 3, 2, 2),
        "total_time_TU": (550, 40, 15, 8, 4.5, 3, 2, 1, 1),
        "eps_deg": 30.0,
        "note": "The Cm used is not stated; the tau = 1 ns row has Table 4.2's Cm = 1 count "
                "(18). The text says tau = 1 ns takes '30 days' (40 TU is 9.4 h) and tau = 8 ns "
                "'less than a day' (1 TU).",
        "text_tau_ns": 1.0,  # the tau of the text's '30 days'
        "text_tau_1_days": 30.0,
        "approximate": False,
    },
    "fig_4_2_to_4_7": {
        "source": "Karampudi 2019, Fig. 4.2-4.7 and Sec. 4.3",
        "rp_axis_LU": (0.975, 1.0),
        "a_axis_LU": (0.98, 1.005),
        "e_axis": (0.0, 6.0e-3),
        "t_axis_TU": (0.1, 1000.0),
        "text_max_e": 0.014,
        "text_min_a_LU": 0.964,  # "0.964 LU or 6396 km": below the 6498 km target perigee
        "note": "r_p, a and e against time for Cm = 0..6 and tau = 0..8 ns (log time axis). "
                "The text's e = 0.014 and a = 0.964 LU lie outside the plotted axes, and "
                "a < r_p is impossible.",
        "approximate": True,
    },
    "fig_4_8": {
        "source": "Karampudi 2019, Fig. 4.8 and Sec. 4.4",
        "case": "sphere, 10 kg, '10 cm', from 800 km altitude, 10 min engagements, Cm = 1..6",
        "total_time_days": {1: 207.0, 3: 70.0, 6: 17.0},
        "rp_axis_km": (6550.0, 7000.0),
        "nazzoli_burger_2016_days": 5.0,
        "nazzoli_burger_2016_area_to_mass_m2_kg": 0.1,  # Sec. 4.4: "area to mass ratio of 0.1"
        "note": "'between 70 and 207 days' for Cm = 1..3 (which end is which is inferred from "
                "the trend), 'lower de-orbiting time, 17 days' for the highest Cm. The plotted "
                "r_p axis ends at 7000 km, below the 7178 km of an 800 km orbit.",
        "approximate": True,
    },
    "drag_only": {
        "source": "Karampudi 2019, Tables 4.2-4.3, Sec. 4.3 text, Ch. 5",
        "TU": 550.0,
        "text_days": 5.0,
        "text_hours": 15.0,
        "seconds_from_TU": 550.0 * THESIS_TU_s,  # 467,100 s = 5.41 days
        "note": "Three statements: 550 TU (5.4 days) in the tables, '5 days (550 TU)' and "
                "'around 15 hours' in Sec. 4.3, '5 days' in Ch. 5. The hours do not match the "
                "TU.",
        "approximate": False,
    },
}
"""The thesis's published values, one entry per table or figure (see the module docstring)."""
