"""The experiments of `laser-station reproduce`: their inputs, written once.

The thesis's stated inputs come from :mod:`laser_station.thesis.baseline`; what is written here
is what the report varies (the Cm lists, the station grid, the pulse durations, the spans of the
continuous-thrust figures), the reruns of :func:`~laser_station.reproduce.compute.section_checks`
and the criteria by which the report's words are chosen ("reproduces", "of the same order").
No outcome is written here: every one is computed.

Two grids: :data:`FULL` (the thesis's own sweeps) and :data:`REDUCED` (a subset of every sweep
that is costly, for the tests; ``reproduce(..., grid="reduced")``). The cheap sweeps (Tables
4.2 and 4.3, Fig 3.4-3.7) are the same in both.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
import sys

from laser_station.physics import constants
from laser_station.thesis import baseline

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "config" / "default.yaml"

# --- Sweeps that do not depend on the grid ------------------------------------------------------
DR_FIG_3_4_km = (20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0)
CM_FIG_3_5 = (0, 1, 2, 3, 4, 5)
FIG_3_5_SPAN_TU = 5.0  # "a laser operation continuously for 5 TU" (Sec. 3.3.3)
FIG_3_6_E0 = 0.1  # Sec. 3.3.4, with the thesis's 6600 km perigee
FIG_3_6_SPAN_TU = 8.0  # the time axis of Fig 3.6
FIG_3_5_SAMPLES = 801
CM_FIG_3_7 = tuple(range(1, 11))
FIG_3_7_SPAN_s = 3600.0  # "the laser is operated for an hour" (Sec. 3.3.5)
FIG_3_7_SAMPLES = 721
FIG_3_4_STEP_s = 0.05  # sampling of the numerical thrust integration
CM_TABLE_4_2 = (0, 1, 2, 3, 4, 5, 6)
TAU_TABLE_4_3 = (0, 1, 2, 3, 4, 5, 6, 7, 8)
TABLE_4_3_CM = 1.0  # dyne/W: the thesis algorithm's reading (tau = 1 ns is Table 4.2's Cm = 1)
TABLE_4_3_PEAK_W_m2 = 5.0e13  # x 10 Hz x 1 ns = 5e5 W/m^2 (50 W/cm^2) at tau = 1 ns
TABLE_4_3_REP_Hz = 10.0
TABLE_4_1_STATION_deg = (60.0, 30.0)  # "setting the theta and phi angles at 60 and 30" (4.2)
FIG_4_8_ALTITUDE_km = 800.0
FIG_4_8_MASS_kg = 10.0
FIG_4_8_RADIUS_m = 0.10  # "size 10 cm" read as the radius (the thesis's "size 5 cm" is R = 5 cm)
FIG_4_8_ENGAGEMENT_s = 600.0
FIG_4_8_MAX_DURATION_s = 400.0 * constants.SECONDS_PER_DAY_s
J2_WIGGLE_SAMPLES = 721  # samples of one J2-only orbit (the size of the short-period terms)

# --- Reruns (Sec. "Disagreements") ------------------------------------------------------------
CHECK_MASS_kg = 1.0  # the canonical mass unit, "1 MU equal to 1 kg (mass of the debris)"
CHECK_ECCENTRICITY_DROPS = (0.01, 0.20)  # drag phases end at these e drops instead of 5 %
DRAG_ONLY_MAX_DURATION_s = 30.0 * constants.SECONDS_PER_DAY_s
DRAG_ONLY_1KG_MAX_DURATION_s = 60.0 * constants.SECONDS_PER_DAY_s
CHECK_FIG_3_5_AT_TU = 4.0  # Fig 3.5's plotted time axis ends at 4 TU
CHECK_FIG_3_5_CM = (1, 5)
KING_HELE_E0 = 0.02  # King-Hele's eccentric theory shown at this e0 (same perigee) for scale
EQ_3_35_DV_m_s = 1.0e-3  # small tangential impulse for the exact apsis change

# --- Criteria for the report's words ------------------------------------------------------------
CLOSE_MEDIAN_LOG_ERROR = 0.25  # "reproduces the times": median |ln(computed / published)| below
SAME_ORDER_FACTOR = 2.0  # "of the order of", "agree": within this factor either way
READ_MATCH_REL = 0.02  # a value read from a figure or the text "matches" within this fraction
SAME_RUN_REL = 1e-4  # two engine runs "give the same time" (pass-time fine steps move it a bit)


@dataclass(frozen=True)
class Grid:
    """The sweeps whose cost grows with their size (the engine runs once per point)."""

    name: str
    table_4_1_cm: tuple
    table_4_1_eps_deg: tuple
    fig_4_1_cm: tuple
    fig_4_1_theta_deg: tuple
    fig_4_1_phi_deg: tuple
    fig_4_8_cm: tuple
    checks_cm: tuple
    series_points: int  # histories in results.json are thinned to about this many points


FULL = Grid(
    name="full",
    table_4_1_cm=(1, 2, 3, 4, 5, 6),
    table_4_1_eps_deg=(30.0, 45.0, 60.0),
    fig_4_1_cm=(1, 2, 3, 4, 5, 6),
    fig_4_1_theta_deg=tuple(5.0 * k for k in range(13)),  # 0..60 deg, the thesis's axes
    fig_4_1_phi_deg=tuple(5.0 * k for k in range(13)),
    fig_4_8_cm=(1, 2, 3, 4, 5, 6),
    checks_cm=(1, 2, 3, 4, 5, 6),
    series_points=1500,
)
REDUCED = Grid(
    name="reduced",
    table_4_1_cm=(1, 6),
    table_4_1_eps_deg=(30.0, 60.0),
    fig_4_1_cm=(1, 6),
    fig_4_1_theta_deg=(0.0, 30.0, 60.0),
    fig_4_1_phi_deg=(0.0, 30.0, 60.0),
    fig_4_8_cm=(3, 6),
    checks_cm=(1, 6),
    series_points=300,
)
GRIDS = {g.name: g for g in (FULL, REDUCED)}


def grid(name: str) -> Grid:
    """The grid called ``name`` ("full" or "reduced")."""
    try:
        return GRIDS[name]
    except KeyError:
        raise ValueError(f"grid = {name!r}; expected one of {sorted(GRIDS)}") from None


# --- Scenario overrides ------------------------------------------------------------------------

def station_overrides(theta_deg: float, phi_deg: float) -> dict:
    """The thesis's station angles as scenario keys: theta colatitude, phi longitude."""
    return {"station.latitude_deg": 90.0 - float(theta_deg), "station.longitude_deg":
            float(phi_deg)}


def cm_overrides(cm_dyne_W) -> dict:
    """Cm in dyne/W as the scenario's coupling key (N/W)."""
    return {"laser.coupling_N_per_W": float(cm_dyne_W) * constants.N_PER_W_PER_DYNE_PER_W}


def tau_overrides(tau_ns) -> dict:
    """The laser intensity from a pulse train of duration ``tau_ns``."""
    return {"laser.intensity_from": "pulse", "laser.pulse_duration_ns": float(tau_ns)}


def inputs(g: Grid) -> dict:
    """The inputs as results.json records them: the baseline's constants and these cases.

    Keyed by the constants' names, so that a test can check each against its module.
    """
    def plain(mod):
        return {k: v for k, v in vars(mod).items()
                if k[:1].isupper() and isinstance(v, (int, float, str, tuple))
                and not hasattr(constants, k)}
    return {"baseline": plain(baseline), "cases": plain(sys.modules[__name__]),
            "grid": asdict(g)}
