"""Periodic orbits by (multiple) shooting with Newton's method.

Unknowns and conditions
-----------------------
The period is cut into m segments of length h = T / m starting at t_k = t0 + k h, with
unknown segment states y_0 ... y_{m-1} (n each). With phi_k(y) the flow over segment k,

    r_k     = phi_k(y_k) - y_{k+1}            (k = 0 ... m-2, continuity)
    r_{m-1} = phi_{m-1}(y_{m-1}) - y_0 - s    (periodicity),

where ``s`` is the shift of the drive's angle states: a forced orbit of a kernel whose
METADATA["drive"] names the frequency parameter Omega has the period T = q 2 pi / Omega
(q = ``periods``: 1 for a synchronous orbit, 2 after a period doubling) and the listed angle
states (the PIP's psi) advance by q 2 pi per period, so s has q 2 pi in their rows. The Newton
matrix is block-cyclic: Phi_k on the block diagonal, -I on the block super-diagonal and -I in
the bottom-left corner. Its size is m n, small enough for a dense LU (m = 16, n = 12: 192).

An *autonomous* orbit (no drive, or ``autonomous=True``) has the period T as one more unknown
and one more condition, the Poincare phase condition f(y_ref) . (y_0 - y_ref) = 0 (y_0 lies
on the hyperplane through a reference point y_ref, normal to the flow there; y_ref is the
initial guess, or the previous orbit in a continuation). The extra column is
d r_k / dT = f(t_{k+1}, phi_k(y_k)) / m.

Monodromy and multipliers
-------------------------
The monodromy is the ordered product M = Phi_{m-1} ... Phi_1 Phi_0 of the segment transition
matrices at the solution. Multiple shooting shortens the segments over which errors grow
(an unstable multiplier of 1e6 makes single shooting ill-conditioned); the multipliers do not
depend on m (tested for m = 1, 2, 4, 8, 16).

Newton's method with a backtracking line search on |r| (at most 6 halvings). Converged when the
scaled residual and the last update are both below ``tol``; the transition matrices of the last
Jacobian evaluation are then within |update| of those at the solution (used for the
multipliers without another evaluation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from pipsym.dynamics.floquet import Floquet, floquet
from pipsym.dynamics.flow import MAX_STEPS, FlowMap, event_extrema, flow_map
from pipsym.integrate import integrate
from pipsym.kernels import Kernel, KernelError, load
from pipsym.plugins import family_of, kernel_metadata

__all__ = ["PeriodicOrbit", "ShootingError", "Shooter", "drive_of", "kernel_params", "shoot"]


class ShootingError(RuntimeError):
    """Newton's method did not find a periodic orbit (the message says why)."""


def drive_of(kernel: Any) -> dict | None:
    """The kernel's METADATA["drive"] ({"frequency": name, "angle_states": [names]}) or None."""
    drive = kernel_metadata(load(kernel))["drive"]
    return dict(drive) if drive else None


def kernel_params(kernel: Any, params: Any) -> np.ndarray:
    """The validated parameter vector: the kernel family's ``build_params`` (a full vector,
    or a mapping by name over METADATA["default_params"]; errors name the parameter and its
    allowed range)."""
    k = load(kernel)
    return family_of(k).build_params(k, params)


@dataclass
class PeriodicOrbit:
    """A periodic orbit found by shooting.

    Attributes
    ----------
    kernel : Kernel
    p : ndarray
        Parameters (PARAM_NAMES order).
    t0 : float
        Start time of the first segment (forced orbits; 0 for autonomous ones).
    period : float
        The period T.
    periods : int
        Forced orbits: T = periods * 2 pi / Omega (1 synchronous, 2 period-doubled).
    autonomous : bool
    segments : ndarray (m, n)
        The segment start states y_0 ... y_{m-1}.
    phis : ndarray (m, n, n)
        The segment transition matrices.
    floquet : Floquet
        The multipliers of the monodromy.
    shift : ndarray (n,)
        y(t0 + T) - y(t0) (the drive's angle states advance by periods * 2 pi).
    event_min, event_max : ndarray (N_EVENTS,)
        Extrema of each switching function along the orbit.
    n_events : int
        Switches located along one period.
    iterations : int
        Newton iterations used.
    residual : float
        Max-norm of the final residual.
    """

    kernel: Kernel
    p: np.ndarray
    t0: float
    period: float
    periods: int
    autonomous: bool
    segments: np.ndarray
    phis: np.ndarray
    floquet: Floquet
    shift: np.ndarray
    event_min: np.ndarray
    event_max: np.ndarray
    n_events: int
    iterations: int
    residual: float
    tangent: str = "fd"
    info: dict = field(default_factory=dict)

    @property
    def y0(self) -> np.ndarray:
        """The state at t0 (the first segment's start)."""
        return self.segments[0]

    @property
    def monodromy(self) -> np.ndarray:
        """Phi_{m-1} ... Phi_0."""
        return monodromy(self.phis)

    @property
    def multipliers(self) -> np.ndarray:
        return self.floquet.multipliers

    @property
    def stable(self) -> bool:
        return self.floquet.stable

    def trajectory(self, n_points: int = 400, n_periods: float = 1.0, **kw: Any):
        """Integrate the orbit (DOPRI5, tight tolerances) and return the RawResult."""
        opts = dict(method="dopri5", rtol=1e-10, atol=1e-12,
                    dt_out=self.period * n_periods / n_points)
        opts.update(kw)
        return integrate(self.kernel.module, self.y0, self.p,
                         (self.t0, self.t0 + n_periods * self.period), **opts)


def monodromy(phis: np.ndarray) -> np.ndarray:
    """The ordered product Phi_{m-1} ... Phi_0 of segment transition matrices."""
    M = np.eye(phis.shape[1])
    for P in phis:
        M = P @ M
    return M


@dataclass
class Shooter:
    """The multiple-shooting system of one kernel (residual, Jacobian, flows).

    Unknown vector X = (y_0, ..., y_{m-1}[, T]) with T present for autonomous orbits. The
    parameter vector is an argument of every method, so that continuation can differentiate
    with respect to any parameter.
    """

    kernel: Kernel
    segments: int
    autonomous: bool
    periods: int = 1
    t0: float = 0.0
    tangent: str = "auto"
    method: str = "dopri5"
    rtol: float = 1e-10
    atol: float = 1e-12
    dt: float | None = None  # a fixed step of the flows (None: adaptive)
    y_ref: np.ndarray | None = None
    f_ref: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = self.kernel.n_states
        self.shift = np.zeros(n)
        self._freq = -1
        if not self.autonomous:
            drive = drive_of(self.kernel)
            if drive is None:
                raise ShootingError(f"{self.kernel.name} has no METADATA['drive']: give the "
                                    "period guess of an autonomous orbit (autonomous=True)")
            names = self.kernel.param_names
            if drive["frequency"] not in names:
                raise KernelError(f"{self.kernel.name}: drive frequency "
                                  f"{drive['frequency']!r} is not a parameter")
            self._freq = names.index(drive["frequency"])
            for a in drive.get("angle_states", []):
                self.shift[self.kernel.state_names.index(a)] = 2 * math.pi * self.periods

    @property
    def size(self) -> int:
        return self.segments * self.kernel.n_states + (1 if self.autonomous else 0)

    def period(self, X: np.ndarray, p: np.ndarray) -> float:
        if self.autonomous:
            return float(X[-1])
        w = float(p[self._freq])
        if not (math.isfinite(w) and w > 0):
            name = self.kernel.param_names[self._freq]
            raise ShootingError(f"drive frequency {name} = {w!r} must be > 0")
        return self.periods * 2 * math.pi / w

    def split(self, X: np.ndarray) -> np.ndarray:
        n = self.kernel.n_states
        return X[:self.segments * n].reshape(self.segments, n)

    def pack(self, Y: np.ndarray, T: float) -> np.ndarray:
        X = np.asarray(Y, dtype=float).reshape(-1)
        return np.append(X, T) if self.autonomous else X.copy()

    def _seg_dt(self, h: float) -> float | None:
        if self.dt is None:
            return None
        return h / max(math.ceil(h / self.dt - 1e-9), 1)

    def check_drive_phase(self, y: np.ndarray, p: np.ndarray) -> None:
        """Refuse a start state whose drive angles disagree with the start time t0.

        The forced vector field is invariant under (t, psi) -> (t + T, psi + 2 pi) jointly, not
        under psi -> psi + 2 pi alone: the drive angle psi enters through its deviation from the
        drive phase Omega t (for the PIP the torsional twist psi - Omega_0 tau). A state taken
        at the end of a run of k periods and passed with t0 = 0 has psi off by 2 pi k; it is
        another (hugely twisted) state, and Newton either fails or finds the orbit only after a
        long excursion. So the deviation must lie in [-pi, pi]; the error names the angle, t0
        and the consistent value (psi reduced by whole turns).
        """
        names = self.kernel.state_names
        w = float(p[self._freq])
        for i in np.flatnonzero(self.shift):
            dev = float(y[i]) - w * self.t0
            if abs(dev) > math.pi:
                turns = round(dev / (2 * math.pi))
                raise ValueError(
                    f"{names[i]} = {y[i]:.6g} at t0 = {self.t0:.6g} is {dev:.6g} away from the "
                    f"drive phase {self.kernel.param_names[self._freq]} * t0 = {w * self.t0:.6g}"
                    f" (allowed: within pi); expected {names[i]} = "
                    f"{y[i] - 2 * math.pi * turns:.6g} ({names[i]} less {turns} turns), or "
                    f"t0 = {self.t0 + 2 * math.pi * turns / w:.6g}")

    def set_phase_reference(self, X: np.ndarray, p: np.ndarray) -> None:
        y = self.split(X)[0].copy()
        self.y_ref = y
        self.f_ref = self.kernel.eval_rhs(self.t0, y, p)

    def flows(self, X: np.ndarray, p: np.ndarray, jacobian: bool = True) -> list[FlowMap]:
        """The flow over each segment (with transition matrices if ``jacobian``)."""
        T = self.period(X, p)
        h = T / self.segments
        out = []
        for k, y in enumerate(self.split(X)):
            tk = self.t0 + k * h
            if jacobian:
                fm = flow_map(self.kernel, y, p, tk, h, method=self.method, rtol=self.rtol,
                              atol=self.atol, dt=self._seg_dt(h), tangent=self.tangent)
            else:
                fm = _flow_only(self.kernel, y, p, tk, h, self._seg_dt(h), self.rtol,
                                self.atol)
            if fm.status < 0 or not np.all(np.isfinite(fm.y)) or (
                    jacobian and not np.all(np.isfinite(fm.phi))):
                raise ShootingError(f"the flow over segment {k} failed: {fm.message}")
            out.append(fm)
        return out

    def residual(self, X: np.ndarray, p: np.ndarray, flows: list[FlowMap] | None = None
                 ) -> np.ndarray:
        """The continuity, periodicity (and phase) conditions."""
        flows = self.flows(X, p, jacobian=False) if flows is None else flows
        Y = self.split(X)
        m = self.segments
        R = np.empty(self.size)
        n = self.kernel.n_states
        for k in range(m):
            nxt = Y[k + 1] if k < m - 1 else Y[0] + self.shift
            R[k * n:(k + 1) * n] = flows[k].y - nxt
        if self.autonomous:
            R[-1] = float(self.f_ref @ (Y[0] - self.y_ref))
        return R

    def jacobian(self, X: np.ndarray, p: np.ndarray, flows: list[FlowMap]) -> np.ndarray:
        """dR/dX from the segment transition matrices (block-cyclic, module notes)."""
        m = self.segments
        n = self.kernel.n_states
        J = np.zeros((self.size, self.size))
        eye = np.eye(n)
        T = self.period(X, p)
        for k in range(m):
            rows = slice(k * n, (k + 1) * n)
            J[rows, k * n:(k + 1) * n] = flows[k].phi
            j = (k + 1) % m
            J[rows, j * n:(j + 1) * n] -= eye
            if self.autonomous:
                t_end = self.t0 + (k + 1) * T / m
                J[rows, -1] = self.kernel.eval_rhs(t_end, flows[k].y, p) / m
        if self.autonomous:
            J[-1, :n] = self.f_ref
        return J

    def orbit(self, X: np.ndarray, p: np.ndarray, flows: list[FlowMap], iterations: int,
              residual: float) -> PeriodicOrbit:
        """The PeriodicOrbit at X (with its multipliers) from the flows evaluated there."""
        phis = np.array([f.phi for f in flows])
        Y = self.split(X)
        f0 = self.kernel.eval_rhs(self.t0, Y[0], p) if self.autonomous else None
        fl = floquet(monodromy(phis), autonomous=self.autonomous, f0=f0)
        gmin, gmax = self.event_extrema(X, p)
        return PeriodicOrbit(
            kernel=self.kernel, p=p.copy(), t0=self.t0, period=self.period(X, p),
            periods=self.periods, autonomous=self.autonomous, segments=Y.copy(), phis=phis,
            floquet=fl, shift=self.shift.copy(), event_min=gmin, event_max=gmax,
            n_events=int(sum(f.n_events for f in flows)), iterations=iterations,
            residual=residual, tangent=flows[0].tangent, info={"dt": self.dt})

    def event_extrema(self, X: np.ndarray, p: np.ndarray, samples: int = 2000
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Minimum and maximum of each switching function along the orbit (grazing monitors).

        Each segment is integrated from its own start (DOPRI5 at ``rtol``) and sampled on a
        uniform grid of ``samples / m`` points by dense output; the sample extrema are refined
        by parabolas (:func:`pipsym.dynamics.flow.event_extrema`), so the error is
        O((T / samples)^3).
        """
        m_ev = len(self.kernel.event_names)
        if m_ev == 0:
            return np.empty(0), np.empty(0)
        T = self.period(X, p)
        h = T / self.segments
        per = max(samples // self.segments, 16)
        lo, hi = np.full(m_ev, np.inf), np.full(m_ev, -np.inf)
        for k, y in enumerate(self.split(X)):
            tk = self.t0 + k * h
            r = integrate(self.kernel.module, y, p, (tk, tk + h), method="dopri5",
                          rtol=self.rtol, atol=self.atol, dt_out=h / per, outputs=False,
                          max_steps=MAX_STEPS)
            gmin, gmax = event_extrema(self.kernel, r.t, r.y, p)
            lo, hi = np.minimum(lo, gmin), np.maximum(hi, gmax)
        return lo, hi

    def newton(self, X: np.ndarray, p: np.ndarray, *, tol: float = 1e-9, max_iter: int = 25
               ) -> tuple[np.ndarray, list[FlowMap], int, float]:
        """Newton's method with backtracking; returns (X, flows at X, iterations, |R|)."""
        X = np.asarray(X, dtype=float).copy()
        flows = self.flows(X, p)
        R = self.residual(X, p, flows)
        for it in range(1, max_iter + 1):
            J = self.jacobian(X, p, flows)
            try:
                dX = np.linalg.solve(J, -R)
            except np.linalg.LinAlgError:
                raise ShootingError("singular shooting matrix (a fold, a branch point or a "
                                    "multiplier at 1)") from None
            lam, r0 = 1.0, _norm(R)
            for _ in range(7):
                Xn = X + lam * dX
                try:
                    Rn = self.residual(Xn, p)
                except ShootingError:
                    Rn = np.full_like(R, np.inf)
                if _norm(Rn) < r0 or _norm(Rn) <= tol:
                    break
                lam *= 0.5
            X = Xn
            step = lam * _norm(dX) / (1.0 + _norm(X))
            flows = self.flows(X, p)
            R = self.residual(X, p, flows)
            if _norm(R) <= tol * (1.0 + _norm(X)) and step <= math.sqrt(tol):
                return X, flows, it, _norm(R)
        raise ShootingError(f"Newton did not converge in {max_iter} iterations: residual "
                            f"{_norm(R):.3g} (tol {tol:g})")


def _norm(v: np.ndarray) -> float:
    return float(np.max(np.abs(v))) if v.size else 0.0


def _flow_only(k: Kernel, y: np.ndarray, p: np.ndarray, t0: float, T: float,
               dt: float | None, rtol: float, atol: float) -> FlowMap:
    """The final state only (no transition matrix): one integration."""
    fixed = dict(adaptive=False, dt=dt) if dt is not None else dict(rtol=rtol, atol=atol)
    r = integrate(k.module, y, p, (t0, t0 + T), method="dopri5", outputs=False, max_samples=0,
                  max_steps=MAX_STEPS, **fixed)
    m = len(k.event_names)
    return FlowMap(y=r.y_final.copy(), phi=np.full((k.n_states,) * 2, np.nan),
                   event_min=np.full(m, np.nan), event_max=np.full(m, np.nan),
                   n_events=int(r.n_located), status=0 if r.success else -1, message=r.message,
                   t=float(r.t_final))


def initial_segments(shooter: Shooter, y0: np.ndarray, p: np.ndarray, T: float) -> np.ndarray:
    """Segment start states from one forward run of the guess y0 (dense output)."""
    m = shooter.segments
    Y = np.empty((m, shooter.kernel.n_states))
    Y[0] = y0
    if m > 1:
        r = integrate(shooter.kernel.module, y0, p, (shooter.t0, shooter.t0 + T),
                      method="dopri5", rtol=shooter.rtol, atol=shooter.atol, dt_out=T / m,
                      outputs=False, raise_on_failure=True)
        Y[1:] = r.y[1:m]
    return Y


def shoot(kernel: Any, y0: Any, params: Any, *, period: float | None = None,
          autonomous: bool | None = None, periods: int = 1, segments: int = 1,
          t0: float = 0.0, tangent: str = "auto", method: str = "dopri5",
          rtol: float = 1e-10, atol: float = 1e-12, dt: float | None = None,
          tol: float = 1e-11, max_iter: int = 25) -> PeriodicOrbit:
    """Find a periodic orbit near ``y0`` by (multiple) shooting.

    Parameters
    ----------
    kernel : str, module or Kernel
    y0 : array_like (n,) or (m, n)
        A state on (or near) the orbit at t0, or the m segment start states.
    params : array_like or mapping
        Parameters (see :func:`kernel_params`).
    period : float, optional
        The period guess of an autonomous orbit (required then).
    autonomous : bool, optional
        Default: True when the kernel declares no drive (METADATA["drive"] is None).
    periods : int
        Forced orbits: the number of drive periods in one orbit period (2 for a
        period-doubled orbit).
    segments : int
        Number of shooting segments m (>= 1).
    t0 : float
        Start time of the first segment (forced orbits: the drive phase).
    tangent : {"auto", "variational", "fd"}
        How transition matrices are computed (:func:`pipsym.dynamics.flow.flow_map`).
    method, rtol, atol, dt
        Integration options of the flows.
    tol : float
        Newton tolerance on the max-norm residual (relative to 1 + |X|).
    max_iter : int
        Newton iterations.

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    ShootingError
        When Newton does not converge or a flow fails (blow-up), naming the residual.
    ValueError
        For a bad argument (naming it and its allowed range).
    """
    k = load(kernel)
    p = kernel_params(k, params)
    if autonomous is None:
        autonomous = drive_of(k) is None
    if not (isinstance(segments, int | np.integer) and segments >= 1):
        raise ValueError(f"segments = {segments!r}: must be an integer >= 1")
    if not (isinstance(periods, int | np.integer) and periods >= 1):
        raise ValueError(f"periods = {periods!r}: must be an integer >= 1")
    sh = Shooter(k, int(segments), bool(autonomous), periods=int(periods),
                 t0=0.0 if autonomous else float(t0), tangent=tangent, method=method,
                 rtol=rtol, atol=atol, dt=dt)
    if autonomous:
        if period is None or not (math.isfinite(period) and period > 0):
            raise ValueError(f"period = {period!r}: an autonomous orbit needs a period guess > 0")
        T = float(period)
    else:
        T = sh.period(np.zeros(sh.size), p)
    y0a = np.asarray(y0, dtype=float)
    if y0a.ndim == 2:
        if y0a.shape != (sh.segments, k.n_states):
            raise ValueError(f"y0 of shape {y0a.shape}: need ({sh.segments}, {k.n_states})")
        Y = y0a.copy()
    else:
        Y = initial_segments(sh, k.check_state(y0a), p, T)
    if not autonomous:
        sh.check_drive_phase(Y[0], p)
    X = sh.pack(Y, T)
    if autonomous:
        sh.set_phase_reference(X, p)
    X, flows, it, res = sh.newton(X, p, tol=tol, max_iter=max_iter)
    return sh.orbit(X, p, flows, it, res)


def with_params(orbit: PeriodicOrbit, p: np.ndarray) -> PeriodicOrbit:
    """A copy of ``orbit`` with another parameter vector (no recomputation)."""
    return replace(orbit, p=np.asarray(p, dtype=float).copy())
