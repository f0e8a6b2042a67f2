"""Self-checks of the hand-written reference model (``tests/reference_model.py``).

These tests need no generated kernel.  They check the transcription against
physics and against an independent *dimensional* implementation of the paper's
equations (4)-(26), so that the oracle is not merely MODEL.md copied twice:

* the dimensional Lagrange equations (4)-(10) with contact (13)-(19), fluid
  forces (20)-(24) and wake (23), solved with ``numpy.linalg.solve``, agree with
  the dimensionless reference after the scaling (28)-(31);
* a power balance (the mass block, centrifugal, damping, friction and fluid
  terms are all consistent with one energy function);
* free eigenfrequencies (``Omega_ld``, ``Omega_td``, ``Omega_lr``, wake) and the
  coupling frequency ``Omega_c = 1.8425 Omega_ld`` of eq. (33) (claim C1, E8);
* rotation and mirror symmetry, contact edge cases, ``numba.njit`` compilation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_model as rm

OPTION_SETS = [
    {},
    {"normal": "literal"},
    {"wake_denominator": "velocity"},
    {"added_mass": "literal"},
    {"clip_normal_force": True},
]


def _p(variant: str, **kw: float) -> np.ndarray:
    """Parameter vector from Table 1/2-like values with overrides."""
    base = {
        "Omega_ld": 1.0, "Omega_td": 25.0, "Omega_lr": 2.0, "Omega_rb": 800.0,
        "Omega_0": 1.5, "zeta_ld": 0.01, "zeta_td": 0.5, "zeta_lr": 1.5e-3,
        "zeta_lf1": 1.2e-4, "zeta_lf2": 1e-7, "zeta_rb": 0.05, "mu0": 0.2,
        "v_st": 1e-3, "e_star": 0.0075, "R_id": 0.3188, "R_od": 0.375, "R_0": 0.075,
        "eta_m": 0.2528, "St": 0.2, "C_L0": 0.3, "C_D0": 1.2, "alpha": 2.2,
        "eps": 0.08, "kappa": 5.0, "A": 20.0, "m_star": 2.6, "C_a": 1.0,
    }
    base.update(kw)
    return np.array([base[n] for n in rm.PARAM_NAMES[variant]], dtype=np.float64)


def _eval(f, t, y, p) -> np.ndarray:
    out = np.empty_like(y)
    f(t, y, p, out)
    return out


def _fd_jacobian(f, t, y, p, h=1e-7) -> np.ndarray:
    n = y.size
    J = np.empty((n, n))
    for k in range(n):
        hk = h * max(1.0, abs(y[k]))
        yp, ym = y.copy(), y.copy()
        yp[k] += hk
        ym[k] -= hk
        J[:, k] = (_eval(f, t, yp, p) - _eval(f, t, ym, p)) / (2.0 * hk)
    return J


def _samples(variant, n, seed, normal="unit"):
    rng = np.random.default_rng(seed)
    for i in range(n):
        p = rm.sample_params(rng, variant)
        cat = rm.CATEGORIES[i % len(rm.CATEGORIES)]
        t, y = rm.sample_state(rng, variant, p, cat, normal)
        yield t, y, p


# ---------------------------------------------------------------------------
# names, compilation
# ---------------------------------------------------------------------------
def test_names_follow_architecture() -> None:
    assert len(rm.PARAM_NAMES["pip_viv"]) == 27
    assert rm.PARAM_NAMES["pip_dry"] == rm.PARAM_NAMES["pip_viv"][:18]
    assert rm.PARAM_NAMES["pip_dry"][-1] == "eta_m"
    assert len(rm.PARAM_NAMES["riser_viv"]) == 11
    assert len(rm.STATE_NAMES["pip_viv"]) == 12
    assert len(rm.STATE_NAMES["pip_dry"]) == 10
    assert len(rm.STATE_NAMES["riser_viv"]) == 6
    for v, names in rm.STATE_NAMES.items():
        half = len(names) // 2
        assert all(names[half + i] == "d" + names[i] for i in range(half)), v


@pytest.mark.parametrize("variant", ["pip_viv", "pip_dry", "riser_viv"])
@pytest.mark.parametrize("opts", OPTION_SETS, ids=lambda o: ",".join(o) or "default")
def test_njit_compiles_and_matches_python(variant: str, opts: dict) -> None:
    f_py = rm.make_reference(variant, **opts)
    f_nb = rm.make_reference(variant, jit=True, **opts)
    for t, y, p in _samples(variant, 200, 1, opts.get("normal", "unit")):
        a = _eval(f_py, t, y, p)
        b = _eval(f_nb, t, y, p)
        assert np.all(np.isfinite(a))
        np.testing.assert_allclose(b, a, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("variant", ["pip_viv", "pip_dry", "riser_viv"])
def test_default_functions_equal_factory(variant: str) -> None:
    import numba

    f_def = numba.njit(getattr(rm, f"rhs_{variant}"))
    f_fac = rm.make_reference(variant)
    for t, y, p in _samples(variant, 50, 2):
        np.testing.assert_array_equal(_eval(f_def, t, y, p), _eval(f_fac, t, y, p))


def test_bad_options_raise() -> None:
    with pytest.raises(ValueError):
        rm.make_reference("pip_viv", normal="radial")
    with pytest.raises(ValueError):
        rm.make_reference("pip_wet")


# ---------------------------------------------------------------------------
# independent dimensional model, eqs. (4)-(26)
# ---------------------------------------------------------------------------
def _physical(added_mass: str = "potential") -> dict[str, float]:
    """A physical parameter set in SI units (arbitrary but realistic-ish)."""
    ph = {"rho": 1025.0, "d": 0.61, "L": 2.5, "C_a": 1.0, "m_star": 2.6, "St": 0.2,
          "C_L0": 0.3, "C_D0": 1.2, "alpha": 2.2, "eps": 0.08, "kappa": 5.0, "A": 20.0,
          "m_d": 180.0, "e": 0.004, "r_id": 0.19, "r_od": 0.2287, "r_ir": 0.2745,
          "k_ld": 290.0, "k_lr": 9000.0, "k_td": 1.5e5, "k_rb": 6.0e6,
          "c_ld": 4.1, "c_lr": 8.0, "c_lf": 0.9, "c_td": 120.0, "c_tf": 35.0, "c_rb": 3300.0,
          "mu0": 0.2, "V_st": 2e-3, "w0": 3.1, "V": 0.74}
    pi_fac = math.pi if added_mass == "potential" else 1.0
    ph["m_ar"] = ph["C_a"] * ph["rho"] * pi_fac * ph["d"] ** 2 * ph["L"] / 4.0
    ph["m_r"] = ph["m_star"] * ph["m_ar"]
    ph["m_rs"] = ph["m_r"] + ph["m_ar"]
    ph["J_d"] = ph["m_d"] * (ph["r_id"] ** 2 + ph["r_od"] ** 2) / 2.0
    ph["r0"] = ph["r_ir"] - ph["r_od"]
    ph["w_s"] = 2.0 * math.pi * ph["St"] * ph["V"] / ph["d"]
    return ph


def _groups(ph: dict[str, float], variant: str) -> np.ndarray:
    """Dimensionless groups of (11), (12), (27)-(29) computed from ``ph``."""
    ws, d = ph["w_s"], ph["d"]
    w_ld = math.sqrt(ph["k_ld"] / ph["m_d"])
    w_lr = math.sqrt(ph["k_lr"] / ph["m_rs"])
    w_td = math.sqrt(ph["k_td"] / ph["J_d"])
    w_rb = math.sqrt(ph["k_rb"] / ph["m_d"])
    g = {
        "Omega_ld": w_ld / ws, "Omega_td": w_td / ws, "Omega_lr": w_lr / ws,
        "Omega_rb": w_rb / ws, "Omega_0": ph["w0"] / ws,
        "zeta_ld": ph["c_ld"] / (2 * ph["m_d"] * w_ld),
        "zeta_td": (ph["c_td"] + ph["c_tf"]) / (2 * ph["J_d"] * w_td),
        "zeta_lr": ph["c_lr"] / (2 * ph["m_rs"] * w_lr),
        "zeta_lf1": ph["c_lf"] / (2 * ph["m_d"] * w_ld),
        "zeta_lf2": ph["c_lf"] / (2 * ph["m_rs"] * w_lr),
        "zeta_rb": ph["c_rb"] / (2 * ph["m_d"] * w_rb),
        "mu0": ph["mu0"], "v_st": ph["V_st"] / (d * ws), "e_star": ph["e"] / d,
        "R_id": ph["r_id"] / d, "R_od": ph["r_od"] / d, "R_0": ph["r0"] / d,
        "eta_m": ph["m_d"] / ph["m_rs"], "St": ph["St"], "C_L0": ph["C_L0"],
        "C_D0": ph["C_D0"], "alpha": ph["alpha"], "eps": ph["eps"], "kappa": ph["kappa"],
        "A": ph["A"], "m_star": ph["m_r"] / ph["m_ar"], "C_a": ph["C_a"],
    }
    return np.array([g[n] for n in rm.PARAM_NAMES[variant]])


def _fluid_force(ph, dXr, dYr, q):
    """(F_VX, F_VY) from (20)-(22) with the angle beta, SI units."""
    Ux, Uy = ph["V"] - dXr, -dYr
    U = math.hypot(Ux, Uy)
    sb, cb = Uy / U, Ux / U
    cvl = q * ph["C_L0"] / 2.0
    cdm = ph["C_D0"] - ph["alpha"] * ph["C_L0"] ** 2 / 2.0
    k = 0.5 * ph["rho"] * ph["d"] * ph["L"]
    fvy = k * cvl * U**2 * cb + k * cdm * U**2 * sb
    fvx = -k * cvl * U**2 * sb + k * cdm * U**2 * cb + k * ph["alpha"] * cvl**2 * Ux * abs(Ux)
    return fvx, fvy


def _wake_dim(ph, q, dq, ddXr, ddYr):
    ws, d = ph["w_s"], ph["d"]
    return (-ph["eps"] * ws * (q * q - 1.0) * dq - ws**2 * q
            + ph["kappa"] * ws**4 * d * ddXr * q / (ws**4 * d**2 + ddXr**2)
            + ph["A"] / d * ddYr)


def _pip_dimensional(ph, t, Z, dZ, q, dq, viv, normal="unit", clip=False):
    """Accelerations of eq. (4) with M, C, K, Q of (5)-(10) built from T, U, D."""
    Xd, Yd, Psi, Xr, Yr = Z
    dXd, dYd, dPsi, dXr, dYr = dZ
    md, e = ph["m_d"], ph["e"]
    M = np.diag([md, md, ph["J_d"], ph["m_rs"], ph["m_rs"]])
    M[0, 2] = M[2, 0] = -md * e * math.sin(Psi)
    M[1, 2] = M[2, 1] = md * e * math.cos(Psi)
    M[2, 2] += md * e * e
    C = np.zeros((5, 5))
    C[0, 0] = C[1, 1] = ph["c_ld"] + ph["c_lf"]
    C[3, 3] = C[4, 4] = ph["c_lr"] + ph["c_lf"]
    C[0, 3] = C[3, 0] = C[1, 4] = C[4, 1] = -ph["c_lf"]
    C[2, 2] = ph["c_td"] + ph["c_tf"]
    K = np.diag([ph["k_ld"], ph["k_ld"], ph["k_td"], ph["k_lr"], ph["k_lr"]])
    gamma = math.hypot(Xr - Xd, Yr - Yd)  # (13)
    delta = gamma - ph["r0"]
    den = ph["r0"] if normal == "literal" else gamma  # (16) / E6
    cchi, schi = ((Xd - Xr) / den, (Yd - Yr) / den) if den > 0 else (1.0, 0.0)
    Vn = (dXd - dXr) * cchi + (dYd - dYr) * schi  # (15)
    Vr = -(dXd - dXr) * schi + (dYd - dYr) * cchi + dPsi * ph["r_od"]  # (18)
    if abs(Vr) <= ph["V_st"]:
        mu = ph["mu0"] * Vr / ph["V_st"]
    else:
        mu = ph["mu0"] * math.copysign(1.0, Vr)
    Fn = (ph["k_rb"] * delta + ph["c_rb"] * Vn) if delta >= 0 else 0.0  # (14)
    if clip:
        Fn = max(Fn, 0.0)
    Ft = mu * Fn  # (17)
    Fd = np.array([[-cchi, schi], [-schi, -cchi], [0.0, -ph["r_od"]]]) @ [Fn, Ft]  # (19)
    FV = _fluid_force(ph, dXr, dYr, q) if viv else (0.0, 0.0)
    Fr = np.array(FV) - Fd[:2]  # (24)
    Q = np.concatenate([Fd, Fr]) + np.array([
        e * md * dPsi**2 * math.cos(Psi), e * md * dPsi**2 * math.sin(Psi),
        (ph["c_td"] + ph["c_tf"]) * ph["w0"] + ph["k_td"] * ph["w0"] * t, 0.0, 0.0])  # (10)
    ddZ = np.linalg.solve(M, Q - C @ np.asarray(dZ) - K @ np.asarray(Z))
    ddq = _wake_dim(ph, q, dq, ddZ[3], ddZ[4]) if viv else 0.0
    return ddZ, ddq


@pytest.mark.parametrize(
    "variant,opts",
    [("pip_viv", {}), ("pip_viv", {"normal": "literal"}), ("pip_viv", {"added_mass": "literal"}),
     ("pip_viv", {"clip_normal_force": True}), ("pip_dry", {}), ("pip_dry", {"normal": "literal"})],
)
def test_matches_dimensional_model(variant: str, opts: dict) -> None:
    """Reference == S^-1 (dimensional accelerations) / w_s^2, eqs. (28)-(31)."""
    ph = _physical(opts.get("added_mass", "potential"))
    p = _groups(ph, variant)
    f = rm.make_reference(variant, **opts)
    viv = variant == "pip_viv"
    s, ws = ph["d"], ph["w_s"]
    n_contact = 0
    rng = np.random.default_rng(3)
    for i in range(400):
        t, y = rm.sample_state(rng, variant, p, rm.CATEGORIES[i % len(rm.CATEGORIES)],
                               opts.get("normal", "unit"))
        out = _eval(f, t, y, p)
        iv = 6 if viv else 5
        z, dz = y[:5], y[iv:iv + 5]
        scale = np.array([s, s, 1.0, s, s])
        q, dq = (y[5], y[11]) if viv else (0.0, 0.0)
        ddZ, ddq = _pip_dimensional(ph, t / ws, scale * z, scale * dz * ws, q, dq * ws,
                                    viv, opts.get("normal", "unit"),
                                    opts.get("clip_normal_force", False))
        expect = ddZ / (scale * ws**2)
        got = out[iv:iv + 5]
        tol = 1e-9 * np.maximum(1.0, np.max(np.abs(expect)))
        np.testing.assert_allclose(got, expect, rtol=0, atol=tol)
        if viv:
            assert abs(out[11] - ddq / ws**2) <= 1e-9 * max(1.0, abs(ddq / ws**2), abs(
                ph["A"] * expect[4]))
        n_contact += rm.contact_quantities(y, p, variant, opts.get("normal", "unit"))["Delta"] >= 0
    assert n_contact > 100


def test_riser_matches_dimensional_model() -> None:
    ph = _physical()
    p = _groups(ph, "pip_viv")
    names = rm.PARAM_NAMES["pip_viv"]
    pr = np.array([p[names.index(n)] for n in rm.PARAM_NAMES["riser_viv"]])
    f = rm.make_reference("riser_viv")
    s, ws = ph["d"], ph["w_s"]
    for t, y, _ in _samples("riser_viv", 300, 4):
        out = _eval(f, t, y, pr)
        fvx, fvy = _fluid_force(ph, s * ws * y[3], s * ws * y[4], y[2])
        w_lr = math.sqrt(ph["k_lr"] / ph["m_rs"])
        c_lr = 2 * ph["m_rs"] * w_lr * pr[1]  # riser_viv has no drilling fluid
        ddX = (fvx - c_lr * s * ws * y[3] - ph["k_lr"] * s * y[0]) / ph["m_rs"]
        ddY = (fvy - c_lr * s * ws * y[4] - ph["k_lr"] * s * y[1]) / ph["m_rs"]
        ddq = _wake_dim(ph, y[2], ws * y[5], ddX, ddY)
        expect = np.array([ddX / (s * ws**2), ddY / (s * ws**2), ddq / ws**2])
        np.testing.assert_allclose(out[3:], expect, rtol=1e-10,
                                   atol=1e-10 * np.max(np.abs(expect)))


def test_riser_force_coefficient_values() -> None:
    """c_V = 1/(2 C_a pi^3 St^2 (1+m*)) (E10), 0.1120 for Table 2."""
    cv = rm.riser_force_coefficient(0.2, 2.6, 1.0, False)
    assert cv == pytest.approx(1.0 / (2 * math.pi**3 * 0.04 * 3.6), rel=1e-15)
    assert cv == pytest.approx(0.11200, abs=5e-5)
    assert rm.riser_force_coefficient(0.2, 2.6, 1.0, True) == pytest.approx(math.pi * cv)


# ---------------------------------------------------------------------------
# power balance
# ---------------------------------------------------------------------------
def _power_residual(variant, opts, t, y, p, out):
    """dE/dtau from the rhs minus the power of all non-conservative forces.

    E is the mechanical energy divided by ``m_d d_or^2 w_s^2``: drill string
    (translation with eccentricity, rotation ``j``, springs), riser weighted by
    ``1/eta_m`` (= m_rs/m_d).  The contact force is counted as non-conservative
    power ``-f_n (v_n + mu v_r)``; the moving torsion spring contributes
    ``dU/dtau|explicit = -Omega_0 j Omega_td^2 (psi - Omega_0 tau)``.
    """
    P = dict(zip(rm.PARAM_NAMES[variant], p, strict=True))
    viv = variant == "pip_viv"
    iv = 6 if viv else 5
    xd, yd, psi, xr, yr = y[:5]
    dxd, dyd, dpsi, dxr, dyr = y[iv:iv + 5]
    axd, ayd, apsi, axr, ayr = out[iv:iv + 5]
    e, eta = P["e_star"], P["eta_m"]
    j = 0.5 * (P["R_id"] ** 2 + P["R_od"] ** 2)
    sp, cp = math.sin(psi), math.cos(psi)
    a = dxd - e * sp * dpsi
    b = dyd + e * cp * dpsi
    th = psi - P["Omega_0"] * t
    terms_dE = [
        a * (axd - e * cp * dpsi**2 - e * sp * apsi),
        b * (ayd - e * sp * dpsi**2 + e * cp * apsi),
        j * dpsi * apsi,
        P["Omega_ld"] ** 2 * (xd * dxd + yd * dyd),
        j * P["Omega_td"] ** 2 * th * (dpsi - P["Omega_0"]),
        (dxr * axr + dyr * ayr) / eta,
        P["Omega_lr"] ** 2 * (xr * dxr + yr * dyr) / eta,
    ]
    c = rm.contact_quantities(y, p, variant, opts.get("normal", "unit"),
                              opts.get("clip_normal_force", False))
    Old, Olr = P["Omega_ld"], P["Omega_lr"]
    terms_P = [
        -2 * (P["zeta_ld"] + P["zeta_lf1"]) * Old * (dxd**2 + dyd**2),
        2 * P["zeta_lf1"] * Old * (dxd * dxr + dyd * dyr),
        -2 * (P["zeta_lr"] + P["zeta_lf2"]) * Olr * (dxr**2 + dyr**2) / eta,
        2 * P["zeta_lf2"] * Olr * (dxr * dxd + dyr * dyd) / eta,
        -2 * j * P["zeta_td"] * P["Omega_td"] * (dpsi - P["Omega_0"]) * dpsi,
        -P["Omega_0"] * j * P["Omega_td"] ** 2 * th,
        -c["f_n"] * c["v_n"],
        -c["f_n"] * c["mu"] * c["v_r"],
    ]
    if viv:
        cvx, cvy = rm.fluid_coefficients(dxr, dyr, y[5], P["St"], P["C_L0"], P["C_D0"],
                                         P["alpha"])
        cv = rm.riser_force_coefficient(P["St"], P["m_star"], P["C_a"],
                                        opts.get("added_mass", "potential") == "literal")
        terms_P.append(cv * (cvx * dxr + cvy * dyr) / eta)
    res = sum(terms_dE) - sum(terms_P)
    scale = sum(abs(x) for x in terms_dE) + sum(abs(x) for x in terms_P)
    return res, scale, c


@pytest.mark.parametrize("variant", ["pip_viv", "pip_dry"])
@pytest.mark.parametrize("opts", OPTION_SETS, ids=lambda o: ",".join(o) or "default")
def test_power_balance(variant: str, opts: dict) -> None:
    f = rm.make_reference(variant, jit=True, **opts)
    n_fric = 0
    for t, y, p in _samples(variant, 600, 5, opts.get("normal", "unit")):
        out = _eval(f, t, y, p)
        res, scale, c = _power_residual(variant, opts, t, y, p, out)
        assert abs(res) <= 1e-12 * max(1.0, scale), (res, scale)
        # friction never feeds energy in while pressing
        if c["f_n"] >= 0.0:
            assert -c["f_n"] * c["mu"] * c["v_r"] <= 0.0
        n_fric += c["f_n"] * c["mu"] != 0.0
    assert n_fric > 200


@pytest.mark.parametrize("R_0,tol", [(10.0, 1e-10), (0.075, 2e-3)], ids=["free", "contact"])
def test_conservative_limit_energy_is_constant(R_0: float, tol: float) -> None:
    """No damping, no friction, unit normal: E + Omega_rb^2 Delta_+^2/2 is conserved.

    Free flight (``R_0 = 10``) is smooth, so RK4 conserves E to round-off level; with
    wall contacts the force has a kink at ``Delta = 0`` and RK4 is only O(h^2) at each
    crossing (the exact local statement is ``test_power_balance``).
    """
    f = rm.make_reference("pip_dry", jit=True)
    p = _p("pip_dry", zeta_ld=0.0, zeta_td=0.0, zeta_lr=0.0, zeta_lf1=0.0, zeta_lf2=0.0,
           zeta_rb=0.0, mu0=0.0, Omega_0=0.0, Omega_rb=200.0, e_star=0.02, R_0=R_0,
           Omega_td=5.0)
    P = dict(zip(rm.PARAM_NAMES["pip_dry"], p, strict=True))
    j = 0.5 * (P["R_id"] ** 2 + P["R_od"] ** 2)

    def energy(y):
        xd, yd, psi, xr, yr, dxd, dyd, dpsi, dxr, dyr = y
        e = P["e_star"]
        a = dxd - e * math.sin(psi) * dpsi
        b = dyd + e * math.cos(psi) * dpsi
        gam = math.hypot(xd - xr, yd - yr)
        dl = max(gam - P["R_0"], 0.0)
        return (0.5 * (a * a + b * b) + 0.5 * j * dpsi**2
                + 0.5 * P["Omega_ld"] ** 2 * (xd**2 + yd**2) + 0.5 * j * P["Omega_td"] ** 2 * psi**2
                + (0.5 * (dxr**2 + dyr**2)
                   + 0.5 * P["Omega_lr"] ** 2 * (xr**2 + yr**2)) / P["eta_m"]
                + 0.5 * P["Omega_rb"] ** 2 * dl * dl)

    y = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.2, 4.0, 6.0, 0.0, 0.0])
    h = 2e-4
    e0 = energy(y)
    k1, k2, k3, k4 = (np.empty(10) for _ in range(4))
    contacts = 0
    for i in range(20000):  # classic RK4 on tau in [0, 4]
        t = i * h
        f(t, y, p, k1)
        f(t + h / 2, y + h / 2 * k1, p, k2)
        f(t + h / 2, y + h / 2 * k2, p, k3)
        f(t + h, y + h * k3, p, k4)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        contacts += math.hypot(y[0] - y[3], y[1] - y[4]) > P["R_0"]
    assert (contacts > 100) == (R_0 < 1.0)  # the contact run does hit the wall
    assert abs(energy(y) - e0) <= tol * e0


# ---------------------------------------------------------------------------
# linear limits: eigenfrequencies
# ---------------------------------------------------------------------------
def test_free_riser_eigenfrequency() -> None:
    """C_L0 = C_D0 = 0 switches the fluid off: riser roots -zeta W +- i W sqrt(1-zeta^2)."""
    W, z = 0.83, 0.02
    p = _p("riser_viv", Omega_lr=W, zeta_lr=z, C_L0=0.0, C_D0=0.0, eps=0.3)
    J = _fd_jacobian(rm.make_reference("riser_viv"), 0.0, np.zeros(6), p)
    lam = np.sort_complex(np.linalg.eigvals(J))
    riser = complex(-z * W, W * math.sqrt(1 - z * z))
    wake = complex(0.15, math.sqrt(1 - 0.15**2))  # q'' - eps q' + q = 0 (A y'' drives it)
    expect = np.sort_complex(np.array([riser, riser.conjugate()] * 2 + [wake, wake.conjugate()]))
    np.testing.assert_allclose(lam, expect, atol=1e-6)


def test_free_flight_linear_frequencies() -> None:
    """pip_dry, no contact, e* = 0, no fluid damping: Omega_ld, Omega_td, Omega_lr."""
    p = _p("pip_dry", zeta_lf1=0.0, zeta_lf2=0.0, e_star=0.0, Omega_0=0.0, Omega_td=7.0)
    J = _fd_jacobian(rm.make_reference("pip_dry"), 0.0, np.zeros(10), p)
    lam = np.linalg.eigvals(J)
    P = dict(zip(rm.PARAM_NAMES["pip_dry"], p, strict=True))
    for W, z, mult in [(P["Omega_ld"], P["zeta_ld"], 2), (P["Omega_td"], P["zeta_td"], 1),
                       (P["Omega_lr"], P["zeta_lr"], 2)]:
        root = complex(-z * W, W * math.sqrt(1 - z * z))
        assert np.sum(np.abs(lam - root) < 1e-6) == mult


@pytest.mark.parametrize("eta_m,expected", [(0.2528, 1.8425)])
def test_coupling_frequency_omega_c(eta_m: float, expected: float) -> None:
    """Claim C1 / E8: a stiff, frictionless, persistent contact gives eq. (33).

    Omega_c^2 = (k_ld + k_lr)/(m_d + m_rs) / w_s^2 = (eta_m Omega_ld^2 + Omega_lr^2)/(1 + eta_m)
    with eta_m = m_d/m_rs; with Omega_lr = 2 Omega_ld this is 1.8425 Omega_ld as the paper says.
    """
    Old = 1.0
    p = _p("pip_dry", Omega_ld=Old, Omega_lr=2.0, Omega_rb=1e3, eta_m=eta_m, mu0=0.0,
           zeta_ld=0.0, zeta_td=0.0, zeta_lr=0.0, zeta_lf1=0.0, zeta_lf2=0.0, zeta_rb=0.0,
           e_star=0.0, Omega_0=0.0)
    R0 = p[16]
    y = np.zeros(10)
    y[0] = R0 + 1e-3  # in contact along x: the normal direction is x
    # f is exactly linear in (x_d, x_r, dx_d, dx_r) here, so a large step is exact
    J = _fd_jacobian(rm.make_reference("pip_dry"), 0.0, y, p, h=1e-4)
    # x-subsystem (x_d, x_r) is decoupled from y and psi at this point
    idx = [0, 3, 5, 8]
    lam = np.linalg.eigvals(J[np.ix_(idx, idx)])
    omegas = np.sort(np.abs(lam.imag))
    omega_c = math.sqrt((eta_m * Old**2 + 4.0) / (1.0 + eta_m))
    assert omegas[0] == pytest.approx(omega_c, rel=1e-5)
    assert omegas[0] == pytest.approx(expected * Old, abs=1e-4)


# ---------------------------------------------------------------------------
# symmetries
# ---------------------------------------------------------------------------
def _rot(c, s, x, y):
    return c * x - s * y, s * x + c * y


@pytest.mark.parametrize("opts", [{}, {"normal": "literal"}, {"clip_normal_force": True}],
                         ids=["unit", "literal", "clip"])
def test_rotation_invariance_dry(opts: dict) -> None:
    """Without flow and torsion spring the model is invariant under rotating everything."""
    f = rm.make_reference("pip_dry", **opts)
    rng = np.random.default_rng(6)
    for t, y, p in _samples("pip_dry", 300, 7, opts.get("normal", "unit")):
        p = p.copy()
        p[1] = 0.0  # Omega_td: no spring on the absolute angle
        th = rng.uniform(0, 2 * math.pi)
        c, s = math.cos(th), math.sin(th)
        yr = y.copy()
        for i, k in [(0, 1), (3, 4), (5, 6), (8, 9)]:
            yr[i], yr[k] = _rot(c, s, y[i], y[k])
        yr[2] = y[2] + th
        a, b = _eval(f, t, y, p), _eval(f, t, yr, p)
        ar = a.copy()
        for i, k in [(0, 1), (3, 4), (5, 6), (8, 9)]:
            ar[i], ar[k] = _rot(c, s, a[i], a[k])
        # rotated coordinates differ by rounding; Omega_rb^2 (Gamma - R_0) amplifies it
        atol = 1e-9 * np.max(np.abs(a)) + 1e-12 * p[3] ** 2
        np.testing.assert_allclose(b, ar, rtol=1e-9, atol=atol)


@pytest.mark.parametrize("opts", OPTION_SETS, ids=lambda o: ",".join(o) or "default")
def test_mirror_symmetry_viv(opts: dict) -> None:
    """Y -> -Y, psi -> -psi, q -> -q, Omega_0 -> -Omega_0 maps solutions to solutions."""
    f = rm.make_reference("pip_viv", **opts)
    flip = np.array([1, -1, -1, 1, -1, -1, 1, -1, -1, 1, -1, -1], dtype=float)
    for t, y, p in _samples("pip_viv", 300, 8, opts.get("normal", "unit")):
        pm = p.copy()
        pm[4] = -p[4]
        a, b = _eval(f, t, y, p), _eval(f, t, flip * y, pm)
        np.testing.assert_allclose(b, flip * a, rtol=1e-12, atol=1e-12 * np.max(np.abs(a)))


# ---------------------------------------------------------------------------
# contact and friction details
# ---------------------------------------------------------------------------
def test_friction_coefficient() -> None:
    mu0, vst = 0.3, 2e-3
    assert rm.friction_coefficient(0.0, mu0, vst) == 0.0
    assert rm.friction_coefficient(vst, mu0, vst) == pytest.approx(mu0)
    assert rm.friction_coefficient(-vst, mu0, vst) == pytest.approx(-mu0)
    assert rm.friction_coefficient(0.5 * vst, mu0, vst) == pytest.approx(0.5 * mu0)
    assert rm.friction_coefficient(1.0001 * vst, mu0, vst) == mu0
    assert rm.friction_coefficient(-7.0, mu0, vst) == -mu0


@pytest.mark.parametrize("variant", ["pip_viv", "pip_dry"])
@pytest.mark.parametrize("normal", ["unit", "literal"])
def test_no_contact_at_gamma_zero(variant: str, normal: str) -> None:
    """Gamma = 0 (concentric): finite output, contact force exactly zero."""
    f = rm.make_reference(variant, normal=normal)
    p = _p(variant)
    p_nc = p.copy()
    p_nc[3] = 0.0  # Omega_rb = 0 kills (14)
    p_nc[11] = 0.0  # mu0 = 0
    n = len(rm.STATE_NAMES[variant])
    y = np.linspace(0.1, 0.9, n)
    iv = 6 if variant == "pip_viv" else 5
    y[0], y[1] = y[3], y[4]
    a = _eval(f, 2.0, y, p)
    assert np.all(np.isfinite(a))
    np.testing.assert_array_equal(a, _eval(f, 2.0, y, p_nc))
    c = rm.contact_quantities(y, p, variant, normal)
    assert c["Gamma"] == 0.0 and c["f_n"] == 0.0
    assert y[iv] != y[iv + 3]  # nonzero relative velocity, yet no force


def test_heaviside_one_at_zero() -> None:
    """H(0) = 1 (Sect. 3.2: Delta >= 0 means contact): f_n = 2 zeta_rb Omega_rb v_n at Delta = 0."""
    p = _p("pip_dry", e_star=0.0)
    R0 = p[16]
    y = np.zeros(10)
    y[0] = R0  # Gamma == R_0 exactly
    y[5] = 0.4  # v_n = 0.4
    c = rm.contact_quantities(y, p, "pip_dry")
    assert c["Delta"] == 0.0
    assert c["f_n"] == pytest.approx(2 * p[10] * p[3] * 0.4, rel=1e-15)
    out = _eval(rm.make_reference("pip_dry"), 0.0, y, p)
    # x_d'' = -f_n - damping; y_d'' = -mu f_n (v_r = 0 -> mu = 0 here)
    assert out[5] == pytest.approx(-c["f_n"] - 2 * (p[5] + p[8]) * p[0] * 0.4 - p[0] ** 2 * R0)


def test_stick_band_torque_linear_in_slip() -> None:
    """Inside |v_r| <= v_st the contact torque is -(R_od/j) mu0 (v_r/v_st) f_n."""
    p = _p("pip_dry", e_star=0.0, zeta_td=0.0, Omega_td=0.0)
    R0, R_od, vst = p[16], p[15], p[12]
    j = 0.5 * (p[14] ** 2 + R_od**2)
    f = rm.make_reference("pip_dry")
    for frac in (-0.9, -0.3, 0.2, 0.7):
        y = np.zeros(10)
        y[0] = R0 + 1e-3
        y[7] = frac * vst / R_od  # only spin: v_r = R_od psi'
        c = rm.contact_quantities(y, p, "pip_dry")
        out = _eval(f, 0.0, y, p)
        expect = -(R_od / j) * p[11] * frac * c["f_n"]
        assert out[7] == pytest.approx(expect, rel=1e-13)
