"""Compiled integrators with event location and in-loop observers, over the kernel contract.

The integrators know nothing about the PIP model: they take a kernel module's compiled
``rhs``, ``events`` and ``outputs`` (``f(t, y, p, out)``, docs/ARCHITECTURE.md) and run
entirely in numba. Two methods:

``"rk4"``
    Classical fixed-step Runge-Kutta (the paper's method). Event location is optional and off
    by default.
``"dopri5"``
    Dormand-Prince 5(4) with Hairer's PI step control, FSAL, the 4th-order continuous extension
    (dense output) and event location (on by default). ``adaptive=False`` runs it with a fixed
    step, which is how its order is measured.

Design notes
------------
*Compilation and caching.* One driver, compiled once for every kernel: the kernel functions are
passed as numba first-class functions (``types.FunctionType``) with an explicit signature, so
the driver's cache key does not depend on which kernel is used. (Passing dispatchers as
plain arguments specialises the driver on the dispatcher *object*; numba then misses the cache
in every new process and writes a new cache entry each time.) The driver is compiled lazily on
the first call and cached on disk (``cache=True``). All compiled code the driver uses lives
in this file on purpose: numba checks only the cached function's own source file when it
decides whether a cache entry is stale, so a compiled helper in another module could be
edited and the old cached driver would still be loaded.

*Event location* (switching functions ``events``; a change of side, value > 0 or not, is a
switch). The right-hand side jumps across a switching surface, so an RK step whose stages
sample both sides has an O(h) local error whatever the method's order. After each trial step
the event values at the step end are compared with the step start; on a change:

1. The earliest switch on the trial's dense output (DOPRI5's 4th-order extension, or the cubic
   Hermite interpolant of RK4) is bracketed by the Illinois method, component by component, so
   that the old-side end of the bracket has *all* components on the old side.
2. The step is *redone* from the step start to that time (a re-step). The interpolated state is
   not used: the interpolant of a step that straddles the switch was built from stages on both
   sides and is only O(h) accurate, and the root found on it is correspondingly rough. The
   re-step's stages lie on the old side, so the method's local order is kept. The step size is
   then refined as a root-finding problem in its own right: phi(h) = g(y_h), the event value at
   the end of the method's step of size h from the fixed step start, bracketed between an
   old-side and a crossing step size; guesses come from the dense output of the latest trial
   that crossed (little polluted: the crossing lies near its end), else from the secant through
   the old-side points, safeguarded by Illinois/bisection. Typically 2-4 re-steps per switch.
3. A re-step whose end is on the old side is also checked at its internal stage states (a stage
   at c = 1, the RK4 k4 or DOPRI5 k6 state, differs from the step's result by O(h^3) and may lie
   across the surface when the step ends close to it). Such a step is pulled back by twice that
   distance and taken as a normal step; the next step meets the surface after a short time,
   where the distance is negligible.
4. The accepted event point lies on the old side within ``1e3 eps max(|t|, h)`` of the surface
   (in time). A small Euler step (the *nudge*) moves the state across, the right-hand side is
   evaluated there (the new branch; the FSAL value is discarded) and integration continues.
   Its error, O(delta |jump|) with delta ~ 1e-13, is far below any tolerance.

Measured on a stiff spring-damper impact oscillator (tests/test_integrate.py): RK4 with location
converges at 4th order, DOPRI5 with a fixed step at 5th order, and adaptive DOPRI5 reaches its
tolerance with fewer evaluations than without location (which is 100x less accurate). A switch
is seen only if the step *end* changes side (as in scipy's solve_ivp): a double crossing inside
one step, or a stage-only crossing, goes unnoticed.

*Zeno guard.* Located switches closer together than ``min_event_gap`` count as rapid; after
``max_rapid_events`` of them in a row (chattering, e.g. a sliding mode) location is suspended for
that many accepted steps, which cross the surface under plain step control (counted in
``n_zeno``), so a run always makes progress.

*Observers* see every observation point (the window start, each accepted step end, each event
point and nudged point) and, through the dense output, interpolated times, so a long run needs
O(1) memory: decimated samples (every k-th point or a uniform ``dt_out`` grid), running extrema
(over the observation points), time averages (trapezoidal rule over the observation points:
2nd order in the step, exact for outputs constant between switches, such as a contact
indicator, since the jump at a located switch falls in the nudge interval), unwrapped angle
outputs and their mean rates, Poincare samples (stroboscopic, or section crossings located on
the dense output), event records, all after a transient ``t_transient``.

*Two compiled variants.* The driver is compiled "full" and "lite" (without the event-location
code, for runs that do not locate switches, such as the paper's plain RK4), from one source.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from numba import types

__all__ = [
    "METHODS",
    "RawResult",
    "SimulationError",
    "driver",
    "integrate",
    "warmup",
]

METHODS = ("rk4", "dopri5")

_EPS = 2.220446049250313e-16
_TWO_PI = 2.0 * math.pi
_RUNNING = 2

# method codes
_RK4 = 0
_DOPRI5 = 1

# event modes
_EV_OFF = 0
_EV_DETECT = 1
_EV_LOCATE = 2

# failure codes (status -1)
FAIL_NONE = 0
FAIL_NONFINITE = 1
FAIL_RUNAWAY = 2
FAIL_UNDERFLOW = 3
FAIL_MAX_STEPS = 4

# float configuration
_FC_T0 = 0
_FC_T_END = 1
_FC_DT = 2  # fixed step, or the initial step of the adaptive method (0: automatic)
_FC_RTOL = 3
_FC_H_MAX = 4
_FC_H_MIN = 5
_FC_RUNAWAY = 6
_FC_TTOL = 7
_FC_T_OBS = 8
_FC_DT_OUT = 9
_FC_STROBE_T = 10
_FC_STROBE_PHASE = 11
_FC_SECTION_VALUE = 12
_FC_EVENT_GAP = 13
_FC_SIZE = 14

# integer configuration
_IC_METHOD = 0
_IC_ADAPTIVE = 1
_IC_EVMODE = 2
_IC_MAX_STEPS = 3
_IC_EVERY = 4
_IC_SECTION_IDX = 5
_IC_SECTION_DIR = 6
_IC_TRACK_OUT = 7
_IC_MAX_RAPID = 8
_IC_SIZE = 9

# integer statistics / observer state
_IS_STATUS = 0
_IS_FAIL = 1
_IS_NSTEPS = 2
_IS_NREJ = 3
_IS_NRHS = 4
_IS_NEV = 5
_IS_NEV_DROP = 6
_IS_NSAMP = 7
_IS_NSAMP_DROP = 8
_IS_NPOINC = 9
_IS_NPOINC_DROP = 10
_IS_NZENO = 11
_IS_NNUDGE_FAIL = 12
_IS_STARTED = 14
_IS_EVERY_CNT = 15
_IS_GRID_K = 16
_IS_STROBE_K = 17
_IS_NEV_LOC = 18
_IS_CNT = 19  # two scratch counters
_IS_SIZE = 21

# float statistics / observer state
_FS_T = 0
_FS_T_FAIL = 1
_FS_H = 2
_FS_T_START = 3
_FS_T_PREV = 4
_FS_H_FAIL = 5
_FS_SIZE = 6

# Butcher tableaux, packed into one (11, 7) array: rows 0-6 A, 7 b, 8 b - b_hat (error), 9 c,
# 10 the dense-output coefficients d (DOPRI5: Hairer's CONTD5; RK4: zero, cubic Hermite).
_T_B = 7
_T_E = 8
_T_C = 9
_T_D = 10


def _tableau(method: int) -> np.ndarray:
    T = np.zeros((11, 7))
    if method == _RK4:
        T[1, 0] = 0.5
        T[2, 1] = 0.5
        T[3, 2] = 1.0
        T[_T_B, :4] = (1 / 6, 1 / 3, 1 / 3, 1 / 6)
        T[_T_C, :4] = (0.0, 0.5, 0.5, 1.0)
        return T
    # Dormand-Prince 5(4) (Hairer, Norsett, Wanner; dopri5.f)
    T[1, 0] = 1 / 5
    T[2, :2] = (3 / 40, 9 / 40)
    T[3, :3] = (44 / 45, -56 / 15, 32 / 9)
    T[4, :4] = (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729)
    T[5, :5] = (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656)
    T[_T_B, :6] = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84)
    T[_T_E, :7] = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)
    T[_T_C, :6] = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0)
    T[_T_D, :7] = (-12715105075 / 11282082432, 0.0, 87487479700 / 32700410799,
                   -10690763975 / 1880347072, 701980252875 / 199316789632,
                   -1453857185 / 822651844, 69997945 / 29380423)
    return T


# PI step control (Hairer's dopri5 defaults)
_SAFE = 0.9
_FACC1 = 5.0  # 1 / fac1, fac1 = 0.2: the step shrinks at most 5x
_FACC2 = 0.1  # 1 / fac2, fac2 = 10: the step grows at most 10x
_BETA = 0.04
_EXPO1 = 0.2 - 0.75 * _BETA

# rows of the event-value workspace G (m columns)
_G0 = 0  # at the current point
_G1 = 1  # at the trial end
_GA = 2  # root bracket, old side
_GB = 3  # root bracket, new side
_GM = 4  # root-finder probe
_GS = 5  # stage check
_GN = 6  # after the nudge
_GP = 7  # previous point

# Compiled helpers: no Python wrappers (they are only called from compiled code) and no cache
# of their own (they are compiled into the cached driver).
_jit = numba.njit(error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
# Tiny helpers are inlined by LLVM (``forceinline``); larger ones stay separate functions
# (inlining them at every call site multiplies the compile time for no measurable gain).
_jit_hot = numba.njit(error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True,
                      forceinline=True)

# ----------------------------------------------------------------------------------------------
# small compiled helpers
# ----------------------------------------------------------------------------------------------


@_jit_hot
def _all_finite(y):
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    return True


@_jit_hot
def _flipped(a, b):
    return (a > 0.0) != (b > 0.0) and math.isfinite(a) and math.isfinite(b)


@_jit_hot
def _crossed(ga, gb):
    """Whether any finite component changed side (side = value > 0)."""
    for k in range(ga.shape[0]):
        if _flipped(ga[k], gb[k]):
            return True
    return False


@_jit_hot
def _wrap(d):
    """``d`` reduced to [-pi, pi)."""
    return d - _TWO_PI * math.floor((d + math.pi) / _TWO_PI)


@_jit_hot
def _dense1(rc, theta, i):
    th1 = 1.0 - theta
    return rc[0, i] + theta * (rc[1, i] + th1 * (rc[2, i] + theta * (rc[3, i] + th1 * rc[4, i])))


@_jit
def _dense(rc, theta, out):
    for i in range(out.shape[0]):
        out[i] = _dense1(rc, theta, i)


@_jit
def _build_rc(T, y, ynew, K, h, rc):
    """Dense-output coefficients of the step (t, y) -> (t + h, ynew).

    y(t + theta h) = rc0 + theta (rc1 + (1 - theta) (rc2 + theta (rc3 + (1 - theta) rc4))).
    DOPRI5: its 4th-order continuous extension (CONTD5); RK4 (d = 0): the cubic Hermite
    interpolant on (y, f(y)), (ynew, f(ynew)); ``K[0]``/``K[6]`` hold f at the step ends.
    """
    d0 = T[_T_D, 0]
    d2 = T[_T_D, 2]
    d3 = T[_T_D, 3]
    d4 = T[_T_D, 4]
    d5 = T[_T_D, 5]
    d6 = T[_T_D, 6]
    for i in range(y.shape[0]):
        d = ynew[i] - y[i]
        bspl = h * K[0, i] - d
        rc[0, i] = y[i]
        rc[1, i] = d
        rc[2, i] = bspl
        rc[3, i] = d - h * K[6, i] - bspl
        rc[4, i] = h * (d0 * K[0, i] + d2 * K[2, i] + d3 * K[3, i] + d4 * K[4, i]
                        + d5 * K[5, i] + d6 * K[6, i])


@_jit
def _trial(rhs, T, ns, t, y, h, p, K, ynew, yerr):
    """One trial step from (t, y) of size h; RK4 (``ns`` = 4) or DOPRI5 (``ns`` = 6).

    ``K[0]`` = f(t, y) on entry. Fills the stage derivatives K[1:ns], ``ynew``, ``K[6]`` =
    f(t + h, ynew) (FSAL for DOPRI5; for RK4 the Hermite dense output's end slope and the next
    step's k1) and, for DOPRI5, the error estimate ``yerr``. The stage states are built in
    ``ynew`` and not kept (see :func:`_stage_states`). Returns the number of rhs evaluations.
    """
    n = y.shape[0]
    if ns == 4:
        hh = 0.5 * h
        for i in range(n):
            ynew[i] = y[i] + hh * K[0, i]
        rhs(t + hh, ynew, p, K[1])
        for i in range(n):
            ynew[i] = y[i] + hh * K[1, i]
        rhs(t + hh, ynew, p, K[2])
        for i in range(n):
            ynew[i] = y[i] + h * K[2, i]
        rhs(t + h, ynew, p, K[3])
        h6 = h / 6.0
        for i in range(n):
            ynew[i] = y[i] + h6 * (K[0, i] + 2.0 * (K[1, i] + K[2, i]) + K[3, i])
        rhs(t + h, ynew, p, K[6])
        return 4
    a10 = h * T[1, 0]
    for i in range(n):
        ynew[i] = y[i] + a10 * K[0, i]
    rhs(t + T[_T_C, 1] * h, ynew, p, K[1])
    a20 = h * T[2, 0]
    a21 = h * T[2, 1]
    for i in range(n):
        ynew[i] = y[i] + a20 * K[0, i] + a21 * K[1, i]
    rhs(t + T[_T_C, 2] * h, ynew, p, K[2])
    a30 = h * T[3, 0]
    a31 = h * T[3, 1]
    a32 = h * T[3, 2]
    for i in range(n):
        ynew[i] = y[i] + a30 * K[0, i] + a31 * K[1, i] + a32 * K[2, i]
    rhs(t + T[_T_C, 3] * h, ynew, p, K[3])
    a40 = h * T[4, 0]
    a41 = h * T[4, 1]
    a42 = h * T[4, 2]
    a43 = h * T[4, 3]
    for i in range(n):
        ynew[i] = y[i] + a40 * K[0, i] + a41 * K[1, i] + a42 * K[2, i] + a43 * K[3, i]
    rhs(t + T[_T_C, 4] * h, ynew, p, K[4])
    a50 = h * T[5, 0]
    a51 = h * T[5, 1]
    a52 = h * T[5, 2]
    a53 = h * T[5, 3]
    a54 = h * T[5, 4]
    for i in range(n):
        ynew[i] = (y[i] + a50 * K[0, i] + a51 * K[1, i] + a52 * K[2, i] + a53 * K[3, i]
                   + a54 * K[4, i])
    rhs(t + h, ynew, p, K[5])
    b0 = h * T[_T_B, 0]
    b2 = h * T[_T_B, 2]
    b3 = h * T[_T_B, 3]
    b4 = h * T[_T_B, 4]
    b5 = h * T[_T_B, 5]
    for i in range(n):
        ynew[i] = y[i] + b0 * K[0, i] + b2 * K[2, i] + b3 * K[3, i] + b4 * K[4, i] + b5 * K[5, i]
    rhs(t + h, ynew, p, K[6])
    e0 = h * T[_T_E, 0]
    e2 = h * T[_T_E, 2]
    e3 = h * T[_T_E, 3]
    e4 = h * T[_T_E, 4]
    e5 = h * T[_T_E, 5]
    e6 = h * T[_T_E, 6]
    for i in range(n):
        yerr[i] = (e0 * K[0, i] + e2 * K[2, i] + e3 * K[3, i] + e4 * K[4, i] + e5 * K[5, i]
                   + e6 * K[6, i])
    return 6


@_jit
def _stage_states(T, ns, y, h, K, Y):
    """The internal stage states Y[s] = y + h sum_j a_sj K[j], s = 1 .. ns - 1."""
    for s in range(1, ns):
        for i in range(y.shape[0]):
            a = 0.0
            for j in range(s):
                a += T[s, j] * K[j, i]
            Y[s, i] = y[i] + h * a


# ----------------------------------------------------------------------------------------------
# event location
# ----------------------------------------------------------------------------------------------


@_jit
def _illinois(events, p, rc, t, h, G, j, b, ttol, wy):
    """Bracket the change of side of event component ``j`` on the dense output ``rc`` of the
    step (t, t + h], in theta in [0, b].

    On entry G[_G0] holds the event values at theta = 0 and G[_GB] those at ``b``; on return
    G[_GA]/G[_GB] hold all values at the bracket ends. Illinois (modified regula falsi) with
    bisection whenever it stalls. Returns ``(lo, hi)``, hi - lo <= ttol / h.
    """
    m = G.shape[1]
    tol = max(ttol / h, 4.0 * _EPS)
    a = 0.0
    fa = G[_G0, j]
    fb = G[_GB, j]
    for k in range(m):
        G[_GA, k] = G[_G0, k]
    side_a = fa > 0.0
    kept = 0
    w_check = b - a
    bisect = False
    it = 0
    while b - a > tol and it < 200:
        it += 1
        den = fa - fb
        x = a + (b - a) * (fa / den) if (den != 0.0 and not bisect) else 0.5 * (a + b)
        if not (x > a and x < b):
            x = 0.5 * (a + b)
        _dense(rc, x, wy)
        events(t + x * h, wy, p, G[_GM])
        fx = G[_GM, j]
        if (fx > 0.0) == side_a:
            a = x
            fa = fx
            for k in range(m):
                G[_GA, k] = G[_GM, k]
            if kept == 1:
                fb *= 0.5
            kept = 1
        else:
            b = x
            fb = fx
            for k in range(m):
                G[_GB, k] = G[_GM, k]
            if kept == 2:
                fa *= 0.5
            kept = 2
        if it % 3 == 0:
            bisect = (b - a) > 0.5 * w_check
            w_check = b - a
    return a, b


@_jit
def _section_root(rc, i, value, a, b, tol):
    """theta in [a, b] where the dense output's component i crosses ``value`` (Illinois; the
    secant point of the final bracket)."""
    fa = _dense1(rc, a, i) - value
    fb = _dense1(rc, b, i) - value
    side_a = fa > 0.0
    kept = 0
    w_check = b - a
    bisect = False
    it = 0
    while b - a > tol and it < 200 and fa != 0.0:
        it += 1
        den = fa - fb
        x = a + (b - a) * (fa / den) if (den != 0.0 and not bisect) else 0.5 * (a + b)
        if not (x > a and x < b):
            x = 0.5 * (a + b)
        fx = _dense1(rc, x, i) - value
        if (fx > 0.0) == side_a:
            a = x
            fa = fx
            if kept == 1:
                fb *= 0.5
            kept = 1
        else:
            b = x
            fb = fx
            if kept == 2:
                fa *= 0.5
            kept = 2
        if it % 3 == 0:
            bisect = (b - a) > 0.5 * w_check
            w_check = b - a
    fa = _dense1(rc, a, i) - value
    fb = _dense1(rc, b, i) - value
    if fa != fb:
        return min(max(a + (b - a) * fa / (fa - fb), a), b)
    return 0.5 * (a + b)


@_jit
def _find_root(events, p, rc, t, h, G, ttol, wy):
    """Earliest switch on the dense output of the step (t, t + h].

    G[_G0]/G[_G1]: event values at the step ends (some component changed side). Returns
    ``(lo, hi, k)`` (units of the step): at ``lo`` every component is on its G[_G0] side
    (values in G[_GA]), at ``hi`` component ``k`` has changed side (values in G[_GB]) and
    (hi - lo) h <= ttol. If another component has already switched at ``lo``, [0, lo] is
    searched for it next, so the earliest switch wins.
    """
    m = G.shape[1]
    for k in range(m):
        G[_GB, k] = G[_G1, k]
    hi = 1.0
    lo = 0.0
    kev = -1
    for _pass in range(2 * m + 2):
        j = -1
        for k in range(m):
            if _flipped(G[_G0, k], G[_GB, k]):
                j = k
                break
        if j < 0:
            break
        kev = j
        lo, hi = _illinois(events, p, rc, t, h, G, j, hi, ttol, wy)
        if not _crossed(G[_G0], G[_GA]):
            break
        hi = lo
        for k in range(m):
            G[_GB, k] = G[_GA, k]
    return lo, hi, kev


@_jit
def _locate_step(rhs, events, T, ns, p, t, y, h_try, K, Y, ynew, yerr, rc, G, wy, ttol_user,
                 cnt):
    """Replace a trial step that crosses a switching surface by one that ends on it.

    On entry the trial (t, y) -> (t + h_try, ynew) is in K, ynew, yerr and its end event
    values in G[_G1] (with a side change); Y is workspace for the stage states. The step size
    h is searched so that the method's own step from (t, y) ends on the surface:
    phi(h) = g_k(y_h) is bracketed in [h_lo, h_hi] (h_lo: the end and all internal stages on
    the old side; h_hi: the end crossed). Guesses:
    the earliest root on the dense output of the last trial that crossed, else the secant
    through the last two old-side points; the Illinois rule keeps them in the bracket. If an
    internal stage state crosses while the end does not (the end is then within O(h^3) of the
    surface), the step is pulled back by twice that stage's distance and ends as a normal step;
    the next step, very short, finishes the approach.

    Returns ``(code, h, width, k, slope)``:

    - 1: the step (of size h, in the arrays) ends on the old side within ``width`` (time) of
      the surface; ``k`` is the switching component and ``slope`` its rate;
    - 2: a normal step of size h (in the arrays) ending before the surface;
    - 3: the surface is within the time tolerance of t: no step, only the nudge is needed;
    - 4: no clean step was found (should not happen): the last trial, of size h, stands.

    ``cnt[0]`` accumulates right-hand-side evaluations, ``cnt[1]`` event-function calls.
    """
    m = G.shape[1]
    ttol = max(ttol_user, 16.0 * _EPS * max(abs(t), h_try))
    close = max(ttol_user, 1e3 * _EPS * max(abs(t), h_try))
    h_lo = 0.0
    phi_lo = 0.0
    h_lo2 = 0.0
    phi_lo2 = 0.0
    h_hi = h_try
    phi_hi = 0.0
    kev = -1
    have_lo = False
    crossed_last = True
    h_done = h_try
    h_e = h_try
    h_pull = -1.0
    kept = 0
    collapsed = False
    hi_is_stage = False
    for _it in range(40):
        if crossed_last:
            # the earliest switch on the dense output of the trial that crossed
            _build_rc(T, y, ynew, K, h_done, rc)
            lo, hi, k = _find_root(events, p, rc, t, h_done, G, ttol, wy)
            if k != kev:
                # (another) component switches first: restart its bracket
                kev = k
                phi_hi = G[_G1, kev]
                have_lo = False
                h_lo = 0.0
                phi_lo = G[_G0, kev]
            h_e = lo * h_done
        elif h_pull > 0.0:
            h_e = h_pull
            h_pull = -1.0
        else:
            # secant through the last two old-side points, aiming just short of the surface
            den = phi_lo - phi_lo2
            h_e = h_lo - phi_lo * (h_lo - h_lo2) / den - 0.25 * close if den != 0.0 else -1.0
        if not (h_e > h_lo and h_e < h_hi):
            den = phi_lo - phi_hi
            h_e = h_lo + (h_hi - h_lo) * phi_lo / den if den != 0.0 else 0.5 * (h_lo + h_hi)
            if not (h_e > h_lo and h_e < h_hi):
                h_e = 0.5 * (h_lo + h_hi)
        if h_hi - h_lo <= ttol or t + h_e <= t:
            collapsed = True
            break
        cnt[0] += _trial(rhs, T, ns, t, y, h_e, p, K, ynew, yerr)
        events(t + h_e, ynew, p, G[_G1])
        cnt[1] += 1
        h_done = h_e
        crossed_last = _crossed(G[_G0], G[_G1])
        if crossed_last:
            h_hi = h_e
            hi_is_stage = False
            phi_hi = G[_G1, kev]
            if kept == 2:
                phi_lo *= 0.5
            kept = 2
            continue
        # the end is on the old side: are the internal stages too?
        _stage_states(T, ns, y, h_e, K, Y)
        for s in range(1, ns):
            c = T[_T_C, s]
            events(t + c * h_e, Y[s], p, G[_GS])
            cnt[1] += 1
            if not _crossed(G[_G0], G[_GS]):
                continue
            hp = 0.5 * c * h_e  # an early stage: the trajectory grazes the surface
            if c >= 1.0:
                hp = 0.5 * h_e
                for j in range(m):
                    if _flipped(G[_G0, j], G[_GS, j]):
                        sl = abs(G[_G1, j] - G[_G0, j]) / h_e
                        dev = abs(G[_GS, j] - G[_G1, j])
                        if sl > 0.0:
                            hp = max(hp, h_e - 2.0 * dev / sl)
            h_pull = hp if h_pull < 0.0 else min(h_pull, hp)
        if h_pull > 0.0:
            h_hi = h_e
            hi_is_stage = True
            if h_pull <= h_lo:
                h_pull = 0.5 * (h_lo + h_e)
            if have_lo and h_pull - h_lo < 0.5 * (h_e - h_lo):
                # a clean step that close is already known
                h_pull = -1.0
                break
            continue
        # a clean old-side step
        slope = (G[_G1, kev] - (phi_lo if have_lo else G[_G0, kev])) / (h_e - h_lo)
        h_lo2 = h_lo if have_lo else 0.0
        phi_lo2 = phi_lo if have_lo else G[_G0, kev]
        h_lo = h_e
        phi_lo = G[_G1, kev]
        have_lo = True
        if kept == 1:
            phi_hi *= 0.5
        kept = 1
        if slope != 0.0 and abs(phi_lo / slope) <= close:
            return 1, h_e, abs(phi_lo / slope), kev, slope
        if hi_is_stage:
            break  # stage-limited: the next, short, step finishes the approach
    if not have_lo:
        if collapsed and kev >= 0:
            return 3, 0.0, ttol, kev, 0.0
        return 4, h_done, 0.0, -1, 0.0
    # a normal step to the closest clean point
    if h_done != h_lo:
        cnt[0] += _trial(rhs, T, ns, t, y, h_lo, p, K, ynew, yerr)
        events(t + h_lo, ynew, p, G[_G1])
        cnt[1] += 1
    return 2, h_lo, 0.0, -1, 0.0


# ----------------------------------------------------------------------------------------------
# observers
#
# acc (4, n + n_out + n_ang): columns [0, n) states, [n, n + n_out) outputs (rows: min, max,
# time integral, previous value), then the angles (rows: previous raw value, unwrapped value,
# unwrapped value at the window start).
# S (max_samples, 1 + n + n_out + n_ang): t, y, outputs, unwrapped angles.
# Q (max_poincare, 1 + n + n_out): t, y, outputs.
# E (max_events, 3 + n): t, component, direction, y.
# ----------------------------------------------------------------------------------------------


@_jit
def _push(buf, counts, t, y, wo, track, acc, aidx):
    """Append a row (t, y[, outputs[, unwrapped angles]]) to ``buf``, or count a drop.

    ``counts`` = [stored, dropped] (a view into the statistics).
    """
    k = counts[0]
    if k >= buf.shape[0]:
        counts[1] += 1
        return
    n = y.shape[0]
    n_out = wo.shape[0]
    buf[k, 0] = t
    for i in range(n):
        buf[k, 1 + i] = y[i]
    if track:
        for i in range(n_out):
            buf[k, 1 + n + i] = wo[i]
        if buf.shape[1] > 1 + n + n_out:
            c = n + n_out
            for j in range(aidx.shape[0]):
                buf[k, 1 + c + j] = acc[1, c + j] + _wrap(wo[aidx[j]] - acc[0, c + j])
    counts[0] = k + 1


@_jit
def _obs_first(outputs, p, t, y, fc, ic, aidx, acc, S, Q, ist, fst, wo):
    """The first observation point (the window start)."""
    track = ic[_IC_TRACK_OUT] != 0
    n = y.shape[0]
    n_out = wo.shape[0]
    ist[_IS_STARTED] = 1
    fst[_FS_T_START] = t
    fst[_FS_T_PREV] = t
    if track:
        outputs(t, y, p, wo)
    for c in range(n + n_out):
        v = y[c] if c < n else wo[c - n]
        acc[0, c] = v
        acc[1, c] = v
        acc[2, c] = 0.0
        acc[3, c] = v
    if track:
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            acc[0, n + n_out + j] = raw
            acc[1, n + n_out + j] = raw
            acc[2, n + n_out + j] = raw
    if fc[_FC_DT_OUT] > 0.0 or ic[_IC_EVERY] > 0:
        _push(S, ist[_IS_NSAMP:_IS_NSAMP + 2], t, y, wo, track, acc, aidx)
        ist[_IS_GRID_K] = 1
        ist[_IS_EVERY_CNT] = 0
    period = fc[_FC_STROBE_T]
    if period > 0.0:
        ph = fc[_FC_STROBE_PHASE]
        k0 = math.ceil((t - ph) / period)
        if ph + (k0 - 1) * period >= t - 1e-12 * period:
            k0 -= 1
        if ph + k0 * period <= t + 1e-12 * period:
            _push(Q, ist[_IS_NPOINC:_IS_NPOINC + 2], t, y, wo, track, acc, aidx)
            k0 += 1
        ist[_IS_STROBE_K] = k0


@_jit
def _obs_dense(outputs, p, t_a, h, rc, t_b, fc, ic, aidx, acc, S, Q, ist, fst, wy, wo):
    """The observers of the open interval (t_a, t_b) that need the dense output ``rc``: the
    window start, the uniform output grid, stroboscopic and section Poincare samples. (The
    end point t_b is observed by the driver.) Returns 0 if the window has not started, 1 if
    it has and t_b is to be observed, 2 if it starts exactly at t_b (already observed)."""
    track = ic[_IC_TRACK_OUT] != 0
    if ist[_IS_STARTED] == 0:
        t_obs = fc[_FC_T_OBS]
        if t_obs > t_b:
            return 0
        _dense(rc, (t_obs - t_a) / h, wy)
        _obs_first(outputs, p, t_obs, wy, fc, ic, aidx, acc, S, Q, ist, fst, wo)
        if t_obs >= t_b:
            return 2
    t_prev = fst[_FS_T_PREV]
    # the uniform output grid, and stroboscopic Poincare samples
    for which in range(2):
        if which == 0:
            step = fc[_FC_DT_OUT]
            base = fst[_FS_T_START]
            i_k = _IS_GRID_K
        else:
            step = fc[_FC_STROBE_T]
            base = fc[_FC_STROBE_PHASE]
            i_k = _IS_STROBE_K
        if step <= 0.0:
            continue
        slack = 1e-9 * step
        while True:
            tk = base + ist[i_k] * step
            if tk > t_b + slack:
                break
            _dense(rc, (tk - t_a) / h, wy)
            if track:
                outputs(tk, wy, p, wo)
            if which == 0:
                _push(S, ist[_IS_NSAMP:_IS_NSAMP + 2], tk, wy, wo, track, acc, aidx)
            else:
                _push(Q, ist[_IS_NPOINC:_IS_NPOINC + 2], tk, wy, wo, track, acc, aidx)
            ist[i_k] += 1
    # Poincare section: crossings of y[idx] through value (y at t_b is rc0 + rc1)
    idx = ic[_IC_SECTION_IDX]
    if idx >= 0:
        val = fc[_FC_SECTION_VALUE]
        va = acc[3, idx] - val
        vb = rc[0, idx] + rc[1, idx] - val
        dirn = ic[_IC_SECTION_DIR]
        if (dirn >= 0 and va < 0.0 and vb >= 0.0) or (dirn <= 0 and va > 0.0 and vb <= 0.0):
            th_a = (t_prev - t_a) / h
            tol = max(fc[_FC_TTOL], 16.0 * _EPS * max(abs(t_b), h)) / h
            th = _section_root(rc, idx, val, th_a, 1.0, max(tol, 4.0 * _EPS))
            ts = t_a + th * h
            _dense(rc, th, wy)
            if track:
                outputs(ts, wy, p, wo)
            _push(Q, ist[_IS_NPOINC:_IS_NPOINC + 2], ts, wy, wo, track, acc, aidx)
    return 1


@_jit
def _record_events(ga, gb, t0, t1, y, E, ist):
    """Record the components that changed side between ``ga`` (at t0) and ``gb`` (at t1).

    The time is interpolated linearly in the event values (exact when t0 == t1).
    """
    n = y.shape[0]
    for k in range(ga.shape[0]):
        if not _flipped(ga[k], gb[k]):
            continue
        den = ga[k] - gb[k]
        te = t0 + (t1 - t0) * (ga[k] / den) if den != 0.0 else t1
        j = ist[_IS_NEV] - ist[_IS_NEV_DROP]
        ist[_IS_NEV] += 1
        if j >= E.shape[0]:
            ist[_IS_NEV_DROP] += 1
            continue
        E[j, 0] = te
        E[j, 1] = k
        E[j, 2] = 1.0 if gb[k] > 0.0 else -1.0
        for i in range(n):
            E[j, 3 + i] = y[i]


@_jit
def _terminal_hit(ga, gb, term):
    for k in range(ga.shape[0]):
        if term[k] != 0 and _flipped(ga[k], gb[k]):
            return True
    return False


@_jit
def _nudge(events, p, t, y, f0, G, width, kev, slope, h_scale, yb, term, E, ist):
    """Step across the switching surface from the event point (t, y) (old side, G[_G0]).

    A small Euler step along ``f0`` (a few times the distance to the surface, grown if needed,
    at most 1e-3 of the step scale) to the first point where some event function has changed
    side (state in ``yb``, values in G[_GN]); the switch is recorded. Returns ``(status, d)``:
    0 done (step d), 1 a terminal event (the run stops at the event point), -1 failed.
    """
    n = y.shape[0]
    d = 2.0 * width
    if kev >= 0 and slope != 0.0 and math.isfinite(slope):
        d = max(d, 1.5 * abs(G[_G0, kev]) / abs(slope))
    d = max(d, 8.0 * _EPS * max(max(abs(t), h_scale), 1e-300))
    cap = max(1e-3 * h_scale, 16.0 * d)
    for _it in range(40):
        for i in range(n):
            yb[i] = y[i] + d * f0[i]
        events(t + d, yb, p, G[_GN])
        if _crossed(G[_G0], G[_GN]):
            _record_events(G[_G0], G[_GN], t, t, y, E, ist)
            ist[_IS_NEV_LOC] += 1
            if _terminal_hit(G[_G0], G[_GN], term):
                return 1, d
            return 0, d
        d *= 4.0
        if d > cap:
            break
    ist[_IS_NNUDGE_FAIL] += 1
    return -1, 0.0


# ----------------------------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------------------------


def _fail(ist, fst, t, y_src, yo):
    ist[_IS_STATUS] = -1
    fst[_FS_T_FAIL] = t
    for i in range(y_src.shape[0]):
        yo[1, i] = y_src[i]


_fail = _jit(_fail)


def _driver_py(rhs, events, outputs, y0, p, T, fc, ic, atol, term, aidx, acc, S, Q, E, ist, fst,
               yo):
    """Integrate from fc[T0] to fc[T_END]; results go into the output arrays (see integrate).

    Every pass of the loop produces at most one interval (t, t_b] of the trajectory, a method
    step or a nudge across a switching surface, observes it and commits it.
    """
    n = y0.shape[0]
    m = term.shape[0]
    n_ang = aidx.shape[0]
    n_out = acc.shape[1] - n - n_ang
    ns = 4 if ic[_IC_METHOD] == _RK4 else 6
    adaptive = ic[_IC_ADAPTIVE] != 0
    evmode = ic[_IC_EVMODE] if m > 0 else _EV_OFF
    track = ic[_IC_TRACK_OUT] != 0
    n_obs = n + (n_out if track else 0)
    every = ic[_IC_EVERY]
    max_steps = ic[_IC_MAX_STEPS]
    max_rapid = ic[_IC_MAX_RAPID]
    t_end = fc[_FC_T_END]
    dt = fc[_FC_DT]
    rtol = fc[_FC_RTOL]
    h_max = fc[_FC_H_MAX]
    runaway = fc[_FC_RUNAWAY]
    dense_obs = fc[_FC_DT_OUT] > 0.0 or fc[_FC_STROBE_T] > 0.0 or ic[_IC_SECTION_IDX] >= 0

    # workspace, allocated once per run
    K = np.zeros((7, n))
    Y = np.zeros((7, n))
    V = np.zeros((5, n))
    y = V[0]
    ynew = V[1]
    yerr = V[2]
    yb = V[3]
    wy = V[4]
    rc = np.zeros((5, n))
    wo = np.zeros((1, n_out))[0]
    G = np.zeros((8, m))
    cnt = ist[_IS_CNT:_IS_CNT + 2]
    k0 = K[0]
    k6 = K[6]
    g0 = G[_G0]
    g1 = G[_G1]
    gn = G[_GN]
    gp = G[_GP]

    for i in range(n):
        y[i] = y0[i]
    ist[_IS_STATUS] = _RUNNING
    t = fc[_FC_T0]
    rhs(t, y, p, k0)
    nrhs = 1
    if evmode != _EV_OFF:
        events(t, y, p, g0)
    if fc[_FC_T_OBS] <= t:
        _obs_first(outputs, p, t, y, fc, ic, aidx, acc, S, Q, ist, fst, wo)
    started = ist[_IS_STARTED] != 0

    h = min(dt, h_max) if adaptive else dt
    facold = 1e-4
    last_rej = False
    t_base = t
    m_base = 0
    suspend = 0  # accepted steps left without event location (Zeno guard)
    rapid = 0
    t_last_ev = -np.inf
    nsteps = 0
    nrej = 0
    pending = False  # a nudge across a located switch is due
    code = 0
    width = 0.0
    kev = np.int64(-1)  # not a literal: one specialisation of _nudge
    slope = 0.0
    h_orig = h

    while True:
        if pending:
            # ---- the nudge across the switch at the current point ----
            pending = False
            st, d = _nudge(events, p, t, y, k0, G, width, kev, slope, max(h_orig, abs(dt)), yb,
                           term, E, ist)
            if st == 1:
                ist[_IS_STATUS] = 1
                break
            if st < 0:
                if code == 3:
                    suspend = 1  # the switch could not be crossed here: step over it
                continue
            is_step = False
            t_b = t + d
            y_b = yb
        else:
            # ---- a method step ----
            if nsteps >= max_steps:
                ist[_IS_FAIL] = FAIL_MAX_STEPS
                _fail(ist, fst, t, y, yo)
                break
            last = False
            if adaptive:
                h = min(h, h_max)
                h_try = h
                if t + h >= t_end:
                    h_try = t_end - t
                    last = True
            else:
                t_next = t_base + (m_base + 1) * dt
                if t_next >= t_end - 1e-9 * dt:
                    t_next = t_end
                    last = True
                h_try = t_next - t
            h_orig = h_try
            nrhs += _trial(rhs, T, ns, t, y, h_try, p, K, ynew, yerr)
            code = 0
            if evmode != _EV_OFF:
                events(t + h_try, ynew, p, g1)  # non-finite values count as no switch
                if _WITH_LOCATE and evmode == _EV_LOCATE and suspend == 0 and _crossed(g0, g1):
                    cnt[0] = 0
                    cnt[1] = 0
                    code, h_e, width, kev, slope = _locate_step(
                        rhs, events, T, ns, p, t, y, h_try, K, Y, ynew, yerr, rc, G, wy,
                        fc[_FC_TTOL], cnt)
                    nrhs += cnt[0]
                    if code == 3:
                        pending = True  # the switch is at the current point
                        continue
                    h_try = h_e
                    last = False
            hnew = h_try
            if adaptive:
                s = 0.0
                for i in range(n):
                    e = yerr[i] / (atol[i] + rtol * max(abs(y[i]), abs(ynew[i])))
                    s += e * e
                err = math.sqrt(s / n)  # NaN for a non-finite state or rhs: rejected
                if not err <= 1.0:
                    nrej += 1
                    finite = math.isfinite(err)
                    h = h_try / min(_FACC1, err**_EXPO1 / _SAFE) if finite else 0.2 * h_try
                    last_rej = True
                    if h < max(fc[_FC_H_MIN], 16.0 * _EPS * abs(t)):
                        ist[_IS_FAIL] = FAIL_UNDERFLOW
                        _fail(ist, fst, t, y, yo)
                        fst[_FS_H_FAIL] = h
                        break
                    continue
                fac = max(_FACC2, min(_FACC1, err**_EXPO1 / facold**_BETA / _SAFE))
                hnew = h_try / fac
                if last_rej:
                    hnew = min(hnew, h_try)
                if code == 0:
                    facold = max(err, 1e-4)
                last_rej = False
            bad = False
            for i in range(n):
                if not abs(ynew[i]) <= runaway:  # also NaN
                    bad = True
            if bad:
                ist[_IS_FAIL] = FAIL_RUNAWAY if _all_finite(ynew) else FAIL_NONFINITE
                _fail(ist, fst, t + h_try, ynew, yo)
                break
            is_step = True
            t_b = t_end if last else t + h_try
            y_b = ynew

        # ---- observe the interval (t, t_b] ----
        obs = 1
        need = False
        if not started:
            need = fc[_FC_T_OBS] <= t_b
            obs = 0
        elif dense_obs:
            if fc[_FC_DT_OUT] > 0.0:
                need = fst[_FS_T_START] + ist[_IS_GRID_K] * fc[_FC_DT_OUT] <= (
                    t_b + 1e-9 * fc[_FC_DT_OUT])
            if fc[_FC_STROBE_T] > 0.0:
                need = need or fc[_FC_STROBE_PHASE] + ist[_IS_STROBE_K] * fc[_FC_STROBE_T] <= (
                    t_b + 1e-9 * fc[_FC_STROBE_T])
            i_sec = ic[_IC_SECTION_IDX]
            if i_sec >= 0:
                va = acc[3, i_sec] - fc[_FC_SECTION_VALUE]
                vb = y_b[i_sec] - fc[_FC_SECTION_VALUE]
                need = need or (va < 0.0 and vb >= 0.0) or (va > 0.0 and vb <= 0.0)
        if need:
            if is_step:
                _build_rc(T, y, ynew, K, h_try, rc)
            else:
                for i in range(n):
                    rc[0, i] = y[i]
                    rc[1, i] = yb[i] - y[i]
                    rc[2, i] = 0.0
                    rc[3, i] = 0.0
                    rc[4, i] = 0.0
            obs = _obs_dense(outputs, p, t, t_b - t, rc, t_b, fc, ic, aidx, acc, S, Q, ist, fst,
                             wy, wo)
            started = obs > 0
        if obs == 1:
            if track:
                outputs(t_b, y_b, p, wo)
            half_dt = 0.5 * (t_b - fst[_FS_T_PREV])
            for c in range(n_obs):
                v = y_b[c] if c < n else wo[c - n]
                if v < acc[0, c]:
                    acc[0, c] = v
                if v > acc[1, c]:
                    acc[1, c] = v
                acc[2, c] += half_dt * (acc[3, c] + v)
                acc[3, c] = v
            if every > 0:
                ist[_IS_EVERY_CNT] += 1
                if ist[_IS_EVERY_CNT] >= every:
                    _push(S, ist[_IS_NSAMP:_IS_NSAMP + 2], t_b, y_b, wo, track, acc, aidx)
                    ist[_IS_EVERY_CNT] = 0
            if track:
                for j in range(n_ang):
                    c = n + n_out + j
                    raw = wo[aidx[j]]
                    acc[1, c] += _wrap(raw - acc[0, c])
                    acc[0, c] = raw
            fst[_FS_T_PREV] = t_b

        # ---- commit ----
        t_a = t
        t = t_b
        for i in range(n):
            y[i] = y_b[i]
        if not is_step:
            rhs(t, y, p, k0)  # the new branch
            nrhs += 1
            for k in range(m):
                g0[k] = gn[k]
            rapid = rapid + 1 if t - t_last_ev < fc[_FC_EVENT_GAP] else 0
            t_last_ev = t
            if rapid > max_rapid:
                suspend = max_rapid + 1
                ist[_IS_NZENO] += 1
                rapid = 0
            if not adaptive:
                t_base = t
                m_base = 0
        else:
            for i in range(n):
                k0[i] = k6[i]
            nsteps += 1
            if suspend > 0:
                suspend -= 1
            if evmode != _EV_OFF:
                for k in range(m):
                    gp[k] = g0[k]
                    g0[k] = g1[k]
                if code != 1 and _crossed(gp, g0):
                    # a switch not located (detection only, or location suspended)
                    _record_events(gp, g0, t_a, t, y, E, ist)
                    if _terminal_hit(gp, g0, term):
                        ist[_IS_STATUS] = 1
                        break
            if adaptive:
                h = hnew if code == 0 else max(h_orig, hnew)
            elif code == 0:
                m_base += 1
            pending = _WITH_LOCATE and code == 1
        if t >= t_end and not pending:
            ist[_IS_STATUS] = 0
            break

    ist[_IS_NSTEPS] = nsteps
    ist[_IS_NREJ] = nrej
    ist[_IS_NRHS] = nrhs
    fst[_FS_T] = t
    fst[_FS_H] = h
    for i in range(n):
        yo[0, i] = y[i]


_F8 = types.float64
_I8 = types.int64
_A1 = types.Array(_F8, 1, "C")
_A2 = types.Array(_F8, 2, "C")
_I1 = types.Array(_I8, 1, "C")
_KERNEL_FN = types.FunctionType(types.void(_F8, _A1, _A1, _A1))
_KERNEL_ARGS = (_F8, _A1, _A1, _A1)
_DRIVER_SIG = types.void(
    _KERNEL_FN, _KERNEL_FN, _KERNEL_FN,  # rhs, events, outputs
    _A1, _A1, _A2, _A1, _I1, _A1, _I1, _I1,  # y0, p, T, fc, ic, atol, term, aidx
    _A2, _A2, _A2, _A2,  # acc, S, Q, E
    _I1, _A1, _A2,  # ist, fst, yo
)
_TABLEAUX = {_RK4: _tableau(_RK4), _DOPRI5: _tableau(_DOPRI5)}

# The driver is compiled in two variants from the same source: "full", and "lite" without the
# event-location machinery (a global constant the compiler folds, so the branches and their
# helpers are not compiled at all). The lite one serves runs without event location (the
# paper's plain RK4) and compiles in about half the time.
_WITH_LOCATE = True
_DRIVERS: dict[bool, Any] = {}


def _lite_py() -> Any:
    import types as pytypes

    g = dict(_driver_py.__globals__)
    g["_WITH_LOCATE"] = False
    f = pytypes.FunctionType(_driver_py.__code__, g, "_driver_lite", _driver_py.__defaults__)
    f.__qualname__ = "_driver_lite"  # its own cache entry
    f.__module__ = _driver_py.__module__
    f.__doc__ = _driver_py.__doc__
    return f


def warmup() -> None:
    """Compile (or load from the cache) both driver variants now.

    The first compilation after an install takes several seconds (about 6 s CPU for the lite
    variant and 7 s more for the full one on a small machine); later processes load the cache in
    well under a second. Call this once after installing (e.g. in CI) to move that cost out of
    the first simulation. Kernels compile separately, on their first use.
    """
    driver(False)
    driver(True)


def driver(locate: bool = True) -> Any:
    """The compiled driver (compiled, or loaded from numba's cache, on first use).

    Parameters
    ----------
    locate : bool
        The full driver (with event location) or the lite one (without).
    """
    d = _DRIVERS.get(locate)
    if d is None:
        py = _driver_py if locate else _lite_py()
        d = _DRIVERS[locate] = numba.njit(_DRIVER_SIG, cache=True, error_model="numpy")(py)
    return d


# ----------------------------------------------------------------------------------------------
# Python API
# ----------------------------------------------------------------------------------------------


class SimulationError(RuntimeError):
    """A run failed (non-finite or runaway state, step-size underflow, step limit).

    Attributes
    ----------
    result : RawResult
        Everything the run produced up to the failure (``status == -1``).
    """

    def __init__(self, message: str, result: RawResult) -> None:
        super().__init__(message)
        self.result = result


@dataclass
class RawResult:
    """Raw arrays of one run, for the result object to wrap.

    Rows are samples (time-major): ``y[k, i]`` is state i at ``t[k]``.

    Attributes
    ----------
    t, y, out, angle : ndarray
        Decimated samples: times (n_s,), states (n_s, n), outputs (n_s, n_out) and the unwrapped
        angle outputs (n_s, n_angles), columns as ``angle_index``.
    y_min, y_max, y_mean, out_min, out_max, out_mean : ndarray
        Running extrema over the observation points and time averages (trapezoidal) over the
        observation window [t_window[0], t_window[1]].
    angle_index : tuple of int
        The output indices of the unwrapped angles (the kernel's ANGLE_OUTPUTS).
    angle_start, angle_end, angle_rate : ndarray
        Unwrapped angle at the window start and end, and the mean rate
        (end - start) / (window length), e.g. the mean whirl speed.
    poincare_t, poincare_y, poincare_out : ndarray
        Poincare samples (stroboscopic or section crossings).
    event_t, event_index, event_direction, event_y : ndarray
        Recorded switches: time, component of EVENT_NAMES, direction (+1: the function became
        positive) and the state at the switch (the old-side state for a located event).
    t_final, y_final : float, ndarray
        Where the run ended (the last accepted state; on failure the last good state).
    t_window : tuple of float
        The observation window actually covered.
    n_steps, n_rejected, n_rhs, n_events, n_located, n_zeno, n_nudge_failed : int
        Accepted steps, rejected steps, right-hand-side evaluations, switches seen (recorded or
        not), switches located, suspensions of location (rapid events), failed nudges.
    n_samples_dropped, n_poincare_dropped, n_events_dropped : int
        What did not fit in the buffers (storing stops when a buffer is full; counting goes on).
    status : int
        0: reached t_end; 1: stopped at a terminal event; -1: failed (see ``message``).
    failure : str
        On failure: "non-finite", "runaway", "step-size underflow" or "max_steps"; else "".
    message : str
        Human-readable status, naming the time and state on failure and any buffer overflow.
    t_fail, y_fail : float, ndarray
        On failure: the time and the offending state (for a step-size underflow, the state
        where the step could not be taken).
    method : str
    options : dict
        The options of the run (for the record).
    """

    t: np.ndarray
    y: np.ndarray
    out: np.ndarray
    angle: np.ndarray
    y_min: np.ndarray
    y_max: np.ndarray
    y_mean: np.ndarray
    out_min: np.ndarray
    out_max: np.ndarray
    out_mean: np.ndarray
    angle_index: tuple[int, ...]
    angle_start: np.ndarray
    angle_end: np.ndarray
    angle_rate: np.ndarray
    poincare_t: np.ndarray
    poincare_y: np.ndarray
    poincare_out: np.ndarray
    event_t: np.ndarray
    event_index: np.ndarray
    event_direction: np.ndarray
    event_y: np.ndarray
    t_final: float
    y_final: np.ndarray
    t_window: tuple[float, float]
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_events: int
    n_located: int
    n_zeno: int
    n_nudge_failed: int
    n_samples_dropped: int
    n_poincare_dropped: int
    n_events_dropped: int
    status: int
    message: str
    failure: str = ""
    t_fail: float = math.nan
    y_fail: np.ndarray = field(default_factory=lambda: np.empty(0))
    method: str = ""
    options: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """True unless the run failed (status >= 0)."""
        return self.status >= 0


_FAILURES = {FAIL_NONFINITE: "non-finite", FAIL_RUNAWAY: "runaway",
             FAIL_UNDERFLOW: "step-size underflow", FAIL_MAX_STEPS: "max_steps"}
_CHECKED_FUNCS: dict[int, Any] = {}


def _initial_step(rhs: Any, t: float, y: np.ndarray, p: np.ndarray, t_end: float,
                  h_max: float, rtol: float, atol: np.ndarray) -> float:
    """Hairer's starting step for a 5th-order method (dopri5.f, HINIT); two rhs calls."""
    f0 = np.empty_like(y)
    rhs(t, y, p, f0)
    sk = atol + rtol * np.abs(y)
    dnf = float(np.sum((f0 / sk) ** 2))
    dny = float(np.sum((y / sk) ** 2))
    h = 1e-6 if (dnf <= 1e-10 or dny <= 1e-10 or not math.isfinite(dnf)) else \
        math.sqrt(dny / dnf) * 0.01
    h = min(h, h_max, t_end - t)
    f1 = np.empty_like(y)
    rhs(t + h, y + h * f0, p, f1)
    der2 = math.sqrt(float(np.sum(((f1 - f0) / sk) ** 2))) / h
    der12 = max(der2, math.sqrt(dnf))
    if not math.isfinite(der12):
        return min(1e-6, t_end - t)
    h1 = max(1e-6, h * 1e-3) if der12 <= 1e-15 else (0.01 / der12) ** 0.2
    return min(100.0 * h, h1, h_max, t_end - t)


def _kernel_module(kernel: Any) -> Any:
    mod = getattr(kernel, "module", kernel)
    for name in ("rhs", "events", "outputs", "STATE_NAMES"):
        if not hasattr(mod, name):
            raise TypeError(f"{kernel!r} is not a kernel module: it has no attribute {name!r}")
    return mod


def _check_kernel_function(func: Any, name: str) -> None:
    """Compile (or load) the kernel function for the contract signature and check it."""
    key = id(func)
    if _CHECKED_FUNCS.get(key) is func:
        return
    if not hasattr(func, "compile") or not hasattr(func, "overloads"):
        raise TypeError(
            f"kernel function {name!r} must be numba-compiled (@numba.njit), got {func!r}"
        )
    try:
        func.compile(_KERNEL_ARGS)
    except Exception as exc:  # numba's typing errors are many classes
        raise TypeError(
            f"kernel function {name!r} does not compile for {name}(t: float64, y: float64[::1], "
            f"p: float64[::1], out: float64[::1]): {exc}"
        ) from exc
    cres = func.overloads[_KERNEL_ARGS]
    if cres.signature.return_type != types.none:
        raise TypeError(
            f"kernel function {name!r} must write into out and return None, "
            f"it returns {cres.signature.return_type}"
        )
    _CHECKED_FUNCS[key] = func


def _index(spec: Any, names: Sequence[str], what: str) -> int:
    if isinstance(spec, str):
        if spec not in names:
            raise ValueError(f"unknown {what} {spec!r}; known: {', '.join(names)}")
        return list(names).index(spec)
    if isinstance(spec, bool) or not isinstance(spec, int | np.integer):
        raise ValueError(f"{what} must be a name or an index, got {spec!r}")
    i = int(spec)
    if not 0 <= i < len(names):
        raise ValueError(f"{what} index {i} out of range 0..{len(names) - 1}")
    return i


def _pos_float(name: str, value: Any, *, allow_zero: bool = False, allow_inf: bool = False
               ) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    ok = (v >= 0.0 if allow_zero else v > 0.0) and (math.isfinite(v) or (allow_inf and v > 0))
    if not ok:
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        if allow_inf:
            rng = rng.replace(")", "]")
        raise ValueError(f"{name} = {value!r} is out of range: allowed {rng}")
    return v


def _count(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    return int(value)


def _fmt_state(names: Sequence[str], y: np.ndarray) -> str:
    return ", ".join(f"{nm}={v:.6g}" for nm, v in zip(names, y, strict=False))


def integrate(
    kernel: Any,
    y0: Any,
    p: Any,
    t_span: tuple[float, float],
    *,
    method: str = "rk4",
    dt: float | None = None,
    rtol: float = 1e-6,
    atol: float | Sequence[float] = 1e-9,
    h0: float | None = None,
    h_max: float = math.inf,
    h_min: float = 0.0,
    adaptive: bool = True,
    events: bool | str | None = None,
    terminal: Sequence[int | str] = (),
    event_tol: float = 0.0,
    min_event_gap: float = 1e-10,
    max_rapid_events: int = 20,
    max_events: int = 100_000,
    dt_out: float | None = None,
    every: int | None = None,
    max_samples: int | None = None,
    outputs: bool = True,
    t_transient: float | None = None,
    poincare: tuple | None = None,
    max_poincare: int = 100_000,
    runaway: float | None = 1e12,
    max_steps: int | None = None,
    raise_on_failure: bool = False,
) -> RawResult:
    """Integrate a kernel from ``t_span[0]`` to ``t_span[1]`` in compiled code.

    Parameters
    ----------
    kernel : module or pipsym.kernels.Kernel
        A kernel module following the contract (``rhs``, ``events``, ``outputs``, names,
        ``ANGLE_OUTPUTS``), or an object with such a ``.module``.
    y0 : array_like
        Initial state (N_STATES,).
    p : array_like
        Parameters in PARAM_NAMES order (e.g. ``Groups.to_array()``).
    t_span : (float, float)
        Start and end time (dimensionless), t_span[1] > t_span[0].
    method : {"rk4", "dopri5"}
        Fixed-step classical RK4, or Dormand-Prince 5(4).
    dt : float, optional
        The step of "rk4" (required) or of "dopri5" with ``adaptive=False``.
    rtol, atol : float (atol may be per component)
        Tolerances of the adaptive method (RMS norm, Hairer's scaling).
    h0 : float, optional
        First step of the adaptive method (default: Hairer's estimate).
    h_max, h_min : float
        Step bounds of the adaptive method. A required step below max(h_min, 16 eps |t|) ends
        the run (status -1, step-size underflow). Steps cut short by an event are exempt.
    adaptive : bool
        For "dopri5": step control on (default) or a fixed step ``dt``.
    events : bool or "detect", optional
        True: locate switches (default for "dopri5"); "detect": only record sign changes at
        step ends, times by linear interpolation (no extra cost but one events call per step);
        False: ignore them (default for "rk4", the paper's method).
    terminal : sequence of int or str
        Event components (indices or EVENT_NAMES) whose switch ends the run (status 1).
    event_tol : float
        Absolute time tolerance of the event and section root finders (default: 16 eps
        max(|t|, h), i.e. to rounding).
    min_event_gap, max_rapid_events : float, int
        Zeno guard: more than ``max_rapid_events`` consecutive located switches closer than
        ``min_event_gap`` suspend location for one step.
    max_events : int
        Capacity of the event record.
    dt_out : float, optional
        Store samples on the uniform grid t_window[0] + k dt_out (by dense output for "dopri5",
        cubic Hermite for "rk4").
    every : int, optional
        Store every k-th observation point (step ends, event and nudged points) instead.
        Default when neither is given: every point.
    max_samples : int, optional
        Sample capacity. Default: the number needed for a ``dt_out`` grid or for a fixed-step run
        without events, else 100_000. When full, storing stops and the overflow is counted
        (``n_samples_dropped``) and reported in ``message``. 0 stores nothing.
    outputs : bool
        Evaluate the kernel's outputs (for output samples, extrema, means and angles).
    t_transient : float, optional
        Observers start here (default t_span[0]); the transient is integrated but not observed.
    poincare : tuple, optional
        ``("period", T)`` or ``("period", T, phase)``: samples at t = phase + k T (phase
        default 0, so synchronised with a drive of period T starting at t = 0);
        ``("section", i)``, ``("section", i, direction)`` or ``("section", i, direction,
        value)``: crossings of state i (index or STATE_NAMES entry) through ``value`` (default
        0) in ``direction`` +1 (upward, default), -1 or 0 (both), located on the dense output.
    max_poincare : int
        Capacity of the Poincare buffer.
    runaway : float or None
        A state component beyond this magnitude ends the run (status -1). None: no bound (a
        non-finite state always ends the run).
    max_steps : int, optional
        Limit on accepted steps (status -1 when reached).
    raise_on_failure : bool
        Raise :class:`SimulationError` instead of returning a result with status -1.

    Returns
    -------
    RawResult

    Raises
    ------
    ValueError
        For invalid arguments (naming the argument, its value and the allowed range).
    TypeError
        For a kernel that does not follow the contract.
    SimulationError
        With ``raise_on_failure=True`` when the run fails.
    """
    mod = _kernel_module(kernel)
    state_names = tuple(mod.STATE_NAMES)
    n = len(state_names)
    event_names = tuple(getattr(mod, "EVENT_NAMES", ()))
    m = len(event_names)
    output_names = tuple(getattr(mod, "OUTPUT_NAMES", ()))
    n_out = len(output_names)
    angle_index = tuple(int(a) for a in getattr(mod, "ANGLE_OUTPUTS", ()))
    for a in angle_index:
        if not 0 <= a < n_out:
            raise TypeError(f"ANGLE_OUTPUTS entry {a} is not an output index (0..{n_out - 1})")

    y0a = np.ascontiguousarray(y0, dtype=np.float64)
    if y0a.ndim != 1 or y0a.size != n:
        raise ValueError(f"y0 must have {n} entries ({', '.join(state_names)}), got shape "
                         f"{y0a.shape}")
    if not np.all(np.isfinite(y0a)):
        raise ValueError(f"y0 has non-finite entries: {_fmt_state(state_names, y0a)}")
    pa = np.ascontiguousarray(p, dtype=np.float64)
    n_par = len(getattr(mod, "PARAM_NAMES", pa))
    if pa.ndim != 1 or pa.size != n_par:
        raise ValueError(f"p must have {n_par} entries, got shape {pa.shape}")
    if not np.all(np.isfinite(pa)):
        raise ValueError("p has non-finite entries")
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise ValueError(f"t_span must be (t0, t_end), got {t_span!r}") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ValueError(f"t_span = {t_span!r}: need finite t0 < t_end")

    if method not in METHODS:
        raise ValueError(f"method = {method!r}: allowed {', '.join(METHODS)}")
    mcode = _RK4 if method == "rk4" else _DOPRI5
    fixed = mcode == _RK4 or not adaptive
    if fixed:
        if dt is None:
            raise ValueError(f"method {method!r} with a fixed step needs dt")
        step = _pos_float("dt", dt)
    else:
        step = 0.0 if h0 is None else _pos_float("h0", h0)
    rtol_f = _pos_float("rtol", rtol)
    atol_a = np.array(np.broadcast_to(np.asarray(atol, dtype=np.float64), (n,)))
    if not np.all(np.isfinite(atol_a)) or np.any(atol_a < 0):
        raise ValueError(f"atol = {atol!r} is out of range: allowed [0, inf) per component")
    if not fixed and rtol_f < 100 * _EPS and np.any(atol_a == 0):
        raise ValueError("rtol and atol are too small together")
    h_max_f = _pos_float("h_max", h_max, allow_inf=True)
    h_min_f = _pos_float("h_min", h_min, allow_zero=True)

    if events is None:
        evmode = _EV_LOCATE if mcode == _DOPRI5 else _EV_OFF
    elif events == "detect":
        evmode = _EV_DETECT
    elif events is True or events == "locate":
        evmode = _EV_LOCATE
    elif events is False:
        evmode = _EV_OFF
    else:
        raise ValueError(f"events = {events!r}: allowed True, False, 'detect', None")
    term = np.zeros(m, dtype=np.int64)
    for spec in terminal:
        term[_index(spec, event_names, "terminal event")] = 1
    if np.any(term) and evmode == _EV_OFF:
        evmode = _EV_DETECT

    if t_transient is None:
        t_obs = t0
    else:
        t_obs = float(t_transient)
        if not (math.isfinite(t_obs) and t_obs < t1):
            raise ValueError(f"t_transient = {t_transient!r} must be finite and < t_end = {t1}")
        t_obs = max(t_obs, t0)
    if dt_out is not None and every is not None:
        raise ValueError("give dt_out or every, not both")
    dt_out_f = 0.0 if dt_out is None else _pos_float("dt_out", dt_out)
    every_i = 0
    if dt_out is None:
        every_i = 1 if every is None else _count("every", every)
        if every_i == 0:
            raise ValueError("every must be >= 1")
    if max_samples == 0:
        every_i = 0
        dt_out_f = 0.0
    if max_samples is None:
        if dt_out is not None:
            ms = int(math.floor((t1 - t_obs) / dt_out_f * (1 + 1e-12))) + 2
        elif fixed and evmode != _EV_LOCATE:
            ms = int(math.ceil((t1 - t_obs) / step)) // every_i + 3
        else:
            ms = 100_000
    else:
        ms = _count("max_samples", max_samples)

    strobe_T = 0.0
    strobe_ph = 0.0
    sec_idx = -1
    sec_dir = 1
    sec_val = 0.0
    if poincare is not None:
        if not isinstance(poincare, tuple | list) or not poincare:
            raise ValueError(f"poincare = {poincare!r}: use ('period', T[, phase]) or "
                             "('section', index[, direction[, value]])")
        kind = poincare[0]
        if kind == "period" and len(poincare) in (2, 3):
            strobe_T = _pos_float("poincare period", poincare[1])
            if len(poincare) == 3:
                strobe_ph = float(poincare[2])
        elif kind == "section" and 2 <= len(poincare) <= 4:
            sec_idx = _index(poincare[1], state_names, "poincare section state")
            if len(poincare) >= 3:
                sec_dir = int(poincare[2])
                if sec_dir not in (-1, 0, 1):
                    raise ValueError(f"poincare section direction {poincare[2]!r}: allowed "
                                     "+1, -1, 0")
            if len(poincare) == 4:
                sec_val = float(poincare[3])
        else:
            raise ValueError(f"poincare = {poincare!r}: use ('period', T[, phase]) or "
                             "('section', index[, direction[, value]])")
    mq = _count("max_poincare", max_poincare) if poincare is not None else 0
    me = _count("max_events", max_events) if evmode != _EV_OFF else 0
    runaway_f = sys.float_info.max if runaway is None else _pos_float("runaway", runaway)
    max_steps_i = 2**62 if max_steps is None else _count("max_steps", max_steps)
    ev_tol = _pos_float("event_tol", event_tol, allow_zero=True)
    gap = _pos_float("min_event_gap", min_event_gap, allow_zero=True)
    max_rapid = _count("max_rapid_events", max_rapid_events)

    _check_kernel_function(mod.rhs, "rhs")
    _check_kernel_function(mod.events, "events")
    _check_kernel_function(mod.outputs, "outputs")

    if not fixed and step == 0.0:
        step = _initial_step(mod.rhs, t0, y0a, pa, t1, h_max_f, rtol_f, atol_a)

    fc = np.zeros(_FC_SIZE)
    fc[_FC_T0] = t0
    fc[_FC_T_END] = t1
    fc[_FC_DT] = step
    fc[_FC_RTOL] = rtol_f
    fc[_FC_H_MAX] = h_max_f
    fc[_FC_H_MIN] = h_min_f
    fc[_FC_RUNAWAY] = runaway_f
    fc[_FC_TTOL] = ev_tol
    fc[_FC_T_OBS] = t_obs
    fc[_FC_DT_OUT] = dt_out_f
    fc[_FC_STROBE_T] = strobe_T
    fc[_FC_STROBE_PHASE] = strobe_ph
    fc[_FC_SECTION_VALUE] = sec_val
    fc[_FC_EVENT_GAP] = gap
    ic = np.zeros(_IC_SIZE, dtype=np.int64)
    ic[_IC_METHOD] = mcode
    ic[_IC_ADAPTIVE] = 0 if fixed else 1
    ic[_IC_EVMODE] = evmode
    ic[_IC_MAX_STEPS] = max_steps_i
    ic[_IC_EVERY] = every_i
    ic[_IC_SECTION_IDX] = sec_idx
    ic[_IC_SECTION_DIR] = sec_dir
    ic[_IC_TRACK_OUT] = 1 if outputs else 0
    ic[_IC_MAX_RAPID] = max_rapid

    n_ang = len(angle_index) if outputs else 0
    aidx = np.array(angle_index[:n_ang], dtype=np.int64)
    n_o = n_out if outputs else 0
    acc = np.zeros((4, n + n_out + n_ang))
    S = np.empty((ms, 1 + n + n_o + n_ang))
    Q = np.empty((mq, 1 + n + n_o))
    E = np.empty((me, 3 + n))
    ist = np.zeros(_IS_SIZE, dtype=np.int64)
    fst = np.zeros(_FS_SIZE)
    yo = np.full((2, n), np.nan)

    run = driver(evmode == _EV_LOCATE)
    run(mod.rhs, mod.events, mod.outputs, y0a, pa, _TABLEAUX[mcode], fc, ic, atol_a, term, aidx,
        acc, S, Q, E, ist, fst, yo)

    ns = int(ist[_IS_NSAMP])
    nq = int(ist[_IS_NPOINC])
    ne = int(ist[_IS_NEV] - ist[_IS_NEV_DROP])
    status = int(ist[_IS_STATUS])
    started = bool(ist[_IS_STARTED])
    t_fin = float(fst[_FS_T])
    if started:
        tw = (float(fst[_FS_T_START]), float(fst[_FS_T_PREV]))
        span = tw[1] - tw[0]
    else:
        tw = (math.nan, math.nan)
        span = 0.0
    nan_n = np.full(n, np.nan)
    nan_o = np.full(n_out, np.nan)
    nan_a = np.full(len(angle_index), np.nan)
    y_out = yo[0]
    y_fail = yo[1]
    if started:
        y_min, y_max = acc[0, :n].copy(), acc[1, :n].copy()
        y_mean = acc[2, :n] / span if span > 0 else acc[3, :n].copy()
    else:
        y_min = y_max = y_mean = nan_n
    if started and outputs:
        o = slice(n, n + n_out)
        out_min, out_max = acc[0, o].copy(), acc[1, o].copy()
        out_mean = acc[2, o] / span if span > 0 else acc[3, o].copy()
        a = slice(n + n_out, n + n_out + n_ang)
        a_start, a_end = acc[2, a].copy(), acc[1, a].copy()
        a_rate = (a_end - a_start) / span if span > 0 else np.full(n_ang, np.nan)
    else:
        out_min = out_max = out_mean = nan_o
        a_start = a_end = a_rate = nan_a

    fail = int(ist[_IS_FAIL])
    t_fail = float(fst[_FS_T_FAIL]) if status == -1 else math.nan
    if status == 0:
        msg = f"reached t_end = {t1:.10g}"
    elif status == 1:
        msg = f"stopped by a terminal event at t = {t_fin:.17g}"
    elif fail == FAIL_NONFINITE:
        msg = (f"blow-up: non-finite state at t = {t_fail:.17g} (step from t = {t_fin:.17g}); "
               f"state: {_fmt_state(state_names, y_fail)}; last finite state: "
               f"{_fmt_state(state_names, y_out)}")
    elif fail == FAIL_RUNAWAY:
        msg = (f"blow-up: |y| exceeded the runaway bound {runaway_f:.3g} at t = {t_fail:.17g}; "
               f"state: {_fmt_state(state_names, y_fail)}")
    elif fail == FAIL_UNDERFLOW:
        msg = (f"step-size underflow at t = {t_fail:.17g}: the required step "
               f"{fst[_FS_H_FAIL]:.3g} is below max(h_min, 16 eps |t|) (blow-up or a "
               f"singularity?); state: {_fmt_state(state_names, y_fail)}")
    elif fail == FAIL_MAX_STEPS:
        msg = (f"reached max_steps = {max_steps_i} at t = {t_fail:.17g}; state: "
               f"{_fmt_state(state_names, y_fail)}")
    else:  # pragma: no cover - the driver sets a code whenever it fails
        msg = f"failed (status {status}, code {fail}) at t = {t_fin:.17g}"
    notes = []
    if ist[_IS_NSAMP_DROP]:
        notes.append(f"sample buffer full: {int(ist[_IS_NSAMP_DROP])} samples not stored "
                     f"(max_samples = {ms})")
    if ist[_IS_NPOINC_DROP]:
        notes.append(f"Poincare buffer full: {int(ist[_IS_NPOINC_DROP])} samples not stored "
                     f"(max_poincare = {mq})")
    if ist[_IS_NEV_DROP]:
        notes.append(f"event buffer full: {int(ist[_IS_NEV_DROP])} events not stored "
                     f"(max_events = {me})")
    if ist[_IS_NZENO]:
        notes.append(f"event location suspended {int(ist[_IS_NZENO])} times (rapid switching)")
    if notes:
        msg = msg + "; " + "; ".join(notes)

    res = RawResult(
        t=S[:ns, 0], y=S[:ns, 1:1 + n], out=S[:ns, 1 + n:1 + n + n_o],
        angle=S[:ns, 1 + n + n_o:],
        y_min=y_min, y_max=y_max, y_mean=y_mean,
        out_min=out_min, out_max=out_max, out_mean=out_mean,
        angle_index=angle_index, angle_start=a_start, angle_end=a_end, angle_rate=a_rate,
        poincare_t=Q[:nq, 0], poincare_y=Q[:nq, 1:1 + n], poincare_out=Q[:nq, 1 + n:],
        event_t=E[:ne, 0], event_index=E[:ne, 1].astype(np.int64),
        event_direction=E[:ne, 2].astype(np.int64), event_y=E[:ne, 3:],
        t_final=t_fin, y_final=y_out, t_window=tw,
        n_steps=int(ist[_IS_NSTEPS]), n_rejected=int(ist[_IS_NREJ]), n_rhs=int(ist[_IS_NRHS]),
        n_events=int(ist[_IS_NEV]), n_located=int(ist[_IS_NEV_LOC]),
        n_zeno=int(ist[_IS_NZENO]), n_nudge_failed=int(ist[_IS_NNUDGE_FAIL]),
        n_samples_dropped=int(ist[_IS_NSAMP_DROP]),
        n_poincare_dropped=int(ist[_IS_NPOINC_DROP]),
        n_events_dropped=int(ist[_IS_NEV_DROP]),
        status=status, message=msg, t_fail=t_fail,
        failure=_FAILURES.get(fail, "") if status == -1 else "",
        y_fail=y_fail if status == -1 else np.empty(0),
        method=method,
        options={"dt": dt, "rtol": rtol_f, "atol": atol, "adaptive": not fixed,
                 "events": ("off", "detect", "locate")[evmode], "dt_out": dt_out,
                 "every": every_i or None, "t_transient": t_obs, "poincare": poincare},
    )
    if status == -1 and raise_on_failure:
        raise SimulationError(msg, res)
    return res
