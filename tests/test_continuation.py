"""Pseudo-arclength continuation of periodic orbits (issue 11), on toy kernels.

References: harmonic balance (one term, and with the odd harmonics 1..9 solved with the fold
condition), direct shooting at the same parameter, forward integrations, and the analytic
grazing condition max (x - g) = 0 measured on an independent dense run.
"""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from pipsym.dynamics import flow_map, shoot
from pipsym.dynamics.branches import open_branch, plot_branch
from pipsym.dynamics.continuation import continue_orbit, switch_period_doubling
from pipsym.integrate import integrate
from pipsym.kernels import KernelError

try:
    from toy_kernels import duffing, forced_impact, van_der_pol
except ImportError:  # run from the repository root
    from tests.toy_kernels import duffing, forced_impact, van_der_pol

C, K, ALPHA, F = 0.05, 1.0, 0.1, 0.1


def _hb1_folds():
    """One-term harmonic balance: G(A, u = W^2) = (K + 3/4 ALPHA A^2 - u)^2 + C^2 u - F^2/A^2
    = 0 with dG/dA = 0 (the frequency has an extremum along the response curve)."""
    def eqs(z):
        A, u = z
        d = K + 0.75 * ALPHA * A * A - u
        return [d * d + C * C * u - F * F / A**2, 3.0 * ALPHA * A * d + 2 * F * F / A**3]

    out = []
    for guess in ((1.8, 1.115**2), (0.9, 1.076**2)):
        A, u = fsolve(eqs, guess, xtol=1e-14)
        out.append(math.sqrt(u))
    return sorted(out)


def _hb_residual(coef, W, harmonics=(1, 3, 5, 7, 9), n=128):
    """Galerkin residual of x'' + C x' + K x + ALPHA x^3 = F cos(W t) on odd harmonics."""
    th = 2 * np.pi * np.arange(n) / n
    x = np.zeros(n)
    dx = np.zeros(n)
    ddx = np.zeros(n)
    for i, j in enumerate(harmonics):
        a, b = coef[2 * i], coef[2 * i + 1]
        c, s = np.cos(j * th), np.sin(j * th)
        x += a * c + b * s
        dx += j * (-a * s + b * c)
        ddx += -j * j * (a * c + b * s)
    r = W * W * ddx + C * W * dx + K * x + ALPHA * x**3 - F * np.cos(th)
    out = []
    for j in harmonics:
        out += [2 / n * np.sum(r * np.cos(j * th)), 2 / n * np.sum(r * np.sin(j * th))]
    return np.array(out)


def _hb_fold(W_guess, A_guess):
    """Multi-harmonic balance at a fold: R(coef, W) = 0, dR/dcoef v = 0, l . v = 1 (the
    extended system of a fold, v the null vector)."""
    def jac(coef, W, h=1e-7):
        J = np.empty((coef.size, coef.size))
        for j in range(coef.size):
            e = np.zeros(coef.size)
            e[j] = h
            J[:, j] = (_hb_residual(coef + e, W) - _hb_residual(coef - e, W)) / (2 * h)
        return J

    m = 10
    phi = math.atan2(C * W_guess, K - W_guess**2 + 0.75 * ALPHA * A_guess**2)
    coef0 = np.zeros(m)
    coef0[0], coef0[1] = A_guess * math.cos(phi), A_guess * math.sin(phi)
    _, _, vt = np.linalg.svd(jac(coef0, W_guess))
    l = vt[-1]

    def eqs(z):
        coef, W, v = z[:m], z[m], z[m + 1:]
        return np.concatenate([_hb_residual(coef, W), jac(coef, W) @ v, [l @ v - 1.0]])

    z = fsolve(eqs, np.concatenate([coef0, [W_guess], l]), xtol=1e-13)
    assert np.max(np.abs(eqs(z))) < 1e-8
    return z[m]


@pytest.fixture(scope="module")
def duffing_branch():
    params = {"c": C, "k": K, "alpha": ALPHA, "F": F, "Omega": 0.8}
    orb = shoot(duffing, [0.0, 0.0], params)
    return continue_orbit(orb, "Omega", bounds=(0.8, 1.4), ds=0.05, ds_max=0.2)


def test_duffing_folds_where_harmonic_balance_puts_them(duffing_branch):
    folds = sorted(sp.value for sp in duffing_branch.special if sp.kind == "fold")
    assert len(folds) == 2
    hb1 = _hb1_folds()
    # one-term balance: accurate to the size of the neglected third harmonic (~1e-3 here)
    np.testing.assert_allclose(folds, hb1, rtol=1e-3)
    # with the odd harmonics up to 9 the balance converges: agreement to 1e-7
    hb5 = sorted([_hb_fold(hb1[0], 0.915), _hb_fold(hb1[1], 1.78)])
    np.testing.assert_allclose(folds, hb5, rtol=1e-7)
    # the located folds have a multiplier at +1
    for sp in duffing_branch.special:
        pt = duffing_branch.points[sp.index]
        mu = pt.orbit.floquet.nontrivial
        assert np.min(np.abs(mu - 1.0)) < 1e-4
        assert abs(pt.tangent[-1]) < 1e-5


def test_duffing_stability_changes_exactly_at_the_located_folds(duffing_branch):
    st = duffing_branch.stable
    labels = [pt.label for pt in duffing_branch.points]
    changes = [i for i in range(1, len(st)) if st[i] != st[i - 1]]
    assert len(changes) == 2
    for i in changes:
        assert "fold" in (labels[i], labels[i - 1])
    # the middle (unstable) part lies between the folds, in parameter and in amplitude
    x_max = duffing_branch.to_xarray()["out_max"].sel(output="x").values
    unstable = ~st
    assert np.all(np.diff(duffing_branch.values[unstable]) < 0)  # the branch runs backwards
    fold_amp = sorted(x_max[sp.index] for sp in duffing_branch.special)
    assert np.all((x_max[unstable] > fold_amp[0] - 1e-6) & (x_max[unstable] < fold_amp[1] + 1e-6))
    assert np.all(np.diff(x_max[:changes[0]]) > 0)


def test_branch_dataset_zarr_round_trip_and_plot(duffing_branch, tmp_path):
    ds = duffing_branch.to_xarray()
    path = tmp_path / "duffing.zarr"
    duffing_branch.to_zarr(path)
    back = open_branch(path)
    np.testing.assert_array_equal(back["Omega"].values, ds["Omega"].values)
    np.testing.assert_array_equal(back["stable"].values, ds["stable"].values)
    np.testing.assert_array_equal(back["multiplier_re"].values, ds["multiplier_re"].values)
    assert list(back["special_kind"].values) == ["fold", "fold"]
    assert back.attrs["param"] == "Omega" and back.attrs["p_alpha"] == ALPHA
    # multipliers and the stable flag agree
    mod = np.hypot(ds["multiplier_re"], ds["multiplier_im"]).max("multiplier").values
    np.testing.assert_array_equal(mod < 1, ds["stable"].values)
    import matplotlib

    matplotlib.use("Agg")
    ax = plot_branch(back, "x_max", sweep=([0.9, 1.0], [0.5, 0.6]))
    styles = {line.get_linestyle() for line in ax.lines}
    assert {"-", "--"} <= styles
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


def test_period_doubling_is_located_and_the_doubled_branch_is_period_two():
    # the double-well Duffing oscillator, forced orbit in the right-hand well
    params = {"c": 0.25, "k": -1.0, "alpha": 1.0, "F": 0.17, "Omega": 1.0}
    orb = shoot(duffing, [0.375, 0.36], params)
    br = continue_orbit(orb, "F", bounds=(0.17, 0.2), ds=0.01, ds_max=0.02)
    pds = [i for i, sp in enumerate(br.special) if sp.kind == "PD"]
    assert len(pds) == 1
    pd = br.points[br.special[pds[0]].index]
    assert np.min(np.abs(pd.orbit.floquet.nontrivial + 1.0)) < 1e-5
    doubled = switch_period_doubling(br, pds[0], ds=0.02, bounds=(0.17, 0.2), max_points=4)
    assert doubled.periods == 2
    assert doubled.points[1].orbit.period == pytest.approx(2 * pd.orbit.period, rel=1e-14)
    # a genuine period-2 orbit: it closes after 2T but not after T (forward integration)
    o2 = doubled.points[-1].orbit
    after = [integrate(duffing, o2.y0, o2.p, (0.0, q * pd.orbit.period), method="dopri5",
                       rtol=1e-11, atol=1e-13, max_samples=0).y_final for q in (1, 2)]
    assert np.linalg.norm(after[1] - o2.y0) < 1e-7
    assert np.linalg.norm(after[0] - o2.y0) > 1e-2
    # it bifurcates from the PD point: its start is the doubled PD orbit up to O(ds)
    assert abs(doubled.points[0].value - pd.value) < 1e-3


def test_autonomous_continuation_matches_direct_shooting():
    orb = shoot(van_der_pol, [2.0, 0.0], {"mu": 1.0}, period=6.6)
    br = continue_orbit(orb, "mu", bounds=(1.0, 1.5), ds=0.1, ds_max=0.2, max_points=5)
    for pt in br.points[1:]:
        direct = shoot(van_der_pol, pt.orbit.y0, {"mu": pt.value}, period=pt.orbit.period)
        assert pt.orbit.period == pytest.approx(direct.period, abs=1e-8)
        assert pt.orbit.floquet.trivial == pytest.approx(1.0, abs=1e-6)
    assert br.values[-1] > br.values[0]
    assert np.all(np.diff([pt.orbit.period for pt in br.points]) > 0)  # T grows with mu


def test_grazing_is_located_and_the_branch_continues_with_contact_phases():
    p = {"zeta": 0.05, "g": 1.0, "k": 20.0, "c": 0.2, "F": 0.6, "Omega": 0.5}
    orb = shoot(forced_impact, [0.0, 0.0], p, segments=2)
    br = continue_orbit(orb, "Omega", bounds=(0.5, 0.75), ds=0.05, ds_max=0.05)
    graze = [sp for sp in br.special if sp.kind == "grazing"]
    assert len(graze) == 1 and not graze[0].detail.startswith("not located")
    pt = br.points[graze[0].index]
    assert abs(pt.orbit.event_max[0]) < 1e-6
    # independent: a dense run of the located orbit just touches x = g
    r = integrate(forced_impact, pt.orbit.y0, pt.orbit.p, (0.0, pt.orbit.period),
                  method="dopri5", rtol=1e-12, atol=1e-14, dt_out=pt.orbit.period / 20000)
    assert abs(np.max(r.y[:, 0]) - 1.0) < 1e-6
    before = [q for q in br.points if q.value < pt.value]
    assert all(q.orbit.event_max[0] < 0 and q.orbit.n_events == 0 for q in before)
    # through the grazing: the orbits beyond enter the wall and leave it once per period
    after = [q for q in br.points if q.value > pt.value]
    assert br.values[-1] > 0.75 and len(after) >= 3
    assert all(q.orbit.event_max[0] > 0 and q.orbit.n_events == 2 for q in after)
    assert np.all(np.diff([q.orbit.event_max[0] for q in after]) > 0)  # deeper and deeper
    for q in (after[0], after[-1]):
        o = q.orbit
        # the orbit closes under an independent forward run
        end = integrate(forced_impact, o.y0, o.p, (0.0, o.period), method="dopri5",
                        rtol=1e-12, atol=1e-14, max_samples=0).y_final
        assert np.max(np.abs(end - o.y0)) < 1e-8
        # its monodromy (saltation at both wall crossings) = differences of the period map
        # (the variational run at the branch's rtol 1e-10 controls the state's error only)
        fd = flow_map(forced_impact, o.y0, o.p, 0.0, o.period, tangent="fd").phi
        np.testing.assert_allclose(o.monodromy, fd, rtol=0, atol=1e-5 * np.max(np.abs(fd)))


def test_bad_continuation_input_names_the_problem(duffing_branch):
    orb = duffing_branch.points[0].orbit
    with pytest.raises(KernelError, match="unknown continuation parameter 'Omega_0'"):
        continue_orbit(orb, "Omega_0")
    with pytest.raises(ValueError, match="direction"):
        continue_orbit(orb, "Omega", direction=0)
    with pytest.raises(ValueError, match="ds_min <= ds <= ds_max"):
        continue_orbit(orb, "Omega", ds=1.0, ds_max=0.1)
    with pytest.raises(ValueError, match="not a located smooth period doubling"):
        switch_period_doubling(duffing_branch, 0)


def test_pipsym_continue_command_writes_the_branch(tmp_path, capsys):
    import shutil
    from pathlib import Path

    from pipsym.cli import main

    src = Path(duffing.__file__)
    model = tmp_path / "duffing_cli.py"
    shutil.copy(src, model)  # a user's kernel file (its own numba cache)
    out = tmp_path / "branch.zarr"
    rc = main(["continue", str(model), "--in", "Omega", "--to", "1.3", "--param", "c=0.05",
               "--param", "F=0.1", "--param", "Omega=0.8", "--ds", "0.05",
               "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert text.count("fold") == 2
    ds = open_branch(out)
    assert ds.attrs["param"] == "Omega" and ds.attrs["p_c"] == 0.05
    assert int(np.sum(~ds["stable"].values)) > 0
