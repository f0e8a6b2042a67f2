"""Bring a ``sympy.physics.mechanics`` system (LagrangesMethod or KanesMethod) into a Model.

PyDy users already have their equations as ``M(q, t) x' = f(q, x', t)``:

* ``LagrangesMethod``: ``mass_matrix q'' = forcing``; the coordinates become the model's
  generalized coordinates (states ``q`` then ``dq``), the equations enter as a
  :class:`~derive.lagrange.LagrangeSystem` with ``C = K = 0`` and ``Q = forcing``.
* ``KanesMethod``: ``mass_matrix_full [q', u'] = forcing_full``; the coordinates and the
  generalized speeds become first-order states, solved blockwise for their rates.

Dynamic symbols ``q(t)``, ``q'(t)``, ``q''(t)`` are replaced by the plain symbols ``q``, ``dq``,
``ddq`` and the mechanics time by the model's time. Constrained systems are not supported.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import sympy as sp

from .lagrange import LagrangeSystem, solve_linear_blocks
from .model import ModelError

if TYPE_CHECKING:
    from .declare import Model

__all__ = ["from_mechanics"]


def _name(f: sp.Expr) -> str:
    return f.func.__name__ if isinstance(f, sp.core.function.AppliedUndef) else str(f)


def from_mechanics(model: Model, method: Any) -> None:
    """Install the equations of ``method`` into ``model`` (see the module docstring).

    Raises
    ------
    ModelError
        For another kind of object, a constrained system, or a model that already declares
        energies or coordinates.
    """
    from sympy.physics.mechanics import KanesMethod, LagrangesMethod, dynamicsymbols

    if model._coords or model._aux1 or any(sp.sympify(getattr(model, n)) != 0
                                           for n in ("T", "U", "D")):
        raise ModelError(f"{model.name}: mechanics() replaces T, U, D and the coordinates; "
                         f"declare none of them")
    t = dynamicsymbols._t
    if isinstance(method, LagrangesMethod):
        if method.coneqs:
            raise ModelError(f"{model.name}: constrained LagrangesMethod systems are not "
                             f"supported")
        if method.eom is None:
            method.form_lagranges_equations()
        qs = list(method.q)
        coords = [model.coordinate(_name(q)) for q in qs]
        sub = {}
        for q, (qs_, dq) in zip(qs, coords, strict=True):
            sub[q.diff(t, 2)] = model.dd(qs_)
            sub[q.diff(t)] = dq
        sub.update({q: c[0] for q, c in zip(qs, coords, strict=True)})
        M = _plain(method.mass_matrix, sub, t, model.t)
        F = _plain(method.forcing, sub, t, model.t)
        n = len(qs)
        model._system = LagrangeSystem(
            q=tuple(c[0] for c in coords), qd=tuple(c[1] for c in coords),
            qdd=tuple(model.dd(c[0]) for c in coords), t=model.t, M=M,
            C=sp.zeros(n, n), K=sp.zeros(n, n), Q=F)
        model.T = sp.S.Zero
        return
    if isinstance(method, KanesMethod):
        if method._qdep or method._udep:
            raise ModelError(f"{model.name}: constrained KanesMethod systems are not supported")
        if method._fr is None:
            raise ModelError(f"{model.name}: call kanes_equations(bodies, loads) first")
        xs = list(method.q) + list(method.u)
        states = [model.state(_name(x))[0] for x in xs]
        sub = {x.diff(t): sp.Symbol(f"d{s.name}", real=True) for x, s in zip(xs, states,
                                                                              strict=True)}
        sub.update(dict(zip(xs, states, strict=True)))
        rates = solve_linear_blocks(_plain(method.mass_matrix_full, sub, t, model.t),
                                    _plain(method.forcing_full, sub, t, model.t))
        for s, r in zip(states, rates, strict=True):
            model.ode(s, r)
        return
    raise ModelError(f"mechanics() takes a sympy.physics.mechanics LagrangesMethod or "
                     f"KanesMethod, got {type(method).__name__}")


def _plain(mat: sp.Matrix, sub: dict, t: sp.Symbol, t_model: sp.Symbol) -> sp.Matrix:
    """Replace dynamic symbols by plain ones (highest derivatives first) and the time."""
    order = sorted(sub, key=lambda e: -sum(1 for _ in sp.preorder_traversal(e)))
    out = sp.Matrix(mat)
    for key in order:
        out = out.subs(key, sub[key])
    return out.xreplace({t: t_model})
