"""The compiled kernels (physics/fast/) against the numpy modules, and the per-step propagator.

The pairs and their tolerances are the register ``fast.twins.TWINS`` (each with its reason);
each test below draws one of its cases and checks every twin of that case (``check``):

- accelerations: gravity + J2, drag (table density at the ellipsoid or sphere height, co-rotating
  atmosphere) and laser (line of sight from ``frames``) equal the numpy modules';
- the event functions equal ``frames.look_angles`` and ``orbits.perigee_apogee_radius_m``;
- ``fast.look`` and ``fast.line_of_sight`` equal ``frames.look_angles``;
- ``propagate_held`` matches universal-variable Kepler (J2 off), conserves energy up to the work
  of the held acceleration (J2 on), and is bit-for-bit repeatable;
- ``sampling.sample_step`` (a step's dense output) equals the held integration from the step's
  start at each grid time, keeps the grid's rows, and resumes where it stopped.

A public function of physics/fast/ that is neither a twin nor in ``twins.NO_TWIN`` (with its
reason) fails ``test_every_public_kernel_is_registered``.

Model: the thesis baseline (Karampudi 2019): 0.1 kg sphere, R = 5 cm, Cd = 2.2,
Cm = 2e-5 N/W (2 dyne/W), I = 5e5 W/m^2 (50 W/cm^2), Vallado Table 8-4 anchored at
1.66e-10 kg/m^3 at 222 km, station at 60 N 30 E, epsilon = 30 deg.
"""

import importlib
import inspect
import math
from pathlib import Path
import pkgutil

from hypothesis import given, settings
from hypothesis import strategies as st
from numba.core.registry import CPUDispatcher
import numpy as np
import pytest
from thesis_baseline import (  # test/physics/thesis_baseline.py
    ATM,
    CD,
    CM_N_PER_W,
    ROTATION,
    SITE,
    EPSILON_rad,
    G_m2,
    INTENSITY_W_m2,
    MASS_kg,
    RADIUS_m,
    thesis_model,
)

from laser_station.physics import attitude, fast
from laser_station.physics.atmosphere import (
    height_above_ellipsoid_m,
    height_above_sphere_m,
)
from laser_station.physics.constants import (
    MU_EARTH_m3_s2,
    OMEGA_EARTH_WGS84_rad_s,
    R_EARTH_WGS84_m,
)
from laser_station.physics.drag import drag_acceleration_m_s2
from laser_station.physics.fast import sampling, twins
from laser_station.physics.fast.attitude import propagate_split
from laser_station.physics.frames import look_angles
from laser_station.physics.gravity import (
    accel_gravity_m_s2,
    potential_j2_J_kg,
    potential_point_mass_J_kg,
)
from laser_station.physics.laser import laser_force_N
from laser_station.physics.orbits import (
    kepler_propagate,
    orbital_period_s,
    perigee_apogee_radius_m,
)

MM = 1e-3
METER = 1.0
ROOT = Path(__file__).resolve().parents[2]

MODEL = thesis_model()


@pytest.fixture(autouse=True)
def _raise_on_fp_errors():
    # Underflow is exempt: hypothesis's tiny angles and times make harmless subnormals.
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)


def unit(theta, phi):
    return np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi),
                     math.cos(theta)])


# Random LEO states: 100-1500 km above the sphere (the table's last band is extrapolated above
# 1000 km), any direction, speed within 15 % of circular, any velocity direction.
leo_states = st.builds(
    lambda alt, th, ph, s, vth, vph: np.concatenate([
        (R_EARTH_WGS84_m + alt) * unit(th, ph),
        s * math.sqrt(MU_EARTH_m3_s2 / (R_EARTH_WGS84_m + alt)) * unit(vth, vph)]),
    st.floats(100e3, 1500e3), st.floats(0.0, math.pi), st.floats(0.0, 2 * math.pi),
    st.floats(0.85, 1.15), st.floats(0.0, math.pi), st.floats(0.0, 2 * math.pi))
times = st.floats(0.0, 2.0e5)


def rel_err(a, b):
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b))


# --- The register of twins (fast.twins.TWINS), case by case --------------------------------

TWIN = {t.name: t for t in twins.TWINS}


def check(case, pairs):
    """Every twin of ``case`` in the register, and no other, holds on ``pairs`` (name ->
    (compiled, numpy))."""
    assert sorted(pairs) == sorted(t.name for t in twins.TWINS if t.case == case)
    for name, (got, want) in pairs.items():
        t = TWIN[name]
        assert t.holds(got, want), (name, t.error(got, want), t.tolerance, t.unit, t.why)


# The cases of the register this file draws (the rest: test/unit/test_coast_kernels.py).
CASES = ("leo state", "gain", "band edges", "held step", "orbit of steps", "random look",
         "sampled step", "attitude steps")


@settings(max_examples=300, deadline=None)
@given(y=leo_states, t_s=times, ellipsoid=st.booleans(), corotating=st.booleans())
def test_twins_on_leo_states(y, t_s, ellipsoid, corotating):
    omega = OMEGA_EARTH_WGS84_rad_s if corotating else 0.0
    model = thesis_model(height_on_ellipsoid=ellipsoid, omega_atmosphere_rad_s=omega)
    r, v = y[:3], y[3:]
    g, d, la = fast.accel_components(t_s, y, model, firing=True)
    h_m = height_above_ellipsoid_m(r) if ellipsoid else height_above_sphere_m(r)
    d_np = drag_acceleration_m_s2(r, v, ATM.density_kg_m3(h_m), CD, math.pi * RADIUS_m**2,
                                  MASS_kg, omega)
    r_station_eci, _ = ROTATION.station_state_eci(SITE.r_ecef_m, t_s)
    k = (r - r_station_eci) / np.linalg.norm(r - r_station_eci)
    ev = fast.event_values(t_s, y, MODEL, t_timer_s=t_s + 5.0, t_end_s=t_s - 2.0)
    look = look_angles(r, v, SITE, ROTATION, t_s)
    rp_m, _ = perigee_apogee_radius_m(r, v)
    check("leo state", {
        "gravity": (g, accel_gravity_m_s2(r, j2_enabled=True)),
        "drag": (d, d_np),
        "drag accel": (fast.drag_accel_m_s2(r, v, model), d_np),
        "laser": (la, laser_force_N(CM_N_PER_W, INTENSITY_W_m2, G_m2, k) / MASS_kg),
        "event elevation": (ev[0], look.elevation_rad - EPSILON_rad),
        "event range rate": (ev[1], look.range_rate_m_s),
        "event perigee": (ev[3], rp_m - MODEL.perigee_target_m),
        "perigee radius": (fast.perigee_radius_m(y, MU_EARTH_m3_s2), rp_m)})
    # Drag only removes energy from the motion relative to the air.
    v_rel = v - np.cross([0.0, 0.0, omega], r)
    assert float(np.dot(d, v_rel)) < 0.0
    total = fast.accel_total_m_s2(t_s, y, model, firing=True)
    np.testing.assert_allclose(total, g + d + la, rtol=0, atol=1e-15 * np.linalg.norm(g))
    g_off, _, la_off = fast.accel_components(t_s, y, model, firing=False)
    assert np.all(la_off == 0.0) and np.array_equal(g_off, g)
    # The timers' event functions: time to the timer and past the end.
    assert ev[2] == pytest.approx(-5.0, abs=1e-9) and ev[4] == pytest.approx(2.0, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(y=leo_states, t_s=times, gain=st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9))
def test_twins_on_a_laser_gain_matrix(y, t_s, gain):
    # A non-symmetric gain tells gain @ k from gain.T @ k (physical area matrices are symmetric).
    gain_m_s2 = np.reshape(gain, (3, 3))
    model = thesis_model(laser_gain_m_s2=gain_m_s2)
    _, _, la = fast.accel_components(t_s, y, model, firing=True)
    r_station_eci, _ = ROTATION.station_state_eci(SITE.r_ecef_m, t_s)
    k = (y[:3] - r_station_eci) / np.linalg.norm(y[:3] - r_station_eci)
    check("gain", {"laser gain": (la, gain_m_s2 @ k)})


def test_twins_at_the_band_edges():
    # Largest base <= h; the first band below the table, the last band extrapolated above it.
    def rho_at_height(h_m):
        r = np.array([0.0, 0.0, 0.0]) + (R_EARTH_WGS84_m + h_m) * np.array([1.0, 0.0, 0.0])
        return fast.density_kg_m3(r, thesis_model(height_on_ellipsoid=False))

    for h_m in (-5e3, 0.0, 24_999.0, 25e3, 199_999.0, 200e3, 222e3, 1000e3, 1500e3):
        check("band edges", {"density": (rho_at_height(h_m), float(ATM.density_kg_m3(h_m)))})
    assert rho_at_height(222e3) == pytest.approx(1.66e-10, rel=1e-12)  # the thesis's anchor


def test_force_model_rejects_bad_shapes():
    with pytest.raises(ValueError, match="laser_gain_m_s2"):
        thesis_model(laser_gain_m_s2=np.eye(2))
    with pytest.raises(ValueError, match="increase"):
        thesis_model(atm_base_altitude_m=[0.0, 0.0], atm_base_density_kg_m3=[1.0, 1.0],
                     atm_scale_height_m=[1.0, 1.0])


# --- propagate_held ---------------------------------------------------------------------------

KEPLER = thesis_model(j2=0.0)
ZERO3 = np.zeros(3)


@settings(max_examples=150, deadline=None)
@given(y=leo_states, dt_s=st.floats(0.1, 30.0))
def test_twins_over_one_held_step(y, dt_s):
    y1 = fast.propagate_held(y, dt_s, ZERO3, KEPLER)
    r_k, v_k = kepler_propagate(y[:3], y[3:], dt_s)
    check("held step", {"held step position": (y1[:3], r_k), "held step velocity": (y1[3:], v_k)})


def test_twins_over_an_orbit_of_held_steps():
    r0 = (R_EARTH_WGS84_m + 222e3) * unit(1.0, 0.3)
    v0 = math.sqrt(MU_EARTH_m3_s2 / np.linalg.norm(r0)) * unit(1.0 + math.pi / 2, 0.3)
    v0 = v0 + 40.0 * unit(0.4, 2.0)  # slightly eccentric
    period_s = float(orbital_period_s(-MU_EARTH_m3_s2 / (
        2.0 * (0.5 * v0 @ v0 - MU_EARTH_m3_s2 / np.linalg.norm(r0)))))
    for step_s in (30.0, 7.3):
        n = int(period_s // step_s)
        y = np.concatenate([r0, v0])
        for _ in range(n):
            y = fast.propagate_held(y, step_s, ZERO3, KEPLER)
        y = fast.propagate_held(y, period_s - n * step_s, ZERO3, KEPLER)
        r_k, _ = kepler_propagate(r0, v0, period_s)
        check("orbit of steps", {"held orbit": (y[:3], r_k)})
        # A whole orbit comes back to the start.
        assert np.linalg.norm(y[:3] - r0) < 1 * METER


def specific_energy(y):
    return (0.5 * float(y[3:] @ y[3:]) + potential_point_mass_J_kg(y[:3])
            + potential_j2_J_kg(y[:3]))


@settings(max_examples=100, deadline=None)
@given(y=leo_states, dt_s=st.floats(0.1, 30.0), a_mag=st.floats(1e-4, 1.0),
       th=st.floats(0.0, math.pi), ph=st.floats(0.0, 2 * math.pi))
def test_propagate_held_energy_gain_is_the_work_of_the_held_acceleration(y, dt_s, a_mag, th,
                                                                         ph):
    # Gravity + J2 is conservative, so Delta E = a_held . Delta r exactly.
    a_held = a_mag * unit(th, ph)
    y1 = fast.propagate_held(y, dt_s, a_held, MODEL)
    work_J_kg = float(a_held @ (y1[:3] - y[:3]))
    gain_J_kg = specific_energy(y1) - specific_energy(y)
    # 1e-6 J/kg: a 1e-10 m/s velocity or 1e-7 m position error (measured: < 1e-7 J/kg, the
    # rounding of E = -3e7 J/kg).
    assert abs(gain_J_kg - work_J_kg) < 1e-6
    # ... and without it the energy does not change.
    y1_free = fast.propagate_held(y, dt_s, ZERO3, MODEL)
    assert abs(specific_energy(y1_free) - specific_energy(y)) < 1e-6


def test_propagate_held_is_bit_identical_and_does_not_touch_its_inputs():
    y0 = np.concatenate([(R_EARTH_WGS84_m + 300e3) * unit(1.1, 0.7),
                         7700.0 * unit(1.1 + math.pi / 2, 0.9)])
    a = np.array([1e-3, -2e-4, 5e-4])
    y0_copy, a_copy = y0.copy(), a.copy()
    outs = [fast.propagate_held(y0, 17.5, a, MODEL) for _ in range(3)]
    outs.append(fast.propagate_held(y0.copy(), 17.5, a.copy(), MODEL.packed))
    assert all(o.tobytes() == outs[0].tobytes() for o in outs)
    assert np.array_equal(y0, y0_copy) and np.array_equal(a, a_copy)
    assert fast.propagate_held(y0, 0.0, a, MODEL).tobytes() == y0.tobytes()
    # Backwards undoes forwards.
    back = fast.propagate_held(outs[0], -17.5, a, MODEL)
    assert np.linalg.norm(back[:3] - y0[:3]) < 1 * MM


def test_twins_on_random_looks():
    """fast.look (the step policy's geometry) and fast.line_of_sight (the tracker's) equal
    frames.look_angles."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        r = rng.normal(size=3)
        r *= 6.6e6 / np.linalg.norm(r)
        v = rng.normal(size=3) * 4000.0
        t = float(rng.uniform(0, 86400))
        la = look_angles(r, v, SITE, ROTATION, t)
        el, rg, rr, vrel = fast.look(t, np.concatenate([r, v]), MODEL)
        g = fast.line_of_sight(t, np.concatenate([r, v]), MODEL)
        check("random look", {
            "look elevation": (el, la.elevation_rad), "look range": (rg, la.range_m),
            "look range rate": (rr, la.range_rate_m_s),
            "look |v_rel|": (vrel, np.linalg.norm(la.v_rel_eci_m_s)),
            "line of sight los": (g[0:3], la.los_eci_m),
            "line of sight v_rel": (g[3:6], la.v_rel_eci_m_s),
            "line of sight elevation": (g[6], la.elevation_rad),
            "line of sight range rate": (g[8], la.range_rate_m_s)})


# --- A step's dense output (sampling.sample_step) ---------------------------------------------

NS = 1_000_000_000


def sampled(los, t0_ns, t1_ns, y0, y1, held, sample_ns, pass_ns, maybe_pass, cap=4000,
            max_rows=10**6):
    """sampling.sample_step's rows over one step, resumed whenever it stops on a full buffer
    of ``cap`` rows (the buffer then emptied into the result, as a caller's growing)."""
    T, Y, EL = np.empty(cap, dtype=np.int64), np.empty((cap, 6)), np.empty((cap, 1))
    out_t, out_y, out_el = [], [], []
    from_ns, y_from = t0_ns, y0.copy()
    while True:
        rows, from_ns = sampling.sample_step(los, t0_ns / NS, t0_ns, t1_ns, y1, held,
                                             MODEL.packed, MODEL.packed, sample_ns, pass_ns,
                                             maybe_pass, max_rows, from_ns, y_from, 0, T, Y,
                                             EL)
        out_t += T[:rows].tolist()
        out_y.append(Y[:rows].copy())
        out_el.append(EL[:rows].copy())
        if from_ns < 0:
            return np.array(out_t, dtype=np.int64), np.concatenate(out_y), np.concatenate(out_el)


@settings(max_examples=60, deadline=None)
@given(y=leo_states, t0_ns=st.integers(0, 2 * 10**16), dt_ns=st.integers(10**9, 600 * NS),
       los=st.booleans(), sample_s=st.sampled_from([7, 30]), pass_s=st.sampled_from([0, 1, 3]),
       maybe_pass=st.booleans(), on_grid=st.booleans(),
       kd=st.floats(0.0, 1e-6), scale=st.floats(0.0, 1e-3), a=st.floats(-1e-5, 1e-5))
def test_twins_over_a_sampled_step(y, t0_ns, dt_ns, los, sample_s, pass_s, maybe_pass, on_grid,
                                   kd, scale, a):
    """A step of up to 600 s from any time to past 2^53 ns (104 days), either held equation
    (the events policy's hold: a held force and its rate, a -kd |v_rel| v_rel drag, the
    station's laser along its line of sight with a scale and its rate; the fixed policy's
    constant acceleration): each row against the held integration from the step's start, its
    elevation against ``look``, its time against Python's ``int / int``; the rows are the
    grid's (the coarse one, and the pass one where the station sees the debris); a row at
    the step's end is the step's end state; resuming after a full buffer changes nothing."""
    sample_ns, pass_ns = sample_s * NS, pass_s * NS
    dt_ns = max(dt_ns, sample_ns)  # a coarse grid time at least
    if on_grid:  # the step ends on the coarse grid
        dt_ns = max(sample_ns, (t0_ns + dt_ns) // sample_ns * sample_ns - t0_ns)
    t1_ns, t0_s = t0_ns + dt_ns, t0_ns / NS
    if los:
        held = np.array([a, -a, 0.5 * a, 1e-3 * a, 0.0, -1e-3 * a, t0_s, kd, 1e-4 * kd, 0.0,
                         scale, 1e-3 * scale])

        def state(dt):
            return fast.propagate_held_los(t0_s, y, dt, held, MODEL)
    else:
        held = np.array([a, -a, 0.5 * a])

        def state(dt):
            return fast.propagate_held(y, dt, held, MODEL)
    y1 = state(dt_ns * 1e-9)
    t, ys, els = sampled(los, t0_ns, t1_ns, y, y1, held, sample_ns, pass_ns, maybe_pass)
    # The grid's rows (the Python rule of sim.dense.TrajectorySampler.step)
    grid = set(range((t0_ns // sample_ns + 1) * sample_ns, t1_ns + 1, sample_ns))
    if maybe_pass and pass_ns:
        grid |= set(range((t0_ns // pass_ns + 1) * pass_ns, t1_ns + 1, pass_ns))
    kept = [tk for tk in sorted(grid) if tk % sample_ns == 0 or
            fast.look(tk / NS, state((tk - t0_ns) * 1e-9), MODEL)[0] >= EPSILON_rad]
    assert t.tolist() == kept
    want = np.array([state((tk - t0_ns) * 1e-9) for tk in kept]).reshape(-1, 6)
    look_el = [[fast.look(tk / NS, yk, MODEL)[0]] for tk, yk in zip(kept, ys)]
    secs = [sampling.seconds_of_ns(tk) for tk in kept + [t0_ns, 2**53 - 1, 2**53 + 1]]
    check("sampled step", {
        "sampled positions": (ys[:, :3], want[:, :3]),
        "sampled velocities": (ys[:, 3:], want[:, 3:]),
        "sampled elevations": (els, np.array(look_el).reshape(-1, 1)),
        "seconds of ns": (secs, [tk / NS for tk in kept + [t0_ns, 2**53 - 1, 2**53 + 1]])})
    if kept and kept[-1] == t1_ns:
        assert ys[-1].tobytes() == y1.tobytes()  # the step's own end state
    # Resumed after every row (a buffer of one): the same rows, bit for bit
    t_1, ys_1, els_1 = sampled(los, t0_ns, t1_ns, y, y1, held, sample_ns, pass_ns, maybe_pass,
                               cap=1)
    assert np.array_equal(t_1, t) and ys_1.tobytes() == ys.tobytes()
    assert els_1.tobytes() == els.tobytes()


def test_seconds_of_ns_is_pythons_division():
    """Random integers from 0 to 2^63 ns, and the neighbours of 2^53: Python's correctly
    rounded ``int / int``, bit for bit."""
    rng = np.random.default_rng(5)
    ts = [int(x) for x in rng.integers(0, 2**63 - 1, size=20000, dtype=np.int64)]
    ts += [int(x) for x in rng.integers(0, 4 * 10**16, size=20000, dtype=np.int64)]
    ts += [2**53 + k for k in range(-1000, 1000)]
    assert all(sampling.seconds_of_ns(t) == t / NS for t in ts)


# --- The register is complete -------------------------------------------------------------

@settings(max_examples=50, deadline=None)
@given(q=st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
           lambda v: sum(x * x for x in v) > 0.01),
       w_rad_s=st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3),
       moments=st.lists(st.floats(1.0, 2.0), min_size=3, max_size=3),
       tau=st.lists(st.floats(-1e-3, 1e-3), min_size=3, max_size=3),
       h_s=st.floats(0.01, 1.0))
def test_twins_over_attitude_steps(q, w_rad_s, moments, tau, h_s):
    # moments in [1, 2] always make a rigid body (each at most the sum of the others).
    q0 = np.array(q) / np.linalg.norm(q)
    inertia = np.array(moments) * 1e-3
    L0 = inertia * np.array(w_rad_s)
    got_q, got_L = propagate_split(q0, L0, inertia, np.array(tau) * 1e-3, h_s, 40)
    want_q, want_L = attitude.split_steps(q0, L0, inertia, h_s, 40, np.array(tau) * 1e-3)
    check("attitude steps", {"attitude split q": (got_q, want_q),
                             "attitude split L": (got_L, want_L)})


def _public_functions() -> set[str]:
    """``module.function`` of every public function of physics/fast/'s modules (compiled or
    not), and the package's own (``warm_up``)."""
    out = set()
    for info in pkgutil.iter_modules(fast.__path__):
        mod = importlib.import_module(f"{fast.__name__}.{info.name}")
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if isinstance(obj, CPUDispatcher) or inspect.isfunction(obj):
                out.add(f"{info.name}.{name}")
    out |= {n for n in fast.__all__ if inspect.isfunction(getattr(fast, n))
            and getattr(fast, n).__module__ == fast.__name__}
    return out


def test_every_public_kernel_is_registered():
    """A public function of physics/fast/ is a twin in the register or has its reason there."""
    public = _public_functions()
    assert {"forces.accel_components", "stepping.plan_coast", "forces.rhs", "warm_up"} <= public
    kernels = {t.kernel for t in twins.TWINS}
    missing = public - kernels - set(twins.NO_TWIN)
    assert not missing, f"add to fast/twins.py (TWINS or NO_TWIN): {sorted(missing)}"
    stale = (kernels | set(twins.NO_TWIN)) - public
    assert not stale, f"no such public function of physics/fast/: {sorted(stale)}"
    assert not kernels & set(twins.NO_TWIN)
    for name, (why, test) in twins.NO_TWIN.items():
        assert why and (ROOT / test).is_file(), (name, test)


def test_every_twin_is_drawn_by_a_cross_check():
    """Each twin's case is one this file draws (``check`` holds its names to the register) or
    the coast runs' (test/unit/test_coast_kernels.py); each has a reason and a measure."""
    assert {t.case for t in twins.TWINS} == set(CASES) | {"coast runs"}
    assert len(TWIN) == len(twins.TWINS)
    for t in twins.TWINS:
        assert t.measure in ("relative", "norm", "max") and t.why and t.tolerance >= 0.0, t
