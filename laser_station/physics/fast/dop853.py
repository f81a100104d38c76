"""Dormand-Prince 8(5,3): coefficients, one step, step-size control and dense output, compiled.

DOP853 with Hairer's coefficients and step control (Hairer, Norsett & Wanner 1993, *Solving
Ordinary Differential Equations I*, Sec. II.5 and II.10; the coefficient values are those of
Hairer's ``dop853.f`` as transcribed in SciPy's ``dop853_coefficients.py``), with its 7th-order
dense output for event location. The starting step is Hairer's heuristic (Sec. II.4).

The step takes the right-hand side mode of ``forces.rhs``, the number of state components
``n`` and the number ``n_err`` of them that enter the error norm as arguments, so that the
per-step propagator (``held.py``, 6 components) and the reference integrator (``events.py``, 7
with the laser delta-v, plus one per station of a network) share it. A network's per-station
delta-v integrals are stepped but left out of the norm (and of the starting step): they are
diagnostics and must not steer the step, so a network whose stations' forces add up to one
station's force takes that station's steps. The dense output is only used by the reference
integrator, for event location, and is built for its first ``NY`` components.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

from laser_station.physics.fast.forces import MODE_FULL, rhs
from laser_station.physics.fast.model import NY

# Position tolerance atol_m applies to x, y, z; velocity (and the laser delta-v integral) get
# atol_m / ATOL_TIME_s. 1000 s (about one canonical time unit, 849 s) makes a velocity error
# at the tolerance displace the debris by about atol_m over a sixth of an orbit.
ATOL_TIME_s = 1000.0

# Step-size control (Hairer's dop853.f defaults: safe = 0.9, fac1 = 0.333, fac2 = 6, beta = 0).
_SAFE = 0.9
_FAC_MIN = 0.333
_FAC_MAX = 6.0

# --- DOP853 coefficients (Hairer's dop853.f; SciPy dop853_coefficients.py) --------------------
_C = np.array([
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778])

_A = np.zeros((16, 16))
_A[1, 0] = 5.26001519587677318785587544488e-2
_A[2, 0] = 1.97250569845378994544595329183e-2
_A[2, 1] = 5.91751709536136983633785987549e-2
_A[3, 0] = 2.95875854768068491816892993775e-2
_A[3, 2] = 8.87627564304205475450678981324e-2
_A[4, 0] = 2.41365134159266685502369798665e-1
_A[4, 2] = -8.84549479328286085344864962717e-1
_A[4, 3] = 9.24834003261792003115737966543e-1
_A[5, 0] = 3.7037037037037037037037037037e-2
_A[5, 3] = 1.70828608729473871279604482173e-1
_A[5, 4] = 1.25467687566822425016691814123e-1
_A[6, 0] = 3.7109375e-2
_A[6, 3] = 1.70252211019544039314978060272e-1
_A[6, 4] = 6.02165389804559606850219397283e-2
_A[6, 5] = -1.7578125e-2
_A[7, 0] = 3.70920001185047927108779319836e-2
_A[7, 3] = 1.70383925712239993810214054705e-1
_A[7, 4] = 1.07262030446373284651809199168e-1
_A[7, 5] = -1.53194377486244017527936158236e-2
_A[7, 6] = 8.27378916381402288758473766002e-3
_A[8, 0] = 6.24110958716075717114429577812e-1
_A[8, 3] = -3.36089262944694129406857109825
_A[8, 4] = -8.68219346841726006818189891453e-1
_A[8, 5] = 2.75920996994467083049415600797e1
_A[8, 6] = 2.01540675504778934086186788979e1
_A[8, 7] = -4.34898841810699588477366255144e1
_A[9, 0] = 4.77662536438264365890433908527e-1
_A[9, 3] = -2.48811461997166764192642586468
_A[9, 4] = -5.90290826836842996371446475743e-1
_A[9, 5] = 2.12300514481811942347288949897e1
_A[9, 6] = 1.52792336328824235832596922938e1
_A[9, 7] = -3.32882109689848629194453265587e1
_A[9, 8] = -2.03312017085086261358222928593e-2
_A[10, 0] = -9.3714243008598732571704021658e-1
_A[10, 3] = 5.18637242884406370830023853209
_A[10, 4] = 1.09143734899672957818500254654
_A[10, 5] = -8.14978701074692612513997267357
_A[10, 6] = -1.85200656599969598641566180701e1
_A[10, 7] = 2.27394870993505042818970056734e1
_A[10, 8] = 2.49360555267965238987089396762
_A[10, 9] = -3.0467644718982195003823669022
_A[11, 0] = 2.27331014751653820792359768449
_A[11, 3] = -1.05344954667372501984066689879e1
_A[11, 4] = -2.00087205822486249909675718444
_A[11, 5] = -1.79589318631187989172765950534e1
_A[11, 6] = 2.79488845294199600508499808837e1
_A[11, 7] = -2.85899827713502369474065508674
_A[11, 8] = -8.87285693353062954433549289258
_A[11, 9] = 1.23605671757943030647266201528e1
_A[11, 10] = 6.43392746015763530355970484046e-1
_A[12, 0] = 5.42937341165687622380535766363e-2
_A[12, 5] = 4.45031289275240888144113950566
_A[12, 6] = 1.89151789931450038304281599044
_A[12, 7] = -5.8012039600105847814672114227
_A[12, 8] = 3.1116436695781989440891606237e-1
_A[12, 9] = -1.52160949662516078556178806805e-1
_A[12, 10] = 2.01365400804030348374776537501e-1
_A[12, 11] = 4.47106157277725905176885569043e-2
_A[13, 0] = 5.61675022830479523392909219681e-2
_A[13, 6] = 2.53500210216624811088794765333e-1
_A[13, 7] = -2.46239037470802489917441475441e-1
_A[13, 8] = -1.24191423263816360469010140626e-1
_A[13, 9] = 1.5329179827876569731206322685e-1
_A[13, 10] = 8.20105229563468988491666602057e-3
_A[13, 11] = 7.56789766054569976138603589584e-3
_A[13, 12] = -8.298e-3
_A[14, 0] = 3.18346481635021405060768473261e-2
_A[14, 5] = 2.83009096723667755288322961402e-2
_A[14, 6] = 5.35419883074385676223797384372e-2
_A[14, 7] = -5.49237485713909884646569340306e-2
_A[14, 10] = -1.08347328697249322858509316994e-4
_A[14, 11] = 3.82571090835658412954920192323e-4
_A[14, 12] = -3.40465008687404560802977114492e-4
_A[14, 13] = 1.41312443674632500278074618366e-1
_A[15, 0] = -4.28896301583791923408573538692e-1
_A[15, 5] = -4.69762141536116384314449447206
_A[15, 6] = 7.68342119606259904184240953878
_A[15, 7] = 4.06898981839711007970213554331
_A[15, 8] = 3.56727187455281109270669543021e-1
_A[15, 12] = -1.39902416515901462129418009734e-3
_A[15, 13] = 2.9475147891527723389556272149
_A[15, 14] = -9.15095847217987001081870187138

_B = _A[12, :12].copy()

# Error estimators (5th and 3rd order embedded solutions); index 12 (the FSAL stage) is zero in
# both, so the error of a step does not need f(t + h, y_new).
_E3 = np.zeros(12)
_E3[:] = _B
_E3[0] -= 0.244094488188976377952755905512
_E3[8] -= 0.733846688281611857341361741547
_E3[11] -= 0.220588235294117647058823529412e-1
_E5 = np.zeros(12)
_E5[0] = 0.1312004499419488073250102996e-1
_E5[5] = -0.1225156446376204440720569753e+1
_E5[6] = -0.4957589496572501915214079952
_E5[7] = 0.1664377182454986536961530415e+1
_E5[8] = -0.3503288487499736816886487290
_E5[9] = 0.3341791187130174790297318841
_E5[10] = 0.8192320648511571246570742613e-1
_E5[11] = -0.2235530786388629525884427845e-1

# Dense output, coefficients 4..7 (the first three are built from y_old, y_new, f_old, f_new).
_D = np.zeros((4, 16))
_D[0, 0] = -0.84289382761090128651353491142e+1
_D[0, 5] = 0.56671495351937776962531783590
_D[0, 6] = -0.30689499459498916912797304727e+1
_D[0, 7] = 0.23846676565120698287728149680e+1
_D[0, 8] = 0.21170345824450282767155149946e+1
_D[0, 9] = -0.87139158377797299206789907490
_D[0, 10] = 0.22404374302607882758541771650e+1
_D[0, 11] = 0.63157877876946881815570249290
_D[0, 12] = -0.88990336451333310820698117400e-1
_D[0, 13] = 0.18148505520854727256656404962e+2
_D[0, 14] = -0.91946323924783554000451984436e+1
_D[0, 15] = -0.44360363875948939664310572000e+1
_D[1, 0] = 0.10427508642579134603413151009e+2
_D[1, 5] = 0.24228349177525818288430175319e+3
_D[1, 6] = 0.16520045171727028198505394887e+3
_D[1, 7] = -0.37454675472269020279518312152e+3
_D[1, 8] = -0.22113666853125306036270938578e+2
_D[1, 9] = 0.77334326684722638389603898808e+1
_D[1, 10] = -0.30674084731089398182061213626e+2
_D[1, 11] = -0.93321305264302278729567221706e+1
_D[1, 12] = 0.15697238121770843886131091075e+2
_D[1, 13] = -0.31139403219565177677282850411e+2
_D[1, 14] = -0.93529243588444783865713862664e+1
_D[1, 15] = 0.35816841486394083752465898540e+2
_D[2, 0] = 0.19985053242002433820987653617e+2
_D[2, 5] = -0.38703730874935176555105901742e+3
_D[2, 6] = -0.18917813819516756882830838328e+3
_D[2, 7] = 0.52780815920542364900561016686e+3
_D[2, 8] = -0.11573902539959630126141871134e+2
_D[2, 9] = 0.68812326946963000169666922661e+1
_D[2, 10] = -0.10006050966910838403183860980e+1
_D[2, 11] = 0.77771377980534432092869265740
_D[2, 12] = -0.27782057523535084065932004339e+1
_D[2, 13] = -0.60196695231264120758267380846e+2
_D[2, 14] = 0.84320405506677161018159903784e+2
_D[2, 15] = 0.11992291136182789328035130030e+2
_D[3, 0] = -0.25693933462703749003312586129e+2
_D[3, 5] = -0.15418974869023643374053993627e+3
_D[3, 6] = -0.23152937917604549567536039109e+3
_D[3, 7] = 0.35763911791061412378285349910e+3
_D[3, 8] = 0.93405324183624310003907691704e+2
_D[3, 9] = -0.37458323136451633156875139351e+2
_D[3, 10] = 0.10409964950896230045147246184e+3
_D[3, 11] = 0.29840293426660503123344363579e+2
_D[3, 12] = -0.43533456590011143754432175058e+2
_D[3, 13] = 0.96324553959188282948394950600e+2
_D[3, 14] = -0.39177261675615439165231486172e+2
_D[3, 15] = -0.14972683625798562581422125276e+3

# --- The step, its size control, the starting step, the dense output ----------------------------

@njit(cache=True)
def dop853_step(mode, t, y, h, P, fire, a_held, n, n_err, K, y_new, ytmp, rtol, atol_r, atol_v):
    """One DOP853 step from (t, y) with K[0] = f(t, y); returns the error norm of the first
    ``n_err`` components."""
    for s in range(1, 12):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * K[j, i]
            ytmp[i] = y[i] + h * acc
        rhs(mode, t + _C[s] * h, ytmp, P, fire, a_held, K[s])
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        acc = 0.0
        a5 = 0.0
        a3 = 0.0
        for j in range(12):
            kj = K[j, i]
            acc += _B[j] * kj
            a5 += _E5[j] * kj
            a3 += _E3[j] * kj
        yn = y[i] + h * acc
        y_new[i] = yn
        if i < n_err:
            sc = (atol_r if i < 3 else atol_v) + rtol * max(abs(y[i]), abs(yn))
            e5 += (a5 / sc) ** 2
            e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n_err)


@njit(cache=True)
def step_factor(err, rejected):
    """h_new / h from the error norm (Hairer's dop853.f controller with beta = 0)."""
    if err == 0.0:
        return _FAC_MAX
    fac = err ** 0.125 / _SAFE
    q = min(1.0 / _FAC_MIN, max(1.0 / _FAC_MAX, fac))
    if rejected:
        q = max(q, 1.0)
    return 1.0 / q


@njit(cache=True)
def initial_step(mode, t, y, f0, P, fire, a_held, n, rtol, atol_r, atol_v, ytmp, ftmp):
    """Starting step (Hairer et al. 1993, Sec. II.4; SciPy ``select_initial_step``) from the
    first ``n`` components (ftmp holds the whole state's derivative)."""
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = (atol_r if i < 3 else atol_v) + rtol * abs(y[i])
        d0 += (y[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    for i in range(n):
        ytmp[i] = y[i] + h0 * f0[i]
    rhs(mode, t + h0, ytmp, P, fire, a_held, ftmp)
    d2 = 0.0
    for i in range(n):
        sc = (atol_r if i < 3 else atol_v) + rtol * abs(y[i])
        d2 += ((ftmp[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.125
    return min(100.0 * h0, h1)


@njit(cache=True)
def _dense_stages(t, y, f_new, h, P, fire, K, ytmp):
    """The 3 extra stages of the dense output of the last step (SciPy ``_dense_output_impl``)."""
    a_held = np.zeros(3)
    K[12, :] = f_new
    for s in range(13, 16):
        for i in range(NY):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * K[j, i]
            ytmp[i] = y[i] + h * acc
        rhs(MODE_FULL, t + _C[s] * h, ytmp, P, fire, a_held, K[s])


@njit(cache=True)
def _build_dense(y_old, y_new, h, K, F):
    for i in range(NY):
        dy = y_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])
        for m in range(4):
            acc = 0.0
            for j in range(16):
                acc += _D[m, j] * K[j, i]
            F[3 + m, i] = h * acc


@njit(cache=True)
def dense_eval(x, y_old, F, out):
    for i in range(NY):
        acc = 0.0
        for m in range(6, -1, -1):
            acc += F[m, i]
            if (6 - m) % 2 == 0:
                acc *= x
            else:
                acc *= 1.0 - x
        out[i] = y_old[i] + acc


@njit(cache=True)
def make_dense(t, y, t_new, y_new, h, P, fire, a_held, K, F, ytmp, ftmp):
    """DOP853 dense output of the accepted step [t, t + h] into F (first ``NY`` components)."""
    rhs(MODE_FULL, t_new, y_new, P, fire, a_held, ftmp)
    _dense_stages(t, y, ftmp, h, P, fire, K, ytmp)
    _build_dense(y, y_new, h, K, F)
