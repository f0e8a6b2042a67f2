"""Tables 1 and 2 of the paper and the builders of the groups the paper runs (the PIP layer).

:func:`paper_groups` builds the groups from the quantities the paper varies (Ur, mu0, drive
speed, gap ratio, eccentricity); :func:`single_riser_groups` the riser of Fig. 14 tuned to the
PIP coupling frequency; :func:`coupling_frequency` is eq. (33) (E8).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from ..validation import (
    Bound,
    ParameterError,
    as_float,
    check_bound,
    fmt,
    nonneg,
    plausible,
    positive,
    reject_unknown,
)
from .groups import BOUNDS, Groups
from .names import FLOW_VARIANTS, PARAM_NAMES, check_variant

__all__ = ["BUILDER_BOUNDS", "EXPLORED", "Table1", "Table2", "check_explored",
           "coupling_frequency", "eq34_as_printed", "paper_groups", "single_riser_groups",
           "table1", "table2"]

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
        "Ur": nonneg("reduced velocity 2 pi V / (w_lr d_or); 0 = no flow, pip_dry only"),
        "drive": nonneg("drive speed Omega_0 / Omega_ld"),
        "gap_ratio": positive("R_od / R_0"),
        "eccentricity": Bound(0.0, 1.0, True, False, "e / R_0"),
        "R_ir": positive("riser inner radius r_ir / d_or"),
        "St": positive("Strouhal number"),
        "mu0": nonneg("friction coefficient"),
    }
)
"""Allowed ranges of the inputs of :func:`paper_groups` and :func:`single_riser_groups`."""

EXPLORED: Mapping[str, tuple[float, float, str]] = MappingProxyType(
    {
        "Ur": (0.0, 14.0, "the paper's explored range (Table 2)"),
        "mu0": (0.01, 0.4, "the paper's explored range (Table 1)"),
        "drive": (0.0, 10.0, "the paper's explored drive range (Table 1: w0 <= 12.566 rad/s)"),
        "gap_ratio": (2.5, 5.0, "the paper's explored range (Figs. 14, 16)"),
    }
)
"""Builder inputs the paper explored: name -> (low, high, whose range). Values outside are
admissible (the validation table allows them) but unvalidated: :func:`check_explored` warns."""


def check_explored(*, strict: bool = False, **values: float) -> None:
    """Warn (``strict``: raise) for each value outside its :data:`EXPLORED` range."""
    for name, v in values.items():
        lo, hi, why = EXPLORED[name]
        plausible(name, v, lo, hi, why, strict=strict, stacklevel=4)


def _flow_required(name: str, value: float, variant: str, convention: str) -> ParameterError:
    return ParameterError(
        f"{name} = {fmt(value)} is out of range for variant {variant!r}: allowed "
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
    strict: bool = False,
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
    strict : bool
        Raise :class:`pipsym.validation.PlausibilityError` instead of warning
        (:class:`~pipsym.validation.PlausibilityWarning`) when Ur, mu0, the drive or the gap ratio
        leave the ranges the paper explored (:data:`EXPLORED`).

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
    variant = check_variant(variant)
    Ur = check_bound("Ur", as_float("Ur", Ur), BUILDER_BOUNDS)
    mu0 = check_bound("mu0", as_float("mu0", mu0), BUILDER_BOUNDS)
    drive = check_bound("drive", as_float("drive", drive), BUILDER_BOUNDS)
    g = check_bound("gap_ratio", as_float("gap_ratio", gap_ratio), BUILDER_BOUNDS)
    ecc = check_bound("eccentricity", as_float("eccentricity", eccentricity), BUILDER_BOUNDS)
    St = check_bound("St", as_float("St", St), BUILDER_BOUNDS)
    R_ir = check_bound("R_ir", as_float("R_ir", R_ir), BUILDER_BOUNDS)
    check_explored(strict=strict, Ur=Ur, mu0=mu0, drive=drive, gap_ratio=g)
    if Ur == 0.0 and variant in FLOW_VARIANTS:
        raise _flow_required("Ur", Ur, variant, "Ur = 0, the paper's no-flow convention w_s = 1,")
    values = _table_groups(Ur, mu0, drive, g, St, R_ir)
    values["e_star"] = float(np.float64(ecc) * values["R_0"])
    names = PARAM_NAMES[variant]
    chosen = {n: values[n] for n in names}
    reject_unknown(overrides, names, f"variant {variant!r}")
    chosen.update(overrides)
    return Groups(variant, chosen, R_or=None if variant == "riser_viv" else table2().R_or)


def _table_groups(Ur: float, mu0: float, drive: float, g: float, St: float, R_ir: float
                  ) -> dict[str, float]:
    """Every group of Tables 1-2 at these (checked) inputs but e_star (see paper_groups)."""
    t1, t2 = table1(), table2()
    w_s = 1.0 if Ur == 0.0 else St * t1.w_lr * Ur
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
    return values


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
    ld, lr, em = (check_bound(n, as_float(n, given[n]), BOUNDS) for n in given)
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
    strict: bool = False,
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
    strict : bool
        As for :func:`paper_groups` (Ur outside the paper's range is an error).

    Raises
    ------
    ParameterError
        Ur <= 0 (naming Ur), or invalid groups.
    """
    Ur = check_bound("Ur", as_float("Ur", Ur), BUILDER_BOUNDS)
    if Ur == 0.0:
        raise _flow_required("Ur", Ur, "riser_viv", "Ur = 0, the paper's no-flow convention,")
    St = check_bound("St", as_float("St", St), BUILDER_BOUNDS)
    if pip is None:
        t1, t2 = table1(), table2()
        ratio = coupling_frequency(Omega_ld=t1.w_ld, Omega_lr=t1.w_lr, eta_m=t2.eta_m) / t1.w_lr
    else:
        ratio = coupling_frequency(pip) / pip["Omega_lr"]
    base = paper_groups("riser_viv", Ur=Ur, St=St, strict=strict)
    values = base.as_dict()
    with np.errstate(all="ignore"):
        values["Omega_lr"] = float(np.float64(ratio) / (np.float64(St) * Ur))
    reject_unknown(overrides, list(values), "variant 'riser_viv'")
    values.update(overrides)
    return Groups("riser_viv", values)
