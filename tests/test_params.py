"""Tests of pipsym.params: Tables 1-2, the builders, eq. (33) / E8, from_physical, validation."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipsym import params as P
from pipsym.params import Groups, ParameterError, ParamNamesError

T1 = P.table1()
T2 = P.table2()


# ------------------------------------------------------------------------------------------
# names
# ------------------------------------------------------------------------------------------


def test_param_names_lengths_and_order():
    assert len(P.PARAM_NAMES["pip_viv"]) == 27
    assert len(P.PARAM_NAMES["pip_dry"]) == 18
    assert len(P.PARAM_NAMES["riser_viv"]) == 11
    assert P.PARAM_NAMES["pip_dry"] == P.PARAM_NAMES["pip_viv"][:18]
    assert P.PARAM_NAMES["pip_dry"][-1] == "eta_m"
    assert P.PARAM_NAMES["pip_viv"][:5] == (
        "Omega_ld",
        "Omega_td",
        "Omega_lr",
        "Omega_rb",
        "Omega_0",
    )
    assert P.PARAM_NAMES["pip_viv"][-2:] == ("m_star", "C_a")
    assert P.PARAM_NAMES["riser_viv"] == (
        "Omega_lr", "zeta_lr", "St", "C_L0", "C_D0", "alpha", "eps", "kappa", "A", "m_star", "C_a",
    )  # fmt: skip
    assert [len(P.STATE_NAMES[v]) for v in P.VARIANTS] == [12, 10, 6]
    for v in P.VARIANTS:
        assert set(P.PARAM_NAMES[v]) <= set(P.BOUNDS)


@pytest.mark.parametrize("variant", P.VARIANTS)
def test_check_param_names(variant):
    names = P.PARAM_NAMES[variant]
    P.check_param_names(variant, list(names))
    P.check_state_names(variant, P.STATE_NAMES[variant])
    swapped = (names[1], names[0], *names[2:])
    with pytest.raises(ParamNamesError, match="first difference at index 0"):
        P.check_param_names(variant, swapped)
    with pytest.raises(ParamNamesError, match=f"missing {names[-1]}"):
        P.check_param_names(variant, names[:-1])
    with pytest.raises(ParamNamesError, match="unexpected bogus"):
        P.check_param_names(variant, (*names, "bogus"))
    with pytest.raises(ParameterError, match="variant = 'nope' is not known"):
        P.check_param_names("nope", names)
    P.check_param_names(variant + "_e9", names)  # option variants share the base's names


def test_base_variant():
    assert P.base_variant("pip_viv_e10") == "pip_viv"
    assert P.base_variant("pip_dry") == "pip_dry"
    assert P.base_variant("riser_viv_e9") == "riser_viv"
    with pytest.raises(ParameterError, match="not known"):
        P.base_variant("pip_vivx")


# ------------------------------------------------------------------------------------------
# Tables 1 and 2, paper_groups
# ------------------------------------------------------------------------------------------


def test_tables_as_printed():
    assert (T1.w_ld, T1.w_td, T1.w_lr, T1.w_rb) == (1.2566, 31.4159, 2.5133, 1000.0)
    assert T1.w0_range == (0.0, 12.566)
    assert (T1.zeta_ld, T1.zeta_td, T1.zeta_lr) == (0.01, 0.5, 1.5e-3)
    assert (T1.zeta_lf1, T1.zeta_lf2, T1.zeta_rb) == (1.2e-4, 1e-7, 0.05)
    assert T1.mu0_range == (0.01, 0.40)
    assert T1.V_st == 2e-3
    assert (T2.St, T2.C_L0, T2.C_DM, T2.alpha, T2.eps, T2.kappa, T2.A) == (
        0.2, 0.3, 1.101, 2.2, 0.08, 5.0, 20.0,
    )  # fmt: skip
    assert (T2.eta_m, T2.eta_w, T2.m_star) == (0.2528, 2.0, 2.6)
    assert (T2.R_id, T2.R_od, T2.R_0) == (0.3188, 0.375, 0.075)
    assert T2.C_D0 == pytest.approx(1.2, abs=1e-15)
    assert T2.R_ir == pytest.approx(0.45)
    assert T2.gap_ratio == pytest.approx(5.0)


@pytest.mark.parametrize("Ur", [2.5, 6.0, 11.0])
def test_paper_groups_table2(Ur):
    g = P.paper_groups(Ur=Ur, mu0=0.2, drive=1.04)
    w_s = T2.St * T1.w_lr * Ur
    assert g.variant == "pip_viv"
    assert g.names == P.PARAM_NAMES["pip_viv"]
    assert g.Omega_lr == pytest.approx(1.0 / (0.2 * Ur), rel=1e-15)
    assert g.Omega_ld == pytest.approx(T1.w_ld / w_s, rel=1e-15)
    assert g.Omega_td == pytest.approx(T1.w_td / w_s, rel=1e-15)
    assert g.Omega_rb == pytest.approx(1000.0 / w_s, rel=1e-15)
    assert g.Omega_0 == pytest.approx(1.04 * g.Omega_ld, rel=1e-15)
    assert g.v_st == pytest.approx(2e-3 / w_s, rel=1e-15)
    assert (g.zeta_ld, g.zeta_td, g.zeta_lr, g.zeta_lf1, g.zeta_lf2, g.zeta_rb) == (
        0.01, 0.5, 1.5e-3, 1.2e-4, 1e-7, 0.05,
    )  # fmt: skip
    assert (g.R_id, g.R_od, g.R_0, g.eta_m) == (0.3188, 0.375, 0.075, 0.2528)
    assert g.e_star == pytest.approx(0.1 * 0.075)
    assert (g.St, g.C_L0, g.alpha, g.eps, g.kappa, g.A, g.m_star, g.C_a) == (
        0.2, 0.3, 2.2, 0.08, 5.0, 20.0, 2.6, 1.0,
    )  # fmt: skip
    assert g.C_D0 == pytest.approx(1.2)
    assert g.R_or == 0.5
    assert g.Omega_lr / g.Omega_ld == pytest.approx(2.0, rel=1e-4)  # eta_w (E8)

    p = g.to_array()
    assert p.dtype == np.float64 and p.shape == (27,)
    assert list(p) == [g[n] for n in P.PARAM_NAMES["pip_viv"]]
    assert list(g.as_dict()) == list(P.PARAM_NAMES["pip_viv"])
    assert Groups.from_array("pip_viv", p, R_or=0.5) == g
    dry = P.paper_groups("pip_dry", Ur=Ur)
    np.testing.assert_array_equal(dry.to_array(), g.to_array()[:18])
    assert g.to_variant("pip_dry") == dry
    riser = P.paper_groups("riser_viv", Ur=Ur)
    assert riser.to_array().shape == (11,)
    assert riser.Omega_lr == g.Omega_lr and riser.R_or is None


def test_paper_groups_overrides_and_unknown():
    g = P.paper_groups(A=12.0, eps=0.3)
    assert (g.A, g.eps) == (12.0, 0.3)
    assert P.paper_groups(Omega_0=0.7).Omega_0 == 0.7  # overrides win over drive
    with pytest.raises(ParameterError, match="unknown parameter.*zeta_rb.*'riser_viv'"):
        P.paper_groups("riser_viv", zeta_rb=0.1)


def test_gap_ratio_builder():
    g = P.paper_groups(gap_ratio=2.5)
    assert round(g.R_od, 4) == 0.3214
    assert round(g.R_0, 4) == 0.1286
    assert g.R_od / g.R_0 == pytest.approx(2.5)
    assert g.R_od + g.R_0 == pytest.approx(0.45)
    assert (g.R_id, g.eta_m) == (0.3188, 0.2528)
    assert g.e_star == pytest.approx(0.1 * g.R_0)
    g5 = P.paper_groups(gap_ratio=5.0)
    assert g5.R_od == pytest.approx(0.375) and g5.R_0 == pytest.approx(0.075)
    # below R_id / (R_ir - R_id) = 2.43 the drill-string wall vanishes
    with pytest.raises(ParameterError, match="R_id = 0.3188 is out of range"):
        P.paper_groups(gap_ratio=2.0)
    with pytest.raises(ParameterError, match="gap_ratio"):
        P.paper_groups(gap_ratio=0.0)
    with pytest.raises(ParameterError, match="eccentricity"):
        P.paper_groups(eccentricity=1.0)


def test_ur0_convention():
    g = P.paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=3.0)
    # w_s = 1 rad/s, s = 1 m: the groups are the dimensional values in SI
    assert (g.Omega_ld, g.Omega_td, g.Omega_lr, g.Omega_rb) == (1.2566, 31.4159, 2.5133, 1000.0)
    assert g.Omega_0 == pytest.approx(3.0 * 1.2566)
    assert g.v_st == 2e-3
    assert g.mu0 == 0.02
    for variant in ("pip_viv", "riser_viv"):
        with pytest.raises(ParameterError, match=r"^Ur = 0 is out of range for variant"):
            P.paper_groups(variant, Ur=0.0)
    with pytest.raises(ParameterError, match="Ur = -1 is out of range"):
        P.paper_groups("pip_dry", Ur=-1.0)
    with pytest.raises(ParameterError, match="^Ur = 0"):
        P.single_riser_groups(0.0)


# ------------------------------------------------------------------------------------------
# coupling frequency, E8
# ------------------------------------------------------------------------------------------


def test_coupling_frequency_paper_value():
    # eq. (33) with eta_m = m_d/m_rs = 0.2528 and Omega_lr = 2 Omega_ld: 1.8425 Omega_ld (C1)
    oc = P.coupling_frequency(Omega_ld=1.0, Omega_lr=2.0, eta_m=0.2528)
    assert round(oc, 4) == 1.8425
    g = P.paper_groups(Ur=6.0)
    assert round(P.coupling_frequency(g) / g.Omega_ld, 4) == 1.8425
    assert P.coupling_frequency(g.as_dict()) == P.coupling_frequency(g)
    assert P.coupling_frequency(g) < g.Omega_lr  # "slightly lower than the riser's" (abstract)
    dry = P.paper_groups("pip_dry", Ur=0.0)
    assert round(P.coupling_frequency(dry) / dry.Omega_ld, 4) == 1.8425


def test_e8_mass_ratio_numerically():
    m_star = T2.m_star
    # eq. (27) as printed: eta_m = m_d/m_r = 0.2528 -> m_d/m_rs = 0.2528 m*/(1+m*) = 0.1826
    eta_rs = 0.2528 * m_star / (1.0 + m_star)
    assert round(eta_rs, 4) == 0.1826
    exact = P.coupling_frequency(Omega_ld=1.0, Omega_lr=2.0, eta_m=eta_rs)
    printed = P.coupling_frequency(Omega_ld=T1.w_ld, Omega_lr=T1.w_lr, eta_m=eta_rs) / T1.w_ld
    assert round(exact, 4) == 1.8806  # Omega_lr = 2 Omega_ld exactly
    assert round(printed, 4) == 1.8807  # Table 1's 2.5133 / 1.2566 (MODEL.md E8's number)
    # both readings of eq. (34) as printed give neither 1.8425 nor 1.8807
    assert round(P.eq34_as_printed(0.2528, 2.0, m_star), 4) == 0.5372
    assert round(P.eq34_as_printed(0.2528, 0.5, m_star), 4) == 1.9213
    with pytest.raises(ParameterError, match="eta_m"):
        P.coupling_frequency(Omega_ld=1.0, Omega_lr=2.0, eta_m=-1.0)
    with pytest.raises(ParameterError, match="needs Omega_lr"):
        P.coupling_frequency(Omega_ld=1.0, eta_m=0.2)


@pytest.mark.parametrize("Ur", [3.0, 6.0, 9.0])
def test_single_riser_tuned_to_coupling_frequency(Ur):
    s = P.single_riser_groups(Ur)
    pip = P.paper_groups(Ur=Ur)
    assert s.variant == "riser_viv"
    assert s.Omega_lr == pytest.approx(P.coupling_frequency(pip), rel=1e-14)
    assert s.Omega_lr * 0.2 * Ur == pytest.approx(0.921225, abs=1e-6)
    assert (s.zeta_lr, s.m_star, s.A, s.eps) == (pip.zeta_lr, pip.m_star, pip.A, pip.eps)
    other = pip.replace(eta_m=0.5)
    s2 = P.single_riser_groups(Ur, pip=other)
    assert s2.Omega_lr == pytest.approx(P.coupling_frequency(other), rel=1e-14)


# ------------------------------------------------------------------------------------------
# from_physical
# ------------------------------------------------------------------------------------------


def _physical_table2(Ur: float, gap_ratio: float = 5.0, rho: float = 1000.0, L: float = 3.0):
    """A physical set built by hand (independently of paper_physical) to match Table 2."""
    d = 1.0
    m_ar = rho * math.pi * d**2 * L / 4.0
    m_r = 2.6 * m_ar
    m_rs = m_r + m_ar
    m_d = 0.2528 * m_rs
    r_ir = 0.45
    r_od = r_ir * gap_ratio / (gap_ratio + 1.0)
    r_id = 0.3188
    J = m_d * (r_id**2 + r_od**2) / 2.0
    w_ld, w_td, w_lr, w_rb = 1.2566, 31.4159, 2.5133, 1000.0
    return dict(
        m_d=m_d, m_r=m_r, rho=rho, L=L, d_or=d, r_id=r_id, r_od=r_od, r_ir=r_ir, r_or=0.5,
        k_ld=m_d * w_ld**2, k_td=J * w_td**2, k_lr=m_rs * w_lr**2, k_rb=m_d * w_rb**2,
        c_ld=2 * m_d * w_ld * 0.01, c_td=0.3 * 2 * J * w_td * 0.5, c_tf=0.7 * 2 * J * w_td * 0.5,
        c_lr=2 * m_rs * w_lr * 1.5e-3, c_lf=2 * m_d * w_ld * 1.2e-4, c_rb=2 * m_d * w_rb * 0.05,
        e=0.1 * (r_ir - r_od), V=Ur * w_lr * d / (2 * math.pi), w0=1.04 * w_ld, mu0=0.2,
    )  # fmt: skip


def _assert_groups_close(a: Groups, b: Groups, skip=()):
    assert a.variant == b.variant
    for n in a.names:
        if n not in skip:
            assert a[n] == pytest.approx(b[n], rel=1e-12, abs=1e-15), n


@pytest.mark.parametrize(("Ur", "gap"), [(2.5, 5.0), (6.0, 5.0), (10.0, 2.5)])
def test_from_physical_round_trip(Ur, gap):
    g = P.from_physical(**_physical_table2(Ur, gap))
    ref = P.paper_groups(Ur=Ur, gap_ratio=gap, mu0=0.2, drive=1.04)
    _assert_groups_close(g, ref, skip=("zeta_lf2",))
    assert g.R_or == pytest.approx(0.5)
    # E11: one c_lf gives zeta_lf2 = zeta_lf1 eta_m / eta_w, eta_w = w_lr / w_ld
    eta_w = T1.w_lr / T1.w_ld
    assert g.zeta_lf2 == pytest.approx(1.2e-4 * 0.2528 / eta_w, rel=1e-12)
    assert g.zeta_lf2 != T1.zeta_lf2
    # paper_physical is the same construction
    _assert_groups_close(P.from_physical(**P.paper_physical(Ur, gap_ratio=gap)), g)
    for variant in ("pip_dry", "riser_viv"):
        sub = P.from_physical(**_physical_table2(Ur, gap), variant=variant)
        _assert_groups_close(sub, g.to_variant(variant))


def test_from_physical_added_mass_switch():
    kw = _physical_table2(6.0)
    pot = P.from_physical(**kw)
    lit = P.from_physical(**kw, added_mass="literal")
    assert lit.m_star == pytest.approx(pot.m_star * math.pi)  # m_ar smaller by pi (E10)
    m_ar_lit = kw["rho"] * kw["d_or"] ** 2 * kw["L"] / 4.0
    assert lit.eta_m == pytest.approx(kw["m_d"] / (kw["m_r"] + m_ar_lit))
    with pytest.raises(ParameterError, match="added_mass = 'x'"):
        P.from_physical(**kw, added_mass="x")  # type: ignore[arg-type]


def test_from_physical_no_flow():
    kw = _physical_table2(6.0)
    kw["V"] = 0.0
    dry = P.from_physical(**kw, variant="pip_dry")
    ref = P.paper_groups("pip_dry", Ur=0.0, mu0=0.2, drive=1.04)
    _assert_groups_close(dry, ref, skip=("zeta_lf2",))
    for variant in ("pip_viv", "riser_viv"):
        with pytest.raises(ParameterError, match=r"^V = 0 is out of range for variant"):
            P.from_physical(**kw, variant=variant)


@pytest.mark.parametrize(
    ("change", "pattern"),
    [
        ({"m_d": 0.0}, r"^m_d = 0 is out of range: allowed 0 < m_d < inf"),
        ({"c_lf": -1.0}, r"^c_lf = -1 is out of range"),
        ({"r_od": 0.46}, r"^r_od = 0.46 is out of range: allowed 0 < r_od < r_ir = 0.45"),
        ({"r_id": 0.4}, r"^r_id = 0.4 is out of range: allowed 0 <= r_id < r_od"),
        ({"r_ir": 0.6}, r"^r_ir = 0.6 is out of range: allowed 0 < r_ir < r_or = 0.5"),
        ({"e": 0.08}, r"^e = 0.08 is out of range"),
        ({"V": math.nan}, r"^V = nan is out of range.*must be finite"),
        ({"mu0": -0.1}, r"^mu0 = -0.1 is out of range: allowed 0 <= mu0 < inf$"),
    ],
)
def test_from_physical_errors(change, pattern):
    kw = _physical_table2(6.0)
    kw.update(change)
    with pytest.raises(ParameterError, match=pattern):
        P.from_physical(**kw)


# ------------------------------------------------------------------------------------------
# validation
# ------------------------------------------------------------------------------------------

BASE = {v: P.paper_groups(v, Ur=6.0) for v in P.VARIANTS}


def test_error_message_format():
    g = BASE["pip_viv"]
    with pytest.raises(ParameterError) as exc:
        g.replace(mu0=-0.1)
    assert str(exc.value) == "mu0 = -0.1 is out of range: allowed 0 <= mu0 < inf"
    assert isinstance(exc.value, ValueError)
    with pytest.raises(
        ParameterError, match=r"^Omega_rb = 0 is out of range: allowed 0 < Omega_rb"
    ):
        g.replace(Omega_rb=0.0)
    with pytest.raises(ParameterError, match=r"^zeta_ld = inf is out of range.*must be finite"):
        g.replace(zeta_ld=math.inf)
    with pytest.raises(
        ParameterError, match=r"^R_id = 0.4 is out of range: allowed 0 <= R_id < R_od"
    ):
        g.replace(R_id=0.4)
    with pytest.raises(ParameterError, match=r"^R_od = 0.45 .*R_od < R_or - R_0 = 0.425"):
        g.replace(R_od=0.45)
    with pytest.raises(ParameterError, match=r"^e_star = 0.075 .*e_star < R_0 = 0.075.*our bound"):
        g.replace(e_star=0.075)
    # without R_or the R_ir < R_or relation is not checked
    assert g.replace(R_or=None, R_od=0.45).R_od == 0.45
    with pytest.raises(ParameterError, match="R_or = -1"):
        g.replace(R_or=-1.0)
    with pytest.raises(ParameterError, match="unknown parameter.*Omega_x"):
        g.replace(Omega_x=1.0)
    with pytest.raises(ParameterError, match="missing parameter.*C_a"):
        Groups("pip_viv", {n: g[n] for n in g.names if n != "C_a"})
    with pytest.raises(ParameterError, match="St = 'a' is not a real number"):
        g.replace(St="a")
    with pytest.raises(ParameterError, match="St = None is not a real number"):
        g.replace(St=None)
    with pytest.raises(ParameterError, match="St = .*complex|St = .*real"):
        g.replace(St=1 + 2j)
    with pytest.raises(ParameterError, match="R_or applies only"):
        Groups("riser_viv", BASE["riser_viv"].as_dict(), R_or=0.5)
    with pytest.raises(ParameterError, match=r"shape \(3,\), expected \(11,\)"):
        Groups.from_array("riser_viv", [1.0, 2.0, 3.0])


def test_groups_value_semantics():
    g = BASE["pip_viv"]
    with pytest.raises(AttributeError):
        g.mu0 = 0.3  # type: ignore[misc]
    with pytest.raises(AttributeError, match="no parameter 'nope'"):
        _ = g.nope  # type: ignore[attr-defined]
    assert g == P.paper_groups(Ur=6.0)
    assert hash(g) == hash(P.paper_groups(Ur=6.0))
    assert pickle.loads(pickle.dumps(g)) == g
    h = g.replace(mu0=0.05)
    assert h.mu0 == 0.05 and g.mu0 == 0.2
    assert P.validate(g) is g
    p = g.to_array()
    p[0] = -1.0  # a copy: the Groups is not changed
    assert g.Omega_ld > 0
    assert "mu0" in g and "q" not in g
    assert "Omega_ld=" in repr(g)
    with pytest.raises(ParameterError):
        P.validate("not groups")  # type: ignore[arg-type]


def test_bounds_table_documented():
    doc = P.__doc__ or ""
    for name in P.BOUNDS:
        assert name in doc, name
    for name, bound in P.BOUNDS.items():
        assert bound.low == 0.0 and bound.high == math.inf, name


# ------------------------------------------------------------------------------------------
# state and RK4 step
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("variant", P.VARIANTS)
def test_check_state(variant):
    n = len(P.STATE_NAMES[variant])
    y = P.check_state(variant, [0.1] * n)
    assert y.dtype == np.float64 and y.shape == (n,)
    with pytest.raises(ParameterError, match=f"length {n + 1}, expected {n} for variant"):
        P.check_state(variant, np.zeros(n + 1))
    with pytest.raises(ParameterError, match=rf"shape \(2, {n}\), expected {n}"):
        P.check_state(variant, np.zeros((2, n)))
    bad = np.zeros(n)
    bad[2] = np.nan
    name = P.STATE_NAMES[variant][2]
    with pytest.raises(ParameterError, match=rf"y\[2\] = {name} = nan is not finite"):
        P.check_state(variant, bad)
    with pytest.raises(ParameterError, match="not a real vector"):
        P.check_state(variant, ["a"] * n)


def _rk4_amplification(z):
    return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24


def test_rk4_stability_radius():
    # the closed left half-disk of radius 2.6 lies inside RK4's stability region ...
    r = np.linspace(0.0, P.RK4_STABILITY_RADIUS, 400)[:, None]
    th = np.linspace(np.pi / 2, 3 * np.pi / 2, 721)[None, :]
    assert np.abs(_rk4_amplification(r * np.exp(1j * th))).max() <= 1.0 + 1e-12
    # ... and 2.62 does not (the narrowest direction is at about 122.7 degrees)
    z = 2.62 * np.exp(1j * np.radians(122.74))
    assert abs(_rk4_amplification(z)) > 1.0
    # the axis values quoted in the docstring
    assert abs(_rk4_amplification(-2.785)) < 1.0 < abs(_rk4_amplification(-2.79))
    assert abs(_rk4_amplification(2.828j)) <= 1.0 < abs(_rk4_amplification(2.83j))


@pytest.mark.parametrize("Ur", [0.0, 2.5, 6.0, 14.0])
def test_max_stable_rk4_step(Ur):
    variant = "pip_dry" if Ur == 0.0 else "pip_viv"
    g = P.paper_groups(variant, Ur=Ur)
    dt = P.max_stable_rk4_step(g)
    j = (g.R_id**2 + g.R_od**2) / 2
    k = 1 + g.eta_m + g.e_star**2 / j
    w, z = g.Omega_rb * math.sqrt(k), g.zeta_rb * math.sqrt(k)
    assert dt == pytest.approx(2.6 / (w * (z + math.sqrt(1 + z * z))), rel=1e-14)
    assert dt == min(P.rk4_step_limits(g).values()) == P.rk4_step_limits(g)["contact"]
    # the contact mode Delta'' + 2 z w Delta' + w^2 Delta = 0 is RK4-stable at dt ...
    lam = np.roots([1.0, 2 * z * w, w * w])
    assert np.abs(_rk4_amplification(dt * lam)).max() <= 1.0
    # ... and unstable at 1.2 dt (the bound is conservative but not by much)
    assert np.abs(_rk4_amplification(1.2 * dt * lam)).max() > 1.0
    assert P.check_rk4_step(g, 0.999 * dt) == dt
    with pytest.raises(
        ParameterError,
        match=r"^dt = .* is too large for the contact stiffness: "
        r"RK4 is stable for dt <= .*\(Omega_rb = ",
    ):
        P.check_rk4_step(g, 1.01 * dt)
    with pytest.raises(ParameterError, match=r"^dt = -1 is out of range"):
        P.check_rk4_step(g, -1.0)


def test_rk4_values_and_friction():
    g = P.paper_groups(Ur=6.0)
    assert P.max_stable_rk4_step(g) == pytest.approx(6.62e-3, rel=1e-3)
    assert P.max_stable_rk4_step(P.paper_groups("pip_dry", Ur=0.0)) == pytest.approx(
        2.196e-3, rel=1e-3
    )
    lim = P.rk4_step_limits(g, normal_force=10.0)
    assert lim["friction"] < lim["contact"]
    with pytest.raises(ParameterError, match="stick-zone friction"):
        P.check_rk4_step(g, 1e-3, normal_force=10.0)
    with pytest.raises(ParameterError, match="normal_force = -1"):
        P.rk4_step_limits(g, normal_force=-1.0)
    riser = P.single_riser_groups(6.0)
    assert P.max_stable_rk4_step(riser) > 1.0


# ------------------------------------------------------------------------------------------
# fuzzing: valid Groups or a ParameterError naming the parameter, never another exception
# ------------------------------------------------------------------------------------------

special = st.sampled_from(
    [0.0, -0.0, -1.0, 1.0, math.nan, math.inf, -math.inf, 5e-324, 1e-300, 1e300, 1.7e308]
)
anyfloat = st.floats(allow_nan=True, allow_infinity=True) | special
junk = st.sampled_from([None, "x", "1.0", 1 + 1j, [1.0], (), np.array([1.0, 2.0]), object()])
value = anyfloat | st.integers(-(10**400), 10**400) | junk | anyfloat.map(np.float64)


def _in_table(g: Groups) -> bool:
    d = g.as_dict()
    ok = all(math.isfinite(v) and P.BOUNDS[n].contains(v) for n, v in d.items())
    if "R_id" in d:
        ok &= d["R_id"] < d["R_od"] and d["e_star"] < d["R_0"]
        if g.R_or is not None:
            ok &= d["R_od"] < g.R_or - d["R_0"]
    return ok


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), variant=st.sampled_from(P.VARIANTS))
def test_fuzz_groups(data, variant):
    base = BASE[variant]
    names = data.draw(st.lists(st.sampled_from(base.names), min_size=1, max_size=4, unique=True))
    changes = {n: data.draw(value, label=n) for n in names}
    try:
        g = base.replace(**changes)
    except ParameterError as exc:
        msg = str(exc)
        assert any(n in msg for n in names), msg
    else:
        assert _in_table(g)
        assert np.isfinite(g.to_array()).all()


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(P.PARAM_NAMES["pip_viv"]), x=anyfloat)
def test_fuzz_single_field_named(name, x):
    try:
        g = BASE["pip_viv"].replace(**{name: x})
    except ParameterError as exc:
        assert str(exc).startswith(f"{name} = ") or name in str(exc)
        assert "allowed" in str(exc)
    else:
        assert g[name] == x and _in_table(g)


@settings(max_examples=300, deadline=None)
@given(
    variant=st.sampled_from(P.VARIANTS),
    Ur=anyfloat,
    mu0=anyfloat,
    drive=anyfloat,
    gap_ratio=anyfloat,
    eccentricity=anyfloat,
    St=anyfloat,
)
def test_fuzz_paper_groups(variant, Ur, mu0, drive, gap_ratio, eccentricity, St):
    try:
        g = P.paper_groups(
            variant, Ur=Ur, mu0=mu0, drive=drive, gap_ratio=gap_ratio,
            eccentricity=eccentricity, St=St,
        )  # fmt: skip
    except ParameterError as exc:
        assert " = " in str(exc)
    else:
        assert _in_table(g)
        P.max_stable_rk4_step(g)


PHYS = _physical_table2(6.0)
PHYS_NAMES = sorted(set(PHYS) | {"St", "V_st", "C_a", "C_L0", "C_D0", "alpha", "eps", "kappa", "A"})


@settings(max_examples=400, deadline=None)
@given(
    data=st.data(),
    variant=st.sampled_from(P.VARIANTS),
    added_mass=st.sampled_from(["potential", "literal"]),
)
def test_fuzz_from_physical(data, variant, added_mass):
    names = data.draw(st.lists(st.sampled_from(PHYS_NAMES), min_size=1, max_size=3, unique=True))
    kw = dict(PHYS)
    kw.update({n: data.draw(anyfloat | junk, label=n) for n in names})
    try:
        g = P.from_physical(**kw, variant=variant, added_mass=added_mass)
    except ParameterError as exc:
        msg = str(exc)
        assert any(n in msg for n in (*names, *P.BOUNDS)), msg
    else:
        assert _in_table(g)


@settings(max_examples=200, deadline=None)
@given(
    variant=st.sampled_from(P.VARIANTS),
    y=st.lists(anyfloat, min_size=0, max_size=14) | junk,
)
def test_fuzz_check_state(variant, y):
    try:
        arr = P.check_state(variant, y)
    except ParameterError as exc:
        assert "expected" in str(exc) or "not finite" in str(exc)
    else:
        assert arr.shape == (len(P.STATE_NAMES[variant]),) and np.isfinite(arr).all()


@settings(max_examples=200, deadline=None)
@given(data=st.data(), variant=st.sampled_from(P.VARIANTS), dt=anyfloat, fn=anyfloat)
def test_fuzz_rk4(data, variant, dt, fn):
    names = data.draw(st.lists(st.sampled_from(BASE[variant].names), max_size=3, unique=True))
    try:
        g = BASE[variant].replace(**{n: data.draw(anyfloat) for n in names})
    except ParameterError:
        return
    try:
        dt_max = P.check_rk4_step(g, dt, normal_force=fn)
    except ParameterError as exc:
        assert str(exc).startswith(("dt = ", "normal_force = "))
    else:
        assert 0 < dt <= dt_max


# ------------------------------------------------------------------------------------------
# plausibility: the paper's explored ranges (issue 13, item 6)
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(mu0=5.0), r"mu0 = 5 is outside the paper's explored range \(Table 1\) "
                        r"0.01 <= mu0 <= 0.4"),
        (dict(Ur=20.0), r"Ur = 20 is outside the paper's explored range \(Table 2\) 0 <= Ur <= 14"),
        (dict(gap_ratio=8.0), r"gap_ratio = 8 is outside .*2.5 <= gap_ratio <= 5"),
        (dict(drive=12.0), r"drive = 12 is outside .*0 <= drive <= 10"),
    ],
)
def test_values_outside_the_explored_ranges_warn_and_strict_refuses(kwargs, match):
    from pipsym.validation import PlausibilityError, PlausibilityWarning

    with pytest.warns(PlausibilityWarning, match=match):
        g = P.paper_groups("pip_viv", **kwargs)
    assert np.all(np.isfinite(g.to_array()))  # admissible: it still builds
    with pytest.raises(PlausibilityError, match=match):
        P.paper_groups("pip_viv", strict=True, **kwargs)
    if "Ur" in kwargs:
        with pytest.raises(PlausibilityError, match="Ur = 20"):
            P.single_riser_groups(kwargs["Ur"], strict=True)


def test_explored_values_are_silent_and_impossible_ones_still_errors():
    import warnings

    from pipsym.validation import PlausibilityError

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        P.paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04, strict=True)
        P.paper_groups("pip_dry", Ur=0, mu0=0.02, drive=10.0, gap_ratio=2.5, strict=True)
    with pytest.raises(ParameterError, match="mu0 = -0.1 is out of range") as err:
        P.paper_groups("pip_viv", mu0=-0.1, strict=True)
    assert not isinstance(err.value, PlausibilityError)
