"""The model-definition container and the dimensionless first-order system built from it.

A :class:`ModelDefinition` holds everything a model file declares (dimensional energies and
forces, auxiliary oscillators, the scaling, outputs and events). :func:`first_order` turns it
into a :class:`FirstOrderSystem` -- the dimensionless ``y' = f(tau, y, p)`` that :mod:`.emit`
prints. Nothing in here knows the PIP model.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field

import sympy as sp

from .lagrange import LagrangeSystem, solve_linear_blocks
from .scaling import Scaling, ScalingError, scale_system, strip_positive_factors

__all__ = [
    "AuxiliaryODE",
    "FirstOrderODE",
    "FirstOrderSystem",
    "ModelDefinition",
    "ModelError",
    "Quantity",
    "first_order",
]


class ModelError(ValueError):
    """A model definition is inconsistent (missing or extra symbols, duplicate names, ...)."""


@dataclass(frozen=True)
class Quantity:
    """A derived quantity: a dimensional expression and the scale that makes it dimensionless."""

    name: str
    expr: sp.Expr
    scale: sp.Expr = sp.S.One
    angle: bool = False


@dataclass(frozen=True)
class AuxiliaryODE:
    """A second-order auxiliary equation (e.g. a wake oscillator), ``residual = 0``.

    ``residual`` is dimensional and linear in ``acc``; it may contain the mechanical
    accelerations. ``scale`` divides it to make it dimensionless.
    """

    state: sp.Symbol
    rate: sp.Symbol
    acc: sp.Symbol
    residual: sp.Expr
    scale: sp.Expr
    dimensionless: tuple[sp.Symbol, sp.Symbol, sp.Symbol]


@dataclass(frozen=True)
class FirstOrderODE:
    """A first-order equation ``d state / dt = rate`` (e.g. a Lorenz state, a Kane speed).

    ``rate`` is dimensional and may contain the mechanical accelerations; ``scale`` (the state's
    scale times the time-scale rate) divides it to make it dimensionless, and ``dimensionless``
    is the kernel's state symbol.
    """

    state: sp.Symbol
    rate: sp.Expr
    scale: sp.Expr
    dimensionless: sp.Symbol


@dataclass(frozen=True)
class ModelDefinition:
    """Everything a model file declares.

    Attributes
    ----------
    name : str
        Variant name (the generated module's name).
    options : dict
        Model options (recorded in the generated header).
    system : LagrangeSystem
        Dimensional mechanical equations from :func:`derive.lagrange.lagrange`.
    lengths, row_masses : tuple
        Diagonals of S and Mbar, eq. (31).
    z, dz, ddz : tuple of sympy.Symbol
        Dimensionless mechanical coordinates, rates and accelerations.
    aux : tuple of AuxiliaryODE
        Auxiliary oscillators, appended after the mechanical coordinates.
    odes : tuple of FirstOrderODE
        First-order equations; their states come last.
    scaling : Scaling
        State/time/parameter replacements.
    outputs, events : tuple of Quantity
        Derived quantities and switching functions to emit.
    description : str
        One paragraph for the generated module's docstring (and ``METADATA["description"]``).
    source : str
        Where the definition lives (named in the generated header).
    family, param_set : str or None
        The runtime plug-in layer that knows this model and which of its parameter builders
        applies (``None``: the generic runtime).
    default_params : mapping of str to float
        Numeric defaults of the kernel parameters (may be partial or empty).
    param_ranges : mapping of str to (lo, hi)
        Allowed closed ranges of parameters; ``None`` (or an infinite bound) means unbounded.
    default_state : sequence of float, optional
        A default initial state (in ``state_symbols`` order).
    angle_states : tuple of str
        States that are angles.
    drive : mapping, optional
        ``{"frequency": <param name>, "angle_states": [names]}``: the system is periodic in the
        independent variable with period ``2 pi / p[frequency]`` once the listed angle states
        advance by ``2 pi`` per period; ``None`` for autonomous systems.
    """

    name: str
    options: dict
    system: LagrangeSystem
    lengths: tuple[sp.Expr, ...]
    row_masses: tuple[sp.Expr, ...]
    z: tuple[sp.Symbol, ...]
    dz: tuple[sp.Symbol, ...]
    ddz: tuple[sp.Symbol, ...]
    aux: tuple[AuxiliaryODE, ...]
    scaling: Scaling
    outputs: tuple[Quantity, ...] = ()
    events: tuple[Quantity, ...] = ()
    description: str = ""
    source_files: tuple[str, ...] = field(default_factory=tuple)
    source: str = ""
    family: str | None = None
    param_set: str | None = None
    default_params: Mapping[str, float] = field(default_factory=dict)
    param_ranges: Mapping[str, tuple[float | None, float | None]] = field(default_factory=dict)
    default_state: tuple[float, ...] | None = None
    angle_states: tuple[str, ...] = ()
    drive: Mapping[str, object] | None = None
    odes: tuple[FirstOrderODE, ...] = ()

    def __post_init__(self) -> None:
        n = self.system.n
        for label, seq in (("lengths", self.lengths), ("row_masses", self.row_masses),
                           ("z", self.z), ("dz", self.dz), ("ddz", self.ddz)):
            if len(seq) != n:
                raise ModelError(f"{self.name}: {label} has {len(seq)} entries, expected {n}")
        names = [q.name for q in self.outputs]
        if len(set(names)) != len(names):
            raise ModelError(f"{self.name}: duplicate output names {names}")
        if len(set(self.scaling.groups)) != len(self.scaling.groups):
            raise ModelError(f"{self.name}: duplicate parameter groups")
        self._check_metadata()

    def _check_metadata(self) -> None:
        """Every name the metadata mentions must be a declared parameter or state."""
        params = {s.name for s in self.param_symbols}
        states = [s.name for s in self.state_symbols]
        for label, names in (("default_params", self.default_params),
                             ("param_ranges", self.param_ranges)):
            unknown = sorted(set(names) - params)
            if unknown:
                raise ModelError(f"{self.name}: {label} names unknown parameters "
                                 f"{', '.join(unknown)}; parameters: {', '.join(sorted(params))}")
        for name, bounds in self.param_ranges.items():
            if len(bounds) != 2 or _bound(bounds[0], -1) > _bound(bounds[1], 1):
                raise ModelError(f"{self.name}: param_ranges[{name!r}] must be (lo, hi) with "
                                 f"lo <= hi, got {bounds!r}")
            lo, hi = _bound(bounds[0], -1), _bound(bounds[1], 1)
            value = self.default_params.get(name)
            if value is not None and not lo <= value <= hi:
                raise ModelError(f"{self.name}: default {name}={value} is outside its range "
                                 f"[{lo}, {hi}]")
        bad = sorted(set(self.angle_states) - set(states))
        if self.drive is not None:
            if self.drive.get("frequency") not in params:
                raise ModelError(f"{self.name}: drive frequency {self.drive.get('frequency')!r} "
                                 f"is not a parameter; parameters: {', '.join(sorted(params))}")
            bad += sorted(set(self.drive.get("angle_states", ())) - set(states))
        if bad:
            raise ModelError(f"{self.name}: unknown angle states {', '.join(bad)}; states: "
                             f"{', '.join(states)}")
        if self.default_state is not None and len(self.default_state) != len(states):
            raise ModelError(f"{self.name}: default_state has {len(self.default_state)} entries, "
                             f"expected {len(states)} ({', '.join(states)})")

    def metadata(self) -> dict:
        """``METADATA`` of the kernel contract: plain Python literals (infinite bounds -> None)."""
        drive = None
        if self.drive is not None:
            drive = {"frequency": str(self.drive["frequency"]),
                     "angle_states": [str(a) for a in self.drive.get("angle_states", ())]}
        return {
            "family": self.family,
            "param_set": self.param_set,
            "description": self.description,
            "default_params": {str(k): float(v) for k, v in self.default_params.items()},
            "param_ranges": {str(k): [_literal_bound(lo), _literal_bound(hi)]
                             for k, (lo, hi) in self.param_ranges.items()},
            "default_state": (None if self.default_state is None
                              else [float(v) for v in self.default_state]),
            "angle_states": [str(a) for a in self.angle_states],
            "drive": drive,
        }

    @property
    def state_symbols(self) -> tuple[sp.Symbol, ...]:
        """Dimensionless states: coordinates, auxiliary states, then their rates."""
        pos = self.z + tuple(a.dimensionless[0] for a in self.aux)
        vel = self.dz + tuple(a.dimensionless[1] for a in self.aux)
        return pos + vel + tuple(o.dimensionless for o in self.odes)

    @property
    def param_symbols(self) -> tuple[sp.Symbol, ...]:
        """The kernel's parameter vector, in order."""
        return self.scaling.groups

    @functools.cached_property
    def _fingerprint(self) -> str:
        return self.fingerprint_uncached()

    def fingerprint(self) -> str:
        """A content hash of the definition (cached)."""
        return self._fingerprint

    def fingerprint_uncached(self) -> str:
        """A content hash of the definition (its equations, scaling, options and names)."""
        parts = [
            self.name,
            repr(sorted(self.options.items())),
            sp.srepr(self.system.M), sp.srepr(self.system.C), sp.srepr(self.system.K),
            sp.srepr(self.system.Q),
            repr([sp.srepr(a.residual) for a in self.aux]),
            repr(sorted((str(k), sp.srepr(v)) for k, v in self.scaling.params.items())),
            repr(sorted((i, sorted((str(k), sp.srepr(v)) for k, v in m.items()))
                        for i, m in self.scaling.row_params.items())),
            repr([s.name for s in self.state_symbols]),
            repr([s.name for s in self.param_symbols]),
            repr([(q.name, sp.srepr(q.expr), sp.srepr(q.scale)) for q in self.outputs]),
            repr([(q.name, sp.srepr(q.expr), sp.srepr(q.scale)) for q in self.events]),
            repr(sorted(self.metadata().items())),
        ]
        if self.odes:
            parts.append(repr([(sp.srepr(o.rate), sp.srepr(o.scale)) for o in self.odes]))
        return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _bound(value: float | None, side: int) -> float:
    """A range bound as a float (``None`` is unbounded on that side)."""
    return side * float("inf") if value is None else float(value)


def _literal_bound(value: float | None) -> float | None:
    """A range bound as a Python literal: infinite bounds become ``None``."""
    return None if value is None or abs(float(value)) == float("inf") else float(value)


@dataclass(frozen=True)
class FirstOrderSystem:
    """The dimensionless first-order system ``y' = f(tau, y, p)`` ready to print.

    ``Mt, Ct, Kt, Qt`` are the matrices of eq. (30)-(31); ``f`` is the right-hand side,
    ``outputs`` and ``events`` are dimensionless expressions of ``(tau, y, p)``.
    """

    name: str
    tau: sp.Symbol
    states: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    Mt: sp.Matrix
    Ct: sp.Matrix
    Kt: sp.Matrix
    Qt: sp.Matrix
    f: tuple[sp.Expr, ...]
    output_names: tuple[str, ...]
    outputs: tuple[sp.Expr, ...]
    angle_outputs: tuple[int, ...]
    event_names: tuple[str, ...]
    events: tuple[sp.Expr, ...]
    event_switches: tuple[bool, ...] = ()
    """Per event: whether ``f`` or its Jacobian changes across it (a branch condition, or the
    argument of a sign, Heaviside or Abs of ``f``); False for a declared event no part of
    ``f`` depends on (a Poincare section), which a tangent run need not locate."""

    def jacobian(self) -> sp.Matrix:
        """d f / d y, branch by branch (see :func:`branchwise_jacobian`)."""
        return branchwise_jacobian(self.f, self.states)

    def event_jacobian(self) -> sp.Matrix:
        """d g_i / d y_j of the switching functions, shape (N_EVENTS, N_STATES).

        With ``events_dt`` this is the gradient in the saltation matrix
        ``S = I + (f+ - f-) grad(g)^T / (grad(g) . f- + dg/dt)`` at a located switch.
        """
        if not self.events:
            return sp.zeros(0, len(self.states))
        return branchwise_jacobian(self.events, self.states)

    def event_dt(self) -> sp.Matrix:
        """d g_i / d tau of the switching functions (explicit time dependence), (N_EVENTS, 1)."""
        if not self.events:
            return sp.zeros(0, 1)
        return branchwise_jacobian(self.events, (self.tau,))


def branchwise_jacobian(exprs, variables) -> sp.Matrix:
    """d exprs / d variables, branch by branch.

    Piecewise branches are differentiated separately; ``sign`` is locally constant and
    ``d|x|/dx = sign(x)`` (both hold away from the switching surfaces, where the derivative is
    defined).
    """
    f = sp.Matrix(list(exprs))
    f = f.xreplace({a: _LocalSign(*a.args) for e in f for a in e.atoms(sp.sign)})
    f = f.xreplace({a: _RealAbs(*a.args) for e in f for a in e.atoms(sp.Abs)})
    J = f.jacobian(list(variables))
    back = {}
    for e in J:
        back.update({a: sp.sign(*a.args) for a in e.atoms(_LocalSign)})
        back.update({a: sp.Abs(*a.args) for a in e.atoms(_RealAbs)})
    return J.xreplace(back)


class _LocalSign(sp.Function):
    """sign(x) with zero derivative (valid off the switching surface x = 0)."""

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return sp.S.Zero


class _RealAbs(sp.Function):
    """|x| of a real argument: derivative sign(x)."""

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        return _LocalSign(self.args[0])


def _switching_functions(exprs) -> list[sp.Expr]:
    """The switching functions ``g`` of every Piecewise condition ``g <op> 0`` in ``exprs``."""
    found: list[sp.Expr] = []

    def visit_cond(c):
        if isinstance(c, sp.core.relational.Relational):
            g = c.lhs - c.rhs
            if g not in found and -g not in found:
                found.append(g)
        elif isinstance(c, (sp.And, sp.Or, sp.Not)):
            for a in c.args:
                visit_cond(a)

    for e in exprs:
        for pw in sorted(sp.sympify(e).atoms(sp.Piecewise), key=sp.default_sort_key):
            for _, cond in pw.args:
                visit_cond(cond)
    return found


def _kink_arguments(exprs) -> list[sp.Expr]:
    """The arguments of every sign, Heaviside and Abs in ``exprs`` (where f or its Jacobian
    jumps without a Piecewise)."""
    kinds = (sp.sign, sp.Heaviside, sp.Abs, _LocalSign, _RealAbs)
    return [a.args[0] for e in exprs for a in sp.sympify(e).atoms(*kinds)]


def _same_surface(e: sp.Expr, g: sp.Expr) -> bool:
    """Whether ``e = 0`` and ``g = 0`` are one surface (equal up to positive factors and sign)."""
    es, gs = strip_positive_factors(e), strip_positive_factors(g)
    return any(sp.expand(es + s * gs) == 0 for s in (1, -1))


def first_order(model: ModelDefinition) -> FirstOrderSystem:
    """Scale a model and solve it for the highest derivatives (no run-time linear solve).

    Raises
    ------
    ModelError
        If the scaled equations have leftover dimensional symbols, or a declared state or group
        is never used.
    """
    sc = model.scaling
    if model.system.n:
        try:
            Mt, Ct, Kt, Qt = scale_system(model.system, sc, model.lengths, model.row_masses,
                                          model.z, model.dz)
        except ScalingError as err:
            raise ModelError(f"{model.name}: {err}") from err
        z, dz = sp.Matrix(model.z), sp.Matrix(model.dz)
        acc = tuple(solve_linear_blocks(Mt, Qt - Ct * dz - Kt * z))
    else:  # a plain first-order system
        Mt = Ct = Kt = sp.zeros(0, 0)
        Qt = sp.zeros(0, 1)
        acc = ()
    acc_sub = dict(zip(model.ddz, acc, strict=True))

    def apply(expr: sp.Expr, scale: sp.Expr, what: str) -> sp.Expr:
        try:
            return sc.apply(expr, scale, what=what)
        except ScalingError as err:
            raise ModelError(f"{model.name}: {err}") from err

    aux_acc = []
    for a in model.aux:
        q, dq, ddq = a.dimensionless
        res = apply(a.residual, a.scale, f"auxiliary equation of {a.state}")
        coeff = sp.diff(res, ddq)
        if coeff == 0 or coeff.has(ddq):
            raise ModelError(f"{model.name}: the auxiliary equation of {a.state} must be linear "
                             f"in its acceleration")
        rest = res.subs(ddq, 0)
        aux_acc.append((-rest / coeff).xreplace(acc_sub))
    rates = tuple(apply(o.rate, o.scale, f"equation of {o.state}").xreplace(acc_sub)
                  for o in model.odes)
    f = (tuple(model.dz) + tuple(a.dimensionless[1] for a in model.aux) + acc + tuple(aux_acc)
         + rates)

    def scaled(q: Quantity, what: str) -> sp.Expr:
        return apply(q.expr, q.scale, f"{what} {q.name}")

    outputs = tuple(scaled(q, "output") for q in model.outputs)
    declared = [(q.name, scaled(q, "event")) for q in model.events]
    event_names, events = [], []
    for g in _switching_functions(f):
        name = next((n for n, e in declared if _same_surface(e, g)), None)
        if name is None:
            name = f"switch_{len(event_names)}"
        if name in event_names:
            continue
        event_names.append(name)
        events.append(next((e for n, e in declared if n == name), g))
    switches = [True] * len(events)
    kinks = _kink_arguments(f)
    for name, e in declared:  # declared switches that no branch uses (e.g. Poincare sections)
        if name not in event_names:
            event_names.append(name)
            events.append(e)
            switches.append(any(_same_surface(e, a) for a in kinks))

    used = set().union(*(sp.sympify(e).free_symbols for e in (*f, *events, *outputs)))
    unused = [s.name for s in model.param_symbols if s not in used]
    if unused:
        raise ModelError(f"{model.name}: declared parameters never used in the equations, "
                         f"events or outputs: {', '.join(unused)}")
    return FirstOrderSystem(
        name=model.name,
        tau=sc.tau,
        states=model.state_symbols,
        params=model.param_symbols,
        Mt=Mt, Ct=Ct, Kt=Kt, Qt=Qt,
        f=f,
        output_names=tuple(q.name for q in model.outputs),
        outputs=outputs,
        angle_outputs=tuple(i for i, q in enumerate(model.outputs) if q.angle),
        event_names=tuple(event_names),
        events=tuple(events),
        event_switches=tuple(switches),
    )
