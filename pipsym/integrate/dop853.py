"""Hairer's DOP853 and the *extended* packed layout it needs: extra dense-output stages and
a second error estimate.

DOP853 is the explicit Runge-Kutta method of order 8 with error estimators of orders 5 and 3
and a continuous extension of order 7 (Hairer, Norsett & Wanner, Solving ODEs I, 2nd ed.,
Sec. II.10; the Fortran code dop853.f). Its coefficients are below; the digits are those of
dop853.f as transcribed in SciPy's ``scipy/integrate/_ivp/dop853_coefficients.py`` (BSD).

*Error estimate.* dop853.f combines the two embedded estimates, err5 = h sum_j (b_j -
b5_j) k_j (order 5) and err3 = h sum_j (b_j - b3_j) k_j (order 3), into
err = err5^2 / sqrt(err5^2 + 0.01 err3^2), which behaves like O(h^8) for small h (the step
controller's exponent is 1/8) and like err5 when the two agree. Here the combination is made
per component (:func:`mixed_error`; the tolerance weight of a component divides err5 and err3
alike, so the per-component ratio needs no tolerance), and the driver's RMS norm of the
result is the controlled error. dop853.f combines the norms instead; both are O(h^8) and
equal for n = 1.

*Dense output.* y(t + theta h) = r0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta)
(r4 + theta (r5 + (1 - theta) (r6 + theta r7)))))) with r0..r3 as for every method
(methods.py) and ``r_{4+k} = h sum_j D[k][j] k_j`` over the 16 derivatives: the 12 stages,
f(t + h, y_new) and 3 extra stages evaluated only when the dense output is wanted
(:func:`extended_rc`: observers, samples, sections), 3 rhs calls per observed step.

*Extended layout* (what :meth:`pipsym.integrate.tableaus.Method.packed` produces for a method
with extra stages; s + 1 columns, the derivatives k_0..k_s): T[0, 0] = 1 marks it (row 0 of
A is empty for every explicit method), T[0, 1] = e extra stages, T[0, 2] = nd extended dense
rows; after the s + 4 standard rows come e rows of the extra stages' a_ij over k_0..k_s, one
*link* row (the e extra nodes, then the couplings a_(q, r) of extra stage q to extra stage r <
q), nd rows of the dense coefficients over k_0..k_s, one row of their coefficients over the
extra stages (row k at columns k e .. k e + e - 1), and the second error row b - b3.

Stages are numbered from 0 as in the packed tableau (:mod:`pipsym.integrate.methods`):
0..11 the twelve stages of the step (stage 11 at c = 1), 12 = f(t + h, y_new) (first same as
last), 13..15 the three extra stages of the dense output, evaluated only when the dense output
is wanted. Rows are sparse: ``{column: coefficient}``.
"""

from __future__ import annotations

import math

from .config import jit, jit_hot

__all__ = ["extended", "extended_rc", "hermite_rows", "method_fields", "mixed_error"]


#: Nodes c_0 .. c_15.
C = (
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
    0.777777777777777777777777777778)

#: a_ij of stages 1..11 (the step) and 13..15 (the dense output); row i: {j: a_ij}, j < i.
A = {
    1: {0: 5.26001519587677318785587544488e-2},
    2: {0: 1.97250569845378994544595329183e-2, 1: 5.91751709536136983633785987549e-2},
    3: {0: 2.95875854768068491816892993775e-2, 2: 8.87627564304205475450678981324e-2},
    4: {0: 2.41365134159266685502369798665e-1, 2: -8.84549479328286085344864962717e-1,
        3: 9.24834003261792003115737966543e-1},
    5: {0: 3.7037037037037037037037037037e-2, 3: 1.70828608729473871279604482173e-1,
        4: 1.25467687566822425016691814123e-1},
    6: {0: 3.7109375e-2, 3: 1.70252211019544039314978060272e-1,
        4: 6.02165389804559606850219397283e-2, 5: -1.7578125e-2},
    7: {0: 3.70920001185047927108779319836e-2, 3: 1.70383925712239993810214054705e-1,
        4: 1.07262030446373284651809199168e-1, 5: -1.53194377486244017527936158236e-2,
        6: 8.27378916381402288758473766002e-3},
    8: {0: 6.24110958716075717114429577812e-1, 3: -3.36089262944694129406857109825,
        4: -8.68219346841726006818189891453e-1, 5: 2.75920996994467083049415600797e1,
        6: 2.01540675504778934086186788979e1, 7: -4.34898841810699588477366255144e1},
    9: {0: 4.77662536438264365890433908527e-1, 3: -2.48811461997166764192642586468,
        4: -5.90290826836842996371446475743e-1, 5: 2.12300514481811942347288949897e1,
        6: 1.52792336328824235832596922938e1, 7: -3.32882109689848629194453265587e1,
        8: -2.03312017085086261358222928593e-2},
    10: {0: -9.3714243008598732571704021658e-1, 3: 5.18637242884406370830023853209,
        4: 1.09143734899672957818500254654, 5: -8.14978701074692612513997267357,
        6: -1.85200656599969598641566180701e1, 7: 2.27394870993505042818970056734e1,
        8: 2.49360555267965238987089396762, 9: -3.0467644718982195003823669022},
    11: {0: 2.27331014751653820792359768449, 3: -1.05344954667372501984066689879e1,
        4: -2.00087205822486249909675718444, 5: -1.79589318631187989172765950534e1,
        6: 2.79488845294199600508499808837e1, 7: -2.85899827713502369474065508674,
        8: -8.87285693353062954433549289258, 9: 1.23605671757943030647266201528e1,
        10: 6.43392746015763530355970484046e-1},
    13: {0: 5.61675022830479523392909219681e-2, 6: 2.53500210216624811088794765333e-1,
        7: -2.46239037470802489917441475441e-1, 8: -1.24191423263816360469010140626e-1,
        9: 1.5329179827876569731206322685e-1, 10: 8.20105229563468988491666602057e-3,
        11: 7.56789766054569976138603589584e-3, 12: -8.298e-3},
    14: {0: 3.18346481635021405060768473261e-2, 5: 2.83009096723667755288322961402e-2,
        6: 5.35419883074385676223797384372e-2, 7: -5.49237485713909884646569340306e-2,
        10: -1.08347328697249322858509316994e-4, 11: 3.82571090835658412954920192323e-4,
        12: -3.40465008687404560802977114492e-4, 13: 1.41312443674632500278074618366e-1},
    15: {0: -4.28896301583791923408573538692e-1, 5: -4.69762141536116384314449447206,
        6: 7.68342119606259904184240953878, 7: 4.06898981839711007970213554331,
        8: 3.56727187455281109270669543021e-1, 12: -1.39902416515901462129418009734e-3,
        13: 2.9475147891527723389556272149, 14: -9.15095847217987001081870187138},
}

#: The weights b_0 .. b_11 of the order-8 solution.
B = {0: 5.42937341165687622380535766363e-2, 5: 4.45031289275240888144113950566,
        6: 1.89151789931450038304281599044, 7: -5.8012039600105847814672114227,
        8: 3.1116436695781989440891606237e-1, 9: -1.52160949662516078556178806805e-1,
        10: 2.01365400804030348374776537501e-1, 11: 4.47106157277725905176885569043e-2}

#: b - b_hat of the order-5 embedded solution (dop853.f ER1 .. ER12).
E5 = {0: 0.1312004499419488073250102996e-1, 5: -0.1225156446376204440720569753e+1,
        6: -0.4957589496572501915214079952, 7: 0.1664377182454986536961530415e+1,
        8: -0.3503288487499736816886487290, 9: 0.3341791187130174790297318841,
        10: 0.8192320648511571246570742613e-1, 11: -0.2235530786388629525884427845e-1}

#: The weights of the order-3 embedded solution (dop853.f BHH1 .. BHH3): b - these is the
#: order-3 error estimate.
BHH = {0: 0.244094488188976377952755905512, 8: 0.733846688281611857341361741547,
       11: 0.220588235294117647058823529412e-1}

#: Rows 4 .. 7 of the continuous extension (dop853.f D4x .. D7x):
#: ``r_{4+k} = h sum_j D[k][j] k_j``.
D = (
    {0: -0.84289382761090128651353491142e+1, 5: 0.56671495351937776962531783590,
        6: -0.30689499459498916912797304727e+1, 7: 0.23846676565120698287728149680e+1,
        8: 0.21170345824450282767155149946e+1, 9: -0.87139158377797299206789907490,
        10: 0.22404374302607882758541771650e+1, 11: 0.63157877876946881815570249290,
        12: -0.88990336451333310820698117400e-1, 13: 0.18148505520854727256656404962e+2,
        14: -0.91946323924783554000451984436e+1, 15: -0.44360363875948939664310572000e+1},
    {0: 0.10427508642579134603413151009e+2, 5: 0.24228349177525818288430175319e+3,
        6: 0.16520045171727028198505394887e+3, 7: -0.37454675472269020279518312152e+3,
        8: -0.22113666853125306036270938578e+2, 9: 0.77334326684722638389603898808e+1,
        10: -0.30674084731089398182061213626e+2, 11: -0.93321305264302278729567221706e+1,
        12: 0.15697238121770843886131091075e+2, 13: -0.31139403219565177677282850411e+2,
        14: -0.93529243588444783865713862664e+1, 15: 0.35816841486394083752465898540e+2},
    {0: 0.19985053242002433820987653617e+2, 5: -0.38703730874935176555105901742e+3,
        6: -0.18917813819516756882830838328e+3, 7: 0.52780815920542364900561016686e+3,
        8: -0.11573902539959630126141871134e+2, 9: 0.68812326946963000169666922661e+1,
        10: -0.10006050966910838403183860980e+1, 11: 0.77771377980534432092869265740,
        12: -0.27782057523535084065932004339e+1, 13: -0.60196695231264120758267380846e+2,
        14: 0.84320405506677161018159903784e+2, 15: 0.11992291136182789328035130030e+2},
    {0: -0.25693933462703749003312586129e+2, 5: -0.15418974869023643374053993627e+3,
        6: -0.23152937917604549567536039109e+3, 7: 0.35763911791061412378285349910e+3,
        8: 0.93405324183624310003907691704e+2, 9: -0.37458323136451633156875139351e+2,
        10: 0.10409964950896230045147246184e+3, 11: 0.29840293426660503123344363579e+2,
        12: -0.43533456590011143754432175058e+2, 13: 0.96324553959188282948394950600e+2,
        14: -0.39177261675615439165231486172e+2, 15: -0.14972683625798562581422125276e+3},
)


#: Error weight of the order-3 estimate in the combination (dop853.f: 0.01).
ERR3_WEIGHT = 0.01


def method_fields() -> dict:
    """The fields of the DOP853 :class:`~pipsym.integrate.tableaus.Method` record."""
    s = 12
    b = tuple(B.get(j, 0.0) for j in range(s))
    return dict(
        name="dop853",
        A=tuple(tuple(A.get(i, {}).get(j, 0.0) for j in range(i)) for i in range(s)),
        b=b, c=C[:s], order=8,
        b_hat=tuple(b[j] - E5.get(j, 0.0) for j in range(s)) + (0.0,), error_order=5,
        b_low=tuple(BHH.get(j, 0.0) for j in range(s)) + (0.0,), estimate_order=7,
        extra_A=tuple(tuple(A[i].get(j, 0.0) for j in range(i)) for i in (13, 14, 15)),
        extra_c=C[13:], dense_ext=tuple(tuple(r.get(j, 0.0) for j in range(16)) for r in D),
        dense_order=7,
    )


# ----------------------------------------------------------------------------------------------
# compiled: the extended layout
# ----------------------------------------------------------------------------------------------


@jit_hot
def extended(T):
    """Whether the packed tableau has the extended layout (module docstring)."""
    return T[0, 0] == 1.0


@jit_hot
def _rows(T):
    """``(e, nd, link, dense0, dense_x, err3)``: the counts and the first rows of the parts
    of the extended layout."""
    s = T.shape[1] - 1
    e = int(T[0, 1])
    nd = int(T[0, 2])
    link = s + 4 + e
    return e, nd, link, link + 1, link + 1 + nd, link + 2 + nd


@jit_hot
def hermite_rows(y, ynew, K, h, s, rc, i):
    """Rows r0 .. r3 of every method's dense output, component i (methods.py): the cubic
    Hermite interpolant on (y, h k_0), (y_new, h k_s)."""
    d = ynew[i] - y[i]
    bspl = h * K[0, i] - d
    rc[0, i] = y[i]
    rc[1, i] = d
    rc[2, i] = bspl
    rc[3, i] = d - h * K[s, i] - bspl


@jit_hot
def _mix(e5, e3):
    """The per-component combination err5 |err5| / sqrt(err5^2 + 0.01 err3^2)."""
    den = math.sqrt(e5 * e5 + ERR3_WEIGHT * e3 * e3)
    return e5 * abs(e5) / den if den > 0.0 else 0.0


@jit
def mixed_error(T, h, K, yerr, e3=None):
    """``yerr`` (the order-5 estimate h sum_j (b_j - b5_j) K[j] on entry) := the per-component
    combination err5 |err5| / sqrt(err5^2 + 0.01 err3^2) with the order-3 estimate err3
    (module docstring). With the workspace ``e3`` (as long as ``yerr``: the tangent loop's
    n k entries) err3 is summed row by row of K, a pass over all entries per stage (the loop
    the compiler vectorizes), instead of component by component; the sums are the same, in
    the same order."""
    s = T.shape[1] - 1
    r3 = _rows(T)[5]
    if e3 is None:
        for i in range(yerr.shape[0]):
            a = 0.0
            for j in range(s + 1):
                a += T[r3, j] * K[j, i]
            yerr[i] = _mix(yerr[i], a * h)
        return
    m = yerr.shape[0]
    for i in range(m):
        e3[i] = 0.0
    for j in range(s + 1):
        c = T[r3, j]
        if c != 0.0:
            for i in range(m):
                e3[i] += c * K[j, i]
    for i in range(m):
        yerr[i] = _mix(yerr[i], e3[i] * h)


@jit
def _extra_stages(rhs, T, p, t, y, h, K, rc):
    """The extra stages of the dense output: derivative q in rc[5 + q], the stage state built
    in rc[4] (both rows are overwritten by :func:`extended_rc` afterwards)."""
    s = T.shape[1] - 1
    e, _nd, link, _d0, _dx, _r3 = _rows(T)
    for q in range(e):
        row = s + 4 + q
        off = e + q * (q - 1) // 2
        for i in range(y.shape[0]):
            a = 0.0
            for j in range(s + 1):
                a += T[row, j] * K[j, i]
            for r in range(q):
                a += T[link, off + r] * rc[5 + r, i]
            rc[4, i] = y[i] + h * a
        rhs(t + T[link, q] * h, rc[4], p, rc[5 + q])


@jit
def extended_rc(rhs, T, p, t, y, ynew, K, h, rc):
    """Dense-output coefficients r0 .. r_{3 + nd} of the step (t, y) -> (t + h, ynew) of an
    extended-layout method (module docstring); evaluates the e extra stages. Needs
    1 <= e <= 3 and nd = e + 1 <= 4 (Method.check). Returns e (the rhs calls)."""
    s = T.shape[1] - 1
    e, nd, _link, d0, dx, _r3 = _rows(T)
    _extra_stages(rhs, T, p, t, y, h, K, rc)
    for i in range(y.shape[0]):
        x0 = rc[5, i]
        x1 = rc[6, i] if e > 1 else 0.0
        x2 = rc[7, i] if e > 2 else 0.0
        hermite_rows(y, ynew, K, h, s, rc, i)
        for r in range(nd):
            a = T[dx, r * e] * x0
            if e > 1:
                a += T[dx, r * e + 1] * x1
            if e > 2:
                a += T[dx, r * e + 2] * x2
            for j in range(s + 1):
                a += T[d0 + r, j] * K[j, i]
            rc[4 + r, i] = h * a
    return e
