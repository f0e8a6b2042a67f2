"""Validation helpers of the integrator's public API: the kernel contract and argument checks
whose errors name the argument, its value and the allowed range.

The scalar checks are the runtime's one set, :mod:`pipsym.validation` (their errors are
:class:`~pipsym.validation.ParameterError`, a ``ValueError``); this module adds only what is
particular to the integrator: the kernel contract and state/event indices.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np
from numba import types

# absolute import: tests/test_compile_cache.py runs a copy of this package under another name
from pipsym.validation import ParameterError, check_int, check_real

from .driver import JAC_ARGS, JVP_ARGS, KERNEL_ARGS, RHS_OUT_ARGS

_CHECKED_FUNCS: dict[int, Any] = {}


@numba.njit(cache=True)
def no_jac(t, y, p, out):  # pragma: no cover - placeholder for kernels without a jac
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            out[i, j] = np.nan


@numba.njit(cache=True)
def no_rhs_outputs(t, y, p, dy, out):  # pragma: no cover - placeholder (CONFIG.fused = 0)
    for i in range(dy.shape[0]):
        dy[i] = np.nan


@numba.njit(cache=True)
def no_jvp(t, y, p, Z, out):  # pragma: no cover - placeholder (TCONFIG.fused_jvp = 0)
    return np.nan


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
    last = {JAC_ARGS: "out: float64[:, ::1]", JVP_ARGS: "Z: float64[:, ::1], out: float64[:, ::1]",
            RHS_OUT_ARGS: "dy: float64[::1], out: float64[::1]"}.get(args, "out: float64[::1]")
    returns = types.float64 if args == JVP_ARGS else types.none
    try:
        func.compile(args)
    except Exception as exc:  # numba's typing errors are many classes
        raise TypeError(
            f"kernel function {name!r} does not compile for {name}(t: float64, y: float64[::1], "
            f"p: float64[::1], {last}): {exc}"
        ) from exc
    cres = func.overloads[args]
    if cres.signature.return_type != returns:
        raise TypeError(
            f"kernel function {name!r} must write into out and return "
            f"{'tr J (a float)' if returns == types.float64 else 'None'}, "
            f"it returns {cres.signature.return_type}"
        )
    _CHECKED_FUNCS[key] = func


def index_of(spec: Any, names: Sequence[str], what: str) -> int:
    if isinstance(spec, str):
        if spec not in names:
            raise ParameterError(f"unknown {what} {spec!r}; known: {', '.join(names)}")
        return list(names).index(spec)
    if isinstance(spec, bool) or not isinstance(spec, int | np.integer):
        raise ParameterError(f"{what} must be a name or an index, got {spec!r}")
    i = int(spec)
    if not 0 <= i < len(names):
        raise ParameterError(f"{what} index {i} out of range 0..{len(names) - 1}")
    return i


def pos_float(name: str, value: Any, *, allow_zero: bool = False, allow_inf: bool = False
              ) -> float:
    """A real > 0 (>= 0 with ``allow_zero``; +inf allowed with ``allow_inf``), as float."""
    if allow_inf and isinstance(value, float | int | np.floating | np.integer) \
            and not isinstance(value, bool) and value == math.inf:
        return math.inf
    return check_real(name, value, low=0.0, low_inclusive=allow_zero, high_inclusive=False)


def count(name: str, value: Any) -> int:
    """A non-negative integer (not a bool), as int."""
    return check_int(name, value, 0)


def event_gradients(mod: Any, saltation: bool) -> tuple[Any, Any]:
    """The kernel's events_jac and events_dt (a tangent run's saltation matrices need them
    when the kernel has events; placeholders otherwise)."""
    ej = getattr(mod, "events_jac", None)
    ed = getattr(mod, "events_dt", None)
    m = len(getattr(mod, "EVENT_NAMES", ()))
    if ej is None or ed is None:
        if saltation and m > 0:
            raise ValueError(
                f"kernel {getattr(mod, 'VARIANT', mod.__name__)!r} has no events_jac/events_dt "
                "(kernel contract v2): the saltation matrices need them; re-emit the kernel "
                "or pass saltation=False")
        return no_jac, mod.events
    check_kernel_function(ej, "events_jac", JAC_ARGS)
    check_kernel_function(ed, "events_dt")
    return ej, ed


def kernel_jvp(mod: Any) -> tuple[Any, int]:
    """The kernel's fused tangent product ``jvp`` and 1, or a placeholder and 0 (a module
    without ``HAS_JVP``: the loop multiplies ``jac``'s matrix instead)."""
    if not getattr(mod, "HAS_JVP", False):
        return no_jvp, 0
    check_kernel_function(mod.jvp, "jvp", JVP_ARGS)
    return mod.jvp, 1


def rosenbrock_jacobian(mod: Any, jac: Any) -> tuple[Any, int]:
    """What a Rosenbrock method's ``jac`` slot takes, and CONFIG.jac_dt: the kernel's
    ``jac_dt`` and ``1 + SECOND_ORDER_HALF`` (a module with ``HAS_JAC_DT``: J and the time
    derivative f_t in one pass, structural nonzeros only, and J's second-order structure known
    statically), or its checked ``jac`` and 0 (f_t is then a forward difference of rhs and the
    structure is read off J: pipsym.integrate.rosenbrock)."""
    if not getattr(mod, "HAS_JAC_DT", False):
        return jac, 0
    check_kernel_function(mod.jac_dt, "jac_dt", JAC_ARGS)
    n = len(mod.STATE_NAMES)
    half = getattr(mod, "SECOND_ORDER_HALF", None)
    if half not in (0, n // 2) or isinstance(half, bool) or (half and 2 * half != n):
        raise TypeError(f"kernel {getattr(mod, 'VARIANT', mod.__name__)!r}: SECOND_ORDER_HALF "
                        f"must be 0 or N_STATES / 2 = {n / 2:g}, got {half!r}")
    return mod.jac_dt, 1 + int(half)
