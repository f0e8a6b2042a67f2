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

# numba's wrapper-address protocol (numba.experimental.function_type's documented extension
# point for first-class functions) and its address lookup for a dispatcher
from numba.experimental.function_type import WrapperAddressProtocol, _get_wrapper_address
from numba.extending import typeof_impl

# absolute import: tests/test_compile_cache.py runs a copy of this package under another name
from pipsym.validation import ParameterError, check_int, check_real

from .signatures import JAC_ARGS, JVP_ARGS, KERNEL_ARGS, RHS_JVP_ARGS, RHS_OUT_ARGS

_CHECKED_FUNCS: dict[int, KernelFunction] = {}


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


@numba.njit(cache=True)
def no_rhs_jvp(t, y, p, Z, dy, out):  # pragma: no cover - placeholder (TCONFIG.rhs_jvp = 0)
    return np.nan


def kernel_module(kernel: Any) -> Any:
    """The kernel module of ``kernel`` (a module, or an object with ``.module``), checked for
    the contract's required attributes."""
    mod = getattr(kernel, "module", kernel)
    for name in ("rhs", "events", "outputs", "STATE_NAMES"):
        if not hasattr(mod, name):
            raise TypeError(f"{kernel!r} is not a kernel module: it has no attribute {name!r}")
    return mod


class KernelFunction(WrapperAddressProtocol):
    """A checked kernel function as the compiled drivers receive it: numba's wrapper-address
    protocol, with the address of the compiled function resolved once.

    The drivers take the kernel's functions as first-class functions (``types.FunctionType``).
    Passed as a numba dispatcher, each one is looked up again at every call (its compile
    result for the signature, then its wrapper's address): about 15 us a function, 10
    functions a call, most of the 0.36 ms a short ``integrate`` call cost. An object with
    ``__wrapper_address__`` is typed from :meth:`signature` and unboxed by reading the
    address, so the lookup is done once per kernel function here. It keeps the dispatcher
    (and so the compiled code) alive. Calls through it go through the function's C wrapper
    (a dispatcher also hands numba its internal entry point): measured side by side on 5e5
    RK4 steps of the PIP, 248.1 against 247.1 ns per step (median of 15 alternating rounds).
    """

    __slots__ = ("address", "dispatcher", "fntype", "sig")

    def __init__(self, dispatcher: Any, sig: Any) -> None:
        self.dispatcher = dispatcher
        self.sig = sig
        self.address = _get_wrapper_address(dispatcher, sig)
        self.fntype = types.FunctionType(sig)

    def __wrapper_address__(self) -> int:
        return self.address

    def signature(self) -> Any:
        return self.sig


@typeof_impl.register(KernelFunction)
def _typeof_kernel_function(val: KernelFunction, c: Any) -> Any:
    """Its first-class function type, built once (numba's generic rule for the protocol
    builds a new ``FunctionType`` from the signature at every call)."""
    return val.fntype


def check_kernel_function(func: Any, name: str, args: tuple = KERNEL_ARGS) -> KernelFunction:
    """Compile (or load) the kernel function for the contract signature ``args``, check it,
    and return it as the drivers take it (:class:`KernelFunction`; cached per function)."""
    key = id(func)
    done = _CHECKED_FUNCS.get(key)
    if done is not None and done.dispatcher is func:
        return done
    if not hasattr(func, "compile") or not hasattr(func, "overloads"):
        raise TypeError(
            f"kernel function {name!r} must be numba-compiled (@numba.njit), got {func!r}"
        )
    last = {JAC_ARGS: "out: float64[:, ::1]", JVP_ARGS: "Z: float64[:, ::1], out: float64[:, ::1]",
            RHS_JVP_ARGS: "Z: float64[:, ::1], dy: float64[::1], out: float64[:, ::1]",
            RHS_OUT_ARGS: "dy: float64[::1], out: float64[::1]"}.get(args, "out: float64[::1]")
    returns = types.float64 if args in (JVP_ARGS, RHS_JVP_ARGS) else types.none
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
    done = _CHECKED_FUNCS[key] = KernelFunction(func, cres.signature)
    return done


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
        return (check_kernel_function(no_jac, "events_jac", JAC_ARGS),
                check_kernel_function(mod.events, "events"))
    return check_kernel_function(ej, "events_jac", JAC_ARGS), check_kernel_function(ed, "events_dt")


def kernel_jvp(mod: Any) -> tuple[Any, int]:
    """The kernel's fused tangent product ``jvp`` and 1, or a placeholder and 0 (a module
    without ``HAS_JVP``: the loop multiplies ``jac``'s matrix instead)."""
    if not getattr(mod, "HAS_JVP", False):
        return check_kernel_function(no_jvp, "jvp", JVP_ARGS), 0
    return check_kernel_function(mod.jvp, "jvp", JVP_ARGS), 1


def kernel_rhs_jvp(mod: Any) -> tuple[Any, int]:
    """The kernel's ``rhs_jvp`` (rhs and J Z at one point) and 1, or a placeholder and 0 (a
    module without ``HAS_RHS_JVP``: the tangent loop calls ``rhs`` and ``jvp`` apart)."""
    if not getattr(mod, "HAS_RHS_JVP", False):
        return check_kernel_function(no_rhs_jvp, "rhs_jvp", RHS_JVP_ARGS), 0
    return check_kernel_function(mod.rhs_jvp, "rhs_jvp", RHS_JVP_ARGS), 1


def rosenbrock_jacobian(mod: Any, jac: Any) -> tuple[Any, int]:
    """What a Rosenbrock method's ``jac`` slot takes, and CONFIG.jac_dt: the kernel's
    ``jac_dt`` and ``1 + SECOND_ORDER_HALF`` (a module with ``HAS_JAC_DT``: J and the time
    derivative f_t in one pass, structural nonzeros only, and J's second-order structure known
    statically), or its checked ``jac`` and 0 (f_t is then a forward difference of rhs and the
    structure is read off J: pipsym.integrate.rosenbrock)."""
    if not getattr(mod, "HAS_JAC_DT", False):
        return jac, 0
    jac_dt = check_kernel_function(mod.jac_dt, "jac_dt", JAC_ARGS)
    n = len(mod.STATE_NAMES)
    half = getattr(mod, "SECOND_ORDER_HALF", None)
    if half not in (0, n // 2) or isinstance(half, bool) or (half and 2 * half != n):
        raise TypeError(f"kernel {getattr(mod, 'VARIANT', mod.__name__)!r}: SECOND_ORDER_HALF "
                        f"must be 0 or N_STATES / 2 = {n / 2:g}, got {half!r}")
    return jac_dt, 1 + int(half)
