"""The compiled tangent loop: the driver's own step, event location and nudge, with the
tangent vectors carried along (the numerics are explained in :mod:`pipsym.integrate.tangent`).

Compiled like the driver (config.jit: no reference counting); the cached entry point's name
carries the package's SOURCE_HASH (driver.py), so an edit anywhere recompiles it.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
from numba import types

from .config import CONFIG, EV_OFF, RUNNING, STATE, flipped, jit
from .driver import (
    _ACCEPT,
    _RETRY,
    _STOP,
    JAC_FN,
    KERNEL_FN,
    SOURCE_HASH,
    _commit_nudge,
    _commit_step,
    _cross_switch,
    _method_step,
    _variant_globals,
    copy_function,
)
from .events import G0, G_ROWS, GN
from .methods import stage_states

__all__ = ["TCONFIG", "TSTATE", "orthonormalize", "saltation", "tangent_driver", "tangent_step"]

#: The tangent run's own configuration and counters (one record each).
TCONFIG = np.dtype([("renorm_dt", np.float64), ("saltation", np.int64)], align=True)
TSTATE = np.dtype([
    ("n_renorm", np.int64), ("n_renorm_dropped", np.int64), ("n_saltations", np.int64),
    ("n_grazing", np.int64), ("n_jac", np.int64),
    ("trace_integral", np.float64), ("log_det_saltation", np.float64),
    ("t_last_renorm", np.float64), ("t_next_renorm", np.float64),
], align=True)


# ----------------------------------------------------------------------------------------------
# compiled
# ----------------------------------------------------------------------------------------------


@jit
def _matmul(J, Z, out):
    """out = J Z (n x n times n x k)."""
    n, k = Z.shape
    for r in range(n):
        for c in range(k):
            a = 0.0
            for q in range(n):
                a += J[r, q] * Z[q, c]
            out[r, c] = a


@jit
def _trace(J):
    a = 0.0
    for i in range(J.shape[0]):
        a += J[i, i]
    return a


@jit
def tangent_step(jac, T, t, y, h, p, K, Y, Phi, Z, KP, J):
    """Phi <- D(step)(y) Phi for the explicit method ``T`` (module docstring), from the stage
    derivatives ``K`` of the step (t, y) -> t + h. Returns h sum_i b_i tr J(Y_i)."""
    s = T.shape[1] - 1
    n, k = Phi.shape
    stage_states(T, y, h, K, Y)
    tr = 0.0
    for i in range(s):
        for r in range(n):
            for c in range(k):
                z = Phi[r, c]
                for j in range(i):
                    a = h * T[i, j]
                    if a != 0.0:
                        z += a * KP[j, r, c]
                Z[r, c] = z
        jac(t + T[s + 2, i] * h, Y[i], p, J)
        _matmul(J, Z, KP[i])
        tr += h * T[s, i] * _trace(J)
    for i in range(s):
        b = h * T[s, i]
        if b != 0.0:
            for r in range(n):
                for c in range(k):
                    Phi[r, c] += b * KP[i, r, c]
    return tr


@jit
def _euler_tangent(J, d, Phi, Z):
    """Phi <- (I + d J) Phi (the nudge)."""
    _matmul(J, Phi, Z)
    n, k = Phi.shape
    for r in range(n):
        for c in range(k):
            Phi[r, c] += d * Z[r, c]


@jit
def saltation(Phi, f_minus, f_plus, grad_g, g_t, ts):
    """Phi <- S Phi, S = I + (f+ - f-) grad_g^T / (grad_g . f- + dg/dt); accumulates
    log|det S|. A grazing (zero denominator) is counted and not applied."""
    n, k = Phi.shape
    den = g_t
    num = g_t
    for i in range(n):
        den += grad_g[i] * f_minus[i]
        num += grad_g[i] * f_plus[i]
    if den == 0.0 or not math.isfinite(num / den):
        ts.n_grazing += 1
        return
    for c in range(k):
        a = 0.0
        for i in range(n):
            a += grad_g[i] * Phi[i, c]
        a /= den
        for r in range(n):
            Phi[r, c] += (f_plus[r] - f_minus[r]) * a
    ts.log_det_saltation += math.log(abs(num / den))
    ts.n_saltations += 1


@jit
def orthonormalize(Phi, logr):
    """Modified Gram-Schmidt, twice, on the columns of Phi in place; logr[j] = log R_jj."""
    n, k = Phi.shape
    for j in range(k):
        for _rep in range(2):
            for i in range(j):
                r = 0.0
                for q in range(n):
                    r += Phi[q, i] * Phi[q, j]
                for q in range(n):
                    Phi[q, j] -= r * Phi[q, i]
        nrm = 0.0
        for q in range(n):
            nrm += Phi[q, j] * Phi[q, j]
        nrm = math.sqrt(nrm)
        logr[j] = math.log(nrm) if nrm > 0.0 else -math.inf
        if nrm > 0.0:
            for q in range(n):
                Phi[q, j] /= nrm


@jit
def _renormalize(t, Phi, lsum, logr, taus, ts, wr):
    """One Benettin renormalization at t: QR, the interval's log R_jj stored and summed."""
    orthonormalize(Phi, wr)
    i = ts.n_renorm - ts.n_renorm_dropped
    if i < logr.shape[0]:
        for j in range(wr.shape[0]):
            logr[i, j] = wr[j]
        taus[i] = t - ts.t_last_renorm
    else:
        ts.n_renorm_dropped += 1
    for j in range(wr.shape[0]):
        lsum[j] += wr[j]
    ts.n_renorm += 1
    ts.t_last_renorm = t


@jit
def _track_extrema(G, gext):
    """gext[0] / gext[1]: running minimum / maximum of each switching function."""
    for i in range(gext.shape[1]):
        if G[G0, i] < gext[0, i]:
            gext[0, i] = G[G0, i]
        if G[G0, i] > gext[1, i]:
            gext[1, i] = G[G0, i]


@jit
def _switch(rhs, jac, events, events_jac, events_dt, p, t, y, K, G, cfg, st, tc, ts, yb, term,
            E, Phi, Z, J, gj, gd, fm):
    """The nudge across the located switch at (t, y) with the tangent update (Euler step and
    saltation). Returns ``(outcome, t)``."""
    n = y.shape[0]
    for i in range(n):
        fm[i] = K[0, i]  # f- : the old branch at the event point
    events_jac(t, y, p, gj)
    events_dt(t, y, p, gd)
    outcome, d = _cross_switch(events, p, t, y, K[0], G, cfg, st, yb, term, E)
    if outcome != _ACCEPT:
        return outcome, t
    jac(t, y, p, J)
    ts.n_jac += 1
    ts.trace_integral += d * _trace(J)
    _euler_tangent(J, d, Phi, Z)
    kev = st.kev
    if kev < 0 or not flipped(G[G0, kev], G[GN, kev]):
        for i in range(G.shape[1]):
            if flipped(G[G0, i], G[GN, i]):
                kev = i
                break
    t = t + d
    for i in range(n):
        y[i] = yb[i]
    _commit_nudge(rhs, cfg, st, t, y, p, K[0], G)  # K[0] = f+ on the new branch
    if tc.saltation != 0 and kev >= 0:
        saltation(Phi, fm, K[0], gj[kev], gd[kev], ts)
    return _ACCEPT, t


def _tangent_loop_py(rhs, jac, events, events_jac, events_dt, y0, p, T, cfg, atol, term, E, st,
                     yo, tc, ts, Phi, lsum, logr, taus, gext, K, Y, V, rc, G, Wk, Z, KP, J, gj,
                     gd, wr):
    """The driver's step loop (driver._loop_py without observers) with the tangent updates."""
    n = y0.shape[0]
    y, ynew, yerr, yb, wy = V[0], V[1], V[2], V[3], V[4]
    for i in range(n):
        y[i] = y0[i]
    st.status = RUNNING
    t = cfg.t0
    rhs(t, y, p, K[0])
    st.n_rhs = 1
    if cfg.evmode != EV_OFF:
        events(t, y, p, G[G0])
        _track_extrema(G, gext)
    st.h = min(cfg.dt, cfg.h_max) if cfg.adaptive != 0 else cfg.dt
    st.h_orig = st.h
    st.facold = 1e-4
    st.t_base = t
    st.t_last_event = -np.inf
    st.kev = -1
    ts.t_last_renorm = t
    ts.t_next_renorm = t + tc.renorm_dt if tc.renorm_dt > 0.0 else np.inf
    while True:
        if st.pending != 0:
            outcome, t = _switch(rhs, jac, events, events_jac, events_dt, p, t, y, K, G, cfg, st,
                                 tc, ts, yb, term, E, Phi, Z, J, gj, gd, V[5])
            if outcome == _STOP:
                break
            if outcome == _RETRY:
                continue
        else:
            outcome, h_try, last = _method_step(rhs, jac, events, T, cfg, st, p, t, y, atol, K,
                                                Y, ynew, yerr, rc, G, wy, yo, Wk)
            if outcome == _STOP:
                break
            if outcome == _RETRY:
                continue
            ts.trace_integral += tangent_step(jac, T, t, y, h_try, p, K, Y, Phi, Z, KP, J)
            ts.n_jac += T.shape[1] - 1
            t_a = t
            t = cfg.t_end if last else t + h_try
            for i in range(n):
                y[i] = ynew[i]
            if _commit_step(cfg, st, t_a, t, y, K, G, E, term):
                break
        if cfg.evmode != EV_OFF:
            _track_extrema(G, gext)
        if t >= ts.t_next_renorm:
            _renormalize(t, Phi, lsum, logr, taus, ts, wr)
            while ts.t_next_renorm <= t:
                ts.t_next_renorm += tc.renorm_dt
        if t >= cfg.t_end and st.pending == 0:
            st.status = 0
            break
    if tc.renorm_dt > 0.0 and t > ts.t_last_renorm:
        _renormalize(t, Phi, lsum, logr, taus, ts, wr)  # the last, partial interval
    st.t = t
    for i in range(n):
        yo[0, i] = y[i]


def _tangent_driver_py(rhs, jac, events, events_jac, events_dt, y0, p, T, cfg_a, atol, term,
                       tc_a, ts_a, st_a, yo, Phi, lsum, logr, taus, gext):
    """Allocate the workspace and run the tangent loop (compiled without reference counting)."""
    n = y0.shape[0]
    k = Phi.shape[1]
    m = term.shape[0]
    s = T.shape[1] - 1
    K = np.zeros((s + 1, n))
    Y = np.zeros((s, n))
    V = np.zeros((6, n))  # y, ynew, yerr, nudged state, scratch, f- at a switch
    rc = np.zeros((5, n))
    G = np.zeros((G_ROWS, m))
    Wk = np.zeros((2 * n + 6, n))
    E = np.zeros((0, 3 + n))
    Z = np.zeros((n, k))
    KP = np.zeros((s, n, k))
    J = np.zeros((n, n))
    gj = np.zeros((m, n))
    gd = np.zeros(m)
    wr = np.zeros(k)
    _tangent_loop(rhs, jac, events, events_jac, events_dt, y0, p, T, cfg_a[0], atol, term, E,
                  st_a[0], yo, tc_a[0], ts_a[0], Phi, lsum, logr, taus, gext, K, Y, V, rc, G, Wk,
                  Z, KP, J, gj, gd, wr)


_tangent_loop = jit(_tangent_loop_py)  # rebound per variant in tangent_driver()
_F8 = types.float64
_A1 = types.Array(_F8, 1, "C")
_A2 = types.Array(_F8, 2, "C")
_TANGENT_SIG = types.void(
    KERNEL_FN, JAC_FN, KERNEL_FN, JAC_FN, KERNEL_FN,  # rhs, jac, events, events_jac, events_dt
    _A1, _A1, _A2, types.Array(numba.from_dtype(CONFIG), 1, "C"), _A1,  # y0, p, T, cfg, atol
    types.Array(types.int64, 1, "C"),  # terminal flags
    types.Array(numba.from_dtype(TCONFIG), 1, "C"), types.Array(numba.from_dtype(TSTATE), 1, "C"),
    types.Array(numba.from_dtype(STATE), 1, "C"), _A2,  # state record, yo
    _A2, _A1, _A2, _A1, _A2,  # Phi, log sums, log R per interval, interval lengths, event extrema
)
_COMPILED: dict[str, Any] = {}


def tangent_driver() -> Any:
    """The compiled tangent driver (compiled, or loaded from numba's cache, on first use)."""
    d = _COMPILED.get("tangent")
    if d is None:
        g = _variant_globals(True)
        g.update({k: v for k, v in globals().items() if k not in g})
        g["_tangent_loop"] = jit(copy_function(_tangent_loop_py, g, "_tangent_loop"))
        py = copy_function(_tangent_driver_py, g, f"_tangent_driver_{SOURCE_HASH}")
        d = _COMPILED["tangent"] = numba.njit(_TANGENT_SIG, cache=True, error_model="numpy")(py)
    return d
