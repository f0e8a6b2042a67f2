"""In-loop observers: what a run keeps, computed while it runs, in O(1) memory per quantity.

Observers see every observation point (the window start, each accepted step end, each event
point and nudged point) and, through the dense output, interpolated times, so a long run needs
O(1) memory: decimated samples (every k-th point or a uniform ``dt_out`` grid), running extrema
(over the observation points), time averages (trapezoidal rule over the observation points:
2nd order in the step, exact for outputs constant between switches, such as a contact
indicator, since the jump at a located switch falls in the nudge interval), unwrapped angle
outputs and their mean rates, Poincare samples (stroboscopic, or section crossings located on
the dense output), all after a transient ``t_transient``. (The event record is written by the
event code, :mod:`pipsym.integrate.events`.)

The driver calls three hooks: :func:`observe_start` at the window start, :func:`observe_dense`
for an interval (t_a, t_b] when :func:`needs_dense` says an interpolated time falls in it, and
:func:`observe_point` at every observation point t_b. Each observer is one compiled function
called from these hooks. Its buffers travel through the driver in one record,
:class:`ObserverBuffers` (allocated by :func:`allocate`), which the driver passes on without
naming its fields: adding an observer is a field here, its code in the hooks, its options in
CONFIG (config.py) and its read-back in raw.py; the driver's signature does not change.

Buffers (:class:`ObserverBuffers`): ``stats`` (config.STAT_ROWS, n + n_out): min, max, time
integral and last value of every state and output (one row per statistic: the update at each
step is one vectorizable loop without branches); ``ang`` (config.ANGLE: raw, unwrapped, start)
per angle output, ``aidx`` their output indices; ``S`` (max_samples, 1 + n + n_out + n_ang):
t, y, outputs, unwrapped angles; ``Q`` (max_poincare, 1 + n + n_out): t, y, outputs; ``wo``
the outputs at the current point. (The event record E, (max_events, 3 + n): t, component,
direction, y, is written by the event code.)

*Outputs only where observed.* The outputs are evaluated at observation points only: at
interpolated sample times, section crossings and, for their running statistics, at every
step end. There, with an explicit method and a kernel that has ``rhs_outputs`` (the rhs and
the outputs in one pass over their common subexpressions), the driver evaluates them together
with the step's last stage f(t + h, y_new) (``CONFIG.fused``; ``STATE.out_fresh`` says that
``wo`` holds them), so observing the outputs costs only what the outputs do not share with the
rhs.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import types

from .config import (
    ANGLE,
    ANGLE_T,
    EPS,
    STAT_INTEGRAL,
    STAT_LAST,
    STAT_MAX,
    STAT_MIN,
    STAT_ROWS,
    jit,
    jit_hot,
    wrap,
)
from .methods import dense, dense1


class ObserverBuffers(NamedTuple):
    """The observers' buffers of one run (module docstring), one argument of the driver."""

    stats: np.ndarray
    ang: np.ndarray
    aidx: np.ndarray
    S: np.ndarray
    Q: np.ndarray
    wo: np.ndarray


_A1 = types.Array(types.float64, 1, "C")
_A2 = types.Array(types.float64, 2, "C")
#: The numba type of :class:`ObserverBuffers` (part of the driver's signature).
BUFFERS_T = types.NamedTuple((_A2, types.Array(ANGLE_T, 1, "C"),
                              types.Array(types.int64, 1, "C"), _A2, _A2, _A1), ObserverBuffers)


def allocate(n: int, n_out: int, angle_index: tuple[int, ...], *, outputs: bool,
             max_samples: int, max_poincare: int) -> ObserverBuffers:
    """The buffers of a run with n states, n_out outputs (observed if ``outputs``) and the
    angle outputs ``angle_index``, with room for ``max_samples`` samples and ``max_poincare``
    Poincare samples."""
    n_ang = len(angle_index) if outputs else 0
    n_o = n_out if outputs else 0
    return ObserverBuffers(
        stats=np.zeros((STAT_ROWS, n + n_out)), ang=np.zeros(n_ang, dtype=ANGLE),
        aidx=np.array(angle_index[:n_ang], dtype=np.int64),
        S=np.empty((max_samples, 1 + n + n_o + n_ang)), Q=np.empty((max_poincare, 1 + n + n_o)),
        wo=np.zeros(n_out))


@jit
def push(buf, stored, dropped, t, y, wo, track, ang, aidx):
    """Append a row (t, y[, outputs[, unwrapped angles]]) to ``buf``, or count a drop.

    Returns the new ``(stored, dropped)`` counts.
    """
    k = stored
    if k >= buf.shape[0]:
        return stored, dropped + 1
    n = y.shape[0]
    n_out = wo.shape[0]
    buf[k, 0] = t
    for i in range(n):
        buf[k, 1 + i] = y[i]
    if track:
        for i in range(n_out):
            buf[k, 1 + n + i] = wo[i]
        if buf.shape[1] > 1 + n + n_out:
            for j in range(aidx.shape[0]):
                buf[k, 1 + n + n_out + j] = ang[j].unwrapped + wrap(wo[aidx[j]] - ang[j].raw)
    return stored + 1, dropped


@jit
def _push_sample(ob, st, t, y, track):
    st.n_samples, st.n_samples_dropped = push(ob.S, st.n_samples, st.n_samples_dropped, t, y,
                                              ob.wo, track, ob.ang, ob.aidx)


@jit
def _push_poincare(ob, st, t, y, track):
    st.n_poincare, st.n_poincare_dropped = push(ob.Q, st.n_poincare, st.n_poincare_dropped, t,
                                                y, ob.wo, track, ob.ang, ob.aidx)


@jit
def _strobe_start(cfg, t, y, track, ob, st):
    """Stroboscopic samples: the first index k with phase + k T >= t (a sample at t itself)."""
    period = cfg.strobe_period
    ph = cfg.strobe_phase
    k0 = math.ceil((t - ph) / period)
    if ph + (k0 - 1) * period >= t - 1e-12 * period:
        k0 -= 1
    if ph + k0 * period <= t + 1e-12 * period:
        _push_poincare(ob, st, t, y, track)
        k0 += 1
    st.strobe_k = k0


@jit_hot
def _stats_start(A, off, v):
    """Running statistics of the columns off .. off + len(v) start at the values ``v``."""
    for i in range(v.shape[0]):
        c = off + i
        A[STAT_MIN, c] = v[i]
        A[STAT_MAX, c] = v[i]
        A[STAT_INTEGRAL, c] = 0.0
        A[STAT_LAST, c] = v[i]


@jit_hot
def _stats_update(A, off, v, half_dt):
    """Extrema and the trapezoidal integral of the columns off .. off + len(v) at a new point
    (branch-free selects: LLVM vectorizes the loop; a NaN value leaves the extrema as they
    are)."""
    for i in range(v.shape[0]):
        c = off + i
        x = v[i]
        lo = A[STAT_MIN, c]
        hi = A[STAT_MAX, c]
        A[STAT_MIN, c] = x if x < lo else lo
        A[STAT_MAX, c] = x if x > hi else hi
        A[STAT_INTEGRAL, c] += half_dt * (A[STAT_LAST, c] + x)
        A[STAT_LAST, c] = x


@jit
def observe_start(outputs, p, t, y, cfg, ob, st):
    """The first observation point (the window start): initialise every observer."""
    track = cfg.track_outputs != 0
    wo, ang, aidx = ob.wo, ob.ang, ob.aidx
    st.started = 1
    st.t_start = t
    st.t_prev = t
    if track:
        outputs(t, y, p, wo)
        st.out_fresh = 0
    _stats_start(ob.stats, 0, y)
    _stats_start(ob.stats, y.shape[0], wo)  # (not read back if the outputs are not observed)
    if track:
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            ang[j].raw = raw
            ang[j].unwrapped = raw
            ang[j].start = raw
    if cfg.dt_out > 0.0 or cfg.every > 0:
        _push_sample(ob, st, t, y, track)
        st.grid_k = 1
        st.every_count = 0
    if cfg.strobe_period > 0.0:
        _strobe_start(cfg, t, y, track, ob, st)


@jit_hot
def needs_dense(cfg, st, ob, t_b, y_b):
    """Whether an interpolated observation (grid, stroboscopic or section sample, or the window
    start) falls in the interval ending at t_b."""
    if st.started == 0:
        return cfg.t_obs <= t_b
    if cfg.dt_out > 0.0 and st.t_start + st.grid_k * cfg.dt_out <= t_b + 1e-9 * cfg.dt_out:
        return True
    if cfg.strobe_period > 0.0 and (cfg.strobe_phase + st.strobe_k * cfg.strobe_period
                                    <= t_b + 1e-9 * cfg.strobe_period):
        return True
    i = cfg.section_index
    if i >= 0:
        va = ob.stats[STAT_LAST, i] - cfg.section_value
        vb = y_b[i] - cfg.section_value
        return (va < 0.0 and vb >= 0.0) or (va > 0.0 and vb <= 0.0)
    return False


@jit
def _uniform_samples(outputs, p, t_a, h, rc, t_b, base, step, k, counts_poincare, st, ob,
                     track, wy):
    """Samples at base + k step in (t_prev, t_b] from the dense output; returns the next k."""
    slack = 1e-9 * step
    while True:
        tk = base + k * step
        if tk > t_b + slack:
            break
        dense(rc, (tk - t_a) / h, wy)
        if track:
            outputs(tk, wy, p, ob.wo)
            st.out_fresh = 0
        if counts_poincare:
            _push_poincare(ob, st, tk, wy, track)
        else:
            _push_sample(ob, st, tk, wy, track)
        k += 1
    return k


@jit
def _section_root(rc, i, value, a, b, tol):
    """theta in [a, b] where the dense output's component i crosses ``value`` (Illinois; the
    secant point of the final bracket)."""
    fa = dense1(rc, a, i) - value
    fb = dense1(rc, b, i) - value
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
        fx = dense1(rc, x, i) - value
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
    fa = dense1(rc, a, i) - value
    fb = dense1(rc, b, i) - value
    if fa != fb:
        return min(max(a + (b - a) * fa / (fa - fb), a), b)
    return 0.5 * (a + b)


@jit
def _section_sample(outputs, p, t_a, h, rc, t_b, t_prev, cfg, ob, st, track, wy):
    """A Poincare section crossing of y[idx] through the value in (t_prev, t_b] (y at t_b is
    rc0 + rc1), located on the dense output."""
    idx = cfg.section_index
    val = cfg.section_value
    va = ob.stats[STAT_LAST, idx] - val
    vb = rc[0, idx] + rc[1, idx] - val
    dirn = cfg.section_direction
    if (dirn >= 0 and va < 0.0 and vb >= 0.0) or (dirn <= 0 and va > 0.0 and vb <= 0.0):
        th_a = (t_prev - t_a) / h
        tol = max(cfg.ttol, 16.0 * EPS * max(abs(t_b), h)) / h
        th = _section_root(rc, idx, val, th_a, 1.0, max(tol, 4.0 * EPS))
        ts = t_a + th * h
        dense(rc, th, wy)
        if track:
            outputs(ts, wy, p, ob.wo)
            st.out_fresh = 0
        _push_poincare(ob, st, ts, wy, track)


@jit
def observe_dense(outputs, p, t_a, h, rc, t_b, cfg, ob, st, wy):
    """The observers of the open interval (t_a, t_b) that need the dense output ``rc``: the
    window start, the uniform output grid, stroboscopic and section Poincare samples. (The
    end point t_b is observed by :func:`observe_point`.) Returns 0 if the window has not
    started, 1 if it has and t_b is to be observed, 2 if it starts exactly at t_b (already
    observed)."""
    track = cfg.track_outputs != 0
    if st.started == 0:
        t_obs = cfg.t_obs
        if t_obs > t_b:
            return 0
        dense(rc, (t_obs - t_a) / h, wy)
        observe_start(outputs, p, t_obs, wy, cfg, ob, st)
        if t_obs >= t_b:
            return 2
    t_prev = st.t_prev
    if cfg.dt_out > 0.0:
        st.grid_k = _uniform_samples(outputs, p, t_a, h, rc, t_b, st.t_start, cfg.dt_out,
                                     st.grid_k, False, st, ob, track, wy)
    if cfg.strobe_period > 0.0:
        st.strobe_k = _uniform_samples(outputs, p, t_a, h, rc, t_b, cfg.strobe_phase,
                                       cfg.strobe_period, st.strobe_k, True, st, ob, track, wy)
    if cfg.section_index >= 0:
        _section_sample(outputs, p, t_a, h, rc, t_b, t_prev, cfg, ob, st, track, wy)
    return 1


@jit
def observe_point(outputs, p, t_b, y_b, cfg, ob, st):
    """An observation point t_b: extrema, trapezoidal integrals, every-k samples, angles.
    The outputs are evaluated here unless the step already did (``st.out_fresh``)."""
    track = cfg.track_outputs != 0
    half_dt = 0.5 * (t_b - st.t_prev)
    _stats_update(ob.stats, 0, y_b, half_dt)
    if track:
        wo, ang, aidx = ob.wo, ob.ang, ob.aidx
        if st.out_fresh == 0:
            outputs(t_b, y_b, p, wo)
        st.out_fresh = 0
        _stats_update(ob.stats, y_b.shape[0], wo, half_dt)
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            ang[j].unwrapped += wrap(raw - ang[j].raw)
            ang[j].raw = raw
    if cfg.every > 0:
        st.every_count += 1
        if st.every_count >= cfg.every:
            _push_sample(ob, st, t_b, y_b, track)
            st.every_count = 0
    st.t_prev = t_b
