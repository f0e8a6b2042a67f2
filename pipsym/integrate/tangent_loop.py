"""The compiled tangent loop: the driver's own step, event location and nudge, with the
tangent vectors carried along (the numerics are explained in :mod:`pipsym.integrate.tangent`).

Per accepted step the tangent vectors take the method's own stages
(:func:`~pipsym.integrate.tangent_step.tangent_trial`, or together with the state's:
:func:`~pipsym.integrate.tangent_step.fused_stages`) *before* the step is accepted, so that
their error estimate enters the step-size control together with the state's
(:func:`~pipsym.integrate.tangent_step.tangent_error_norm`, then the driver's
``step_control`` on the larger of the two norms). The Jacobian at the step end is the next step's
first-stage Jacobian (first same as last, for every method: the state's step end is the next
step's start), so an explicit s-stage method costs s Jacobians and s + 1 products J Phi per
step. The products skip the structural zeros of J (a kernel's Jacobian is mostly zeros: the
kinematic rows and the uncoupled blocks), and the stage sums run over the n k entries of the
tangent block at once (:func:`pipsym.integrate.methods.combine`, the state's own stage sum;
for the built-in methods the whole trial is generated straight-line, ``stage_sums.fused_unrolled``).

Compiled like the driver (config.jit: no reference counting); the cached entry point's name
carries the package's SOURCE_HASH (driver.py), so an edit anywhere recompiles it.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
from numba import types

from .config import CONFIG, EV_OFF, STATE, flipped, jit, jit_hot
from .driver import (
    _ACCEPT,
    _RETRY,
    _STOP,
    SOURCE_HASH,
    _commit_nudge,
    _commit_step,
    _cross_switch,
    _method_step,
    _variant_globals,
    copy_function,
    error_norm,
    loop_start,
    step_control,
)
from .driver import _trial as _state_trial
from .events import G0, G_ROWS, GN
from .methods import embedded_error
from .signatures import JAC_FN, JVP_FN, KERNEL_FN, RHS_JVP_FN
from .tangent_stability import ensure_eigen, stability_check
from .tangent_step import (
    _CONTROL,
    _ERR,
    _QUAD,
    _READY,
    _STAGES,
    _TR0,
    _TR_END,
    _euler_tangent,
    column_norms,
    fused_stages,
    jacobian_product,
    orthonormalize,
    saltation,
    tangent_error_norm,
    tangent_trial,
)

__all__ = ["DEFECT_MAX", "TCONFIG", "TSTATE", "tangent_driver"]

#: The tangent run's own configuration and counters (one record each).
TCONFIG = np.dtype([("renorm_dt", np.float64), ("saltation", np.int64),
                    # 0: J Z from jac's matrix; 1: the kernel's jvp; 2: and its rhs_jvp
                    ("error_control", np.int64), ("fused_jvp", np.int64),
                    # the stability guard of fixed-step runs (tangent_stability.py): every
                    # this many accepted steps (0: off), min r(theta) of the method's region
                    ("stability_every", np.int64), ("stability_radius", np.float64)],
                   align=True)
TSTATE = np.dtype([
    ("n_renorm", np.int64), ("n_renorm_dropped", np.int64), ("n_saltations", np.int64),
    ("n_grazing", np.int64), ("n_jac", np.int64), ("n_tangent_rejected", np.int64),
    ("trace_integral", np.float64), ("log_det_saltation", np.float64),
    ("t_last_renorm", np.float64), ("t_next_renorm", np.float64),
    ("n_qr", np.int64),  # QR factorizations, scheduled and extra (DEFECT_MAX)
    ("log_det_ref", np.float64),  # int tr J + sum log|det S| - log|det Phi| at the last QR
    ("volume_at_record", np.float64),  # int tr J + sum log|det S| at the last recorded QR
    # the stability guard (tangent_stability.stability_check)
    ("n_stability_checks", np.int64), ("n_eigen_checks", np.int64), ("n_unstable", np.int64),
    ("steps_since_check", np.int64), ("stability_ratio", np.float64),
    ("stability_t", np.float64), ("stability_re", np.float64), ("stability_im", np.float64),
    ("t_first_unstable", np.float64),
], align=True)


#: k = n: an extra QR is done as soon as the tangent vectors' orthogonality defect
#: sum_c log |Phi_c| - log |det Phi| exceeds this (module docstring of tangent.py).
DEFECT_MAX = 4.0


# ----------------------------------------------------------------------------------------------
# compiled
# ----------------------------------------------------------------------------------------------


def _stage_trial_py(rhs, jac, T, cfg, st, p, t, y, h, K, Y, ynew, yerr, Wk, rhs_jvp, tw):
    """The trial of the tangent loop's own copy of driver._method_step (in place of
    driver._trial, same arguments; see :func:`tangent_driver`): with the kernel's
    ``rhs_jvp`` (trw[_STAGES] != 0) the state's and the tangent vectors' stages together
    (:func:`~pipsym.integrate.tangent_step.fused_stages`; ``tw`` = the tangent block's
    arrays and ``trw``), else the state's trial alone (the loop then runs
    :func:`~pipsym.integrate.tangent_step.tangent_trial`)."""
    PhiF, PhinF, Phin, KPF, KP, trw = tw
    if trw[_STAGES] == 0.0:
        _state_trial(rhs, jac, T, cfg, st, p, t, y, h, K, Y, ynew, yerr, Wk, None, None)
        return
    fused_stages(rhs_jvp, T, t, y, h, p, K, Y, ynew, PhiF, PhinF, Phin, KPF, KP, trw)
    if cfg.adaptive != 0:
        embedded_error(T, h, K, yerr)
    st.n_rhs += T.shape[1] - 1


@jit_hot
def _state_error_control(cfg, st, t, y, ynew, yerr, atol, h_try, yo, tw):
    """The state's error control in the tangent loop's copy of driver._method_step (in place
    of driver._error_control, same arguments; ``tw`` as for :func:`_stage_trial_py`). With the
    tangent vectors in the step-size control (trw[_CONTROL]) a step the state's error
    accepts is only passed on, with its norm in trw[_ERR]: the loop runs the PI controller on
    the larger of the two norms afterwards (with the controller's state as before this call),
    so the state's own controller update, two powers, would be undone. A step the state
    rejects is rejected here, as by driver._error_control."""
    err = error_norm(cfg, y, ynew, yerr, atol)
    trw = tw[5]
    trw[_ERR] = err
    if trw[_CONTROL] != 0.0 and err <= 1.0:
        return _ACCEPT
    return step_control(cfg, st, t, err, h_try, y, yo)


@jit
def _renormalize(t, Phi, lsum, lpend, logr, taus, ts, wr, record):
    """One Benettin QR at t; log R_jj summed, and with ``record`` the interval's sums (since
    the last recorded QR: an extra QR in between only adds to them) stored, with the
    interval's volume contraction int tr J + sum log|det S| in the extra column of ``logr``
    (the trace identity's side of the interval: lyapunov's last exponent for k = n)."""
    orthonormalize(Phi, wr)
    ts.n_qr += 1
    ts.log_det_ref = ts.trace_integral + ts.log_det_saltation
    for j in range(wr.shape[0]):
        lsum[j] += wr[j]
        lpend[j] += wr[j]
    if not record:
        return
    i = ts.n_renorm - ts.n_renorm_dropped
    if i < logr.shape[0]:
        for j in range(wr.shape[0]):
            logr[i, j] = lpend[j]
        volume = ts.trace_integral + ts.log_det_saltation
        logr[i, wr.shape[0]] = volume - ts.volume_at_record
        ts.volume_at_record = volume
        taus[i] = t - ts.t_last_renorm
    else:
        ts.n_renorm_dropped += 1
    for j in range(wr.shape[0]):
        lpend[j] = 0.0
    ts.n_renorm += 1
    ts.t_last_renorm = t


@jit_hot
def _orthogonality_defect(scol, ts):
    """k = n: sum_c log |Phi_c| - log |det Phi| >= 0 (Hadamard), from the column lengths
    ``scol`` (:func:`column_norms`) and log |det Phi| from the trace identity (tangent.py): 0
    for orthogonal columns, large when they have turned towards each other, the state in
    which a QR loses the small exponents to rounding."""
    prod = 1.0
    for c in range(scol.shape[0]):
        prod *= scol[c]
    if not (prod > 0.0 and prod < math.inf):
        return math.inf  # far beyond any threshold: renormalize
    return math.log(prod) - (ts.trace_integral + ts.log_det_saltation - ts.log_det_ref)


@jit
def _qr_if_due(t, Phi, scol, square, lsum, lpend, logr, taus, ts, tc, wr):
    """The Benettin QR at t when it is due (every ``renorm_dt``, recorded), or an extra one
    (k = n, not recorded) when the orthogonality defect exceeds :data:`DEFECT_MAX`. Returns
    whether Phi changed."""
    if t >= ts.t_next_renorm:
        _renormalize(t, Phi, lsum, lpend, logr, taus, ts, wr, True)
        while ts.t_next_renorm <= t:
            ts.t_next_renorm += tc.renorm_dt
        return True
    if square and _orthogonality_defect(scol, ts) > DEFECT_MAX:
        _renormalize(t, Phi, lsum, lpend, logr, taus, ts, wr, False)
        return True
    return False


@jit
def _track_extrema(G, gext):
    """gext[0] / gext[1]: running minimum / maximum of each switching function."""
    for i in range(gext.shape[1]):
        if G[G0, i] < gext[0, i]:
            gext[0, i] = G[G0, i]
        if G[G0, i] > gext[1, i]:
            gext[1, i] = G[G0, i]


@jit
def _switch(rhs, events, events_jac, events_dt, p, t, y, K, G, cfg, st, tc, ts, yb, term, E,
            Phi, JPhi, tr_j, gj, gd, fm):
    """The nudge across the located switch at (t, y) with the tangent update (Euler step with
    ``JPhi`` = J(t, y) Phi, J of trace ``tr_j``, then saltation). Returns ``(outcome, t)``."""
    n = y.shape[0]
    for i in range(n):
        fm[i] = K[0, i]  # f- : the old branch at the event point
    events_jac(t, y, p, gj)
    events_dt(t, y, p, gd)
    outcome, d = _cross_switch(events, p, t, y, K[0], G, cfg, st, yb, term, E)
    if outcome != _ACCEPT:
        return outcome, t
    ts.trace_integral += d * tr_j
    _euler_tangent(JPhi, d, Phi)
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


@jit
def _guard(jac, t, y, p, cfg, tc, ts, SB, JWs, Es, after_switch):
    """The stability guard of a fixed-step run (tangent_stability.py) at the new point: every
    ``tc.stability_every`` accepted steps, and right after a located switch."""
    ts.steps_since_check += 1
    if after_switch or ts.steps_since_check >= tc.stability_every:
        stability_check(jac, t, y, p, cfg.dt, SB, tc.stability_radius, JWs, Es, ts)
        ts.steps_since_check = 0


@jit_hot
def _accept_tangent(nk, PhiF, PhinF, KPF, s):
    """Phi <- Phin; KP[0] <- KP[s] (the step end's product is the next step's first)."""
    for i in range(nk):
        PhiF[i] = PhinF[i]
        KPF[0, i] = KPF[s, i]


def _tangent_loop_py(rhs, jac, jvp, rhs_jvp, events, events_jac, events_dt, y0, p, T, cfg, atol,
                     term, E, st, yo, tc, ts, Phi, PhiF, lsum, logr, taus, gext, K, Y, V, rc, G,
                     Wk, Phin, PhinF, KP, KPF, J, gj, gd, wr, lpend, errF, e3F, scol, trw, SB,
                     JWs, Es):
    """The driver's step loop (driver._loop_py without observers) with the tangent updates.

    ``KP[0]`` holds J Phi at the current point when ``kp_ok``, with ``tr_j`` = tr J there: a
    step's end product is the next step's first, so it is recomputed only after a switch or
    a QR (which change J or Phi). With the kernel's ``rhs_jvp`` the tangent trial is made with
    the state's (:func:`~pipsym.integrate.tangent_step.fused_stages`), and made again after
    it (:func:`~pipsym.integrate.tangent_step.tangent_trial`) only when the event locator has
    replaced the state's trial (``st.code`` != 0)."""
    n = y0.shape[0]
    s = T.shape[1] - 1
    nk = PhiF.shape[0]
    fused = tc.fused_jvp
    trw[_STAGES] = 1.0 if fused == 2 else 0.0
    tw = (PhiF, PhinF, Phin, KPF, KP, trw)
    y, ynew, yerr, yb, wy = V[0], V[1], V[2], V[3], V[4]
    t = loop_start(rhs, events, y0, p, cfg, st, y, K, G)
    if cfg.evmode != EV_OFF:
        _track_extrema(G, gext)
    ts.t_last_renorm = t
    ts.t_next_renorm = t + tc.renorm_dt if tc.renorm_dt > 0.0 else np.inf
    control = cfg.adaptive != 0 and tc.error_control != 0
    trw[_CONTROL] = 1.0 if control else 0.0
    square = tc.renorm_dt > 0.0 and Phi.shape[0] == Phi.shape[1]  # extra QRs (DEFECT_MAX)
    guard = cfg.adaptive == 0 and tc.stability_every > 0
    kp_ok = False
    tr_j = 0.0
    while True:
        if not kp_ok:
            tr_j = jacobian_product(jac, jvp, fused, t, y, p, Phi, KP[0], J)
            column_norms(Phi, scol)
            ts.n_jac += 1
            kp_ok = True
        if st.pending != 0:
            outcome, t = _switch(rhs, events, events_jac, events_dt, p, t, y, K, G, cfg, st, tc,
                                 ts, yb, term, E, Phi, KP[0], tr_j, gj, gd, V[5])
            if outcome == _STOP:
                break
            if outcome == _RETRY:
                continue
            column_norms(Phi, scol)
            kp_ok = False
            if guard:
                _guard(jac, t, y, p, cfg, tc, ts, SB, JWs, Es, True)
        else:
            log_facold, last_rejected = st.log_facold, st.last_rejected
            trw[_READY] = 0.0
            trw[_TR0] = tr_j
            outcome, h_try, last = _method_step(rhs, jac, events, T, cfg, st, p, t, y, atol, K,
                                                Y, ynew, yerr, rc, G, wy, yo, Wk, rhs_jvp, tw)
            if outcome == _STOP:
                break
            if outcome == _RETRY:
                continue
            if trw[_READY] != 0.0 and st.code == 0:
                tr, tr_end = trw[_QUAD], trw[_TR_END]
            else:
                tr, tr_end = tangent_trial(jac, jvp, fused, T, t, y, ynew, h_try, p, K, Y, PhiF,
                                           PhinF, Phin, KPF, KP, J, tr_j)
            ts.n_jac += s
            if control:  # the step size from the state's and the tangent vectors' errors
                err = max(trw[_ERR],  # the state's, from _state_error_control
                          tangent_error_norm(cfg, T, h_try, KPF, PhiF, PhinF, atol, errF, e3F,
                                             scol))
                st.log_facold, st.last_rejected = log_facold, last_rejected
                outcome = step_control(cfg, st, t, err, h_try, y, yo)
                if outcome == _STOP:
                    break
                if outcome == _RETRY:
                    ts.n_tangent_rejected += 1
                    continue
            ts.trace_integral += tr
            _accept_tangent(nk, PhiF, PhinF, KPF, s)
            column_norms(Phi, scol)
            tr_j = tr_end  # J at the step end is J at the new point
            t_a = t
            t = cfg.t_end if last else t + h_try
            for i in range(n):
                y[i] = ynew[i]
            if _commit_step(cfg, st, t_a, t, y, K, G, E, term):
                break
            if guard:
                _guard(jac, t, y, p, cfg, tc, ts, SB, JWs, Es, False)
        if cfg.evmode != EV_OFF:
            _track_extrema(G, gext)
        if _qr_if_due(t, Phi, scol, square, lsum, lpend, logr, taus, ts, tc, wr):
            kp_ok = False
        if t >= cfg.t_end and st.pending == 0:
            st.status = 0
            break
    if tc.renorm_dt > 0.0 and t > ts.t_last_renorm:
        _renormalize(t, Phi, lsum, lpend, logr, taus, ts, wr, True)  # the last, partial one
    st.t = t
    for i in range(n):
        yo[0, i] = y[i]


def _tangent_driver_py(rhs, jac, jvp, rhs_jvp, events, events_jac, events_dt, y0, p, T, cfg_a,
                       atol, term, tc_a, ts_a, st_a, yo, Phi, lsum, logr, taus, gext, SB):
    """Allocate the workspace and run the tangent loop (compiled without reference counting).
    The tangent block is worked on as (n, k) matrices and as flat (n k) views of them."""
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
    PhiF = Phi.reshape(n * k)
    PhinF = np.zeros(n * k)
    KPF = np.zeros((s + 1, n * k))  # the stage products J(Y_i) Z_i, flat
    J = np.zeros((n, n))
    gj = np.zeros((m, n))
    gd = np.zeros(m)
    wr = np.zeros(k)
    errF = np.zeros(n * k)
    scol = np.zeros(k)
    Es = np.zeros((4, n + 1))  # the guard's eigenvalues and its balancing scale (ones)
    for i in range(n + 1):
        Es[3, i] = 1.0
    _tangent_loop(rhs, jac, jvp, rhs_jvp, events, events_jac, events_dt, y0, p, T, cfg_a[0],
                  atol, term, E, st_a[0], yo, tc_a[0], ts_a[0], Phi, PhiF, lsum, logr, taus,
                  gext, K, Y, V, rc, G, Wk, PhinF.reshape(n, k), PhinF,
                  KPF.reshape(s + 1, n, k), KPF, J, gj, gd, wr, np.zeros(k), errF,
                  np.zeros(n * k), scol, np.zeros(7), SB, np.zeros((2 * n, n)), Es)


_tangent_loop = jit(_tangent_loop_py)  # rebound per variant in tangent_driver()
_F8 = types.float64
_A1 = types.Array(_F8, 1, "C")
_A2 = types.Array(_F8, 2, "C")
_TANGENT_SIG = types.void(
    KERNEL_FN, JAC_FN, JVP_FN, RHS_JVP_FN,  # rhs, jac, jvp, rhs_jvp
    KERNEL_FN, JAC_FN, KERNEL_FN,  # events, grad g, g_t
    _A1, _A1, _A2, types.Array(numba.from_dtype(CONFIG), 1, "C"), _A1,  # y0, p, T, cfg, atol
    types.Array(types.int64, 1, "C"),  # terminal flags
    types.Array(numba.from_dtype(TCONFIG), 1, "C"), types.Array(numba.from_dtype(TSTATE), 1, "C"),
    types.Array(numba.from_dtype(STATE), 1, "C"), _A2,  # state record, yo
    _A2, _A1, _A2, _A1, _A2,  # Phi, log sums, log R per interval, interval lengths, event extrema
    _A2,  # the stability guard's polynomial and boundary table (tangent_stability.py)
)
_COMPILED: dict[str, Any] = {}



def tangent_driver() -> Any:
    """The compiled tangent driver (compiled, or loaded from numba's cache, on first use)."""
    d = _COMPILED.get("tangent")
    if d is None:
        ensure_eigen()
        g = _variant_globals(True)
        g.update({k: v for k, v in globals().items() if k not in g})
        # this variant's _method_step makes its trials with the tangent vectors' (read at
        # compile time from g: _variant_globals' functions are compiled on first use)
        g["_trial"] = jit_hot(copy_function(_stage_trial_py, g, "_tangent_stage_trial"))
        g["_error_control"] = _state_error_control
        g["_tangent_loop"] = jit(copy_function(_tangent_loop_py, g, "_tangent_loop"))
        py = copy_function(_tangent_driver_py, g, f"_tangent_driver_{SOURCE_HASH}")
        d = _COMPILED["tangent"] = numba.njit(_TANGENT_SIG, cache=True, error_model="numpy")(py)
    return d
