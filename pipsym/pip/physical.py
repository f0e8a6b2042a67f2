"""SI parameters to the PIP model's dimensionless groups (eqs. 11-12, 27-29, E8, E10, E11)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from ..validation import Bound, ParameterError, as_float, check_bound, fmt, nonneg, positive
from .groups import Groups
from .names import FLOW_VARIANTS, PARAM_NAMES, check_variant
from .tables import BUILDER_BOUNDS, _flow_required, table1, table2

__all__ = ["PHYSICAL_BOUNDS", "from_physical", "paper_physical"]

# --------------------------------------------------------------------------------------------
# Physical parameters
# --------------------------------------------------------------------------------------------

PHYSICAL_BOUNDS: Mapping[str, Bound] = MappingProxyType(
    {
        "m_d": positive("drill-string mass, kg"),
        "m_r": positive("riser mass, kg"),
        "rho": positive("sea-water density, kg/m^3"),
        "L": positive("riser length, m"),
        "d_or": positive("riser outer diameter, m"),
        "r_id": nonneg("drill-string inner radius, m; r_id < r_od"),
        "r_od": positive("drill-string outer radius, m; r_od < r_ir"),
        "r_ir": positive("riser inner radius, m; r_ir < r_or"),
        "r_or": positive("riser outer radius, m"),
        "k_ld": positive("drill-string lateral stiffness, N/m"),
        "k_td": positive("drill-string torsional stiffness, N m/rad"),
        "k_lr": positive("riser lateral stiffness, N/m"),
        "k_rb": positive("contact stiffness, N/m"),
        "c_ld": nonneg("drill-string lateral damping, N s/m"),
        "c_td": nonneg("drill-string torsional damping, N m s/rad"),
        "c_tf": nonneg("drilling-fluid torsional damping, N m s/rad"),
        "c_lr": nonneg("riser lateral damping, N s/m"),
        "c_lf": nonneg("drilling-fluid lateral damping, N s/m (one value, E11)"),
        "c_rb": nonneg("contact damping, N s/m"),
        "e": nonneg("eccentricity, m; e < r_ir - r_od"),
        "V": nonneg("current speed, m/s; 0 = no flow, pip_dry only"),
        "St": positive("Strouhal number"),
        "w0": nonneg("drive speed, rad/s"),
        "V_st": positive("critical stick velocity, m/s"),
        "C_a": positive("added-mass coefficient"),
    }
)
"""Allowed ranges of the SI inputs of :func:`from_physical` (plus r_id < r_od < r_ir < r_or and
e < r_ir - r_od)."""


def from_physical(
    *, m_d: float, m_r: float, rho: float, L: float, d_or: float, r_id: float, r_od: float,
    r_ir: float, r_or: float, k_ld: float, k_td: float, k_lr: float, k_rb: float, c_ld: float,
    c_td: float, c_tf: float, c_lr: float, c_lf: float, c_rb: float, e: float, V: float,
    w0: float, mu0: float, St: float = 0.2, V_st: float = 2e-3, C_a: float = 1.0,
    C_L0: float = 0.3, C_D0: float = 1.2, alpha: float = 2.2, eps: float = 0.08,
    kappa: float = 5.0, A: float = 20.0,
    added_mass: Literal["potential", "literal"] = "potential", variant: str = "pip_viv",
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
    variant = check_variant(variant)
    if added_mass not in ("potential", "literal"):
        raise ParameterError(
            f"added_mass = {added_mass!r} is not known: allowed 'potential', 'literal' (E10)"
        )
    x = _checked_si({
        "m_d": m_d, "m_r": m_r, "rho": rho, "L": L, "d_or": d_or, "r_id": r_id, "r_od": r_od,
        "r_ir": r_ir, "r_or": r_or, "k_ld": k_ld, "k_td": k_td, "k_lr": k_lr, "k_rb": k_rb,
        "c_ld": c_ld, "c_td": c_td, "c_tf": c_tf, "c_lr": c_lr, "c_lf": c_lf, "c_rb": c_rb,
        "e": e, "V": V, "St": St, "w0": w0, "V_st": V_st, "C_a": C_a,
    }, variant)  # fmt: skip
    coefficients = {"mu0": mu0, "C_L0": C_L0, "C_D0": C_D0, "alpha": alpha, "eps": eps,
                    "kappa": kappa, "A": A}
    g, R_or = _si_groups(x, coefficients, added_mass)
    values = {n: (float(v) if isinstance(v, np.floating) else v) for n, v in g.items()}
    return Groups(variant, {n: values[n] for n in PARAM_NAMES[variant]},
                  R_or=None if variant == "riser_viv" else R_or)


def _checked_si(raw: Mapping[str, Any], variant: str) -> dict[str, float]:
    """The SI inputs of :func:`from_physical` as floats, each checked against
    :data:`PHYSICAL_BOUNDS`, then the geometry (r_id < r_od < r_ir < r_or, e < r_ir - r_od)
    and V > 0 for a flow variant. Raises ParameterError naming the input and its range."""
    x = {n: check_bound(n, as_float(n, v), PHYSICAL_BOUNDS) for n, v in raw.items()}
    for inner, outer in (("r_id", "r_od"), ("r_od", "r_ir"), ("r_ir", "r_or")):
        if not x[inner] < x[outer]:
            raise ParameterError(
                f"{inner} = {fmt(x[inner])} is out of range: allowed "
                f"{'0 <=' if inner == 'r_id' else '0 <'} {inner} < {outer} = {fmt(x[outer])}"
            )
    gap = x["r_ir"] - x["r_od"]
    if not x["e"] < gap:
        raise ParameterError(
            f"e = {fmt(x['e'])} is out of range: allowed 0 <= e < r_ir - r_od = {fmt(gap)} "
            f"(eccentric mass inside the gap; our bound)"
        )
    if x["V"] == 0.0 and variant in FLOW_VARIANTS:
        raise _flow_required("V", 0.0, variant, "V = 0, the paper's no-flow convention w_s = 1,")
    return x


def _si_groups(x: Mapping[str, float], coefficients: Mapping[str, float], added_mass: str
               ) -> tuple[dict[str, Any], float]:
    """The groups of eqs. (11)-(12), (27)-(29) from checked SI values ``x`` (see
    :func:`from_physical`), and R_or."""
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
            "mu0": coefficients["mu0"],
            "v_st": f["V_st"] / (s * w_s),
            "e_star": f["e"] / s,
            "R_id": f["r_id"] / s,
            "R_od": f["r_od"] / s,
            "R_0": (f["r_ir"] - f["r_od"]) / s,
            "eta_m": f["m_d"] / m_rs,
            "St": f["St"],
            "C_L0": coefficients["C_L0"],
            "C_D0": coefficients["C_D0"],
            "alpha": coefficients["alpha"],
            "eps": coefficients["eps"],
            "kappa": coefficients["kappa"],
            "A": coefficients["A"],
            "m_star": f["m_r"] / m_ar,
            "C_a": f["C_a"],
        }
        R_or = float(f["r_or"] / s)
    return g, R_or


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
    Ur = check_bound("Ur", as_float("Ur", Ur), BUILDER_BOUNDS)
    g = check_bound("gap_ratio", as_float("gap_ratio", gap_ratio), BUILDER_BOUNDS)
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
