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

*Event location* (switching functions ``events``; a sign change is a switch). The right-hand
side is discontinuous across a switching surface, so an RK step whose stages sample both sides
has an O(h) local error, whatever the method's order. After each trial step, the sign of every
event function at the step end is compared with the step start. On a change:

1. the earliest root on the trial step's dense output (DOPRI5's 4th-order extension, or the
   cubic Hermite interpolant for RK4) is bracketed by the Illinois method to the time tolerance,
   component by component, so the old-side end of the bracket has *all* components on the old
   side;
2. the step is redone from the step start to that old-side point (a re-step, not the
   interpolated state: the interpolant of a step that straddles the switch was built from
   stages on both sides and is only O(h) accurate, while the re-step's stages all lie on the
   old side and keep the method's local order). If the re-step still ends across the surface,
   its own, much less polluted, dense output is searched again;
3. the internal stage states of the re-step are checked too: a stage at c = 1 (the RK4 k4, the
   DOPRI5 k6 state) differs from the step's result by O(h^3) and can lie across the surface
   when the step ends on it. Then the step is shortened by twice that distance (measured in
   time along the event function); the next step meets the surface after a very short time,
   where this distance is negligible;
4. the accepted event point lies on the old side, on the surface to within the time tolerance;
   a small explicit Euler step (the *nudge*, a few times the bracket width, grown if needed)
   moves the state across, the right-hand side is evaluated there (the new branch; the FSAL
   value is discarded) and integration continues. The nudge's error is O(delta) with
   delta ~ 1e-12, far below any tolerance.

Events closer together than ``min_event_gap`` count as rapid; after ``max_rapid_events`` of
those in a row (a Zeno or chattering situation, e.g. a sliding mode) location is suspended for
one step, which then crosses the surface unlocated under normal step control (counted in
``n_zeno``). A run therefore always makes progress.

*Observers* are evaluated at every observation point (the window start, each accepted step end,
each event point and nudged point) and, through the dense output, at interpolated times, so a
long run needs O(1) memory: decimated samples (every k-th step or a uniform ``dt_out`` grid),
running extrema, time averages (trapezoidal rule over the observation points; the jump at a
located event falls into the nudge interval, so averages of discontinuous outputs such as a
contact indicator stay accurate), unwrapped angle outputs and their mean rates, Poincare
samples (stroboscopic or at a section), event records, all after a transient.
"""

from __future__ import annotations

import math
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
    "integrate",
    "driver",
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
_IS_NEVCALL = 13
_IS_STARTED = 14
_IS_EVERY_CNT = 15
_IS_GRID_K = 16
_IS_STROBE_K = 17
_IS_NEV_LOC = 18
_IS_SIZE = 19

# float statistics / observer state
_FS_T = 0
_FS_T_FAIL = 1
_FS_H = 2
_FS_T_START = 3
_FS_T_PREV = 4
_FS_H_FAIL = 5
_FS_SIZE = 6

# Dormand-Prince 5(4) (Hairer, Norsett, Wanner; dopri5.f)
_C2 = 0.2
_C3 = 0.3
_C4 = 0.8
_C5 = 8.0 / 9.0
_A21 = 0.2
_A31 = 3.0 / 40.0
_A32 = 9.0 / 40.0
_A41 = 44.0 / 45.0
_A42 = -56.0 / 15.0
_A43 = 32.0 / 9.0
_A51 = 19372.0 / 6561.0
_A52 = -25360.0 / 2187.0
_A53 = 64448.0 / 6561.0
_A54 = -212.0 / 729.0
_A61 = 9017.0 / 3168.0
_A62 = -355.0 / 33.0
_A63 = 46732.0 / 5247.0
_A64 = 49.0 / 176.0
_A65 = -5103.0 / 18656.0
_B1 = 35.0 / 384.0
_B3 = 500.0 / 1113.0
_B4 = 125.0 / 192.0
_B5 = -2187.0 / 6784.0
_B6 = 11.0 / 84.0
_E1 = 71.0 / 57600.0
_E3 = -71.0 / 16695.0
_E4 = 71.0 / 1920.0
_E5 = -17253.0 / 339200.0
_E6 = 22.0 / 525.0
_E7 = -1.0 / 40.0
_D1 = -12715105075.0 / 11282082432.0
_D3 = 87487479700.0 / 32700410799.0
_D4 = -10690763975.0 / 1880347072.0
_D5 = 701980252875.0 / 199316789632.0
_D6 = -1453857185.0 / 822651844.0
_D7 = 69997945.0 / 29380423.0

# PI step control (Hairer's dopri5 defaults)
_SAFE = 0.9
_FACC1 = 5.0  # 1 / fac1, fac1 = 0.2: the step shrinks at most 5x
_FACC2 = 0.1  # 1 / fac2, fac2 = 10: the step grows at most 10x
_BETA = 0.04
_EXPO1 = 0.2 - 0.75 * _BETA

_jit = numba.njit(error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)

# ----------------------------------------------------------------------------------------------
# small compiled helpers
# ----------------------------------------------------------------------------------------------


@_jit
def _kcall(f, t, y, p, out):
    """The only place a kernel function is called (one first-class call site keeps compiling
    fast: numba emits a Python-API fallback path at every such site)."""
    f(t, y, p, out)


@_jit
def _stage_c(method, s):
    if method == _RK4:
        if s == 1 or s == 2:
            return 0.5
        return 1.0
    if s == 1:
        return _C2
    if s == 2:
        return _C3
    if s == 3:
        return _C4
    if s == 4:
        return _C5
    return 1.0


@_jit
def _n_stages(method):
    return 4 if method == _RK4 else 6


@_jit
def _all_finite(y):
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    return True


@_jit
def _crossed(ga, gb):
    """Whether any finite component changed side (side = value > 0)."""
    for k in range(ga.shape[0]):
        a = ga[k]
        b = gb[k]
        if (a > 0.0) != (b > 0.0) and math.isfinite(a) and math.isfinite(b):
            return True
    return False


@_jit
def _flipped(a, b):
    return (a > 0.0) != (b > 0.0) and math.isfinite(a) and math.isfinite(b)


@_jit
def _wrap(d):
    """``d`` reduced to [-pi, pi)."""
    return d - _TWO_PI * math.floor((d + math.pi) / _TWO_PI)


@_jit
def _dense(rc, theta, out):
    th1 = 1.0 - theta
    for i in range(out.shape[0]):
        out[i] = rc[0, i] + theta * (
            rc[1, i] + th1 * (rc[2, i] + theta * (rc[3, i] + th1 * rc[4, i]))
        )


@_jit
def _dense1(rc, theta, i):
    th1 = 1.0 - theta
    return rc[0, i] + theta * (rc[1, i] + th1 * (rc[2, i] + theta * (rc[3, i] + th1 * rc[4, i])))


@_jit
def _build_rc(method, y, ynew, K, h, rc):
    """Dense-output coefficients of the step (t, y) -> (t + h, ynew).

    DOPRI5: its 4th-order continuous extension (Hairer's CONTD5). RK4: the cubic Hermite
    interpolant on (y, f(y)) and (ynew, f(ynew)); it is the same formula with rc[4] = 0.
    ``K[0]`` holds f at the step start, ``K[6]`` f at the step end.
    """
    dp = method == _DOPRI5
    for i in range(y.shape[0]):
        d = ynew[i] - y[i]
        bspl = h * K[0, i] - d
        rc[0, i] = y[i]
        rc[1, i] = d
        rc[2, i] = bspl
        rc[3, i] = d - h * K[6, i] - bspl
        if dp:
            rc[4, i] = h * (
                _D1 * K[0, i]
                + _D3 * K[2, i]
                + _D4 * K[3, i]
                + _D5 * K[4, i]
                + _D6 * K[5, i]
                + _D7 * K[6, i]
            )
        else:
            rc[4, i] = 0.0


@_jit
def _build_linear(y, yb, rc):
    for i in range(y.shape[0]):
        rc[0, i] = y[i]
        rc[1, i] = yb[i] - y[i]
        rc[2, i] = 0.0
        rc[3, i] = 0.0
        rc[4, i] = 0.0


@_jit
def _trial(method, rhs, t, y, h, p, K, Y, ynew, yerr):
    """One trial step from (t, y) of size h. K[0] = f(t, y) on entry.

    Fills the stage derivatives K[1..], the internal stage states Y[1..n_stages-1], the result
    ``ynew``, ``K[6]`` = f(t + h, ynew) (FSAL; RK4 evaluates it too, for its Hermite dense
    output and as the next step's k1) and, for DOPRI5, the error estimate ``yerr``.
    Returns the number of right-hand-side evaluations.
    """
    n = y.shape[0]
    if method == _RK4:
        hh = 0.5 * h
        for i in range(n):
            Y[1, i] = y[i] + hh * K[0, i]
        _kcall(rhs, t + hh, Y[1], p, K[1])
        for i in range(n):
            Y[2, i] = y[i] + hh * K[1, i]
        _kcall(rhs, t + hh, Y[2], p, K[2])
        for i in range(n):
            Y[3, i] = y[i] + h * K[2, i]
        _kcall(rhs, t + h, Y[3], p, K[3])
        h6 = h / 6.0
        for i in range(n):
            ynew[i] = y[i] + h6 * (K[0, i] + 2.0 * (K[1, i] + K[2, i]) + K[3, i])
            yerr[i] = 0.0
        _kcall(rhs, t + h, ynew, p, K[6])
        return 4
    for i in range(n):
        Y[1, i] = y[i] + h * _A21 * K[0, i]
    _kcall(rhs, t + _C2 * h, Y[1], p, K[1])
    for i in range(n):
        Y[2, i] = y[i] + h * (_A31 * K[0, i] + _A32 * K[1, i])
    _kcall(rhs, t + _C3 * h, Y[2], p, K[2])
    for i in range(n):
        Y[3, i] = y[i] + h * (_A41 * K[0, i] + _A42 * K[1, i] + _A43 * K[2, i])
    _kcall(rhs, t + _C4 * h, Y[3], p, K[3])
    for i in range(n):
        Y[4, i] = y[i] + h * (_A51 * K[0, i] + _A52 * K[1, i] + _A53 * K[2, i] + _A54 * K[3, i])
    _kcall(rhs, t + _C5 * h, Y[4], p, K[4])
    for i in range(n):
        Y[5, i] = y[i] + h * (
            _A61 * K[0, i] + _A62 * K[1, i] + _A63 * K[2, i] + _A64 * K[3, i] + _A65 * K[4, i]
        )
    _kcall(rhs, t + h, Y[5], p, K[5])
    for i in range(n):
        ynew[i] = y[i] + h * (
            _B1 * K[0, i] + _B3 * K[2, i] + _B4 * K[3, i] + _B5 * K[4, i] + _B6 * K[5, i]
        )
    _kcall(rhs, t + h, ynew, p, K[6])
    for i in range(n):
        yerr[i] = h * (
            _E1 * K[0, i]
            + _E3 * K[2, i]
            + _E4 * K[3, i]
            + _E5 * K[4, i]
            + _E6 * K[5, i]
            + _E7 * K[6, i]
        )
    return 6


@_jit
def _errnorm(y, ynew, yerr, atol, rtol):
    n = y.shape[0]
    s = 0.0
    for i in range(n):
        sk = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
        e = yerr[i] / sk
        s += e * e
    return math.sqrt(s / n)


@_jit
def _initial_step(rhs, t, y, p, f0, t_end, h_max, rtol, atol, wy, f1):
    """Hairer's starting step size for a 5th-order method (dopri5.f, HINIT)."""
    n = y.shape[0]
    dnf = 0.0
    dny = 0.0
    for i in range(n):
        sk = atol[i] + rtol * abs(y[i])
        dnf += (f0[i] / sk) ** 2
        dny += (y[i] / sk) ** 2
    if dnf <= 1e-10 or dny <= 1e-10:
        h = 1e-6
    else:
        h = math.sqrt(dny / dnf) * 0.01
    h = min(h, h_max, t_end - t)
    for i in range(n):
        wy[i] = y[i] + h * f0[i]
    _kcall(rhs, t + h, wy, p, f1)
    der2 = 0.0
    for i in range(n):
        sk = atol[i] + rtol * abs(y[i])
        der2 += ((f1[i] - f0[i]) / sk) ** 2
    der2 = math.sqrt(der2) / h
    der12 = max(abs(der2), math.sqrt(dnf))
    if der12 <= 1e-15:
        h1 = max(1e-6, h * 1e-3)
    else:
        h1 = (0.01 / der12) ** 0.2
    return min(100.0 * h, h1, h_max, t_end - t)


# ----------------------------------------------------------------------------------------------
# event location
# ----------------------------------------------------------------------------------------------


@_jit
def _find_root(events, p, rc, t, h, g0, g1, ttol, wy, ga, gb, gm):
    """Earliest switch on the dense output ``rc`` of the step (t, t + h].

    ``g0``/``g1``: event values at the step ends (some component changed side). Returns
    ``(lo, hi, k)`` in units of the step (theta): at ``lo`` every component is on its ``g0`` side
    (values left in ``ga``), at ``hi`` component ``k`` has changed side (values in ``gb``), and
    ``(hi - lo) * h <= ttol``. Illinois (modified regula falsi) per component, with bisection
    whenever it stalls; if another component already changed side at ``lo``, it is searched on
    [0, lo] next, so the earliest switch wins.
    """
    m = g0.shape[0]
    tol = max(ttol / h, 4.0 * _EPS)
    for k in range(m):
        gb[k] = g1[k]
        ga[k] = g0[k]
    hi = 1.0
    lo = 0.0
    kev = -1
    for _pass in range(2 * m + 2):
        j = -1
        for k in range(m):
            if _flipped(g0[k], gb[k]):
                j = k
                break
        if j < 0:
            break
        kev = j
        a = 0.0
        fa = g0[j]
        for k in range(m):
            ga[k] = g0[k]
        b = hi
        fb = gb[j]
        side_a = fa > 0.0
        kept = 0
        w_check = b - a
        bisect = False
        it = 0
        while b - a > tol and it < 200:
            it += 1
            if bisect:
                x = 0.5 * (a + b)
            else:
                den = fa - fb
                x = a + (b - a) * (fa / den) if den != 0.0 else 0.5 * (a + b)
                if not (x > a and x < b):
                    x = 0.5 * (a + b)
            _dense(rc, x, wy)
            _kcall(events, t + x * h, wy, p, gm)
            fx = gm[j]
            if (fx > 0.0) == side_a:
                a = x
                fa = fx
                for k in range(m):
                    ga[k] = gm[k]
                if kept == 1:
                    fb *= 0.5
                kept = 1
            else:
                b = x
                fb = fx
                for k in range(m):
                    gb[k] = gm[k]
                if kept == 2:
                    fa *= 0.5
                kept = 2
            if it % 3 == 0:
                bisect = (b - a) > 0.5 * w_check
                w_check = b - a
        lo = a
        hi = b
        if not _crossed(g0, ga):
            break
        # another component switched before lo: search [0, lo] for it
        hi = lo
        for k in range(m):
            gb[k] = ga[k]
    return lo, hi, kev


@_jit
def _stage_check(method, events, p, t, h, Y, g0, g1, gs):
    """-1 if no internal stage state of the step lies across a switching surface.

    Otherwise a shorter step that avoids it: for a stage at c = 1 (whose state differs from the
    step's result by O(h^3)), h minus twice that difference measured in time along the event
    function; for an earlier stage (the trajectory grazes the surface), half the stage time.
    """
    ns = _n_stages(method)
    m = g0.shape[0]
    best = -1.0
    for s in range(1, ns):
        c = _stage_c(method, s)
        _kcall(events, t + c * h, Y[s], p, gs)
        if not _crossed(g0, gs):
            continue
        if c < 1.0:
            hc = 0.5 * c * h
        else:
            hc = h
            for k in range(m):
                if _flipped(g0[k], gs[k]):
                    slope = abs(g1[k] - g0[k]) / h
                    dev = abs(gs[k] - g1[k])
                    cand = h - 2.0 * dev / slope if slope > 0.0 else 0.5 * h
                    hc = min(hc, cand)
            hc = max(hc, 0.5 * h)
        if best < 0.0 or hc < best:
            best = hc
    return best


@_jit
def _locate_step(method, rhs, events, p, t, y, h_try, K, Y, ynew, yerr, rc, g0, g1, ga, gb, gm,
                 gs, wy, ttol_user, cnt):
    """Replace a trial step that crosses a switching surface by one that ends on it.

    On entry the trial (t, y) -> (t + h_try, ynew) is in K, Y, ynew, yerr and its end event
    values in ``g1`` (with a side change). Returns ``(code, h, width, k, slope)``:

    - 1: the step now ends at the surface (old side; the last trial, of size h, is in the
      arrays); ``width`` is the bracket width in time, ``k`` the switching component, ``slope``
      its rate of change along the step (for the nudge);
    - 2: the step was shortened so that no stage lies across (a normal step, of size h);
    - 3: the switch lies within the time tolerance of t: no step, only the nudge is needed;
    - 4: gave up after many tries; the last trial (size h) stands as an unlocated step.

    ``cnt[0]`` accumulates right-hand-side evaluations, ``cnt[1]`` event-function calls.
    """
    h_cur = h_try
    h_done = h_try
    need_locate = True
    kind = 1
    width = 0.0
    kev = -1
    h_e = h_try
    for _it in range(16):
        if need_locate:
            _build_rc(method, y, ynew, K, h_cur, rc)
            ttol = max(ttol_user, 16.0 * _EPS * max(abs(t), h_cur))
            lo, hi, kev = _find_root(events, p, rc, t, h_cur, g0, g1, ttol, wy, ga, gb, gm)
            width = (hi - lo) * h_cur
            h_e = lo * h_cur
            kind = 1
            if t + h_e <= t:
                slope = (gb[kev] - ga[kev]) / width if width > 0.0 else 0.0
                return 3, 0.0, width, kev, slope
        cnt[0] += _trial(method, rhs, t, y, h_e, p, K, Y, ynew, yerr)
        h_done = h_e
        _kcall(events, t + h_e, ynew, p, g1)
        cnt[1] += 1
        if _crossed(g0, g1):
            h_cur = h_e
            need_locate = True
            continue
        hpull = _stage_check(method, events, p, t, h_e, Y, g0, g1, gs)
        cnt[1] += _n_stages(method) - 1
        if hpull < 0.0:
            if kind == 1:
                slope = (g1[kev] - g0[kev]) / h_e
                return 1, h_e, width, kev, slope
            return 2, h_e, 0.0, -1, 0.0
        h_e = hpull
        kind = 2
        need_locate = False
    return 4, h_done, 0.0, -1, 0.0


@_jit
def _nudge(events, p, t, y, f0, g_at, width, kev, slope, h_scale, yb, gnew):
    """A small Euler step from the event point across the surface; its size, or -1."""
    d = 2.0 * width
    if kev >= 0 and slope != 0.0 and math.isfinite(slope):
        d = max(d, 1.5 * abs(g_at[kev]) / abs(slope))
    floor = 8.0 * _EPS * max(abs(t), h_scale, 1e-300)
    d = max(d, floor)
    cap = max(1e-3 * h_scale, 16.0 * d)
    n = y.shape[0]
    for _it in range(40):
        for i in range(n):
            yb[i] = y[i] + d * f0[i]
        _kcall(events, t + d, yb, p, gnew)
        if _crossed(g_at, gnew):
            return d
        d *= 4.0
        if d > cap:
            break
    return -1.0


# ----------------------------------------------------------------------------------------------
# observers
# ----------------------------------------------------------------------------------------------


@_jit
def _push_sample(t, y, wo, aacc, aidx, track, s_t, s_y, s_o, s_a, ist):
    """Store one sample; the angles are unwrapped against the previous observation point."""
    k = ist[_IS_NSAMP]
    if k >= s_t.shape[0]:
        ist[_IS_NSAMP_DROP] += 1
        return
    s_t[k] = t
    for i in range(y.shape[0]):
        s_y[k, i] = y[i]
    if track:
        for i in range(s_o.shape[1]):
            s_o[k, i] = wo[i]
        for j in range(aidx.shape[0]):
            s_a[k, j] = aacc[1, j] + _wrap(wo[aidx[j]] - aacc[0, j])
    ist[_IS_NSAMP] = k + 1


@_jit
def _push_poincare(t, y, wo, track, q_t, q_y, q_o, ist):
    k = ist[_IS_NPOINC]
    if k >= q_t.shape[0]:
        ist[_IS_NPOINC_DROP] += 1
        return
    q_t[k] = t
    for i in range(y.shape[0]):
        q_y[k, i] = y[i]
    if track:
        for i in range(q_o.shape[1]):
            q_o[k, i] = wo[i]
    ist[_IS_NPOINC] = k + 1


@_jit
def _obs_first(outputs, p, t, y, fc, ic, aidx, yacc, oacc, aacc, s_t, s_y, s_o, s_a, q_t, q_y,
               q_o, ist, fst, wo):
    """The first observation point (the window start)."""
    track = ic[_IC_TRACK_OUT] != 0
    ist[_IS_STARTED] = 1
    fst[_FS_T_START] = t
    fst[_FS_T_PREV] = t
    for i in range(y.shape[0]):
        yacc[0, i] = y[i]
        yacc[1, i] = y[i]
        yacc[2, i] = 0.0
        yacc[3, i] = y[i]
    if track:
        _kcall(outputs, t, y, p, wo)
        for i in range(wo.shape[0]):
            oacc[0, i] = wo[i]
            oacc[1, i] = wo[i]
            oacc[2, i] = 0.0
            oacc[3, i] = wo[i]
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            aacc[0, j] = raw
            aacc[1, j] = raw
            aacc[2, j] = raw
    if fc[_FC_DT_OUT] > 0.0:
        _push_sample(t, y, wo, aacc, aidx, track, s_t, s_y, s_o, s_a, ist)
        ist[_IS_GRID_K] = 1
    elif ic[_IC_EVERY] > 0:
        _push_sample(t, y, wo, aacc, aidx, track, s_t, s_y, s_o, s_a, ist)
        ist[_IS_EVERY_CNT] = 0
    T = fc[_FC_STROBE_T]
    if T > 0.0:
        ph = fc[_FC_STROBE_PHASE]
        k0 = math.ceil((t - ph) / T)
        if ph + (k0 - 1) * T >= t - 1e-12 * T:
            k0 -= 1
        if ph + k0 * T <= t + 1e-12 * T:
            _push_poincare(t, y, wo, track, q_t, q_y, q_o, ist)
            k0 += 1
        ist[_IS_STROBE_K] = k0


@_jit
def _section_root(rc, i, value, a, b, tol):
    """theta in [a, b] where the dense output's component i crosses ``value`` (Illinois)."""
    fa = _dense1(rc, a, i) - value
    fb = _dense1(rc, b, i) - value
    if fa == 0.0:
        return a
    side_a = fa > 0.0
    kept = 0
    it = 0
    w_check = b - a
    bisect = False
    while b - a > tol and it < 200:
        it += 1
        if bisect:
            x = 0.5 * (a + b)
        else:
            den = fa - fb
            x = a + (b - a) * (fa / den) if den != 0.0 else 0.5 * (a + b)
            if not (x > a and x < b):
                x = 0.5 * (a + b)
        fx = _dense1(rc, x, i) - value
        if fx == 0.0:
            return x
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
    # final secant estimate inside the bracket
    den = fa - fb
    if den != 0.0:
        x = a + (b - a) * (fa / den)
        if x >= a and x <= b:
            return x
    return 0.5 * (a + b)


@_jit
def _obs_interval(outputs, p, t_a, h, rc, t_b, y_b, fc, ic, aidx, yacc, oacc, aacc, s_t, s_y,
                  s_o, s_a, q_t, q_y, q_o, ist, fst, wy, wo):
    """Observe the interval (t_a, t_b] of the trajectory (dense output ``rc``, end state y_b)."""
    track = ic[_IC_TRACK_OUT] != 0
    if ist[_IS_STARTED] == 0:
        t_obs = fc[_FC_T_OBS]
        if t_obs > t_b:
            return
        _dense(rc, (t_obs - t_a) / h, wy)
        _obs_first(outputs, p, t_obs, wy, fc, ic, aidx, yacc, oacc, aacc, s_t, s_y, s_o, s_a,
                   q_t, q_y, q_o, ist, fst, wo)
        if t_obs >= t_b:
            # the window starts exactly at t_b: y_b is already observed
            return
    t_prev = fst[_FS_T_PREV]
    # uniform output grid
    dt_out = fc[_FC_DT_OUT]
    if dt_out > 0.0:
        t0w = fst[_FS_T_START]
        slack = 1e-9 * dt_out
        while True:
            tk = t0w + ist[_IS_GRID_K] * dt_out
            if tk > t_b + slack:
                break
            _dense(rc, (tk - t_a) / h, wy)
            if track:
                _kcall(outputs, tk, wy, p, wo)
            _push_sample(tk, wy, wo, aacc, aidx, track, s_t, s_y, s_o, s_a, ist)
            ist[_IS_GRID_K] += 1
    # stroboscopic Poincare samples
    T = fc[_FC_STROBE_T]
    if T > 0.0:
        ph = fc[_FC_STROBE_PHASE]
        slack = 1e-12 * T
        while True:
            tk = ph + ist[_IS_STROBE_K] * T
            if tk > t_b + slack:
                break
            _dense(rc, (tk - t_a) / h, wy)
            if track:
                _kcall(outputs, tk, wy, p, wo)
            _push_poincare(tk, wy, wo, track, q_t, q_y, q_o, ist)
            ist[_IS_STROBE_K] += 1
    # Poincare section: crossings of y[idx] = value
    idx = ic[_IC_SECTION_IDX]
    if idx >= 0:
        val = fc[_FC_SECTION_VALUE]
        va = yacc[3, idx] - val
        vb = y_b[idx] - val
        dirn = ic[_IC_SECTION_DIR]
        up = va < 0.0 and vb >= 0.0
        down = va > 0.0 and vb <= 0.0
        if (dirn >= 0 and up) or (dirn <= 0 and down):
            th_a = (t_prev - t_a) / h
            tol = max(fc[_FC_TTOL] / h, 16.0 * _EPS * max(abs(t_b), h) / h, 4.0 * _EPS)
            th = _section_root(rc, idx, val, th_a, 1.0, tol)
            ts = t_a + th * h
            _dense(rc, th, wy)
            if track:
                _kcall(outputs, ts, wy, p, wo)
            _push_poincare(ts, wy, wo, track, q_t, q_y, q_o, ist)
    # the end point
    dt = t_b - t_prev
    for i in range(y_b.shape[0]):
        v = y_b[i]
        if v < yacc[0, i]:
            yacc[0, i] = v
        if v > yacc[1, i]:
            yacc[1, i] = v
        yacc[2, i] += 0.5 * dt * (yacc[3, i] + v)
        yacc[3, i] = v
    if track:
        _kcall(outputs, t_b, y_b, p, wo)
        for i in range(wo.shape[0]):
            v = wo[i]
            if v < oacc[0, i]:
                oacc[0, i] = v
            if v > oacc[1, i]:
                oacc[1, i] = v
            oacc[2, i] += 0.5 * dt * (oacc[3, i] + v)
            oacc[3, i] = v
    every = ic[_IC_EVERY]
    if every > 0 and dt_out <= 0.0:
        ist[_IS_EVERY_CNT] += 1
        if ist[_IS_EVERY_CNT] >= every:
            _push_sample(t_b, y_b, wo, aacc, aidx, track, s_t, s_y, s_o, s_a, ist)
            ist[_IS_EVERY_CNT] = 0
    if track:
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            aacc[1, j] += _wrap(raw - aacc[0, j])
            aacc[0, j] = raw
    fst[_FS_T_PREV] = t_b


@_jit
def _record_events(ga, gb, t_e, y_e, lin_t0, lin_t1, linear, e_t, e_i, e_d, e_y, ist):
    """Record the components that changed side between ``ga`` and ``gb``."""
    for k in range(ga.shape[0]):
        if not _flipped(ga[k], gb[k]):
            continue
        te = t_e
        if linear:
            den = ga[k] - gb[k]
            te = lin_t0 + (lin_t1 - lin_t0) * (ga[k] / den) if den != 0.0 else lin_t1
        j = ist[_IS_NEV] - ist[_IS_NEV_DROP]
        ist[_IS_NEV] += 1
        if j >= e_t.shape[0]:
            ist[_IS_NEV_DROP] += 1
            continue
        e_t[j] = te
        e_i[j] = k
        e_d[j] = 1 if gb[k] > 0.0 else -1
        for i in range(y_e.shape[0]):
            e_y[j, i] = y_e[i]


@_jit
def _terminal_hit(ga, gb, term):
    for k in range(ga.shape[0]):
        if term[k] != 0 and _flipped(ga[k], gb[k]):
            return True
    return False


# ----------------------------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------------------------


def _driver_py(rhs, events, outputs, y0, p, fc, ic, atol, term, aidx, yacc, oacc, aacc, s_t, s_y,
               s_o, s_a, q_t, q_y, q_o, e_t, e_i, e_d, e_y, ist, fst, y_out, y_fail):
    """Integrate from fc[T0] to fc[T_END]; results go into the output arrays (see integrate)."""
    n = y0.shape[0]
    m = term.shape[0]
    n_out = oacc.shape[1]
    method = ic[_IC_METHOD]
    adaptive = ic[_IC_ADAPTIVE] != 0 and method == _DOPRI5
    evmode = ic[_IC_EVMODE] if m > 0 else _EV_OFF
    track = ic[_IC_TRACK_OUT] != 0
    max_steps = ic[_IC_MAX_STEPS]
    max_rapid = ic[_IC_MAX_RAPID]
    t0 = fc[_FC_T0]
    t_end = fc[_FC_T_END]
    dt = fc[_FC_DT]
    rtol = fc[_FC_RTOL]
    h_max = fc[_FC_H_MAX]
    h_min = fc[_FC_H_MIN]
    runaway = fc[_FC_RUNAWAY]
    ttol_user = fc[_FC_TTOL]
    ev_gap = fc[_FC_EVENT_GAP]
    dense_obs = (
        fc[_FC_DT_OUT] > 0.0 or fc[_FC_STROBE_T] > 0.0 or ic[_IC_SECTION_IDX] >= 0
    )

    # workspace, allocated once per run
    K = np.zeros((7, n))
    Y = np.zeros((7, n))
    y = y0.copy()
    ynew = np.zeros(n)
    yerr = np.zeros(n)
    yb = np.zeros(n)
    wy = np.zeros(n)
    rc = np.zeros((5, n))
    wo = np.zeros(n_out)
    g0 = np.zeros(m)
    g1 = np.zeros(m)
    ga = np.zeros(m)
    gb = np.zeros(m)
    gm = np.zeros(m)
    gs = np.zeros(m)
    gn = np.zeros(m)
    gprev = np.zeros(m)
    cnt = np.zeros(2, dtype=np.int64)

    for k in range(ist.shape[0]):
        ist[k] = 0
    ist[_IS_STATUS] = _RUNNING
    t = t0
    _kcall(rhs, t, y, p, K[0])
    nrhs = 1
    if evmode != _EV_OFF:
        _kcall(events, t, y, p, g0)
        ist[_IS_NEVCALL] += 1
    if fc[_FC_T_OBS] <= t0:
        _obs_first(outputs, p, t0, y, fc, ic, aidx, yacc, oacc, aacc, s_t, s_y, s_o, s_a, q_t,
                   q_y, q_o, ist, fst, wo)

    if adaptive:
        if dt > 0.0:
            h = min(dt, h_max)
        else:
            h = _initial_step(rhs, t, y, p, K[0], t_end, h_max, rtol, atol, wy, K[1])
            nrhs += 1
    else:
        h = dt
    facold = 1e-4
    last_rej = False
    t_base = t
    m_base = 0
    allow_loc = True
    rapid = 0
    t_last_ev = -np.inf
    nsteps = 0
    nrej = 0

    while True:
        if nsteps >= max_steps:
            ist[_IS_STATUS] = -1
            ist[_IS_FAIL] = FAIL_MAX_STEPS
            fst[_FS_T_FAIL] = t
            for i in range(n):
                y_fail[i] = y[i]
            break
        last = False
        if adaptive:
            h = min(h, h_max)
            if t + h >= t_end:
                h_try = t_end - t
                last = True
            else:
                h_try = h
        else:
            t_next = t_base + (m_base + 1) * dt
            if t_next >= t_end - 1e-9 * dt:
                t_next = t_end
                last = True
            h_try = t_next - t
        h_orig = h_try
        nrhs += _trial(method, rhs, t, y, h_try, p, K, Y, ynew, yerr)
        finite = _all_finite(ynew) and _all_finite(K[6])
        code = 0
        width = 0.0
        kev = -1
        slope = 0.0
        if evmode != _EV_OFF and finite:
            _kcall(events, t + h_try, ynew, p, g1)
            ist[_IS_NEVCALL] += 1
            if evmode == _EV_LOCATE and allow_loc and _crossed(g0, g1):
                cnt[0] = 0
                cnt[1] = 0
                code, h_e, width, kev, slope = _locate_step(
                    method, rhs, events, p, t, y, h_try, K, Y, ynew, yerr, rc, g0, g1, ga, gb,
                    gm, gs, wy, ttol_user, cnt)
                nrhs += cnt[0]
                ist[_IS_NEVCALL] += cnt[1]
                if code != 3:
                    h_try = h_e
                    last = False
                    finite = _all_finite(ynew) and _all_finite(K[6])
        if code == 3:
            # the switch is at the current point: nudge across, no step
            d = _nudge(events, p, t, y, K[0], g0, width, kev, slope, max(h_orig, abs(dt)), yb,
                       gn)
            if d > 0.0:
                if _terminal_hit(g0, gn, term):
                    _record_events(g0, gn, t, y, t, t, False, e_t, e_i, e_d, e_y, ist)
                    ist[_IS_NEV_LOC] += 1
                    ist[_IS_STATUS] = 1
                    break
                _record_events(g0, gn, t, y, t, t, False, e_t, e_i, e_d, e_y, ist)
                ist[_IS_NEV_LOC] += 1
                _build_linear(y, yb, rc)
                _obs_interval(outputs, p, t, d, rc, t + d, yb, fc, ic, aidx, yacc, oacc, aacc,
                              s_t, s_y, s_o, s_a, q_t, q_y, q_o, ist, fst, wy, wo)
                t = t + d
                for i in range(n):
                    y[i] = yb[i]
                _kcall(rhs, t, y, p, K[0])
                nrhs += 1
                for k in range(m):
                    g0[k] = gn[k]
                if t - t_last_ev < ev_gap:
                    rapid += 1
                else:
                    rapid = 0
                t_last_ev = t
                if rapid > max_rapid:
                    allow_loc = False
                    ist[_IS_NZENO] += 1
                    rapid = 0
                if not adaptive:
                    t_base = t
                    m_base = 0
            else:
                ist[_IS_NNUDGE_FAIL] += 1
                allow_loc = False
            continue

        hnew = h_try
        if adaptive:
            err = _errnorm(y, ynew, yerr, atol, rtol) if finite else np.inf
            if not err <= 1.0:
                nrej += 1
                if finite:
                    fac11 = err**_EXPO1
                    h = h_try / min(_FACC1, fac11 / _SAFE)
                else:
                    h = 0.2 * h_try
                last_rej = True
                h_floor = max(h_min, 16.0 * _EPS * abs(t))
                if h < h_floor:
                    ist[_IS_STATUS] = -1
                    ist[_IS_FAIL] = FAIL_UNDERFLOW
                    fst[_FS_T_FAIL] = t
                    fst[_FS_H_FAIL] = h
                    for i in range(n):
                        y_fail[i] = y[i]
                    break
                continue
            fac11 = err**_EXPO1
            fac = fac11 / facold**_BETA
            fac = max(_FACC2, min(_FACC1, fac / _SAFE))
            hnew = h_try / fac
            if last_rej:
                hnew = min(hnew, h_try)
            if code == 0:
                facold = max(err, 1e-4)
            last_rej = False
        elif not finite:
            ist[_IS_STATUS] = -1
            ist[_IS_FAIL] = FAIL_NONFINITE
            fst[_FS_T_FAIL] = t + h_try
            for i in range(n):
                y_fail[i] = ynew[i]
            break
        if runaway < np.inf:
            big = False
            for i in range(n):
                if abs(ynew[i]) > runaway:
                    big = True
            if big:
                ist[_IS_STATUS] = -1
                ist[_IS_FAIL] = FAIL_RUNAWAY
                fst[_FS_T_FAIL] = t + h_try
                for i in range(n):
                    y_fail[i] = ynew[i]
                break

        # accept the step
        t_new = t_end if last else t + h_try
        if dense_obs or ist[_IS_STARTED] == 0:
            _build_rc(method, y, ynew, K, h_try, rc)
        _obs_interval(outputs, p, t, h_try, rc, t_new, ynew, fc, ic, aidx, yacc, oacc, aacc,
                      s_t, s_y, s_o, s_a, q_t, q_y, q_o, ist, fst, wy, wo)
        t_start_step = t
        t = t_new
        for i in range(n):
            y[i] = ynew[i]
            K[0, i] = K[6, i]
        nsteps += 1
        allow_loc = True
        if evmode != _EV_OFF:
            for k in range(m):
                gprev[k] = g0[k]
                g0[k] = g1[k]
            if code != 1 and _crossed(gprev, g0):
                # an unlocated switch (event detection only, or location suspended)
                _record_events(gprev, g0, t, y, t_start_step, t, True, e_t, e_i, e_d, e_y, ist)
                if _terminal_hit(gprev, g0, term):
                    ist[_IS_STATUS] = 1
                    break
        if adaptive:
            h = hnew if code == 0 else max(h_orig, hnew)
        elif code == 0:
            m_base += 1

        if code == 1:
            d = _nudge(events, p, t, y, K[0], g0, width, kev, slope, max(h_try, abs(dt)), yb,
                       gn)
            if d > 0.0:
                _record_events(g0, gn, t, y, t, t, False, e_t, e_i, e_d, e_y, ist)
                ist[_IS_NEV_LOC] += 1
                if _terminal_hit(g0, gn, term):
                    ist[_IS_STATUS] = 1
                    break
                _build_linear(y, yb, rc)
                _obs_interval(outputs, p, t, d, rc, t + d, yb, fc, ic, aidx, yacc, oacc, aacc,
                              s_t, s_y, s_o, s_a, q_t, q_y, q_o, ist, fst, wy, wo)
                t = t + d
                for i in range(n):
                    y[i] = yb[i]
                _kcall(rhs, t, y, p, K[0])
                nrhs += 1
                for k in range(m):
                    g0[k] = gn[k]
                if t - t_last_ev < ev_gap:
                    rapid += 1
                else:
                    rapid = 0
                t_last_ev = t
                if rapid > max_rapid:
                    allow_loc = False
                    ist[_IS_NZENO] += 1
                    rapid = 0
            else:
                ist[_IS_NNUDGE_FAIL] += 1
            if not adaptive:
                t_base = t
                m_base = 0
        if last or t >= t_end:
            ist[_IS_STATUS] = 0
            break

    ist[_IS_NSTEPS] = nsteps
    ist[_IS_NREJ] = nrej
    ist[_IS_NRHS] = nrhs
    fst[_FS_T] = t
    fst[_FS_H] = h
    for i in range(n):
        y_out[i] = y[i]


_F8 = types.float64
_I8 = types.int64
_A1 = types.Array(_F8, 1, "C")
_A2 = types.Array(_F8, 2, "C")
_I1 = types.Array(_I8, 1, "C")
_KERNEL_FN = types.FunctionType(types.void(_F8, _A1, _A1, _A1))
_KERNEL_ARGS = (_F8, _A1, _A1, _A1)
_DRIVER_SIG = types.void(
    _KERNEL_FN, _KERNEL_FN, _KERNEL_FN,  # rhs, events, outputs
    _A1, _A1, _A1, _I1, _A1, _I1, _I1,  # y0, p, fc, ic, atol, term, aidx
    _A2, _A2, _A2,  # yacc, oacc, aacc
    _A1, _A2, _A2, _A2,  # s_t, s_y, s_o, s_a
    _A1, _A2, _A2,  # q_t, q_y, q_o
    _A1, _I1, _I1, _A2,  # e_t, e_i, e_d, e_y
    _I1, _A1, _A1, _A1,  # ist, fst, y_out, y_fail
)

_DRIVER: Any = None


def driver() -> Any:
    """The compiled driver (compiled, or loaded from numba's cache, on first use)."""
    global _DRIVER
    if _DRIVER is None:
        _DRIVER = numba.njit(_DRIVER_SIG, cache=True, error_model="numpy")(_driver_py)
    return _DRIVER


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
    t_fail: float = math.nan
    y_fail: np.ndarray = field(default_factory=lambda: np.empty(0))
    method: str = ""
    options: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """True unless the run failed (status >= 0)."""
        return self.status >= 0


_CHECKED_FUNCS: dict[int, Any] = {}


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
    atol_a = np.ascontiguousarray(np.broadcast_to(np.asarray(atol, dtype=np.float64), (n,)))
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
    runaway_f = math.inf if runaway is None else _pos_float("runaway", runaway)
    max_steps_i = 2**62 if max_steps is None else _count("max_steps", max_steps)
    ev_tol = _pos_float("event_tol", event_tol, allow_zero=True)
    gap = _pos_float("min_event_gap", min_event_gap, allow_zero=True)
    max_rapid = _count("max_rapid_events", max_rapid_events)

    _check_kernel_function(mod.rhs, "rhs")
    _check_kernel_function(mod.events, "events")
    _check_kernel_function(mod.outputs, "outputs")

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
    yacc = np.zeros((4, n))
    oacc = np.zeros((4, n_out))
    aacc = np.zeros((3, n_ang))
    s_t = np.empty(ms)
    s_y = np.empty((ms, n))
    s_o = np.empty((ms, n_o))
    s_a = np.empty((ms, n_ang))
    q_t = np.empty(mq)
    q_y = np.empty((mq, n))
    q_o = np.empty((mq, n_o))
    e_t = np.empty(me)
    e_i = np.empty(me, dtype=np.int64)
    e_d = np.empty(me, dtype=np.int64)
    e_y = np.empty((me, n))
    ist = np.zeros(_IS_SIZE, dtype=np.int64)
    fst = np.zeros(_FS_SIZE)
    y_out = np.empty(n)
    y_fail = np.full(n, np.nan)

    driver()(mod.rhs, mod.events, mod.outputs, y0a, pa, fc, ic, atol_a, term, aidx, yacc, oacc,
             aacc, s_t, s_y, s_o, s_a, q_t, q_y, q_o, e_t, e_i, e_d, e_y, ist, fst, y_out, y_fail)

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
    if started:
        y_min, y_max = yacc[0].copy(), yacc[1].copy()
        y_mean = yacc[2] / span if span > 0 else yacc[3].copy()
    else:
        y_min = y_max = y_mean = nan_n
    if started and outputs:
        out_min, out_max = oacc[0].copy(), oacc[1].copy()
        out_mean = oacc[2] / span if span > 0 else oacc[3].copy()
        a_start, a_end = aacc[2].copy(), aacc[1].copy()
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
        t=s_t[:ns], y=s_y[:ns], out=s_o[:ns], angle=s_a[:ns],
        y_min=y_min, y_max=y_max, y_mean=y_mean,
        out_min=out_min, out_max=out_max, out_mean=out_mean,
        angle_index=angle_index, angle_start=a_start, angle_end=a_end, angle_rate=a_rate,
        poincare_t=q_t[:nq], poincare_y=q_y[:nq], poincare_out=q_o[:nq],
        event_t=e_t[:ne], event_index=e_i[:ne], event_direction=e_d[:ne], event_y=e_y[:ne],
        t_final=t_fin, y_final=y_out, t_window=tw,
        n_steps=int(ist[_IS_NSTEPS]), n_rejected=int(ist[_IS_NREJ]), n_rhs=int(ist[_IS_NRHS]),
        n_events=int(ist[_IS_NEV]), n_located=int(ist[_IS_NEV_LOC]),
        n_zeno=int(ist[_IS_NZENO]), n_nudge_failed=int(ist[_IS_NNUDGE_FAIL]),
        n_samples_dropped=int(ist[_IS_NSAMP_DROP]),
        n_poincare_dropped=int(ist[_IS_NPOINC_DROP]),
        n_events_dropped=int(ist[_IS_NEV_DROP]),
        status=status, message=msg, t_fail=t_fail,
        y_fail=y_fail if status == -1 else np.empty(0),
        method=method,
        options={"dt": dt, "rtol": rtol_f, "atol": atol, "adaptive": not fixed,
                 "events": ("off", "detect", "locate")[evmode], "dt_out": dt_out,
                 "every": every_i or None, "t_transient": t_obs, "poincare": poincare},
    )
    if status == -1 and raise_on_failure:
        raise SimulationError(msg, res)
    return res
