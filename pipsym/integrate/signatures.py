"""The kernel contract's function signatures as numba types: the argument tuples each kernel
function is compiled for (validate.check_kernel_function) and the first-class function types
the compiled drivers take them as (driver.py, tangent_loop.py)."""

from numba import types

__all__ = ["JAC_ARGS", "JAC_FN", "JVP_ARGS", "JVP_FN", "KERNEL_ARGS", "KERNEL_FN",
           "RHS_JVP_ARGS", "RHS_JVP_FN", "RHS_OUT_ARGS", "RHS_OUT_FN"]

_F8 = types.float64
_A1 = types.Array(_F8, 1, "C")
_A2 = types.Array(_F8, 2, "C")
KERNEL_ARGS = (_F8, _A1, _A1, _A1)
JAC_ARGS = (_F8, _A1, _A1, _A2)
RHS_OUT_ARGS = (_F8, _A1, _A1, _A1, _A1)
JVP_ARGS = (_F8, _A1, _A1, _A2, _A2)  # jvp(t, y, p, Z, out) -> tr J (the tangent product)
RHS_JVP_ARGS = (_F8, _A1, _A1, _A2, _A1, _A2)  # rhs_jvp(t, y, p, Z, dy, out) -> tr J
KERNEL_FN = types.FunctionType(types.void(*KERNEL_ARGS))
JAC_FN = types.FunctionType(types.void(*JAC_ARGS))
RHS_OUT_FN = types.FunctionType(types.void(*RHS_OUT_ARGS))
JVP_FN = types.FunctionType(_F8(*JVP_ARGS))
RHS_JVP_FN = types.FunctionType(_F8(*RHS_JVP_ARGS))
