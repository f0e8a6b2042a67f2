"""The PIP model's M, C, K, Q against eqs. (5)-(10) as corrected in MODEL.md section 2, entry by
entry, and its dimensionless form against section 4 (eqs. 27-32)."""

import pytest
import sympy as sp
from pipsym.derive.model import ModelError, first_order
from pipsym.derive.models import pip
from pipsym.derive.models.pip import G, ModelOptions, build_pip_model
from pipsym.derive.models.variants import build_variant

Xd, Yd, Psi, Xr, Yr = (pip.Z[n] for n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"))
dXd, dYd, dPsi, dXr, dYr = (pip.dZ[n] for n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"))
m_d, e, J_d, m_rs = pip.m_ref, pip.e, pip.J_d, pip.m_rs
x_d, y_d, psi, x_r, y_r = (pip.z[n] for n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"))
dx_d, dy_d, dpsi, dx_r, dy_r = (pip.dz[n] for n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"))


def same(a, b) -> bool:
    return sp.simplify(sp.expand(a - b)) == 0


@pytest.fixture(scope="module")
def viv():
    return build_variant("pip_viv")


@pytest.fixture(scope="module")
def viv_first_order(viv):
    return first_order(viv)


def test_mass_matrix_eqs_5_to_7(viv):
    """M = diag(m_d, m_d, J_d, m_rs, m_rs) + dM, with the 5-row dM of (7) (E3)."""
    s, c = sp.sin(Psi), sp.cos(Psi)
    dM = sp.zeros(5)
    dM[0, 2] = dM[2, 0] = -m_d * e * s
    dM[1, 2] = dM[2, 1] = m_d * e * c
    dM[2, 2] = m_d * e**2
    expected = sp.diag(m_d, m_d, J_d, m_rs, m_rs) + dM
    for i in range(5):
        for j in range(5):
            assert same(viv.system.M[i, j], expected[i, j]), (i, j)


def test_stiffness_eq_8_with_E2(viv):
    """K = diag(k_ld, k_ld, k_td, k_lr, k_lr): the third entry is k_td (E2), not k_ld."""
    assert viv.system.K == sp.diag(pip.k_ld, pip.k_ld, pip.k_td, pip.k_lr, pip.k_lr)


def test_damping_eq_9_built_from_D(viv):
    """C from the Rayleigh function (3) (E4): c_lf couples X_d-X_r and Y_d-Y_r."""
    c_ld, c_lf, c_lr, c_t = pip.c_ld, pip.c_lf, pip.c_lr, pip.c_td + pip.c_tf
    expected = sp.Matrix([
        [c_ld + c_lf, 0, 0, -c_lf, 0],
        [0, c_ld + c_lf, 0, 0, -c_lf],
        [0, 0, c_t, 0, 0],
        [-c_lf, 0, 0, c_lr + c_lf, 0],
        [0, -c_lf, 0, 0, c_lr + c_lf],
    ])
    for i in range(5):
        for j in range(5):
            assert same(viv.system.C[i, j], expected[i, j]), (i, j)


def test_generalized_forces_eq_10_and_contact_19_24(viv):
    """Q = F + (e m_d Psi'^2 cos Psi, e m_d Psi'^2 sin Psi, (c_td+c_tf) w0 + k_td w0 t, 0, 0)
    (E5), with F from the contact law (13)-(19), the reaction (24) and the fluid forces (21)-(22),
    written here by hand from the paper."""
    t, w0 = pip.t, pip.w0
    gamma = sp.sqrt((Xr - Xd) ** 2 + (Yr - Yd) ** 2)  # (13)
    delta = gamma - pip.r0
    cos_chi, sin_chi = (Xd - Xr) / gamma, (Yd - Yr) / gamma  # (16) with E6
    V_n = (dXd - dXr) * cos_chi + (dYd - dYr) * sin_chi  # (15)
    V_r = -(dXd - dXr) * sin_chi + (dYd - dYr) * cos_chi + dPsi * pip.r_od  # (18)
    mu0, V_st = G["mu0"], pip.V_st
    mu = sp.Piecewise((mu0 * V_r / V_st, sp.Abs(V_r) <= V_st), (mu0 * sp.sign(V_r), True))
    F_n = sp.Piecewise((pip.k_rb * delta + pip.c_rb * V_n, delta >= 0), (0, True))  # (14)
    F_t = mu * F_n  # (17)
    F_dx = -cos_chi * F_n + sin_chi * F_t  # (19)
    F_dy = -sin_chi * F_n - cos_chi * F_t
    T_d = -pip.r_od * F_t
    # Fluid (20)-(22): U_x = V - Xr', U_y = -Yr'.
    V, rho, d, L = pip.V, pip.rho, pip.s_ref, pip.L
    Ux, Uy = V - dXr, -dYr
    U = sp.sqrt(Ux**2 + Uy**2)
    C_VL = pip.q_w * G["C_L0"] / 2
    C_DM = G["C_D0"] - G["alpha"] * G["C_L0"] ** 2 / 2
    sin_b, cos_b = Uy / U, Ux / U  # (20)
    F_VY = rho * d * L * U**2 * (C_VL * cos_b + C_DM * sin_b) / 2  # (21)
    F_VX = rho * d * L * (U**2 * (-C_VL * sin_b + C_DM * cos_b)
                          + G["alpha"] * C_VL**2 * Ux * sp.Abs(Ux)) / 2  # (22), E13
    expected = [
        F_dx + e * m_d * dPsi**2 * sp.cos(Psi),
        F_dy + e * m_d * dPsi**2 * sp.sin(Psi),
        T_d + (pip.c_td + pip.c_tf) * w0 + pip.k_td * w0 * t,
        F_VX - F_dx,
        F_VY - F_dy,
    ]
    # Compare numerically-exactly at symbolic-free random points on both sides of every branch.
    Q = viv.system.Q
    syms = sorted(set().union(*(q.free_symbols for q in Q)) | set().union(
        *(sp.sympify(q).free_symbols for q in expected)), key=str)
    import random

    rng = random.Random(1)
    for trial in range(40):
        point = {s: sp.Rational(rng.randint(1, 400), 100) for s in syms}
        point[Xd] = sp.Rational(rng.randint(-300, 300), 100)
        point[Yd] = sp.Rational(rng.randint(-300, 300), 100)
        point[pip.r0] = sp.Rational(rng.choice([1, 100, 300]), 100)  # contact and free flight
        if trial % 3 == 0:  # deliberately inside the stick band |V_r| <= V_st
            point[V_st] = sp.Integer(1000)
        for i in range(5):
            a = sp.N(Q[i].xreplace(point), 30)
            b = sp.N(sp.sympify(expected[i]).xreplace(point), 30)
            assert abs(a - b) <= 1e-20 * max(1, abs(b)), (trial, i)


def test_dimensionless_matrices_section_4(viv_first_order):
    """Mt, Ct, Kt of (30)-(31) in the groups: e* couplings over j, zeta_lf1/zeta_lf2 (E11)."""
    fo = viv_first_order
    g = G
    j = (g["R_id"] ** 2 + g["R_od"] ** 2) / 2
    es = g["e_star"]
    Mt = sp.eye(5)
    Mt[0, 2], Mt[1, 2] = -es * sp.sin(psi), es * sp.cos(psi)
    Mt[2, 0], Mt[2, 1] = -es / j * sp.sin(psi), es / j * sp.cos(psi)
    Mt[2, 2] = 1 + es**2 / j
    Wl, Wr, Wt = g["Omega_ld"], g["Omega_lr"], g["Omega_td"]
    Ct = sp.Matrix([
        [2 * (g["zeta_ld"] + g["zeta_lf1"]) * Wl, 0, 0, -2 * g["zeta_lf1"] * Wl, 0],
        [0, 2 * (g["zeta_ld"] + g["zeta_lf1"]) * Wl, 0, 0, -2 * g["zeta_lf1"] * Wl],
        [0, 0, 2 * g["zeta_td"] * Wt, 0, 0],
        [-2 * g["zeta_lf2"] * Wr, 0, 0, 2 * (g["zeta_lr"] + g["zeta_lf2"]) * Wr, 0],
        [0, -2 * g["zeta_lf2"] * Wr, 0, 0, 2 * (g["zeta_lr"] + g["zeta_lf2"]) * Wr],
    ])
    Kt = sp.diag(Wl**2, Wl**2, Wt**2, Wr**2, Wr**2)
    for name, got, want in (("Mt", fo.Mt, Mt), ("Ct", fo.Ct, Ct), ("Kt", fo.Kt, Kt)):
        for i in range(5):
            for k in range(5):
                assert same(got[i, k], want[i, k]), (name, i, k)


def test_dimensionless_drive_and_fluid_coefficient(viv_first_order):
    """Qt's drive term 2 zeta_td Omega_td Omega_0 + Omega_td^2 Omega_0 tau (free flight), and
    the riser's fluid force c_V C_VX with c_V = 1/(2 C_a pi^3 St^2 (1 + m*))."""
    fo, g = viv_first_order, G
    free = {x_d: 0, y_d: 0, x_r: sp.Rational(1, 100), y_r: 0}  # Gamma < R_0: free flight
    drive = fo.Qt[2].xreplace(free).xreplace({g["R_0"]: sp.Rational(1, 10)})
    W0, Wt = g["Omega_0"], g["Omega_td"]
    want = 2 * g["zeta_td"] * Wt * W0 + Wt**2 * W0 * fo.tau
    assert same(drive, want)
    w = 2 * sp.pi * g["St"]
    ux, uy = 1 - w * dx_r, -w * dy_r
    u = sp.sqrt(ux**2 + uy**2)
    C_VL = pip.q * g["C_L0"] / 2
    C_DM = g["C_D0"] - g["alpha"] * g["C_L0"] ** 2 / 2
    C_VX = C_VL * u * (w * dy_r) + C_DM * u * ux + g["alpha"] * C_VL**2 * ux * sp.Abs(ux)
    c_V = 1 / (2 * g["C_a"] * sp.pi**3 * g["St"] ** 2 * (1 + g["m_star"]))
    fluid = fo.Qt[3].xreplace(free).xreplace({g["R_0"]: sp.Rational(1, 10)})
    R = sp.Rational
    point = {dx_r: R(3, 10), dy_r: R(-2, 10), pip.q: R(15, 10), g["St"]: R(1, 5),
             g["C_L0"]: R(3, 10), g["C_D0"]: R(6, 5), g["alpha"]: R(11, 5), g["C_a"]: 1,
             g["m_star"]: R(13, 5)}
    assert abs(sp.N((fluid - c_V * C_VX).xreplace(point), 30)) < 1e-25


def test_wake_oscillator_eq_32_with_E9(viv_first_order):
    """q'' = -eps (q^2-1) q' - q + kappa x_r'' q / (1 + x_r''^2) + A y_r'' (from (23), E9)."""
    fo, g = viv_first_order, G
    i_q = fo.states.index(pip.dq)
    ax, ay = fo.f[fo.states.index(dx_r)], fo.f[fo.states.index(dy_r)]
    want = (-g["eps"] * (pip.q**2 - 1) * pip.dq - pip.q
            + g["kappa"] * ax * pip.q / (1 + ax**2) + g["A"] * ay)
    syms = sorted(fo.f[i_q].free_symbols, key=str)
    point = {s: sp.Rational(k + 3, 7) for k, s in enumerate(syms)}
    point[x_d] = sp.Rational(1, 50)  # Gamma small: free flight
    assert abs(sp.N((fo.f[i_q] - want).xreplace(point), 30)) < 1e-20


def test_coupling_frequency_C1_from_the_stuck_linearization(viv_first_order):
    """C1 (E8): with the drill string stuck to the riser (x_d = x_r + const), the contact force
    is internal; eliminating it from Mt z'' + Kt z = f gives Omega_c^2 =
    (eta_m Omega_ld^2 + Omega_lr^2)/(1 + eta_m) = (1.8425 Omega_ld)^2 for Table 2."""
    fo, g = viv_first_order, G
    X, f = sp.symbols("X f_c")
    om2 = sp.Symbol("omega2", positive=True)
    # Drill row: x'' + Omega_ld^2 x = f ; riser row: x'' + Omega_lr^2 x = -eta_m f.
    drill = -om2 * X * fo.Mt[0, 0] + fo.Kt[0, 0] * X - f
    riser = -om2 * X * fo.Mt[3, 3] + fo.Kt[3, 3] * X + g["eta_m"] * f
    sol = sp.solve([drill, riser], [om2, f], dict=True)
    omega_c = sp.sqrt(sol[0][om2])
    val = omega_c.subs({g["Omega_lr"]: 2 * g["Omega_ld"], g["eta_m"]: sp.Rational(2528, 10000)})
    ratio = float(sp.simplify(val / g["Omega_ld"]))
    assert abs(ratio - 1.8425) < 5e-5
    # Eq. (27)'s eta_m = m_d/m_r instead (m_d/m_rs = 0.2528 m*/(1+m*)) gives 1.8807: E8.
    wrong = float(sp.simplify(omega_c.subs({g["Omega_lr"]: 2 * g["Omega_ld"],
                                            g["eta_m"]: 0.2528 * 2.6 / 3.6}) / g["Omega_ld"]))
    assert abs(wrong - 1.8807) < 2e-4


def test_options_change_the_equations():
    base = build_pip_model("a")
    for opt in (ModelOptions(normal="literal"), ModelOptions(wake_denominator="velocity"),
                ModelOptions(added_mass="literal"), ModelOptions(clip_normal_force=True)):
        assert build_pip_model("a", options=opt).fingerprint() != base.fingerprint()


def test_bad_model_input_is_named():
    with pytest.raises(ModelError, match="unknown variant 'nope'.*pip_viv"):
        build_variant("nope")
    with pytest.raises(ModelError, match="normal='sideways'"):
        ModelOptions(normal="sideways")
    with pytest.raises(ModelError, match="no dynamics"):
        build_pip_model("x", drill_string=False, flow=False)


def test_leftover_dimensional_symbol_is_named():
    """A model whose scaling misses a dimensional parameter fails, naming the symbol."""
    model = build_pip_model("pip_dry", flow=False)
    params = dict(model.scaling.params)
    del params[pip.k_ld]  # forget to define k_ld in the groups
    broken = type(model)(**{**model.__dict__, "scaling": type(model.scaling)(
        **{**model.scaling.__dict__, "params": params})})
    with pytest.raises(ModelError, match="k_ld"):
        first_order(broken)


def test_unused_group_is_named():
    model = build_pip_model("pip_dry", flow=False)
    extra = sp.Symbol("Omega_extra", positive=True)
    broken = type(model)(**{**model.__dict__, "scaling": type(model.scaling)(
        **{**model.scaling.__dict__, "groups": model.scaling.groups + (extra,)})})
    with pytest.raises(ModelError, match="Omega_extra"):
        first_order(broken)
