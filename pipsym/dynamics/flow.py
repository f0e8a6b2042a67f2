"""The flow map over a time interval and its state transition matrix.

``flow_map(kernel, y0, p, t0, T)`` returns the state ``y(t0 + T)`` reached from ``y0`` at
``t0`` together with the transition matrix ``Phi = dy(t0 + T) / dy0``, the minimum and maximum
along the trajectory of each switching function (grazing monitors) and the number of switches.
This is the interface shooting and continuation build on (issue 11); the kernel contract v2 and
the lead's flow-map contract fix its signature.

Two ways to get ``Phi``, chosen by one argument, ``tangent``:

``"variational"``
    ``pipsym.integrate.tangent.flow_map``: the compiled variational integration with the
    saltation matrices at located switches (issue 10), when that module is installed.
``"fd"``
    Central finite differences of the period map computed by :func:`pipsym.integrate.integrate`
    (DOPRI5 with event location). Column j is ``(y(T; y0 + h_j e_j) - y(T; y0 - h_j e_j)) /
    (2 h_j)``, with truncation error O(h^2 |y'''|) and rounding error O(eps / h).

    *Frozen step grid.* An adaptive integrator's step sequence depends on the initial state;
    each change of the sequence moves the result by about the tolerance, so differences over
    ``h`` would carry noise of order ``rtol / h``. The finite differences therefore run DOPRI5
    with a *fixed* step (``dt``; by default chosen by :func:`fd_step_size` from one adaptive run:
    the 20 % quantile of its accepted steps, so the fixed grid is nowhere coarser than most
    adaptive steps). Switches are still located (the located step sizes are smooth functions of
    the initial state), so the period map on a fixed grid is a smooth function of ``y0`` on
    either side of a grazing and the differences converge at second order. At a transversal
    crossing of a switching surface the finite differences contain the jump of the vector field
    exactly as the saltation matrix does: they are the independent cross-check of the
    variational flow.
``"auto"`` (default)
    ``"variational"`` if available, else ``"fd"``.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipsym.integrate import integrate
from pipsym.kernels import Kernel, load

__all__ = ["TANGENTS", "FlowMap", "event_extrema", "flow_map", "fd_step_size", "has_variational"]

TANGENTS = ("auto", "variational", "fd")
_FD_REL_STEP = 1e-5  # ~ eps^(1/3) scaled up a little: the fixed-step map is smooth to ~1e-14
MAX_STEPS = 200_000
"""Step limit of every run here: a stiff stick phase or chattering in contact ends a run with a
failure (which shooting and continuation handle) instead of running for minutes."""


@dataclass
class FlowMap:
    """The flow over ``[t0, t0 + T]`` and its derivative with respect to the initial state.

    Attributes
    ----------
    y : ndarray (n,)
        The final state ``y(t0 + T)``.
    phi : ndarray (n, n)
        The transition matrix ``d y(t0 + T) / d y0`` (saltation included at located switches).
    event_min, event_max : ndarray (N_EVENTS,)
        Minimum and maximum over the trajectory of each switching function; a sign change of
        either along a branch of orbits is a grazing (the orbit touches a switching surface).
    n_events : int
        Switches located on the trajectory.
    status : int
        0 when the integration reached ``t0 + T``, -1 on failure.
    message : str
        The integrator's message.
    t : float
        The final time ``t0 + T``.
    tangent : str
        How ``phi`` was computed ("variational" or "fd").
    """

    y: np.ndarray
    phi: np.ndarray
    event_min: np.ndarray
    event_max: np.ndarray
    n_events: int
    status: int
    message: str
    t: float = math.nan
    tangent: str = "fd"
    info: dict = field(default_factory=dict)


def has_variational() -> bool:
    """True when the compiled variational flow ``pipsym.integrate.tangent`` is installed."""
    try:
        mod = importlib.import_module("pipsym.integrate.tangent")
    except ImportError:
        return False
    return hasattr(mod, "flow_map")


def _resolve_tangent(tangent: str) -> str:
    if tangent not in TANGENTS:
        raise ValueError(f"tangent = {tangent!r}: allowed {', '.join(TANGENTS)}")
    if tangent == "auto":
        return "variational" if has_variational() else "fd"
    if tangent == "variational" and not has_variational():
        raise ValueError("tangent = 'variational' needs pipsym.integrate.tangent.flow_map, "
                         "which is not installed; use tangent='fd'")
    return tangent


def event_extrema(kernel: Kernel, t: np.ndarray, y: np.ndarray, p: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Minimum and maximum of each switching function over sampled states.

    Each interior sample extremum is refined by the parabola through it and its two neighbours
    (exact for a quadratic extremum, so the error is O(h^3) in the sample spacing h rather than
    O(h^2)); the refinement never moves the value away from the sampled extremum by more than
    the spread of the three samples.
    """
    m = len(kernel.event_names)
    if m == 0 or len(t) == 0:
        return np.full(m, np.nan), np.full(m, np.nan)
    g = np.empty((len(t), m))
    buf = np.empty(max(m, 1))
    ev = kernel.events
    for k in range(len(t)):
        ev(float(t[k]), y[k], p, buf)
        g[k] = buf[:m]
    return _refined_extremum(t, g, np.argmin), _refined_extremum(t, g, np.argmax)


def _refined_extremum(t: np.ndarray, g: np.ndarray, arg: Any) -> np.ndarray:
    out = np.empty(g.shape[1])
    for i in range(g.shape[1]):
        k = int(arg(g[:, i]))
        out[i] = g[k, i]
        if 0 < k < len(t) - 1:
            t0, t1, t2 = t[k - 1], t[k], t[k + 1]
            g0, g1, g2 = g[k - 1, i], g[k, i], g[k + 1, i]
            if t1 - t0 <= 0 or t2 - t1 <= 0:
                continue
            # divided differences of the interpolating parabola
            d1 = (g1 - g0) / (t1 - t0)
            d2 = ((g2 - g1) / (t2 - t1) - d1) / (t2 - t0)
            if d2 == 0.0:
                continue
            ts = 0.5 * (t0 + t1) - d1 / (2.0 * d2)
            if t0 <= ts <= t2:
                val = g0 + d1 * (ts - t0) + d2 * (ts - t0) * (ts - t1)
                lo, hi = min(g0, g1, g2), max(g0, g1, g2)
                out[i] = min(max(val, lo - (hi - lo)), hi + (hi - lo))
    return out


def fd_step_size(kernel: Any, y0: Any, p: Any, t0: float, T: float, *, rtol: float = 1e-10,
                 atol: float = 1e-12, quantile: float = 0.2) -> float:
    """A fixed DOPRI5 step for finite differences over ``[t0, t0 + T]``.

    One adaptive DOPRI5 run (with event location) at ``rtol``/``atol``; the step is the
    ``quantile`` of its accepted step sizes (steps cut short by a located switch excluded), so
    the fixed grid is at least as fine as the adaptive one over most of the period and resolves
    stiff contact phases at the adaptive step's stability-limited size.
    """
    k = load(kernel)
    res = integrate(k.module, y0, p, (t0, t0 + T), method="dopri5", rtol=rtol, atol=atol,
                    outputs=False, raise_on_failure=True, max_steps=MAX_STEPS)
    h = np.diff(res.t)
    h = h[h > 1e-6 * np.max(h)] if h.size else h
    if h.size == 0:
        return T / 64
    dt = float(np.quantile(h, quantile))
    return T / max(math.ceil(T / dt), 8)


def _run(k: Kernel, y0: np.ndarray, p: np.ndarray, t0: float, T: float, dt: float | None,
         rtol: float, atol: float, samples: bool):
    fixed = dict(adaptive=False, dt=dt) if dt is not None else dict(rtol=rtol, atol=atol)
    return integrate(k.module, y0, p, (t0, t0 + T), method="dopri5", outputs=False,
                     max_samples=None if samples else 0, max_steps=MAX_STEPS, **fixed)


def flow_map(kernel: Any, y0: Any, p: Any, t0: float, T: float, *, method: str = "dopri5",
             rtol: float = 1e-10, atol: float = 1e-12, dt: float | None = None,
             saltation: bool = True, tangent: str = "auto",
             fd_rel_step: float = _FD_REL_STEP, max_steps: int = MAX_STEPS) -> FlowMap:
    """The flow over ``[t0, t0 + T]`` from ``y0`` and its transition matrix.

    Parameters
    ----------
    kernel : str, module or Kernel
        A kernel following the contract (``pipsym.kernels.load`` accepts it).
    y0 : array_like (n,)
        Initial state.
    p : array_like
        Parameters in PARAM_NAMES order.
    t0, T : float
        Start time and duration (T > 0).
    method : str
        The integration method of the variational flow ("dopri5" or "rk4"); the finite
        differences always use DOPRI5 with event location.
    rtol, atol : float
        Tolerances (adaptive runs; for ``tangent="fd"`` they choose the frozen step, see the
        module notes).
    dt : float, optional
        A fixed step. For ``tangent="fd"`` the default is :func:`fd_step_size`.
    saltation : bool
        Apply saltation matrices at switches (variational flow only; finite differences
        contain the jumps by construction).
    tangent : {"auto", "variational", "fd"}
        How ``phi`` is computed (module notes).
    fd_rel_step : float
        Relative finite-difference step: ``h_j = fd_rel_step * (1 + |y0_j|)``.
    max_steps : int
        Step limit of the variational run (a stiff stick phase or chattering ends the run with
        status -1 instead of running for minutes).

    Returns
    -------
    FlowMap

    Raises
    ------
    ValueError
        For T <= 0 or a non-finite argument (naming it), and for an unknown ``tangent``.
    """
    k = load(kernel)
    y0a = k.check_state(y0)
    pa = k.check_params(p)
    if not (math.isfinite(T) and T > 0):
        raise ValueError(f"T = {T!r}: the flow time must be finite and > 0")
    if not math.isfinite(t0):
        raise ValueError(f"t0 = {t0!r} must be finite")
    how = _resolve_tangent(tangent)
    if how == "variational":
        from pipsym.integrate.tangent import tangent as variational

        fm = variational(k, y0a, pa, (t0, t0 + T), method=method, rtol=rtol, atol=atol, dt=dt,
                         saltation=saltation, max_steps=max_steps)
        return _as_flowmap(fm)
    if dt is None:
        dt = fd_step_size(k, y0a, pa, t0, T, rtol=rtol, atol=atol)
    base = _run(k, y0a, pa, t0, T, dt, rtol, atol, samples=True)
    n = k.n_states
    phi = np.empty((n, n))
    if base.success:
        for j in range(n):
            h = fd_rel_step * (1.0 + abs(y0a[j]))
            yp = y0a.copy()
            ym = y0a.copy()
            yp[j] += h
            ym[j] -= h
            rp = _run(k, yp, pa, t0, T, dt, rtol, atol, samples=False)
            rm = _run(k, ym, pa, t0, T, dt, rtol, atol, samples=False)
            if not (rp.success and rm.success):
                phi[:] = np.nan
                break
            phi[:, j] = (rp.y_final - rm.y_final) / (yp[j] - ym[j])
    else:
        phi[:] = np.nan
    gmin, gmax = event_extrema(k, base.t, base.y, pa)
    return FlowMap(y=base.y_final.copy(), phi=phi, event_min=gmin, event_max=gmax,
                   n_events=int(base.n_located), status=0 if base.success else -1,
                   message=base.message, t=float(base.t_final), tangent="fd",
                   info={"dt": dt, "n_steps": base.n_steps})


def _as_flowmap(fm: Any) -> FlowMap:
    """Wrap the variational flow's result (same fields; ``event_max`` may be absent)."""
    gmin = np.asarray(getattr(fm, "event_min", np.empty(0)), dtype=float)
    gmax = np.asarray(getattr(fm, "event_max", np.full(gmin.shape, np.nan)), dtype=float)
    status = int(getattr(fm, "status", 0))
    return FlowMap(y=np.asarray(fm.y, dtype=float), phi=np.asarray(fm.phi, dtype=float),
                   event_min=gmin, event_max=gmax, n_events=int(getattr(fm, "n_events", 0)),
                   status=0 if status >= 0 else -1, message=str(getattr(fm, "message", "")),
                   t=float(getattr(fm, "t", math.nan)), tangent="variational")
