"""Generic non-dimensionalization: a length-scaling matrix S and a time scale 1/w_s, eqs. (28)-(31).

With ``Z = S z``, ``dZ/dt = w_s S z'`` and ``d2Z/dt2 = w_s^2 S z''`` (``'`` = d/dtau, tau = w_s t),
``M Z'' + C Z' + K Z = Q`` multiplied by ``S^-1 Mbar^-1 / w_s^2`` becomes (30)

    Mt z'' + Ct z' + Kt z = Qt,

    Ct = S^-1 Mbar^-1 C S / w_s,   Kt = S^-1 Mbar^-1 K S / w_s^2,
    Qt = S^-1 Mbar^-1 Q / w_s^2,   Mt = E + S^-1 Mbar^-1 dM S                 (31)

where ``Mbar`` is the constant diagonal part of M and ``dM = M - Mbar``. The dimensional parameters
are then replaced by the dimensionless groups (``k_ld = m_d (Omega_ld w_s)^2`` and so on); the
reference scales (mass, length, time) must cancel, and :func:`Scaling.apply` proves that they did
by checking the free symbols of every result.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import sympy as sp

from .lagrange import LagrangeSystem

__all__ = ["Scaling", "ScalingError", "normalize", "scale_system", "strip_positive_factors"]


class ScalingError(ValueError):
    """The model definition's symbols do not close: something failed to cancel or is undefined."""


def strip_positive_factors(expr: sp.Expr) -> sp.Expr:
    """Drop the positive constant factors of ``expr`` (they do not change its sign)."""
    expr = sp.factor_terms(expr)
    if expr.is_Mul:
        kept = [f for f in expr.args if not (f.is_positive and not f.has(sp.Piecewise))]
        return sp.Mul(*kept)
    return expr


def _normalize_relational(rel: sp.Basic) -> sp.Basic:
    """Write a relation as ``g <op> 0`` with the positive factors of ``g`` removed."""
    if isinstance(rel, sp.core.relational.Relational):
        g = strip_positive_factors(normalize(rel.lhs - rel.rhs))
        return rel.func(g, 0)
    if isinstance(rel, (sp.And, sp.Or)):
        return rel.func(*[_normalize_relational(a) for a in rel.args])
    return rel


def normalize(expr: sp.Expr) -> sp.Expr:
    """Bring scale factors out of square roots, absolute values and Piecewise branches.

    After substituting ``X = s x`` the reference scales hide inside ``sqrt((s x1 - s x2)^2 + ...)``,
    ``Abs(s w v)`` and Piecewise branches; this pulls them out (``factor_terms``), folds outer
    factors into the branches (``piecewise_fold``) and lets SymPy cancel them.
    """
    expr = sp.sympify(expr)
    if expr.is_Atom:
        return expr
    if isinstance(expr, sp.Piecewise):
        return sp.Piecewise(
            *[(normalize(e), _normalize_relational(c)) for e, c in expr.args]
        )
    args = [normalize(a) for a in expr.args]
    if expr.is_Pow:
        base, exp = args
        if not exp.is_Integer:
            base = sp.factor_terms(base)
        return sp.Pow(base, exp)
    if isinstance(expr, sp.Abs):
        return sp.Abs(sp.factor_terms(args[0]))
    if isinstance(expr, sp.sign):
        return sp.sign(strip_positive_factors(args[0]))
    rebuilt = expr.func(*args)
    if rebuilt.is_Mul and rebuilt.has(sp.Piecewise):
        rebuilt = sp.piecewise_fold(rebuilt)
        if isinstance(rebuilt, sp.Piecewise):
            return sp.Piecewise(*[(sp.factor_terms(e), c) for e, c in rebuilt.args])
    if rebuilt.is_Mul or rebuilt.is_Add:
        rebuilt = sp.factor_terms(rebuilt)
    return rebuilt


@dataclass(frozen=True)
class Scaling:
    """How to make a model dimensionless.

    Attributes
    ----------
    tau : sympy.Symbol
        Dimensionless time ``w_s t``.
    w_s : sympy.Expr
        The time-scale rate (the Strouhal frequency, or 1 for the paper's Ur = 0 convention).
    state : mapping
        Dimensional state symbol -> its dimensionless replacement (e.g. ``X_d -> s x_d``,
        ``dX_d -> s w_s dx_d``); also ``t -> tau / w_s``.
    params : mapping
        Dimensional parameter -> expression in the groups and the reference scales.
    row_params : mapping of int to mapping
        Row-specific parameter replacements, applied before ``params`` to the listed rows of the
        mechanical equations (for quantities the paper scales differently per row, e.g. the one
        fluid damping c_lf that appears as zeta_lf1 in the drill-string rows and zeta_lf2 in the
        riser rows, MODEL.md E11).
    references : iterable of sympy.Symbol
        Reference scales that must cancel (mass, length, time, ...).
    groups : sequence of sympy.Symbol
        The dimensionless groups allowed in the result (the kernel's parameters).
    """

    tau: sp.Symbol
    w_s: sp.Expr
    state: Mapping[sp.Symbol, sp.Expr]
    params: Mapping[sp.Symbol, sp.Expr]
    references: tuple[sp.Symbol, ...]
    groups: tuple[sp.Symbol, ...]
    dimensionless_states: tuple[sp.Symbol, ...]
    row_params: Mapping[int, Mapping[sp.Symbol, sp.Expr]] = field(default_factory=dict)

    def apply(self, expr: sp.Expr, scale: sp.Expr = sp.S.One, row: int | None = None,
              what: str = "expression") -> sp.Expr:
        """Make ``expr / scale`` dimensionless and check that only groups and states remain.

        Raises
        ------
        ScalingError
            Naming the leftover symbols if the reference scales did not cancel or an undefined
            dimensional symbol remained.
        """
        expr = sp.sympify(expr) / scale
        if row is not None and row in self.row_params:
            expr = expr.xreplace(dict(self.row_params[row]))
        expr = expr.xreplace(dict(self.state))
        expr = expr.xreplace(dict(self.params))
        result = normalize(expr)
        self.check(result, what)
        return result

    def check(self, expr: sp.Expr, what: str) -> None:
        """Raise :class:`ScalingError` if ``expr`` has symbols beyond the groups and states."""
        allowed = set(self.groups) | set(self.dimensionless_states) | {self.tau}
        extra = sp.sympify(expr).free_symbols - allowed
        if extra:
            names = ", ".join(sorted(map(str, extra)))
            raise ScalingError(
                f"{what} is not dimensionless in the declared groups: leftover symbols {names}"
            )


def scale_system(
    system: LagrangeSystem,
    scaling: Scaling,
    lengths: Sequence[sp.Expr],
    row_masses: Sequence[sp.Expr],
    z: Sequence[sp.Symbol],
    dz: Sequence[sp.Symbol],
) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix, sp.Matrix]:
    """Apply eq. (31) to a Lagrange system and return ``(Mt, Ct, Kt, Qt)``.

    Parameters
    ----------
    system : LagrangeSystem
        The dimensional equations ``M Z'' + C Z' + K Z = Q``.
    scaling : Scaling
        State, time and parameter replacements.
    lengths : sequence
        The diagonal of S (``s`` for lengths, 1 for angles).
    row_masses : sequence
        The diagonal of ``Mbar`` (the constant diagonal part of M).
    z, dz : sequence of sympy.Symbol
        The dimensionless coordinates and rates.
    """
    n = system.n
    S = sp.diag(*lengths)
    Mbar = sp.diag(*row_masses)
    dM = (system.M - Mbar).applyfunc(sp.expand)
    if any(dM[i, i].free_symbols & set(system.q) for i in range(n)):
        raise ScalingError("Mbar must be the constant diagonal part of M")
    N = S.inv() * Mbar.inv()
    w = scaling.w_s
    Mt = sp.eye(n) + N * dM * S
    Ct = N * system.C * S / w
    Kt = N * system.K * S / w**2
    Qt = N * system.Q / w**2
    out = []
    for name, mat in (("Mt", Mt), ("Ct", Ct), ("Kt", Kt), ("Qt", Qt)):
        out.append(
            sp.Matrix(
                mat.rows,
                mat.cols,
                lambda i, j, mat=mat, name=name: scaling.apply(
                    mat[i, j], row=i, what=f"{name}[{i},{j}]"
                ),
            )
        )
    return tuple(out)  # type: ignore[return-value]


def free_names(exprs: Iterable[sp.Expr]) -> set[str]:
    """Names of all free symbols of ``exprs``."""
    names: set[str] = set()
    for e in exprs:
        names |= {s.name for s in sp.sympify(e).free_symbols}
    return names
