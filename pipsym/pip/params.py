"""The PIP model's parameters in one namespace: Tables 1-2, builders, validation, RK4 limits.

This is the public face of the PIP layer's parameter modules (also importable as the older
``pipsym.params``):

- :mod:`pipsym.pip.names`: variants, ``PARAM_NAMES``, ``STATE_NAMES``, name checks;
- :mod:`pipsym.pip.groups`: :class:`Groups` and its validation table (below);
- :mod:`pipsym.pip.tables`: :func:`table1`, :func:`table2`, :func:`paper_groups`,
  :func:`single_riser_groups`, :func:`coupling_frequency` (eq. 33, E8);
- :mod:`pipsym.pip.physical`: :func:`from_physical`, :func:`paper_physical`;
- :mod:`pipsym.pip.steps`: :func:`check_state`, :func:`rk4_step_limits`,
  :func:`max_stable_rk4_step`, :func:`check_rk4_step`, :func:`default_dt`.
"""

from __future__ import annotations

from ..validation import Bound, ParameterError, PlausibilityError, PlausibilityWarning
from . import groups as _groups
from .groups import BOUNDS, RELATIONS, Groups, Relation, validate
from .names import (
    FLOW_VARIANTS,
    PARAM_NAMES,
    STATE_NAMES,
    VARIANTS,
    ParamNamesError,
    base_variant,
    check_param_names,
    check_state_names,
)
from .physical import PHYSICAL_BOUNDS, from_physical, paper_physical
from .steps import (
    RK4_STABILITY_RADIUS,
    check_rk4_step,
    check_state,
    default_dt,
    max_stable_rk4_step,
    rk4_step_limits,
)
from .tables import (
    BUILDER_BOUNDS,
    Table1,
    Table2,
    coupling_frequency,
    eq34_as_printed,
    paper_groups,
    single_riser_groups,
    table1,
    table2,
)

__doc__ = (__doc__ or "") + "\n" + (_groups.__doc__ or "")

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
    "PlausibilityError",
    "PlausibilityWarning",
    "Relation",
    "Table1",
    "Table2",
    "base_variant",
    "check_param_names",
    "check_rk4_step",
    "check_state",
    "check_state_names",
    "coupling_frequency",
    "default_dt",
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
