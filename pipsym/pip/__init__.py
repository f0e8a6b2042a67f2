"""The PIP layer: everything the runtime needs to know about the pipe-in-pipe model of Hou et
al. (2024), plugged in through the hooks of :mod:`pipsym.plugins`.

- parameters: Tables 1-2, :func:`paper_groups`, :func:`single_riser_groups`,
  :func:`from_physical`, the validation table and the RK4 step limits (:mod:`pipsym.pip.params`);
- states: :func:`default_state`, :func:`random_state`, :func:`whirl_state` and the continuation
  rule :func:`carry` (:mod:`pipsym.pip.states`);
- the family hooks (:data:`PIP`, :mod:`pipsym.pip.family`), registered on import;
- result conveniences: :func:`whirl_speed`, :func:`mean_whirl_speed`, :func:`contact_fraction`,
  :func:`regime`, ... (:mod:`pipsym.pip.measures`);
- the paper's cases, figures and claims (:mod:`pipsym.pip.figures`, :mod:`pipsym.pip.cases`,
  :mod:`pipsym.pip.reproduce`), imported on use.
"""

from __future__ import annotations

from .family import PIP, PipFamily, add_derived, groups_of, param_set
from .groups import Groups, validate
from .measures import (
    cf_amplitude,
    contact,
    contact_fraction,
    gamma_ratio,
    il_amplitude,
    mean_whirl_speed,
    regime,
    slip_velocity,
    whirl_speed,
)
from .names import PARAM_NAMES, STATE_NAMES, VARIANTS
from .states import carry, default_state, random_state, whirl_state
from .steps import check_rk4_step, default_dt, max_stable_rk4_step, rk4_step_limits
from .tables import coupling_frequency, paper_groups, single_riser_groups, table1, table2

__all__ = [
    "PARAM_NAMES",
    "PIP",
    "STATE_NAMES",
    "VARIANTS",
    "Groups",
    "PipFamily",
    "add_derived",
    "carry",
    "cf_amplitude",
    "check_rk4_step",
    "contact",
    "contact_fraction",
    "coupling_frequency",
    "default_dt",
    "default_state",
    "gamma_ratio",
    "groups_of",
    "il_amplitude",
    "max_stable_rk4_step",
    "mean_whirl_speed",
    "paper_groups",
    "param_set",
    "random_state",
    "regime",
    "rk4_step_limits",
    "single_riser_groups",
    "slip_velocity",
    "table1",
    "table2",
    "validate",
    "whirl_speed",
    "whirl_state",
]
