"""The expression printer of the kernels: SymPy expressions as scalar Python for numba.

:class:`KernelPrinter` prints ``math`` functions, Piecewise/sign/Heaviside as conditional
expressions and small integer powers as products (:func:`integer_power`, the same text the C
anchor of the benchmarks prints, hence the same IEEE operations); :mod:`derive.emit` prints
every kernel function with it and :mod:`derive.emit_lanes` subclasses it for lane blocks.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["INTEGER_POWERS", "KernelPrinter", "half_integer_power", "integer_power"]


#: Integer exponents printed as products (with ``2``, ``-1`` and the square roots above):
#: a ``pow`` call costs a libm call and does not round like the product.
INTEGER_POWERS = (3, 4, -2, -3, -4)


def integer_power(base: str, n: int) -> str:
    """``base**n`` as a left-to-right product, ``1.0/(...)`` for ``n < 0`` (the same text, hence
    the same IEEE operations, in Python for numba and in C for the anchor)."""
    product = "*".join([f"({base})"] * abs(n))
    return f"({product})" if n > 0 else f"(1.0/({product}))"


def half_integer_power(base: str, k: int) -> str:
    """``base**(k/2)`` for odd k as ``base**((|k| - 1)/2) * sqrt(base)`` (its reciprocal for
    k < 0): a square root and products instead of a libm ``pow`` call (the Jacobian of a
    distance-dependent force has ``|d|**-3``, printed from ``(d^2)**(-3/2)``; ``pow`` cost as
    much as a quarter of the PIP kernel's ``jac``)."""
    factors = [f"({base})"] * ((abs(k) - 1) // 2) + [f"math.sqrt({base})"]
    product = "*".join(factors)
    return f"({product})" if k > 0 else f"(1.0/({product}))"


class KernelPrinter(PythonCodePrinter):
    """Scalar Python for numba: ``math`` functions, branches as conditional expressions."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "standard": "python3"})

    def load(self, array: str, index: int) -> str:
        """The element ``index`` of a kernel argument ``array`` (``y`` or ``p``); the lane
        printer of :mod:`derive.emit_lanes` indexes a block of lanes instead."""
        return f"{array}[{index}]"

    def _print_sign(self, expr: sp.sign) -> str:
        x = self._print(expr.args[0])
        return f"(1.0 if ({x}) > 0 else (-1.0 if ({x}) < 0 else 0.0))"

    def _print_Heaviside(self, expr: sp.Heaviside) -> str:
        x = self._print(expr.args[0])
        h0 = expr.args[1] if len(expr.args) > 1 else sp.S.Half
        return f"(1.0 if ({x}) > 0 else ({self._print(sp.Float(h0))} if ({x}) == 0 else 0.0))"

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        # Every special form is fully parenthesized: the Mul printer puts Pow factors of a
        # denominator after "/" without parentheses (Pow binds tighter than "/").
        base, exp = expr.args
        if exp == 2:
            b = self._print(base)
            return f"({b}*{b})" if base.is_Symbol else f"(({b})**2)"
        if exp == -1:
            return f"(1.0/({self._print(base)}))"
        if exp == sp.S.Half:
            return f"math.sqrt({self._print(base)})"
        if exp == -sp.S.Half:
            return f"(1.0/math.sqrt({self._print(base)}))"
        if exp in INTEGER_POWERS:
            return integer_power(self._print(base), int(exp))
        if exp.is_Rational and exp.q == 2 and abs(exp.p) <= 2 * max(INTEGER_POWERS) + 1:
            return half_integer_power(self._print(base), int(exp.p))
        return f"(({self._print(base)})**({self._print(exp)}))"

    def _print_Rational(self, expr: sp.Rational) -> str:
        return f"({float(expr.p) / float(expr.q)!r})"

    def _print_Integer(self, expr: sp.Integer) -> str:
        return f"{float(expr)!r}"

    def _print_Float(self, expr: sp.Float) -> str:
        return repr(float(expr))

    def _print_Exp1(self, expr: sp.Expr) -> str:
        return "math.e"

    def _print_Pi(self, expr: sp.Expr) -> str:
        return "math.pi"
