"""Declare a model in one short file: coordinates, energies, forces, parameters -> a kernel.

A :class:`Model` collects what a model file says and :meth:`Model.build` turns it into the
:class:`~derive.model.ModelDefinition` that :func:`derive.model.first_order` and
:mod:`derive.emit` process -- the same path the PIP model takes (``derive/models/pip.py``)::

    m = Model("duffing", description="Forced Duffing oscillator.")
    x, dx = m.coordinate("x")
    delta, alpha, beta, gamma, Omega = m.parameters(delta=0.3, alpha=-1.0, beta=1.0,
                                                    gamma=0.5, Omega=1.2)
    m.T = dx**2 / 2
    m.U = alpha * x**2 / 2 + beta * x**4 / 4
    m.D = delta * dx**2 / 2
    m.force(x, gamma * sp.cos(Omega * m.t))
    m.drive(Omega)

What a model may declare:

* generalized coordinates with T, U (potential) and D (Rayleigh dissipation) and generalized
  forces (Piecewise contact and friction allowed): Lagrange's equations
  ``d/dt dT/dq' - dT/dq + dD/dq' + dU/dq = F`` (paper eq. 4) give ``M q'' + C q' + K q = Q``;
* auxiliary equations, second order (``residual = 0``, linear in the auxiliary acceleration,
  e.g. a wake oscillator driven by a structural acceleration) or first order
  (``d state/dt = rate``; a model made only of these is a plain first-order system: Lorenz);
* parameters with defaults and allowed ranges (``METADATA``), either the kernel's parameters as
  they stand or, with :meth:`Model.scale`, dimensionless groups that replace dimensional
  constants (eqs. (28)-(31); the reference scales must cancel);
* outputs, events (relationals ``g > 0``; every Piecewise condition is an event as well) and a
  drive (the forcing-frequency parameter and the angle states that advance with it).

A ``sympy.physics.mechanics`` ``LagrangesMethod`` or ``KanesMethod`` can stand in for the
energies: :meth:`Model.mechanics`.

:mod:`.modelfile` loads a model file (:func:`~pipsym.derive.modelfile.load_model`) and derives
it into a stamped kernel module (:func:`~pipsym.derive.modelfile.derive_model`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp

from .lagrange import LagrangeSystem, lagrange
from .model import AuxiliaryODE, FirstOrderODE, ModelDefinition, ModelError, Quantity
from .scaling import Scaling

__all__ = ["Model", "Param"]

_REAL = {"real": True}
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Param:
    """A parameter declaration: default value and closed allowed range (``None``: unbounded).

    The SymPy assumptions follow from the range: ``lo > 0`` positive, ``lo == 0`` nonnegative,
    otherwise real.
    """

    default: float | None = None
    range: tuple[float | None, float | None] | None = None

    def symbol(self, name: str) -> sp.Symbol:
        lo = None if self.range is None else self.range[0]
        if lo is not None and lo > 0:
            return sp.Symbol(name, positive=True)
        if lo is not None and lo == 0:
            return sp.Symbol(name, nonnegative=True, real=True)
        return sp.Symbol(name, real=True)


@dataclass
class _Coordinate:
    q: sp.Symbol
    dq: sp.Symbol
    ddq: sp.Symbol
    z: sp.Symbol  # kernel (dimensionless) symbols
    dz: sp.Symbol
    ddz: sp.Symbol
    length: sp.Expr
    mass: sp.Expr | None


@dataclass
class _Auxiliary:
    symbols: tuple[sp.Symbol, ...]  # (q, dq, ddq) or (x,)
    kernel: tuple[sp.Symbol, ...]
    length: sp.Expr
    equation: sp.Expr | None = None  # residual (order 2) or rate (order 1)


def _check_name(name: str, what: str) -> str:
    if not isinstance(name, str) or not _NAME.match(name):
        raise ModelError(f"{what} name {name!r} is not a valid identifier")
    return name


def _split(names: str | Iterable[str]) -> list[str]:
    return names.replace(",", " ").split() if isinstance(names, str) else list(names)


def _scalar(value: Any, field: str) -> sp.Expr:
    """``value`` as a scalar SymPy expression, or a ModelError naming the field."""
    if isinstance(value, (sp.MatrixBase, list, tuple, dict, set)) or (
            hasattr(value, "shape") and getattr(value, "shape", ()) != ()):
        raise ModelError(f"{field} must be a scalar expression, got {type(value).__name__} "
                         f"{value!r}")
    try:
        expr = sp.sympify(value)
    except (sp.SympifyError, TypeError) as err:
        raise ModelError(f"{field} must be a scalar expression, got {value!r}") from err
    if not isinstance(expr, sp.Expr):
        raise ModelError(f"{field} must be a scalar expression, got {type(expr).__name__} "
                         f"{expr!r}")
    return expr


class Model:
    """A model being declared (see the module docstring); :meth:`build` finishes it.

    Parameters
    ----------
    name : str
        The kernel's name (the generated module is ``<name>.py``).
    description : str
        One paragraph for the generated header and ``METADATA["description"]``.
    time : str
        Name of the (dimensional) time symbol, available as :attr:`t`.
    options, family, param_set : optional
        Model options recorded in the header, and the runtime plug-in family and parameter
        builder that know this model (``None``: the generic runtime).
    """

    def __init__(self, name: str, *, description: str = "", time: str = "t",
                 options: Mapping[str, Any] | None = None, family: str | None = None,
                 param_set: str | None = None, source: str = "") -> None:
        self.name = _check_name(name, "model")
        self.description = description
        self.t = sp.Symbol(time, real=True)
        self.options = dict(options or {})
        self.family, self.param_set, self.source = family, param_set, source
        self.T: Any = sp.S.Zero
        self.U: Any = sp.S.Zero
        self.D: Any = sp.S.Zero
        self.default_state: Mapping[Any, float] | Sequence[float] | None = None
        self._coords: list[_Coordinate] = []
        self._forces: dict[sp.Symbol, sp.Expr] = {}
        self._aux2: list[_Auxiliary] = []
        self._aux1: list[_Auxiliary] = []
        self._params: dict[sp.Symbol, Param] = {}
        self._outputs: list[Quantity] = []
        self._events: list[Quantity] = []
        self._drive: tuple[sp.Symbol, tuple[sp.Symbol, ...]] | None = None
        self._angles: list[sp.Symbol] = []
        self._scale: dict[str, Any] | None = None
        self._system: LagrangeSystem | None = None

    # --- declarations -----------------------------------------------------------------------
    def coordinate(self, name: str | sp.Symbol, *, length: Any = 1, kernel_name: str | None = None,
                   mass: Any = None, angle: bool = False) -> tuple[sp.Symbol, sp.Symbol]:
        """Declare a generalized coordinate; returns ``(q, dq)`` (``dd<name>`` via :meth:`dd`).

        ``length`` is its scale in :meth:`scale` (``q = length * z``), ``kernel_name`` the name
        of the kernel state (default: ``name``), ``mass`` the row's constant diagonal mass that
        divides its equation (default: the diagonal of M when it is constant, else 1).
        """
        q = name if isinstance(name, sp.Symbol) else sp.Symbol(_check_name(name, "coordinate"),
                                                              **_REAL)
        zn = _check_name(kernel_name or q.name, "coordinate")
        syms = [sp.Symbol(p + n, **_REAL) for n in (q.name, zn) for p in ("", "d", "dd")]
        syms[0] = q
        c = _Coordinate(*syms[:3], *syms[3:], sp.sympify(length),
                        None if mass is None else sp.sympify(mass))
        self._coords.append(c)
        if angle:
            self._angles.append(c.z)
        return c.q, c.dq

    def coordinates(self, names: str | Iterable[str], **kw: Any) -> list[tuple[sp.Symbol, ...]]:
        """Several coordinates at once: ``(x, dx), (y, dy) = m.coordinates("x y")``."""
        return [self.coordinate(n, **kw) for n in _split(names)]

    def dd(self, q: sp.Symbol) -> sp.Symbol:
        """The acceleration symbol of a coordinate or second-order auxiliary state."""
        for c in self._coords:
            if q in (c.q, c.dq):
                return c.ddq
        for a in self._aux2:
            if q in a.symbols[:2]:
                return a.symbols[2]
        raise ModelError(f"{self.name}: {q} is not a declared coordinate")

    def parameters(self, *names: str | sp.Symbol, **declared: Any) -> tuple[sp.Symbol, ...]:
        """Declare kernel parameters, in kernel order; returns their symbols.

        Positional names (or ready SymPy symbols) have no default; keyword values are a default
        (a number) or a :class:`Param` (default and range).
        """
        out = []
        items = [(n, Param()) for n in names] + list(declared.items())
        for key, spec in items:
            spec = spec if isinstance(spec, Param) else Param(default=spec)
            if isinstance(key, sp.Symbol):
                sym = key
            else:
                sym = spec.symbol(_check_name(key, "parameter"))
            if any(s.name == sym.name for s in self._params):
                raise ModelError(f"{self.name}: parameter {sym.name} is declared twice")
            self._params[sym] = spec
            out.append(sym)
        return tuple(out)

    def state(self, name: str, *, order: int = 1, length: Any = 1,
              kernel_name: str | None = None, angle: bool = False) -> tuple[sp.Symbol, ...]:
        """Declare an auxiliary state with its own equation (:meth:`ode`).

        ``order=1`` returns ``(x,)``; ``order=2`` returns ``(q, dq, ddq)``.
        """
        zn = _check_name(kernel_name or name, "state")
        if order == 1:
            syms, kern = (sp.Symbol(name, **_REAL),), (sp.Symbol(zn, **_REAL),)
            self._aux1.append(_Auxiliary(syms, kern, sp.sympify(length)))
        elif order == 2:
            syms = tuple(sp.Symbol(p + name, **_REAL) for p in ("", "d", "dd"))
            kern = tuple(sp.Symbol(p + zn, **_REAL) for p in ("", "d", "dd"))
            self._aux2.append(_Auxiliary(syms, kern, sp.sympify(length)))
        else:
            raise ModelError(f"{self.name}: state {name}: order must be 1 or 2, got {order!r}")
        if angle:
            self._angles.append(kern[0])
        return syms

    def states(self, names: str | Iterable[str], **kw: Any) -> tuple[sp.Symbol, ...]:
        """Several first-order states at once: ``x, y, z = m.states("x y z")``."""
        return tuple(self.state(n, **kw)[0] for n in _split(names))

    def ode(self, state: sp.Symbol, rate: Any = None, *, residual: Any = None) -> None:
        """The equation of an auxiliary state: ``d state/dt = rate`` (first order), or for a
        second-order state ``d2 state/dt2 = rate`` or ``residual = 0`` (linear in its
        acceleration; may contain the coordinates' accelerations :meth:`dd`)."""
        aux = next((a for a in self._aux1 + self._aux2 if a.symbols[0] == state), None)
        if aux is None:
            raise ModelError(f"{self.name}: ode({state}): declare the state first with state()")
        if (rate is None) == (residual is None):
            raise ModelError(f"{self.name}: ode({state}) needs exactly one of rate or residual")
        if residual is not None and len(aux.symbols) == 1:
            raise ModelError(f"{self.name}: ode({state}): a first-order state takes a rate")
        if rate is not None:
            rate = _scalar(rate, f"ode({state})")
            aux.equation = rate if len(aux.symbols) == 1 else aux.symbols[2] - rate
        else:
            aux.equation = _scalar(residual, f"ode({state}) residual")

    def force(self, q: sp.Symbol, expr: Any) -> None:
        """Add a generalized force on coordinate ``q`` (Piecewise contact/friction allowed)."""
        c = next((c for c in self._coords if c.q == q), None)
        if c is None:
            raise ModelError(f"{self.name}: force on {q}: not a declared coordinate")
        self._forces[q] = self._forces.get(q, sp.S.Zero) + _scalar(expr, f"force on {q}")

    def output(self, name: str, expr: Any, *, scale: Any = 1, angle: bool = False) -> None:
        """Declare a derived quantity ``expr / scale`` (``angle``: unwrap it)."""
        self._outputs.append(Quantity(_check_name(name, "output"),
                                      _scalar(expr, f"output {name}"), sp.sympify(scale), angle))

    def event(self, name: str, condition: Any, *, scale: Any = 1) -> None:
        """Declare a switching function by a relational ``a > b``: the event is ``g = a - b``.

        Every Piecewise condition of the equations is an event anyway; declaring it names it
        (and gives its scale). A declared event no branch uses (a Poincare section) is emitted.
        """
        if not isinstance(condition, sp.core.relational.Relational) or isinstance(
                condition, (sp.Eq, sp.Ne)):
            raise ModelError(f"{self.name}: event {name!r} must be a relational such as "
                             f"g > 0 or a <= b, got {condition!r}")
        self._events.append(Quantity(_check_name(name, "event"), condition.lhs - condition.rhs,
                                     sp.sympify(scale)))

    def drive(self, frequency: sp.Symbol, angle_states: Iterable[sp.Symbol] = ()) -> None:
        """The model is periodic in t with period ``2 pi / frequency`` once the ``angle_states``
        advance by ``2 pi`` per period (``METADATA["drive"]``)."""
        self._drive = (frequency, tuple(angle_states))

    def scale(self, *, rate: Any, replace: Mapping[sp.Symbol, Any], references: Iterable[Any],
              time: str = "tau", row_replace: Mapping[sp.Symbol, Mapping] | None = None) -> None:
        """Make the model dimensionless, eqs. (28)-(31): ``t = tau / rate``, ``q = length z``.

        ``replace`` maps every dimensional constant to an expression in the parameters (the
        dimensionless groups) and the ``references`` (mass, length, rate), which must cancel;
        ``row_replace`` gives replacements specific to the equation of one coordinate.
        """
        self._scale = {"rate": sp.sympify(rate), "replace": dict(replace),
                       "references": tuple(references), "time": time,
                       "row_replace": dict(row_replace or {})}

    def mechanics(self, method: Any) -> None:
        """Take the equations from a ``sympy.physics.mechanics`` LagrangesMethod or KanesMethod.

        Its coordinates (and, for Kane, speeds) become this model's states, named after the
        dynamic symbols; T, U, D and forces must then stay empty.
        """
        from .mechanics import from_mechanics  # only for mechanics users

        from_mechanics(self, method)

    # --- build ------------------------------------------------------------------------------
    def build(self) -> ModelDefinition:
        """The :class:`ModelDefinition` (with clear errors naming the symbol or field)."""
        T, U, D = (_scalar(getattr(self, n), n) for n in ("T", "U", "D"))
        if not (self._coords or self._aux1 or self._aux2):
            raise ModelError(f"{self.name}: declare coordinates or states")
        for c in self._coords:
            if self._system is None and not T.has(c.dq):
                raise ModelError(f"{self.name}: coordinate {c.q} is missing from T (its rate "
                                 f"{c.dq} does not appear): its mass matrix row would vanish")
        for a in self._aux1 + self._aux2:
            if a.equation is None:
                raise ModelError(f"{self.name}: state {a.symbols[0]} has no equation: ode()")
        self._check_symbols(T, U, D)
        self._check_unique()
        system = self._system or (lagrange(
            [c.q for c in self._coords], [c.dq for c in self._coords],
            [c.ddq for c in self._coords], self.t, T, U, D,
            [self._forces.get(c.q, sp.S.Zero) for c in self._coords]) if self._coords else
            LagrangeSystem((), (), (), self.t, sp.zeros(0, 0), sp.zeros(0, 0), sp.zeros(0, 0),
                           sp.zeros(0, 1)))
        scaling, w = self._scaling()
        return ModelDefinition(
            name=self.name, options=self.options, system=system,
            lengths=tuple(c.length if self._scale else sp.S.One for c in self._coords),
            row_masses=tuple(self._row_mass(system, i) for i in range(len(self._coords))),
            z=tuple(c.z for c in self._coords), dz=tuple(c.dz for c in self._coords),
            ddz=tuple(c.ddz for c in self._coords),
            aux=tuple(AuxiliaryODE(*a.symbols, a.equation, self._length(a) * w**2, a.kernel)
                      for a in self._aux2),
            odes=tuple(FirstOrderODE(a.symbols[0], a.equation, self._length(a) * w,
                                     a.kernel[0]) for a in self._aux1),
            scaling=scaling, outputs=tuple(self._outputs), events=tuple(self._events),
            description=self.description, source=self.source, family=self.family,
            param_set=self.param_set,
            default_params={s.name: float(p.default) for s, p in self._params.items()
                            if p.default is not None},
            param_ranges={s.name: tuple(p.range) for s, p in self._params.items()
                          if p.range is not None},
            default_state=self._default_state(), angle_states=self._angle_names(),
            drive=None if self._drive is None else {
                "frequency": self._drive[0].name,
                "angle_states": [self._kernel_symbol(a).name for a in self._drive[1]]},
        )

    def _length(self, aux: _Auxiliary) -> sp.Expr:
        return aux.length if self._scale else sp.S.One

    def _kernel_states(self) -> list[tuple[sp.Symbol, sp.Symbol]]:
        """(declared symbol, kernel symbol) pairs of every state."""
        pairs = [(c.q, c.z) for c in self._coords] + [(a.symbols[0], a.kernel[0])
                                                       for a in self._aux2]
        pairs += [(c.dq, c.dz) for c in self._coords] + [(a.symbols[1], a.kernel[1])
                                                          for a in self._aux2]
        return pairs + [(a.symbols[0], a.kernel[0]) for a in self._aux1]

    def _kernel_symbol(self, s: sp.Symbol) -> sp.Symbol:
        for declared, kernel in self._kernel_states():
            if s in (declared, kernel):
                return kernel
        raise ModelError(f"{self.name}: {s} is not a state of the model")

    def _angle_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self._angles)

    def _default_state(self) -> tuple[float, ...] | None:
        y0 = self.default_state
        if y0 is None:
            return None
        states = self._kernel_states()
        if isinstance(y0, Mapping):
            values = [0.0] * len(states)
            for key, v in y0.items():
                names = [i for i, (d, k) in enumerate(states) if str(key) in (d.name, k.name)]
                if not names:
                    raise ModelError(f"{self.name}: default_state names unknown state {key}")
                values[names[0]] = float(v)
            return tuple(values)
        return tuple(float(v) for v in y0)

    def _row_mass(self, system: LagrangeSystem, i: int) -> sp.Expr:
        c = self._coords[i]
        if c.mass is not None:
            return c.mass
        m = sp.expand(system.M[i, i])
        moving = set(system.q) | set(system.qd) | {system.t}
        return m if m != 0 and not (m.free_symbols & moving) else sp.S.One

    def _scaling(self) -> tuple[Scaling, sp.Expr]:
        groups = tuple(self._params)
        dimless = (tuple(c.z for c in self._coords) + tuple(c.dz for c in self._coords)
                   + tuple(c.ddz for c in self._coords)
                   + tuple(s for a in self._aux2 + self._aux1 for s in a.kernel))
        if self._scale is None:
            return Scaling(tau=self.t, w_s=sp.S.One, state={}, params={}, references=(),
                           groups=groups, dimensionless_states=dimless), sp.S.One
        sc = self._scale
        w, tau = sc["rate"], sp.Symbol(sc["time"], real=True)
        state: dict[sp.Symbol, sp.Expr] = {self.t: tau / w}
        for c in self._coords:
            state.update({c.q: c.length * c.z, c.dq: c.length * w * c.dz,
                          c.ddq: c.length * w**2 * c.ddz})
        for a in self._aux2:
            for k, (s, z) in enumerate(zip(a.symbols, a.kernel, strict=True)):
                state[s] = a.length * w**k * z
        for a in self._aux1:
            state[a.symbols[0]] = a.length * a.kernel[0]
        index = {c.q: i for i, c in enumerate(self._coords)}
        unknown = [str(q) for q in sc["row_replace"] if q not in index]
        if unknown:
            raise ModelError(f"{self.name}: row_replace names unknown coordinates "
                             f"{', '.join(unknown)}")
        rows = {index[q]: dict(m) for q, m in sc["row_replace"].items()}
        return Scaling(tau=tau, w_s=w, state=state, params=sc["replace"], row_params=rows,
                       references=sc["references"], groups=groups,
                       dimensionless_states=dimless), w

    def _check_unique(self) -> None:
        """States, parameters and time need distinct names (they share the kernel's scope)."""
        seen: dict[str, str] = {self.t.name: "time"}
        if self._scale:
            seen[self._scale["time"]] = "time"
        entries = [(k.name, "state") for _, k in self._kernel_states()]
        entries += [(s.name, "parameter") for s in self._params]
        for name, what in entries:
            if name in seen:
                raise ModelError(f"{self.name}: the name {name} is used twice ({seen[name]} and "
                                 f"{what})")
            seen[name] = what

    def _check_symbols(self, T: sp.Expr, U: sp.Expr, D: sp.Expr) -> None:
        """Every symbol must be declared: a state, time, a parameter or a scaled constant."""
        known = {self.t} | set(self._params)
        for c in self._coords:
            known |= {c.q, c.dq, c.ddq}
        for a in self._aux1 + self._aux2:
            known |= set(a.symbols)
        if self._scale:
            known |= set(self._scale["replace"]) | {s for s in self._scale["references"]
                                                     if isinstance(s, sp.Symbol)}
            for m in self._scale["row_replace"].values():
                known |= set(m)
            # symbols a replacement mentions (they must cancel, e.g. c_td = ... - c_tf)
            for m in [self._scale["replace"], *self._scale["row_replace"].values()]:
                for v in m.values():
                    known |= sp.sympify(v).free_symbols
        fields = [("T", T), ("U", U), ("D", D)]
        fields += [(f"force on {q}", f) for q, f in self._forces.items()]
        fields += [(f"ode({a.symbols[0]})", a.equation) for a in self._aux1 + self._aux2]
        fields += [(f"output {q.name}", q.expr) for q in self._outputs]
        fields += [(f"event {q.name}", q.expr) for q in self._events]
        if self._system is not None:
            fields += [("mass matrix", self._system.M), ("forcing", self._system.Q)]
        for field, expr in fields:
            extra = sorted(s.name for s in expr.free_symbols - known)
            if extra:
                raise ModelError(
                    f"{self.name}: unknown parameter {', '.join(extra)} in {field}: declare it "
                    f"with parameters(...)" + (" or give it a replacement in scale(...)"
                                               if self._scale else ""))
