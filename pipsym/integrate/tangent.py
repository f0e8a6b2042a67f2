"""Variational (tangent) integration through switches: transition matrices and Lyapunov sums.

The state is integrated by the plain driver's own compiled step (driver.py: trial, event
location, error control on the state only, the nudge across a located switch) and, alongside,
k tangent vectors Phi (n x k) under Phi' = J(t, y) Phi with the kernel's ``jac``.

*The exact derivative of the discrete step.* An explicit Runge-Kutta step
y_new = y + h sum_i b_i f(t + c_i h, Y_i), Y_i = y + h sum_j a_ij f(Y_j), has the derivative

    Z_i = Phi + h sum_{j<i} a_ij KP_j,   KP_i = J(t + c_i h, Y_i) Z_i,
    Phi_new = Phi + h sum_i b_i KP_i,

the method's own stages applied to Phi at the step's own stage states Y_i (rebuilt from the
stage derivatives, bit-identical to the ones the trial used). This is what
:func:`~pipsym.integrate.tangent_step.tangent_trial` computes: the tangent map is the derivative
of the computed map, not of the exact flow, so it is exact to rounding whatever the step
(lyapynov instead freezes J over an RK4 step: first order only). The step size is treated as
fixed (the error controller's dependence on y is not differentiated: it changes h, not the
map's derivative at fixed h). The Jacobian at the step end, J(t + h, y_new), is the next step's
first-stage Jacobian, so a step costs s Jacobians.

*Error control.* With an adaptive method the tangent vectors are part of the error norm
(``error_control=True``, the default), as the sensitivities are in CVODES with ``errconS`` and
the tangent vectors in jitcode_lyap (which integrates them as part of its system). Their error
estimate h sum_j (b_j - b_hat_j) KP_j (the FSAL stage KP_s = J(t + h, y_new) Phi_new included)
is measured per entry against atol_r |Phi_c| + rtol max(|Phi_rc|, |Phi_new,rc|), each column
against its own length at the step start (the vectors are unit after each renormalization),
and the step is accepted on the larger of the state's and this RMS norm (the max of CVODES, so
the state keeps its own accuracy). DOP853 (the extended packed layout, dop853.py) runs the same
way: the tangent vectors take its 12 stages (the extra dense-output stages are skipped: a
tangent run has no dense output, and switches are located on the cubic Hermite interpolant of
the trial, then stepped to exactly), and their error estimate is its mixed err5/err3
combination per entry (:func:`~pipsym.integrate.dop853.mixed_error`), as the state's.
Without the tangent vectors in the error control the step grows once the state has converged
while the tangent vectors still evolve: on an orbit that settles on a stable equilibrium
(Lorenz at rho = 10) DOPRI5 gives exponents near 0 instead of the eigenvalues' real parts, and
in the PIP's stiff stick band (a rate ~ -2000) the discrete contraction of the stiff direction,
R(h lambda) at a stability-limited step, is not e^{h lambda}, so the full spectrum misses the
trace identity by ~2e-3. Fixed-step RK4 has no error estimate: its step must resolve the
tangent dynamics itself (for the PIP in the stick band dt <= 2.5e-4; the paper's 2e-3 is far
off, see docs/stability.md), which the stability guard checks ("Fixed steps" below).

*Switches: the saltation matrix.* A located switch leaves the state on the old side within
~1e-13 (in time) of the surface g(t, y) = 0; the nudge (an Euler step of length d ~ 1e-13)
crosses it, with tangent I + d J. The right-hand side then jumps from f- (old branch, at the
event point) to f+ (new branch, after the nudge), and the tangent vectors jump by

    S = I + (f+ - f-) grad_g^T / (grad_g . f- + dg/dt)

(Aizerman & Gantmakher 1958; Leine & Nijmeijer 2004, Sec. 3.5), grad_g and dg/dt from the
kernel's ``events_jac``/``events_dt`` at the event point. Where only J jumps (a switch of a
continuous vector field, e.g. the edge of a stick band) f+ = f- and S = I; the switch is still
located, so J changes at the right time. det S = (grad_g . f+ + dg/dt) / (grad_g . f- + dg/dt)
(matrix determinant lemma); sum log|det S| is accumulated for the trace identity below. A
switch with grad_g . f- + dg/dt = 0 is a grazing: S is undefined there; it is counted
(``n_grazing``) and not applied.

*Benettin / QR.* Every ``renorm_dt`` (at the first step end past each multiple, so the
intervals tau_i are close to ``renorm_dt``) Phi is re-orthonormalized by modified Gram-Schmidt,
applied twice ("twice is enough": orthogonal to rounding even for ill-conditioned Phi), and
log|R_jj| is accumulated and stored per interval; lambda_j = sum_i log|R_jj,i| / sum_i tau_i.
Between renormalizations Phi's condition number grows like exp((lambda_1 - lambda_k) tau);
where that reaches 1 / eps the QR loses the small exponents to rounding (in the PIP's stick band
e^{2000 tau}: at tau = 0.05 the full spectrum's sum came out 70 % short). For the full spectrum
(k = n) an extra QR is therefore done at any step end where the orthogonality defect
sum_c log|Phi_c| - log|det Phi| exceeds :data:`~pipsym.integrate.tangent_loop.DEFECT_MAX`
(log|det Phi| is known without a factorization: the trace identity below); its log R_jj are
added to the current interval's, so the record keeps one entry per ``renorm_dt``. For k < n the
leading directions do not see the stiff ones, and ``renorm_dt`` must keep
exp((lambda_1 - lambda_k) tau) small.

*Trace identity.* The sum of all n exponents equals the time average of tr J plus
sum log|det S| / T. The integral of tr J is accumulated with the step's own quadrature
h sum_i b_i tr J(Y_i) (plus d tr J over each nudge), which is what log det of the discrete
tangent map approximates to the method's order. Each recorded QR also records its interval's
contraction, int tr J + sum log|det S| over the interval (``TangentResult.contraction``):
:func:`pipsym.dynamics.lyapunov.lyapunov` takes the last exponent of a full spectrum from it.

*Fixed steps: the stability guard and the trace identity.* A fixed step has no error estimate:
it must keep h lambda inside the method's stability region for every eigenvalue of J along the
orbit, or the discrete tangent map amplifies modes the flow damps (the PIP's stick mode during
impacts in region II reaches lambda ~ -7e4: over 200 time units RK4 at dt = 2.5e-4 gives
lambda_1 = 2.6 where DOPRI5 gives 0.39, docs/stability.md). The guard
(:mod:`~pipsym.integrate.tangent_stability`: the region from the tableau's stability polynomial,
a balanced Gershgorin bound every ``stability_every`` steps and after each located switch, the
eigenvalues only where the bound exceeds the region) records the worst h |lambda| / r(arg
lambda) (``stability_ratio``), where, and for which eigenvalue. For k = n with renormalization
the trace identity is a second, global check: ``trace_gap``, the miss per unit time of sum log
R_jj against int tr J + sum log|det S|, is the discrete map's error of the volume contraction;
beyond :data:`TRACE_GAP_MAX` of it (1 %: measured, RK4 at dt = 2.5e-4 misses by 0.4 % in Fig.
10's stick band, where its first six exponents are within 1e-4 of DOPRI5's, by 38 % in region
II; DOPRI5 by 1e-8 - 1e-9) the run says its tangent map is not the flow's. Either finding is a
:class:`TangentStabilityWarning` (``stability="warn"``, the default), a
:class:`TangentStabilityError` (``"raise"``), or only the fields and the message (``"ignore"``).
A warning, not an error, by default: the guard judges the linearization at sampled points, and
an excursion of a few steps outside the region can cost an exponent less than its statistical
error (the trace gap says how much it cost the sum), while the state and the rest of the result
stay useful; the message names dt, the eigenvalue, the time, the amplification |R(h lambda)| per
step and the largest stable dt there, and ``pipsym lyapunov`` prints it. Code that must not use
such exponents passes ``stability="raise"``.

*Step budget.* A tangent run stops after :data:`MAX_STEPS` steps (``max_steps``) with status -1
and a message naming the budget, rather than crawling: e.g. an attractor on a switching
surface, whose event would be located again and again (the event locator drops side changes at
round-off level, so Lorenz at rho = 10 with its section event runs normally).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .api import (
    _check_inputs,
    _config,
    _event_mode,
    _initial_step,
    _kernel_functions,
    _method,
    _poincare,
    _step_control,
)
from .config import FAIL_MAX_STEPS, STATE
from .raw import _status_message
from .tableaus import METHODS, RosenbrockMethod
from .tangent_loop import TCONFIG, TSTATE, tangent_driver
from .tangent_stability import stability_rows
from .validate import count, event_gradients, kernel_jvp, kernel_module, kernel_rhs_jvp, pos_float

__all__ = ["MAX_STEPS", "STABILITY_EVERY", "TRACE_GAP_MAX", "TangentResult",
           "TangentStabilityError", "TangentStabilityWarning", "flow_map", "tangent"]


# ----------------------------------------------------------------------------------------------
# Python API
# ----------------------------------------------------------------------------------------------


@dataclass
class TangentResult:
    """The result of a tangent run.

    Attributes
    ----------
    y : ndarray (n,)
        Final state.
    phi : ndarray (n, k)
        Final tangent vectors: without renormalization the transition matrix d y(t) / d y0
        (times ``phi0``), saltation included; with it, the orthonormalized vectors.
    t, t0 : float
        Final and initial time.
    log_sum : ndarray (k,)
        sum over renormalizations of log R_jj (exponents: ``log_sum / (t - t0)``).
    log_r, tau : ndarray (n_renorm, k), (n_renorm,)
        Per renormalization interval: log R_jj and the interval length.
    contraction : ndarray (n_renorm,)
        Per renormalization interval: its volume contraction, int tr J + sum log|det S| over
        it (the trace identity's side; the sum of the interval's log R_jj for k = n
        approximates it to the discrete tangent map's error).
    trace_integral, log_det_saltation : float
        Integral of tr J along the orbit; sum of log|det S| over the switches.
    n_saltations, n_grazing : int
        Saltation matrices applied; switches skipped as grazing (zero transversality).
    event_min, event_max : ndarray (N_EVENTS,)
        Minimum and maximum of each switching function over the step ends and event points
        (a sign change of either along a family of orbits marks a grazing).
    n_events, n_steps, n_rhs, n_jac : int
        Switches located, accepted steps, rhs and jac evaluations.
    status : int
        0 reached the end, 1 terminal event, -1 failed.
    message : str
    stability_ratio : float
        Fixed-step runs (the stability guard, :mod:`pipsym.integrate.tangent_stability`): the
        largest h |lambda| / r(arg lambda) over the checks, lambda the eigenvalues of J with
        Re lambda <= 0 and r the method's stability boundary along their ray (an upper bound
        where the Gershgorin bound sufficed). <= 1: stable at every check; > 1: the discrete
        tangent map amplifies a mode the flow damps, and the exponents are not the flow's.
        NaN for adaptive runs (error-controlled) and with the guard off.
    stability_t : float
        Where: the time of the worst exact check (NaN if none was needed).
    stability_eigenvalue : complex
        The eigenvalue of J there (upper half plane).
    n_stability_checks, n_unstable : int
        Checks made; checks with a ratio > 1.
    trace_gap : float
        k = n with ``renorm_dt``: (sum of log R_jj - log|det phi0| - int tr J - sum log|det
        S|) / (t - t0), the discrete tangent map's miss of the trace identity per unit time
        (module docstring); NaN for k < n or without renormalization.
    """

    y: np.ndarray
    phi: np.ndarray
    t: float
    t0: float
    log_sum: np.ndarray
    log_r: np.ndarray
    tau: np.ndarray
    contraction: np.ndarray
    trace_integral: float
    log_det_saltation: float
    n_saltations: int
    n_grazing: int
    event_min: np.ndarray
    event_max: np.ndarray
    n_events: int
    n_steps: int
    n_rhs: int
    n_jac: int
    status: int
    message: str
    info: dict = field(default_factory=dict)
    stability_ratio: float = math.nan
    stability_t: float = math.nan
    stability_eigenvalue: complex = complex(math.nan, math.nan)
    n_stability_checks: int = 0
    n_unstable: int = 0
    trace_gap: float = math.nan

    @property
    def exponents(self) -> np.ndarray:
        """log_sum / (t - t0): the finite-time Lyapunov exponents of the run."""
        return self.log_sum / (self.t - self.t0)


def _explicit_methods() -> list[str]:
    """The registry's explicit Runge-Kutta methods (the ones a tangent run can take)."""
    return [name for name, m in METHODS.items() if not isinstance(m, RosenbrockMethod)]


def _initial_vectors(phi0: Any, n_vectors: Any, n: int) -> np.ndarray:
    """The initial tangent vectors (n, k): ``phi0``, or k columns of the identity."""
    if phi0 is None:
        k = n if n_vectors is None else count("n_vectors", n_vectors)
        if not 1 <= k <= n:
            raise ValueError(f"n_vectors = {n_vectors!r} is out of range: allowed 1..{n}")
        return np.ascontiguousarray(np.eye(n)[:, :k])
    phi = np.array(phi0, dtype=np.float64, order="C")
    if phi.ndim != 2 or phi.shape[0] != n or not 1 <= phi.shape[1] <= n:
        raise ValueError(f"phi0 must have shape ({n}, k), 1 <= k <= {n}; got {phi.shape}")
    return phi


#: The default step budget of a tangent run (``max_steps``): a run that needs more is stopped
#: with a message naming it instead of crawling (e.g. an attractor on a switching surface).
MAX_STEPS = 10_000_000

#: Fixed-step runs: the stability guard checks J every this many accepted steps (and after every
#: located switch): the PIP's unstable episodes in region II last 5-30 RK4 steps of 2.5e-4.
STABILITY_EVERY = 4
#: k = n: the trace identity may miss by this fraction of max(|int tr J + sum log|det S||, T)
#: before the run says that its discrete tangent map is not the flow's (module docstring).
TRACE_GAP_MAX = 1e-2


class TangentStabilityWarning(RuntimeWarning):
    """A fixed-step tangent run left its method's stability region, or a run's tangent map
    missed the trace identity: its exponents are the discrete map's, not the flow's."""


class TangentStabilityError(ValueError):
    """:class:`TangentStabilityWarning` as an error (``stability="raise"``)."""


def tangent(kernel: Any, y0: Any, p: Any, t_span: tuple[float, float], *,
            method: str = "dopri5", dt: float | None = None, rtol: float = 1e-8,
            atol: float = 1e-10, phi0: Any = None, n_vectors: int | None = None,
            renorm_dt: float | None = None, saltation: bool = True, events: Any = True,
            error_control: bool = True, max_renorm: int | None = None,
            max_steps: int | None = MAX_STEPS, runaway: float = 1e12,
            stability: str = "warn", stability_every: int = STABILITY_EVERY) -> TangentResult:
    """Integrate the state and k tangent vectors from ``t_span[0]`` to ``t_span[1]``.

    Parameters
    ----------
    kernel, y0, p, t_span, method, dt, rtol, atol
        As :func:`pipsym.integrate.integrate` (explicit methods only).
    phi0 : array_like (n, k), optional
        Initial tangent vectors (default: the first ``n_vectors`` columns of the identity).
    n_vectors : int, optional
        k (1..n; default n) when ``phi0`` is not given.
    renorm_dt : float, optional
        Re-orthonormalize (Benettin/QR) every ``renorm_dt`` time units; None: never (the
        transition matrix).
    saltation : bool
        Apply the saltation matrix at located switches (module docstring).
    events : True, False or "detect"
        Event handling of the state (default: locate switches, needed for saltation).
    error_control : bool
        Adaptive methods: the step size controls the tangent vectors' error as well as the
        state's (module docstring, "Error control"); False: the state's only.
    max_renorm : int, optional
        Capacity of the per-interval record (default: all intervals).
    max_steps : int or None
        Step budget (default :data:`MAX_STEPS`; None: unlimited). A run that reaches it stops
        with ``status`` -1 and a message naming it.
    stability : {"warn", "raise", "ignore"}
        What a fixed-step run does when its stability guard fires or, for k = n, the trace
        identity misses by more than :data:`TRACE_GAP_MAX` (module docstring, "Fixed steps"):
        a :class:`TangentStabilityWarning` (default), a :class:`TangentStabilityError`, or
        only the result's fields (``stability_ratio``, ``trace_gap``) and message.
    stability_every : int
        The guard checks J every this many accepted fixed steps and after every located
        switch (0: off; adaptive runs are never checked).

    Returns
    -------
    TangentResult
    """
    mod = kernel_module(kernel)
    n = len(mod.STATE_NAMES)
    y0a, pa, t0, t1 = _check_inputs(mod, y0, p, t_span)
    meth = _method(method)
    fixed, step, rtol_f, atol_a = _step_control(meth, True, dt, None, rtol, atol, n)
    if dt is not None and meth.embedded:
        fixed, step = True, pos_float("dt", dt)
    if isinstance(meth, RosenbrockMethod):
        raise ValueError(f"method = {method!r}: tangent integration needs an explicit "
                         f"Runge-Kutta method ({', '.join(_explicit_methods())})")
    T = meth.packed()
    event_names = tuple(getattr(mod, "EVENT_NAMES", ()))
    evmode, term = _event_mode(events, meth, (), event_names)
    phi = _initial_vectors(phi0, n_vectors, n)
    k = phi.shape[1]
    rdt = 0.0 if renorm_dt is None else pos_float("renorm_dt", renorm_dt)
    n_int = int(math.ceil((t1 - t0) / rdt)) + 2 if rdt > 0 else 1
    cap = n_int if max_renorm is None else count("max_renorm", max_renorm)
    if 8 * cap * (k + 1) > 2**30:
        raise ValueError(f"renorm_dt = {renorm_dt} over t = {t0} .. {t1} gives {cap} intervals; "
                         "pass a larger renorm_dt or max_renorm=")
    (rhs, _, jac, events, _), _, _ = _kernel_functions(mod, meth, False)
    jvp, fused = kernel_jvp(mod)
    rhs_jvp, stages = kernel_rhs_jvp(mod)
    ej, ed = event_gradients(mod, saltation)
    if not fixed:
        step = _initial_step(mod.rhs, t0, y0a, pa, t1, math.inf, rtol_f, atol_a, meth.order)
    cfg_a = _config(meth, t0=t0, t_end=t1, rtol=rtol_f, t_obs=t1 + 1.0, fixed=fixed,
                    evmode=evmode, has_events=bool(event_names), dt_out=0.0, every=0,
                    outputs=False, poincare=_poincare(None, ()), h_max=math.inf, h_min=0.0,
                    runaway=runaway, event_tol=0.0, min_event_gap=1e-10, max_rapid_events=20,
                    max_steps=max_steps)
    cfg_a[0]["dt"] = step
    if stability not in ("warn", "raise", "ignore"):
        raise ValueError(f"stability = {stability!r}: allowed 'warn', 'raise', 'ignore'")
    tc, ts, SB, log_det0 = _tangent_records(
        meth, phi, rdt, saltation=saltation, error_control=error_control,
        fused=2 if fused and stages else fused,
        stability_every=count("stability_every", stability_every))
    st = np.zeros(1, dtype=STATE)
    yo = np.full((2, n), np.nan)
    lsum = np.zeros(k)
    logr = np.zeros((cap, k + 1))  # log R_jj per interval, and its volume contraction
    taus = np.zeros(cap)
    gext = np.array([np.full(len(event_names), np.inf), np.full(len(event_names), -np.inf)])
    tangent_driver()(rhs, jac, jvp, rhs_jvp, events, ej, ed, y0a, pa, T, cfg_a, atol_a, term,
                     tc, ts, st, yo, phi, lsum, logr, taus, gext, SB)
    r = _result(mod, st[0], ts[0], yo, phi, lsum, logr, taus, gext, t0, t1, int(
        cfg_a[0]["max_steps"]), float(cfg_a[0]["runaway"]),
        {"method": method, "dt": step if fixed else None, "rtol": rtol_f,
         "renorm_dt": renorm_dt, "saltation": saltation,
         "error_control": bool(error_control and not fixed)})
    _stability_report(r, ts[0], log_det0, SB, step if fixed else None, stability)
    return r


def _tangent_records(meth: Any, phi: np.ndarray, renorm_dt: float, *, saltation: bool,
                     error_control: bool, fused: int, stability_every: int
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The tangent run's configuration and counter records (``TCONFIG``, ``TSTATE``), the
    guard's stability table of ``meth`` and log|det phi0| (NaN unless k = n: the reference of
    the orthogonality defect, log|det Phi| = log|det phi0| + int tr J + sum log|det S|)."""
    tc = np.zeros(1, dtype=TCONFIG)
    tc[0]["renorm_dt"] = renorm_dt
    tc[0]["saltation"] = 1 if saltation else 0
    tc[0]["error_control"] = 1 if error_control else 0
    tc[0]["fused_jvp"] = fused
    SB = stability_rows(meth)
    tc[0]["stability_every"] = stability_every
    tc[0]["stability_radius"] = float(SB[1].min())
    ts = np.zeros(1, dtype=TSTATE)
    for name in ("stability_t", "stability_re", "stability_im", "t_first_unstable"):
        ts[0][name] = math.nan
    log_det0 = math.nan
    if phi.shape[0] == phi.shape[1]:
        log_det0 = float(np.linalg.slogdet(phi)[1])
        ts[0]["log_det_ref"] = -log_det0 if math.isfinite(log_det0) else 0.0
    return tc, ts, SB, log_det0


def _stability_report(r: TangentResult, ts: Any, log_det0: float, SB: np.ndarray,
                      dt: float | None, action: str) -> None:
    """The guard's and the trace identity's verdict into ``r`` (fields, message), then warn or
    raise as ``action`` says (module docstring, "Fixed steps")."""
    span = r.t - r.t0
    if r.phi.shape[0] == r.phi.shape[1] and len(r.tau) and span > 0:
        # renormalized runs only: log|det| of an unrenormalized transition matrix is lost to
        # rounding where its condition number nears 1 / eps (phi is orthonormal after the
        # last QR: its slogdet is 0 but for phi0's sign)
        ld = float(np.sum(r.log_sum) + np.linalg.slogdet(r.phi)[1] - log_det0)
        identity = r.trace_integral + r.log_det_saltation
        r.trace_gap = (ld - identity) / span
    notes = []
    meth = r.info["method"]
    if dt is not None and ts["n_stability_checks"] > 0:
        r.stability_ratio = float(ts["stability_ratio"])
        r.n_stability_checks = int(ts["n_stability_checks"])
        r.n_unstable = int(ts["n_unstable"])
        r.stability_t = float(ts["stability_t"])
        r.stability_eigenvalue = complex(ts["stability_re"], ts["stability_im"])
        if r.n_unstable:
            lam = r.stability_eigenvalue
            z = dt * lam
            amp = abs(np.polynomial.Polynomial(SB[0])(z))
            r_lam = dt * abs(lam) / r.stability_ratio
            notes.append(
                f"{meth} with dt = {dt:.4g} leaves the method's stability region in "
                f"{r.n_unstable} of {r.n_stability_checks} checks (first at t = "
                f"{float(ts['t_first_unstable']):.6g}): at t = {r.stability_t:.6g} the Jacobian "
                f"eigenvalue lambda = {lam.real:.4g}{lam.imag:+.4g}j has h |lambda| = "
                f"{dt * abs(lam):.4g}, {r.stability_ratio:.3g} times the stability boundary "
                f"{r_lam:.4g} along its ray, and each step multiplies its mode by |R(h "
                f"lambda)| = {amp:.3g} where the flow does by e^(h Re lambda) = "
                f"{math.exp(z.real):.3g}: the exponents are the discrete map's, not the "
                f"flow's; the largest stable dt there is about {dt / r.stability_ratio:.3g} "
                "(or use an adaptive method, e.g. method='dopri5')")
    if math.isfinite(r.trace_gap):
        scale = max(abs(r.trace_integral + r.log_det_saltation), span)
        if abs(r.trace_gap) * span > TRACE_GAP_MAX * scale:
            notes.append(
                f"the sum of the exponents misses the trace identity (<tr J> + sum log|det S| "
                f"/ T = {(r.trace_integral + r.log_det_saltation) / span:.6g}) by "
                f"{r.trace_gap:+.3g} per unit time, more than {TRACE_GAP_MAX:g} of it: the "
                "discrete tangent map is not the flow's (" + (
                    f"dt = {dt:.4g} does not resolve the fastest mode" if dt is not None else
                    f"rtol = {r.info['rtol']:g} is too loose, or error_control=False") + ")")
    if not notes:
        return
    text = "tangent run: " + "; ".join(notes)
    r.message += "; " + text if r.message else text
    if action == "raise":
        raise TangentStabilityError(text)
    if action == "warn":
        warnings.warn(text, TangentStabilityWarning, stacklevel=3)


def _result(mod: Any, s0: Any, t0s: Any, yo: np.ndarray, phi: np.ndarray, lsum: np.ndarray,
            logr: np.ndarray, taus: np.ndarray, gext: np.ndarray, t0: float, t1: float,
            max_steps: int, runaway: float, info: dict) -> TangentResult:
    """The :class:`TangentResult` from the compiled run's records."""
    nr = int(t0s["n_renorm"] - t0s["n_renorm_dropped"])
    s0["n_events_dropped"] = 0  # switches are counted, not recorded, in a tangent run
    msg = _status_message(s0, yo, tuple(mod.STATE_NAMES), t1,
                          {"max_samples": 0, "max_poincare": 0, "max_events": 0,
                           "max_steps": max_steps, "runaway": runaway})
    if int(s0["fail"]) == FAIL_MAX_STEPS:
        msg += (" (the tangent run's step budget: pass a larger max_steps=, or None for no "
                "limit; steps that shrink without end mean the orbit lives on a switching "
                "surface: pass events=False if the events are sections, not switches)")
    if t0s["n_grazing"]:
        msg += f"; {int(t0s['n_grazing'])} grazing switches (saltation undefined, not applied)"
    info = {**info, "n_tangent_rejected": int(t0s["n_tangent_rejected"]),
            "n_qr": int(t0s["n_qr"]), "n_eigen_checks": int(t0s["n_eigen_checks"]),
            "n_rejected": int(s0["n_rejected"])}
    return TangentResult(
        y=yo[0].copy(), phi=phi, t=float(s0["t"]), t0=t0, log_sum=lsum, log_r=logr[:nr, :-1],
        tau=taus[:nr], contraction=logr[:nr, -1], trace_integral=float(t0s["trace_integral"]),
        log_det_saltation=float(t0s["log_det_saltation"]),
        n_saltations=int(t0s["n_saltations"]), n_grazing=int(t0s["n_grazing"]),
        event_min=gext[0], event_max=gext[1], n_events=int(s0["n_located"]),
        n_steps=int(s0["n_steps"]), n_rhs=int(s0["n_rhs"]), n_jac=int(t0s["n_jac"]),
        status=int(s0["status"]), message=msg, info=info)


def flow_map(kernel: Any, y0: Any, p: Any, t0: float, T: float, *, method: str = "dopri5",
             rtol: float = 1e-10, atol: float = 1e-12, dt: float | None = None,
             saltation: bool = True) -> TangentResult:
    """The flow over [t0, t0 + T] from ``y0`` and its full transition matrix ``phi``
    (saltation included at located switches), with ``event_min``: the minimum of each
    switching function along the orbit (grazing monitor). The lead's flow-map contract;
    :func:`pipsym.dynamics.flow_map` wraps it (``tangent="variational"``)."""
    return tangent(kernel, y0, p, (t0, t0 + T), method=method, dt=dt, rtol=rtol, atol=atol,
                   saltation=saltation)
