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
called from these hooks; its buffers and configuration fields are named in config.py and its
results are read back in api.py.

Buffers: ``acc`` (n + n_out records of config.ACC: min, max, time integral, last value) for
the states and outputs; ``ang`` (config.ANGLE: raw, unwrapped, start) per angle output;
``S`` (max_samples, 1 + n + n_out + n_ang): t, y, outputs, unwrapped angles;
``Q`` (max_poincare, 1 + n + n_out): t, y, outputs; ``E`` (max_events, 3 + n): t, component,
direction, y.
"""

from __future__ import annotations

import math

from .config import EPS, jit, jit_hot, wrap
from .methods import dense, dense1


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
def _push_sample(S, st, t, y, wo, track, ang, aidx):
    st.n_samples, st.n_samples_dropped = push(S, st.n_samples, st.n_samples_dropped, t, y, wo,
                                              track, ang, aidx)


@jit
def _push_poincare(Q, st, t, y, wo, track, ang, aidx):
    st.n_poincare, st.n_poincare_dropped = push(Q, st.n_poincare, st.n_poincare_dropped, t, y,
                                                wo, track, ang, aidx)


@jit
def _strobe_start(cfg, t, y, wo, track, ang, aidx, Q, st):
    """Stroboscopic samples: the first index k with phase + k T >= t (a sample at t itself)."""
    period = cfg.strobe_period
    ph = cfg.strobe_phase
    k0 = math.ceil((t - ph) / period)
    if ph + (k0 - 1) * period >= t - 1e-12 * period:
        k0 -= 1
    if ph + k0 * period <= t + 1e-12 * period:
        _push_poincare(Q, st, t, y, wo, track, ang, aidx)
        k0 += 1
    st.strobe_k = k0


@jit
def observe_start(outputs, p, t, y, cfg, aidx, acc, ang, S, Q, st, wo):
    """The first observation point (the window start): initialise every observer."""
    track = cfg.track_outputs != 0
    n = y.shape[0]
    n_out = wo.shape[0]
    st.started = 1
    st.t_start = t
    st.t_prev = t
    if track:
        outputs(t, y, p, wo)
    for c in range(n + n_out):
        v = y[c] if c < n else wo[c - n]
        a = acc[c]
        a.min = v
        a.max = v
        a.integral = 0.0
        a.last = v
    if track:
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            ang[j].raw = raw
            ang[j].unwrapped = raw
            ang[j].start = raw
    if cfg.dt_out > 0.0 or cfg.every > 0:
        _push_sample(S, st, t, y, wo, track, ang, aidx)
        st.grid_k = 1
        st.every_count = 0
    if cfg.strobe_period > 0.0:
        _strobe_start(cfg, t, y, wo, track, ang, aidx, Q, st)


@jit_hot
def needs_dense(cfg, st, acc, t_b, y_b):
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
        va = acc[i].last - cfg.section_value
        vb = y_b[i] - cfg.section_value
        return (va < 0.0 and vb >= 0.0) or (va > 0.0 and vb <= 0.0)
    return False


@jit
def _uniform_samples(outputs, p, t_a, h, rc, t_b, base, step, k, buf, counts_poincare, st,
                     aidx, ang, track, wy, wo):
    """Samples at base + k step in (t_prev, t_b] from the dense output; returns the next k."""
    slack = 1e-9 * step
    while True:
        tk = base + k * step
        if tk > t_b + slack:
            break
        dense(rc, (tk - t_a) / h, wy)
        if track:
            outputs(tk, wy, p, wo)
        if counts_poincare:
            _push_poincare(buf, st, tk, wy, wo, track, ang, aidx)
        else:
            _push_sample(buf, st, tk, wy, wo, track, ang, aidx)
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
def _section_sample(outputs, p, t_a, h, rc, t_b, t_prev, cfg, acc, Q, st, aidx, ang, track,
                    wy, wo):
    """A Poincare section crossing of y[idx] through the value in (t_prev, t_b] (y at t_b is
    rc0 + rc1), located on the dense output."""
    idx = cfg.section_index
    val = cfg.section_value
    va = acc[idx].last - val
    vb = rc[0, idx] + rc[1, idx] - val
    dirn = cfg.section_direction
    if (dirn >= 0 and va < 0.0 and vb >= 0.0) or (dirn <= 0 and va > 0.0 and vb <= 0.0):
        th_a = (t_prev - t_a) / h
        tol = max(cfg.ttol, 16.0 * EPS * max(abs(t_b), h)) / h
        th = _section_root(rc, idx, val, th_a, 1.0, max(tol, 4.0 * EPS))
        ts = t_a + th * h
        dense(rc, th, wy)
        if track:
            outputs(ts, wy, p, wo)
        _push_poincare(Q, st, ts, wy, wo, track, ang, aidx)


@jit
def observe_dense(outputs, p, t_a, h, rc, t_b, cfg, aidx, acc, ang, S, Q, st, wy, wo):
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
        observe_start(outputs, p, t_obs, wy, cfg, aidx, acc, ang, S, Q, st, wo)
        if t_obs >= t_b:
            return 2
    t_prev = st.t_prev
    if cfg.dt_out > 0.0:
        st.grid_k = _uniform_samples(outputs, p, t_a, h, rc, t_b, st.t_start, cfg.dt_out,
                                     st.grid_k, S, False, st, aidx, ang, track, wy, wo)
    if cfg.strobe_period > 0.0:
        st.strobe_k = _uniform_samples(outputs, p, t_a, h, rc, t_b, cfg.strobe_phase,
                                       cfg.strobe_period, st.strobe_k, Q, True, st, aidx, ang,
                                       track, wy, wo)
    if cfg.section_index >= 0:
        _section_sample(outputs, p, t_a, h, rc, t_b, t_prev, cfg, acc, Q, st, aidx, ang, track,
                        wy, wo)
    return 1


@jit
def observe_point(outputs, p, t_b, y_b, cfg, aidx, acc, ang, S, st, wo):
    """An observation point t_b: extrema, trapezoidal integrals, every-k samples, angles."""
    n = y_b.shape[0]
    track = cfg.track_outputs != 0
    n_obs = n
    if track:
        outputs(t_b, y_b, p, wo)
        n_obs = n + wo.shape[0]
    half_dt = 0.5 * (t_b - st.t_prev)
    for c in range(n_obs):
        v = y_b[c] if c < n else wo[c - n]
        a = acc[c]
        if v < a.min:
            a.min = v
        if v > a.max:
            a.max = v
        a.integral += half_dt * (a.last + v)
        a.last = v
    if cfg.every > 0:
        st.every_count += 1
        if st.every_count >= cfg.every:
            _push_sample(S, st, t_b, y_b, wo, track, ang, aidx)
            st.every_count = 0
    if track:
        for j in range(aidx.shape[0]):
            raw = wo[aidx[j]]
            ang[j].unwrapped += wrap(raw - ang[j].raw)
            ang[j].raw = raw
    st.t_prev = t_b
