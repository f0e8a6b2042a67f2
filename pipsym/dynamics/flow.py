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
    (adaptive DOPRI5 with event location, at the tight tolerances ``fd_rtol``, ``fd_atol``).
    Column j is ``(y(T; y0 + h_j e_j) - y(T; y0 - h_j e_j)) / (2 h_j)`` with
    ``h_j = fd_rel_step (1 + |y0_j|)``. The error is the truncation O(h^2 |y'''|) plus the
    noise of the adaptive step sequence, which moves the result by about the tolerance each
    time it changes: O(fd_rtol / h), 1e-8 at the defaults (1e-13, h = 1e-5). At a transversal
    crossing of a switching surface the differences contain the jump of the vector field
    exactly as the saltation matrix does: they are the independent cross-check of the
    variational flow.

    *Why not a frozen fixed step grid* (as an earlier version did, to remove the step-sequence
    noise): a fixed DOPRI5 step whose end stays on the old side of a switching surface while
    one of its internal stage states lies across it evaluates the other branch of a
    discontinuous vector field and is wrong by O(h |f+ - f-|); the integrator locates switches
    at step ends only, so on a fixed grid such a stage-only crossing goes unnoticed (an adaptive
    step with it fails its error test and is shortened). On the Coulomb oscillator
    (``tests/toy_kernels/coulomb_forced.py``, the friction force jumps by 2 mu at v = 0) the
    fixed-grid period map jumps by 5e-4 where a perturbation of v by 3e-5 brings a stage of the
    step before the switch across v = 0, and its differences over h = 1e-5 were off by 8 in
    the monodromy; the variational flow agreed with the adaptive differences to 2e-8.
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

__all__ = ["TANGENTS", "FlowMap", "event_extrema", "flow_map", "has_variational"]

TANGENTS = ("auto", "variational", "fd")
_FD_REL_STEP = 1e-5  # balances truncation h^2 against the step-sequence noise fd_rtol / h
_FD_RTOL, _FD_ATOL = 1e-13, 1e-15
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


def _run(k: Kernel, y0: np.ndarray, p: np.ndarray, t0: float, T: float, dt: float | None,
         rtol: float, atol: float, samples: bool, max_steps: int = MAX_STEPS):
    """One DOPRI5 run with event location (fixed step ``dt`` if given, else adaptive)."""
    fixed = dict(adaptive=False, dt=dt) if dt is not None else dict(rtol=rtol, atol=atol)
    return integrate(k.module, y0, p, (t0, t0 + T), method="dopri5", outputs=False,
                     max_samples=None if samples else 0, max_steps=max_steps, **fixed)


def flow_map(kernel: Any, y0: Any, p: Any, t0: float, T: float, *, method: str = "dopri5",
             rtol: float = 1e-10, atol: float = 1e-12, dt: float | None = None,
             saltation: bool = True, tangent: str = "auto",
             fd_rel_step: float = _FD_REL_STEP, fd_rtol: float = _FD_RTOL,
             fd_atol: float = _FD_ATOL, max_steps: int = MAX_STEPS) -> FlowMap:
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
        Tolerances of the flow (and of the variational run).
    dt : float, optional
        A fixed step (default: adaptive). With ``tangent="fd"`` a fixed step is used for the
        differences too, which is unreliable at a discontinuous vector field (module notes).
    saltation : bool
        Apply saltation matrices at switches (variational flow only; finite differences
        contain the jumps by construction).
    tangent : {"auto", "variational", "fd"}
        How ``phi`` is computed (module notes).
    fd_rel_step : float
        Relative finite-difference step: ``h_j = fd_rel_step * (1 + |y0_j|)``.
    fd_rtol, fd_atol : float
        Tolerances of the adaptive runs of the finite differences (module notes).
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
    base = _run(k, y0a, pa, t0, T, dt, rtol, atol, samples=True, max_steps=max_steps)
    phi = _fd_phi(k, y0a, pa, t0, T, dt, fd_rel_step, fd_rtol, fd_atol, max_steps) \
        if base.success else np.full((k.n_states, k.n_states), np.nan)
    gmin, gmax = event_extrema(k, base.t, base.y, pa)
    return FlowMap(y=base.y_final.copy(), phi=phi, event_min=gmin, event_max=gmax,
                   n_events=int(base.n_located), status=0 if base.success else -1,
                   message=base.message, t=float(base.t_final), tangent="fd",
                   info={"dt": dt, "n_steps": base.n_steps})


def _fd_phi(k: Kernel, y0a: np.ndarray, pa: np.ndarray, t0: float, T: float,
            dt: float | None, fd_rel_step: float, rtol: float, atol: float,
            max_steps: int) -> np.ndarray:
    """The central-difference transition matrix (module notes, ``"fd"``); NaN on a failure."""
    n = k.n_states
    phi = np.empty((n, n))
    for j in range(n):
        h = fd_rel_step * (1.0 + abs(y0a[j]))
        yp = y0a.copy()
        ym = y0a.copy()
        yp[j] += h
        ym[j] -= h
        rp = _run(k, yp, pa, t0, T, dt, rtol, atol, samples=False, max_steps=max_steps)
        rm = _run(k, ym, pa, t0, T, dt, rtol, atol, samples=False, max_steps=max_steps)
        if not (rp.success and rm.success):
            phi[:] = np.nan
            break
        phi[:, j] = (rp.y_final - rm.y_final) / (yp[j] - ym[j])
    return phi


def _as_flowmap(fm: Any) -> FlowMap:
    """Wrap the variational flow's result (same fields; ``event_max`` may be absent)."""
    gmin = np.asarray(getattr(fm, "event_min", np.empty(0)), dtype=float)
    gmax = np.asarray(getattr(fm, "event_max", np.full(gmin.shape, np.nan)), dtype=float)
    status = int(getattr(fm, "status", 0))
    return FlowMap(y=np.asarray(fm.y, dtype=float), phi=np.asarray(fm.phi, dtype=float),
                   event_min=gmin, event_max=gmax, n_events=int(getattr(fm, "n_events", 0)),
                   status=0 if status >= 0 else -1, message=str(getattr(fm, "message", "")),
                   t=float(getattr(fm, "t", math.nan)), tangent="variational")
