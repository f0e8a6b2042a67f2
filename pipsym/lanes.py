"""Ensembles in lockstep: RK4 of ``L`` trajectories at once with the emitted lane kernel (SIMD).

``pipsym derive`` writes, next to every kernel module ``<dir>/<name>.py``, its *lane module*
``<dir>/lanes/<name>.py`` (:mod:`pipsym.derive.emit_lanes`): for each lane count ``L`` of
:data:`LANE_COUNTS`, ``rhs_<L>(t, y, p, out)`` -- the kernel's right-hand side printed from the
same CSE'd SymPy expressions for ``L`` trajectories that share the time ``t`` -- and the RK4
driver ``rk4_<L>(t0, y0, p, dt, n)``. Lane ``l`` of state ``i`` is ``y[i * L + l]`` in a flat
float64 array (an ``(n, L)`` C-ordered block, lanes innermost; parameters ``p[k * L + l]``).

The lane loop is the rhs' only loop, ``L`` a literal, and the Piecewise and ``sign`` switches
are branch-free selects, so LLVM vectorizes it across lanes; each lane performs the scalar
kernel's IEEE operations in the same order, so a lane reproduces the scalar ``rhs`` and RK4 bit
for bit. Measured (``benchmarks/bench_lockstep.py``): about 2.8x the per-core RK4 throughput of
the scalar loop on the Fig. 8 workload at L = 16.

This module only finds, checks and runs lane modules: nothing is built or rewritten at run
time. A kernel without a lane module (hand-written, or emitted by an older pipsym) or with one
made for another version of the kernel has none: :func:`lanes_unavailable` says why, and the
sweep executor (:mod:`pipsym.sweep.lockstep`) then runs on the scalar path with that message.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

import numpy as np

from .kernels import Kernel, KernelError, load
from .validation import ParameterError

__all__ = ["LANE_COUNTS", "LanesUnavailable", "lane_block", "lane_module", "lanes_unavailable",
           "run_lanes"]

LANE_COUNTS = (16, 32)
"""The lane counts ``pipsym derive`` emits (``pipsym.derive.emit_lanes.LANE_COUNTS``). LLVM
vectorizes the lane loop from 16 on; 16 is the sweep executor's choice."""

_BODY_HASH = re.compile(r"^Body hash: +([0-9a-f]{64})$", re.M)
_MODULES: dict[str, ModuleType] = {}


class LanesUnavailable(KernelError):
    """A kernel has no usable lane module (the message says why and what to do)."""


def _lane_path(kernel: Kernel) -> Path | None:
    file = getattr(kernel.module, "__file__", None)
    return None if file is None else Path(file).parent / "lanes" / Path(file).name


def lanes_unavailable(kernel: Kernel | str) -> str | None:
    """Why ``kernel`` has no usable lane module, or None when :func:`lane_module` finds one."""
    try:
        lane_module(kernel)
    except LanesUnavailable as exc:
        return str(exc)
    return None


def lane_module(kernel: Kernel | str) -> ModuleType:
    """The emitted lane module of ``kernel`` (imported once per process).

    Raises
    ------
    LanesUnavailable
        When there is no ``lanes/<name>.py`` next to the kernel module, or it was made for
        another version of the kernel (its ``KERNEL_BODY_HASH`` is not the kernel's body hash).
    """
    kernel = kernel if isinstance(kernel, Kernel) else load(kernel)
    path = _lane_path(kernel)
    hint = "run `pipsym derive` (or `pipsym derive --model FILE --out DIR`) to emit it"
    if path is None or not path.is_file():
        raise LanesUnavailable(f"kernel {kernel.name!r} has no lane kernel (no {path}); {hint}")
    key = str(path)
    if key not in _MODULES:
        name = f"{kernel.module.__name__.rpartition('.')[0] or 'pipsym_lanes'}.lanes.{path.stem}"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        sys.modules[name] = module
        spec.loader.exec_module(module)  # type: ignore[union-attr]
        _MODULES[key] = module
    module = _MODULES[key]
    stamp = _BODY_HASH.search(kernel.module.__doc__ or "")
    if stamp is None or getattr(module, "KERNEL_BODY_HASH", None) != stamp.group(1):
        raise LanesUnavailable(f"the lane kernel {path} was made for another version of kernel "
                               f"{kernel.name!r}; {hint}")
    return module


def lane_block(rows: np.ndarray, lanes: int) -> np.ndarray:
    """(k, width) per-trajectory rows -> flat (width, lanes) block, padded with row 0."""
    k = rows.shape[0]
    if k < lanes:
        rows = np.vstack([rows, np.repeat(rows[:1], lanes - k, axis=0)])
    return np.ascontiguousarray(rows.T).ravel()


def run_lanes(kernel: Kernel | str, y0: np.ndarray, p: np.ndarray, t0: float, dt: float,
              n_steps: int, lanes: int = 16) -> np.ndarray:
    """RK4 of ``k`` trajectories in lockstep, ``lanes`` at a time.

    Parameters
    ----------
    kernel : Kernel or str
        The model (with an emitted lane module, :func:`lane_module`).
    y0 : ndarray, shape (k, n_states)
        Initial states, one row per trajectory.
    p : ndarray, shape (k, n_params)
        Parameter vectors, one row per trajectory.
    t0, dt : float
        The common initial time and step.
    n_steps : int
        Number of steps.
    lanes : int
        Lanes per block (:data:`LANE_COUNTS`); the last block is padded with its first row.

    Returns
    -------
    ndarray, shape (k, n_states)
        The states after ``n_steps`` steps, each equal bit for bit to a scalar RK4 run of the
        same statements (``k1 = f(t, y)`` ... ``y += h/6 (k1 + 2 (k2 + k3) + k4)``).

    Raises
    ------
    ParameterError
        For a lane count not in :data:`LANE_COUNTS`, mismatched shapes, ``dt`` not > 0 or a
        negative step count.
    LanesUnavailable
        For a kernel without a (current) lane module.
    """
    if isinstance(lanes, bool) or lanes not in LANE_COUNTS:
        raise ParameterError(f"lanes = {lanes!r}: must be one of {LANE_COUNTS}")
    kernel = kernel if isinstance(kernel, Kernel) else load(kernel)
    y0 = np.atleast_2d(np.asarray(y0, dtype=float))
    p = np.atleast_2d(np.asarray(p, dtype=float))
    m = kernel.n_states
    if y0.shape[1] != m or p.shape[1] != len(kernel.param_names) or y0.shape[0] != p.shape[0]:
        raise ParameterError(f"run_lanes: y0 must be (k, {m}) and p (k, "
                             f"{len(kernel.param_names)}) with the same k, got {y0.shape} "
                             f"and {p.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise ParameterError(f"run_lanes: dt = {dt!r} must be a finite number > 0")
    if int(n_steps) != n_steps or n_steps < 0:
        raise ParameterError(f"run_lanes: n_steps = {n_steps!r} must be an integer >= 0")
    rk4 = getattr(lane_module(kernel), f"rk4_{int(lanes)}")
    out = np.empty_like(y0)
    for g in range(0, y0.shape[0], lanes):
        k = min(lanes, y0.shape[0] - g)
        yb = rk4(float(t0), lane_block(y0[g:g + k], lanes), lane_block(p[g:g + k], lanes),
                 float(dt), int(n_steps))
        out[g:g + k] = yb.reshape(m, lanes).T[:k]
    return out
