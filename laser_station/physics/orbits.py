"""Two-body orbits: classical elements, perigee/apogee, universal-variable Kepler propagation.

All functions take SI states in the inertial ``eci`` frame, ``(3,)`` or ``(3, N)`` ndarrays, and
broadcast over the trailing axis; element fields are floats or ``(N,)`` arrays.

Conventions for classical elements (``Elements``)
-------------------------------------------------
Angles are measured in the orbit plane in the sense of the motion (about the angular momentum
``h``), so that ``elements_to_state`` reproduces the state in every case:

- circular (``e < 1e-10``): ``argp_rad = 0`` and ``nu_rad`` is the argument of latitude
  (from the ascending node);
- equatorial (``i < 1e-10`` or ``pi - i < 1e-10``): ``raan_rad = 0`` and ``argp_rad`` is the
  longitude of periapsis, measured from the +x axis;
- circular and equatorial: ``raan_rad = argp_rad = 0`` and ``nu_rad`` is the true longitude,
  measured from the +x axis.

For retrograde equatorial orbits the angles from +x are taken in the sense of the motion
(clockwise seen from +z), which differs from Vallado's (2013) counterclockwise ``lambda_true``.
An orbit just inside a threshold is rebuilt as exactly circular or with its node on +x, which
moves the state by at most about ``1e-10 |r|`` (0.7 mm in LEO).
"""

import math
from typing import NamedTuple

import numpy as np

from laser_station.physics._arrays import TWO_PI as _TWO_PI
from laser_station.physics._arrays import as_vec3 as _as_vec3
from laser_station.physics._arrays import out as _out
from laser_station.physics._arrays import wrap_two_pi as _wrap_two_pi
from laser_station.physics.constants import MU_EARTH_m3_s2

__all__ = [
    "Elements",
    "angular_momentum_m2_s",
    "elements_to_state",
    "kepler_propagate",
    "mean_motion_rad_s",
    "orbital_period_s",
    "perigee_apogee_radius_m",
    "specific_energy_J_kg",
    "state_to_elements",
]

E_CIRCULAR = 1e-10  # below this eccentricity the orbit is treated as circular
I_EQUATORIAL_rad = 1e-10  # within this of 0 or pi the orbit is treated as equatorial


def _broadcast_vec3(vecs, extra_shapes=()):
    """Broadcast (3, ...) vectors and plain arrays over their trailing (non-component) axes.

    Returns the vectors as (3,) + S arrays and the plain arrays as S arrays, S the common shape.
    """
    shape = np.broadcast_shapes(*(v.shape[1:] for v in vecs), *extra_shapes)
    return shape, [
        np.broadcast_to(v.reshape((3,) + (1,) * (len(shape) - v.ndim + 1) + v.shape[1:]),
                        (3,) + shape)
        for v in vecs
    ]


def _dot(a, b):
    return np.sum(a * b, axis=0)


def _cross(a, b):
    return np.cross(a, b, axisa=0, axisb=0, axisc=0)


def _angle_about(from_vec, to_vec, axis_unit):
    """Angle from ``from_vec`` to ``to_vec`` measured about ``axis_unit``, in [0, 2 pi)."""
    return _wrap_two_pi(
        np.arctan2(_dot(_cross(from_vec, to_vec), axis_unit), _dot(from_vec, to_vec))
    )


class Elements(NamedTuple):
    """Classical (Keplerian) orbital elements; floats or (N,) arrays.

    Fields: ``a_m`` semi-major axis (m; negative for hyperbolic orbits), ``e`` eccentricity,
    ``i_rad`` inclination [0, pi], ``raan_rad`` right ascension of the ascending node,
    ``argp_rad`` argument of periapsis and ``nu_rad`` true anomaly, all angles in [0, 2 pi).
    See the module docstring for the circular and equatorial conventions.
    """

    a_m: float | np.ndarray
    e: float | np.ndarray
    i_rad: float | np.ndarray
    raan_rad: float | np.ndarray
    argp_rad: float | np.ndarray
    nu_rad: float | np.ndarray


def specific_energy_J_kg(r_eci_m, v_eci_m_s, mu_m3_s2=MU_EARTH_m3_s2):
    """Two-body specific orbital energy.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) ndarray, m
        Position.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Inertial velocity.
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.

    Returns
    -------
    float or (N,) ndarray, J/kg
        ``xi = |v|^2 / 2 - mu / |r|`` (vis-viva; Vallado 2013 Algorithm 9, RV2COE).

    Notes
    -----
    The point-mass energy only; with J2 add ``gravity.potential_j2_J_kg`` to get a conserved
    quantity.
    """
    r = _as_vec3(r_eci_m, "r_eci_m")
    v = _as_vec3(v_eci_m_s, "v_eci_m_s")
    return _out(0.5 * _dot(v, v) - mu_m3_s2 / np.sqrt(_dot(r, r)))


def angular_momentum_m2_s(r_eci_m, v_eci_m_s):
    """Specific angular momentum vector ``h = r x v``.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) ndarray, m
        Position.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Inertial velocity.

    Returns
    -------
    (3,) or (3, N) ndarray, m^2/s
        ``r x v`` (Vallado 2013 Algorithm 9, RV2COE).

    Notes
    -----
    Conserved in two-body motion; only its z component is conserved under J2 (axisymmetric
    field about the eci z axis).
    """
    r = _as_vec3(r_eci_m, "r_eci_m")
    v = _as_vec3(v_eci_m_s, "v_eci_m_s")
    return _cross(r, v)


def mean_motion_rad_s(a_m, mu_m3_s2=MU_EARTH_m3_s2):
    """Two-body mean motion ``n = sqrt(mu / a^3)``.

    Parameters
    ----------
    a_m : float or ndarray, m
        Semi-major axis (> 0).
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.

    Returns
    -------
    float or ndarray, rad/s
        ``sqrt(mu / a^3)`` (Kepler's third law; Vallado 2013 Sec. 2.2).

    Notes
    -----
    Elliptic orbits only; no J2 correction.
    """
    return _out(np.sqrt(mu_m3_s2 / np.asarray(a_m, dtype=float) ** 3))


def orbital_period_s(a_m, mu_m3_s2=MU_EARTH_m3_s2):
    """Two-body orbital period ``T = 2 pi sqrt(a^3 / mu)``.

    Parameters
    ----------
    a_m : float or ndarray, m
        Semi-major axis (> 0).
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.

    Returns
    -------
    float or ndarray, s
        ``2 pi / n`` (Kepler's third law).

    Notes
    -----
    Elliptic orbits only; the anomalistic period of the osculating ellipse.
    """
    return _out(_TWO_PI * np.sqrt(np.asarray(a_m, dtype=float) ** 3 / mu_m3_s2))


def state_to_elements(r_eci_m, v_eci_m_s, mu_m3_s2=MU_EARTH_m3_s2) -> Elements:
    """Classical orbital elements of a two-body state.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) ndarray, m
        Position.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Inertial velocity.
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.

    Returns
    -------
    Elements
        Floats for (3,) input, (N,) arrays for (3, N) input. With ``h = r x v``,
        ``n = z x h``, ``e_vec = ((v^2 - mu/r) r - (r.v) v) / mu`` and ``xi = v^2/2 - mu/r``:
        ``a = -mu / (2 xi)``, ``e = |e_vec|``, ``i = atan2(hypot(h_x, h_y), h_z)``,
        ``raan = atan2(n_y, n_x)``, ``argp = angle(n, e_vec)``, ``nu = angle(e_vec, r)``,
        angles measured about ``h`` (Vallado 2013 Algorithm 9, RV2COE; Curtis 2014
        Algorithm 4.2), with the singular-case conventions of the module docstring.

    Notes
    -----
    Elliptic and hyperbolic orbits (``a < 0``); a parabolic state (``xi = 0``) gives
    ``a = inf``. Rectilinear states (``h = 0``) are not supported. Near the circular and
    equatorial thresholds the individual angles are ill-conditioned, but the state they
    rebuild is not.
    """
    r = _as_vec3(r_eci_m, "r_eci_m")
    v = _as_vec3(v_eci_m_s, "v_eci_m_s")
    _, (r, v) = _broadcast_vec3([r, v])
    r_mag = np.sqrt(_dot(r, r))
    v_sq = _dot(v, v)
    h = _cross(r, v)
    h_mag = np.sqrt(_dot(h, h))
    h_unit = h / h_mag
    e_vec = ((v_sq - mu_m3_s2 / r_mag) * r - _dot(r, v) * v) / mu_m3_s2
    e = np.sqrt(_dot(e_vec, e_vec))
    energy = 0.5 * v_sq - mu_m3_s2 / r_mag
    a_m = np.divide(
        -mu_m3_s2, 2.0 * energy, out=np.full_like(energy, np.inf), where=energy != 0.0
    )

    n_mag = np.hypot(h[0], h[1])
    i_rad = np.arctan2(n_mag, h[2])
    equatorial = (i_rad < I_EQUATORIAL_rad) | (i_rad > math.pi - I_EQUATORIAL_rad)
    circular = e < E_CIRCULAR
    n_safe = np.where(equatorial, 1.0, n_mag)
    # Reference direction in the plane: the ascending node, or +x for equatorial orbits.
    node_unit = np.stack(
        [
            np.where(equatorial, 1.0, -h[1] / n_safe),
            np.where(equatorial, 0.0, h[0] / n_safe),
            np.zeros_like(n_mag),
        ]
    )
    raan = np.where(equatorial, 0.0, _wrap_two_pi(np.arctan2(h[0], -h[1])))
    argp = np.where(circular, 0.0, _angle_about(node_unit, e_vec, h_unit))
    nu = np.where(
        circular, _angle_about(node_unit, r, h_unit), _angle_about(e_vec, r, h_unit)
    )
    return Elements(_out(a_m), _out(e), _out(i_rad), _out(raan), _out(argp), _out(nu))


def elements_to_state(elements, mu_m3_s2=MU_EARTH_m3_s2):
    """Two-body state from classical orbital elements.

    Parameters
    ----------
    elements : Elements or sequence of six floats or broadcastable arrays
        ``(a_m, e, i_rad, raan_rad, argp_rad, nu_rad)`` in m and rad.
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.

    Returns
    -------
    r_eci_m : (3,) or (3, N) ndarray, m
        Position.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Inertial velocity.

    Notes
    -----
    With ``p = a (1 - e^2)``: perifocal ``r = p / (1 + e cos nu) [cos nu, sin nu, 0]`` and
    ``v = sqrt(mu / p) [-sin nu, e + cos nu, 0]``, rotated by ``ROT3(-raan) ROT1(-i) ROT3(-argp)``
    (Vallado 2013 Algorithm 10, COE2RV; Curtis 2014 Algorithm 4.5). Elliptic (``a > 0``,
    ``0 <= e < 1``) and hyperbolic (``a < 0``, ``e > 1``, ``1 + e cos nu > 0``) orbits;
    parabolic orbits (infinite ``a``) are not representable.

    Raises
    ------
    ValueError
        If ``p <= 0`` or a hyperbolic true anomaly lies beyond the asymptotes.
    """
    if len(elements) != 6:
        raise ValueError(
            "elements must have six fields (a_m, e, i_rad, raan_rad, argp_rad, nu_rad); "
            f"got {len(elements)}"
        )
    a, e, inc, raan, argp, nu = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in elements)
    )
    p_m = a * (1.0 - e * e)
    denom = 1.0 + e * np.cos(nu)
    if not np.all(np.isfinite(p_m) & (p_m > 0.0) & (e >= 0.0)):
        raise ValueError(
            "elements need a(1 - e^2) > 0 and e >= 0: elliptic orbits a > 0 and 0 <= e < 1, "
            f"hyperbolic a < 0 and e > 1; got a_m = {a!r}, e = {e!r}"
        )
    if not np.all(denom > 0.0):
        raise ValueError(
            "true anomaly beyond the asymptotes of the hyperbola: need 1 + e cos(nu) > 0; "
            f"got e = {e!r}, nu_rad = {nu!r}"
        )
    r_mag = p_m / denom
    sqrt_mu_p = np.sqrt(mu_m3_s2 / p_m)
    cos_nu, sin_nu = np.cos(nu), np.sin(nu)
    r_p, r_q = r_mag * cos_nu, r_mag * sin_nu
    v_p, v_q = -sqrt_mu_p * sin_nu, sqrt_mu_p * (e + cos_nu)

    cos_o, sin_o = np.cos(raan), np.sin(raan)
    cos_w, sin_w = np.cos(argp), np.sin(argp)
    cos_i, sin_i = np.cos(inc), np.sin(inc)
    # Columns of ROT3(-raan) ROT1(-i) ROT3(-argp): the periapsis and in-plane normal directions.
    p_hat = np.stack(
        [
            cos_o * cos_w - sin_o * sin_w * cos_i,
            sin_o * cos_w + cos_o * sin_w * cos_i,
            sin_w * sin_i,
        ]
    )
    q_hat = np.stack(
        [
            -cos_o * sin_w - sin_o * cos_w * cos_i,
            -sin_o * sin_w + cos_o * cos_w * cos_i,
            cos_w * sin_i,
        ]
    )
    return r_p * p_hat + r_q * q_hat, v_p * p_hat + v_q * q_hat


def perigee_apogee_radius_m(r_eci_m, v_eci_m_s, mu_m3_s2=MU_EARTH_m3_s2):
    """Perigee and apogee radii of the osculating two-body orbit.

    Parameters
    ----------
    r_eci_m : (3,) or (3, N) ndarray, m
        Position.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Inertial velocity.
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.

    Returns
    -------
    rp_m : float or (N,) ndarray, m
        ``p / (1 + e)`` with the semi-latus rectum ``p = |h|^2 / mu``.
    ra_m : float or (N,) ndarray, m
        ``p / (1 - e)``; ``inf`` for parabolic and hyperbolic orbits.

    Notes
    -----
    Equal to ``a (1 -+ e)`` with ``a = -mu / (2 xi)`` and ``e^2 = 1 + 2 xi h^2 / mu^2`` (energy
    and angular momentum; Vallado 2013 Algorithm 9). That form of ``e`` loses
    half the digits as ``e -> 0``, so ``e = |e_vec|`` is taken from the eccentricity vector
    instead (the same quantity, accurate to 1e-16 for circular orbits). Perigee altitude is
    ``rp_m - R_EARTH_WGS84_m`` (spherical, ``docs/design.md``).
    """
    r = _as_vec3(r_eci_m, "r_eci_m")
    v = _as_vec3(v_eci_m_s, "v_eci_m_s")
    _, (r, v) = _broadcast_vec3([r, v])
    r_mag = np.sqrt(_dot(r, r))
    h = _cross(r, v)
    p_m = _dot(h, h) / mu_m3_s2
    e_vec = ((_dot(v, v) - mu_m3_s2 / r_mag) * r - _dot(r, v) * v) / mu_m3_s2
    e = np.sqrt(_dot(e_vec, e_vec))
    rp_m = p_m / (1.0 + e)
    ra_m = np.divide(p_m, 1.0 - e, out=np.full_like(p_m, np.inf), where=e < 1.0)
    return _out(rp_m), _out(ra_m)


# --- universal-variable Kepler propagation ------------------------------------------------------

# Series of c2(z) = sum (-z)^k / (2k+2)! and c3(z) = sum (-z)^k / (2k+3)! for |z| < 0.1; the
# closed forms lose digits to cancellation there. Nine terms leave < 1e-18 truncation error.
_C2_SERIES = np.array([(-1.0) ** k / math.factorial(2 * k + 2) for k in range(9)])
_C3_SERIES = np.array([(-1.0) ** k / math.factorial(2 * k + 3) for k in range(9)])
_Z_SERIES = 0.1


def _stumpff_c2_c3(z):
    """Stumpff functions c2(z), c3(z) (Vallado 2013 Algorithm 1, FINDC2C3), any shape."""
    z = np.asarray(z, dtype=float)
    c2 = np.full_like(z, np.nan)  # NaN stays NaN
    c3 = np.full_like(z, np.nan)
    small = np.abs(z) < _Z_SERIES
    pos = z >= _Z_SERIES
    neg = z <= -_Z_SERIES
    zs = z[small]
    c2[small] = np.polyval(_C2_SERIES[::-1], zs)
    c3[small] = np.polyval(_C3_SERIES[::-1], zs)
    sz = np.sqrt(z[pos])
    c2[pos] = 2.0 * np.sin(0.5 * sz) ** 2 / z[pos]  # (1 - cos sz) / z without cancellation
    c3[pos] = (sz - np.sin(sz)) / (z[pos] * sz)
    sz = np.sqrt(-z[neg])
    c2[neg] = 2.0 * np.sinh(0.5 * sz) ** 2 / -z[neg]
    c3[neg] = (np.sinh(sz) - sz) / (-z[neg] * sz)
    return c2, c3


def _kepler_residual(chi, r0_m, sigma0, alpha, sqrt_mu_dt):
    """F(chi) of the universal Kepler equation and F'(chi) = r(chi) (Vallado 2013 Algorithm 8)."""
    chi2 = chi * chi
    z = alpha * chi2
    c2, c3 = _stumpff_c2_c3(z)
    f_val = sigma0 * chi2 * c2 + (1.0 - alpha * r0_m) * chi2 * chi * c3 + r0_m * chi - sqrt_mu_dt
    r_m = chi2 * c2 + sigma0 * chi * (1.0 - z * c3) + r0_m * (1.0 - z * c2)
    return f_val, r_m, z, c2, c3


def _close_open_brackets(lo, hi, dt_red, r0_m, sigma0, alpha, sqrt_mu_dt):
    """Close the open ends of the non-elliptic brackets of :func:`kepler_propagate`'s chi.

    Doubling up from well below the root: chi <= sqrt(mu) |dt| / rp, and the small-time
    estimate sqrt(mu) dt / r0 is within r0 / rp of that bound. Returns ``(lo, hi)``.
    """
    guess = sqrt_mu_dt / r0_m
    open_hi = ~np.isfinite(hi)
    open_lo = ~np.isfinite(lo)
    trial = guess * 2.0**-20
    trial = np.where(np.abs(trial) >= 1e-280, trial, np.copysign(1e-280, dt_red))  # tiny dt
    trial = np.where(open_hi | open_lo, trial, 0.0)
    for _ in range(200):
        if not (np.any(open_hi) or np.any(open_lo)):
            break
        f_trial = _kepler_residual(trial, r0_m, sigma0, alpha, sqrt_mu_dt)[0]
        # dt > 0 (upper end open): F(trial) < 0 is a new lower end, F >= 0 closes the bracket.
        lo = np.where(open_hi & (f_trial < 0.0), trial, lo)
        hi = np.where(open_hi & (f_trial >= 0.0), trial, hi)
        hi = np.where(open_lo & (f_trial > 0.0), trial, hi)
        lo = np.where(open_lo & (f_trial <= 0.0), trial, lo)
        open_hi = ~np.isfinite(hi)
        open_lo = ~np.isfinite(lo)
        trial = np.where(open_hi | open_lo, 2.0 * trial, trial)
    return lo, hi


def kepler_propagate(r0_eci_m, v0_eci_m_s, dt_s, mu_m3_s2=MU_EARTH_m3_s2, max_iter=100):
    """Two-body state after ``dt_s`` by universal-variable Kepler propagation.

    Parameters
    ----------
    r0_eci_m : (3,) or (3, N) ndarray, m
        Initial position.
    v0_eci_m_s : (3,) or (3, N) ndarray, m/s
        Initial inertial velocity.
    dt_s : float or (N,) ndarray, s
        Time of flight, either sign; broadcasts against the trailing axis of the state.
    mu_m3_s2 : float, m^3/s^2
        Gravitational parameter.
    max_iter : int
        Iteration cap of the root finder (bisection steps included).

    Returns
    -------
    r_eci_m : (3,) or (3, N) ndarray, m
        Position at ``dt_s``.
    v_eci_m_s : (3,) or (3, N) ndarray, m/s
        Inertial velocity at ``dt_s``.

    Notes
    -----
    Solves the universal Kepler equation (Vallado 2013 Algorithm 8, KEPLER; Curtis 2014
    Algorithm 3.4), with ``alpha = 2/r0 - v0^2/mu`` and ``sigma0 = r0.v0 / sqrt(mu)``::

        sqrt(mu) dt = sigma0 chi^2 c2(z) + (1 - alpha r0) chi^3 c3(z) + r0 chi,  z = alpha chi^2,

    then ``r = f r0 + g v0``, ``v = fdot r0 + gdot v0`` with ``f = 1 - chi^2 c2 / r0``,
    ``g = dt - chi^3 c3 / sqrt(mu)``, ``fdot = sqrt(mu) chi (z c3 - 1) / (r r0)``,
    ``gdot = 1 - chi^2 c2 / r``. For elliptic orbits ``dt`` is first reduced to within half a
    period, which brackets the root in ``|chi| <= 2 pi / sqrt(alpha)``; hyperbolic and
    parabolic roots are bracketed by doubling. The right-hand side increases monotonically
    (its derivative is ``r > 0``), so a safeguarded Newton iteration (bisection whenever a
    Newton step leaves the bracket or converges slowly) converges for any ``dt``; an element
    that has not converged to ``|d chi| <= 1e-14 |chi|`` within ``max_iter`` iterations comes
    back NaN. Two-body motion only; rectilinear orbits through the centre (``r -> 0``) are not
    supported, nor hyperbolic arcs so long that ``cosh`` overflows (``|dF| > 700``).
    """
    r0 = _as_vec3(r0_eci_m, "r0_eci_m")
    v0 = _as_vec3(v0_eci_m_s, "v0_eci_m_s")
    dt = np.asarray(dt_s, dtype=float)
    shape, (r0, v0) = _broadcast_vec3([r0, v0], [dt.shape])
    r0 = r0.reshape(3, -1)
    v0 = v0.reshape(3, -1)
    dt = np.broadcast_to(dt, shape).reshape(-1)

    sqrt_mu = math.sqrt(mu_m3_s2)
    r0_m = np.sqrt(_dot(r0, r0))
    sigma0 = _dot(r0, v0) / sqrt_mu
    alpha = 2.0 / r0_m - _dot(v0, v0) / mu_m3_s2
    elliptic = alpha > 0.0

    # Elliptic: reduce dt to [-T/2, T/2]; chi(+-T) = +-2 pi / sqrt(alpha) brackets the root.
    alpha_ell = np.where(elliptic, alpha, 1.0)
    period_s = _TWO_PI / (sqrt_mu * alpha_ell**1.5)
    dt_red = np.where(elliptic, dt - np.round(dt / period_s) * period_s, dt)
    sqrt_mu_dt = sqrt_mu * dt_red
    chi_span = np.where(elliptic, _TWO_PI / np.sqrt(alpha_ell), np.inf)
    lo = np.where(elliptic, -chi_span, np.where(dt_red < 0.0, -np.inf, 0.0))
    hi = np.where(elliptic, chi_span, np.where(dt_red > 0.0, np.inf, 0.0))

    lo, hi = _close_open_brackets(lo, hi, dt_red, r0_m, sigma0, alpha, sqrt_mu_dt)

    # Safeguarded Newton (rtsafe, Press et al. 2007 Sec. 9.4): bisect when a Newton step leaves
    # the bracket or does not halve the step before last. Start from Vallado's elliptic guess
    # chi0 = sqrt(mu) alpha dt, or mid-bracket.
    chi = np.where(elliptic, sqrt_mu_dt * alpha, 0.5 * (lo + hi))
    chi = np.clip(chi, lo, hi)
    step_old = hi - lo
    step = step_old
    converged = np.zeros(chi.shape, dtype=bool)
    for _ in range(max_iter):
        f_val, r_m, _, _, _ = _kepler_residual(chi, r0_m, sigma0, alpha, sqrt_mu_dt)
        lo = np.where(f_val < 0.0, chi, lo)
        hi = np.where(f_val > 0.0, chi, hi)
        newton = chi - f_val / r_m
        bisect = (
            ~np.isfinite(newton)
            | (newton < lo)
            | (newton > hi)
            | (np.abs(2.0 * f_val) > np.abs(step_old * r_m))
        )
        new_chi = np.where(bisect, 0.5 * (lo + hi), newton)
        new_chi = np.where(f_val == 0.0, chi, new_chi)
        step_old = step
        step = new_chi - chi
        chi = new_chi
        converged = np.abs(step) <= 1e-14 * np.abs(chi) + 1e-300
        if np.all(converged):
            break
    chi = np.where(converged, chi, np.nan)

    _, r_m, z, c2, c3 = _kepler_residual(chi, r0_m, sigma0, alpha, sqrt_mu_dt)
    chi2 = chi * chi
    f = 1.0 - chi2 * c2 / r0_m
    g = dt_red - chi2 * chi * c3 / sqrt_mu
    fdot = sqrt_mu * chi * (z * c3 - 1.0) / (r_m * r0_m)
    gdot = 1.0 - chi2 * c2 / r_m
    r_new = f * r0 + g * v0
    v_new = fdot * r0 + gdot * v0
    return r_new.reshape((3,) + shape), v_new.reshape((3,) + shape)
