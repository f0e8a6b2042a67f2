"""The stability guard of fixed-step tangent runs: is h lambda inside the method's stability
region for every eigenvalue lambda of J along the orbit?

*Why.* An explicit Runge-Kutta step maps a linear mode e^{lambda t} to R(h lambda) times itself,
with R the method's stability polynomial. Outside the stability region |R(h lambda)| > 1 while
the flow's mode decays: the tangent vectors then grow in a direction where the flow contracts,
and the exponents are the discrete map's, not the flow's. The state may look converged (a stiff
mode that lives a few steps, such as the PIP's stick mode during an impact, barely moves it),
the exponents are not: in Fig. 8's region II, RK4 gives lambda_1 = 2.6 at dt = 2.5e-4 and 5.0
at 1.25e-4 where DOPRI5 gives 0.39 (docs/stability.md). Adaptive runs need no guard: the error
control of the state and of the tangent vectors keeps h lambda inside the region.

*The stability region of any explicit method*, from its tableau: R(z) = sum_j g_j z^j with
g_0 = 1, g_j = b^T A^{j-1} 1 (Hairer & Wanner, Solving ODEs II, Sec. IV.2). Along the ray of
angle theta in the left half plane the boundary r(theta) is the first radius with
|R(r e^{i theta})| > 1 (:func:`boundary_table`; RK4: 2.785 on the negative real axis, 2 sqrt 2
on the imaginary one; DOPRI5 3.31, DOP853 6.39 on the real axis). The ratio of an eigenvalue is
h |lambda| / r(arg lambda): above 1 the mode is amplified. Eigenvalues in the right half plane
(growing modes of the flow itself) are not judged.

*Cheaply.* Every ``stability_every`` accepted steps and right after every located switch (stick
phases and contacts start there) the guard evaluates J at the step end and bounds its spectral
radius by the largest Gershgorin row sum. Where h times that exceeds the radius of the largest
half disc inside the region, min r(theta), J is balanced, D^-1 J D (Osborne's algorithm, two
sweeps: similar to J, so the same eigenvalues; without it the contact stiffness rows, Omega_rb^2
~ 1e6, would bound a spectrum of radius ~1e3 by 1e6), and bounded again; only where that still
exceeds it are the eigenvalues computed (LAPACK dgeev through numba's own binding, on the
workspace: no allocation in the loop). The scaling D is kept for the next check, whose first
bound uses it: along an orbit in contact one pass of n^2 products then suffices (measured on
the PIP: the guard at its default interval costs 1-5 % of an RK4 tangent run with 12 vectors,
6-10 % with one, one jac per check against a step's fused jvp products,
benchmarks/results/tangent_guard.md). The per-check value is the exact ratio where computed and
the bound where it suffices, so a recorded ``stability_ratio`` <= 1 means "stable at every
check", and one > 1 is exact: h |lambda| / r(arg lambda) at the worst check, whose eigenvalue
and time are recorded; dt / ratio estimates the largest stable step.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from numba import types
from numba.np.linalg import _LAPACK, ensure_lapack

from .config import jit, jit_hot

__all__ = ["N_ANGLES", "amplification", "boundary_table", "ensure_eigen", "stability_check",
           "stability_polynomial", "stability_rows"]

#: Angles of the tabulated boundary r(theta), uniform over [pi/2, pi].
N_ANGLES = 91
#: An eigenvalue with |Re lambda| <= this times |lambda| counts as on the imaginary axis.
IMAG_TOL = 1e-9

_GEEV = _LAPACK().numba_ez_rgeev(types.float64)  # numba's LAPACK binding (np.linalg.eigvals)
_KIND = ord("d")
_NOVEC = ord("N")


def stability_polynomial(meth: Any) -> np.ndarray:
    """The coefficients g_0 .. g_s of R(z) = sum_j g_j z^j of an explicit Runge-Kutta method
    (:class:`~pipsym.integrate.tableaus.Method`): g_0 = 1, g_j = b^T A^{j-1} 1."""
    s = meth.stages
    A = np.zeros((s, s))
    for i, row in enumerate(meth.A):
        A[i, :len(row)] = [float(a) for a in row]
    b = np.array([float(x) for x in meth.b])
    g, v = [1.0], np.ones(s)
    for _ in range(s):
        g.append(float(b @ v))
        v = A @ v
    return np.array(g)


def _ray(g: np.ndarray, theta: float, r_max: float = 40.0, n_scan: int = 8000) -> float:
    """The first radius along the ray e^{i theta} where |R| > 1: a scan, then bisection."""
    R = np.polynomial.Polynomial(g)
    d = np.exp(1j * theta)
    r = np.linspace(0.0, r_max, n_scan + 1)[1:]
    out = np.flatnonzero(np.abs(R(r * d)) > 1.0 + 1e-13)
    if len(out) == 0:
        return r_max
    lo, hi = (r[out[0] - 1] if out[0] > 0 else 0.0), r[out[0]]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if abs(R(mid * d)) <= 1.0 + 1e-13 else (lo, mid)
    return lo


def boundary_table(meth: Any) -> np.ndarray:
    """r(theta) at the :data:`N_ANGLES` angles theta = pi/2 .. pi (module docstring)."""
    g = stability_polynomial(meth)
    return np.array([_ray(g, th) for th in np.linspace(0.5 * math.pi, math.pi, N_ANGLES)])


def stability_rows(meth: Any) -> np.ndarray:
    """What the compiled guard reads: row 0 the polynomial's coefficients (zero-padded), row 1
    the boundary table (computed once per method: ~60 ms)."""
    return _stability_rows(meth).copy()


@functools.lru_cache(maxsize=32)
def _stability_rows(meth: Any) -> np.ndarray:
    g = stability_polynomial(meth)
    SB = np.zeros((2, max(len(g), N_ANGLES)))
    SB[0, :len(g)] = g
    SB[1, :N_ANGLES] = boundary_table(meth)
    return SB


# ----------------------------------------------------------------------------------------------
# compiled
# ----------------------------------------------------------------------------------------------


@jit_hot
def _row_bound(J, d):
    """max_i sum_j |J_ij| d_j / d_i: the Gershgorin bound on the spectral radius of J scaled
    by the diagonal D = diag(d) (the same eigenvalues); inf if not finite."""
    n = J.shape[0]
    bound = 0.0
    for i in range(n):
        a = 0.0
        for j in range(n):
            a += abs(J[i, j]) * d[j]
        a /= d[i]
        if not a <= bound:
            bound = a  # NaN propagates as "exceeds"
    return bound if math.isfinite(bound) else math.inf


@jit
def _balance(J, d):
    """J <- D^-1 J D, D = diag(d), then two Osborne sweeps on it (module docstring), their
    factors accumulated in d: the same eigenvalues, the off-diagonal row and column sums
    equalized. The next check starts from this d."""
    n = J.shape[0]
    for i in range(n):
        for j in range(n):
            J[i, j] *= d[j] / d[i]
    for _sweep in range(2):
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(J[j, i])
                    r += abs(J[i, j])
            if c > 0.0 and r > 0.0 and c != r:
                f = math.sqrt(r / c)
                d[i] *= f
                for j in range(n):
                    J[j, i] *= f
                    J[i, j] /= f


@jit_hot
def _boundary(SB, re, im):
    """r(arg lambda) by linear interpolation in the table (re <= 0; the upper half plane, the
    region being symmetric about the real axis)."""
    th = math.atan2(abs(im), min(re, 0.0))
    x = (th - 0.5 * math.pi) / (0.5 * math.pi) * (N_ANGLES - 1)
    x = min(max(x, 0.0), N_ANGLES - 1.0)
    i = min(int(x), N_ANGLES - 2)
    w = x - i
    return (1.0 - w) * SB[1, i] + w * SB[1, i + 1]


@jit
def amplification(SB, zr, zi):
    """|R(z)| at z = zr + i zi (Horner on row 0 of ``SB``)."""
    ar = 0.0
    ai = 0.0
    for j in range(SB.shape[1] - 1, -1, -1):
        ar, ai = ar * zr - ai * zi + SB[0, j], ar * zi + ai * zr
    return math.hypot(ar, ai)


@jit
def _eigen_ratio(J, W, E, h, SB, t, ts):
    """The exact ratio max h |lambda| / r(arg lambda) over J's eigenvalues with Re lambda <= 0
    (dgeev on W = J, balanced, in Fortran order; eigenvalues in E[0] + i E[1], E[2] the unused
    eigenvectors); records the worst eigenvalue. Returns -1 when dgeev fails."""
    n = J.shape[0]
    for i in range(n):
        for j in range(n):
            W[j, i] = J[i, j]
    info = _GEEV(_KIND, _NOVEC, _NOVEC, n, W.ctypes, n, E[0].ctypes, E[1].ctypes, E[2].ctypes,
                 1, E[2].ctypes, 1)
    ts.n_eigen_checks += 1
    if info != 0:
        return -1.0
    worst = 0.0
    for i in range(n):
        re, im = E[0, i], E[1, i]
        mag = math.hypot(re, im)
        if re > IMAG_TOL * mag or mag == 0.0:
            continue
        q = h * mag / _boundary(SB, re, im)
        if q > worst:
            worst = q
            if q > ts.stability_ratio:
                ts.stability_t = t
                ts.stability_re = re
                ts.stability_im = abs(im)
    return worst


@jit
def stability_check(jac, t, y, p, h, SB, radius, JW, E, ts):
    """The guard at (t, y) for the step h (module docstring): J into ``JW[:n]``, its Gershgorin
    bound under the last balancing's scaling ``E[3]`` (ones at the start), J balanced anew
    when that exceeds ``radius`` = min r(theta) (in place: the same eigenvalues), and the
    eigenvalues (dgeev, workspace ``JW[n:]``, ``E[:3]``) only when h times the new bound still
    exceeds it. Updates ``ts``: ``stability_ratio`` (max of the per-check
    values), where and for which eigenvalue, the checks and the unstable ones."""
    n = y.shape[0]
    J = JW[:n]
    W = JW[n:]
    jac(t, y, p, J)
    ts.n_stability_checks += 1
    d = E[3]
    q = h * _row_bound(J, d) / radius
    if q == math.inf:
        return  # a non-finite J: the state's runaway check reports the run
    if q > 1.0:
        _balance(J, d)
        for i in range(n):
            E[2, i] = 1.0
        q = h * _row_bound(J, E[2]) / radius
    if q > 1.0:
        e = _eigen_ratio(J, W, E, h, SB, t, ts)
        if e >= 0.0:
            q = e
    if q > ts.stability_ratio:
        ts.stability_ratio = q
    if q > 1.0:
        if ts.n_unstable == 0:
            ts.t_first_unstable = t
        ts.n_unstable += 1


def ensure_eigen() -> None:
    """Check that numba's LAPACK binding is usable (SciPy's cython_lapack; a runtime
    dependency): called before the tangent driver is compiled."""
    ensure_lapack()
