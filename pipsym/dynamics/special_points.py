"""Special points along a branch of periodic orbits: their test functions and their location.

:func:`pipsym.dynamics.continuation.continue_orbit` evaluates, at every accepted point, one
continuous test function per kind of special point and locates a sign change between two
points by a secant/bisection on the arclength (a corrector solve at each trial arclength):

- fold: the parameter component of the branch tangent;
- PD, BP, NS: the Floquet test functions of :meth:`pipsym.dynamics.floquet.Floquet.test_functions`
  (a multiplier crossing -1, +1, or a complex pair crossing the unit circle);
- grazing: the minimum (or maximum) of a switching function along the orbit crossing zero.
  Newton on the period map is singular at grazing (the map is not smooth there), so a
  grazing is *approached* from the smooth side (:func:`_approach_grazing`), and the branch is
  then continued on the other side from the located grazing orbit (:func:`cross_grazing`).

*Branch points, a second test.* ``bp`` = prod (mu - 1) also changes sign when a multiplier
near +1 is taken for the trivial one of an autonomous orbit at one point and not at the next
(two multipliers close to 1), which is no bifurcation. A simple branch point also changes
the sign of the determinant of the extended Jacobian [dR/dZ; (W t)^T] with the oriented
tangent t (its null direction turns through the bifurcating branch), while a fold does not.
A BP is reported only when both change sign between two points.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from pipsym.dynamics.shooting import ShootingError

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from pipsym.dynamics.continuation import BranchPoint, _Continuer

def _nearest_real(mu: np.ndarray, target: float) -> float:
    real = mu[np.abs(np.imag(mu)) <= 1e-8 * np.maximum(np.abs(mu), 1e-300)]
    if real.size == 0:
        return math.nan
    return float(np.real(real[np.argmin(np.abs(real - target))]) - target)


def _psi(pt: BranchPoint, kind: str, which: tuple[int, int] | None = None) -> float:
    """The continuous test function of ``kind`` at one point (module notes)."""
    if kind == "fold":
        return float(pt.tangent[-1])
    if kind == "grazing":
        i, side = which  # type: ignore[misc]
        return float((pt.orbit.event_min if side == 0 else pt.orbit.event_max)[i])
    return pt.orbit.floquet.test_functions()[{"PD": "pd", "BP": "bp", "NS": "ns"}[kind]]


def _changes(a: BranchPoint, b: BranchPoint) -> list[tuple[str, Any]]:
    """The special points bracketed by a and b: (kind, which) pairs."""
    found: list[tuple[str, Any]] = []
    fold = np.sign(a.tangent[-1]) != np.sign(b.tangent[-1])
    if fold:
        found.append(("fold", None))
    ta, tb = a.orbit.floquet.test_functions(), b.orbit.floquet.test_functions()
    if np.sign(ta["pd"]) != np.sign(tb["pd"]):
        found.append(("PD", None))
    if np.sign(ta["bp"]) != np.sign(tb["bp"]) and not fold and a.det_sign != b.det_sign:
        found.append(("BP", None))
    if np.sign(ta["ns"]) != np.sign(tb["ns"]) and ta["n_ns"] != tb["n_ns"]:
        found.append(("NS", None))
    for i in range(len(a.orbit.event_min)):
        for side, arr in ((0, "event_min"), (1, "event_max")):
            ga, gb = getattr(a.orbit, arr)[i], getattr(b.orbit, arr)[i]
            if np.isfinite(ga) and np.isfinite(gb) and np.sign(ga) != np.sign(gb):
                found.append(("grazing", (i, side)))
    return found


def _graze_tol(eng: _Continuer, scale: float) -> float:
    """The tolerance on a grazing monitor: ``locate_tol``, or 1e-3 of the monitor's size a
    step away when that is smaller (in the PIP's stiff wall the rolling whirl penetrates by
    1e-8: an absolute 1e-7 would accept any orbit in contact as the grazing one)."""
    return min(eng.locate_tol, 1e-3 * abs(scale))


def _approach_grazing(eng: _Continuer, points: list[BranchPoint], Za: np.ndarray, ds: float
                      ) -> tuple[BranchPoint, str, tuple[int, int]] | None:
    """After a failed step: locate a grazing ahead of the last point from its own side.

    When an extremum of a switching function approaches zero over the last two points and
    its linear extrapolation reaches zero within the failed step, the zero is found by
    secant steps from the last point on its own side of the surface (where the period map is
    smooth); once an orbit just across is found, the bracketed zero is located as usual
    (:func:`_locate`). Returns (point, detail, (event, side)) or None.
    """
    if len(points) < 2:
        return None
    a, prev = points[-1], points[-2]
    candidates = []  # (extrapolated sigma, event, side): the nearest zero is reached first
    for i in range(len(a.orbit.event_min)):
        for side in (0, 1):
            ga, gp = _psi(a, "grazing", (i, side)), _psi(prev, "grazing", (i, side))
            if not (np.isfinite(ga) and np.isfinite(gp)) or np.sign(ga) != np.sign(gp) or \
                    abs(ga) >= abs(gp) or a.s == prev.s:
                continue
            slope = (ga - gp) / (a.s - prev.s)
            if 0 < -ga / slope <= ds:
                candidates.append((-ga / slope, i, side, ga, slope, gp))
    for sigma, i, side, ga, slope, gp in sorted(candidates):
        tol = _graze_tol(eng, gp)
        s_lo, g_lo = 0.0, ga  # one-sided secant on sigma (arclength from a)
        best = None
        for _ in range(10):
            try:
                pt, _, _, _ = eng.step(a, Za, sigma, None)
            except ShootingError:
                sigma = s_lo + 0.5 * (sigma - s_lo)
                continue
            g = _psi(pt, "grazing", (i, side))
            if np.sign(g) != np.sign(ga):  # an orbit across: the zero is bracketed
                pt, g, _ = _locate(eng, a, Za, pt, sigma, "grazing", (i, side))
                best = (pt, g)
                break
            best = (pt, g)
            if abs(g) <= tol:
                break
            slope = (g - g_lo) / (sigma - s_lo) if sigma != s_lo else slope
            s_lo, g_lo = sigma, g
            sigma = s_lo - g / slope * (1 + 1e-6)
        if best is not None and abs(best[1]) <= min(1e3 * eng.locate_tol, 0.05 * abs(gp)):
            name = eng.sh.kernel.event_names[i]
            best[0].label = "grazing"
            return (best[0], f"{'min' if side == 0 else 'max'} of {name} = {best[1]:.3g}",
                    (i, side))
    return None


def _locate_all(eng: _Continuer, a: BranchPoint, Za: np.ndarray, b: BranchPoint, ds: float):
    """Locate every special point between a and b; returns (point, kind, detail) sorted by s.

    A located point whose test function did not come close to zero marks a *nonsmooth*
    transition (the test function jumps, typically at a grazing where the multipliers change
    discontinuously); it is kept with ``detail`` starting "nonsmooth". A detection whose
    location failed (no corrected point inside the bracket) is reported at b.
    """
    found = []
    for kind, which in _changes(a, b):
        pt, psi, ok = _locate(eng, a, Za, b, ds, kind, which)
        mu = pt.orbit.floquet.nontrivial
        if kind == "grazing":
            name = eng.sh.kernel.event_names[which[0]]
            detail = f"{'min' if which[1] == 0 else 'max'} of {name} = {psi:.3g}"
        elif kind == "fold":
            detail = f"mu nearest 1: {_nearest_real(mu, 1.0) + 1:.8g}"
        elif kind == "PD":
            detail = f"mu nearest -1: {_nearest_real(mu, -1.0) - 1:.8g}"
        else:
            detail = "multipliers: " + ", ".join(f"{m:.6g}" for m in mu[:4])
        if not ok:
            detail = f"nonsmooth (test function {kind} jumps, |psi| = {abs(psi):.2g}); " + detail
        if pt is b:
            found.append((None, kind, "not located; detected before this point. " + detail))
            continue
        pt.label = kind
        found.append((pt, kind, detail))
    return sorted(found, key=lambda f: math.inf if f[0] is None else f[0].s)


def _locate(eng: _Continuer, a: BranchPoint, Za: np.ndarray, b: BranchPoint, ds: float,
            kind: str, which: Any) -> tuple[BranchPoint, float, bool]:
    """Illinois iteration on the arclength from a for the zero of the test function.

    Returns (point, its test function, converged): converged means |psi| below the tolerance
    (a smooth crossing); a bracket shrunk below 1e-6 ds without that is a jump.
    """
    fa, fb = _psi(a, kind, which), _psi(b, kind, which)
    sa, sb = 0.0, ds
    best, fbest = b, fb
    tol = eng.locate_tol * (10.0 if kind == "fold" else 1.0)
    if kind == "grazing":
        tol = _graze_tol(eng, max(abs(fa), abs(fb)))
    side = 0
    failures = 0
    for _ in range(16):
        sm = sb - fb * (sb - sa) / (fb - fa) if fb != fa else 0.5 * (sa + sb)
        if not (min(sa, sb) < sm < max(sa, sb)) or not np.isfinite(sm):
            sm = 0.5 * (sa + sb)
        try:
            pt, _, _, _ = eng.step(a, Za, sm, None)
        except ShootingError:  # no corrected orbit there (near a grazing): shrink towards a
            failures += 1
            if failures > 3:
                break
            sb, side = sm, 0
            continue
        fm = _psi(pt, kind, which)
        best, fbest = pt, fm
        if abs(fm) <= tol:
            return pt, fm, True
        if abs(sb - sa) < 1e-6 * ds:
            break
        if np.sign(fm) == np.sign(fb):
            sb, fb = sm, fm
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            sa, fa = sm, fm
            if side == -1:
                fb *= 0.5
            side = -1
    return best, fbest, False


def cross_grazing(eng: _Continuer, a: BranchPoint, graze: BranchPoint, which: tuple[int, int],
                  ds: float):
    """Continue past a located grazing: the first orbit on the other side of the surface.

    At the grazing orbit Z_g the shooting residual is continuous but only piecewise smooth:
    on the old side the orbit does not reach the switching surface, on the new side it
    crosses it (a contact phase, with the saltation matrices of the crossings in its
    monodromy) or, when the whole orbit touches the surface at once (the PIP's circular
    synchronous whirl meeting the wall), lies in it. The two sides are smooth branches that
    meet at Z_g at an angle, so the old side's predictor cannot be corrected there. Two ways
    across, tried in turn (the first that gives an orbit with the grazing monitor ``which``
    beyond the old side, by more than 1e-6 of its size at the last regular point, is taken):

    1. :func:`_cross_by_tangent`: the new side's tangent from the Jacobian evaluated just
       across the surface, then the usual predictor and corrector;
    2. :func:`_cross_at_fixed_parameter`: Newton's method at lambda_g + delta from Z_g.

    Returns (point, Z, dR/dZ, iterations) or None.
    """
    g_last = _psi(a, "grazing", which)
    old = np.sign(g_last)

    def across(pt: BranchPoint) -> bool:
        g = _psi(pt, "grazing", which)
        return bool(np.sign(g) != old and abs(g) > 1e-6 * abs(g_last))

    return (_cross_by_tangent(eng, a, graze, which, ds, across)
            or _cross_at_fixed_parameter(eng, graze, ds, across))


def _cross_by_tangent(eng: _Continuer, a: BranchPoint, graze: BranchPoint,
                      which: tuple[int, int], ds: float, across: Any):
    """Across a grazing along the new side's tangent.

    The grazing monitor g is extrapolated linearly along the old tangent t_g (slope g' from
    the last two points) to Z_in = Z_g + eps t_g with eps = |g| (1 + 1e-3) / |g'|: just
    across the surface (by 1e-3 of the located |g|, so the contact phase is shallow and the
    new side's forces are those of the branch's start). The residual's Jacobian dR/dZ at
    Z_in gives, as its null vector oriented along t_g, the new side's tangent t_new. Then
    Z_in + sigma t_new (sigma = 0.1, 0.3, 1 times ds) is corrected in the plane normal to
    t_new with that matrix (chord, refreshed when slow); then the same with -t_new.
    """
    Zg = eng.z_of(graze)
    g_a, g_g = _psi(a, "grazing", which), _psi(graze, "grazing", which)
    slope = abs(g_g - g_a) / max(abs(graze.s - a.s), 1e-300)
    Z_in = Zg + abs(g_g) * (1.0 + 1e-3) / max(slope, 1e-300) * graze.tangent
    if eng.sh.autonomous:
        eng.sh.set_phase_reference(Zg[:-1], eng.params(Zg[-1]))
    try:
        _, DG_in, _ = eng.full(Z_in)
        t_new = eng.tangent(DG_in, graze.tangent)
    except (ShootingError, np.linalg.LinAlgError):
        return None
    # the new side may leave the grazing backwards in lambda (a nonsmooth fold): both senses
    for t in (t_new, -t_new):
        for frac in (0.1, 0.3, 1.0):
            sigma = frac * ds
            try:
                Z1, it = eng.correct(Z_in + sigma * t, t, DG_in, bound=sigma)
                pt, DG = eng.point(Z1, t, graze.s + sigma, it)
            except (ShootingError, np.linalg.LinAlgError):
                continue
            if across(pt):
                return pt, Z1, DG, it
    return None


def _cross_at_fixed_parameter(eng: _Continuer, graze: BranchPoint, ds: float, across: Any):
    """Across a grazing by Newton's method at a fixed parameter lambda_g + delta from Z_g.

    Each iterate's Jacobian is that of the side it lies on. delta = f ds |d lambda / ds|
    (1 + |lambda_g|), f = 0.05, 0.2, 0.5, 1, first in the direction of travel, then (a branch
    that turns back at the grazing, a nonsmooth fold) in the other. The new point's tangent is
    oriented along the secant from Z_g, so the branch moves away from the grazing.
    """
    Zg = eng.z_of(graze)
    travel = np.sign(graze.tangent[-1]) or 1.0
    scale = ds * max(abs(float(graze.tangent[-1])), 0.05) * (1.0 + abs(Zg[-1]))
    for direction in (travel, -travel):
        for frac in (0.05, 0.2, 0.5, 1.0):
            lam = float(Zg[-1] + direction * frac * scale)
            if eng.sh.autonomous:
                eng.sh.set_phase_reference(Zg[:-1], eng.params(Zg[-1]))
            try:
                X, _, it, _ = eng.sh.newton(Zg[:-1].copy(), eng.params(lam), tol=eng.tol,
                                            max_iter=eng.max_iter)
                Z1 = np.append(X, lam)
                dist = eng.distance(Zg, Z1)
                pt, DG = eng.point(Z1, (Z1 - Zg) / max(dist, 1e-300), graze.s + dist, it)
            except (ShootingError, np.linalg.LinAlgError):
                continue
            if across(pt):
                return pt, Z1, DG, it
    return None
