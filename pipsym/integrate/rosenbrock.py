"""Rosenbrock (linearly implicit) Runge-Kutta methods: the compiled step and its linear algebra.

A Rosenbrock method replaces the nonlinear stage equations of an implicit Runge-Kutta method
by one linear solve per stage with the same matrix ``W = I / (h gamma) - J``, ``J`` the
Jacobian ``df/dy`` at the step's start (the kernel's own ``jac``). In the transformed
variables of Hairer & Wanner (Solving ODEs II, Sec. IV.7, eq. (7.25); their ``rodas.f``) the
stages are, for i = 1 .. s,

    Y_i = y + sum_{j<i} a_ij u_j,
    W u_i = f(t + alpha_i h, Y_i) + sum_{j<i} (c_ij / h) u_j + h d_i f_t(t, y),

and the step is ``y_new = y + sum_i m_i u_i`` with the error estimate ``sum_i e_i u_i``. The
time derivative ``f_t`` (the PIP kernels depend on tau through the drive) comes with J from
the kernel's ``jac_dt`` (emitted by ``pipsym derive``: J's structural nonzeros and f_t in one
pass sharing their common subexpressions); for a kernel without it (``HAS_JAC_DT``; e.g. a
hand-written one) J comes from ``jac`` and f_t is a forward difference with the increment of
``rodas.f``, ``sqrt(eps max(1e-5, |t|))``: one more rhs call.

Storage in the driver's arrays (the packed layout of :class:`pipsym.integrate.methods.
RosenbrockMethod`): ``K[0] = f(t, y)`` on entry, ``K[i] = u_i / h`` for i = 1 .. s (so the
stage states are ``y + h sum_j A[i, j] K[j]`` exactly as for an explicit method, and the event
locator's stage checks work unchanged). The dense output is the method's own continuous
extension on the u_i (:func:`rosenbrock_rc`), not the Hermite interpolant on f, which is only
O(|lambda| h) accurate in a stiff direction. The workspace ``Wk`` (allocated once by the
driver, :func:`workspace_rows` rows of ``n``; layout in :func:`jacobian_source`) holds J,
f_t, the factors of W, the pivots and scratch vectors. J and f_t are evaluated once per
starting point (t, y): a rejected or shortened (event location) trial from the same point only
refactors W for its new h.

*Second-order structure.* A mechanical kernel's first n/2 equations are x' = v, so
J = [[0, I], [A, B]]; W is then solved through its n/2 x n/2 Schur complement S
(:func:`factor_w`, :func:`solve_w`): the factorization forms ``S^-1 [A h gamma | I]`` once
(Gauss-Jordan), and each of the s solves is one (n/2) x n product. With ``jac_dt`` the
structure is the kernel's ``SECOND_ORDER_HALF`` (read off the symbolic J at emission); with a
plain ``jac`` it is read off J once per evaluation of J (exact zeros and ones), so any other
kernel takes the full LU.

*Cost* (PIP kernel, 12 states; benchmarks/results/stiff.md): a Rodas5P trial is about
1.2-1.3 us, of which 8 rhs calls and 1 jac_dt call are 0.44 us, the factorization 0.25-0.33 us
and the 8 solves 0.25 us inside the step; the rest is the stage combinations (one fused pass
per stage that skips zero coefficients, :func:`_stage_sums`) and the small per-stage vector
updates. With the forward difference of f_t (and the structure check) instead of ``jac_dt``
a trial costs about 0.11 us more.

*Order reduction.* In the stick band of the regularized friction the slip velocity is a stiff
component that follows a moving quasi-static value: a Prothero-Robinson situation, y' =
lambda (y - g(t)) + g'(t). RODAS4 does not satisfy the Prothero-Robinson order conditions and
its local error drops to about O(h^2) for 1 < |lambda| h < 100 (measured on the PIP kernel,
benchmarks/results/stiff.md); RODAS5P (Steinebach 2023) does, and keeps order 4-5 there.
"""

from __future__ import annotations

import math

import numba

from .config import EPS, jit, jit_hot

__all__ = ["DENSE_ROWS", "factor_w", "jacobian_source", "lu_factor", "lu_solve", "rosenbrock_rc",
           "rosenbrock_trial", "second_order_half", "solve_w", "workspace_rows"]

#: Rows of dense-output coefficients a Rosenbrock tableau carries (the last rows of the packed
#: layout, see :func:`rosenbrock_rc`).
DENSE_ROWS = 3


@numba.njit(error_model="numpy")  # with a Python wrapper: the driver and Python callers
def workspace_rows(n: int) -> int:
    """Rows (of length n) of the Rosenbrock workspace for n states."""
    return 2 * n + 7


@numba.njit(error_model="numpy")
def jacobian_source(Wk, n, source):
    """Record in a zeroed workspace ``Wk`` (:func:`workspace_rows`) which function the
    driver's ``jac`` slot holds (``source``, CONFIG.jac_dt): 0 for ``jac`` (J in full; f_t by
    a forward difference, J's structure read off J), ``1 + m`` for the kernel's ``jac_dt`` (J
    and f_t, only the structural nonzeros written: the rest stays zero) with m its
    ``SECOND_ORDER_HALF`` (:func:`second_order_half`, known at emission).

    Layout: J in rows 0 .. n-1 and f_t in row n (``jac_dt`` writes rows 0 .. n at once), the
    factors of W in n+1 .. 2n, then the pivots, the stage state, the stage right-hand side,
    the point (t, y) of J and its record (t, 1 + m), and ``source``.
    """
    Wk[2 * n + 6, 0] = source


@jit
def lu_factor(a, piv, m):
    """In-place LU factorization of the leading m x m block of ``a`` with partial pivoting
    (Doolittle; the row interchanges in ``piv[:m]`` as floats). The diagonal holds the
    reciprocals 1 / u_kk (the back substitution multiplies instead of dividing). Returns
    False for an exactly singular block.

    The block is addressed inside the full array, not through a slice: a slice ``a[:m, :m]``
    is a non-contiguous view, and the strided indexing through it made a 6 x 6 solve about
    2.5 times slower.
    """
    for k in range(m):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, m):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(m):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        inv = 1.0 / a[k, k]
        a[k, k] = inv
        for i in range(k + 1, m):
            f = a[i, k] * inv
            a[i, k] = f
            if f != 0.0:
                for j in range(k + 1, m):
                    a[i, j] -= f * a[k, j]
    return True


@jit
def lu_solve(lu, piv, b, m):
    """Solve ``A x = b[:m]`` in place (``b[:m]`` becomes x) with the factors of
    :func:`lu_factor` of the leading m x m block."""
    for k in range(m):
        p = int(piv[k])
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(1, m):
        s = b[i]
        for j in range(i):
            s -= lu[i, j] * b[j]
        b[i] = s
    for i in range(m - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, m):
            s -= lu[i, j] * b[j]
        b[i] = s * lu[i, i]


@jit_hot
def _same_point(Wk, n, t, y):
    """Whether J and f_t in the workspace were evaluated at (t, y). The record (t, 1 + the
    structure flag m of :func:`second_order_half`) needs two columns: a one-state system
    re-evaluates J at every trial."""
    info = Wk[2 * n + 5]
    if n < 2 or info[1] == 0.0 or info[0] != t:
        return False
    ref = Wk[2 * n + 4]
    for i in range(n):
        if ref[i] != y[i]:
            return False
    return True


@jit
def _jacobians(rhs, jac, t, y, p, K, Wk):
    """J = df/dy, f_t and J's structure m at (t, y) into the workspace; returns the number of
    rhs evaluations (0 with the kernel's ``jac_dt``, 1 for the forward difference of f_t).

    With ``jac_dt`` m is the kernel's ``SECOND_ORDER_HALF`` (recorded by
    :func:`jacobian_source`); with ``jac`` it is read off J (:func:`second_order_half`). The
    check, 72 compares on the PIP kernel, cost about 60 ns per fresh J inside the step, more
    than its flops: it reads the entries the kernel has just stored.
    """
    n = y.shape[0]
    count = 0
    structure = Wk[2 * n + 6, 0]  # 1 + m with jac_dt (m known statically), else 0
    if structure != 0.0:
        jac(t, y, p, Wk[0:n + 1])  # the kernel's jac_dt: J and f_t in one pass
    else:
        jac(t, y, p, Wk[0:n])
        ft = Wk[n]
        delt = math.sqrt(EPS * max(1e-5, abs(t)))
        rhs(t + delt, y, p, ft)
        for i in range(n):
            ft[i] = (ft[i] - K[0, i]) / delt
        count = 1
        if n >= 2:
            structure = 1.0 + second_order_half(Wk[0:n])
    ref = Wk[2 * n + 4]
    for i in range(n):
        ref[i] = y[i]
    Wk[2 * n + 5, 0] = t
    if n >= 2:
        Wk[2 * n + 5, 1] = structure
    return count


@jit
def second_order_half(J):
    """m = n / 2 if J = [[0, I], [A, B]] exactly (the first m equations are x_i' = v_i, as in
    every mechanical kernel), else 0."""
    n = J.shape[0]
    m = n // 2
    if n < 2 or 2 * m != n:
        return 0
    off = False  # one pass without early exit (vectorizes): the structure is the common case
    for i in range(m):
        for j in range(n):
            off |= J[i, j] != (1.0 if j == m + i else 0.0)
    return 0 if off else m


@jit
def factor_w(J, fac, m, lu, piv):
    """Factor W = fac I - J (fac = 1 / (h gamma)) into ``lu``/``piv``; False if singular.

    Full form (m = 0): the LU factors of W (:func:`lu_factor`). Reduced form, for the
    second-order structure J = [[0, I], [A, B]] (m = n / 2 > 0, see
    :func:`second_order_half`): W u = r is fac u1 - u2 = r1, -A u1 + (fac I - B) u2 = r2, so
    u2 solves the Schur complement system ``S u2 = r2 + A r1 / fac`` with
    ``S = fac I - B - A / fac`` (m x m), and ``u1 = (r1 + u2) / fac``. The m x n matrix
    ``P = S^-1 [A / fac | I]`` (so that ``u2 = P r``) is formed here, once per
    factorization, by Gauss-Jordan elimination on ``[S | A / fac | I]`` (:func:`_gauss_jordan`;
    S in ``lu[:m, :m]``, the right-hand block in ``lu[m:2m]``). Each of the s solves is then
    one m x n product of independent dot products: the stages are sequential, and the
    dependency chain of two triangular substitutions (with their divisions) was what a solve
    cost inside the step (measured on the PIP kernel, m = 6: a Rodas5P trial 160 ns faster
    than with the LU factors of S; benchmarks/README.md, stiff methods).
    """
    n = J.shape[0]
    if m == 0:
        for i in range(n):
            for j in range(n):
                lu[i, j] = -J[i, j]
            lu[i, i] += fac
        return lu_factor(lu, piv, n)
    inv = 1.0 / fac
    for i in range(m):
        for j in range(m):
            a = inv * J[m + i, j]
            lu[i, j] = -J[m + i, m + j] - a
            lu[m + i, j] = a
            lu[m + i, m + j] = 0.0
        lu[i, i] += fac
        lu[m + i, m + i] = 1.0
    return _gauss_jordan(lu, m, n)


@jit
def _gauss_jordan(lu, m, n):
    """``lu[m:2m] <- S^-1 lu[m:2m]`` for S = ``lu[:m, :m]`` (destroyed): elimination below
    the diagonal with partial pivoting, then above it. Row interchanges reorder equations, so
    they act on both blocks alike and need no record. False for an exactly singular S."""
    for k in range(m):
        p = k
        big = abs(lu[k, k])
        for i in range(k + 1, m):
            if abs(lu[i, k]) > big:
                big = abs(lu[i, k])
                p = i
        if big == 0.0:
            return False
        if p != k:
            for j in range(k, m):
                tmp = lu[k, j]
                lu[k, j] = lu[p, j]
                lu[p, j] = tmp
            for j in range(n):
                tmp = lu[m + k, j]
                lu[m + k, j] = lu[m + p, j]
                lu[m + p, j] = tmp
        inv = 1.0 / lu[k, k]
        for j in range(k + 1, m):
            lu[k, j] *= inv
        for j in range(n):
            lu[m + k, j] *= inv
        for i in range(k + 1, m):
            f = lu[i, k]
            if f != 0.0:
                for j in range(k + 1, m):
                    lu[i, j] -= f * lu[k, j]
                for j in range(n):
                    lu[m + i, j] -= f * lu[m + k, j]
    for k in range(m - 1, 0, -1):
        for i in range(k):
            f = lu[i, k]
            if f != 0.0:
                for j in range(n):
                    lu[m + i, j] -= f * lu[m + k, j]
    return True


@jit
def solve_w(J, fac, m, lu, piv, b, w):
    """Solve ``W x = b`` in place with the factors of :func:`factor_w` (``w``: scratch); see
    :func:`_solve_scaled`."""
    _solve_scaled(fac, m, lu, piv, b, w, b, 1.0)


@jit_hot
def _solve_scaled(fac, m, lu, piv, b, w, out, scale):
    """``out = scale x`` for ``W x = b`` with the factors of :func:`factor_w` (``w``: scratch
    of m; ``out`` may be ``b``; ``b`` is overwritten in the full form).

    Reduced form (m > 0): ``x2 = P b`` (P in ``lu[m:2m]``) and ``x1 = (b1 + x2) / fac``
    (from fac x1 - x2 = b1). The stage's K row ``u_i / h`` is written here directly
    (``scale = 1 / h``), not copied and scaled in one more pass.
    """
    n = b.shape[0]
    if m == 0:
        lu_solve(lu, piv, b, n)
        for k in range(n):
            out[k] = b[k] * scale
        return
    for i in range(m):
        acc = 0.0
        for j in range(n):
            acc += lu[m + i, j] * b[j]
        w[i] = acc
    c = scale / fac
    for i in range(m):
        out[i] = (b[i] + w[i]) * c
        out[m + i] = w[i] * scale


@jit
def rosenbrock_rc(T, y, ynew, K, h, rc):
    """Dense-output coefficients of a Rosenbrock step in the driver's layout (methods.py).

    The method's own continuous extension (Hairer & Wanner, Sec. IV.7, the CONTRO of
    ``rodas.f``; Steinebach's Rodas5P) is

        y(t + theta h) = (1 - theta) y + theta (y_new + (1 - theta) (k_1 + theta (k_2
                         + theta k_3))),    k_r = sum_i H_ri u_i,

    built from the stage increments u_i, not from f. A Hermite interpolant on f(t, y) and
    f(t + h, y_new) would multiply the state's error in a stiff direction by |lambda| h (the
    friction mode of the stick phase has |lambda| h ~ 10..100) and is not used. In the layout
    ``r0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta) r4)))`` this is ``r2 = k_1``,
    ``r3 = k_2 + k_3``, ``r4 = -k_3``. The H rows are the last :data:`DENSE_ROWS` rows of T
    (columns 1 .. s: the stages; a method with two rows has ``k_3 = 0``).
    """
    s = T.shape[1] - 2
    r = T.shape[0] - DENSE_ROWS
    for i in range(y.shape[0]):
        k1 = 0.0
        k2 = 0.0
        k3 = 0.0
        for j in range(1, s + 1):
            u = h * K[j, i]
            k1 += T[r, j] * u
            k2 += T[r + 1, j] * u
            k3 += T[r + 2, j] * u
        rc[0, i] = y[i]
        rc[1, i] = ynew[i] - y[i]
        rc[2, i] = k1
        rc[3, i] = k2 + k3
        rc[4, i] = -k3


@jit
def rosenbrock_trial(rhs, jac, T, t, y, h, p, K, ynew, yerr, Wk):
    """One trial step of the packed Rosenbrock method ``T`` from (t, y) of size h.

    Same contract as :func:`pipsym.integrate.methods.trial`: ``K[0] = f(t, y)`` on entry; fills
    K[1..s] (= u_i / h), ``ynew``, ``K[s + 1] = f(t + h, ynew)`` and ``yerr``. Returns the
    number of rhs evaluations. A singular W (h gamma an exact inverse eigenvalue of J) gives a
    NaN step, which the error control rejects.

    The stage states are updated from the previous one (:func:`_stage_sums`): in a stiffly
    accurate method (RODAS4, RODAS5P) the last stages and the step end differ from the stage
    before by a single increment u_j (``Y_7 = Y_6 + u_6``, ..., ``y_new = Y_s + u_s``,
    error ``u_s``), so a third of the stage combinations' work drops out.
    """
    S = T.shape[1] - 1  # K rows: 0, the s stages, S = s + 1 the step end
    s = S - 1
    n = y.shape[0]
    r = S + 4  # first row of the c_ij (T layout: tableaus.RosenbrockMethod.packed)
    gamma = T[r + s, 0]
    count = 0
    if not _same_point(Wk, n, t, y):
        count += _jacobians(rhs, jac, t, y, p, K, Wk)
    ft = Wk[n]
    lu = Wk[n + 1:2 * n + 1]
    ys = Wk[2 * n + 2]
    v = Wk[2 * n + 3]
    fac = 1.0 / (h * gamma)
    m = int(Wk[2 * n + 5, 1]) - 1 if n >= 2 else 0
    hd = h * T[r + s, 1]
    for k in range(n):  # stage 1 (Y_1 = y), before the factorization reads the fresh J: -16 ns
        ys[k] = y[k]
        v[k] = K[0, k] + hd * ft[k]
    ok = factor_w(Wk[0:n], fac, m, lu, Wk[2 * n + 1])
    inv_h = 1.0 / h if ok else math.nan
    for i in range(1, s + 1):
        if i > 1:
            hd = h * T[r + s, i]
            # Y_i into ys (from Y_(i-1)), sum_j c_ij K[j] into K[i] (not yet written: scratch)
            _stage_sums(h, T, i, r + i - 1, K, i, ys, K[i])
            rhs(t + T[S + 2, i] * h, ys, p, v)
            count += 1
            for k in range(n):
                v[k] += K[i, k] + hd * ft[k]
        # yerr: scratch until the step's end
        _solve_scaled(fac, m, lu, Wk[2 * n + 1], v, yerr, K[i], inv_h)
    for k in range(n):
        ynew[k] = ys[k]
    _stage_sums(h, T, S, S + 1, K, S, ynew, yerr)
    for k in range(n):
        yerr[k] *= h
    rhs(t + h, ynew, p, K[S])
    return count + 1


@jit_hot
def _stage_sums(h, T, row_a, row_b, K, ncols, ys, out_b):
    """``ys += h sum_j (T[row_a, j] - T[row_a - 1, j]) K[j]`` (the state of stage row_a from
    that of the stage before, or the step's end from the last stage's state) and ``out_b =
    sum_j T[row_b, j] K[j]`` (the stage's c_ij sum, or the error estimate), 1 <= j < ncols,
    in one pass over the rows of K that skips the zero coefficients of either sum.

    The two sums share each row's loads and one loop; done as two separate passes (each with
    its own loop and alias checks on K's rows) they cost about as much as the rhs calls of
    the step. A row of K whose coefficients are both zero is not read: the difference rows of
    a stiffly accurate method are single ones, and its error row is ``e_s`` alone.
    """
    n = ys.shape[0]
    for k in range(n):
        out_b[k] = 0.0
    for j in range(1, ncols):
        a = h * (T[row_a, j] - T[row_a - 1, j])
        b = T[row_b, j]
        if a != 0.0 and b != 0.0:
            for k in range(n):
                x = K[j, k]
                ys[k] += a * x
                out_b[k] += b * x
        elif a != 0.0:
            for k in range(n):
                ys[k] += a * K[j, k]
        elif b != 0.0:
            for k in range(n):
                out_b[k] += b * K[j, k]
