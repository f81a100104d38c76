"""The parameters of the compiled force model and the kernels' status codes.

:class:`ForceModel` holds the parameters in SI units and packs them once into one read-only
float64 array (``ForceModel.packed``), the argument every kernel of this package takes; the
``_I_*`` indices below name its entries and are compile-time constants in the kernels.
:class:`StationNetwork` packs several stations' models one after the other for the reference
integrator (a station's entries are read at its offset, the common ones from the first), so
one ForceModel's ``packed`` is the one-station network.

Kernel status codes are in :data:`STATUS_MESSAGES`; the Python wrappers turn a non-zero status
into an exception whose message says what to try.

This module has no kernels and imports no other module of the package: every other module
imports its layout from here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np

# --- Packed parameter layout (one float64 array; index names are compile-time constants) -----
I_MU = 0
I_J2 = 1
I_RE = 2
I_FLAT = 3
I_ELLIPSOID = 4
I_OMEGA_ATM = 5
I_ATM_SCALE = 6
I_BALLISTIC = 7
I_THETA0 = 8
I_OMEGA_E = 9
I_MIN_EL = 10
I_RP_TARGET = 11
I_GAIN = 12  # 9 entries, row-major
I_ST = 21  # station position, ecef (3)
I_UP = 24  # station up unit vector, ecef (3)
I_NATM = 27
I_ATM = 28  # then N base altitudes, N base densities, N scale heights
N_HEADER = 28

# The entries a station owns (its site, epsilon and laser gain: StationGeometry); every other
# entry (the Earth, the debris, the atmosphere, the stop rule) is common to a network's stations.
_STATION_FIELDS = ("laser_gain_m_s2", "station_ecef_m", "station_up_ecef", "min_elevation_rad")

# The reference integrator's state: position (3), velocity (3) and the laser delta-v of the
# summed laser acceleration (1): these NY components steer its step size. A network of n > 1
# stations appends each station's own laser delta-v (n), which are integrated but do not.
NY = 7
# Station bit masks (the stations of an event) are int64.
MAX_STATIONS = 63


def state_size(n_stations: int) -> int:
    """Components of the reference integrator's state for ``n_stations`` stations."""
    return NY if n_stations == 1 else NY + n_stations

STATUS_OK = 0
STATUS_MAX_STEPS = 1
STATUS_STEP_UNDERFLOW = 2
STATUS_NONFINITE = 3
STATUS_MESSAGES = {
    STATUS_OK: "ok",
    STATUS_MAX_STEPS: "the integrator took max_steps steps without reaching an event; raise "
                      "max_steps or shorten the segment",
    STATUS_STEP_UNDERFLOW: "the step size fell below 1e-12 of the time scale (the forces are "
                           "singular or the tolerance is too tight); loosen rtol/atol",
    STATUS_NONFINITE: "the state or a force became NaN or infinite (the debris hit the Earth's "
                      "centre or a parameter is NaN); check the force model",
}


# --- The parameters ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class StationGeometry:
    """What a station owns in a force model: its site, its epsilon and its laser's gain.

    A :class:`ForceModel` is the common model (the Earth, the debris, the atmosphere, the stop
    rule) at one station: ``model.station`` is this part, ``model.at_station(g)`` the same
    model at another station. A network (:class:`StationNetwork`) is one model per station,
    equal in everything but this.

    Parameters
    ----------
    laser_gain_m_s2 : (3, 3) array_like, m/s^2
        Cm I G / m: laser acceleration = gain @ k (or G / m, m^2/kg, in the events policy's
        hold, which scales it by the pulse train's force per unit area).
    station_ecef_m : (3,) array_like, m
        Station position, ecef.
    station_up_ecef : (3,) array_like
        Station zenith (geodetic up) unit vector, ecef.
    min_elevation_rad : float, rad
        Laser minimum elevation epsilon.
    """

    laser_gain_m_s2: np.ndarray
    station_ecef_m: np.ndarray
    station_up_ecef: np.ndarray
    min_elevation_rad: float


@dataclass(frozen=True, eq=False)
class ForceModel:
    """Parameters of the compiled force model (SI units, eci unless named otherwise).

    Parameters
    ----------
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.
    j2 : float
        Zonal coefficient J2 (0 disables it).
    r_earth_m : float, m
        Equatorial radius (J2 reference radius, ellipsoid semi-major axis, altitude zero).
    flattening : float
        Ellipsoid flattening f.
    height_on_ellipsoid : bool
        Density at |r| - a (1 - f sin^2 phi_gc) when True, at |r| - a when False.
    omega_atmosphere_rad_s : float, rad/s
        Rotation rate of the atmosphere about z (0: an inertial atmosphere).
    atm_base_altitude_m, atm_base_density_kg_m3, atm_scale_height_m : (N,) array_like
        The piecewise-exponential table, base altitudes increasing.
    atm_scale : float
        Factor on every density (the anchoring of the table).
    ballistic_m2_kg : float, m^2/kg
        Cd A / m (0 disables drag).
    laser_gain_m_s2 : (3, 3) array_like, m/s^2
        Cm I G / m: laser acceleration = gain @ k.
    station_ecef_m : (3,) array_like, m
        Station position, ecef.
    station_up_ecef : (3,) array_like
        Station zenith (geodetic up) unit vector, ecef.
    theta0_rad : float, rad
        Earth rotation angle (GMST) at t = 0.
    omega_earth_rad_s : float, rad/s
        Earth rotation rate of the eci -> ecef rotation.
    min_elevation_rad : float, rad
        Laser minimum elevation epsilon.
    perigee_target_m : float, m
        Perigee *radius* that ends the run.

    Notes
    -----
    ``packed`` is the numba-friendly form (one float64 array, built once per instance).
    """

    mu_m3_s2: float
    j2: float
    r_earth_m: float
    flattening: float
    height_on_ellipsoid: bool
    omega_atmosphere_rad_s: float
    atm_base_altitude_m: np.ndarray
    atm_base_density_kg_m3: np.ndarray
    atm_scale_height_m: np.ndarray
    atm_scale: float
    ballistic_m2_kg: float
    laser_gain_m_s2: np.ndarray
    station_ecef_m: np.ndarray
    station_up_ecef: np.ndarray
    theta0_rad: float
    omega_earth_rad_s: float
    min_elevation_rad: float
    perigee_target_m: float
    _packed: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        def arr(name, shape=None):
            a = np.array(getattr(self, name), dtype=np.float64)
            if shape is not None and a.shape != shape:
                raise ValueError(f"ForceModel.{name} has shape {a.shape}; expected {shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
            return a

        h0 = arr("atm_base_altitude_m")
        rho0 = arr("atm_base_density_kg_m3")
        hs = arr("atm_scale_height_m")
        if h0.ndim != 1 or h0.size == 0 or rho0.shape != h0.shape or hs.shape != h0.shape:
            raise ValueError("ForceModel atmosphere table: base altitudes, densities and scale "
                             f"heights must be equal-length 1-D arrays; got {h0.shape}, "
                             f"{rho0.shape}, {hs.shape}")
        if np.any(np.diff(h0) <= 0.0):
            raise ValueError("ForceModel.atm_base_altitude_m must increase strictly")
        if np.any(hs <= 0.0):
            raise ValueError("ForceModel.atm_scale_height_m must be > 0 m")
        arr("laser_gain_m_s2", (3, 3))
        arr("station_ecef_m", (3,))
        arr("station_up_ecef", (3,))
        if not self.mu_m3_s2 > 0.0:
            raise ValueError(f"ForceModel.mu_m3_s2 = {self.mu_m3_s2}; expected > 0 m^3/s^2")
        n = h0.size
        p = np.empty(N_HEADER + 3 * n)
        p[I_MU] = self.mu_m3_s2
        p[I_J2] = self.j2
        p[I_RE] = self.r_earth_m
        p[I_FLAT] = self.flattening
        p[I_ELLIPSOID] = 1.0 if self.height_on_ellipsoid else 0.0
        p[I_OMEGA_ATM] = self.omega_atmosphere_rad_s
        p[I_ATM_SCALE] = self.atm_scale
        p[I_BALLISTIC] = self.ballistic_m2_kg
        p[I_THETA0] = self.theta0_rad
        p[I_OMEGA_E] = self.omega_earth_rad_s
        p[I_MIN_EL] = self.min_elevation_rad
        p[I_RP_TARGET] = self.perigee_target_m
        p[I_GAIN:I_GAIN + 9] = self.laser_gain_m_s2.ravel()
        p[I_ST:I_ST + 3] = self.station_ecef_m
        p[I_UP:I_UP + 3] = self.station_up_ecef
        p[I_NATM] = n
        p[I_ATM:I_ATM + n] = h0
        p[I_ATM + n:I_ATM + 2 * n] = rho0
        p[I_ATM + 2 * n:I_ATM + 3 * n] = hs
        p.setflags(write=False)
        object.__setattr__(self, "_packed", p)

    @property
    def packed(self) -> np.ndarray:
        """All parameters in one read-only float64 array (the kernels' argument)."""
        return self._packed

    @property
    def station(self) -> StationGeometry:
        """This model's station: its site, epsilon and laser gain."""
        return StationGeometry(**{name: getattr(self, name) for name in _STATION_FIELDS})

    def at_station(self, station: StationGeometry) -> "ForceModel":
        """The same model (Earth, debris, atmosphere, stop rule) at ``station``."""
        return replace(self, **{name: getattr(station, name) for name in _STATION_FIELDS})


@dataclass(frozen=True, eq=False)
class StationNetwork:
    """Several stations' force models, as the reference integrator reads a network.

    Parameters
    ----------
    models : sequence of ForceModel
        One per station, in the network's order. They may differ only in the station's own
        fields (``station_ecef_m``, ``station_up_ecef``, ``min_elevation_rad``,
        ``laser_gain_m_s2``); gravity, drag, the Earth's rotation and the stop rule are common.

    Raises
    ------
    ValueError
        No model, or two models that differ in a common field (named).

    Notes
    -----
    ``packed`` is the models' ``packed`` arrays one after the other, (n_stations * length,):
    station j's own model starts at offset j * length, and the station kernels (line of sight,
    elevation and range-rate events, laser recoil) take that offset; gravity, drag and the
    perigee read the first, which is also every other station's. A ForceModel's own ``packed``
    is thus the one-station network, and the kernels need no second array (nor a view per
    station, whose reference counting costs the compiled right-hand side about 10 %).
    """

    models: tuple
    _packed: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        models = tuple(self.models)
        if not models or not all(isinstance(m, ForceModel) for m in models):
            raise ValueError("StationNetwork: expected a non-empty sequence of ForceModel")
        if len(models) > MAX_STATIONS:
            raise ValueError(f"StationNetwork: {len(models)} stations; the kernels take at "
                             f"most {MAX_STATIONS} (their event masks are 64-bit integers)")
        first = models[0]
        for k, m in enumerate(models[1:], start=1):
            for f in fields(ForceModel):
                if f.name in _STATION_FIELDS or not f.init:
                    continue
                if not np.array_equal(getattr(m, f.name), getattr(first, f.name)):
                    raise ValueError(
                        f"StationNetwork: model {k}'s {f.name} differs from model 0's; the "
                        f"stations of a network may differ only in {', '.join(_STATION_FIELDS)}"
                        " (build every station's model from one scenario)")
        p = np.concatenate([m.packed for m in models])
        p.setflags(write=False)
        object.__setattr__(self, "models", models)
        object.__setattr__(self, "_packed", p)

    @property
    def n_stations(self) -> int:
        return len(self.models)

    @property
    def packed(self) -> np.ndarray:
        """Every station's packed model, one after the other, (n_stations * length,),
        read-only."""
        return self._packed


def packed_of(model) -> np.ndarray:
    return model._packed if isinstance(model, ForceModel) else model


def network_of(model) -> tuple[np.ndarray, int]:
    """(packed network, number of stations) of a ForceModel, StationNetwork or sequence."""
    if isinstance(model, ForceModel):
        return model._packed, 1
    if not isinstance(model, StationNetwork):
        model = StationNetwork(tuple(model))
    return model._packed, model.n_stations
