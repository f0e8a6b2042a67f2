"""The compiled integration loop, its compiled variants and their on-disk cache key.

*Compilation and caching.* One driver, compiled once for every kernel: the kernel functions are
passed as numba first-class functions (``types.FunctionType``) with an explicit signature, so
the driver's cache key does not depend on which kernel is used. (Passing dispatchers as
plain arguments specialises the driver on the dispatcher *object*; numba then misses the cache
in every new process and writes a new cache entry each time.) The driver is compiled lazily on
the first call and cached on disk (``cache=True``).

numba's cache index is keyed by the cached function's module and ``__qualname__`` (the index
file is ``<module>.<qualname>-<line>.pyXY.nbi``) and is invalidated only when *that function's
own source file* changes (its modification time and size). The compiled helpers the driver
calls live in other files of this package (methods, events, observers, tangent), so an edit
there would not invalidate a cached driver by itself. The driver's qualname therefore carries
:data:`SOURCE_HASH`, a content hash of every source file of the package: any edit gives a new
name, hence a new cache entry and a recompile, and an unchanged tree loads the old entry.

*Two compiled variants.* The driver is compiled "full" and "lite" (without the event-location
code, for runs that do not locate switches, such as the paper's plain RK4), from one source:
``WITH_LOCATE`` is a global the compiler folds, so in the lite variant the location branches
and their helpers are not compiled at all (about half the compile time). The functions that
read it are copied with their own globals for each variant (:func:`_variant_globals`).

*The loop.* Every pass produces at most one interval (t, t_b] of the trajectory - a method
step (:func:`_method_step`: trial, event location, error control) or a nudge across a located
switching surface (:func:`_cross_switch`) - observes it (:func:`_observe`) and commits it
(:func:`_commit_step`, :func:`_commit_nudge`). Loop state lives in the STATE record
(config.py).
"""

from __future__ import annotations

import hashlib
import math
import types as pytypes
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba import types

from .config import (
    CONFIG_T,
    EPS,
    EV_LOCATE,
    EV_OFF,
    FAIL_MAX_STEPS,
    FAIL_NONFINITE,
    FAIL_RUNAWAY,
    FAIL_UNDERFLOW,
    RUNNING,
    STATE_T,
    all_finite,
    crossed,
    jit,
    jit_hot,
)
from .events import G0, G1, G_ROWS, GN, GP, locate_step, nudge, record_events, terminal_hit
from .methods import (
    dense_rc,
    dense_rows,
    embedded_error,
    explicit_stages,
    is_rosenbrock,
    line_rc,
    trial,
)
from .observers import BUFFERS_T, needs_dense, observe_dense, observe_point, observe_start
from .rosenbrock import jacobian_source, workspace_rows
from .signatures import _A1, _A2, JAC_FN, KERNEL_FN, RHS_OUT_FN

__all__ = ["DRIVER_SIG", "SOURCE_HASH", "driver", "error_norm", "loop_start",
           "step_control", "warmup"]

# PI step control (Hairer's dopri5 defaults); the exponent 1 / (q + 1) comes with the method
_SAFE = 0.9
_FACC1 = 5.0  # 1 / fac1, fac1 = 0.2: the step shrinks at most 5x
_FACC2 = 0.1  # 1 / fac2, fac2 = 10: the step grows at most 10x
_BETA = 0.04
_LOG_FACOLD_MIN = math.log(1e-4)  # Hairer's floor of facold

# outcomes of a pass
_ACCEPT = 0
_RETRY = 1
_STOP = 2

WITH_LOCATE = True


@jit
def _fail(st, t, y_src, yo):
    st.status = -1
    st.t_fail = t
    for i in range(y_src.shape[0]):
        yo[1, i] = y_src[i]


@jit_hot
def _choose_step(cfg, st, t):
    """The next trial step ``(h, last)``: the controller's proposal (adaptive) or the next
    point of the fixed grid t_base + k dt (restarted after every nudge), cut at t_end."""
    if cfg.adaptive != 0:
        h = min(st.h, cfg.h_max)
        st.h = h
        if t + h >= cfg.t_end:
            return cfg.t_end - t, True
        return h, False
    t_next = st.t_base + (st.m_base + 1) * cfg.dt
    if t_next >= cfg.t_end - 1e-9 * cfg.dt:
        return cfg.t_end - t, True
    return t_next - t, False


@jit_hot
def error_norm(cfg, y, ynew, yerr, atol):
    """The RMS norm of the error estimate ``yerr`` of the step y -> ynew in units of the
    tolerance atol_i + rtol max(|y_i|, |ynew_i|) (NaN for a non-finite state or rhs)."""
    n = y.shape[0]
    s = 0.0
    for i in range(n):
        e = yerr[i] / (atol[i] + cfg.rtol * max(abs(y[i]), abs(ynew[i])))
        s += e * e
    return math.sqrt(s / n)


@jit
def _error_control(cfg, st, t, y, ynew, yerr, atol, h_try, yo, wo=None):
    """Hairer's PI controller on the state's error norm (:func:`error_norm`). ``wo``: the
    trial's workspace (:func:`_trial`; the tangent loop's copy of :func:`_method_step` reads
    it in its own error control, tangent_loop._state_error_control)."""
    return step_control(cfg, st, t, error_norm(cfg, y, ynew, yerr, atol), h_try, y, yo)


@jit
def step_control(cfg, st, t, err, h_try, y, yo):
    """Hairer's PI controller on the error norm ``err`` of the trial step h_try from (t, y)
    (the tangent loop passes the larger of the state's and the tangent vectors' norms).
    Returns _ACCEPT (``st.h_next`` set), _RETRY (rejected, ``st.h`` shrunk; also for a NaN
    norm) or _STOP (step-size underflow)."""
    expo = cfg.err_exponent - 0.75 * _BETA
    if not err <= 1.0:
        st.n_rejected += 1
        h = h_try / min(_FACC1, err**expo / _SAFE) if math.isfinite(err) else 0.2 * h_try
        st.h = h
        st.last_rejected = 1
        if h < max(cfg.h_min, 16.0 * EPS * abs(t)):
            st.fail = FAIL_UNDERFLOW
            _fail(st, t, y, yo)
            st.h_fail = h
            return _STOP
        return _RETRY
    # err^expo / facold^beta as one exponential of logs (two powers cost ~8 % of a
    # Lyapunov run's compiled time on Lorenz); facold is kept as its logarithm
    log_err = math.log(err) if err > 0.0 else -math.inf
    fac = max(_FACC2, min(_FACC1, math.exp(expo * log_err - _BETA * st.log_facold) / _SAFE))
    hnew = h_try / fac
    if st.last_rejected != 0:
        hnew = min(hnew, h_try)
    if st.code == 0:
        st.log_facold = max(log_err, _LOG_FACOLD_MIN)
    st.last_rejected = 0
    st.h_next = hnew
    return _ACCEPT


@jit_hot
def _beyond(y, bound):
    """Whether a component of ``y`` is beyond +-bound or NaN (one pass without early exit:
    the common all-clear case vectorizes)."""
    bad = False
    for i in range(y.shape[0]):
        bad |= not abs(y[i]) <= bound
    return bad


@jit_hot
def _trial(rhs, jac, T, cfg, st, p, t, y, h, K, Y, ynew, yerr, Wk, rhs_out, wo):
    """The method's trial step (methods.trial). For an explicit method the driver runs the
    stages itself: the last stage f(t + h, ynew) comes from the kernel's fused ``rhs_out``
    inside the observation window of a run that observes outputs (``cfg.fused``; the outputs
    at the step end are then in ``wo``, ``st.out_fresh``), and the error estimate is formed
    only for an adaptive step."""
    if is_rosenbrock(T):
        st.n_rhs += trial(rhs, jac, T, t, y, h, p, K, Y, ynew, yerr, Wk)
        return
    s = T.shape[1] - 1
    explicit_stages(rhs, T, t, y, h, p, K, Y, ynew)
    fused = False
    if rhs_out is not None:  # (compiled out for callers without it)
        if cfg.fused != 0 and st.started != 0:
            rhs_out(t + h, ynew, p, K[s], wo)
            st.out_fresh = 1
            fused = True
    if not fused:
        rhs(t + h, ynew, p, K[s])
    if cfg.adaptive != 0:
        embedded_error(T, h, K, yerr)
    st.n_rhs += s


def _method_step_py(rhs, jac, events, T, cfg, st, p, t, y, atol, K, Y, ynew, yerr, rc, G, wy,
                    yo, Wk, rhs_out=None, wo=None):
    """One method step from (t, y): trial, event location (a step that crosses a switching
    surface is replaced by one that ends on it), error control, runaway check. ``rhs_out``
    and ``wo``: the kernel's fused rhs_outputs and the outputs workspace (see :func:`_trial`;
    callers that observe no outputs, such as the tangent loop, leave them out).

    Returns ``(outcome, h, last)``: _ACCEPT with the step (t, y) -> (t + h, ynew) in the
    arrays (``last``: it ends at t_end), _RETRY (rejected, or the switch is at t: the nudge is
    pending) or _STOP (failed).
    """
    if st.n_steps >= cfg.max_steps:
        st.fail = FAIL_MAX_STEPS
        _fail(st, t, y, yo)
        return _STOP, 0.0, False
    h_try, last = _choose_step(cfg, st, t)
    st.h_orig = h_try
    _trial(rhs, jac, T, cfg, st, p, t, y, h_try, K, Y, ynew, yerr, Wk, rhs_out, wo)
    st.code = 0
    if cfg.evmode != EV_OFF:
        events(t + h_try, ynew, p, G[G1])  # non-finite values count as no switch
        if WITH_LOCATE and cfg.evmode == EV_LOCATE and st.suspend == 0 and crossed(G[G0], G[G1]):
            st.cnt_rhs = 0
            st.cnt_events = 0
            st.out_fresh = 0  # the located step ends elsewhere: its outputs are evaluated anew
            code, h_e, width, kev, slope = locate_step(rhs, jac, events, T, p, t, y, h_try, K, Y,
                                                       ynew, yerr, rc, G, wy, cfg.ttol, st, Wk)
            st.n_rhs += st.cnt_rhs
            st.code = code
            st.width = width
            st.kev = kev
            st.slope = slope
            if code == 3:
                st.pending = 1  # the switch is at the current point
                return _RETRY, 0.0, False
            h_try = h_e
            last = False
    st.h_next = h_try
    if cfg.adaptive != 0:
        outcome = _error_control(cfg, st, t, y, ynew, yerr, atol, h_try, yo, wo)
        if outcome != _ACCEPT:
            return outcome, 0.0, False
    if _beyond(ynew, cfg.runaway):
        st.fail = FAIL_RUNAWAY if all_finite(ynew) else FAIL_NONFINITE
        _fail(st, t + h_try, ynew, yo)
        return _STOP, 0.0, False
    return _ACCEPT, h_try, last


@jit
def _cross_switch(events, p, t, y, k0, G, cfg, st, yb, term, E):
    """The nudge across the located switch at (t, y) (events.nudge). Returns ``(outcome,
    d)``: _ACCEPT with the nudged state in ``yb`` at t + d, _RETRY (not crossed: step over it
    instead) or _STOP (a terminal event)."""
    st.pending = 0
    status, d = nudge(events, p, t, y, k0, G, st.width, st.kev, st.slope,
                      max(st.h_orig, abs(cfg.dt)), yb, term, E, st)
    if status == 1:
        st.status = 1
        return _STOP, d
    if status < 0:
        if st.code == 3:
            st.suspend = 1  # the switch could not be crossed here: step over it
        return _RETRY, d
    return _ACCEPT, d


@jit_hot
def _observe(rhs, outputs, p, t, t_b, y, y_b, is_step, T, K, rc, cfg, ob, st, wy):
    """Observe the interval (t, t_b] and its end point (observers.py). The method's dense
    output may evaluate ``rhs`` (DOP853's extra stages: methods.dense_rc)."""
    obs = 1 if st.started != 0 else 0
    if needs_dense(cfg, st, ob, t_b, y_b):
        if is_step:
            st.n_rhs += dense_rc(rhs, T, p, t, y, y_b, K, t_b - t, rc)
        else:
            line_rc(y, y_b, rc)
        obs = observe_dense(outputs, p, t, t_b - t, rc, t_b, cfg, ob, st, wy)
    if obs == 1:
        observe_point(outputs, p, t_b, y_b, cfg, ob, st)


@jit
def _commit_nudge(rhs, cfg, st, t, y, p, k0, G):
    """After the nudge: f on the new branch, the new side's event values, the Zeno guard."""
    rhs(t, y, p, k0)
    st.n_rhs += 1
    for k in range(G.shape[1]):
        G[G0, k] = G[GN, k]
    st.rapid = st.rapid + 1 if t - st.t_last_event < cfg.event_gap else 0
    st.t_last_event = t
    if st.rapid > cfg.max_rapid:
        st.suspend = cfg.max_rapid + 1
        st.n_zeno += 1
        st.rapid = 0
    if cfg.adaptive == 0:
        st.t_base = t
        st.m_base = 0


def _commit_step_py(cfg, st, t_a, t, y, K, G, E, term):
    """After an accepted step: FSAL, counters, switches seen but not located, the next step
    size. Returns True when a terminal event ends the run."""
    s = K.shape[0] - 1
    for i in range(y.shape[0]):
        K[0, i] = K[s, i]
    st.n_steps += 1
    if st.suspend > 0:
        st.suspend -= 1
    if cfg.evmode != EV_OFF:
        for k in range(G.shape[1]):
            G[GP, k] = G[G0, k]
            G[G0, k] = G[G1, k]
        if st.code != 1 and crossed(G[GP], G[G0]):
            # a switch not located (detection only, or location suspended)
            record_events(G[GP], G[G0], t_a, t, y, E, st)
            if terminal_hit(G[GP], G[G0], term):
                st.status = 1
                return True
    if cfg.adaptive != 0:
        st.h = st.h_next if st.code == 0 else max(st.h_orig, st.h_next)
    elif st.code == 0:
        st.m_base += 1
    st.pending = 1 if (WITH_LOCATE and st.code == 1) else 0
    return False


@jit
def loop_start(rhs, events, y0, p, cfg, st, y, K, G):
    """The start of every step loop (this driver's and the tangent loop's): ``y`` = y0, f and
    the event values at t0 (K[0], G[G0]), the first step and the step controller's state.
    Returns t0."""
    for i in range(y0.shape[0]):
        y[i] = y0[i]
    st.status = RUNNING
    t = cfg.t0
    rhs(t, y, p, K[0])
    st.n_rhs = 1
    if cfg.evmode != EV_OFF:
        events(t, y, p, G[G0])
    st.h = min(cfg.dt, cfg.h_max) if cfg.adaptive != 0 else cfg.dt
    st.h_orig = st.h
    st.log_facold = _LOG_FACOLD_MIN
    st.t_base = t
    st.t_last_event = -np.inf
    st.kev = -1
    return t


def _loop_py(rhs, rhs_out, jac, events, outputs, y0, p, T, cfg, atol, term, ob, E, st, yo, K,
             Y, V, rc, G, Wk):
    """The integration loop on preallocated workspace (see :func:`_driver_py`)."""
    n = y0.shape[0]
    y, ynew, yerr, yb, wy = V[0], V[1], V[2], V[3], V[4]
    t = loop_start(rhs, events, y0, p, cfg, st, y, K, G)
    if cfg.t_obs <= t:
        observe_start(outputs, p, t, y, cfg, ob, st)
    while True:
        if st.pending != 0:
            outcome, d = _cross_switch(events, p, t, y, K[0], G, cfg, st, yb, term, E)
            is_step = False
            t_b = t + d
            y_b = yb
        else:
            outcome, h_try, last = _method_step(rhs, jac, events, T, cfg, st, p, t, y, atol, K,
                                                Y, ynew, yerr, rc, G, wy, yo, Wk, rhs_out, ob.wo)
            is_step = True
            t_b = cfg.t_end if last else t + h_try
            y_b = ynew
        if outcome == _STOP:
            break
        if outcome == _RETRY:
            continue
        _observe(rhs, outputs, p, t, t_b, y, y_b, is_step, T, K, rc, cfg, ob, st, wy)
        t_a = t
        t = t_b
        if is_step:
            y, ynew = ynew, y  # the accepted state becomes y (its old row takes the next trial)
            if _commit_step(cfg, st, t_a, t, y, K, G, E, term):
                break
        else:
            for i in range(n):
                y[i] = y_b[i]
            _commit_nudge(rhs, cfg, st, t, y, p, K[0], G)
        if t >= cfg.t_end and st.pending == 0:
            st.status = 0
            break
    st.t = t
    for i in range(n):
        yo[0, i] = y[i]


def _driver_py(rhs, rhs_out, jac, events, outputs, y0, p, T, cfg_a, atol, term, ob, E, st_a,
               yo):
    """Integrate from cfg.t0 to cfg.t_end; results go into the observer buffers ``ob``
    (observers.ObserverBuffers), the event record ``E``, ``yo`` and the STATE record (see
    api.integrate). Allocates the workspace once and runs :func:`_loop_py`, which (like every
    helper) is compiled without reference counting. ``jac`` is accepted for methods that use
    it; the explicit methods do not. ``rhs_out`` is the kernel's fused rhs + outputs (a
    placeholder, with cfg.fused = 0, for kernels without one)."""
    n = y0.shape[0]
    s = T.shape[1] - 1
    K = np.zeros((s + 1, n))  # stage derivatives; K[s] = f at the step end
    Y = np.zeros((s, n))  # stage states
    V = np.zeros((5, n))  # y, ynew, yerr, the nudged state, scratch
    rc = np.zeros((dense_rows(T), n))  # dense-output coefficients
    G = np.zeros((G_ROWS, term.shape[0]))  # event values (events.G0 ...)
    Wk = np.zeros((workspace_rows(n), n))  # Rosenbrock workspace
    jacobian_source(Wk, n, cfg_a[0].jac_dt)
    _loop(rhs, rhs_out, jac, events, outputs, y0, p, T, cfg_a[0], atol, term, ob, E, st_a[0],
          yo, K, Y, V, rc, G, Wk)


# ----------------------------------------------------------------------------------------------
# signature, variants, cache key
# ----------------------------------------------------------------------------------------------

_I1 = types.Array(types.int64, 1, "C")
DRIVER_SIG = types.void(
    KERNEL_FN, RHS_OUT_FN, JAC_FN, KERNEL_FN, KERNEL_FN,  # rhs, rhs_outputs, jac, events, outputs
    _A1, _A1, _A2, types.Array(CONFIG_T, 1, "C"),  # y0, p, packed tableau, config
    _A1, _I1,  # atol, terminal flags
    BUFFERS_T, _A2,  # observer buffers, events E
    types.Array(STATE_T, 1, "C"), _A2,  # state record, final/failed state yo
)


def _source_hash() -> str:
    """SHA-256 (16 hex digits) of every source file of this package, in name order."""
    h = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


#: Content hash of the package's sources; part of every cached compiled entry point's name.
SOURCE_HASH = _source_hash()


def copy_function(func: Any, globs: dict, qualname: str) -> Any:
    """A copy of the Python function ``func`` reading ``globs``, named ``qualname``."""
    f = pytypes.FunctionType(func.__code__, globs, qualname, func.__defaults__)
    f.__qualname__ = qualname
    f.__module__ = func.__module__
    f.__doc__ = func.__doc__
    return f


def _variant_globals(locate: bool) -> dict:
    """This module's globals with WITH_LOCATE set and the helpers that read it compiled for
    it (a copy per variant)."""
    g = dict(globals())
    g["WITH_LOCATE"] = locate
    tag = "full" if locate else "lite"
    g["_method_step"] = jit_hot(copy_function(_method_step_py, g, f"_method_step_{tag}"))
    g["_commit_step"] = jit_hot(copy_function(_commit_step_py, g, f"_commit_step_{tag}"))
    g["_loop"] = jit(copy_function(_loop_py, g, f"_loop_{tag}"))
    return g


_method_step = jit_hot(_method_step_py)
_commit_step = jit_hot(_commit_step_py)
_loop = jit(_loop_py)
_DRIVERS: dict[bool, Any] = {}


def driver(locate: bool = True) -> Any:
    """The compiled driver (compiled, or loaded from numba's cache, on first use).

    Parameters
    ----------
    locate : bool
        The full driver (with event location) or the lite one (without).
    """
    d = _DRIVERS.get(locate)
    if d is None:
        tag = "full" if locate else "lite"
        py = copy_function(_driver_py, _variant_globals(locate), f"_driver_{tag}_{SOURCE_HASH}")
        d = _DRIVERS[locate] = numba.njit(DRIVER_SIG, cache=True, error_model="numpy")(py)
    return d


def warmup() -> None:
    """Compile (or load from the cache) both driver variants now.

    The first compilation after an install takes several seconds (about 6 s CPU for the lite
    variant and 7 s more for the full one on a small machine); later processes load the cache in
    well under a second. Call this once after installing (e.g. in CI) to move that cost out of
    the first simulation. Kernels compile separately, on their first use.
    """
    driver(False)
    driver(True)
