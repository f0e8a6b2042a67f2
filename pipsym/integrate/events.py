"""Event location: switching functions, the step that ends on a switching surface, the nudge.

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

*Round-off level.* On a switching surface the value of g says nothing about the rounding in
it; the size of its terms does (:func:`roundoff_level`: delta = 64 eps times the change of g
under relative perturbations of the state and the time). A sign change with |g| <= delta at
both ends of a trial is not a crossing (:func:`drop_roundoff_flips`: an attractor on the
surface, the Lorenz rho = 10 fixed point on its section), and a re-step whose end is within
delta of the surface is accepted as located even when the time tolerance cannot be met (a slow
crossing: the state's rounding limits how close a step can end). Its distance to the surface is
then unknown: the chord slope of g over the re-step is rounding noise when g ~ 0 at both of its
ends (a stick phase crossed in one step), and |g| / slope would be a spurious distance (up to
1e-4 on the PIP) that the nudge's Euler step would cover, an O(d^2) error jittering with the
rounding of g. The nudge starts from the time tolerance instead.

*Zeno guard.* Located switches closer together than ``min_event_gap`` count as rapid; after
``max_rapid_events`` of them in a row (chattering, e.g. a sliding mode) location is suspended for
that many accepted steps, which cross the surface under plain step control (counted in
``n_zeno``), so a run always makes progress.
"""

from __future__ import annotations

import math

from .config import EPS, crossed, flipped, jit, jit_hot
from .methods import build_rc, dense, is_rosenbrock, stage_states, trial

# rows of the event-value workspace G (m columns)
G0 = 0  # at the current point
G1 = 1  # at the trial end
GA = 2  # root bracket, old side
GB = 3  # root bracket, new side
GM = 4  # root-finder probe
GS = 5  # stage check
GN = 6  # after the nudge
GP = 7  # previous point
GR = 8  # round-off level at the current point (roundoff_level)
G_ROWS = 9


@jit
def illinois(events, p, rc, t, h, G, j, b, ttol, wy):
    """Bracket the change of side of event component ``j`` on the dense output ``rc`` of the
    step (t, t + h], in theta in [0, b].

    On entry G[G0] holds the event values at theta = 0 and G[GB] those at ``b``; on return
    G[GA]/G[GB] hold all values at the bracket ends. Illinois (modified regula falsi) with
    bisection whenever it stalls. Returns ``(lo, hi)``, hi - lo <= ttol / h.
    """
    m = G.shape[1]
    tol = max(ttol / h, 4.0 * EPS)
    a = 0.0
    fa = G[G0, j]
    fb = G[GB, j]
    for k in range(m):
        G[GA, k] = G[G0, k]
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
        dense(rc, x, wy)
        events(t + x * h, wy, p, G[GM])
        fx = G[GM, j]
        if (fx > 0.0) == side_a:
            a = x
            fa = fx
            for k in range(m):
                G[GA, k] = G[GM, k]
            if kept == 1:
                fb *= 0.5
            kept = 1
        else:
            b = x
            fb = fx
            for k in range(m):
                G[GB, k] = G[GM, k]
            if kept == 2:
                fa *= 0.5
            kept = 2
        if it % 3 == 0:
            bisect = (b - a) > 0.5 * w_check
            w_check = b - a
    return a, b


@jit
def find_root(events, p, rc, t, h, G, ttol, wy):
    """Earliest switch on the dense output of the step (t, t + h].

    G[G0]/G[G1]: event values at the step ends (some component changed side). Returns
    ``(lo, hi, k)`` (units of the step): at ``lo`` every component is on its G[G0] side
    (values in G[GA]), at ``hi`` component ``k`` has changed side (values in G[GB]) and
    (hi - lo) h <= ttol. If another component has already switched at ``lo``, [0, lo] is
    searched for it next, so the earliest switch wins.
    """
    m = G.shape[1]
    for k in range(m):
        G[GB, k] = G[G1, k]
    hi = 1.0
    lo = 0.0
    kev = -1
    for _pass in range(2 * m + 2):
        j = -1
        for k in range(m):
            if flipped(G[G0, k], G[GB, k]):
                j = k
                break
        if j < 0:
            break
        kev = j
        lo, hi = illinois(events, p, rc, t, h, G, j, hi, ttol, wy)
        if not crossed(G[G0], G[GA]):
            break
        hi = lo
        for k in range(m):
            G[GB, k] = G[GA, k]
    return lo, hi, kev


@jit
def _stage_pullback(events, T, p, t, y, h_e, K, Y, G, st, h_pull):
    """For a step (t, y) -> t + h_e whose end is on the old side: the step size to pull back
    to if an internal stage state has crossed (``h_pull`` if none did, -1 for none yet).

    A stage at c = 1 (RK4's k4 state, DOPRI5's k6) differs from the step's result by O(h^3):
    the step is pulled back by twice that stage's distance to the surface (in time, at the
    event's mean rate over the step); an earlier stage that crossed means the trajectory
    grazes the surface: back to half that stage's time. The stage states are the trial's, in
    ``Y`` (methods.explicit_stages; a Rosenbrock trial does not write them: rebuilt here).
    """
    m = G.shape[1]
    ns = T.shape[1] - 1
    if is_rosenbrock(T):
        stage_states(T, y, h_e, K, Y)
    for s in range(1, ns):
        c = T[ns + 2, s]
        events(t + c * h_e, Y[s], p, G[GS])
        st.cnt_events += 1
        if not crossed(G[G0], G[GS]):
            continue
        hp = 0.5 * c * h_e  # an early stage: the trajectory grazes the surface
        if c >= 1.0:
            hp = 0.5 * h_e
            for j in range(m):
                if flipped(G[G0, j], G[GS, j]):
                    sl = abs(G[G1, j] - G[G0, j]) / h_e
                    dev = abs(G[GS, j] - G[G1, j])
                    if sl > 0.0:
                        hp = max(hp, h_e - 2.0 * dev / sl)
        h_pull = hp if h_pull < 0.0 else min(h_pull, hp)
    return h_pull


#: Round-off level of an event function, in units of eps times its terms' size (see
#: :func:`roundoff_level`).
ROUNDOFF = 64.0
_PROBE = 2.0**-20  # relative probe step of the term-size estimate


@jit
def roundoff_level(events, p, t, y, G, wy, st):
    """G[GR] := the round-off level delta_k of each event function at the current point.

    On a switching surface g_k itself is ~0, so its own size says nothing about the rounding
    in it; what does is the size of its *terms*: the change of g_k when the state and the time
    are perturbed by their own rounding (relative eps). That is estimated by three probes of
    relative size eta = 2^-20 (the state scaled by 1 + eta, by 1 +- eta with alternating
    signs, and the time scaled by 1 + eta):
    S_k = max_probes(|g_k(t, y o (1 + eta s)) - g_k(t, y)|) / eta + |g_k(t (1 + eta), y) -
    g_k(t, y)| / eta, about sum_i |dg_k/dy_i| |y_i| + |dg_k/dt| |t| (exact when one term
    dominates; the two sign patterns keep a difference of two large terms, g = x - y at
    x = y, from cancelling). delta_k = ROUNDOFF eps S_k: a value that rounding of a few dozen
    operations on the state can produce. G[G0] must hold the values at (t, y).
    """
    m = G.shape[1]
    for k in range(m):
        G[GR, k] = 0.0
    for probe in range(3):
        for i in range(y.shape[0]):
            s = -1.0 if (probe == 1 and i % 2 == 1) else 1.0
            wy[i] = y[i] * (1.0 + s * _PROBE) if probe < 2 else y[i]
        events(t * (1.0 + _PROBE) if probe == 2 else t, wy, p, G[GM])
        for k in range(m):
            d = abs(G[GM, k] - G[G0, k])
            G[GR, k] = G[GR, k] + d if probe == 2 else max(G[GR, k], d)
    st.cnt_events += 3
    for k in range(m):
        G[GR, k] *= ROUNDOFF * EPS / _PROBE


@jit
def drop_roundoff_flips(events, p, t, y, G, wy, st):
    """Of the components that changed side between G[G0] (at t) and G[G1] (the trial end),
    drop those whose values at *both* ends lie within their round-off level (see
    :func:`roundoff_level`): such a sign change cannot be resolved in floating point (an
    attractor on the surface: the Lorenz fixed point z = rho - 1 of its section event), it is
    not a crossing and the side is kept (G[G1, k] := G[G0, k]). Returns whether a genuine
    crossing remains."""
    roundoff_level(events, p, t, y, G, wy, st)
    genuine = False
    for k in range(G.shape[1]):
        if flipped(G[G0, k], G[G1, k]):
            if abs(G[G0, k]) <= G[GR, k] and abs(G[G1, k]) <= G[GR, k]:
                G[G1, k] = G[G0, k]
            else:
                genuine = True
    return genuine


@jit_hot
def _inside(h_e, h_lo, phi_lo, h_hi, phi_hi):
    """The guess ``h_e`` if it lies in the bracket (h_lo, h_hi), else regula falsi on the
    bracket's ends, else bisection."""
    if h_e > h_lo and h_e < h_hi:
        return h_e
    den = phi_lo - phi_hi
    h_e = h_lo + (h_hi - h_lo) * phi_lo / den if den != 0.0 else 0.5 * (h_lo + h_hi)
    if h_e > h_lo and h_e < h_hi:
        return h_e
    return 0.5 * (h_lo + h_hi)


@jit_hot
def _secant(h_lo, phi_lo, h_lo2, phi_lo2, close):
    """The secant through the last two old-side points, aiming ``close / 4`` short of the
    surface (-1 without a secant)."""
    den = phi_lo - phi_lo2
    return h_lo - phi_lo * (h_lo - h_lo2) / den - 0.25 * close if den != 0.0 else -1.0


@jit
def _dense_root(events, T, p, t, y, ynew, K, h, rc, G, ttol, wy):
    """The earliest switch on the dense output of the trial (t, y) -> (t + h, ynew) that
    crossed: ``(h_e, k)``, the old-side end of its bracket (time from t) and the component."""
    build_rc(T, y, ynew, K, h, rc)
    lo, _hi, k = find_root(events, p, rc, t, h, G, ttol, wy)
    return lo * h, k


@jit_hot
def _trial_end(rhs, jac, events, T, p, t, y, h, K, Y, ynew, yerr, G, st, Wk):
    """A re-step of size h from (t, y), its end's event values in G[G1]; whether it crossed."""
    st.cnt_rhs += trial(rhs, jac, T, t, y, h, p, K, Y, ynew, yerr, Wk)
    events(t + h, ynew, p, G[G1])
    st.cnt_events += 1
    return crossed(G[G0], G[G1])


@jit
def locate_step(rhs, jac, events, T, p, t, y, h_try, K, Y, ynew, yerr, rc, G, wy, ttol_user, st,
                Wk):
    """Replace a trial step that crosses a switching surface by one that ends on it.

    On entry the trial (t, y) -> (t + h_try, ynew) is in K, ynew, yerr and its end event
    values in G[G1] (with a side change); every trial leaves its stage states in Y. Side changes at
    round-off level are dropped first (:func:`drop_roundoff_flips`). The step size h is
    searched so that the method's own step from (t, y) ends on the surface: phi(h) = g_k(y_h)
    is bracketed in [h_lo, h_hi] (h_lo: the end and all internal stages on the old side;
    h_hi: the end crossed). Guesses: the earliest root on the dense output of the last trial
    that crossed, else the secant through the last two old-side points; the Illinois rule
    keeps them in the bracket. If an internal stage state crosses while the end does not, the
    step is pulled back by twice that stage's distance (:func:`_stage_pullback`) and ends as a
    normal step; the next step, very short, finishes the approach.

    Returns ``(code, h, width, k, slope)``:

    - 0: no genuine crossing (round-off only): the trial stands as a normal step;
    - 1: the step (of size h, in the arrays) ends on the old side within ``width`` (time) of
      the surface; ``k`` is the switching component and ``slope`` its rate (0 for an end
      within the round-off level: then ``width`` is the time tolerance);
    - 2: a normal step of size h (in the arrays) ending before the surface;
    - 3: the surface is within the time tolerance of t: no step, only the nudge is needed;
    - 4: no clean step was found (should not happen): the last trial, of size h, stands.

    ``st.cnt_rhs`` accumulates right-hand-side evaluations, ``st.cnt_events`` event-function
    calls.
    """
    if not drop_roundoff_flips(events, p, t, y, G, wy, st):
        return 0, h_try, 0.0, -1, 0.0
    ttol = max(ttol_user, 16.0 * EPS * max(abs(t), h_try))
    close = max(ttol_user, 1e3 * EPS * max(abs(t), h_try))
    h_lo = phi_lo = h_lo2 = phi_lo2 = phi_hi = 0.0
    h_hi = h_done = h_try
    h_pull = -1.0
    kev = -1
    kept = 0  # Illinois: which end moved last (1 lo, 2 hi)
    have_lo = collapsed = hi_is_stage = False
    crossed_last = True
    for _it in range(40):
        if crossed_last:
            h_e, k = _dense_root(events, T, p, t, y, ynew, K, h_done, rc, G, ttol, wy)
            if k != kev:  # (another) component switches first: restart its bracket
                kev, phi_hi, have_lo, h_lo, phi_lo = k, G[G1, k], False, 0.0, G[G0, k]
        elif h_pull > 0.0:
            h_e, h_pull = h_pull, -1.0
        else:
            h_e = _secant(h_lo, phi_lo, h_lo2, phi_lo2, close)
        h_e = _inside(h_e, h_lo, phi_lo, h_hi, phi_hi)
        if h_hi - h_lo <= ttol or t + h_e <= t:
            collapsed = True
            break
        crossed_last = _trial_end(rhs, jac, events, T, p, t, y, h_e, K, Y, ynew, yerr, G, st, Wk)
        h_done = h_e
        if crossed_last:
            h_hi, phi_hi, hi_is_stage = h_e, G[G1, kev], False
            if kept == 2:
                phi_lo *= 0.5
            kept = 2
            continue
        # the end is on the old side: are the internal stages too?
        h_pull = _stage_pullback(events, T, p, t, y, h_e, K, Y, G, st, h_pull)
        if h_pull > 0.0:
            h_hi, hi_is_stage = h_e, True
            if h_pull <= h_lo:
                h_pull = 0.5 * (h_lo + h_e)
            if have_lo and h_pull - h_lo < 0.5 * (h_e - h_lo):
                break  # a clean step that close is already known
            continue
        # a clean old-side step (h_lo = 0 until the first one)
        phi_ref = phi_lo if have_lo else G[G0, kev]
        slope = (G[G1, kev] - phi_ref) / (h_e - h_lo)
        h_lo2, phi_lo2, h_lo, phi_lo, have_lo = h_lo, phi_ref, h_e, G[G1, kev], True
        if kept == 1:
            phi_hi *= 0.5
        kept = 1
        if slope != 0.0 and abs(phi_lo / slope) <= close:  # within the time tolerance
            return 1, h_e, abs(phi_lo / slope), kev, slope
        if abs(phi_lo) <= G[GR, kev]:
            # as close as the state's rounding lets it get; the chord slope is then rounding
            # noise (a stick phase that starts and ends on the surface: g ~ 0 at both ends)
            # and phi_lo / slope no distance: the nudge starts from the time tolerance
            return 1, h_e, close, kev, 0.0
        if hi_is_stage:
            break  # stage-limited: the next, short, step finishes the approach
    if not have_lo:
        if collapsed and kev >= 0:
            return 3, 0.0, ttol, kev, 0.0
        return 4, h_done, 0.0, -1, 0.0
    if h_done != h_lo:  # a normal step to the closest clean point
        _trial_end(rhs, jac, events, T, p, t, y, h_lo, K, Y, ynew, yerr, G, st, Wk)
    return 2, h_lo, 0.0, -1, 0.0


@jit
def record_events(ga, gb, t0, t1, y, E, st):
    """Record the components that changed side between ``ga`` (at t0) and ``gb`` (at t1).

    The time is interpolated linearly in the event values (exact when t0 == t1).
    """
    n = y.shape[0]
    for k in range(ga.shape[0]):
        if not flipped(ga[k], gb[k]):
            continue
        den = ga[k] - gb[k]
        te = t0 + (t1 - t0) * (ga[k] / den) if den != 0.0 else t1
        j = st.n_events - st.n_events_dropped
        st.n_events += 1
        if j >= E.shape[0]:
            st.n_events_dropped += 1
            continue
        E[j, 0] = te
        E[j, 1] = k
        E[j, 2] = 1.0 if gb[k] > 0.0 else -1.0
        for i in range(n):
            E[j, 3 + i] = y[i]


@jit
def terminal_hit(ga, gb, term):
    for k in range(ga.shape[0]):
        if term[k] != 0 and flipped(ga[k], gb[k]):
            return True
    return False


@jit
def nudge(events, p, t, y, f0, G, width, kev, slope, h_scale, yb, term, E, st):
    """Step across the switching surface from the event point (t, y) (old side, G[G0]).

    A small Euler step along ``f0`` (a few times the distance to the surface, grown if needed,
    at most 1e-3 of the step scale) to the first point where some event function has changed
    side (state in ``yb``, values in G[GN]); the switch is recorded. Returns ``(status, d)``:
    0 done (step d), 1 a terminal event (the run stops at the event point), -1 failed.
    """
    n = y.shape[0]
    d = 2.0 * width
    if kev >= 0 and slope != 0.0 and math.isfinite(slope):
        d = max(d, 1.5 * abs(G[G0, kev]) / abs(slope))
    d = max(d, 8.0 * EPS * max(max(abs(t), h_scale), 1e-300))
    cap = max(1e-3 * h_scale, 16.0 * d)
    for _it in range(40):
        for i in range(n):
            yb[i] = y[i] + d * f0[i]
        events(t + d, yb, p, G[GN])
        if crossed(G[G0], G[GN]):
            record_events(G[G0], G[GN], t, t, y, E, st)
            st.n_located += 1
            if terminal_hit(G[G0], G[GN], term):
                return 1, d
            return 0, d
        d *= 4.0
        if d > cap:
            break
    st.n_nudge_failed += 1
    return -1, 0.0


