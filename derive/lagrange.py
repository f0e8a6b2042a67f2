"""A generic Lagrange engine: T, U, D and generalized forces to M q'' + C q' + K q = Q.

Given generalized coordinates ``q``, their rates ``qd`` and accelerations ``qdd`` (plain SymPy
symbols, so expressions stay easy to substitute and print), the kinetic energy T, the potential
energy U, the Rayleigh dissipation function D and the generalized forces F, Lagrange's equations

    d/dt (dT/dqd_i) - dT/dq_i + dD/dqd_i + dU/dq_i = F_i

are written in the paper's form (4)

    M(q) qdd + C qd + K q = Q(q, qd, t).

``M`` is the Hessian of the equations in ``qdd`` (state dependent in general), ``C`` and ``K`` are
the linear damping and stiffness at the reference state (``qd = 0`` and ``q = 0``; for quadratic D
and U they are the full Hessians), and ``Q`` collects everything else: the applied forces, the
velocity-dependent inertial terms (centrifugal, gyroscopic) and the parts of D and U that are not
linear (e.g. the drive terms of a torsional spring ``k (Psi - w0 t)``), so that the identity above
holds exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

__all__ = [
    "LagrangeSystem",
    "lagrange",
    "time_derivative",
    "solve_linear_blocks",
]


def time_derivative(
    expr: sp.Expr,
    q: Sequence[sp.Symbol],
    qd: Sequence[sp.Symbol],
    qdd: Sequence[sp.Symbol],
    t: sp.Symbol,
) -> sp.Expr:
    """Total time derivative of ``expr(q, qd, t)`` along a motion (chain rule)."""
    result = sp.diff(expr, t)
    for qi, qdi, qddi in zip(q, qd, qdd, strict=True):
        result += sp.diff(expr, qi) * qdi + sp.diff(expr, qdi) * qddi
    return result


@dataclass(frozen=True)
class LagrangeSystem:
    """Equations of motion ``M qdd + C qd + K q = Q`` of a holonomic system (paper eq. 4).

    Attributes
    ----------
    q, qd, qdd : tuple of sympy.Symbol
        Generalized coordinates, rates and accelerations.
    t : sympy.Symbol
        Time.
    M, C, K : sympy.Matrix
        Mass (possibly state dependent), damping and stiffness matrices.
    Q : sympy.Matrix
        Generalized force vector: applied forces plus the inertial, dissipative and elastic terms
        that are not of the linear ``M qdd + C qd + K q`` form.
    """

    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    t: sp.Symbol
    M: sp.Matrix
    C: sp.Matrix
    K: sp.Matrix
    Q: sp.Matrix

    @property
    def n(self) -> int:
        """Number of degrees of freedom."""
        return len(self.q)

    def residual(self) -> sp.Matrix:
        """``M qdd + C qd + K q - Q``; zero along every motion of the system."""
        qv, qdv, qddv = (sp.Matrix(v) for v in (self.q, self.qd, self.qdd))
        return self.M * qddv + self.C * qdv + self.K * qv - self.Q

    def accelerations(self) -> sp.Matrix:
        """``qdd = M^-1 (Q - C qd - K q)``, solved blockwise without a general inverse."""
        qv, qdv = sp.Matrix(self.q), sp.Matrix(self.qd)
        return solve_linear_blocks(self.M, self.Q - self.C * qdv - self.K * qv)


def lagrange(
    q: Sequence[sp.Symbol],
    qd: Sequence[sp.Symbol],
    qdd: Sequence[sp.Symbol],
    t: sp.Symbol,
    T: sp.Expr,
    U: sp.Expr = sp.S.Zero,
    D: sp.Expr = sp.S.Zero,
    forces: Sequence[sp.Expr] | None = None,
) -> LagrangeSystem:
    """Derive ``M, C, K, Q`` from the energies by Lagrange's equations.

    Parameters
    ----------
    q, qd, qdd : sequence of sympy.Symbol
        Generalized coordinates, their rates and accelerations (same length, distinct symbols).
    t : sympy.Symbol
        Time (T, U, D and the forces may depend on it explicitly).
    T, U, D : sympy.Expr
        Kinetic energy, potential energy and Rayleigh dissipation function, eqs. (1)-(3).
    forces : sequence of sympy.Expr, optional
        Generalized (non-conservative, non-Rayleigh) forces, one per coordinate.

    Returns
    -------
    LagrangeSystem

    Raises
    ------
    ValueError
        If the coordinate lists differ in length or repeat a symbol, or the forces have the wrong
        length, or an energy depends on an acceleration.
    """
    q, qd, qdd = tuple(q), tuple(qd), tuple(qdd)
    n = len(q)
    if not (len(qd) == n and len(qdd) == n):
        raise ValueError(
            f"q, qd and qdd must have the same length, got {n}, {len(qd)}, {len(qdd)}"
        )
    if len(set(q + qd + qdd + (t,))) != 3 * n + 1:
        raise ValueError("the coordinate, rate, acceleration and time symbols must all be distinct")
    forces = (sp.S.Zero,) * n if forces is None else tuple(map(sp.sympify, forces))
    if len(forces) != n:
        raise ValueError(f"expected {n} generalized forces, got {len(forces)}")
    for name, energy in (("T", T), ("U", U), ("D", D)):
        if set(qdd) & sp.sympify(energy).free_symbols:
            raise ValueError(f"{name} must not depend on accelerations")

    # The energy part of Lagrange's equations; the applied forces are kept as given (unexpanded)
    # so that their structure (Piecewise contact laws, square roots) survives into Q.
    eom = []
    for i in range(n):
        dT_dqd = sp.diff(T, qd[i])
        eom.append(
            time_derivative(dT_dqd, q, qd, qdd, t)
            - sp.diff(T, q[i])
            + sp.diff(D, qd[i])
            + sp.diff(U, q[i])
        )
    eom = sp.Matrix(eom)
    at_rest = {v: 0 for v in qd}
    at_origin = {v: 0 for v in q}
    M = eom.jacobian(qdd).applyfunc(sp.expand).applyfunc(sp.trigsimp)
    C = sp.Matrix(n, n, lambda i, j: sp.diff(D, qd[i], qd[j]).subs(at_rest))
    K = sp.Matrix(n, n, lambda i, j: sp.diff(U, q[i], q[j]).subs(at_origin).subs(at_rest))
    linear = M * sp.Matrix(qdd) + C * sp.Matrix(qd) + K * sp.Matrix(q)
    inertial = (linear - eom).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    Q = sp.Matrix([f + r for f, r in zip(forces, inertial, strict=True)])
    return LagrangeSystem(q=q, qd=qd, qdd=qdd, t=t, M=M, C=C, K=K, Q=Q)


def _blocks(M: sp.Matrix) -> list[list[int]]:
    """Index sets of the decoupled diagonal blocks of ``M`` (connected components)."""
    n = M.rows
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(n):
            if i != j and (M[i, j] != 0 or M[j, i] != 0):
                parent[find(i)] = find(j)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return sorted(groups.values())


def solve_linear_blocks(M: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    """Solve ``M x = b`` symbolically, block by block.

    ``M`` is split into its decoupled diagonal blocks. A 1x1 block is a division; a larger block
    is solved by its adjugate over its determinant, and the determinant is trigonometrically
    simplified (for the PIP drill-string block it is exactly 1, so the emitted kernel needs no
    linear solve and no division at run time).
    """
    n = M.rows
    if M.cols != n or b.rows != n:
        raise ValueError(f"M must be square and match b: got {M.shape} and {b.shape}")
    x = [sp.S.Zero] * n
    for idx in _blocks(M):
        block = M.extract(idx, idx)
        rhs = b.extract(idx, [0])
        if len(idx) == 1:
            x[idx[0]] = rhs[0] / block[0, 0]
            continue
        det = sp.trigsimp(sp.factor(sp.expand(block.det(method="berkowitz"))))
        if det == 0:
            raise ValueError(f"the mass matrix block {idx} is singular")
        adj = block.adjugate()
        sol = adj * rhs / det
        for k, i in enumerate(idx):
            x[i] = sol[k]
    return sp.Matrix(x)
