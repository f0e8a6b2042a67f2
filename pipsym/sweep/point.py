"""One sweep point, run in a worker: plain data in (a task), plain data out (its reductions).

Per point (compiled observers of :func:`pipsym.integrate.integrate`): running extrema and time
means of every state and output (``y_stats``, ``out_stats``), the mean rates of the angle
outputs (``angle_rate``), Poincare samples (stroboscopic at the drive period, or a section such
as dy_r = 0 upward), and, from a fixed number of decimated samples (so the memory per point is
O(1) in the run length), amplitude spectra of chosen states (a drive angle as its deviation
from the drive, e.g. psi - Omega_0 tau) resampled on a fixed frequency grid (``spectrum``: the
maximum of the FFT bins that fall in each grid cell, so peaks survive) and their strongest
peaks (``peaks``), in the family's frequency unit. The kernel's family adds its own numbers
(:meth:`pipsym.plugins.Family.reductions`; the PIP: ``mean_whirl``, ``rr_max``).

Where a point starts is derived by :func:`start_task` from the previous point's result with the
family's ``carry_state``, in the parent (local executors) and in Dask workers (chained tasks)
alike, so every executor gives the same numbers (bitwise for RK4).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .. import analysis
from ..dynamics.chaos import chaos_fill, chaos_reductions
from ..integrate import integrate
from ..plugins import family_of
from ..validation import ParameterError
from .kernel_ref import cached_kernel

__all__ = ["STATUS_ERROR", "STATUS_INVALID", "bin_spectrum", "failed_result", "run_chained",
           "run_point", "start_task", "warmup"]

STATUS_INVALID = -2
"""Stored status of a point whose parameters are invalid (not run; the message says why)."""
STATUS_ERROR = -3
"""Stored status of a point whose run raised (the message names the exception)."""


def bin_spectrum(omega: np.ndarray, amp: np.ndarray, omega_max: float, n: int) -> np.ndarray:
    """An amplitude spectrum on the grid of ``n`` points on [0, omega_max]: the maximum of the
    bins in each cell (peaks survive), linear interpolation in empty cells."""
    grid = np.linspace(0.0, omega_max, n)
    step = grid[1] - grid[0]
    idx = np.floor(omega / step + 0.5).astype(np.int64)
    keep = idx < n
    out = np.full(n, -1.0)
    np.maximum.at(out, idx[keep], amp[keep])
    empty = out < 0
    if np.any(empty):
        out[empty] = np.interp(grid[empty], omega, amp, right=0.0)
    return out


def _spectra(task: Mapping[str, Any], names: tuple[str, ...], raw: Any
             ) -> tuple[np.ndarray, np.ndarray]:
    specs = task["spectra"]
    spec = np.zeros((len(specs), task["n_omega"]), dtype=np.float32)
    peaks = np.full((len(specs), task["n_peaks"], 2), np.nan)
    ts = raw.t
    if ts.size < 16 or raw.status < 0:
        return spec, peaks
    unit = task["omega_unit"]
    for i, var in enumerate(specs):
        x = raw.y[:, names.index(var)]
        if var in task["drive_angles"]:
            x = x - task["drive_frequency"] * ts
        s = analysis.spectrum(ts, x)
        spec[i] = bin_spectrum(s.omega / unit, s.amplitude, task["omega_max"], task["n_omega"])
        for j, om in enumerate(analysis.dominant_frequencies(s, n=task["n_peaks"])):
            peaks[i, j, 0] = om / unit
            peaks[i, j, 1] = s.amplitude[int(np.argmin(np.abs(s.omega - om)))]
    return spec, peaks


def run_point(task: Mapping[str, Any]) -> dict[str, Any]:
    """Integrate one sweep point and reduce it to the stored quantities.

    ``task`` is plain data (built by :class:`pipsym.sweep.SweepPlan` and :func:`start_task`):
    ``variant`` (a kernel reference), ``p``, ``y0``, ``t0``, ``t_end``, ``t_obs``, ``method``,
    ``dt``, ``poincare``, ``max_poincare``, ``dt_out``, ``max_samples``, ``spectra``,
    ``omega_unit``, ``omega_max``, ``n_omega``, ``n_peaks``, ``drive_frequency``,
    ``drive_angles``, ``options``. Safe to pickle and to run on any worker.

    Never raises for a bad point: status 0 or 1 (reached the end, terminal event), -1 (the
    integrator stopped: blow-up, runaway; its message), -2 (invalid parameters, not run:
    ``task["error"]``), -3 (the run raised: the exception's type and message).
    """
    t_start = time.perf_counter()
    c_start = time.thread_time()
    kernel = cached_kernel(task["variant"])
    if task.get("error"):
        return failed_result(kernel, task, STATUS_INVALID, task["error"], t_start, c_start)
    try:
        raw = integrate(
            kernel, task["y0"], task["p"], (task["t0"], task["t_end"]), method=task["method"],
            dt=task["dt"], t_transient=task["t_obs"], dt_out=task["dt_out"],
            max_samples=task["max_samples"], poincare=task["poincare"],
            max_poincare=max(task["max_poincare"], 1), **task["options"],
        )
        return _reduce(kernel, task, raw, t_start, c_start)
    except Exception as err:  # noqa: BLE001 - a failing point is stored, the sweep goes on
        return failed_result(kernel, task, STATUS_ERROR, f"{type(err).__name__}: {err}",
                             t_start, c_start)


def failed_result(kernel: Any, task: Mapping[str, Any], status: int, message: str,
                  t_start: float, c_start: float) -> dict[str, Any]:
    """The stored result of a point that did not run to the end: fill values, its status
    and message."""
    n, n_out, n_s = kernel.n_states, len(kernel.output_names), len(task["spectra"])
    res = {
        "status": int(status), "message": str(message),
        "y_stats": np.full((3, n), np.nan), "out_stats": np.full((3, n_out), np.nan),
        "angle_rate": np.full(len(kernel.angle_outputs), np.nan),
        "y_final": np.full(n, np.nan),
        "clock": np.array([float(task.get("t0", 0.0)), np.nan, 0.0]),
        "poincare": np.full((task["max_poincare"], n), np.nan),
        "spectrum": np.full((n_s, task["n_omega"]), np.nan, dtype=np.float32),
        "peaks": np.full((n_s, task["n_peaks"], 2), np.nan),
    }
    for name, (_, shape, dtype, fill) in family_of(kernel).reduction_layout(kernel).items():
        res[name] = np.full(shape, fill, dtype=dtype)
    res.update(chaos_fill(task.get("chaos")))
    res["elapsed"] = time.perf_counter() - t_start
    res["cpu"] = time.thread_time() - c_start
    return res


def _reduce(kernel: Any, task: Mapping[str, Any], raw: Any, t_start: float, c_start: float
            ) -> dict[str, Any]:
    n = kernel.n_states
    n_out = len(kernel.output_names)
    out_stats = (np.vstack([raw.out_min, raw.out_max, raw.out_mean]) if n_out
                 else np.empty((3, 0)))
    P = task["max_poincare"]
    pc = np.full((P, n), np.nan)
    k = min(P, raw.poincare_y.shape[0])
    if k:
        pc[:k] = raw.poincare_y[:k]
    spec, peaks = _spectra(task, kernel.state_names, raw)
    rates = np.full(len(kernel.angle_outputs), np.nan)
    for i, idx in enumerate(kernel.angle_outputs):
        if idx in raw.angle_index:
            rates[i] = raw.angle_rate[raw.angle_index.index(idx)]
    res = {
        "status": int(raw.status),
        "message": raw.message,
        "y_stats": np.vstack([raw.y_min, raw.y_max, raw.y_mean]),
        "out_stats": out_stats,
        "angle_rate": rates,
        "y_final": np.asarray(raw.y_final, dtype=float).copy(),
        "clock": np.array([task["t0"], raw.t_final, raw.n_steps], dtype=float),
        "poincare": pc,
        "spectrum": spec,
        "peaks": peaks,
    }
    res.update(family_of(kernel).reductions(kernel, raw, np.asarray(task["p"])))
    res.update(chaos_reductions(kernel, task, raw))
    res["elapsed"] = time.perf_counter() - t_start
    res["cpu"] = time.thread_time() - c_start  # not stored: CPU seconds of this point
    return res


_SPEC_ONLY = ("y_init", "first", "transient", "window", "p_prev", "restart")


def start_task(prev: Mapping[str, Any] | None, spec: Mapping[str, Any]) -> dict[str, Any]:
    """The task of a point from its static ``spec`` and the previous point's result ``prev``
    (None for the first point of a line): a fresh start from the line's initial condition, or
    the family's ``carry_state`` of the previous final state. The same function runs in the
    parent (local executors) and in the Dask workers (chained tasks), so both give the same
    numbers."""
    fresh = prev is None
    if not fresh:
        y_prev = np.asarray(prev["y_final"], dtype=float)
        failed = int(prev["status"]) < 0
        fresh = not np.all(np.isfinite(y_prev)) or (failed and bool(spec["restart"]))
    if fresh:
        y0, t0, transient = np.array(spec["y_init"], dtype=float), 0.0, spec["first"]
    else:
        kernel = cached_kernel(spec["variant"])
        y0, t0 = family_of(kernel).carry_state(kernel, y_prev, float(prev["clock"][1]),
                                               np.asarray(spec["p_prev"]),
                                               np.asarray(spec["p"]))
        transient = spec["transient"]
    task = {k: v for k, v in spec.items() if k not in _SPEC_ONLY}
    t_obs = t0 + transient
    task.update(y0=np.asarray(y0, dtype=float), t0=float(t0), t_obs=float(t_obs),
                t_end=float(t_obs + spec["window"]))
    return task


def run_chained(prev: Mapping[str, Any] | None, spec: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`run_point` of ``start_task(prev, spec)`` (a Dask task that depends on the task of
    the previous point of its line)."""
    return run_point(start_task(prev, spec))


def warmup(variants: Iterable[str]) -> None:
    """Compile (or load from numba's cache) the integrator and the kernels of ``variants``
    (names or kernel references)."""
    for ref in variants:
        k = cached_kernel(ref)
        fam = family_of(k)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                p = fam.build_params(k, None)
        except ParameterError:  # a kernel without defaults: any vector compiles the same code
            p = np.ones(len(k.param_names))
        y = np.zeros(k.n_states)
        integrate(k, y, p, (0.0, 0.01), method="rk4", dt=0.001, dt_out=0.005,
                  max_samples=4, poincare=("section", 0, 1), max_poincare=2)


def worker_init(variants: Iterable[str]) -> None:  # pragma: no cover - runs in workers
    """Initializer of local worker processes: quiet warnings, warm kernels."""
    warnings.simplefilter("ignore")
    warmup(list(variants))


