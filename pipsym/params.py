"""Runtime parameters of the PIP model: presets, dimensionless groups, validation.

Everything a kernel of ``generated/`` needs in its parameter vector ``p`` is built here, checked
here and ordered here (``PARAM_NAMES``, docs/ARCHITECTURE.md). The paper is Hou, Long, Meng, Liu,
"Nonlinear coupled motions of a pipe-in-pipe system experiencing vortex-induced vibrations",
Nonlinear Dynamics (2024); equation and table numbers below are the paper's, "E<n>" are the
errata of ``MODEL.md`` section 6. This module must not import SymPy.

Contents
--------
- :class:`Groups`: the dimensionless groups of one kernel variant (eqs. 11-12, 27-29), validated
  on construction, ``to_array()`` in exactly the kernel's ``PARAM_NAMES`` order.
- :func:`table1`, :func:`table2`: the paper's Tables 1 and 2 as printed.
- :func:`paper_groups`: the groups from the quantities the paper varies (Ur, mu0, drive speed,
  gap ratio, eccentricity); :func:`single_riser_groups`: the riser of Fig. 14 tuned to the PIP
  coupling frequency; :func:`coupling_frequency`: eq. (33) (E8).
- :func:`from_physical`: SI parameters to groups (eqs. 11-12, 27-29, E8, E10, E11);
  :func:`paper_physical`: one SI realization of Tables 1-2.
- :func:`validate`, :func:`check_state`, :func:`check_param_names`, :func:`max_stable_rk4_step`,
  :func:`check_rk4_step`.

Validation table
----------------
Every group must be finite and inside its interval (``BOUNDS``); the relations (``RELATIONS``)
couple some of them. The same table produces the error messages, e.g.
``mu0 = -0.1 is out of range: allowed 0 <= mu0 < inf``.

=================================================  ============================================
group                                              allowed
=================================================  ============================================
Omega_ld, Omega_td, Omega_lr, Omega_rb             0 < . < inf   (natural frequencies / w_s)
Omega_0                                            0 <= . < inf  (drive speed / w_s)
zeta_ld, zeta_td, zeta_lr, zeta_lf1, zeta_lf2,     0 <= . < inf  (damping ratios, eq. 12)
zeta_rb
mu0                                                0 <= . < inf  (friction coefficient)
v_st                                               0 < . < inf   (V_st / (d_or w_s))
e_star                                             0 <= . < R_0  (eccentric mass inside the
                                                   gap: our bound, the paper never states e)
R_id                                               0 <= . < R_od
R_od                                               0 < . < inf, and R_od + R_0 (= R_ir) < R_or
                                                   when R_or is known (presets: R_or = 0.5)
R_0                                                0 < . < inf   (gap r_ir - r_od, over d_or)
eta_m                                              0 < . < inf   (m_d / m_rs, E8)
St                                                 0 < . < inf
C_L0, C_D0                                         0 <= . < inf
alpha, eps, kappa, A                               0 <= . < inf  (wake tuning, eqs. 22-23)
m_star                                             0 < . < inf   (m_r / m_ar)
C_a                                                0 < . < inf   (added-mass coefficient)
R_or (metadata, not a kernel parameter)            0 < . < inf
=================================================  ============================================

Ranges are deliberately wide (physically admissible, not "as in the paper"): a sweep may leave
the paper's ranges on purpose. Inclusive lower bounds of 0 mean "switched off" (no friction, no
lift, no damping); strict ones are divisors or frequencies.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Literal, NamedTuple

import numpy as np

__all__ = [
    "BOUNDS",
    "BUILDER_BOUNDS",
    "FLOW_VARIANTS",
    "PARAM_NAMES",
    "PHYSICAL_BOUNDS",
    "RELATIONS",
    "RK4_STABILITY_RADIUS",
    "STATE_NAMES",
    "VARIANTS",
    "Bound",
    "Groups",
    "ParamNamesError",
    "ParameterError",
    "Relation",
    "Table1",
    "Table2",
    "base_variant",
    "check_param_names",
    "check_rk4_step",
    "check_state",
    "check_state_names",
    "coupling_frequency",
    "eq34_as_printed",
    "from_physical",
    "max_stable_rk4_step",
    "paper_groups",
    "paper_physical",
    "rk4_step_limits",
    "single_riser_groups",
    "table1",
    "table2",
    "validate",
]


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter, its value and the range."""


class ParamNamesError(ParameterError):
    """A kernel's ``PARAM_NAMES`` (or ``STATE_NAMES``) differ from this module's."""


# --------------------------------------------------------------------------------------------
# Names (docs/ARCHITECTURE.md, "Parameter order")
# --------------------------------------------------------------------------------------------

VARIANTS: tuple[str, ...] = ("pip_viv", "pip_dry", "riser_viv")
"""Kernel variants known to the runtime."""

FLOW_VARIANTS: frozenset[str] = frozenset({"pip_viv", "riser_viv"})
"""Variants with the wake oscillator and fluid forces (they need a current, Ur > 0 / V > 0)."""

_PIP_VIV_NAMES: tuple[str, ...] = (
    "Omega_ld", "Omega_td", "Omega_lr", "Omega_rb", "Omega_0",
    "zeta_ld", "zeta_td", "zeta_lr", "zeta_lf1", "zeta_lf2", "zeta_rb",
    "mu0", "v_st", "e_star", "R_id", "R_od", "R_0", "eta_m",
    "St", "C_L0", "C_D0", "alpha", "eps", "kappa", "A", "m_star", "C_a",
)  # fmt: skip

PARAM_NAMES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "pip_viv": _PIP_VIV_NAMES,
        "pip_dry": _PIP_VIV_NAMES[:18],
        "riser_viv": (
            "Omega_lr", "zeta_lr", "St", "C_L0", "C_D0", "alpha", "eps", "kappa", "A",
            "m_star", "C_a",
        ),
    }
)  # fmt: skip
"""The kernel parameter vector ``p`` of each variant, in order (27, 18 and 11 names)."""

STATE_NAMES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "pip_viv": ("x_d", "y_d", "psi", "x_r", "y_r", "q",
                    "dx_d", "dy_d", "dpsi", "dx_r", "dy_r", "dq"),
        "pip_dry": ("x_d", "y_d", "psi", "x_r", "y_r", "dx_d", "dy_d", "dpsi", "dx_r", "dy_r"),
        "riser_viv": ("x_r", "y_r", "q", "dx_r", "dy_r", "dq"),
    }
)  # fmt: skip
"""The kernel state vector ``y`` of each variant: positions, then velocities."""


def _check_variant(variant: object) -> str:
    if not isinstance(variant, str) or variant not in PARAM_NAMES:
        allowed = ", ".join(repr(v) for v in VARIANTS)
        raise ParameterError(f"variant = {variant!r} is not known: allowed {allowed}")
    return variant


def base_variant(name: str) -> str:
    """The base variant of a kernel name: ``"pip_viv_e10"`` -> ``"pip_viv"``.

    Option variants of ``generated/`` (``pip_viv_e6``, ``riser_viv_e9``, ...) take the
    parameters and states of their base variant.

    Raises
    ------
    ParameterError
        If ``name`` is neither a base variant nor ``<base>_<suffix>``.
    """
    if isinstance(name, str):
        for base in sorted(VARIANTS, key=len, reverse=True):
            if name == base or name.startswith(base + "_"):
                return base
    return _check_variant(name)


def _check_names(kind: str, variant: str, names: Sequence[str]) -> None:
    variant = base_variant(variant)
    expected = (PARAM_NAMES if kind == "PARAM_NAMES" else STATE_NAMES)[variant]
    try:
        got = tuple(str(n) for n in names)
    except TypeError as exc:
        raise ParamNamesError(f"{kind} of variant {variant!r} must be a sequence of str") from exc
    if got == expected:
        return
    parts = [f"{kind} of the kernel {variant!r} differ from pipsym.params"]
    if len(got) != len(expected):
        parts.append(f"length {len(got)}, expected {len(expected)}")
    missing = [n for n in expected if n not in got]
    extra = [n for n in got if n not in expected]
    if missing:
        parts.append("missing " + ", ".join(missing))
    if extra:
        parts.append("unexpected " + ", ".join(extra))
    for i, (a, b) in enumerate(zip(got, expected, strict=False)):
        if a != b:
            parts.append(f"first difference at index {i}: kernel has {a!r}, expected {b!r}")
            break
    parts.append("regenerate the kernels (`pipsym derive`) or update pipsym/params.py")
    raise ParamNamesError("; ".join(parts))


def check_param_names(variant: str, names: Sequence[str]) -> None:
    """Check a generated module's ``PARAM_NAMES`` against this module's.

    Parameters
    ----------
    variant : str
        ``"pip_viv"``, ``"pip_dry"`` or ``"riser_viv"``, or an option variant of one
        (``"pip_viv_e10"``, see :func:`base_variant`).
    names : sequence of str
        The kernel's ``PARAM_NAMES``.

    Raises
    ------
    ParamNamesError
        If they differ (in content or order); the message lists what is missing, what is extra
        and the first index where the orders differ.
    """
    _check_names("PARAM_NAMES", variant, names)


def check_state_names(variant: str, names: Sequence[str]) -> None:
    """Check a generated module's ``STATE_NAMES`` against :data:`STATE_NAMES`.

    Raises
    ------
    ParamNamesError
        If they differ.
    """
    _check_names("STATE_NAMES", variant, names)


# --------------------------------------------------------------------------------------------
# Validation table
# --------------------------------------------------------------------------------------------


class Bound(NamedTuple):
    """An interval ``low <(=) x <(=) high`` with its meaning (one row of the validation table)."""

    low: float
    high: float
    low_inclusive: bool
    high_inclusive: bool
    meaning: str

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies in the interval (False for nan)."""
        lo = x >= self.low if self.low_inclusive else x > self.low
        hi = x <= self.high if self.high_inclusive else x < self.high
        return bool(lo and hi)

    def text(self, name: str) -> str:
        """The interval as ``low <= name < high``."""
        lo = "<=" if self.low_inclusive else "<"
        hi = "<=" if self.high_inclusive else "<"
        return f"{_fmt(self.low)} {lo} {name} {hi} {_fmt(self.high)}"


_INF = math.inf


def _pos(meaning: str) -> Bound:
    return Bound(0.0, _INF, False, False, meaning)


def _nonneg(meaning: str) -> Bound:
    return Bound(0.0, _INF, True, False, meaning)


BOUNDS: Mapping[str, Bound] = MappingProxyType(
    {
        "Omega_ld": _pos("drill-string lateral natural frequency w_ld / w_s (eq. 29)"),
        "Omega_td": _pos("drill-string torsional natural frequency w_td / w_s (eq. 29)"),
        "Omega_lr": _pos("riser lateral natural frequency w_lr / w_s (eq. 29)"),
        "Omega_rb": _pos("contact frequency sqrt(k_rb/m_d) / w_s (eqs. 11, 29)"),
        "Omega_0": _nonneg("drive speed w0 / w_s (eq. 29)"),
        "zeta_ld": _nonneg("drill-string lateral damping ratio (eq. 12)"),
        "zeta_td": _nonneg("torsional damping ratio (c_td + c_tf)/(2 J_d w_td) (eq. 12)"),
        "zeta_lr": _nonneg("riser lateral damping ratio (eq. 12)"),
        "zeta_lf1": _nonneg("drilling-fluid damping ratio, drill-string rows (eq. 12, E11)"),
        "zeta_lf2": _nonneg("drilling-fluid damping ratio, riser rows (eq. 12, E11)"),
        "zeta_rb": _nonneg("contact damping ratio (eq. 12)"),
        "mu0": _nonneg("friction coefficient (eq. 17, Fig. 3c)"),
        "v_st": _pos("critical stick velocity V_st / (d_or w_s)"),
        "e_star": _nonneg("eccentricity e / d_or; also e_star < R_0 (our bound)"),
        "R_id": _nonneg("drill-string inner radius r_id / d_or; also R_id < R_od"),
        "R_od": _pos("drill-string outer radius r_od / d_or; also R_od + R_0 < R_or"),
        "R_0": _pos("radial gap (r_ir - r_od) / d_or"),
        "eta_m": _pos("mass ratio m_d / m_rs, riser mass with added mass (E8)"),
        "St": _pos("Strouhal number"),
        "C_L0": _nonneg("lift coefficient of a fixed cylinder (eq. 22)"),
        "C_D0": _nonneg("drag coefficient of a fixed cylinder (C_DM = C_D0 - alpha C_L0^2/2)"),
        "alpha": _nonneg("wake coupling parameter of eq. (22)"),
        "eps": _nonneg("van der Pol parameter of eq. (23)"),
        "kappa": _nonneg("in-line coupling parameter of eq. (23)"),
        "A": _nonneg("cross-flow coupling parameter of eq. (23)"),
        "m_star": _pos("mass ratio m_r / m_ar (eq. 27)"),
        "C_a": _pos("added-mass coefficient"),
        "R_or": _pos("riser outer radius r_or / d_or (metadata: bounds R_ir = R_od + R_0)"),
    }
)
"""Name -> allowed interval, for every group (and the metadata ``R_or``)."""


class Relation(NamedTuple):
    """A constraint ``name < limit(values)`` that couples groups (validation table, part 2)."""

    name: str
    needs: tuple[str, ...]
    limit_text: str
    meaning: str


RELATIONS: tuple[Relation, ...] = (
    Relation("R_id", ("R_id", "R_od"), "R_od", "the drill-string bore lies inside its wall"),
    Relation(
        "R_od",
        ("R_od", "R_0", "R_or"),
        "R_or - R_0",
        "the riser's inner radius R_ir = R_od + R_0 must be below its outer radius R_or",
    ),
    Relation(
        "e_star",
        ("e_star", "R_0"),
        "R_0",
        "eccentric mass inside the gap: our bound, the paper never states e (MODEL.md section 5)",
    ),
)
"""Strict upper bounds that couple groups: R_id < R_od, R_od < R_or - R_0, e_star < R_0."""


def _relation_limit(rel: Relation, v: Mapping[str, float]) -> float:
    if rel.name == "R_id":
        return v["R_od"]
    if rel.name == "R_od":
        return v["R_or"] - v["R_0"]
    return v["R_0"]


def _fmt(x: float) -> str:
    return f"{x:.10g}"


def _range_error(name: str, value: float, bound: Bound, note: str = "") -> ParameterError:
    msg = f"{name} = {_fmt(value)} is out of range: allowed {bound.text(name)}"
    if not math.isfinite(value):
        msg += " (must be finite)"
    if note:
        msg += f" ({note})"
    return ParameterError(msg)


def _as_float(name: str, value: object) -> float:
    """Coerce a real scalar (Python or NumPy) to float; anything else is a ParameterError."""
    if isinstance(value, str | bytes):
        raise ParameterError(f"{name} = {value!r} is not a real number")
    try:
        arr = np.asarray(value)
    except Exception as exc:  # any failure to read it is a bad value
        raise ParameterError(f"{name} = {value!r} is not a real number") from exc
    if arr.ndim != 0 or arr.dtype.kind not in "biuf":
        raise ParameterError(f"{name} = {value!r} is not a real number (expected a real scalar)")
    return float(arr)


def _check_bound(name: str, value: float, bounds: Mapping[str, Bound], note: str = "") -> float:
    bound = bounds[name]
    if not (math.isfinite(value) and bound.contains(value)):
        raise _range_error(name, value, bound, note)
    return value


def _check_values(variant: str, values: Mapping[str, float], R_or: float | None) -> None:
    for name in PARAM_NAMES[variant]:
        _check_bound(name, values[name], BOUNDS)
    v = dict(values)
    if R_or is not None:
        _check_bound("R_or", R_or, BOUNDS)
        v["R_or"] = R_or
    for rel in RELATIONS:
        if not all(n in v for n in rel.needs):
            continue
        limit = _relation_limit(rel, v)
        x = v[rel.name]
        if not x < limit:
            low = BOUNDS[rel.name]
            op = "<=" if low.low_inclusive else "<"
            note = rel.meaning
            if rel.limit_text not in rel.needs:
                others = ", ".join(f"{n} = {_fmt(v[n])}" for n in rel.needs if n != rel.name)
                note += f"; {others}"
            raise ParameterError(
                f"{rel.name} = {_fmt(x)} is out of range: allowed {_fmt(low.low)} {op} "
                f"{rel.name} < {rel.limit_text} = {_fmt(limit)} ({note})"
            )


# --------------------------------------------------------------------------------------------
# Groups
# --------------------------------------------------------------------------------------------


def _rebuild_groups(variant: str, values: dict[str, float], R_or: float | None) -> Groups:
    return Groups(variant, values, R_or=R_or)


class Groups:
    """The dimensionless groups of one kernel variant (eqs. 11-12, 27-29), validated.

    Immutable; construct from a mapping and/or keywords holding exactly the names of
    ``PARAM_NAMES[variant]``. Values are read as attributes (``g.Omega_ld``) or items
    (``g["Omega_ld"]``).

    Parameters
    ----------
    variant : str
        ``"pip_viv"`` (27 groups), ``"pip_dry"`` (18) or ``"riser_viv"`` (11).
    values : mapping, optional
        Group name -> value.
    R_or : float, optional
        The riser's outer radius r_or / d_or (0.5 in the paper). Not a kernel parameter; when
        given, validation also requires R_od + R_0 < R_or. Only for the PIP variants.
    **kwargs : float
        More group values (override ``values``).

    Raises
    ------
    ParameterError
        For an unknown variant, a missing or unknown name, a value that is not a real scalar, or
        any value outside the validation table (module docstring, :data:`BOUNDS`,
        :data:`RELATIONS`).
    """

    __slots__ = ("_variant", "_values", "_R_or")

    _variant: str
    _values: tuple[float, ...]
    _R_or: float | None

    def __init__(
        self,
        variant: str,
        values: Mapping[str, Any] | None = None,
        /,
        *,
        R_or: float | None = None,
        **kwargs: Any,
    ) -> None:
        variant = _check_variant(variant)
        names = PARAM_NAMES[variant]
        given: dict[str, Any] = dict(values) if values is not None else {}
        given.update(kwargs)
        unknown = [n for n in given if n not in names]
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(map(str, unknown))} for variant {variant!r}: "
                f"allowed {', '.join(names)}"
            )
        missing = [n for n in names if n not in given]
        if missing:
            raise ParameterError(
                f"missing parameter(s) {', '.join(missing)} for variant {variant!r}"
            )
        vals = {n: _as_float(n, given[n]) for n in names}
        r_or: float | None = None
        if R_or is not None:
            if variant == "riser_viv":
                raise ParameterError("R_or applies only to the PIP variants, not 'riser_viv'")
            r_or = _as_float("R_or", R_or)
        _check_values(variant, vals, r_or)
        object.__setattr__(self, "_variant", variant)
        object.__setattr__(self, "_values", tuple(vals[n] for n in names))
        object.__setattr__(self, "_R_or", r_or)

    @classmethod
    def from_array(
        cls, variant: str, p: Sequence[float] | np.ndarray, *, R_or: float | None = None
    ) -> Groups:
        """Build from a parameter vector in ``PARAM_NAMES[variant]`` order (inverse of
        :meth:`to_array`)."""
        names = PARAM_NAMES[_check_variant(variant)]
        arr = np.asarray(p, dtype=np.float64)
        if arr.shape != (len(names),):
            raise ParameterError(
                f"parameter vector p has shape {arr.shape}, expected ({len(names)},) for "
                f"variant {variant!r}: ({', '.join(names)})"
            )
        return cls(variant, dict(zip(names, arr.tolist(), strict=True)), R_or=R_or)

    # -- access --------------------------------------------------------------------------
    @property
    def variant(self) -> str:
        """The kernel variant."""
        return self._variant

    @property
    def names(self) -> tuple[str, ...]:
        """``PARAM_NAMES[variant]``, the order of :meth:`to_array`."""
        return PARAM_NAMES[self._variant]

    @property
    def R_or(self) -> float | None:
        """The riser's outer radius r_or / d_or if known (metadata, not in the kernel vector)."""
        return self._R_or

    def __getattr__(self, name: str) -> float:
        # Only called when normal lookup fails; never recurse on the private slots.
        if name.startswith("_"):
            raise AttributeError(name)
        variant = object.__getattribute__(self, "_variant")
        try:
            i = PARAM_NAMES[variant].index(name)
        except ValueError:
            raise AttributeError(
                f"Groups of variant {variant!r} has no parameter {name!r}"
            ) from None
        return object.__getattribute__(self, "_values")[i]

    def __getitem__(self, name: str) -> float:
        try:
            return self._values[self.names.index(name)]
        except ValueError:
            raise KeyError(name) from None

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self.names))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("Groups is immutable; use .replace(...)")

    def __delattr__(self, name: str) -> None:
        raise AttributeError("Groups is immutable")

    def to_array(self) -> np.ndarray:
        """A new float64 vector ``p`` in exactly ``PARAM_NAMES[variant]`` order."""
        return np.array(self._values, dtype=np.float64)

    def as_dict(self) -> dict[str, float]:
        """Group name -> value, in ``PARAM_NAMES`` order (``R_or`` not included)."""
        return dict(zip(self.names, self._values, strict=True))

    def replace(self, **changes: Any) -> Groups:
        """A copy with some values changed (``R_or`` too), validated again.

        Raises
        ------
        ParameterError
            For unknown names or invalid values.
        """
        r_or = changes.pop("R_or", self._R_or)
        values = self.as_dict()
        _reject_unknown(changes, self.names, self._variant, extra=", R_or")
        values.update(changes)
        return Groups(self._variant, values, R_or=r_or)

    def to_variant(self, variant: str, **extra: Any) -> Groups:
        """Project onto another variant (``pip_viv`` -> ``pip_dry`` or ``riser_viv``).

        Names the target needs that this variant lacks must be given in ``extra``.
        """
        variant = _check_variant(variant)
        values = self.as_dict()
        values.update(extra)
        names = PARAM_NAMES[variant]
        r_or = self._R_or if variant != "riser_viv" else None
        return Groups(variant, {n: values[n] for n in names if n in values}, R_or=r_or)

    # -- value semantics -----------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Groups):
            return NotImplemented
        return (self._variant, self._values, self._R_or) == (
            other._variant,
            other._values,
            other._R_or,
        )

    def __hash__(self) -> int:
        return hash((self._variant, self._values, self._R_or))

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_groups, (self._variant, self.as_dict(), self._R_or))

    def __repr__(self) -> str:
        body = ", ".join(f"{n}={v!r}" for n, v in self.as_dict().items())
        tail = f", R_or={self._R_or!r}" if self._R_or is not None else ""
        return f"Groups({self._variant!r}, {body}{tail})"


def _reject_unknown(given: Mapping[str, Any], names: Sequence[str], variant: str,
                    extra: str = "") -> None:
    """Raise ParameterError naming the entries of ``given`` that are not in ``names``."""
    unknown = [n for n in given if n not in names]
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {', '.join(unknown)} for variant {variant!r}: "
            f"allowed {', '.join(names)}{extra}"
        )


def validate(groups: Groups) -> Groups:
    """Re-check a :class:`Groups` against the validation table and return it.

    Construction already validates; this is for values that arrive from elsewhere (a pickled
    object from another version, a subclass).

    Raises
    ------
    ParameterError
        Naming the first offending parameter, its value and the allowed range.
    """
    if not isinstance(groups, Groups):
        raise ParameterError(f"groups = {groups!r} is not a pipsym.params.Groups")
    _check_values(groups.variant, groups.as_dict(), groups.R_or)
    return groups


# --------------------------------------------------------------------------------------------
# Tables 1 and 2
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Table1:
    """Table 1 of the paper: the reduced-order and contact model, dimensional, as printed.

    The frequencies are 0.4 pi, 10 pi, 0.8 pi and 4 pi rad/s rounded to the printed digits; we keep
    the printed values, so ``w_lr / w_ld = 2.00008`` rather than Table 2's eta_w = 2 (the groups
    change in the fifth digit; Omega_c / Omega_ld = 1.8425 either way).
    """

    w_ld: float = 1.2566  #: drill-string lateral natural frequency, rad/s
    w_td: float = 31.4159  #: drill-string torsional natural frequency, rad/s
    w_lr: float = 2.5133  #: riser lateral natural frequency, rad/s
    w0_range: tuple[float, float] = (0.0, 12.566)  #: driving speed range, rad/s
    zeta_ld: float = 0.01
    zeta_td: float = 0.5
    zeta_lr: float = 1.5e-3
    zeta_lf1: float = 1.2e-4
    zeta_lf2: float = 1e-7
    w_rb: float = 1000.0  #: impact natural frequency sqrt(k_rb/m_d), rad/s
    zeta_rb: float = 0.05
    mu0_range: tuple[float, float] = (0.01, 0.40)
    V_st: float = 2e-3  #: critical stick velocity, m/s


@dataclass(frozen=True)
class Table2:
    """Table 2 of the paper: the non-dimensional system, plus what the text fixes elsewhere.

    ``C_DM = 1.101`` is printed; the kernels take ``C_D0 = C_DM + alpha C_L0^2/2 = 1.2``
    (eq. 22). ``eta_m`` is m_d/m_rs (E8), ``eta_w = w_lr/w_ld`` (E8: eq. 27 prints the inverse).
    Not in the table: ``C_a = 1`` (section 2.1), ``R_or = 0.5`` and ``d_or = 1 m`` (MODEL.md
    section 5), ``R_ir = R_od + R_0 = 0.45``.
    """

    Ur_range: tuple[float, float] = (0.0, 14.0)
    St: float = 0.2
    C_L0: float = 0.3
    C_DM: float = 1.101
    alpha: float = 2.2
    eps: float = 0.08
    kappa: float = 5.0
    A: float = 20.0
    eta_m: float = 0.2528
    eta_w: float = 2.0
    m_star: float = 2.6
    R_id: float = 0.3188
    R_od: float = 0.375
    R_0: float = 0.075
    C_a: float = 1.0
    R_or: float = 0.5
    d_or: float = 1.0  #: m

    @property
    def C_D0(self) -> float:
        """Drag coefficient of a fixed cylinder, C_DM + alpha C_L0^2 / 2 (eq. 22): 1.2."""
        return self.C_DM + self.alpha * self.C_L0**2 / 2.0

    @property
    def R_ir(self) -> float:
        """Riser inner radius R_od + R_0 = 0.45."""
        return self.R_od + self.R_0

    @property
    def gap_ratio(self) -> float:
        """R_od / R_0 = 5 (Fig. 14)."""
        return self.R_od / self.R_0


def table1() -> Table1:
    """Table 1 of the paper (dimensional: frequencies in rad/s, V_st in m/s)."""
    return Table1()


def table2() -> Table2:
    """Table 2 of the paper (dimensionless), with C_D0, C_a, R_or, d_or added."""
    return Table2()


# --------------------------------------------------------------------------------------------
# Builders
# --------------------------------------------------------------------------------------------

BUILDER_BOUNDS: Mapping[str, Bound] = MappingProxyType(
    {
        "Ur": _nonneg("reduced velocity 2 pi V / (w_lr d_or); 0 = no flow, pip_dry only"),
        "drive": _nonneg("drive speed Omega_0 / Omega_ld"),
        "gap_ratio": _pos("R_od / R_0"),
        "eccentricity": Bound(0.0, 1.0, True, False, "e / R_0"),
        "R_ir": _pos("riser inner radius r_ir / d_or"),
        "St": _pos("Strouhal number"),
        "mu0": _nonneg("friction coefficient"),
    }
)
"""Allowed ranges of the inputs of :func:`paper_groups` and :func:`single_riser_groups`."""


def _flow_required(name: str, value: float, variant: str, convention: str) -> ParameterError:
    return ParameterError(
        f"{name} = {_fmt(value)} is out of range for variant {variant!r}: allowed "
        f"0 < {name} < inf ({convention} is valid only for 'pip_dry': the flow variants need a "
        f"current)"
    )


def paper_groups(
    variant: str = "pip_viv",
    *,
    Ur: float = 6.0,
    mu0: float = 0.2,
    drive: float = 1.04,
    gap_ratio: float = 5.0,
    eccentricity: float = 0.1,
    St: float = 0.2,
    R_ir: float = 0.45,
    **overrides: Any,
) -> Groups:
    """The groups of the paper's runs, from the quantities the paper varies (Tables 1, 2).

    Parameters
    ----------
    variant : str
        ``"pip_viv"``, ``"pip_dry"`` or ``"riser_viv"`` (the latter a Table-2 riser, not tuned;
        for Fig. 14's tuned riser use :func:`single_riser_groups`).
    Ur : float
        Reduced velocity 2 pi V / (w_lr d_or) (section 2.3). For Ur > 0 the time scale is the
        Strouhal frequency w_s = 2 pi St V / d_or = St w_lr Ur, so Omega_x = w_x / (St w_lr Ur)
        and Omega_lr = 1 / (St Ur). Ur = 0 is the paper's no-flow convention (section 3.1:
        s = 1, w_s = 1 rad/s, so Omega_x = w_x numerically and time is in seconds); it is valid
        only for ``pip_dry``.
    mu0 : float
        Friction coefficient (Table 1: 0.01-0.40).
    drive : float
        Drive speed as a multiple of Omega_ld: Omega_0 = drive * Omega_ld (the paper quotes
        drive speeds so, e.g. 1.04 and 3.64 in Figs. 9, 10).
    gap_ratio : float
        R_od / R_0 (5 in Table 2, 2.5 in Fig. 16). Keeping R_ir fixed,
        R_od = R_ir g / (g + 1) and R_0 = R_ir / (g + 1) (g = 2.5: R_od = 0.3214,
        R_0 = 0.1286); R_id and eta_m stay at Table 2's values (MODEL.md section 5). Below
        g = R_id / (R_ir - R_id) = 2.43 the drill string's wall vanishes (R_id >= R_od) and
        validation fails.
    eccentricity : float
        e / R_0, in [0, 1); e_star = eccentricity * R_0. The paper never states e: the default
        0.1 is an assumption (MODEL.md section 5) and results that depend on it must say so.
    St : float
        Strouhal number (0.2).
    R_ir : float
        Riser inner radius r_ir / d_or (0.45; R_or = 0.5).
    **overrides
        Any group of the variant, set after the above (e.g. ``A=12``, ``Omega_0=...``).

    Returns
    -------
    Groups
        With R_or = 0.5 for the PIP variants. Other groups: Table 1 damping ratios (zeta_lf1,
        zeta_lf2 as printed, E11), Omega_rb = w_rb / w_s with w_rb = 1000 rad/s,
        v_st = V_st / (d_or w_s) with V_st = 2e-3 m/s and d_or = 1 m, C_D0 = 1.2, C_a = 1.

    Raises
    ------
    ParameterError
        For inputs out of :data:`BUILDER_BOUNDS` (e.g. Ur = 0 with a flow variant) or resulting
        groups out of the validation table.
    """
    variant = _check_variant(variant)
    Ur = _check_bound("Ur", _as_float("Ur", Ur), BUILDER_BOUNDS)
    mu0 = _check_bound("mu0", _as_float("mu0", mu0), BUILDER_BOUNDS)
    drive = _check_bound("drive", _as_float("drive", drive), BUILDER_BOUNDS)
    g = _check_bound("gap_ratio", _as_float("gap_ratio", gap_ratio), BUILDER_BOUNDS)
    ecc = _check_bound("eccentricity", _as_float("eccentricity", eccentricity), BUILDER_BOUNDS)
    St = _check_bound("St", _as_float("St", St), BUILDER_BOUNDS)
    R_ir = _check_bound("R_ir", _as_float("R_ir", R_ir), BUILDER_BOUNDS)
    t1, t2 = table1(), table2()
    if Ur == 0.0:
        if variant in FLOW_VARIANTS:
            raise _flow_required(
                "Ur", Ur, variant, "Ur = 0, the paper's no-flow convention w_s = 1,"
            )
        w_s = 1.0
    else:
        w_s = St * t1.w_lr * Ur
    with np.errstate(all="ignore"):
        Omega_ld = float(np.float64(t1.w_ld) / w_s)
        values: dict[str, float] = {
            "Omega_ld": Omega_ld,
            "Omega_td": float(np.float64(t1.w_td) / w_s),
            "Omega_lr": (
                float(np.float64(t1.w_lr) / w_s)
                if Ur == 0.0
                else float(1.0 / (np.float64(St) * Ur))
            ),
            "Omega_rb": float(np.float64(t1.w_rb) / w_s),
            "Omega_0": float(np.float64(drive) * Omega_ld),
            "zeta_ld": t1.zeta_ld,
            "zeta_td": t1.zeta_td,
            "zeta_lr": t1.zeta_lr,
            "zeta_lf1": t1.zeta_lf1,
            "zeta_lf2": t1.zeta_lf2,
            "zeta_rb": t1.zeta_rb,
            "mu0": mu0,
            "v_st": float(np.float64(t1.V_st) / (t2.d_or * w_s)),
            "R_id": t2.R_id,
            "R_od": float(np.float64(R_ir) * g / (g + 1.0)),
            "R_0": float(np.float64(R_ir) / (g + 1.0)),
            "eta_m": t2.eta_m,
            "St": St,
            "C_L0": t2.C_L0,
            "C_D0": t2.C_D0,
            "alpha": t2.alpha,
            "eps": t2.eps,
            "kappa": t2.kappa,
            "A": t2.A,
            "m_star": t2.m_star,
            "C_a": t2.C_a,
        }
    values["e_star"] = float(np.float64(ecc) * values["R_0"])
    names = PARAM_NAMES[variant]
    chosen = {n: values[n] for n in names}
    _reject_unknown(overrides, names, variant)
    chosen.update(overrides)
    return Groups(variant, chosen, R_or=None if variant == "riser_viv" else t2.R_or)


def coupling_frequency(
    groups: Groups | Mapping[str, float] | None = None,
    *,
    Omega_ld: float | None = None,
    Omega_lr: float | None = None,
    eta_m: float | None = None,
) -> float:
    """The PIP coupling frequency Omega_c of eq. (33), in the groups (E8).

    With the drill string stuck to the riser the two move as one body (section 3.1):
    w_c^2 = (k_ld + k_lr) / (m_d + m_rs) (33). Dividing by m_rs and w_s^2, with
    k_ld = m_d w_ld^2, k_lr = m_rs w_lr^2 (eq. 11) and eta_m = m_d / m_rs,

        Omega_c = sqrt((eta_m Omega_ld^2 + Omega_lr^2) / (1 + eta_m)).

    Table 2 (eta_m = 0.2528, Omega_lr = 2 Omega_ld) gives Omega_c = 1.8425 Omega_ld, the
    paper's number. E8: this needs eta_m = m_d / m_rs (riser mass with added mass); with eq.
    (27)'s m_d / m_r = 0.2528, i.e. m_d / m_rs = 0.2528 m*/(1 + m*) = 0.1826, it is 1.8807
    (1.8806 with Omega_lr = 2 Omega_ld exactly; 1.8807 with Table 1's printed 2.5133 / 1.2566).
    Eq. (34) as printed gives neither: 0.5372 with eta_w = 2 and 1.9213 with eq. (27)'s
    eta_w = w_ld / w_lr = 1/2 (see :func:`eq34_as_printed`). We use (33).

    Parameters
    ----------
    groups : Groups or mapping, optional
        Anything holding ``Omega_ld``, ``Omega_lr`` and ``eta_m`` (a PIP variant's groups).
    Omega_ld, Omega_lr, eta_m : float, optional
        Given directly (override ``groups``); ratios work too (Omega_ld = 1 gives
        Omega_c / Omega_ld).

    Returns
    -------
    float
        Omega_c, in the units of Omega_ld and Omega_lr.
    """
    given: dict[str, float | None] = {"Omega_ld": Omega_ld, "Omega_lr": Omega_lr, "eta_m": eta_m}
    for name in given:
        if given[name] is None and groups is not None:
            try:
                given[name] = groups[name]
            except (KeyError, TypeError):
                given[name] = None
        if given[name] is None:
            raise ParameterError(f"coupling_frequency needs {name} (from groups or a keyword)")
    ld, lr, em = (_check_bound(n, _as_float(n, given[n]), BOUNDS) for n in given)
    with np.errstate(all="ignore"):
        ld64, lr64, em64 = np.float64(ld), np.float64(lr), np.float64(em)
        result = float(np.sqrt((em64 * ld64 * ld64 + lr64 * lr64) / (1.0 + em64)))
    if not math.isfinite(result):
        raise ParameterError(f"coupling frequency overflows: Omega_ld = {ld}, Omega_lr = {lr}")
    return result


def eq34_as_printed(eta_m: float, eta_w: float, m_star: float) -> float:
    """Eq. (34) exactly as printed, Omega_c / Omega_ld (kept only to document E8).

    (1/eta_w) sqrt((1 + m*(1 + eta_w eta_m)) / (1 + m*(1 + eta_m))): 0.5372 for Table 2 with
    eta_w = 2, 1.9213 with eta_w = 1/2; neither is the paper's 1.8425 (use
    :func:`coupling_frequency`).
    """
    return (1.0 / eta_w) * math.sqrt(
        (1.0 + m_star * (1.0 + eta_w * eta_m)) / (1.0 + m_star * (1.0 + eta_m))
    )


def single_riser_groups(
    Ur: float = 6.0,
    *,
    St: float = 0.2,
    pip: Groups | None = None,
    **overrides: Any,
) -> Groups:
    """The single riser of Fig. 14, tuned to the PIP coupling frequency (section 4.1).

    ``riser_viv`` groups whose natural frequency is the PIP's Omega_c, on the PIP's Ur axis
    (Ur = 2 pi V / (w_lr d_or) with the PIP riser's w_lr, so a given Ur is the same current for
    both):

        Omega_lr_single = (Omega_c / Omega_lr) / (St Ur),

    with Omega_c / Omega_lr = 0.9212 from :func:`coupling_frequency` of the Table 2 PIP (or of
    ``pip``). Everything else (zeta_lr, wake parameters, m*, C_a) as in Tables 1, 2.

    Parameters
    ----------
    Ur : float
        Reduced velocity, > 0.
    St : float
        Strouhal number.
    pip : Groups, optional
        A PIP whose Omega_c / Omega_lr to use instead of Table 2's.
    **overrides
        Any ``riser_viv`` group, set last.

    Raises
    ------
    ParameterError
        Ur <= 0 (naming Ur), or invalid groups.
    """
    Ur = _check_bound("Ur", _as_float("Ur", Ur), BUILDER_BOUNDS)
    if Ur == 0.0:
        raise _flow_required("Ur", Ur, "riser_viv", "Ur = 0, the paper's no-flow convention,")
    St = _check_bound("St", _as_float("St", St), BUILDER_BOUNDS)
    if pip is None:
        t1, t2 = table1(), table2()
        ratio = coupling_frequency(Omega_ld=t1.w_ld, Omega_lr=t1.w_lr, eta_m=t2.eta_m) / t1.w_lr
    else:
        ratio = coupling_frequency(pip) / pip["Omega_lr"]
    base = paper_groups("riser_viv", Ur=Ur, St=St)
    values = base.as_dict()
    with np.errstate(all="ignore"):
        values["Omega_lr"] = float(np.float64(ratio) / (np.float64(St) * Ur))
    unknown = [n for n in overrides if n not in values]
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {', '.join(unknown)} for variant 'riser_viv': "
            f"allowed {', '.join(values)}"
        )
    values.update(overrides)
    return Groups("riser_viv", values)


# --------------------------------------------------------------------------------------------
# Physical parameters
# --------------------------------------------------------------------------------------------

PHYSICAL_BOUNDS: Mapping[str, Bound] = MappingProxyType(
    {
        "m_d": _pos("drill-string mass, kg"),
        "m_r": _pos("riser mass, kg"),
        "rho": _pos("sea-water density, kg/m^3"),
        "L": _pos("riser length, m"),
        "d_or": _pos("riser outer diameter, m"),
        "r_id": _nonneg("drill-string inner radius, m; r_id < r_od"),
        "r_od": _pos("drill-string outer radius, m; r_od < r_ir"),
        "r_ir": _pos("riser inner radius, m; r_ir < r_or"),
        "r_or": _pos("riser outer radius, m"),
        "k_ld": _pos("drill-string lateral stiffness, N/m"),
        "k_td": _pos("drill-string torsional stiffness, N m/rad"),
        "k_lr": _pos("riser lateral stiffness, N/m"),
        "k_rb": _pos("contact stiffness, N/m"),
        "c_ld": _nonneg("drill-string lateral damping, N s/m"),
        "c_td": _nonneg("drill-string torsional damping, N m s/rad"),
        "c_tf": _nonneg("drilling-fluid torsional damping, N m s/rad"),
        "c_lr": _nonneg("riser lateral damping, N s/m"),
        "c_lf": _nonneg("drilling-fluid lateral damping, N s/m (one value, E11)"),
        "c_rb": _nonneg("contact damping, N s/m"),
        "e": _nonneg("eccentricity, m; e < r_ir - r_od"),
        "V": _nonneg("current speed, m/s; 0 = no flow, pip_dry only"),
        "St": _pos("Strouhal number"),
        "w0": _nonneg("drive speed, rad/s"),
        "V_st": _pos("critical stick velocity, m/s"),
        "C_a": _pos("added-mass coefficient"),
    }
)
"""Allowed ranges of the SI inputs of :func:`from_physical` (plus r_id < r_od < r_ir < r_or and
e < r_ir - r_od)."""


def from_physical(
    *,
    m_d: float,
    m_r: float,
    rho: float,
    L: float,
    d_or: float,
    r_id: float,
    r_od: float,
    r_ir: float,
    r_or: float,
    k_ld: float,
    k_td: float,
    k_lr: float,
    k_rb: float,
    c_ld: float,
    c_td: float,
    c_tf: float,
    c_lr: float,
    c_lf: float,
    c_rb: float,
    e: float,
    V: float,
    w0: float,
    mu0: float,
    St: float = 0.2,
    V_st: float = 2e-3,
    C_a: float = 1.0,
    C_L0: float = 0.3,
    C_D0: float = 1.2,
    alpha: float = 2.2,
    eps: float = 0.08,
    kappa: float = 5.0,
    A: float = 20.0,
    added_mass: Literal["potential", "literal"] = "potential",
    variant: str = "pip_viv",
) -> Groups:
    """Map physical SI parameters to the dimensionless groups (eqs. 11-12, 27-29).

    The mapping:

    - added mass (E10): ``m_ar = C_a rho pi d_or^2 L / 4`` (``"potential"``, default) or
      ``C_a rho d_or^2 L / 4`` (``"literal"``, as section 2.1 prints);
      ``m_rs = m_r + m_ar``, ``m_star = m_r / m_ar``, ``eta_m = m_d / m_rs`` (E8);
    - ``J_d = m_d (r_id^2 + r_od^2) / 2`` (eq. 1);
    - eq. (11): ``w_ld = sqrt(k_ld/m_d)``, ``w_lr = sqrt(k_lr/m_rs)``, ``w_td = sqrt(k_td/J_d)``,
      ``w_rb = sqrt(k_rb/m_d)``;
    - eq. (12): ``zeta_ld = c_ld/(2 m_d w_ld)``, ``zeta_lr = c_lr/(2 m_rs w_lr)``,
      ``zeta_td = (c_td + c_tf)/(2 J_d w_td)``, ``zeta_rb = c_rb/(2 m_d w_rb)``, and from the ONE
      ``c_lf`` both ``zeta_lf1 = c_lf/(2 m_d w_ld)`` and ``zeta_lf2 = c_lf/(2 m_rs w_lr)``, so
      ``zeta_lf2 = zeta_lf1 eta_m / eta_w`` with ``eta_w = w_lr / w_ld`` (E11: Table 2's pair
      1.2e-4, 1e-7 cannot come from one c_lf);
    - scales (eqs. 28-29): for V > 0, ``w_s = 2 pi St V / d_or`` and length ``s = d_or``; for
      V = 0 the paper's Ur = 0 convention ``w_s = 1 rad/s``, ``s = 1 m`` (only ``pip_dry``);
      ``Omega_x = w_x / w_s``, ``Omega_0 = w0 / w_s``, ``v_st = V_st / (s w_s)``,
      ``e_star = e / s``, ``R_x = r_x / s``, ``R_0 = (r_ir - r_od) / s``, ``R_or = r_or / s``.

    Parameters
    ----------
    m_d, m_r, rho, L, d_or, r_id, r_od, r_ir, r_or, k_ld, k_td, k_lr, k_rb, c_ld, c_td, c_tf, \
c_lr, c_lf, c_rb, e, V, w0, V_st : float
        SI values (see :data:`PHYSICAL_BOUNDS`).
    mu0, St, C_a, C_L0, C_D0, alpha, eps, kappa, A : float
        Dimensionless coefficients (defaults: Table 2, C_D0 = 1.2, C_a = 1).
    added_mass : {"potential", "literal"}
        The E10 switch.
    variant : str
        The kernel variant whose groups to return.

    Returns
    -------
    Groups
        With ``R_or`` set (PIP variants).

    Raises
    ------
    ParameterError
        For any SI value out of range (named), ``V = 0`` with a flow variant, or resulting groups
        out of the validation table.
    """
    variant = _check_variant(variant)
    if added_mass not in ("potential", "literal"):
        raise ParameterError(
            f"added_mass = {added_mass!r} is not known: allowed 'potential', 'literal' (E10)"
        )
    raw = {
        "m_d": m_d, "m_r": m_r, "rho": rho, "L": L, "d_or": d_or, "r_id": r_id, "r_od": r_od,
        "r_ir": r_ir, "r_or": r_or, "k_ld": k_ld, "k_td": k_td, "k_lr": k_lr, "k_rb": k_rb,
        "c_ld": c_ld, "c_td": c_td, "c_tf": c_tf, "c_lr": c_lr, "c_lf": c_lf, "c_rb": c_rb,
        "e": e, "V": V, "St": St, "w0": w0, "V_st": V_st, "C_a": C_a,
    }  # fmt: skip
    x = {n: _check_bound(n, _as_float(n, v), PHYSICAL_BOUNDS) for n, v in raw.items()}
    for inner, outer in (("r_id", "r_od"), ("r_od", "r_ir"), ("r_ir", "r_or")):
        if not x[inner] < x[outer]:
            raise ParameterError(
                f"{inner} = {_fmt(x[inner])} is out of range: allowed "
                f"{'0 <=' if inner == 'r_id' else '0 <'} {inner} < {outer} = {_fmt(x[outer])}"
            )
    gap = x["r_ir"] - x["r_od"]
    if not x["e"] < gap:
        raise ParameterError(
            f"e = {_fmt(x['e'])} is out of range: allowed 0 <= e < r_ir - r_od = {_fmt(gap)} "
            f"(eccentric mass inside the gap; our bound)"
        )
    if x["V"] == 0.0 and variant in FLOW_VARIANTS:
        raise _flow_required("V", 0.0, variant, "V = 0, the paper's no-flow convention w_s = 1,")
    f = {n: np.float64(v) for n, v in x.items()}
    with np.errstate(all="ignore"):
        pi_factor = np.pi if added_mass == "potential" else 1.0
        m_ar = f["C_a"] * f["rho"] * pi_factor * f["d_or"] * f["d_or"] * f["L"] / 4.0
        m_rs = f["m_r"] + m_ar
        J_d = f["m_d"] * (f["r_id"] * f["r_id"] + f["r_od"] * f["r_od"]) / 2.0
        w_ld = np.sqrt(f["k_ld"] / f["m_d"])
        w_lr = np.sqrt(f["k_lr"] / m_rs)
        w_td = np.sqrt(f["k_td"] / J_d)
        w_rb = np.sqrt(f["k_rb"] / f["m_d"])
        if x["V"] > 0.0:
            w_s = 2.0 * np.pi * f["St"] * f["V"] / f["d_or"]
            s = f["d_or"]
        else:
            w_s = np.float64(1.0)
            s = np.float64(1.0)
        g = {
            "Omega_ld": w_ld / w_s,
            "Omega_td": w_td / w_s,
            "Omega_lr": w_lr / w_s,
            "Omega_rb": w_rb / w_s,
            "Omega_0": f["w0"] / w_s,
            "zeta_ld": f["c_ld"] / (2.0 * f["m_d"] * w_ld),
            "zeta_td": (f["c_td"] + f["c_tf"]) / (2.0 * J_d * w_td),
            "zeta_lr": f["c_lr"] / (2.0 * m_rs * w_lr),
            "zeta_lf1": f["c_lf"] / (2.0 * f["m_d"] * w_ld),
            "zeta_lf2": f["c_lf"] / (2.0 * m_rs * w_lr),
            "zeta_rb": f["c_rb"] / (2.0 * f["m_d"] * w_rb),
            "mu0": mu0,
            "v_st": f["V_st"] / (s * w_s),
            "e_star": f["e"] / s,
            "R_id": f["r_id"] / s,
            "R_od": f["r_od"] / s,
            "R_0": (f["r_ir"] - f["r_od"]) / s,
            "eta_m": f["m_d"] / m_rs,
            "St": f["St"],
            "C_L0": C_L0,
            "C_D0": C_D0,
            "alpha": alpha,
            "eps": eps,
            "kappa": kappa,
            "A": A,
            "m_star": f["m_r"] / m_ar,
            "C_a": f["C_a"],
        }
        R_or = float(f["r_or"] / s)
    values = {n: (float(v) if isinstance(v, np.floating) else v) for n, v in g.items()}
    names = PARAM_NAMES[variant]
    return Groups(
        variant,
        {n: values[n] for n in names},
        R_or=None if variant == "riser_viv" else R_or,
    )


def paper_physical(
    Ur: float = 6.0,
    *,
    mu0: float = 0.2,
    drive: float = 1.04,
    gap_ratio: float = 5.0,
    eccentricity: float = 0.1,
    St: float = 0.2,
    rho: float = 1025.0,
    L: float = 1.0,
    d_or: float = 1.0,
    R_ir: float = 0.45,
) -> dict[str, float]:
    """One SI realization of Tables 1 and 2: keyword arguments for :func:`from_physical`.

    ``m_ar = rho pi d_or^2 L / 4`` (C_a = 1), ``m_r = m* m_ar``, ``m_d = eta_m (m_r + m_ar)``,
    radii ``R_x d_or`` (r_or = 0.5 d_or), stiffnesses from Table 1's frequencies (eq. 11),
    dampings from its ratios (eq. 12; all torsional damping in c_td, c_tf = 0; c_lf from
    zeta_lf1, so zeta_lf2 comes out as zeta_lf1 eta_m / eta_w = 1.5167e-5, not Table 2's 1e-7,
    E11), ``V = Ur w_lr d_or / (2 pi)``, ``w0 = drive w_ld``, ``e = eccentricity (r_ir - r_od)``.
    ``from_physical(**paper_physical(Ur, ...))`` reproduces :func:`paper_groups` except for
    zeta_lf2 (and, for Ur = 0, needs d_or = 1 m since that convention scales lengths by 1 m).
    ``rho`` and ``L`` are arbitrary (they cancel); the paper gives neither.
    """
    t1, t2 = table1(), table2()
    Ur = _check_bound("Ur", _as_float("Ur", Ur), BUILDER_BOUNDS)
    g = _check_bound("gap_ratio", _as_float("gap_ratio", gap_ratio), BUILDER_BOUNDS)
    m_ar = rho * math.pi * d_or * d_or * L / 4.0
    m_r = t2.m_star * m_ar
    m_rs = m_r + m_ar
    m_d = t2.eta_m * m_rs
    r_od = R_ir * g / (g + 1.0) * d_or
    r_ir = R_ir * d_or
    r_id = t2.R_id * d_or
    J_d = m_d * (r_id * r_id + r_od * r_od) / 2.0
    return {
        "m_d": m_d,
        "m_r": m_r,
        "rho": rho,
        "L": L,
        "d_or": d_or,
        "r_id": r_id,
        "r_od": r_od,
        "r_ir": r_ir,
        "r_or": t2.R_or * d_or,
        "k_ld": m_d * t1.w_ld**2,
        "k_td": J_d * t1.w_td**2,
        "k_lr": m_rs * t1.w_lr**2,
        "k_rb": m_d * t1.w_rb**2,
        "c_ld": 2.0 * m_d * t1.w_ld * t1.zeta_ld,
        "c_td": 2.0 * J_d * t1.w_td * t1.zeta_td,
        "c_tf": 0.0,
        "c_lr": 2.0 * m_rs * t1.w_lr * t1.zeta_lr,
        "c_lf": 2.0 * m_d * t1.w_ld * t1.zeta_lf1,
        "c_rb": 2.0 * m_d * t1.w_rb * t1.zeta_rb,
        "e": eccentricity * (r_ir - r_od),
        "V": Ur * t1.w_lr * d_or / (2.0 * math.pi),
        "w0": drive * t1.w_ld,
        "mu0": mu0,
        "St": St,
        "V_st": t1.V_st,
        "C_a": t2.C_a,
        "C_L0": t2.C_L0,
        "C_D0": t2.C_D0,
        "alpha": t2.alpha,
        "eps": t2.eps,
        "kappa": t2.kappa,
        "A": t2.A,
    }


# --------------------------------------------------------------------------------------------
# State and step checks
# --------------------------------------------------------------------------------------------


def check_state(variant: str, y: Any) -> np.ndarray:
    """Check a state vector for a variant and return it as a new float64 array.

    Parameters
    ----------
    variant : str
        Kernel variant; the expected length is ``len(STATE_NAMES[variant])`` (12, 10, 6).
    y : array_like
        The state, positions then velocities (:data:`STATE_NAMES`).

    Raises
    ------
    ParameterError
        If ``y`` is not a one-dimensional real vector of the expected length (the message names
        the expected length and the state names) or has a non-finite entry (named).
    """
    variant = _check_variant(variant)
    names = STATE_NAMES[variant]
    n = len(names)
    expected = f"expected {n} for variant {variant!r}: ({', '.join(names)})"
    try:
        arr = np.array(y, dtype=np.float64, copy=True)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ParameterError(f"state y is not a real vector; {expected}") from exc
    if arr.ndim != 1:
        raise ParameterError(f"state y has shape {arr.shape}, {expected}")
    if arr.shape[0] != n:
        raise ParameterError(f"state y has length {arr.shape[0]}, {expected}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"state y[{i}] = {names[i]} = {_fmt(float(arr[i]))} is not finite "
            f"(variant {variant!r} needs {n} finite values)"
        )
    return arr


RK4_STABILITY_RADIUS: float = 2.6
"""Radius of a closed half-disk {|z| <= r, Re z <= 0} inside RK4's stability region.

RK4's amplification factor is R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24; |R| <= 1 reaches 2.785 on
the negative real axis and 2 sqrt(2) = 2.828 on the imaginary axis, but only 2.6156 at 122.7
degrees (arg z), the narrowest direction in the left half-plane. 2.6 keeps a 0.6% margin.
"""


def _mode_bound(omega: float, zeta: float) -> float:
    """Upper bound omega (zeta + sqrt(1 + zeta^2)) on |lambda| of z'' + 2 zeta omega z' +
    omega^2 z = 0, valid for every zeta >= 0 (underdamped |lambda| = omega; overdamped
    omega (zeta + sqrt(zeta^2 - 1)))."""
    w, z = np.float64(omega), np.float64(zeta)
    return float(w * (z + np.sqrt(1.0 + z * z)))


def _step(c: float, rate: float) -> float:
    """c / rate with c / 0 = inf and c / inf = 0."""
    with np.errstate(all="ignore"):
        return float(np.float64(c) / np.float64(rate)) if rate > 0.0 else math.inf


def rk4_step_limits(groups: Groups, *, normal_force: float | None = None) -> dict[str, float]:
    """Largest stable RK4 step (in tau) of each linear mode: mode name -> dt_max.

    Each mode z'' + 2 zeta omega z' + omega^2 z = 0 has eigenvalues with Re <= 0 and
    |lambda| <= omega (zeta + sqrt(1 + zeta^2)); RK4 is stable for |h lambda| <= 2.6 in every
    such direction (:data:`RK4_STABILITY_RADIUS`), so

        dt_max = 2.6 / (omega (zeta + sqrt(1 + zeta^2))).

    Modes (PIP variants):

    - ``"contact"``: during contact the relative normal coordinate Delta obeys
      Delta'' = -k (Omega_rb^2 Delta + 2 zeta_rb Omega_rb Delta'), k = 1 + eta_m + e*^2/j
      (inverse masses of the drill string, at most 1 + e*^2/j with the eccentric-mass coupling,
      j = (R_id^2 + R_od^2)/2, and of the riser, eta_m, in drill-string units), so
      omega = Omega_rb sqrt(k), zeta = zeta_rb sqrt(k). This is the stiffest linear mode.
    - ``"drill_lateral"`` (Omega_ld, zeta_ld + zeta_lf1), ``"torsion"`` (Omega_td, zeta_td),
      ``"riser"`` (Omega_lr, zeta_lr + zeta_lf2); ``riser_viv``: ``"riser"``.
    - ``"wake"`` (flow variants): frequency 1 with |eps|/2 as damping (the van der Pol
      oscillator's linear part, an estimate: it is self-excited).
    - ``"friction"`` (only if ``normal_force`` is given): in the stick zone |v_r| < v_st the
      regularized friction is a damper of rate mu0 f_n / v_st on the slip velocity, whose
      inverse mass is at most (sqrt(1 + e*^2/j) + R_od/sqrt(j))^2 + eta_m; a real eigenvalue
      lambda = -(mu0 f_n / v_st) * that, stable for h |lambda| <= 2.6. It depends on the contact
      force, so it is not part of the default bound, but with the paper's V_st it can be
      stiffer than the contact spring (e.g. Ur = 6, mu0 = 0.2, f_n = 10: dt_max = 1.9e-4
      against 6.6e-3 for the contact).

    Parameters
    ----------
    groups : Groups
    normal_force : float, optional
        The largest dimensionless contact force f_n expected (>= 0).
    """
    if not isinstance(groups, Groups):
        raise ParameterError(f"groups = {groups!r} is not a pipsym.params.Groups")
    g = groups
    limits: dict[str, float] = {}
    c = RK4_STABILITY_RADIUS
    with np.errstate(all="ignore"):
        if g.variant == "riser_viv":
            limits["riser"] = _step(c, _mode_bound(g.Omega_lr, g.zeta_lr))
        else:
            R_id, R_od, e = np.float64(g.R_id), np.float64(g.R_od), np.float64(g.e_star)
            j = (R_id * R_id + R_od * R_od) / 2.0
            ej = e * e / j if e > 0.0 else np.float64(0.0)
            sk = float(np.sqrt(1.0 + g.eta_m + ej))
            limits["contact"] = _step(c, _mode_bound(g.Omega_rb * sk, g.zeta_rb * sk))
            limits["drill_lateral"] = _step(c, _mode_bound(g.Omega_ld, g.zeta_ld + g.zeta_lf1))
            limits["torsion"] = _step(c, _mode_bound(g.Omega_td, g.zeta_td))
            limits["riser"] = _step(c, _mode_bound(g.Omega_lr, g.zeta_lr + g.zeta_lf2))
            if normal_force is not None:
                fn = _as_float("normal_force", normal_force)
                if not (math.isfinite(fn) and fn >= 0.0):
                    raise ParameterError(
                        f"normal_force = {_fmt(fn)} is out of range: "
                        f"allowed 0 <= normal_force < inf"
                    )
                inv_mass = (np.sqrt(1.0 + ej) + R_od / np.sqrt(j)) ** 2 + g.eta_m
                rate = float(np.float64(g.mu0) * fn / g.v_st * inv_mass)
                limits["friction"] = _step(c, rate)
        if g.variant in FLOW_VARIANTS:
            limits["wake"] = _step(c, _mode_bound(1.0, abs(g.eps) / 2.0))
    return limits


def max_stable_rk4_step(groups: Groups, *, normal_force: float | None = None) -> float:
    """Conservative largest stable RK4 step in tau: the minimum of :func:`rk4_step_limits`.

    For the PIP variants this is the contact mode,

        dt_max = 2.6 / (Omega_rb sqrt(k) (zeta_rb sqrt(k) + sqrt(1 + k zeta_rb^2))),
        k = 1 + eta_m + e_star^2 / j,  j = (R_id^2 + R_od^2) / 2,

    e.g. 6.62e-3 for Table 2 at Ur = 6 (Omega_rb = 331.6) and 2.20e-3 (seconds) at Ur = 0.
    Linear stability only: it does not bound the error, and it ignores the stick-zone friction
    unless ``normal_force`` is given (see :func:`rk4_step_limits`).
    """
    return min(rk4_step_limits(groups, normal_force=normal_force).values())


_MODE_TEXT = {
    "contact": "the contact stiffness",
    "drill_lateral": "the drill-string lateral mode",
    "torsion": "the torsional mode",
    "riser": "the riser mode",
    "wake": "the wake oscillator",
    "friction": "the stick-zone friction",
}


def check_rk4_step(groups: Groups, dt: float, *, normal_force: float | None = None) -> float:
    """Raise if a fixed RK4 step ``dt`` (in tau) exceeds :func:`max_stable_rk4_step`.

    Returns
    -------
    float
        The stable limit dt_max.

    Raises
    ------
    ParameterError
        ``dt = ... is too large for the contact stiffness: RK4 is stable for dt <= ...
        (Omega_rb = ...)`` (or the mode that limits), or dt not finite and positive.
    """
    dt = _as_float("dt", dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f"dt = {_fmt(dt)} is out of range: allowed 0 < dt < inf")
    limits = rk4_step_limits(groups, normal_force=normal_force)
    mode = min(limits, key=limits.__getitem__)
    dt_max = limits[mode]
    if dt > dt_max:
        g = groups
        if mode == "contact":
            detail = (
                f"Omega_rb = {g.Omega_rb:.6g}, zeta_rb = {g.zeta_rb:.6g}, eta_m = {g.eta_m:.6g}"
            )
        elif mode == "friction":
            detail = f"mu0 = {g.mu0:.6g}, f_n = {normal_force:.6g}, v_st = {g.v_st:.6g}"
        elif mode == "wake":
            detail = f"eps = {g.eps:.6g}"
        else:
            key = {"drill_lateral": "Omega_ld", "torsion": "Omega_td", "riser": "Omega_lr"}[mode]
            detail = f"{key} = {g[key]:.6g}"
        raise ParameterError(
            f"dt = {_fmt(dt)} is too large for {_MODE_TEXT[mode]}: RK4 is stable for "
            f"dt <= {dt_max:.6g} ({detail})"
        )
    return dt_max
