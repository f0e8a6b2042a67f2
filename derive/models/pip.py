"""The pipe-in-pipe (PIP) model of Hou, Long, Meng & Liu (Nonlinear Dyn. 2024), written once.

Everything model-specific lives here: the energies (1)-(3), the contact law with regularized
Coulomb friction (13)-(19), the hydrodynamic forces (20)-(26), the van der Pol wake oscillator
(23) and the non-dimensionalization of section 2.4 (27)-(31), with the errata of MODEL.md
section 6 resolved. Variants switch parts on and off (drill string, flow) and choose the model
options:

* ``normal`` (E6): ``"unit"`` divides by gamma (a unit normal), ``"literal"`` by r0 as (16) prints.
* ``wake_denominator`` (E9): ``"acceleration"`` uses ``1 + x_r''^2`` as the dimensional (23)
  gives, ``"velocity"`` uses ``1 + x_r'^2`` as (32) prints.
* ``added_mass`` (E10): ``"potential"`` is ``m_ar = C_a rho pi d^2 L / 4``, ``"literal"`` drops pi.
* ``clip_normal_force`` (E14): ``False`` keeps (14) (a tensile F_n is possible when the pipes
  separate fast), ``True`` clips ``F_n >= 0``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import sympy as sp

from ..declare import Model
from ..model import ModelDefinition, ModelError

__all__ = ["ModelOptions", "build_pip_model", "GROUP_NAMES"]

_OPTION_VALUES = {
    "normal": ("unit", "literal"),
    "wake_denominator": ("acceleration", "velocity"),
    "added_mass": ("potential", "literal"),
    "clip_normal_force": (False, True),
}


@dataclass(frozen=True)
class ModelOptions:
    """The model options of MODEL.md E6, E9, E10 and E14 (defaults: our resolution)."""

    normal: str = "unit"
    wake_denominator: str = "acceleration"
    added_mass: str = "potential"
    clip_normal_force: bool = False

    def __post_init__(self) -> None:
        for key, allowed in _OPTION_VALUES.items():
            value = getattr(self, key)
            if value not in allowed or type(value) is not type(allowed[0]):
                raise ModelError(f"model option {key}={value!r} is not one of {allowed}")

    def as_dict(self) -> dict:
        """The options as a plain dict."""
        return asdict(self)


R = dict(real=True)
P = dict(positive=True)

# --- time, reference scales ------------------------------------------------------------------
t = sp.Symbol("t", **R)
tau = sp.Symbol("tau", **R)
m_ref = sp.Symbol("m_d", **P)  # reference mass: the drill string's
s_ref = sp.Symbol("d_or", **P)  # reference length: the riser's outer diameter
w_s = sp.Symbol("omega_s", **P)  # reference rate: the Strouhal frequency (1 for Ur = 0)
L = sp.Symbol("L", **P)

# --- dimensional coordinates Z = (X_d, Y_d, Psi_d, X_r, Y_r), their rates and accelerations ----
_COORDS = ("X_d", "Y_d", "Psi_d", "X_r", "Y_r")
_SMALL = ("x_d", "y_d", "psi", "x_r", "y_r")
Z = {n: sp.Symbol(n, **R) for n in _COORDS}
dZ = {n: sp.Symbol(f"d{n}", **R) for n in _COORDS}
ddZ = {n: sp.Symbol(f"dd{n}", **R) for n in _COORDS}
z = {n: sp.Symbol(m, **R) for n, m in zip(_COORDS, _SMALL, strict=True)}
dz = {n: sp.Symbol(f"d{m}", **R) for n, m in zip(_COORDS, _SMALL, strict=True)}
ddz = {n: sp.Symbol(f"dd{m}", **R) for n, m in zip(_COORDS, _SMALL, strict=True)}
q_w, dq_w, ddq_w = (sp.Symbol(n, **R) for n in ("q_w", "dq_w", "ddq_w"))  # wake, dimensional t
q, dq, ddq = (sp.Symbol(n, **R) for n in ("q", "dq", "ddq"))  # wake, dimensionless tau

# --- dimensional parameters --------------------------------------------------------------------
(k_ld, k_td, k_lr, k_rb, c_ld, c_td, c_tf, c_lr, c_lf, c_rb, J_d, m_rs, e, r_id, r_od, r0,
 w0, V_st, rho, V) = sp.symbols(
    "k_ld k_td k_lr k_rb c_ld c_td c_tf c_lr c_lf c_rb J_d m_rs e r_id r_od r_0 omega_0 V_st rho V",
    positive=True,
)

# --- dimensionless groups: the kernel's parameters, in this order (docs/ARCHITECTURE.md) --------
GROUP_NAMES = {
    "structure": ("Omega_ld", "Omega_td", "Omega_lr", "Omega_rb", "Omega_0", "zeta_ld",
                  "zeta_td", "zeta_lr", "zeta_lf1", "zeta_lf2", "zeta_rb", "mu0", "v_st",
                  "e_star", "R_id", "R_od", "R_0", "eta_m"),
    "riser": ("Omega_lr", "zeta_lr"),
    "fluid": ("St", "C_L0", "C_D0", "alpha", "eps", "kappa", "A", "m_star", "C_a"),
}
G = {n: sp.Symbol(n, **P) for names in GROUP_NAMES.values() for n in names}
G["Omega_0"] = sp.Symbol("Omega_0", nonnegative=True, real=True)
G["mu0"] = sp.Symbol("mu0", nonnegative=True, real=True)
for _n in ("zeta_ld", "zeta_td", "zeta_lr", "zeta_lf1", "zeta_lf2", "zeta_rb", "e_star",
           "alpha", "eps", "kappa", "A"):
    G[_n] = sp.Symbol(_n, nonnegative=True, real=True)


def _regularized_coulomb(v: sp.Expr, mu0: sp.Expr, v_st: sp.Expr) -> sp.Expr:
    """Friction coefficient mu(V_r) of Fig. 3c: linear for |v| <= V_st, Coulomb beyond."""
    return sp.Piecewise((mu0 * v / v_st, sp.Abs(v) <= v_st), (mu0 * sp.sign(v), True))


def build_pip_model(
    name: str,
    *,
    drill_string: bool = True,
    flow: bool = True,
    options: ModelOptions | None = None,
) -> ModelDefinition:
    """Build a variant of the PIP model, declared with :class:`derive.declare.Model`.

    Parameters
    ----------
    name : str
        The variant's name.
    drill_string : bool
        Include the drill string (X_d, Y_d, Psi_d) and the contact; without it, a single riser.
    flow : bool
        Include the hydrodynamic forces (20)-(26) and the wake oscillator (23).
    options : ModelOptions, optional
        E6/E9/E10/E14 switches.
    """
    opt = options or ModelOptions()
    if not drill_string and not flow:
        raise ModelError(f"{name}: a riser without flow and drill string has no dynamics")
    parts = (["drill string (X_d, Y_d, Psi_d) with contact and friction"] if drill_string else [])
    parts += ["riser (X_r, Y_r)"]
    if flow:
        parts += ["hydrodynamic forces and the van der Pol wake oscillator q"]
    model = Model(
        name, options=opt.as_dict(), family="pip",
        param_set=("pip_viv" if flow else "pip_dry") if drill_string else "riser_viv",
        source="derive/models/pip.py / derive/models/variants.py",
        description=("PIP model variant (Hou et al. 2024, the dimensionless equations "
                     "(30)-(32)): " + "; ".join(parts) + ". Dimensionless time tau = omega_s t."),
    )
    model.t = t
    coords = _COORDS if drill_string else ("X_r", "Y_r")
    for n in coords:  # S = diag(d_or, ..., 1 for Psi_d), Mbar = diag(m_d, m_d, J_d, m_rs, m_rs)
        model.coordinate(Z[n], kernel_name=z[n].name, length=1 if n == "Psi_d" else s_ref,
                         mass={"X_d": m_ref, "Y_d": m_ref, "Psi_d": J_d}.get(n, m_rs),
                         angle=n == "Psi_d")
    names = (GROUP_NAMES["structure"] if drill_string else GROUP_NAMES["riser"]) + (
        GROUP_NAMES["fluid"] if flow else ())
    model.parameters(*(G[n] for n in names))
    # Energies (1)-(3) of the riser.
    dXr, dYr = dZ["X_r"], dZ["Y_r"]
    model.T = sp.Rational(1, 2) * m_rs * (dXr**2 + dYr**2)
    model.U = sp.Rational(1, 2) * k_lr * (Z["X_r"] ** 2 + Z["Y_r"] ** 2)
    model.D = sp.Rational(1, 2) * c_lr * (dXr**2 + dYr**2)
    if drill_string:
        _declare_drill_string(model, opt)
    if flow:
        _declare_flow(model, opt, outputs=not drill_string)
    params, row_params = _groups(drill_string, flow, opt)
    model.scale(rate=w_s, replace=params, references=(m_ref, s_ref, w_s, L),
                row_replace=row_params)
    return model.build()


def _declare_drill_string(model: Model, opt: ModelOptions) -> None:
    """The drill string's energies with E1 (cos Psi, not cos Psi') and E2 (k_td acts on
    Theta = Psi - w0 t), the contact (13)-(19), its outputs and events, and the drive."""
    Xd, Yd, Psi, Xr, Yr = (Z[n] for n in _COORDS)
    dXd, dYd, dPsi, dXr, dYr = (dZ[n] for n in _COORDS)
    theta = Psi - w0 * t
    dtheta = dPsi - w0
    model.T += (sp.Rational(1, 2) * m_ref * (dXd - e * dPsi * sp.sin(Psi)) ** 2
                + sp.Rational(1, 2) * m_ref * (dYd + e * dPsi * sp.cos(Psi)) ** 2
                + sp.Rational(1, 2) * J_d * dPsi**2)
    model.U += sp.Rational(1, 2) * k_ld * (Xd**2 + Yd**2) + sp.Rational(1, 2) * k_td * theta**2
    model.D += (sp.Rational(1, 2) * c_ld * (dXd**2 + dYd**2)
                + sp.Rational(1, 2) * (c_td + c_tf) * dtheta**2
                + sp.Rational(1, 2) * c_lf * ((dXd - dXr) ** 2 + (dYd - dYr) ** 2))

    # Contact (13)-(19).
    gamma = sp.sqrt((Xd - Xr) ** 2 + (Yd - Yr) ** 2)
    delta = gamma - r0
    normal_length = gamma if opt.normal == "unit" else r0  # E6
    cos_chi = (Xd - Xr) / normal_length
    sin_chi = (Yd - Yr) / normal_length
    V_n = (dXd - dXr) * cos_chi + (dYd - dYr) * sin_chi
    V_r = -(dXd - dXr) * sin_chi + (dYd - dYr) * cos_chi + dPsi * r_od
    mu = _regularized_coulomb(V_r, G["mu0"], V_st)
    push = k_rb * delta + c_rb * V_n
    if opt.clip_normal_force:  # E14
        F_n = sp.Piecewise((push, sp.And(delta >= 0, push >= 0)), (0, True))
    else:
        F_n = sp.Piecewise((push, delta >= 0), (0, True))
    F_tau = mu * F_n
    F_dx = -F_n * cos_chi + F_tau * sin_chi
    F_dy = -F_n * sin_chi - F_tau * cos_chi
    for q_, f in ((Xd, F_dx), (Yd, F_dy), (Psi, -r_od * F_tau), (Xr, -F_dx), (Yr, -F_dy)):
        model.force(q_, f)  # (19), (24)

    force_scale = m_ref * s_ref * w_s**2
    rate_scale = s_ref * w_s
    model.output("Gamma", gamma, scale=s_ref)
    model.output("Delta", delta, scale=s_ref)
    model.output("chi", sp.atan2(sin_chi, cos_chi), angle=True)
    # whirl speed chi' = d/dt atan2(Y_d - Y_r, X_d - X_r), scaled by w_s
    model.output("dchi", ((Xd - Xr) * (dYd - dYr) - (Yd - Yr) * (dXd - dXr)) / gamma**2,
                 scale=w_s)
    model.output("v_n", V_n, scale=rate_scale)
    model.output("v_r", V_r, scale=rate_scale)
    model.output("f_n", F_n, scale=force_scale)
    model.output("contact", sp.Piecewise((1, delta >= 0), (0, True)))
    model.output("mu", mu)
    model.event("Delta", delta >= 0, scale=s_ref)
    model.event("slip", sp.Abs(V_r) - V_st >= 0, scale=rate_scale)
    if opt.clip_normal_force:
        model.event("tension", push >= 0, scale=force_scale)
    model.drive(G["Omega_0"], [Psi])


def _declare_flow(model: Model, opt: ModelOptions, outputs: bool) -> None:
    """Hydrodynamics (20)-(26): relative flow, lift and drag of the single wake oscillator, and
    the wake oscillator (23); E9 chooses the kappa term's denominator."""
    C_L0, C_D0, alpha = G["C_L0"], G["C_D0"], G["alpha"]
    dXr = dZ["X_r"]
    Ux, Uy = V - dXr, -dZ["Y_r"]
    Umag = sp.sqrt(Ux**2 + Uy**2)
    C_VL = q_w * C_L0 / 2
    C_DM = C_D0 - alpha * C_L0**2 / 2
    half = sp.Rational(1, 2) * rho * s_ref * L
    F_VX = half * (C_VL * Umag * (-Uy) + C_DM * Umag * Ux + alpha * C_VL**2 * Ux * sp.Abs(Ux))
    F_VY = half * (C_VL * Umag * Ux + C_DM * Umag * Uy)
    model.force(Z["X_r"], F_VX)
    model.force(Z["Y_r"], F_VY)
    eps, kappa, A = G["eps"], G["kappa"], G["A"]
    ddXr, ddYr = ddZ["X_r"], ddZ["Y_r"]
    den = ddXr**2 if opt.wake_denominator == "acceleration" else w_s**2 * dXr**2
    model.state(q_w.name, order=2, kernel_name=q.name)
    model.ode(q_w, residual=ddq_w + eps * w_s * (q_w**2 - 1) * dq_w + w_s**2 * q_w
              - kappa * w_s**4 * s_ref * ddXr * q_w / (w_s**4 * s_ref**2 + den)
              - A / s_ref * ddYr)
    if outputs:  # the single riser's
        model.output("u", Umag, scale=V)
        model.output("C_VX", F_VX, scale=half * V**2)
        model.output("C_VY", F_VY, scale=half * V**2)


def _groups(drill_string: bool, flow: bool, opt: ModelOptions) -> tuple[dict, dict]:
    """Non-dimensionalization, section 2.4: the groups (11)-(12), (27)-(29) in terms of the
    reference mass m_d, length d_or and rate w_s (which must cancel), and the row-specific
    replacements of E11."""
    g = G
    j = (g["R_id"] ** 2 + g["R_od"] ** 2) / 2
    m_rs_groups = m_ref / g["eta_m"]  # E8: eta_m = m_d / m_rs
    J_groups = m_ref * s_ref**2 * j
    pi_factor = sp.pi if opt.added_mass == "potential" else sp.S.One  # E10
    params = {
        m_rs: m_rs_groups,
        k_lr: m_rs_groups * (g["Omega_lr"] * w_s) ** 2,
        c_lr: 2 * g["zeta_lr"] * m_rs_groups * g["Omega_lr"] * w_s,
    }
    row_params: dict[sp.Symbol, dict] = {}
    if drill_string:
        params.update({
            J_d: J_groups,
            k_ld: m_ref * (g["Omega_ld"] * w_s) ** 2,
            k_td: J_groups * (g["Omega_td"] * w_s) ** 2,
            k_rb: m_ref * (g["Omega_rb"] * w_s) ** 2,
            c_ld: 2 * g["zeta_ld"] * m_ref * g["Omega_ld"] * w_s,
            c_td: 2 * g["zeta_td"] * J_groups * g["Omega_td"] * w_s - c_tf,
            c_rb: 2 * g["zeta_rb"] * m_ref * g["Omega_rb"] * w_s,
            e: g["e_star"] * s_ref,
            r_id: g["R_id"] * s_ref,
            r_od: g["R_od"] * s_ref,
            r0: g["R_0"] * s_ref,
            w0: g["Omega_0"] * w_s,
            V_st: g["v_st"] * s_ref * w_s,
        })
        # E11: one c_lf, scaled by the drill string in its rows and by the riser in the riser's.
        lf1 = {c_lf: 2 * g["zeta_lf1"] * m_ref * g["Omega_ld"] * w_s}
        lf2 = {c_lf: 2 * g["zeta_lf2"] * m_rs_groups * g["Omega_lr"] * w_s}
        row_params = {Z["X_d"]: lf1, Z["Y_d"]: lf1, Z["X_r"]: lf2, Z["Y_r"]: lf2}
    if flow:
        # w_s = 2 pi St V / d_or, and rho from m_rs = m_ar (1 + m*), m_ar = C_a rho pi d^2 L / 4.
        params[V] = w_s * s_ref / (2 * sp.pi * g["St"])
        params[rho] = 4 * m_rs_groups / ((1 + g["m_star"]) * g["C_a"] * pi_factor * s_ref**2 * L)
    return params, row_params
