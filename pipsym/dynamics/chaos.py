"""Chaos measures per sweep point: Lyapunov exponents and the 0-1 test K (issue 10).

A sweep asks for them with ``RunConfig(chaos={...})`` (:mod:`pipsym.sweep`); every point then
stores, besides the usual reductions,

``lyapunov``, ``lyapunov_stderr`` (dims ``exponent``)
    The first k exponents over the point's observation window and their blocked standard
    errors, from the variational equations (``pipsym.lyapunov``: tangent vectors integrated with
    the method's own stages, saltation at located switches, QR renormalization). Until that is
    installed, lambda_1 alone by the two-trajectory method
    (:func:`pipsym.dynamics.two_trajectory.two_trajectory`); ``estimator`` in the store's
    attributes says which.
``lyapunov_stability``
    The stability guard of a fixed-step tangent run (``method="rk4"``; docs/stability.md):
    the largest h |lambda| of the Jacobian along the run over the method's stability boundary
    in that direction. Above 1 the tangent map leaves the method's stability region and the
    exponents are the method's, not the flow's (on the PIP's stick band at the sweep's RK4
    step, for example); NaN for an adaptive method or the two-trajectory estimator. The
    sweep stores it instead of warning at every point.
``chaos_seconds``
    Wall time of the point's chaos reductions (s), measured in the worker next to the point's
    ``elapsed`` (which includes it): ``elapsed - chaos_seconds`` is what the plain sweep spends
    on the point, so the cost of the reductions is measured side by side in the same run.
``zero_one_K``
    The 0-1 test for chaos (:func:`pipsym.dynamics.zero_one.zero_one_test`) on one state of
    the point's decimated samples, subsampled to ``zero_one_spacing`` of the family's time unit
    (default a quarter: for the PIP a quarter of a riser period, about the decorrelation time
    of the chaotic motion; the sweep's 64 samples per period would be oversampled, see the
    0-1 module notes). Needs >= 100 samples, i.e. a window of >= 25 time units at the default;
    NaN otherwise.

The exponents are computed from the state at the window start (the first decimated sample,
which the sweep stores on the grid t_obs + k dt_out) over the first ``lyapunov_window`` of the
window (a fraction, default 1/2), with their own
integrator (``method``, default ``"dopri5"`` with event location, ``rtol`` 1e-8): a fixed RK4
step that is fine for the plain sweep can be far from converged for the tangent dynamics. On
the PIP at the default RK4 step (30 % of the contact stability limit) the stick band
|v_r| < v_st is not resolved: at Omega_0 = 5 Omega_ld two-trajectory RK4 gives lambda_1 ~ 11,
DOPRI5 0.003 (and RK4 at a quarter of the step 0.006).

*Cost.* The tangent run integrates the state again, with the kernel's fused tangent product
``jvp`` per stage on top (on the PIP it costs about 2 right-hand sides, most of it the
Jacobian's entries), and with the tangent vector in DOPRI5's step-size control
(``error_control``, ``pipsym.lyapunov``'s default) it takes 1.2-1.4 times the plain run's
steps. Measured in-run (``chaos_seconds``, ``benchmarks/bench_chaos_sweep.py inrun`` on five
points of regions II and III; results in ``benchmarks/results/chaos_sweep.md``): lambda_1 over
the first half of the observation window (the default ``lyapunov_window``, blocked error bars
sqrt(2) larger than over the whole window) costs 1.8 times the plain sweep (1.6 with the
state-only step control), over the whole window 2.6 times (2.2 state-only). The floor of the
whole window is 2: the tangent run repeats the plain run's state integration.

Configuration keys (``chaos`` mapping): ``lyapunov`` (number of exponents k >= 0; 0 or absent:
none), ``zero_one`` (a state name, or None), ``zero_one_spacing`` (in the family's time unit,
default 0.25), ``lyapunov_window`` (fraction of the observation window, in (0, 1], default
0.5), ``method``, ``rtol``, ``atol``, ``dt``, ``renorm_dt`` (kernel time, default: one
family time unit / 4), ``error_control`` (tangent vectors in DOPRI5's step-size control;
default: that of ``pipsym.lyapunov``), ``d0`` (two-trajectory only).
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from pipsym.dynamics.two_trajectory import two_trajectory
from pipsym.dynamics.zero_one import zero_one_test
from pipsym.validation import ParameterError

__all__ = ["CHAOS_KEYS", "LYAPUNOV_WINDOW", "chaos_coords", "chaos_fill", "chaos_layout",
           "chaos_reductions", "chaos_task", "check_chaos", "estimator", "variational_lyapunov"]

CHAOS_KEYS = ("lyapunov", "zero_one", "zero_one_spacing", "lyapunov_window", "method", "rtol",
              "atol", "dt", "renorm_dt", "error_control", "d0", "unit")
LYAPUNOV_WINDOW = 0.5
"""Default fraction of the observation window over which the exponents are averaged."""
_MIN_SAMPLES = 100


def variational_lyapunov() -> Any:
    """``pipsym.lyapunov`` (the variational estimator) when installed, else None."""
    try:
        from pipsym.dynamics.lyapunov import lyapunov
    except ImportError:
        return None
    return lyapunov


def estimator() -> str:
    """Which estimator the exponents come from: "variational" or "two-trajectory"."""
    return "variational" if variational_lyapunov() is not None else "two-trajectory"


def check_chaos(chaos: Mapping[str, Any] | None, state_names: tuple[str, ...] | None = None
                ) -> dict[str, Any] | None:
    """The validated chaos configuration (plain data), or None when nothing is asked.

    Raises
    ------
    ParameterError
        Naming an unknown key, a bad count, an unknown state or a value out of range.
    """
    if not chaos:
        return None
    if not isinstance(chaos, Mapping):
        raise ParameterError(f"chaos = {chaos!r} must be a mapping with keys "
                             f"{', '.join(CHAOS_KEYS)}")
    unknown = [k for k in chaos if k not in CHAOS_KEYS]
    if unknown:
        raise ParameterError(f"chaos: unknown key(s) {', '.join(map(str, unknown))}; allowed "
                             f"{', '.join(CHAOS_KEYS)}")
    cfg = dict(chaos)
    k = cfg.get("lyapunov", 0) or 0
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0:
        raise ParameterError(f"chaos lyapunov = {k!r} is out of range: allowed an integer >= 0 "
                             "(the number of exponents)")
    cfg["lyapunov"] = int(k)
    state = cfg.get("zero_one")
    if state is not None and state_names is not None and state not in state_names:
        raise ParameterError(f"chaos zero_one = {state!r} is not a state: allowed "
                             f"{', '.join(state_names)}")
    for key in ("zero_one_spacing", "rtol", "atol", "dt", "renorm_dt", "d0", "unit"):
        v = cfg.get(key)
        if v is not None and not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise ParameterError(f"chaos {key} = {v!r} is out of range: allowed > 0")
    ec = cfg.get("error_control")
    if ec is not None and not isinstance(ec, bool | np.bool_):
        raise ParameterError(f"chaos error_control = {ec!r} is out of range: allowed True or "
                             "False (tangent vectors in the step-size control)")
    w = cfg.get("lyapunov_window")
    if w is not None and not (isinstance(w, int | float) and 0.0 < w <= 1.0):
        raise ParameterError(f"chaos lyapunov_window = {w!r} is out of range: allowed a "
                             "fraction of the observation window in (0, 1]")
    if cfg["lyapunov"] == 0 and state is None:
        return None
    return cfg


def chaos_task(chaos: Mapping[str, Any] | None, unit: float) -> dict[str, Any] | None:
    """The plain-data chaos entry of a point's task: the configuration plus the family's time
    unit of the point (kernel time per unit), which scales ``zero_one_spacing`` and the
    default ``renorm_dt``."""
    cfg = check_chaos(chaos)
    if cfg is None:
        return None
    cfg["unit"] = float(unit)
    return cfg


def chaos_layout(chaos: Mapping[str, Any] | None
                 ) -> dict[str, tuple[tuple[str, ...], tuple[int, ...], str, Any]]:
    """Store variables of the chaos reductions: name -> (inner dims, shape, dtype, fill)."""
    lay: dict[str, tuple[tuple[str, ...], tuple[int, ...], str, Any]] = {}
    if not chaos:
        return lay
    lay["chaos_seconds"] = ((), (), "f8", np.nan)
    k = int(chaos.get("lyapunov", 0) or 0)
    if k:
        lay["lyapunov"] = (("exponent",), (k,), "f8", np.nan)
        lay["lyapunov_stderr"] = (("exponent",), (k,), "f8", np.nan)
        lay["lyapunov_stability"] = ((), (), "f8", np.nan)
    if chaos.get("zero_one") is not None:
        lay["zero_one_K"] = ((), (), "f8", np.nan)
    return lay


def chaos_coords(chaos: Mapping[str, Any] | None) -> dict[str, Any]:
    """Inner coordinates of the chaos variables (``exponent`` = 1..k)."""
    k = int((chaos or {}).get("lyapunov", 0) or 0)
    return {"exponent": np.arange(1, k + 1)} if k else {}


def chaos_fill(chaos: Mapping[str, Any] | None) -> dict[str, Any]:
    """Fill values of the chaos variables (a failed or invalid point)."""
    return {name: np.full(shape, fill, dtype=dtype)
            for name, (_, shape, dtype, fill) in chaos_layout(chaos).items()}


def _window_start(task: Mapping[str, Any], raw: Any) -> np.ndarray | None:
    t_obs = float(task["t_obs"])
    if raw.t.size == 0 or abs(float(raw.t[0]) - t_obs) > 1e-9 * max(1.0, abs(t_obs)):
        return None
    return np.asarray(raw.y[0], dtype=float)


def _exponents(kernel: Any, task: Mapping[str, Any], y0: np.ndarray, k: int,
               cfg: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, float]:
    """The first k exponents, their standard errors and the stability guard's ratio."""
    t0 = float(task["t_obs"])
    t1 = t0 + float(cfg.get("lyapunov_window", LYAPUNOV_WINDOW)) * (float(task["t_end"]) - t0)
    renorm = cfg.get("renorm_dt") or 0.25 * float(cfg.get("unit", 4.0))
    kw = {"method": cfg.get("method", "dopri5"), "rtol": cfg.get("rtol", 1e-8),
          "atol": cfg.get("atol", 1e-10), "dt": cfg.get("dt"), "renorm_dt": renorm}
    lyap = variational_lyapunov()
    if lyap is not None and "t0" in inspect.signature(lyap).parameters:
        if cfg.get("error_control") is not None:
            kw["error_control"] = bool(cfg["error_control"])
        res = lyap(kernel, np.asarray(task["p"]), y0, t0=t0, t_transient=t0, t_end=t1,
                   n_exponents=k, stability="ignore", **kw)  # stored, not warned
        ratio = res.stability.get("ratio", np.nan) if res.stability.get("n_checks") else np.nan
        return (np.asarray(res.exponents, dtype=float)[:k],
                np.asarray(res.stderr, dtype=float)[:k], float(ratio))
    res = two_trajectory(kernel, task["p"], y0, t0=t0, t_transient=t0, t_end=t1,
                         d0=cfg.get("d0", 1e-6), **kw)
    lam = np.full(k, np.nan)
    err = np.full(k, np.nan)
    lam[0], err[0] = res.lambda1, res.stderr
    return lam, err, np.nan


def chaos_reductions(kernel: Any, task: Mapping[str, Any], raw: Any) -> dict[str, Any]:
    """The chaos variables of one sweep point (``task["chaos"]``; empty when not asked).

    Never raises for a bad point: a failed run or estimate leaves NaN.
    """
    start = time.perf_counter()
    cfg = task.get("chaos")
    out = chaos_fill(cfg)
    if not cfg or raw.status < 0:
        return out
    state = cfg.get("zero_one")
    check_chaos(cfg, kernel.state_names)  # a clear error for an unknown zero_one state
    if state is not None and raw.y.shape[0]:
        spacing = float(cfg.get("zero_one_spacing", 0.25)) * float(cfg.get("unit", 1.0))
        step = max(1, round(spacing / float(task["dt_out"])))
        x = raw.y[::step, kernel.state_names.index(state)]
        if x.size >= _MIN_SAMPLES and np.all(np.isfinite(x)):
            out["zero_one_K"] = np.float64(zero_one_test(x).K)
    k = int(cfg.get("lyapunov", 0) or 0)
    y0 = _window_start(task, raw) if k else None
    if k and y0 is not None:
        try:
            (out["lyapunov"], out["lyapunov_stderr"],
             out["lyapunov_stability"]) = _exponents(kernel, task, y0, k, cfg)
        except Exception:  # noqa: BLE001 - a failed estimate is a NaN point, the sweep goes on
            pass
    out["chaos_seconds"] = np.float64(time.perf_counter() - start)
    return out
