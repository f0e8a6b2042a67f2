"""The largest Lyapunov exponent by the two-trajectory (finite-separation) method.

This is the independent check of the variational (tangent-map) estimate of ``pipsym.lyapunov``:
it never uses the Jacobian, the event gradients or the saltation matrices, only the flow as
:func:`pipsym.integrate.integrate` computes it (Benettin, Galgani & Strelcyn, Phys. Rev. A 14,
2338, 1976; the "renormalized finite separation" of Wolf et al., Physica D 16, 285, 1985).

Method
------
A reference trajectory y(t) and a perturbed one y(t) + d(t), |d(t_0)| = d0, are integrated over
consecutive intervals [t_i, t_i + tau]. After each interval the separation is measured,
g_i = log(|d(t_i + tau)| / d0), and the perturbed state is reset to the reference plus the
separation rescaled to length d0, keeping its direction. The direction aligns with the most
unstable (covariant) direction within a few intervals, and

    lambda_1 = lim (1 / (N tau)) sum_i g_i = mean_i r_i,   r_i = g_i / tau.

The error bar comes from the automated blocking of the per-interval rates r_i
(:func:`pipsym.dynamics.statistics.blocking`), which accounts for their correlation.

Why it is independent across switches: a located switch (DOPRI5 with event location, the
default here) puts each of the two trajectories on its own side of a switching surface for the
short time between their crossings, so the difference of the two flows carries the jump of the
vector field, (f+ - f-) times the crossing-time difference, which is what the saltation matrix
S = I + (f+ - f-) grad g^T / (grad g . f- + dg/dt) adds to the tangent map. The two methods agree
to O(d0) plus the integration noise.

Choosing d0 and tau
-------------------
- d0 must be small enough that the separation stays in the linear regime over one interval,
  d0 exp(lambda_1 tau) << the attractor's size, and large enough that the integration noise,
  which differs between the two runs (the adaptive step sequences differ a little, and each
  located switch adds the noise floor below), stays small against it. Measured on the PIP in
  region II (Omega_0 = 2.5 Omega_ld, tau = 0.5, DOPRI5 rtol 1e-10), interval by interval along
  one reference against the tangent map: d0 = 1e-9 and 1e-8 are visibly noisy at intervals with
  many switches (growth rates off by up to 100 %), d0 = 1e-7 in a few intervals, d0 = 1e-6 and
  1e-5 agree with the tangent map to ~1e-4, and d0 = 1e-5 starts to feel the nonlinearity. The
  default is therefore d0 = 1e-6 (the mean rate over 100 intervals then agrees with the
  variational one to 4e-4 relative). Fixed-step RK4 *without* event location is unsuitable across
  switches of a discontinuous vector field: when one trajectory's stage lands on the other side
  of the surface, the step maps differ by h |f+ - f-| >> d0 and a single such step spoils the
  estimate. Use ``method="dopri5"`` (located switches) for models with contact.
- The noise floor. Each located switch is placed to the rounding level of the time, about
  16 eps |t|, and the jump of the vector field turns that into a state error of about
  16 eps |t| |f+ - f-| per switch, independently in the two runs. Late in a long run (|t| ~ 1e3)
  and with a few switches per interval this is ~1e-10, and a separation d0 of that size would
  measure noise (the estimate then grows as d0 shrinks). Each interval is therefore integrated
  in a time frame shifted back to the start of the drive period (``METADATA["drive"]``: t is
  reduced modulo 2 pi / p[frequency] and the listed angle states by the same number of 2 pi;
  an autonomous model, ``drive`` None, starts every interval at t = 0). The symmetry is exact,
  so the frames differ only by rounding, the same for both trajectories; |t| and the angles stay
  O(period) and the floor drops to ~1e-13. Kernels without METADATA run in absolute time.
- tau is one renormalization interval; a fraction of the shortest period of the motion to a
  few of them. For fixed-step runs it is rounded to a whole number of steps.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipsym.dynamics.statistics import BlockEstimate, blocking, running_mean
from pipsym.integrate import integrate
from pipsym.kernels import Kernel, load
from pipsym.plugins import carry_drive_phase, drive_frequency, family_of, kernel_metadata

__all__ = ["TwoTrajectoryResult", "two_trajectory"]


@dataclass
class TwoTrajectoryResult:
    """The largest Lyapunov exponent by the two-trajectory method.

    Attributes
    ----------
    lambda1 : float
        The estimate: mean log growth per unit time over the measurement window.
    stderr : float
        Its standard error from automated blocking of the per-interval rates.
    independent : bool
        False when the blocking never reached independent blocks (run too short for a
        reliable error bar).
    rates : ndarray (N,)
        Per-interval growth rates r_i = log(|d_i| / d0) / tau.
    t_running, running : ndarray (N,)
        The time at the end of each interval and the running estimate there.
    reference : ndarray (N + 1, N_STATES)
        The reference state at the start of each interval (and at the end of the last), at the
        times t_running[0] - tau, t_running: to evaluate another estimator (e.g. the tangent
        map) along exactly this trajectory.
    separation : ndarray (N, N_STATES)
        The unit separation direction at the start of each interval.
    tau, d0 : float
        Renormalization interval and initial separation used.
    t_final, y_final : float, ndarray
        End of the reference trajectory.
    method : str
    blocks : BlockEstimate
        The blocking analysis behind ``stderr``.
    options : dict
        The integrator options of the run.
    """

    lambda1: float
    stderr: float
    independent: bool
    rates: np.ndarray
    t_running: np.ndarray
    running: np.ndarray
    reference: np.ndarray
    separation: np.ndarray
    tau: float
    d0: float
    t_final: float
    y_final: np.ndarray
    method: str
    blocks: BlockEstimate
    options: dict = field(default_factory=dict)

    @property
    def n_intervals(self) -> int:
        return int(self.rates.size)

    def to_xarray(self) -> Any:
        """The running estimate and the rates as an ``xarray.Dataset`` (attributes: results)."""
        import xarray as xr

        return xr.Dataset(
            {"running": ("t", self.running), "rate": ("t", self.rates)},
            coords={"t": self.t_running},
            attrs={"lambda1": self.lambda1, "stderr": self.stderr,
                   "independent": int(self.independent), "tau": self.tau, "d0": self.d0,
                   "method": self.method, "estimator": "two-trajectory"},
        )


def _float(name: str, value: Any, low: float, *, inclusive: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number") from None
    ok = math.isfinite(v) and (v >= low if inclusive else v > low)
    if not ok:
        raise ValueError(f"{name} = {value!r} is out of range: allowed "
                         f"{'[' if inclusive else '('}{low:g}, inf)")
    return v


def _direction(n: int, direction: Any, seed: int | None) -> np.ndarray:
    if direction is None:
        d = np.random.default_rng(seed).standard_normal(n)
    else:
        d = np.asarray(direction, dtype=np.float64)
        if d.shape != (n,) or not np.all(np.isfinite(d)):
            raise ValueError(f"direction must be {n} finite numbers, got shape {d.shape}")
    norm = float(np.linalg.norm(d))
    if norm == 0.0:
        raise ValueError("direction must not be the zero vector")
    return d / norm


def _time_frame(k: Kernel, p: np.ndarray) -> tuple[float, tuple[int, ...]] | None:
    """(drive frequency, angle state indices) of the kernel's declared time-shift symmetry:
    frequency 0 for an autonomous kernel; None for a kernel without METADATA (no shift)."""
    if getattr(k.module, "METADATA", None) is None:
        return None
    drive = kernel_metadata(k)["drive"]
    angles = tuple(k.state_names.index(a) for a in (drive or {}).get("angle_states", ()))
    return drive_frequency(k, p), angles


def _shifted(t: float, y: np.ndarray, frame: tuple[float, tuple[int, ...]] | None
             ) -> tuple[float, np.ndarray]:
    """The state in the frame whose time is t reduced by whole drive periods (module notes)."""
    if frame is None:
        return t, y
    omega, angles = frame
    ys, ts = carry_drive_phase(y, t, omega, omega, angles)
    return ts, ys


def two_trajectory(
    kernel: Kernel | str | Any,
    params: np.ndarray | Mapping[str, float] | None = None,
    y0: np.ndarray | None = None,
    *,
    t_end: float,
    t_transient: float = 0.0,
    t0: float = 0.0,
    renorm_dt: float = 1.0,
    d0: float = 1e-6,
    method: str = "dopri5",
    dt: float | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    adaptive: bool = True,
    events: bool | str | None = None,
    direction: np.ndarray | None = None,
    seed: int | None = 0,
) -> TwoTrajectoryResult:
    """Largest Lyapunov exponent from a reference and a renormalized perturbed trajectory.

    Parameters
    ----------
    kernel : Kernel, variant name or kernel module
        The model (any kernel following the contract).
    params : array_like (N_PARAMS,), mapping or None
        Parameters in PARAM_NAMES order, or by name over the kernel's defaults (None: the
        defaults), validated by the kernel's family (:mod:`pipsym.plugins`).
    y0 : array_like (N_STATES,), optional
        Initial state at ``t0`` (default: the family's default state).
    t_end : float
        End of the measurement window (absolute time), > t_transient.
    t_transient : float
        The reference trajectory alone runs from t0 to here first (absolute time; before t0:
        no transient).
    t0 : float
        Start time.
    renorm_dt : float
        Renormalization interval tau (> 0; rounded to a whole number of steps ``dt`` for
        fixed-step runs, and so that the window holds a whole number of intervals).
    d0 : float
        Separation after each renormalization (Euclidean norm in the state space), > 0.
    method, dt, rtol, atol, adaptive, events
        Passed to :func:`pipsym.integrate.integrate` for both trajectories.
    direction : array_like, optional
        Initial separation direction (default: a random unit vector from ``seed``).
    seed : int or None
        Seed of the random initial direction.

    Returns
    -------
    TwoTrajectoryResult

    Raises
    ------
    pipsym.ParameterError
        For unknown, missing or out-of-range parameters (named).
    ValueError
        For other arguments out of range (named), and when the separation vanishes (d0 below the
        rounding level of the state) or overflows.
    pipsym.integrate.SimulationError
        When either trajectory fails (blow-up, step-size underflow).
    """
    k = load(kernel)
    family = family_of(k)
    p = family.build_params(k, params)
    y = k.check_state(family.default_state(k, p) if y0 is None else y0).copy()
    t_start = float(t0)
    t_tr = max(_float("t_transient", t_transient, -math.inf), t_start)
    t_stop = _float("t_end", t_end, t_tr)
    dist0 = _float("d0", d0, 0.0)
    n_int, tau, dt = _intervals(method, adaptive, dt, _float("renorm_dt", renorm_dt, 0.0),
                                t_stop - t_tr)
    kw = dict(method=method, dt=dt, rtol=rtol, atol=atol, adaptive=adaptive, events=events,
              outputs=False, max_samples=0, max_events=0, raise_on_failure=True)
    if t_tr > t_start:
        y = integrate(k, y, p, (t_start, t_tr), **kw).y_final.copy()
    sep = dist0 * _direction(k.n_states, direction, seed)
    growth, reference, directions, y = _renormalized_pairs(k, p, y, sep, t_tr, tau, n_int,
                                                           dist0, kw)
    return _result(growth, reference, directions, y, t_tr, tau, dist0, method,
                   {"dt": dt, "rtol": rtol, "atol": atol, "adaptive": adaptive,
                    "events": events, "seed": seed})


def _intervals(method: str, adaptive: bool, dt: float | None, tau: float, span: float
               ) -> tuple[int, float, float | None]:
    """``(n_int, tau, dt)``: the number and length of the renormalization intervals (a whole
    number of them in the window, each a whole number of fixed steps) and the fixed step."""
    fixed = method == "rk4" or not adaptive
    if fixed:
        if dt is None:
            raise ValueError(f"method {method!r} with a fixed step needs dt")
        h = _float("dt", dt, 0.0)
        tau = max(1, round(tau / h)) * h
    n_int = max(1, round(span / tau))
    tau = span / n_int
    if fixed:
        dt = tau / max(1, round(tau / h))
    return n_int, tau, dt


def _renormalized_pairs(k: Kernel, p: np.ndarray, y: np.ndarray, sep: np.ndarray,
                        t_tr: float, tau: float, n_int: int, dist0: float, kw: dict
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The reference and the perturbed trajectory over ``n_int`` intervals of length tau from
    (t_tr, y), the separation rescaled to ``dist0`` after each (module docstring). Returns the
    log growth per interval, the reference states at the interval ends (with the start), the
    unit separation at each interval's start, and the final reference state."""
    growth = np.empty(n_int)
    reference = np.empty((n_int + 1, k.n_states))
    directions = np.empty((n_int, k.n_states))
    reference[0] = y
    t = t_tr
    frame = _time_frame(k, p)
    for i in range(n_int):
        directions[i] = sep / dist0
        t_next = t_tr + (i + 1) * tau
        ts, ys = _shifted(t, y, frame)
        ref = integrate(k, ys, p, (ts, ts + tau), **kw)
        per = integrate(k, ys + sep, p, (ts, ts + tau), **kw)
        diff = per.y_final - ref.y_final
        dist = float(np.linalg.norm(diff))
        if not (dist > 0.0 and math.isfinite(dist)):
            raise ValueError(
                f"{k.name}: the separation became {dist!r} at t = {t_next:.10g}: d0 = {dist0:g}"
                " is below the rounding level of the state (increase d0) or the perturbed "
                "trajectory left the linear regime (decrease d0 or renorm_dt)")
        growth[i] = math.log(dist / dist0)
        sep = diff * (dist0 / dist)
        y = ref.y_final + (y - ys)
        reference[i + 1] = y
        t = t_next
    return growth, reference, directions, y


def _result(growth: np.ndarray, reference: np.ndarray, directions: np.ndarray,
            y: np.ndarray, t_tr: float, tau: float, dist0: float, method: str,
            options: dict) -> TwoTrajectoryResult:
    """The estimate, its blocked error bar and the running mean from the interval growths."""
    n_int = growth.size
    rates = growth / tau
    blocks = blocking(rates, min_blocks=8 if n_int >= 32 else 4) if n_int >= 8 else None
    t_run = t_tr + tau * np.arange(1, n_int + 1)
    lam = float(growth.sum() / (n_int * tau))
    if blocks is None:
        blocks = BlockEstimate(lam, math.nan, math.nan, math.nan, n_int, 1, False,
                               np.array([math.nan]))
    return TwoTrajectoryResult(
        lambda1=lam, stderr=blocks.stderr, independent=blocks.independent, rates=rates,
        t_running=t_run, running=running_mean(rates), reference=reference,
        separation=directions, tau=tau, d0=dist0, t_final=t_tr + n_int * tau,
        y_final=y, method=method, blocks=blocks, options=options)
