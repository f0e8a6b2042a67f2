"""Variational integration through switches (pipsym.integrate.tangent).

References: central finite differences of the same discrete map (one step), of a tightly
integrated period map (independent of the tangent code), and the trace identity on the PIP.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipsym.integrate import integrate
from pipsym.integrate.tangent import flow_map, tangent
from tests.toy_kernels import bouncer, coulomb_forced, harmonic, slip

BOUNCER_P = np.array([0.5, 400.0, 2.0])  # wall at x = 0.5, stiffness 400, damping 2
COULOMB_P = np.array([0.05, 0.1, 1.0, 0.8])


def _central(fun, y0, h):
    return np.column_stack([(fun(y0 + h * e) - fun(y0 - h * e)) / (2 * h)
                            for e in np.eye(len(y0))])


def _one_step(method, dt, **kw):
    def step(y):
        return integrate(bouncer, y, BOUNCER_P, (0.0, dt), method=method, dt=dt, events=True,
                         max_samples=0, **kw).y_final
    return step


@pytest.mark.parametrize("method, kw", [("rk4", {}), ("dopri5", {"adaptive": False}),
                                        ("dop853", {"adaptive": False})])
def test_one_step_tangent_is_the_derivative_of_the_step_without_a_switch(method, kw):
    y0 = np.array([0.3, 1.0])  # free flight: no switch in the step
    fm = flow_map(bouncer, y0, BOUNCER_P, 0.0, 0.01, method=method, dt=0.01)
    assert fm.n_events == 0 and fm.n_steps == 1
    fd = _central(_one_step(method, 0.01, **kw), y0, 1e-6)
    assert np.abs(fm.phi - fd).max() < 1e-9


@pytest.mark.parametrize("method, kw, order, dt0", [
    ("rk4", {}, 4, 0.02), ("dopri5", {"adaptive": False}, 5, 0.02),
    ("dop853", {"adaptive": False}, 8, 0.16)])
def test_one_step_through_a_located_switch_matches_differences_at_the_method_order(method, kw,
                                                                                    order, dt0):
    """A step that meets the wall: located sub-step, nudge, saltation, remainder. The saltation
    matrix is the exact flow's (it uses f, where the discrete map has d(step)/dh), so the
    tangent equals the differences of the discrete map up to the method's local error: the
    gap shrinks like dt^order. (DOP853's gap reaches the differences' rounding floor, ~1e-9,
    below dt = 0.03: its steps are longer, inside its stability region: h omega <= 3.2 < 6.4.)"""
    gaps = []
    for dt in (dt0, dt0 / 2, dt0 / 4):
        y0 = np.array([0.5 - 0.4 * dt, 1.0])  # meets the wall 40 % into the step
        fm = flow_map(bouncer, y0, BOUNCER_P, 0.0, dt, method=method, dt=dt)
        assert fm.n_events == 1 and fm.n_saltations == 1
        fd = _central(_one_step(method, dt, **kw), y0, 1e-6)
        gaps.append(np.abs(fm.phi - fd).max())
        if dt == dt0 / 2:
            plain = flow_map(bouncer, y0, BOUNCER_P, 0.0, dt, method=method, dt=dt,
                             saltation=False)
            assert np.abs(plain.phi - fd).max() > 0.5  # without saltation: wrong at O(1)
    ratios = np.array(gaps[:-1]) / np.array(gaps[1:])
    assert np.all(ratios > 0.85 * 2**order), (gaps, ratios)
    assert gaps[-1] < 1e-5


def test_transition_matrix_over_a_period_with_friction_switches():
    """Coulomb friction: the switching surface v = 0 has det S != 1. The monodromy equals the
    central differences of a tightly integrated period map; without saltation it does not."""
    T = 2 * math.pi / COULOMB_P[3]
    t0 = 60.3 * T
    y = integrate(coulomb_forced, [0.0, 0.0], COULOMB_P, (0.0, t0), method="dopri5",
                  rtol=1e-12, atol=1e-14, max_samples=0).y_final

    def period(y0):
        return integrate(coulomb_forced, y0, COULOMB_P, (t0, t0 + T), method="dopri5",
                         rtol=1e-13, atol=1e-15, max_samples=0).y_final

    fd = _central(period, y, 1e-5)
    fm = flow_map(coulomb_forced, y, COULOMB_P, t0, T)
    assert fm.n_saltations == 2 and abs(fm.log_det_saltation) > 0.1
    assert np.abs(fm.phi - fd).max() < 1e-6
    plain = flow_map(coulomb_forced, y, COULOMB_P, t0, T, saltation=False)
    assert np.abs(plain.phi - fd).max() > 0.04
    # its determinant misses the saltation factors (0.79 here)
    assert abs(math.log(abs(np.linalg.det(plain.phi) / np.linalg.det(fd)))) > 0.2
    # Liouville with saltation: log det phi = int tr J + sum log|det S|
    ld = math.log(abs(np.linalg.det(fm.phi)))
    assert ld == pytest.approx(fm.trace_integral + fm.log_det_saltation, rel=1e-7)


def test_a_switch_where_only_the_jacobian_jumps_has_the_identity_saltation():
    """Regularised friction (slip.py): the right-hand side is continuous at the edge of the
    stick band |v_rel| = v_st, only J jumps. The edges are located (J changes at the right
    time), S = I, and the transition matrix equals the differences of the period map."""
    p = np.array([0.4, 0.01, 0.2, 1.0])
    y0 = np.array([0.0, 0.0])
    kw = dict(rtol=1e-12, atol=1e-14)
    fm = flow_map(slip, y0, p, 0.0, 12.0, **kw)
    assert fm.n_saltations >= 2 and abs(fm.log_det_saltation) < 1e-9
    plain = flow_map(slip, y0, p, 0.0, 12.0, saltation=False, **kw)
    assert np.abs(fm.phi - plain.phi).max() < 1e-9 * np.abs(fm.phi).max()

    def run(y):
        return integrate(slip, y, p, (0.0, 12.0), method="dopri5", max_samples=0,
                         **kw).y_final

    fd = _central(run, y0, 1e-6)
    assert np.abs(fm.phi - fd).max() < 1e-5 * np.abs(fd).max()


def test_trace_identity_on_a_pip_run_with_contact():
    """sum of the exponents = <tr J> + sum log|det S| / T, on the PIP with contact switches."""
    pip = pytest.importorskip("pipsym.pip")
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    k = load("pip_viv")
    fam = family_of(k)
    p = fam.build_params(k, pip.paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04))
    y0 = fam.default_state(k, p)
    r = tangent(k.module, y0, p, (0.0, 10.0), method="dopri5", rtol=1e-11, atol=1e-13,
                renorm_dt=0.05)
    assert r.status == 0 and r.n_saltations > 10 and r.n_grazing == 0
    total = r.log_sum.sum()
    # measured 7e-8 (7e-7 at rtol = 1e-10: the gap is DOPRI5's quadrature error of int tr J)
    assert total == pytest.approx(r.trace_integral + r.log_det_saltation, rel=1e-6)


def test_fused_tangent_product_agrees_with_the_jacobian_matrix_path():
    """The kernel's fused jvp (J Z from J's nonzeros, J never formed) and the fallback of a
    module without it (jac into a matrix, then the product) give the same run: the same
    steps, switches and saltations, and exponents equal to rounding, on the PIP with contact."""
    import types

    pip = pytest.importorskip("pipsym.pip")
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    k = load("pip_viv")
    fam = family_of(k)
    p = fam.build_params(k, pip.paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04))
    y0 = fam.default_state(k, p)
    legacy = types.SimpleNamespace(**{a: v for a, v in vars(k.module).items()
                                      if a not in ("jvp", "HAS_JVP")})
    runs = [tangent(m, y0, p, (0.0, 5.0), method="dopri5", renorm_dt=0.5)
            for m in (k.module, legacy)]
    assert k.module.HAS_JVP and runs[0].n_saltations > 5
    assert runs[0].n_steps == runs[1].n_steps and runs[0].n_saltations == runs[1].n_saltations
    np.testing.assert_allclose(runs[0].log_sum, runs[1].log_sum, rtol=1e-9, atol=1e-9)


def test_fused_stages_give_the_run_of_separate_rhs_and_jvp_calls_bit_for_bit():
    """rhs_jvp writes rhs and jvp bit for bit (free flight, contact, stick and slip states),
    so the tangent loop's fused stages (one rhs_jvp call per stage) give exactly the run of
    separate rhs and jvp calls: on the PIP with contact, whose located steps take the
    tangent trial after the state's (the steps are sensitive to rounding: a relative 1e-15
    change of phi0 moves their number by about 1 %)."""
    import types

    pip = pytest.importorskip("pipsym.pip")
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    k = load("pip_viv")
    m = k.module
    n = k.n_states
    rng = np.random.default_rng(5)
    dy, f, out, ref = np.empty(n), np.empty(n), np.empty((n, 4)), np.empty((n, 4))
    for _ in range(40):
        y, Z = rng.uniform(-1.5, 1.5, n), rng.normal(size=(n, 4))
        p = rng.uniform(0.05, 1.5, len(k.param_names))
        tr = m.rhs_jvp(0.7, y, p, Z, dy, out)
        m.rhs(0.7, y, p, f)
        assert np.array_equal(dy, f) and tr == m.jvp(0.7, y, p, Z, ref)
        assert np.array_equal(out, ref)
    fam = family_of(k)
    p = fam.build_params(k, pip.paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04))
    y0 = fam.default_state(k, p)
    apart = types.SimpleNamespace(**{a: v for a, v in vars(m).items()
                                     if a not in ("rhs_jvp", "HAS_RHS_JVP")})
    runs = [tangent(mod, y0, p, (0.0, 5.0), method="dopri5", renorm_dt=0.5)
            for mod in (m, apart)]
    assert m.HAS_RHS_JVP and runs[0].n_events > 5
    assert runs[0].n_steps == runs[1].n_steps and runs[0].n_rhs == runs[1].n_rhs
    assert np.array_equal(runs[0].log_sum, runs[1].log_sum)
    assert np.array_equal(runs[0].phi, runs[1].phi)


def test_trace_identity_in_the_stick_band():
    """Fig. 10's case (drive 3.64 Omega_ld, backward whirl in the stick band most of the time):
    the stiff stick mode (rate ~ -2000) is resolved only with the tangent vectors in the error
    control, and its exponent only with the extra QR at a large orthogonality defect. With both
    the identity holds to 1e-6; with the state's error control only it misses (~2e-3)."""
    pip = pytest.importorskip("pipsym.pip")
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    k = load("pip_viv")
    fam = family_of(k)
    p = fam.build_params(k, pip.paper_groups("pip_viv", Ur=6, mu0=0.2, drive=3.64))
    kw = dict(method="dopri5", rtol=1e-8, atol=1e-10)
    y = integrate(k.module, fam.default_state(k, p), p, (0.0, 40.0), max_samples=0,
                  outputs=False, **kw).y_final
    slip = list(k.module.EVENT_NAMES).index("slip")
    gaps = {}
    for control in (True, False):
        r = tangent(k.module, y, p, (40.0, 42.0), renorm_dt=0.05, error_control=control, **kw)
        assert r.status == 0 and r.n_grazing == 0
        assert r.event_min[slip] < 0.0 < r.event_max[slip] and r.n_events >= 1  # sticks, slips
        assert r.exponents[-1] < -500.0  # the stick mode
        identity = r.trace_integral + r.log_det_saltation
        gaps[control] = abs(r.log_sum.sum() - identity) / abs(identity)
    assert gaps[True] < 1e-6, gaps
    assert gaps[False] > 1e-5, gaps


def test_step_budget_stops_with_a_message_naming_it():
    from pipsym.dynamics.lyapunov import lyapunov

    r = tangent(bouncer, [0.3, 1.0], BOUNCER_P, (0.0, 10.0), renorm_dt=1.0, max_steps=50)
    assert r.status == -1 and r.n_steps == 50
    assert "max_steps = 50" in r.message and "step budget" in r.message
    with pytest.raises(RuntimeError, match="max_steps = 50"):
        lyapunov(bouncer, BOUNCER_P, [0.3, 1.0], t_end=10.0, method="dopri5", max_steps=50)


def test_harmonic_transition_matrix_is_the_rotation():
    w, T = 2.0, 1.3
    fm = tangent(harmonic, [1.0, 0.0], [w], (0.0, T), rtol=1e-12, atol=1e-14, events=False,
                 saltation=False)
    c, s = math.cos(w * T), math.sin(w * T)
    assert np.abs(fm.phi - np.array([[c, s / w], [-w * s, c]])).max() < 1e-9


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="n_vectors"):
        tangent(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0), n_vectors=3)
    with pytest.raises(ValueError, match="phi0"):
        tangent(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0), phi0=np.eye(3))
    with pytest.raises(ValueError, match="renorm_dt"):
        tangent(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0), renorm_dt=-1.0)
    with pytest.raises(ValueError, match="events_jac"):
        tangent(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0))  # harmonic has no events_jac
    from pipsym.integrate import METHODS
    from pipsym.integrate.methods import RosenbrockMethod

    implicit = [name for name, m in METHODS.items() if isinstance(m, RosenbrockMethod)]
    assert implicit
    for name in implicit:  # e.g. rodas4: its step is not an explicit RK stage loop
        with pytest.raises(ValueError, match="explicit"):
            tangent(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, 1.0), method=name)
