"""Validation helpers of the integrator's public API: the kernel contract and argument checks
whose errors name the argument, its value and the allowed range."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np
from numba import types

from .driver import JAC_ARGS, KERNEL_ARGS

_CHECKED_FUNCS: dict[int, Any] = {}


@numba.njit(cache=True)
def no_jac(t, y, p, out):  # pragma: no cover - placeholder for kernels without a jac
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            out[i, j] = np.nan


def kernel_module(kernel: Any) -> Any:
    """The kernel module of ``kernel`` (a module, or an object with ``.module``), checked for
    the contract's required attributes."""
    mod = getattr(kernel, "module", kernel)
    for name in ("rhs", "events", "outputs", "STATE_NAMES"):
        if not hasattr(mod, name):
            raise TypeError(f"{kernel!r} is not a kernel module: it has no attribute {name!r}")
    return mod


def check_kernel_function(func: Any, name: str, args: tuple = KERNEL_ARGS) -> None:
    """Compile (or load) the kernel function for the contract signature ``args`` and check it."""
    key = id(func)
    if _CHECKED_FUNCS.get(key) is func:
        return
    if not hasattr(func, "compile") or not hasattr(func, "overloads"):
        raise TypeError(
            f"kernel function {name!r} must be numba-compiled (@numba.njit), got {func!r}"
        )
    out = "float64[:, ::1]" if args == JAC_ARGS else "float64[::1]"
    try:
        func.compile(args)
    except Exception as exc:  # numba's typing errors are many classes
        raise TypeError(
            f"kernel function {name!r} does not compile for {name}(t: float64, y: float64[::1], "
            f"p: float64[::1], out: {out}): {exc}"
        ) from exc
    cres = func.overloads[args]
    if cres.signature.return_type != types.none:
        raise TypeError(
            f"kernel function {name!r} must write into out and return None, "
            f"it returns {cres.signature.return_type}"
        )
    _CHECKED_FUNCS[key] = func


def index_of(spec: Any, names: Sequence[str], what: str) -> int:
    if isinstance(spec, str):
        if spec not in names:
            raise ValueError(f"unknown {what} {spec!r}; known: {', '.join(names)}")
        return list(names).index(spec)
    if isinstance(spec, bool) or not isinstance(spec, int | np.integer):
        raise ValueError(f"{what} must be a name or an index, got {spec!r}")
    i = int(spec)
    if not 0 <= i < len(names):
        raise ValueError(f"{what} index {i} out of range 0..{len(names) - 1}")
    return i


def pos_float(name: str, value: Any, *, allow_zero: bool = False, allow_inf: bool = False
               ) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    ok = (v >= 0.0 if allow_zero else v > 0.0) and (math.isfinite(v) or (allow_inf and v > 0))
    if not ok:
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        if allow_inf:
            rng = rng.replace(")", "]")
        raise ValueError(f"{name} = {value!r} is out of range: allowed {rng}")
    return v


def count(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    return int(value)
