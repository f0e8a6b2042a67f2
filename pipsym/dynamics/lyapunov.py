"""Lyapunov spectra by variational integration through switches (Benettin / QR).

``pipsym.lyapunov(kernel, params, y0, t_end=...)`` integrates the state and k tangent vectors
in compiled code (:mod:`pipsym.integrate.tangent`: the exact derivative of the method's steps,
the saltation matrix at every located switch), re-orthonormalizes them every ``renorm_dt`` and
returns

    lambda_j = sum_i log R_jj,i / sum_i tau_i      (Benettin et al. 1980; Shimada & Nagashima 1979)

with a running estimate (after each renormalization) and a statistical error from block
averages of the per-interval rates (:func:`pipsym.dynamics.statistics.blocking`: Flyvbjerg-
Petersen blocking with Jonsson's automatic plateau test; the intervals are correlated, so the
naive sigma / sqrt(n) would be too small). ``independent`` flags the exponents whose blocks were
shown to be uncorrelated; where they were not, the run is too short for a reliable error bar.

When all n exponents are computed, ``trace_check`` holds the two sides of the trace identity
sum_j lambda_j = <tr J> + sum log|det S| / T (the volume contraction, with the saltation
determinants at switches): the QR's sum of log R_jj and the integral of tr J along the orbit
(the step's own quadrature). They agree to the error of the discrete tangent map, a check on
the tangent integration itself.

*The last exponent from the trace identity* (k = n, ``last_from_trace=True``, the default).
The two sides are not equally accurate. The integral of tr J is a quadrature along the state's
orbit, as accurate as the state. log R_nn measures the tangent vectors' volume in the most
contracting direction, where the step-size control sees little: each tangent vector's error is
measured against its own length, which the leading directions dominate, so the error of the
small component orthogonal to the others, the one that carries lambda_n, goes unseen. The last
exponent is therefore taken from the identity, interval by interval:
log R_nn,i := (int tr J + sum log|det S|)_i - sum_{j < n} log R_jj,i (the interval's
contraction is recorded with each QR: ``TangentResult.contraction``); lambda_1 .. lambda_{n-1}
are the QR's. Measured on the single riser with its wake (riser_viv, T = 1000, DOP853): the
largest error of the six exponents against a tight reference drops from 4.0e-5 to 1.5e-6 at
rtol 1e-4 and from 2.0e-9 to 1.1e-10 at 1e-8 (``benchmarks/bench_lyapunov.py``). This is the
classical use of the sum rule (e.g. Lorenz's lambda_3 = -(sigma + 1 + beta) - lambda_1 -
lambda_2); ``trace_check`` and the tangent run's ``trace_gap`` still compare the QR's own sum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipsym.dynamics.statistics import mean_and_stderr
from pipsym.integrate import integrate
from pipsym.integrate.tangent import MAX_STEPS, tangent
from pipsym.kernels import load
from pipsym.plugins import family_of
from pipsym.validation import parse_assignments

__all__ = ["LyapunovResult", "lyapunov", "register_cli"]


@dataclass
class LyapunovResult:
    """Lyapunov exponents of one orbit, with their convergence.

    Attributes
    ----------
    exponents : ndarray (k,)
        lambda_1 >= ... (in the order of the QR columns; sorted in practice).
    stderr : ndarray (k,)
        Standard errors from block averages of the per-interval rates.
    independent : ndarray of bool (k,)
        Whether the blocking test found uncorrelated blocks (else the error bar is a lower
        bound: run longer).
    t_running : ndarray (n_renorm,)
        Times of the renormalizations.
    running : ndarray (n_renorm, k)
        Running estimate sum log R / elapsed time after each renormalization.
    log_r, tau : ndarray (n_renorm, k), (n_renorm,)
        Per-interval log R_jj and interval lengths (k = n with ``last_from_trace``: the last
        column is the interval's volume contraction minus the other columns).
    trace_check : tuple of float or None
        ``(sum of exponents, <tr J> + sum log|det S| / T)`` when k = n.
    t_transient, t_end : float
        The averaging window.
    n_steps, n_events, n_saltations, n_grazing : int
    method : str
    state_names : tuple of str
    params : dict
    status : int
    message : str
    stability : dict
        The tangent run's verdict (:class:`~pipsym.integrate.tangent.TangentResult`):
        ``ratio`` (max h |lambda| / stability boundary of a fixed-step run, NaN if adaptive),
        ``t``, ``eigenvalue``, ``n_unstable``, ``n_checks``, ``dt_max`` (the largest stable
        step there, when unstable) and ``trace_gap`` (k = n: the trace identity's miss per unit
        time).
    """

    exponents: np.ndarray
    stderr: np.ndarray
    independent: np.ndarray
    t_running: np.ndarray
    running: np.ndarray
    log_r: np.ndarray
    tau: np.ndarray
    trace_check: tuple[float, float] | None
    t_transient: float
    t_end: float
    n_steps: int
    n_events: int
    n_saltations: int
    n_grazing: int
    method: str
    state_names: tuple[str, ...]
    params: dict = field(default_factory=dict)
    status: int = 0
    message: str = ""
    options: dict = field(default_factory=dict)
    stability: dict = field(default_factory=dict)

    @property
    def lambda1(self) -> float:
        """The largest exponent."""
        return float(self.exponents[0])

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset``: ``exponent``/``stderr``/``independent`` over ``index`` and
        the running estimate over (``t``, ``index``); options and parameters as attributes."""
        import xarray as xr

        idx = np.arange(1, len(self.exponents) + 1)
        attrs = {"t_transient": self.t_transient, "t_end": self.t_end, "method": self.method,
                 "n_steps": self.n_steps, "n_events": self.n_events,
                 "n_saltations": self.n_saltations, "message": self.message,
                 **{f"param_{k}": float(v) for k, v in self.params.items()},
                 **{f"option_{k}": str(v) for k, v in self.options.items()}}
        if self.trace_check is not None:
            attrs["sum_of_exponents"], attrs["trace_identity"] = self.trace_check
        if self.stability.get("n_checks"):
            attrs["stability_ratio"] = float(self.stability["ratio"])
        return xr.Dataset(
            {"exponent": ("index", self.exponents), "stderr": ("index", self.stderr),
             "independent": ("index", self.independent),
             "running": (("t", "index"), self.running)},
            coords={"index": idx, "t": self.t_running}, attrs=attrs)


def _window(t_end: Any, t_transient: Any, t_start: float = 0.0) -> tuple[float, float]:
    try:
        t1, t0 = float(t_end), float(t_transient)
    except (TypeError, ValueError):
        raise ValueError(f"t_end = {t_end!r} and t_transient = {t_transient!r} must be numbers"
                         ) from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t0 >= t_start and t1 > t0):
        raise ValueError(f"need finite {t_start:g} <= t_transient < t_end, got t_transient = "
                         f"{t0}, t_end = {t1}")
    return t0, t1


def lyapunov(kernel: Any, params: Any = None, y0: Any = None, *, t_end: float,
             t_transient: float = 0.0, n_exponents: int | None = None, method: str = "rk4",
             dt: float | None = None, rtol: float = 1e-8, atol: float = 1e-10,
             renorm_dt: float = 1.0, saltation: bool = True, t0: float = 0.0,
             error_control: bool = True, events: Any = True,
             max_steps: int | None = MAX_STEPS, stability: str = "warn",
             last_from_trace: bool = True) -> LyapunovResult:
    """The Lyapunov spectrum (first ``n_exponents``) of the orbit from ``y0``.

    Parameters
    ----------
    kernel : str, module or Kernel
        Any kernel following the contract (``pipsym.kernels.load``).
    params : mapping, array or None
        Parameters; built by the kernel's family (PIP: groups; else METADATA defaults
        overridden by a mapping).
    y0 : array_like, optional
        Initial state (default: the family's default state).
    t_end, t_transient : float
        The orbit is integrated from 0 to ``t_transient`` (state only), then with the tangent
        vectors to ``t_end``.
    n_exponents : int, optional
        k (default: all n).
    method : {"rk4", "dopri5"} or another explicit method
        RK4 with fixed ``dt`` (default: the family's step) or adaptive with ``rtol``/``atol``;
        switches are located in both.
    renorm_dt : float
        Interval of the QR re-orthonormalizations.
    saltation : bool
        Apply saltation matrices at switches (switch off only to see that it matters).
    t0 : float
        The time of ``y0`` (default 0; ``t_transient`` and ``t_end`` are absolute times, and a
        ``t_transient`` before ``t0`` means no transient).
    error_control : bool
        Adaptive methods: the step size controls the tangent vectors' error too (default; off
        only to see that it matters: the exponents of an orbit that settles on an equilibrium
        come out near 0 without it).
    events : True, False or "detect"
        Event handling (default: locate the switches, needed for the saltation matrices). A
        model whose events are all Poincare sections (``Kernel.event_switches``: no part of
        the vector field changes across them) has nothing to locate: True means False there.
    max_steps : int or None
        Step budget of the tangent run (``pipsym.integrate.tangent.MAX_STEPS``; None: none).
    stability : {"warn", "raise", "ignore"}
        A fixed-step run that leaves the method's stability region, or a full spectrum that
        misses the trace identity, warns (default), raises or only reports it in ``stability``
        (``pipsym.integrate.tangent.tangent``; docs/stability.md).
    last_from_trace : bool
        k = n: the last exponent from the trace identity, lambda_n = (int tr J + sum log|det
        S|) / T - sum_{j < n} lambda_j, interval by interval (default; module docstring),
        instead of from log R_nn. ``trace_check`` compares the QR's sum either way.

    Returns
    -------
    LyapunovResult
    """
    k = load(kernel)
    family = family_of(k)
    p = family.build_params(k, params)
    k.check_params(p)
    y = family.default_state(k, p) if y0 is None else k.check_state(y0)
    t_start = float(t0)
    t0, t1 = _window(t_end, max(float(t_transient), t_start), t_start)
    fixed = method == "rk4" or dt is not None
    if fixed and dt is None:
        dt = family.default_dt(k, p)
    if fixed:
        family.check_step(k, p, dt)
    kw = {"dt": dt} if fixed else {"rtol": rtol, "atol": atol}
    if events is True and not any(k.event_switches):
        events = False  # only sections: the tangent vectors see no switch
    if t0 > t_start:
        pre = integrate(k.module, y, p, (t_start, t0), method=method, max_samples=0,
                        outputs=False, events=events, raise_on_failure=True,
                        **({"adaptive": False} if fixed and method != "rk4" else {}), **kw)
        y = pre.y_final
    r = tangent(k.module, y, p, (t0, t1), method=method, n_vectors=n_exponents,
                renorm_dt=renorm_dt, saltation=saltation, error_control=error_control,
                events=events, max_steps=max_steps, stability=stability, **kw)
    if r.status < 0 or len(r.tau) == 0:
        raise RuntimeError(f"lyapunov: the tangent run failed: {r.message}")
    from_trace = bool(last_from_trace) and r.log_r.shape[1] == k.n_states
    log_r = _last_from_trace(r) if from_trace else r.log_r
    span = float(np.sum(r.tau))
    exps = np.sum(log_r, axis=0) / span
    err, indep, check = _error_bars(r, log_r, t0, k.n_states)
    t_run = t0 + np.cumsum(r.tau)
    running = np.cumsum(log_r, axis=0) / (t_run - t0)[:, None]
    return LyapunovResult(
        exponents=exps, stderr=np.asarray(err, dtype=float), independent=np.asarray(indep),
        t_running=t_run, running=running, log_r=log_r, tau=r.tau, trace_check=check,
        t_transient=t0, t_end=t1, n_steps=r.n_steps, n_events=r.n_events,
        n_saltations=r.n_saltations, n_grazing=r.n_grazing, method=method,
        state_names=tuple(k.state_names),
        params=dict(zip(k.param_names, (float(v) for v in p), strict=False)),
        status=r.status, message=r.message,
        options={"dt": dt, "rtol": None if fixed else rtol, "renorm_dt": renorm_dt,
                 "saltation": saltation, "error_control": error_control and not fixed,
                 "events": events, "n_qr": r.info["n_qr"], "last_from_trace": from_trace},
        stability={"ratio": r.stability_ratio, "t": r.stability_t,
                   "eigenvalue": r.stability_eigenvalue, "n_unstable": r.n_unstable,
                   "n_checks": r.n_stability_checks, "trace_gap": r.trace_gap,
                   "dt_max": dt / r.stability_ratio if r.n_unstable else None})


def _last_from_trace(r: Any) -> np.ndarray:
    """The tangent run's per-interval log R_jj with the last column from the trace identity:
    the interval's contraction minus the other columns (module docstring)."""
    log_r = r.log_r.copy()
    log_r[:, -1] = r.contraction - np.sum(log_r[:, :-1], axis=1)
    return log_r


def _error_bars(r: Any, log_r: np.ndarray, t0: float, n: int
                ) -> tuple[np.ndarray, np.ndarray, Any]:
    """The exponents' blocked standard errors and whether their blocks are independent (from
    the per-interval rates ``log_r`` / tau; NaN below 16 intervals), and the trace check of
    the tangent run ``r`` (its QR's sum) for k = n."""
    k = log_r.shape[1]
    rates = log_r / float(np.mean(r.tau))  # mean(rates) = sum log R / sum tau exactly
    if len(r.tau) >= 16:
        _, err, indep = mean_and_stderr(rates)
    else:
        err, indep = np.full(k, np.nan), np.zeros(k, dtype=bool)
    check = None
    if r.phi.shape[1] == n:
        check = (float(np.sum(r.log_sum) / (r.t - t0)),
                 (r.trace_integral + r.log_det_saltation) / (r.t - t0))
    return err, indep, check


def _cmd_lyapunov(args: Any) -> int:
    params = parse_assignments(args.param, "--param") or None
    r = lyapunov(args.kernel, params, t_end=args.t_end, t_transient=args.t_transient,
                 n_exponents=args.n_exponents, method=args.method, dt=args.dt, rtol=args.rtol,
                 atol=args.atol, renorm_dt=args.renorm_dt, saltation=not args.no_saltation,
                 error_control=not args.no_error_control, max_steps=args.max_steps,
                 stability="ignore",  # reported below, from the result
                 last_from_trace=not args.last_from_qr)
    print(f"Lyapunov exponents of {args.kernel} over t = {r.t_transient:g} .. {r.t_end:g} "
          f"({r.method}, {r.n_steps} steps, {r.n_events} switches):")
    for j, (lam, se, ok) in enumerate(zip(r.exponents, r.stderr, r.independent, strict=True)):
        note = "" if ok else "  (blocks not shown independent: run longer)"
        print(f"  lambda_{j + 1} = {lam:+.6f} +- {se:.2g}{note}")
    if r.trace_check is not None:
        print(f"  sum = {r.trace_check[0]:+.8g}; <tr J> + sum log|det S| / T = "
              f"{r.trace_check[1]:+.8g}")
    _print_stability(r)
    if args.out:
        r.to_xarray().to_netcdf(args.out)
        print(f"wrote {args.out}")
    return 0


def _print_stability(r: LyapunovResult) -> None:
    """The stability guard's line of ``pipsym lyapunov`` (and the warning, if any)."""
    s = r.stability
    if s.get("n_checks"):
        print(f"  stability: max h |lambda| / boundary = {s['ratio']:.3g} over {s['n_checks']} "
              f"checks (fixed step; <= 1: inside {r.method}'s stability region)")
    if "tangent run: " in r.message:
        print("WARNING: " + r.message[r.message.index("tangent run: "):])


def register_cli(sub: Any) -> None:
    """Add ``pipsym lyapunov`` to the ``pipsym`` parser's subcommands."""
    c = sub.add_parser("lyapunov", help="Lyapunov spectrum of an orbit (variational equations "
                       "with saltation at switches, Benettin/QR)")
    c.add_argument("kernel", help="a variant name (pip_viv ...) or a kernel module's path")
    c.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter (repeatable); default: the kernel family's defaults")
    c.add_argument("--t-end", type=float, required=True)
    c.add_argument("--t-transient", type=float, default=0.0)
    c.add_argument("--n-exponents", type=int, default=None)
    c.add_argument("--method", default="rk4")
    c.add_argument("--dt", type=float, default=None)
    c.add_argument("--rtol", type=float, default=1e-8)
    c.add_argument("--atol", type=float, default=1e-10)
    c.add_argument("--renorm-dt", type=float, default=1.0)
    c.add_argument("--no-saltation", action="store_true")
    c.add_argument("--no-error-control", action="store_true",
                   help="step size from the state's error only (not the tangent vectors')")
    c.add_argument("--last-from-qr", action="store_true",
                   help="k = n: the last exponent from log R_nn, not from the trace identity")
    c.add_argument("--max-steps", type=int, default=MAX_STEPS)
    c.add_argument("--out", default=None, help="write the result as NetCDF")
    c.set_defaults(func=_cmd_lyapunov)
