"""The PIP family's kernel layouts: variants, parameter and state names (docs/ARCHITECTURE.md).

The PIP kernels of ``generated/`` declare these in ``PARAM_NAMES`` / ``STATE_NAMES``;
:func:`check_param_names` proves a kernel matches what the builders of this layer produce. The
runtime itself never reads this table: it reads the kernel.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType

from ..validation import ParameterError

__all__ = ["FLOW_VARIANTS", "PARAM_NAMES", "STATE_NAMES", "VARIANTS", "ParamNamesError",
           "base_variant", "check_param_names", "check_state_names", "check_variant"]


class ParamNamesError(ParameterError):
    """A kernel's ``PARAM_NAMES`` (or ``STATE_NAMES``) differ from this module's."""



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


def check_variant(variant: object) -> str:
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
    return check_variant(name)


def _check_names(kind: str, variant: str, names: Sequence[str]) -> None:
    variant = base_variant(variant)
    expected = (PARAM_NAMES if kind == "PARAM_NAMES" else STATE_NAMES)[variant]
    try:
        got = tuple(str(n) for n in names)
    except TypeError as exc:
        raise ParamNamesError(f"{kind} of variant {variant!r} must be a sequence of str") from exc
    if got == expected:
        return
    parts = [f"{kind} of the kernel {variant!r} differ from pipsym.pip"]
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
    parts.append("regenerate the kernels (`pipsym derive`) or update pipsym/pip/names.py")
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
