"""The PIP model's dimensionless groups and their validation table (the PIP layer).

Everything a kernel of ``generated/`` needs in its parameter vector ``p`` is built here, checked
here and ordered here (``PARAM_NAMES``, docs/ARCHITECTURE.md). The paper is Hou, Long, Meng, Liu,
"Nonlinear coupled motions of a pipe-in-pipe system experiencing vortex-induced vibrations",
Nonlinear Dynamics (2024); equation and table numbers below are the paper's, "E<n>" are the
errata of ``MODEL.md`` section 6. This module must not import SymPy.

Contents: :class:`Groups` (validated on construction, ``to_array()`` in exactly the kernel's
``PARAM_NAMES`` order), :func:`validate`, the tables :data:`BOUNDS` and :data:`RELATIONS`.
Builders are in :mod:`pipsym.pip.tables`, SI inputs in :mod:`pipsym.pip.physical`, the RK4
step limits in :mod:`pipsym.pip.steps`.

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

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np

from ..validation import (
    Bound,
    ParameterError,
    as_float,
    check_bound,
    fmt,
    nonneg,
    positive,
    reject_unknown,
)
from .names import PARAM_NAMES, check_variant

__all__ = ["BOUNDS", "RELATIONS", "Bound", "Groups", "Relation", "validate"]

# --------------------------------------------------------------------------------------------
# Validation table
# --------------------------------------------------------------------------------------------


BOUNDS: Mapping[str, Bound] = MappingProxyType(
    {
        "Omega_ld": positive("drill-string lateral natural frequency w_ld / w_s (eq. 29)"),
        "Omega_td": positive("drill-string torsional natural frequency w_td / w_s (eq. 29)"),
        "Omega_lr": positive("riser lateral natural frequency w_lr / w_s (eq. 29)"),
        "Omega_rb": positive("contact frequency sqrt(k_rb/m_d) / w_s (eqs. 11, 29)"),
        "Omega_0": nonneg("drive speed w0 / w_s (eq. 29)"),
        "zeta_ld": nonneg("drill-string lateral damping ratio (eq. 12)"),
        "zeta_td": nonneg("torsional damping ratio (c_td + c_tf)/(2 J_d w_td) (eq. 12)"),
        "zeta_lr": nonneg("riser lateral damping ratio (eq. 12)"),
        "zeta_lf1": nonneg("drilling-fluid damping ratio, drill-string rows (eq. 12, E11)"),
        "zeta_lf2": nonneg("drilling-fluid damping ratio, riser rows (eq. 12, E11)"),
        "zeta_rb": nonneg("contact damping ratio (eq. 12)"),
        "mu0": nonneg("friction coefficient (eq. 17, Fig. 3c)"),
        "v_st": positive("critical stick velocity V_st / (d_or w_s)"),
        "e_star": nonneg("eccentricity e / d_or; also e_star < R_0 (our bound)"),
        "R_id": nonneg("drill-string inner radius r_id / d_or; also R_id < R_od"),
        "R_od": positive("drill-string outer radius r_od / d_or; also R_od + R_0 < R_or"),
        "R_0": positive("radial gap (r_ir - r_od) / d_or"),
        "eta_m": positive("mass ratio m_d / m_rs, riser mass with added mass (E8)"),
        "St": positive("Strouhal number"),
        "C_L0": nonneg("lift coefficient of a fixed cylinder (eq. 22)"),
        "C_D0": nonneg("drag coefficient of a fixed cylinder (C_DM = C_D0 - alpha C_L0^2/2)"),
        "alpha": nonneg("wake coupling parameter of eq. (22)"),
        "eps": nonneg("van der Pol parameter of eq. (23)"),
        "kappa": nonneg("in-line coupling parameter of eq. (23)"),
        "A": nonneg("cross-flow coupling parameter of eq. (23)"),
        "m_star": positive("mass ratio m_r / m_ar (eq. 27)"),
        "C_a": positive("added-mass coefficient"),
        "R_or": positive("riser outer radius r_or / d_or (metadata: bounds R_ir = R_od + R_0)"),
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


def _check_values(variant: str, values: Mapping[str, float], R_or: float | None) -> None:
    for name in PARAM_NAMES[variant]:
        check_bound(name, values[name], BOUNDS)
    v = dict(values)
    if R_or is not None:
        check_bound("R_or", R_or, BOUNDS)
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
                others = ", ".join(f"{n} = {fmt(v[n])}" for n in rel.needs if n != rel.name)
                note += f"; {others}"
            raise ParameterError(
                f"{rel.name} = {fmt(x)} is out of range: allowed {fmt(low.low)} {op} "
                f"{rel.name} < {rel.limit_text} = {fmt(limit)} ({note})"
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
        variant = check_variant(variant)
        names = PARAM_NAMES[variant]
        given: dict[str, Any] = dict(values) if values is not None else {}
        given.update(kwargs)
        reject_unknown(given, names, f"variant {variant!r}")
        missing = [n for n in names if n not in given]
        if missing:
            raise ParameterError(
                f"missing parameter(s) {', '.join(missing)} for variant {variant!r}"
            )
        vals = {n: as_float(n, given[n]) for n in names}
        r_or: float | None = None
        if R_or is not None:
            if variant == "riser_viv":
                raise ParameterError("R_or applies only to the PIP variants, not 'riser_viv'")
            r_or = as_float("R_or", R_or)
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
        names = PARAM_NAMES[check_variant(variant)]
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
        reject_unknown(changes, self.names, f"variant {self._variant!r}", extra=", R_or")
        values.update(changes)
        return Groups(self._variant, values, R_or=r_or)

    def to_variant(self, variant: str, **extra: Any) -> Groups:
        """Project onto another variant (``pip_viv`` -> ``pip_dry`` or ``riser_viv``).

        Names the target needs that this variant lacks must be given in ``extra``.
        """
        variant = check_variant(variant)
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
        raise ParameterError(f"groups = {groups!r} is not a pipsym.pip.Groups")
    _check_values(groups.variant, groups.as_dict(), groups.R_or)
    return groups
