"""Pseudo-arclength continuation of periodic orbits in any parameter, with bifurcation detection.

The branch is a curve Z(s) = (X(s), lambda(s)) of zeros of the shooting residual R(X, lambda)
(:mod:`pipsym.dynamics.shooting`; lambda is the parameter named by ``param``). From a point Z_a
with unit tangent t_a (||.||_W, see below) the predictor is Z_a + ds t_a and the corrector
solves

    R(Z) = 0,   <t_a, Z - (Z_a + ds t_a)>_W = 0

by a chord method: the matrix [dR/dZ; (W t_a)^T] of the previous point (or of the predictor,
on the first step off a branch point) is factored once, so a corrector iteration costs only m
flows (no transition matrices); when it stalls the matrix is refreshed at the current iterate
(Newton). At the converged point the flows are evaluated once with their transition matrices:
they give the Floquet multipliers *at the point itself* (not at an iterate), dR/dX for the next
step, and the new tangent t_b from [dR/dZ; (W t_a)^T] t_b = (0, 1), normalised and oriented
along t_a. dR/dlambda is a central difference of the residual in lambda (2 m flows).

*Weights.* <u, v>_W = sum_k u_k v_k w_k with w = 1/m on the m segment states (so the geometry
does not depend on the number of segments), 1 on the period and on lambda.

*Step control.* ds grows by 1.5 after a corrector that needed <= 4 iterations, shrinks by 0.6
after one that needed >= 7, and halves after a failure (corrector divergence, a failed flow);
the run ends when ds would fall below ``ds_min``, lambda leaves ``bounds``, or ``max_points``
are reached.

*Detection and location.* Between consecutive points a, b the sign changes of these functions
bracket a special point:

- ``fold``: d lambda / ds (the tangent's lambda component): the branch turns;
- ``PD``: mu + 1 for the real multiplier nearest -1 (period doubling);
- ``BP``: mu - 1 for the nontrivial real multiplier nearest +1 without a fold (branch point);
- ``NS``: |mu| - 1 for the complex pair nearest the unit circle, when the number of complex
  pairs outside it changes (Neimark-Sacker);
- ``grazing``: the minimum or the maximum of a switching function along the orbit (the
  orbit touches the switching surface; Newton on the period map is singular there, see
  Ghosh & Simpson, so the located point is where the branch's smoothness ends).

Each is located by the Illinois method on the arclength sigma in (0, ds_ab) from a (each
evaluation a full corrected point), to |psi| < ``locate_tol`` or a bracket below 1e-6 ds; the
located point is inserted into the branch with its label and *its own* multipliers.

*Branch switching at a period doubling* (:func:`switch_period_doubling`): at the PD point the
doubled-period branch crosses the original one (doubled to 2T) in a pitchfork whose new
direction is the Floquet vector w of mu = -1, carried along the segments (w, Phi_0 w, ...) and
with the opposite sign over the second period; lambda does not change to first order. The new
branch starts from that predictor with Newton corrections (the chord matrix at the bifurcation
point itself is singular).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla

from pipsym.dynamics.flow import MAX_STEPS
from pipsym.dynamics.shooting import PeriodicOrbit, Shooter, ShootingError, monodromy
from pipsym.dynamics.special_points import _approach_grazing, _locate_all, cross_grazing
from pipsym.kernels import KernelError

__all__ = ["Branch", "BranchPoint", "SpecialPoint", "continue_orbit", "switch_period_doubling"]

KINDS = ("fold", "PD", "BP", "NS", "grazing")


@dataclass
class BranchPoint:
    """One orbit of a branch: the orbit, the parameter value, arclength and tangent."""

    orbit: PeriodicOrbit
    value: float
    s: float
    tangent: np.ndarray
    label: str = ""
    extrema: dict = field(default_factory=dict)
    det_sign: float = math.nan
    """Sign of det [dR/dZ; (W t)^T], the extended Jacobian with the oriented tangent: it
    changes at a simple branch point and not at a fold (the second BP test)."""

    @property
    def stable(self) -> bool:
        return self.orbit.stable


@dataclass
class SpecialPoint:
    """A located special point: its kind, index into ``Branch.points``, value and detail."""

    kind: str
    index: int
    value: float
    detail: str = ""


@dataclass
class Branch:
    """A continued branch of periodic orbits (see :mod:`pipsym.dynamics.branches` for I/O)."""

    param: str
    points: list[BranchPoint]
    special: list[SpecialPoint]
    message: str = ""
    periods: int = 1
    segments: int = 1
    autonomous: bool = False

    @property
    def kernel(self):
        return self.points[0].orbit.kernel

    @property
    def values(self) -> np.ndarray:
        return np.array([pt.value for pt in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([pt.stable for pt in self.points])

    def to_xarray(self):
        """The branch as an xarray Dataset (:func:`pipsym.dynamics.branches.branch_dataset`)."""
        from pipsym.dynamics.branches import branch_dataset

        return branch_dataset(self)

    def to_zarr(self, path: str) -> None:
        """Write :meth:`to_xarray` to a Zarr store (fixed-width string coordinates such as
        ``label`` have no Zarr v3 specification yet; zarr's warning about it is silenced, as
        in the sweep stores)."""
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.to_xarray().to_zarr(str(path), mode="w")


# --------------------------------------------------------------------------------------------
# the continuation engine
# --------------------------------------------------------------------------------------------

class _Continuer:
    """Predictor-corrector steps of one branch (internal; see the module notes)."""

    def __init__(self, sh: Shooter, p: np.ndarray, ip: int, tol: float, max_iter: int,
                 measure: bool) -> None:
        self.sh, self.p0, self.ip = sh, p.copy(), ip
        self.tol, self.max_iter, self.measure = tol, max_iter, measure
        self.locate_tol = 1e-7
        m = sh.segments
        n = sh.kernel.n_states
        w = np.full(sh.size + 1, 1.0)
        w[:m * n] = 1.0 / m
        self.w = w

    def params(self, lam: float) -> np.ndarray:
        p = self.p0.copy()
        p[self.ip] = lam
        return p

    def residual(self, Z: np.ndarray) -> np.ndarray:
        return self.sh.residual(Z[:-1], self.params(Z[-1]))

    def dR_dlam(self, Z: np.ndarray) -> np.ndarray:
        lam = Z[-1]
        d = 1e-6 * (1.0 + abs(lam))
        Rp = self.sh.residual(Z[:-1], self.params(lam + d))
        Rm = self.sh.residual(Z[:-1], self.params(lam - d))
        return (Rp - Rm) / (2 * d)

    def full(self, Z: np.ndarray):
        """Flows with transition matrices at Z: (residual, dR/dZ, flows)."""
        p = self.params(Z[-1])
        flows = self.sh.flows(Z[:-1], p)
        R = self.sh.residual(Z[:-1], p, flows)
        DG = np.hstack([self.sh.jacobian(Z[:-1], p, flows), self.dR_dlam(Z)[:, None]])
        return R, DG, flows

    def tangent(self, DG: np.ndarray, t_ref: np.ndarray) -> np.ndarray:
        A = np.vstack([DG, (self.w * t_ref)[None, :]])
        rhs = np.zeros(A.shape[0])
        rhs[-1] = 1.0
        t = np.linalg.solve(A, rhs)
        t /= math.sqrt(float(np.sum(self.w * t * t)))
        return t if float(np.sum(self.w * t * t_ref)) >= 0 else -t

    def correct(self, Z_pred: np.ndarray, t: np.ndarray, DG: np.ndarray | None,
                bound: float = math.inf):
        """Chord/Newton corrector in the hyperplane through Z_pred normal to t.

        An iterate farther than ``bound`` (weighted norm) from the predictor ends it with a
        ShootingError: the corrector is diverging (typically across a grazing, where the
        period map is not smooth), and following it would integrate far-off states.
        """
        Z = Z_pred.copy()
        wt = self.w * t
        lu = None if DG is None else sla.lu_factor(np.vstack([DG, wt[None, :]]))
        scale = 1.0 + float(np.max(np.abs(Z)))
        prev = math.inf
        for it in range(1, self.max_iter + 1):
            if lu is None:
                _, DGz, _ = self.full(Z)
                lu = sla.lu_factor(np.vstack([DGz, wt[None, :]]))
            G = np.append(self.residual(Z), float(wt @ (Z - Z_pred)))
            dZ = sla.lu_solve(lu, -G)
            Z = Z + dZ
            size = float(np.max(np.abs(dZ)))
            if not np.all(np.isfinite(Z)):
                raise ShootingError("corrector diverged (non-finite iterate)")
            if self.distance(Z_pred, Z) > bound:
                raise ShootingError("corrector left the step's neighbourhood (diverging)")
            rate = size / prev if prev < math.inf else 1.0
            # converged: the update, or the a-posteriori error of a contracting iteration
            if size <= self.tol * scale or (rate < 0.5 and
                                            size * rate / (1 - rate) <= self.tol * scale):
                return Z, it
            if rate > 0.5:  # slow chord: refresh the matrix here (Newton)
                lu = None
            prev = size
        raise ShootingError(f"corrector did not converge in {self.max_iter} iterations")

    def point(self, Z: np.ndarray, t_ref: np.ndarray, s: float, it: int
              ) -> tuple[BranchPoint, np.ndarray]:
        """The branch point at a corrected Z (multipliers, tangent, extrema) and dR/dZ."""
        R, DG, flows = self.full(Z)
        res = float(np.max(np.abs(R)))
        if res > 1e3 * self.tol * (1.0 + float(np.max(np.abs(Z)))):
            raise ShootingError(f"corrected point has residual {res:.3g}")
        t = self.tangent(DG, t_ref)
        orbit = self.sh.orbit(Z[:-1], self.params(Z[-1]), flows, it, res)
        sign = float(np.linalg.slogdet(np.vstack([DG, (self.w * t)[None, :]]))[0])
        pt = BranchPoint(orbit=orbit, value=float(Z[-1]), s=s, tangent=t, det_sign=sign)
        if self.measure:
            pt.extrema = orbit_extrema(orbit)
        return pt, DG

    def z_of(self, pt: BranchPoint) -> np.ndarray:
        """The unknowns Z = (segments[, T], lambda) of a branch point."""
        return np.append(self.sh.pack(pt.orbit.segments, pt.orbit.period), pt.value)

    def distance(self, Za: np.ndarray, Zb: np.ndarray) -> float:
        """The weighted distance ||Zb - Za||_W (module notes)."""
        return math.sqrt(float(np.sum(self.w * (Zb - Za) ** 2)))

    def step(self, a: BranchPoint, Za: np.ndarray, ds: float, DG: np.ndarray | None):
        if self.sh.autonomous:
            self.sh.set_phase_reference(Za[:-1], self.params(Za[-1]))
        Zb, it = self.correct(Za + ds * a.tangent, a.tangent, DG, bound=max(abs(ds), 1e-6))
        b, DGb = self.point(Zb, a.tangent, a.s + ds, it)
        return b, Zb, DGb, it


def orbit_extrema(orbit: PeriodicOrbit) -> dict[str, np.ndarray]:
    """State and output extrema and means over one period (one DOPRI5 run, rtol 1e-9)."""
    r = orbit.trajectory(n_points=200, rtol=1e-9, atol=1e-11, max_steps=MAX_STEPS)
    if not r.success:
        raise ShootingError(f"the measuring run of the orbit failed: {r.message}")
    return {"y_min": r.y_min, "y_max": r.y_max, "out_min": r.out_min, "out_max": r.out_max,
            "out_mean": r.out_mean}


def _zvec(orbit: PeriodicOrbit, sh: Shooter, ip: int) -> np.ndarray:
    return np.append(sh.pack(orbit.segments, orbit.period), orbit.p[ip])


def _shooter_for(orbit: PeriodicOrbit, tangent: str | None, periods: int | None = None,
                 segments: int | None = None) -> Shooter:
    return Shooter(orbit.kernel, segments or orbit.segments.shape[0], orbit.autonomous,
                   periods=periods or orbit.periods, t0=orbit.t0,
                   tangent=tangent or orbit.tangent, dt=orbit.info.get("dt"))


def continue_orbit(orbit: PeriodicOrbit, param: str, *, bounds: tuple[float, float] = (
        -math.inf, math.inf), ds: float = 0.02, ds_min: float = 1e-5, ds_max: float = 0.2,
        max_points: int = 200, direction: int = 1, tol: float = 1e-9, max_iter: int = 10,
        locate: bool = True, locate_tol: float = 1e-7, measure: bool = True,
        tangent: str | None = None, through_grazing: bool = True,
        _start: tuple[np.ndarray, np.ndarray, Shooter] | None = None) -> Branch:
    """Continue a periodic orbit in the parameter ``param`` by pseudo-arclength.

    Parameters
    ----------
    orbit : PeriodicOrbit
        The starting orbit (from :func:`pipsym.dynamics.shooting.shoot`).
    param : str
        The continuation parameter (a PARAM_NAMES entry), e.g. "Omega_0".
    bounds : (float, float)
        Stop when the parameter leaves [lo, hi].
    ds, ds_min, ds_max : float
        Initial, smallest and largest arclength step (weighted norm, module notes).
    max_points : int
        Largest number of regular points.
    direction : {+1, -1}
        Start towards increasing (+1) or decreasing parameter.
    tol : float
        Corrector tolerance (max-norm update relative to 1 + |Z|).
    locate : bool
        Locate the detected special points (else they are only reported at the bracketing
        point).
    locate_tol : float
        Tolerance on the located test function.
    measure : bool
        Store state/output extrema over each orbit (one extra run per point).
    tangent : str, optional
        "variational" or "fd" (default: the orbit's).
    through_grazing : bool
        Continue past a located grazing onto the branch of orbits that cross the switching
        surface (:func:`pipsym.dynamics.special_points.cross_grazing`); False: stop there.

    Returns
    -------
    Branch
    """
    k = orbit.kernel
    ip = _check_continuation_args(k, param, direction, ds, ds_min, ds_max)
    sh = _shooter_for(orbit, tangent) if _start is None else _start[2]
    eng = _Continuer(sh, orbit.p, ip, tol, max_iter, measure)
    eng.locate_tol = locate_tol
    a, Z, DG = _first_point(eng, orbit, direction, _start)
    branch = Branch(param=param, points=[a], special=[], periods=sh.periods,
                    segments=sh.segments, autonomous=sh.autonomous)
    steps = _Stepping(ds, ds_min, ds_max, *(float(b) for b in bounds), max_points, locate,
                      through_grazing)
    branch.message = _march(eng, branch, a, Z, DG, steps)
    return branch


def _check_continuation_args(k: Any, param: str, direction: int, ds: float, ds_min: float,
                             ds_max: float) -> int:
    """The index of ``param``; errors name a bad argument and its allowed values."""
    if param not in k.param_names:
        raise KernelError(f"{k.name}: unknown continuation parameter {param!r}; known: "
                          f"{', '.join(k.param_names)}")
    if direction not in (1, -1):
        raise ValueError(f"direction = {direction!r}: allowed +1, -1")
    if not (0 < ds_min <= ds <= ds_max):
        raise ValueError(f"need 0 < ds_min <= ds <= ds_max, got {ds_min}, {ds}, {ds_max}")
    return k.param_names.index(param)


def _first_point(eng: _Continuer, orbit: PeriodicOrbit, direction: int,
                 start: tuple[np.ndarray, np.ndarray, Shooter] | None
                 ) -> tuple[BranchPoint, np.ndarray, np.ndarray]:
    """The branch's first point (its tangent along ``direction`` in the parameter), Z, dR/dZ."""
    if start is not None:
        Z, t_start, _ = start
        a, DG = eng.point(Z, t_start, 0.0, 0)
        return a, Z, DG
    sh = eng.sh
    Z = _zvec(orbit, sh, eng.ip)
    if sh.autonomous:
        sh.set_phase_reference(Z[:-1], orbit.p)
    t0 = np.zeros(sh.size + 1)
    t0[-1] = direction
    a, DG = eng.point(Z, t0, 0.0, orbit.iterations)
    return a, Z, DG


@dataclass
class _Stepping:
    """Step control and stopping rules of one continuation run (module notes)."""

    ds: float
    ds_min: float
    ds_max: float
    lo: float
    hi: float
    max_points: int
    locate: bool
    through_grazing: bool

    def adapt(self, iterations: int) -> None:
        """Grow the step after an easy corrector, shrink it after a hard one."""
        if iterations <= 4:
            self.ds = min(self.ds * 1.5, self.ds_max)
        elif iterations >= 7:
            self.ds = max(self.ds * 0.6, self.ds_min)


def _march(eng: _Continuer, branch: Branch, a: BranchPoint, Z: np.ndarray,
           DG: np.ndarray | None, st: _Stepping) -> str:
    """Predictor-corrector steps from a until a stopping rule; returns the stop message."""
    param = branch.param
    n_regular = 1
    while n_regular < st.max_points:
        try:
            b, Zb, DGb, it = eng.step(a, Z, st.ds, DG)
        except ShootingError as err:
            graze = _approach_grazing(eng, branch.points, Z, st.ds) if st.locate else None
            if graze is None:
                st.ds *= 0.5
                DG = None
                if st.ds < st.ds_min:
                    return (f"step size below ds_min = {st.ds_min:g} at {param} = "
                            f"{a.value:.6g} ({err})")
                continue
            pt, detail, which = graze
            _add_special(branch, pt, "grazing", detail)
            crossed = cross_grazing(eng, a, pt, which, st.ds) if st.through_grazing else None
            if crossed is None:
                return (f"grazing at {param} = {pt.value:.8g} ({detail}); beyond it the "
                        f"corrector fails ({err}) and no orbit across the switching surface "
                        "was found" + ("" if st.through_grazing else " (through_grazing off)"))
            b, Zb, DGb, it = crossed
        else:
            if st.locate:
                for sp_pt, kind, detail in _locate_all(eng, a, Z, b, st.ds):
                    _add_special(branch, sp_pt, kind, detail, at=b)
        branch.points.append(b)
        n_regular += 1
        a, Z, DG = b, Zb, DGb
        if not st.lo <= b.value <= st.hi:
            return f"{param} left the bounds [{st.lo:g}, {st.hi:g}] at {b.value:.6g}"
        st.adapt(it)
    return f"reached max_points = {st.max_points}"


def _add_special(branch: Branch, pt: BranchPoint | None, kind: str, detail: str,
                 at: BranchPoint | None = None) -> None:
    """Insert a located special point (or, when ``pt`` is None, flag the next point ``at``)."""
    if pt is not None:
        branch.points.append(pt)
    idx = len(branch.points) - (1 if pt is not None else 0)
    branch.special.append(SpecialPoint(kind, idx, (pt or at).value, detail))


def switch_period_doubling(branch: Branch, special: int | SpecialPoint, *,
                           ds: float = 0.02, **kw: Any) -> Branch:
    """Continue the period-doubled branch born at a located period doubling of ``branch``.

    Parameters
    ----------
    branch : Branch
    special : int or SpecialPoint
        The PD point (an index into ``branch.special`` or the record itself).
    ds : float
        First arclength step along the new branch (its sign picks the side).
    **kw
        Passed to :func:`continue_orbit` (bounds, max_points, ...).

    Returns
    -------
    Branch
        A branch of orbits with ``periods`` doubled (twice the segments).
    """
    sp = branch.special[special] if isinstance(special, int) else special
    if sp.kind != "PD" or sp.detail.startswith(("nonsmooth", "not located")):
        raise ValueError(f"special point {sp.kind!r} at {sp.value:g} is not a located smooth "
                         f"period doubling ({sp.detail})")
    pt = branch.points[sp.index]
    orb = pt.orbit
    mu, vec = np.linalg.eig(monodromy(orb.phis))
    j = int(np.argmin(np.abs(mu + 1.0)))
    w = np.real(vec[:, j])
    m, n = orb.segments.shape
    ws = np.empty((m, n))
    ws[0] = w
    for q in range(1, m):
        ws[q] = orb.phis[q - 1] @ ws[q - 1]
    Y2 = np.vstack([orb.segments, orb.segments + orb.shift])
    W2 = np.vstack([ws, -ws])
    sh = _shooter_for(orb, kw.pop("tangent", None), periods=2 * orb.periods, segments=2 * m)
    ip = orb.kernel.param_names.index(branch.param)
    Z = np.append(sh.pack(Y2, 2 * orb.period), orb.p[ip])
    t = np.append(sh.pack(W2, 0.0), 0.0)
    eng = _Continuer(sh, orb.p, ip, 1e-9, 10, False)
    t /= math.sqrt(float(np.sum(eng.w * t * t)))
    Z1 = Z + ds * t  # off the singular point; continue from the corrected orbit
    if sh.autonomous:
        sh.set_phase_reference(Z1[:-1], orb.p)
    Zc, _ = eng.correct(Z1, t, None)
    p = eng.params(Zc[-1])
    flows = sh.flows(Zc[:-1], p)
    first = sh.orbit(Zc[:-1], p, flows, 0, 0.0)
    direction = kw.pop("direction", 1)
    # continue from the corrected point along the tangent of the new branch
    _, DG, _ = eng.full(Zc)
    t_new = eng.tangent(DG, t)
    t_new = t_new if direction > 0 else -t_new
    return continue_orbit(first, branch.param, ds=abs(ds), _start=(Zc, t_new, sh), **kw)
