"""Periodic orbits by shooting and their Floquet multipliers (issue 11), on toy kernels.

References are independent of the shooting code: closed-form solutions (forced linear
oscillator), Liouville's formula prod(mu) = exp(int_0^T tr J dt) and the literature period of
van der Pol at mu = 1, finite differences of the period map computed with the adaptive
integrator directly, and forward integrations from perturbed orbits.
"""

import math

import numpy as np
import pytest

from pipsym.dynamics import ShootingError, floquet, flow_map, shoot
from pipsym.dynamics.flow import has_variational
from pipsym.integrate import integrate
from pipsym.kernels import load
from pipsym.validation import ParameterError

try:
    from toy_kernels import (
        coulomb_forced,
        duffing,
        forced_impact,
        forced_linear,
        harmonic,
        van_der_pol,
    )
except ImportError:  # run from the repository root
    from tests.toy_kernels import (
        coulomb_forced,
        duffing,
        forced_impact,
        forced_linear,
        harmonic,
        van_der_pol,
    )

VDP_PERIOD_MU1 = 6.663286859323130  # van der Pol limit cycle, mu = 1 (literature, e.g. Hairer)
DUFFING = {"c": 0.05, "k": 1.0, "alpha": 0.1, "F": 0.1}


def test_forced_linear_orbit_and_multipliers_are_analytic():
    w, z, F, W = 1.3, 0.04, 0.7, 0.9
    T = 2 * math.pi / W
    H = F / (w * w - W * W + 2j * z * w * W)  # x = Re(H e^{i W t})
    lam = np.roots([1.0, 2 * z * w, w * w])
    exact_mu = np.sort_complex(np.exp(lam * T))
    for m in (1, 3):
        orb = shoot(forced_linear, [0.0, 0.0], {"omega": w, "zeta": z, "F": F, "Omega": W},
                    segments=m)
        np.testing.assert_allclose(orb.y0, [H.real, (1j * W * H).real], rtol=0, atol=1e-9)
        np.testing.assert_allclose(np.sort_complex(orb.multipliers), exact_mu, atol=1e-9)
        assert orb.period == pytest.approx(T, rel=1e-15)
        assert orb.stable and orb.floquet.trivial is None


def test_van_der_pol_period_trivial_multiplier_and_liouville():
    orb = shoot(van_der_pol, [2.0, 0.0], {"mu": 1.0}, period=6.5)
    assert orb.autonomous
    assert orb.period == pytest.approx(VDP_PERIOD_MU1, abs=1e-8)
    assert orb.floquet.trivial == pytest.approx(1.0, abs=1e-7)
    # Liouville: mu_trivial * mu_2 = exp(int_0^T div f dt), div f = mu (1 - x^2)
    r = orb.trajectory(n_points=4000)
    div = 1.0 - r.y[:, 0] ** 2
    integral = float(np.sum(0.5 * (div[1:] + div[:-1]) * np.diff(r.t)))
    assert r.t[-1] == pytest.approx(orb.period, rel=1e-12)
    mu2 = orb.floquet.nontrivial[0]
    assert abs(mu2.imag) == 0.0
    assert mu2.real == pytest.approx(math.exp(integral), rel=1e-5)
    assert orb.stable


@pytest.mark.parametrize("kernel,params,guess,period", [
    (van_der_pol, {"mu": 1.0}, [2.0, 0.0], 6.6),
    (duffing, {**DUFFING, "Omega": 1.1}, [1.5, 0.0], None),
])
def test_multipliers_do_not_depend_on_the_number_of_segments(kernel, params, guess, period):
    ref = None
    for m in (1, 2, 4, 8, 16):
        orb = shoot(kernel, guess, params, period=period, segments=m)
        mu = np.sort_complex(orb.floquet.nontrivial)
        if ref is None:
            ref = mu
            ref_T = orb.period
        np.testing.assert_allclose(mu, ref, rtol=0, atol=1e-8)
        assert orb.period == pytest.approx(ref_T, abs=1e-8)


def _period_map_fd(kernel, y0, p, t0, T, h=1e-4):
    """Central differences of the period map with the *adaptive* DOPRI5 (tight tolerance)."""
    n = len(y0)
    phi = np.empty((n, n))
    for j in range(n):
        ends = []
        for s in (1.0, -1.0):
            y = np.array(y0, dtype=float)
            y[j] += s * h
            r = integrate(kernel, y, p, (t0, t0 + T), method="dopri5", rtol=1e-13,
                          atol=1e-15, max_samples=0, outputs=False)
            ends.append(r.y_final)
        phi[:, j] = (ends[0] - ends[1]) / (2 * h)
    return phi


def test_monodromy_equals_finite_differences_of_the_period_map_with_contact():
    p = {"zeta": 0.05, "g": 1.0, "k": 20.0, "c": 1.0, "F": 0.5, "Omega": 0.9}
    orb = shoot(forced_impact, [1.0, 0.0], p, segments=4)
    assert orb.n_events >= 2  # the orbit enters and leaves the wall
    assert orb.event_max[0] > 0.05 and orb.event_min[0] < 0
    fd = _period_map_fd(forced_impact, orb.y0, orb.p, 0.0, orb.period)
    np.testing.assert_allclose(orb.monodromy, fd, rtol=0, atol=2e-6)
    # the finite-difference flow (frozen grid) gives the same multipliers
    orb_fd = shoot(forced_impact, orb.segments, p, segments=4, tangent="fd")
    np.testing.assert_allclose(np.sort_complex(orb_fd.multipliers),
                               np.sort_complex(orb.multipliers), atol=1e-6)
    # the damping force jumps at the wall: without the saltation matrices the transition
    # matrix is wrong
    if has_variational():
        bare = flow_map(forced_impact, orb.y0, orb.p, 0.0, orb.period, tangent="variational",
                        saltation=False)
        assert np.max(np.abs(bare.phi - fd)) > 1e-2


def test_monodromy_through_velocity_switches_equals_finite_differences():
    """Coulomb friction jumps by 2 mu at v = 0 (a velocity switch, det S != 1). The
    variational monodromy of the orbit and the finite-difference flow map both equal the
    adaptive differences of the period map. (A finite-difference flow on a frozen fixed step
    grid was off by O(1) here: a stage of a fixed step crossing v = 0 unseen; flow.py notes.)"""
    p = {"zeta": 0.05, "mu": 0.1, "F": 1.0, "Omega": 0.8}
    orb = shoot(coulomb_forced, [2.0, 0.0], p, segments=2, rtol=1e-12, atol=1e-14)
    assert orb.n_events == 2 and orb.stable
    fd = _period_map_fd(coulomb_forced, orb.y0, orb.p, 0.0, orb.period)
    np.testing.assert_allclose(orb.monodromy, fd, rtol=0, atol=1e-6)
    # the saltation matters: its determinant is not 1 (Liouville without it: exp(-2 zeta T))
    assert abs(np.linalg.det(fd) / math.exp(-0.1 * orb.period) - 1) > 0.1
    for t0 in (0.0, 0.37 * orb.period):  # from a state on the orbit, and a switch mid-way
        y = orb.y0 if t0 == 0 else orb.trajectory(n_points=100).y[37]
        via_fd = flow_map(coulomb_forced, y, orb.p, t0, orb.period, tangent="fd")
        ref = _period_map_fd(coulomb_forced, y, orb.p, t0, orb.period)
        np.testing.assert_allclose(via_fd.phi, ref, rtol=0, atol=1e-6)


def test_smooth_forced_orbit_monodromy_equals_finite_differences():
    orb = shoot(duffing, [1.5, 0.0], {**DUFFING, "Omega": 1.1}, segments=2)
    fd = _period_map_fd(duffing, orb.y0, orb.p, 0.0, orb.period)
    np.testing.assert_allclose(orb.monodromy, fd, rtol=0, atol=1e-6)
    # Liouville for the forced Duffing: det M = exp(-c T)
    assert np.linalg.det(orb.monodromy) == pytest.approx(math.exp(-0.05 * orb.period),
                                                         rel=1e-8)


def _hb_amplitudes(W, c=0.05, k=1.0, alpha=0.1, F=0.1):
    """One-term harmonic balance: a^2 ((k - W^2 + 3/4 alpha a^2)^2 + (c W)^2) = F^2."""
    # cubic in u = a^2: (9/16 alpha^2) u^3 + (3/2 alpha d) u^2 + (d^2 + c^2 W^2) u - F^2 = 0
    d = k - W * W
    u = np.roots([9 / 16 * alpha**2, 1.5 * alpha * d, d * d + (c * W) ** 2, -F * F])
    return np.sort(np.sqrt(u[np.abs(u.imag) < 1e-12].real))


def _hb_state(a, W, c=0.05, k=1.0, alpha=0.1):
    """x = a cos(W t - phi) at t = 0, tan phi = c W / (k - W^2 + 3/4 alpha a^2)."""
    phi = math.atan2(c * W, k - W * W + 0.75 * alpha * a * a)
    return [a * math.cos(phi), a * W * math.sin(phi)]


def _distance_after(orb, dy, n_periods):
    r = integrate(orb.kernel.module, orb.y0 + dy, orb.p, (0.0, n_periods * orb.period),
                  method="dopri5", rtol=1e-12, atol=1e-14, max_samples=0, outputs=False)
    return float(np.linalg.norm(r.y_final - orb.y0))


def test_stable_orbit_attracts_and_unstable_orbit_repels_at_the_multiplier_rate():
    # Omega = 1.1 lies between the two folds of the Duffing response: three orbits
    params = {**DUFFING, "Omega": 1.1}
    # (tolerances as tight as the forward runs below, so the orbits close to ~1e-14)
    lower, middle, upper = (shoot(duffing, _hb_state(a, 1.1), params, rtol=1e-12, atol=1e-14)
                            for a in _hb_amplitudes(1.1))
    assert lower.stable
    assert upper.stable and not middle.stable
    assert np.linalg.norm(upper.y0 - middle.y0) > 0.1
    # stable: a perturbation of 1e-4 decays at least like |mu_max|^k
    d0 = 1e-4
    d = _distance_after(upper, np.array([d0, 0.0]), 40)
    assert d < 3 * d0 * upper.floquet.max_modulus ** 40
    # unstable: along the unstable Floquet vector it grows like |mu_max|^k
    mu, vec = np.linalg.eig(middle.monodromy)
    i = int(np.argmax(np.abs(mu)))
    v = np.real(vec[:, i]) / np.linalg.norm(np.real(vec[:, i]))
    k = 20
    eps = 1e-7
    growth = _distance_after(middle, eps * v, k) / eps
    assert abs(mu[i]) > 1.1 and growth > 10
    assert growth == pytest.approx(abs(mu[i]) ** k, rel=1e-3)


def test_floquet_identifies_the_trivial_multiplier_by_its_eigenvector():
    # a monodromy with a second multiplier 1 - 1e-5 close to the trivial one
    f0 = np.array([0.0, 1.0])
    M = np.array([[1.0 - 1e-5, 0.0], [0.0, 1.0]])
    fl = floquet(M, autonomous=True, f0=f0)
    assert fl.trivial == pytest.approx(1.0)
    assert fl.nontrivial[0] == pytest.approx(1.0 - 1e-5)
    assert fl.stable
    fl = floquet(np.diag([1.0, -1.2]), autonomous=True, f0=np.array([1.0, 0.0]))
    assert not fl.stable and fl.n_unstable == 1
    with pytest.raises(ValueError, match="square"):
        floquet(np.ones((2, 3)))


def test_bad_input_gets_clear_errors():
    with pytest.raises(ValueError, match="period guess"):
        shoot(van_der_pol, [2.0, 0.0], {"mu": 1.0})
    with pytest.raises(ValueError, match="segments"):
        shoot(duffing, [1.0, 0.0], {**DUFFING, "Omega": 1.1}, segments=0)
    with pytest.raises(ParameterError, match="unknown parameter.*omega"):
        shoot(duffing, [1.0, 0.0], {"omega": 1.0})
    with pytest.raises(ParameterError, match="Omega = -1 is out of range"):
        shoot(duffing, [1.0, 0.0], {**DUFFING, "Omega": -1.0})
    # a drive angle inconsistent with t0 (the state after 3 drive periods passed with t0 = 0)
    import pipsym
    from pipsym.plugins import family_of

    k = load("pip_dry")
    p = family_of(k).build_params(k, pipsym.paper_groups("pip_dry", Ur=0.0, drive=0.3))
    y = family_of(k).default_state(k, p)
    y[k.state_names.index("psi")] = 6 * math.pi + 0.25
    with pytest.raises(ValueError, match=r"psi = 19.0996 at t0 = 0 .* expected psi = 0.25 "
                                         r"\(psi less 3 turns\), or t0 = 50"):
        shoot(k, y, p)
    with pytest.raises(ShootingError, match="no METADATA\\['drive'\\]"):
        shoot(load(harmonic), [1.0, 0.0], [1.0], autonomous=False)
    with pytest.raises(ShootingError, match="Newton did not converge|segment"):
        shoot(van_der_pol, [2.0, 0.0], {"mu": 1.0}, period=2.0, max_iter=3)


def test_pip_dry_off_contact_whirl_multipliers_match_fd_monodromy_of_a_long_run():
    from pipsym.dynamics import find_orbit

    params = {"Ur": 0.0, "mu0": 0.02, "drive": 0.3}
    # (rtol 1e-12: the variational run controls the error of the state only; the riser is at
    # rest off contact, so its tangent block is integrated with the drill string's steps)
    orb = find_orbit("pip_dry", params, builder="paper", transient=20, segments=2, rtol=1e-12,
                     atol=1e-14)
    k = orb.kernel
    ipsi = k.state_names.index("psi")
    assert orb.shift[ipsi] == pytest.approx(2 * math.pi) and np.sum(orb.shift != 0) == 1
    assert orb.event_max[k.event_names.index("Delta")] < -0.01  # off contact: Gamma < R_0
    assert orb.n_events == 0 and orb.stable
    # independent: a long forward run from the family's default state settles on the orbit;
    # central differences of its period map give the monodromy
    from pipsym.plugins import family_of

    y = family_of(k).default_state(k, orb.p)
    n = 300
    r = integrate(k.module, y, orb.p, (0.0, n * orb.period), method="dopri5", rtol=1e-11,
                  atol=1e-13, max_samples=0, outputs=False)
    y_end = r.y_final.copy()
    y_end[ipsi] -= n * 2 * math.pi
    np.testing.assert_allclose(y_end, orb.y0, atol=1e-7)
    fd = _period_map_fd(k.module, y_end, orb.p, 0.0, orb.period, h=1e-5)
    np.testing.assert_allclose(orb.monodromy, fd, atol=1e-6)
    # (the multipliers come in nearly double pairs: the rotor is almost axisymmetric, so
    # they are sensitive to perturbations of the matrix like its square root)
    mu_fd = np.sort_complex(np.linalg.eigvals(fd))
    np.testing.assert_allclose(np.sort_complex(orb.multipliers), mu_fd, atol=1e-4)
    assert orb.floquet.max_modulus == pytest.approx(np.max(np.abs(mu_fd)), abs=1e-4)
