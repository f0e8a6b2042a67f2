"""The declared example models (examples/*.py) and test models (tests/models/*.py).

Each is derived into a temporary folder (the bytes equal the committed kernel), loaded and
simulated with :func:`pipsym.integrate.integrate`, and checked against physics it must obey:
closed-form steady states, harmonic balance, limit-cycle amplitudes, the rolling condition of
the rubbing rotor and, for the Jeffcott rotor, the equations of ``sympy.physics.mechanics``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pipsym
from pipsym import sweep as S
from pipsym.integrate import integrate
from pipsym.kernels import load

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
MODELS = ROOT / "tests" / "models"
ALL = sorted(EXAMPLES.glob("[!_]*.py")) + sorted(MODELS.glob("[!_]*.py"))


def kernel(path: Path):
    return load(path.parent / "generated" / path.name)


def params(kern, /, **over) -> np.ndarray:
    """The declared defaults, overridden by name."""
    values = {**kern.default_params, **over}
    return np.array([values[n] for n in kern.param_names])


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.stem)
def test_derived_in_a_tmp_folder_equals_the_committed_kernel(path, tmp_path):
    from pipsym.derive import derive_model

    out = derive_model(path, tmp_path)
    assert out.read_bytes() == (path.parent / "generated" / path.name).read_bytes()
    k = load(out)
    assert k.name == path.stem and k.family is None
    assert k.metadata["description"] and "PIP" not in out.read_text().split("\n", 1)[0]


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.stem)
def test_event_gradients_match_finite_differences(path):
    k = kernel(path)
    rng = np.random.default_rng(3)
    y, t, h = rng.uniform(-1.5, 1.5, k.n_states), 0.7, 1e-6
    p = params(k) if len(k.default_params) == len(k.param_names) else rng.uniform(
        0.5, 1.5, len(k.param_names))
    fd = np.column_stack([(k.eval_events(t, y + e, p) - k.eval_events(t, y - e, p)) / (2 * h)
                          for e in np.eye(k.n_states) * h]).reshape(k.n_events, k.n_states)
    np.testing.assert_allclose(k.eval_events_jac(t, y, p), fd, rtol=1e-6, atol=1e-8)
    fd_t = (k.eval_events(t + h, y, p) - k.eval_events(t - h, y, p)) / (2 * h)
    np.testing.assert_allclose(k.eval_events_dt(t, y, p), fd_t, rtol=1e-6, atol=1e-8)


# one swept parameter per example: (name, two values)
SWEEPS = {"duffing": ("Omega", [0.6, 0.7]), "jeffcott_rub": ("Omega", [0.4, 0.5]),
          "lorenz": ("rho", [20.0, 28.0]), "rossler": ("c", [4.0, 5.7]),
          "single_riser": ("delta", [2.0, 3.0]), "van_der_pol": ("mu", [0.5, 1.0]),
          "forced_linear": ("Omega", [1.0, 1.5]), "damping_jump": ("F", [0.5, 1.0])}


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.stem)
def test_simulate_and_sweep_every_model(path):
    """pipsym.simulate runs each kernel from its declared defaults, and a two-point
    continuation sweep (the generic family: state carried, drive phase kept) finishes."""
    k = kernel(path)
    r = pipsym.simulate(k, t_end=5.0, method="dopri5", rtol=1e-8, atol=1e-10)
    assert r.success and np.all(np.isfinite(r.y)) and np.all(np.isfinite(r.outputs))
    name, values = SWEEPS[path.stem]
    run = S.RunConfig(transient=5, window=5, method="dopri5", max_poincare=0, spectra=())
    ds = S.run_sweep(S.continuation(k, name, values, directions=("up",), start="default",
                                    run=run), n_workers=1, progress=False)
    assert int(ds["done"].sum()) == 2
    final = ds["y_final"].values.reshape(2, -1)
    assert np.all(np.isfinite(final)) and not np.array_equal(final[0], final[1])


def test_duffing_sweep_follows_harmonic_balance():
    """A continuation sweep of the Duffing example in Omega: each point's amplitude (from the
    sweep's state extrema) matches the harmonic-balance amplitude."""
    k = kernel(EXAMPLES / "duffing.py")
    d, a, b, g = 0.2, 1.0, 0.1, 0.3
    omegas = [0.5, 0.6]
    run = S.RunConfig(transient=150, window=30, first_transient=200, method="dopri5",
                      max_poincare=0, spectra=(), options={"rtol": 1e-9, "atol": 1e-11})
    sweep = S.continuation(k, "Omega", omegas, directions=("up",), start="default", run=run,
                           fixed={"delta": d, "alpha": a, "beta": b, "gamma": g})
    ds = S.run_sweep(sweep, n_workers=1, progress=False)
    stats = ds["y_stats"].sel(state="x")
    amp = (0.5 * (stats.sel(stat="max") - stats.sel(stat="min"))).values.ravel()
    for w, got in zip(omegas, amp, strict=True):
        roots = np.roots([(0.75 * b) ** 2, 0, 1.5 * b * (a - w**2), 0,
                          (a - w**2) ** 2 + (d * w) ** 2, 0, -(g**2)])
        A = roots[(abs(roots.imag) < 1e-12) & (roots.real > 0)].real
        assert abs(got - A[0]) < 0.01 * A[0]


def test_lorenz_and_rossler_rhs_are_the_formulas():
    rng = np.random.default_rng(0)
    lor, ros = kernel(EXAMPLES / "lorenz.py"), kernel(EXAMPLES / "rossler.py")
    for _ in range(3):
        (x, y, z), (s, r, b) = rng.normal(size=3) * 5, rng.uniform(1, 30, 3)
        np.testing.assert_allclose(lor.eval_rhs(0.0, [x, y, z], [s, r, b]),
                                   [s * (y - x), x * (r - z) - y, x * y - b * z], rtol=1e-13)
        np.testing.assert_allclose(ros.eval_rhs(0.0, [x, y, z], [s, r, b]),
                                   [-y - z, x + s * y, r + z * (x - b)], rtol=1e-13)
    # the attractor is bounded and the Poincare plane z = rho - 1 is crossed
    run = integrate(lor, lor.default_state, params(lor), (0.0, 20.0), method="dopri5",
                    rtol=1e-8, atol=1e-10)
    assert run.success and np.abs(run.y_max).max() < 60 and run.n_events > 10
    assert lor.drive is None and lor.event_names == ("section",)


def test_duffing_amplitude_matches_harmonic_balance():
    """Weakly hardening Duffing on its single branch: the steady amplitude A solves
    ((alpha - Omega^2 + 3/4 beta A^2)^2 + (delta Omega)^2) A^2 = gamma^2."""
    k = kernel(EXAMPLES / "duffing.py")
    assert k.drive == {"frequency": "Omega", "angle_states": []}
    d, a, b, g, w = 0.2, 1.0, 0.1, 0.3, 0.6
    p = params(k, delta=d, alpha=a, beta=b, gamma=g, Omega=w)
    period = 2 * np.pi / w
    run = integrate(k, [0.0, 0.0], p, (0.0, 40 * period), method="dopri5", rtol=1e-9,
                    atol=1e-11, t_transient=30 * period)
    amp = 0.5 * (run.y_max[0] - run.y_min[0])
    A = np.roots([(0.75 * b) ** 2, 0, 1.5 * b * (a - w**2), 0, (a - w**2) ** 2 + (d * w) ** 2,
                  0, -(g**2)])
    A = A[(abs(A.imag) < 1e-12) & (A.real > 0)].real
    assert A.size == 1 and abs(amp - A[0]) < 0.01 * A[0]
    # unforced and undamped: the energy output is conserved
    run = integrate(k, [1.0, 0.3], params(k, delta=0.0, gamma=0.0), (0.0, 30.0),
                    method="dopri5", rtol=1e-10, atol=1e-12)
    energy = run.out[:, k.output_names.index("energy")]
    assert np.ptp(energy) < 1e-7 * abs(energy[0])


def test_forced_linear_steady_state_is_closed_form():
    k = kernel(MODELS / "forced_linear.py")
    m, c, kk, F, w = 2.0, 0.3, 5.0, 1.0, 1.2
    p = params(k, m=m, c=c, k=kk, F=F, Omega=w)
    period = 2 * np.pi / w
    run = integrate(k, [0.0, 0.0], p, (0.0, 60 * period), method="dopri5", rtol=1e-10,
                    atol=1e-12, t_transient=50 * period)
    amp = F / np.hypot(kk - m * w**2, c * w)
    assert abs(0.5 * (run.y_max[0] - run.y_min[0]) - amp) < 1e-4 * amp


def test_damping_jump_vector_field_jumps_at_x_zero():
    k = kernel(MODELS / "damping_jump.py")
    p = params(k)
    v = 0.7
    jump = k.eval_rhs(0.0, [1e-12, v], p) - k.eval_rhs(0.0, [-1e-12, v], p)
    assert abs(jump[1] - (-(k.default_params["c_pos"] - k.default_params["c_neg"]) * v)) < 1e-9
    assert k.event_names == ("x_zero",)
    run = integrate(k, [0.5, 0.0], p, (0.0, 30.0), method="dopri5", rtol=1e-9, atol=1e-11)
    assert run.success and run.n_located >= 8  # two located crossings per forcing period


def test_van_der_pol_limit_cycle_amplitude_is_two():
    k = kernel(EXAMPLES / "van_der_pol.py")
    run = integrate(k, [0.5, 0.0], params(k, mu=0.1), (0.0, 400.0), method="dopri5",
                    rtol=1e-9, atol=1e-11, t_transient=300.0)
    # 2 + O(mu^2): the first correction of the amplitude is mu^2 / 32 ... well below 1 %
    assert abs(run.y_max[0] - 2.0) < 0.01


def test_single_riser_wake_limit_cycle_is_about_two():
    """Far from lock-in (structure three times stiffer than the shedding frequency) the wake
    variable settles on its van der Pol cycle of amplitude ~2 and the riser barely moves."""
    k = kernel(EXAMPLES / "single_riser.py")
    q = k.state_names.index("q")
    run = integrate(k, k.default_state, params(k, delta=3.0), (0.0, 600.0), method="dopri5",
                    rtol=1e-8, atol=1e-10, t_transient=400.0)
    assert abs(run.y_max[q] - 2.0) < 0.1 and abs(run.y_min[q] + 2.0) < 0.1
    assert run.y_max[0] < 0.05


def test_jeffcott_forward_whirl_off_contact():
    """Below resonance with a small imbalance the rotor whirls forward, synchronously, at the
    linear amplitude e* Omega^2 / sqrt((1 - Omega^2)^2 + (2 zeta Omega)^2) < 1: no contact."""
    k = kernel(EXAMPLES / "jeffcott_rub.py")
    w, z, e = 0.5, 0.05, 0.1
    p = params(k, Omega=w, zeta=z, e_star=e)
    run = integrate(k, [0.0, 0.0, 0.0, 0.0], p, (0.0, 200.0), method="dopri5", rtol=1e-9,
                    atol=1e-11, t_transient=150.0)
    amp = e * w**2 / np.hypot(1 - w**2, 2 * z * w)
    names = k.output_names
    assert abs(run.out_mean[names.index("Gamma")] - amp) < 1e-4 * amp
    assert abs(run.out_mean[names.index("dchi")] - w) < 1e-4
    assert run.out_max[names.index("f_n")] == 0.0


def test_jeffcott_backward_whirl_rolls_in_contact():
    """Dry whip: started in contact with a backward whirl, the rotor rolls on the stator. Rolling
    means zero slip at the contact point, Gamma chi' + R* Omega = 0: chi' = -R* Omega / Gamma
    (about -R/clearance times the spin speed); the contact force supplies the centripetal
    force: f_n = Gamma (chi'^2 - 1) (in units of k h)."""
    k = kernel(EXAMPLES / "jeffcott_rub.py")
    w, R = 0.5, 10.0
    p = params(k, Omega=w, R_star=R, e_star=0.0, kappa=1000.0)  # a stiff stator
    run = integrate(k, [1.0, 0.0, 0.0, -R * w], p, (0.0, 60.0), method="dopri5", rtol=1e-9,
                    atol=1e-11, t_transient=40.0)
    names = k.output_names
    gamma, dchi = run.out_mean[names.index("Gamma")], run.out_mean[names.index("dchi")]
    assert run.out_min[names.index("f_n")] > 0  # in contact throughout
    assert gamma > 1.0 and abs(dchi + R * w / gamma) < 0.01 * R * w / gamma
    assert abs(dchi + R * w) < 0.05 * R * w  # about -R/clearance times Omega
    f_n = run.out_mean[names.index("f_n")]
    assert abs(f_n - gamma * (dchi**2 - 1)) < 0.02 * f_n


def test_jeffcott_equations_equal_sympy_mechanics():
    """The engine's Lagrange equations of the rubbing Jeffcott rotor equal those of
    sympy.physics.mechanics' LagrangesMethod for the same particle and loads (symbolically)."""
    import runpy

    import sympy as sp
    from sympy.physics import mechanics as me

    ns = runpy.run_path(str(EXAMPLES / "jeffcott_rub.py"))
    model = ns["model"].build()
    system = model.system
    X, Y = system.q
    Xf, Yf = me.dynamicsymbols("X Y")
    t = me.dynamicsymbols._t
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", Xf * N.x + Yf * N.y)
    P.set_vel(N, Xf.diff(t) * N.x + Yf.diff(t) * N.y)
    m, k, c = (next(s for s in system.M.free_symbols | system.K.free_symbols
                    | system.C.free_symbols if s.name == n) for n in ("m", "k", "c"))
    particle = me.Particle("P", P, m)
    particle.potential_energy = k * (Xf**2 + Yf**2) / 2
    to_dyn = {X: Xf, Y: Yf, system.qd[0]: Xf.diff(t), system.qd[1]: Yf.diff(t),
              system.t: t}
    applied = [f.xreplace(to_dyn) for f in (ns["model"]._forces[X], ns["model"]._forces[Y])]
    loads = [(P, (applied[0] - c * Xf.diff(t)) * N.x + (applied[1] - c * Yf.diff(t)) * N.y)]
    lm = me.LagrangesMethod(me.Lagrangian(N, particle), [Xf, Yf], forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    from_dyn = {Xf.diff(t, 2): system.qdd[0], Yf.diff(t, 2): system.qdd[1],
                Xf.diff(t): system.qd[0], Yf.diff(t): system.qd[1]}
    theirs = lm.mass_matrix * sp.Matrix(system.qdd) - lm.forcing
    theirs = theirs.subs(from_dyn).subs({Xf: X, Yf: Y}).xreplace({t: system.t})
    diff = (system.residual() - theirs).applyfunc(lambda e: sp.simplify(sp.piecewise_fold(e)))
    assert diff == sp.zeros(2, 1)
    assert system.M == lm.mass_matrix
