"""Declaring a model: a file written here goes through derive, kernel, integrate, simulate and a
sweep; bad model
files get errors naming the symbol or field; sympy.physics.mechanics systems are accepted."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from pipsym.derive import Model, ModelError, derive_model

import pipsym
from pipsym import sweep as S
from pipsym.integrate import integrate
from pipsym.kernels import load

OSCILLATOR = '''
    """A damped oscillator m X'' + c X' + k X = 0, scaled by X0 and omega_n = sqrt(k/m)."""
    import sympy as sp
    from pipsym.derive import Model, Param

    m, k, c, X0, w_n = sp.symbols("m k c X_0 omega_n", positive=True)
    model = Model("oscillator", description="Damped oscillator, tau = omega_n t.")
    X, dX = model.coordinate("X", length=X0, kernel_name="x")
    zeta, w_f = model.parameters(zeta=Param(0.1, (0.0, 1.0)), w_f=Param(2.0, (0.0, None)))
    model.T = m * dX**2 / 2
    model.U = k * X**2 / 2
    model.D = c * dX**2 / 2
    model.event("half_period", sp.sin(w_f * w_n * model.t) > 0)  # depends on time only
    model.output("energy", (m * dX**2 + k * X**2) / 2, scale=k * X0**2)
    model.scale(rate=w_n, references=(m, X0, w_n),
                replace={k: m * w_n**2, c: 2 * zeta * m * w_n})
    model.default_state = {"x": 1.0}
'''


def test_a_model_file_written_here_derives_loads_and_integrates(tmp_path):
    """The CLI derives the file; the kernel's solution is the analytic damped oscillation."""
    src = tmp_path / "oscillator.py"
    src.write_text(textwrap.dedent(OSCILLATOR))
    out = tmp_path / "kernels"
    subprocess.run([sys.executable, "-m", "pipsym.derive", "--model", str(src), "--out",
                    str(out)], check=True, capture_output=True)
    k = load(out / "oscillator.py")
    assert k.state_names == ("x", "dx") and k.param_names == ("zeta", "w_f")
    assert load(str(out / "oscillator.py")) is k  # an unchanged file is executed once
    assert k.param_ranges == {"zeta": (0.0, 1.0), "w_f": (0.0, np.inf)}
    np.testing.assert_array_equal(k.default_state, [1.0, 0.0])
    assert k.drive is None and k.family is None and "tau = omega_n" in k.description
    z = 0.1
    run = integrate(k, k.default_state, [z, 2.0], (0.0, 10.0), method="dopri5", rtol=1e-10,
                    atol=1e-12, dt_out=0.5)
    exact = [_decay(z, t) for t in run.t]
    np.testing.assert_allclose(run.y[:, 0], exact, atol=1e-8)
    # the time-dependent event: its time derivative is emitted (events_dt) and located
    t = 0.3
    assert k.eval_events_dt(t, [1.0, 0.0], [z, 2.0])[0] == pytest.approx(2.0 * np.cos(2.0 * t))
    assert run.n_located == 6  # sin(2 tau) changes sign at tau = k pi / 2, k = 1..6
    # the runtime: simulate from the declared defaults, and a small grid sweep over zeta
    r = pipsym.simulate(k, {"zeta": 0.2}, t_end=10.0, method="dopri5", rtol=1e-10, atol=1e-12)
    assert r.params == {"zeta": 0.2, "w_f": 2.0}
    assert r.y[0, -1] == pytest.approx(_decay(0.2, 10.0), abs=1e-8)
    run = S.RunConfig(transient=5.0, window=5.0, first_transient=5.0, method="dopri5",
                      max_poincare=0, spectra=(), options={"rtol": 1e-10, "atol": 1e-12})
    ds = S.run_sweep(S.grid(k, {"zeta": [0.1, 0.3]}, start="default", run=run), n_workers=1,
                     progress=False)
    x_end = ds["y_final"].sel(state="x").values.ravel()
    np.testing.assert_allclose(x_end, [_decay(0.1, 10.0), _decay(0.3, 10.0)], atol=1e-8)
    # a regenerated file is loaded anew (here: its default state edited)
    path = out / "oscillator.py"
    path.write_text(path.read_text().replace("'default_state': [1.0, 0.0]",
                                             "'default_state': [2.0, 0.0]"))
    k2 = load(path)
    assert k2 is not k and k2.default_state[0] == 2.0 and k.default_state[0] == 1.0


def _decay(z: float, t: float) -> float:
    """x(t) of x'' + 2 z x' + x = 0 from x = 1, x' = 0."""
    wd = np.sqrt(1 - z**2)
    return float(np.exp(-z * t) * (np.cos(wd * t) + z / wd * np.sin(wd * t)))


def _model(**broken):
    """A small valid model, with one field broken."""
    m = Model("toy")
    x, dx = m.coordinate("x")
    (k,) = m.parameters(k=1.0)
    m.T = broken.get("T", dx**2 / 2)
    m.U = broken.get("U", k * x**2 / 2)
    if "event" in broken:
        m.event("bad", broken["event"])
    return m


def test_clear_errors_name_the_symbol_or_field(tmp_path):
    x, dx, y, dy = sp.symbols("x dx y dy", real=True)
    m = Model("two")
    m.coordinates("x y")
    m.T = dx**2 / 2  # y is missing from T
    with pytest.raises(ModelError, match="coordinate y is missing from T"):
        m.build()
    with pytest.raises(ModelError, match="T must be a scalar expression.*Matrix"):
        _model(T=sp.Matrix([dx**2, dx])).build()
    with pytest.raises(ModelError, match="unknown parameter g in U"):
        _model(U=sp.Symbol("g") * x).build()
    with pytest.raises(ModelError, match="event 'bad' must be a relational.*got x"):
        _model(event=x)
    # a dimensional constant whose replacement leaves a reference scale behind
    m = _model()
    s, w, kk = sp.symbols("s w kk", positive=True)
    m.U = kk * x**2 / 2
    m.scale(rate=w, replace={kk: s * w**2}, references=(s, w))
    with pytest.raises(ModelError, match="Kt.* leftover symbols s$"):
        derive_model(m, tmp_path)
    # metadata naming an unknown parameter, a default outside its declared range
    import dataclasses

    definition = _model().build()
    with pytest.raises(ModelError, match="default_params names unknown parameters g"):
        dataclasses.replace(definition, default_params={"g": 1.0})
    with pytest.raises(ModelError, match="default k=-1.0 is outside its range"):
        dataclasses.replace(definition, default_params={"k": -1.0}, param_ranges={"k": (0, None)})
    with pytest.raises(ModelError, match="drive frequency 'w' is not a parameter"):
        dataclasses.replace(definition, drive={"frequency": "w", "angle_states": []})


def test_lagranges_method_pendulum(tmp_path):
    """A pendulum from sympy.physics.mechanics' LagrangesMethod: theta'' = -(g/l) sin(theta)."""
    from sympy.physics import mechanics as me

    th = me.dynamicsymbols("theta")
    g, l_, mass = sp.symbols("g l m", positive=True)
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [th, N.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", -l_ * A.y)
    P.v2pt_theory(O, N, A)
    bob = me.Particle("bob", P, mass)
    bob.potential_energy = mass * g * l_ * (1 - sp.cos(th))
    lm = me.LagrangesMethod(me.Lagrangian(N, bob), [th])
    model = Model("pendulum")
    model.parameters(g, l_)
    model.mechanics(lm)
    with pytest.raises(ModelError, match="unknown parameter m in mass matrix"):
        model.build()
    model.scale(rate=1, replace={}, references=(mass,), time="t")  # m cancels
    k = load(derive_model(model, tmp_path))
    assert k.state_names == ("theta", "dtheta")
    y = np.array([0.7, 0.2])
    np.testing.assert_allclose(k.eval_rhs(0.0, y, [9.81, 2.0]),
                               [0.2, -9.81 / 2.0 * np.sin(0.7)], rtol=1e-13)


def test_kanes_method_spring_mass(tmp_path):
    """A damped spring-mass from KanesMethod: q' = u, u' = -(k q + c u) / m."""
    from sympy.physics import mechanics as me

    q, u = me.dynamicsymbols("q u")
    m, c, k = sp.symbols("m c k", positive=True)
    N = me.ReferenceFrame("N")
    P = me.Point("P")
    P.set_vel(N, u * N.x)
    kane = me.KanesMethod(N, q_ind=[q], u_ind=[u], kd_eqs=[q.diff() - u])
    kane.kanes_equations([me.Particle("p", P, m)], [(P, (-k * q - c * u) * N.x)])
    model = Model("spring_mass")
    model.parameters(m, c, k)
    model.mechanics(kane)
    kern = load(derive_model(model, tmp_path))
    assert kern.state_names == ("q", "u")
    np.testing.assert_allclose(kern.eval_rhs(0.0, [0.5, -0.3], [2.0, 0.4, 3.0]),
                               [-0.3, -(3.0 * 0.5 + 0.4 * -0.3) / 2.0], rtol=1e-13)


def test_reserved_names_do_not_shadow_the_kernel_arguments(tmp_path):
    """States called y or p (the kernel's own argument names) are renamed in the code only."""
    m = Model("names")
    (y,) = m.states("y")
    (p,) = m.states("p")
    (c0,) = m.parameters("c0")
    m.ode(y, -c0 * p)
    m.ode(p, c0 * y)
    k = load(derive_model(m, tmp_path))
    assert k.state_names == ("y", "p") and k.param_names == ("c0",)
    np.testing.assert_allclose(k.eval_rhs(0.0, [2.0, 3.0], [0.5]), [-1.5, 1.0])


def test_second_order_state_by_its_rate_and_a_bad_file_on_the_command_line(tmp_path, capsys):
    """An auxiliary second-order state given as q'' = rate; a model file with an error makes
    ``pipsym derive --model`` exit 2 with one line naming the problem."""
    from pipsym.cli import main

    m = Model("aux_rate")
    q, dq, _ = m.state("q", order=2)
    (w,) = m.parameters(w=2.0)
    m.ode(q, -(w**2) * q - dq / 10)
    k = load(derive_model(m, tmp_path))
    assert k.state_names == ("q", "dq")
    np.testing.assert_allclose(k.eval_rhs(0.0, [0.5, 1.0], [2.0]), [1.0, -2.0 - 0.1])
    bad = tmp_path / "bad.py"
    bad.write_text("from pipsym.derive import Model\nmodel = Model('bad')\n"
                   "x, dx = model.coordinate('x')\nmodel.U = x**2\n")
    assert main(["derive", "--model", str(bad), "--out", str(tmp_path / "k")]) == 2
    assert "coordinate x is missing from T" in capsys.readouterr().err


def test_plain_python_errors_in_a_model_file_are_model_errors(tmp_path):
    """A typo in the user's own Python (NameError, SyntaxError, an exception in build()) comes
    back as a ModelError naming the file and the line, never as a bare traceback."""
    from pipsym.derive.modelfile import load_model

    cases = {
        "name.py": ("import sympy\nx = undefined_name\n", "line 2: NameError"),
        "syntax.py": ("def f(:\n", "line 1: SyntaxError"),
        "build.py": ("def build():\n    return 1 / 0\n", "line 2: ZeroDivisionError"),
    }
    for fname, (text, message) in cases.items():
        path = tmp_path / fname
        path.write_text(text)
        with pytest.raises(ModelError, match=message):
            load_model(path)


def test_events_that_switch_the_vector_field_are_told_from_sections(tmp_path):
    """EVENT_SWITCHES: a Piecewise condition and the argument of a sign switch the vector
    field; a declared event nothing depends on is a Poincare section, which
    ``pipsym.lyapunov`` then leaves alone (its exponents equal, within the finite-time
    scatter of a chaotic orbit, those of a run that evaluates the section)."""
    m = Model("switches")
    x, v = m.states("x v")
    (c,) = m.parameters("c")
    m.ode(x, v)
    m.ode(v, -x - sp.Piecewise((c, x < 0), (2 * c, True)) * v - 0.1 * sp.sign(v))
    m.event("kink", 2 * x > 0)  # the Piecewise's surface, scaled
    m.event("friction", v > 0)  # the sign's argument
    m.event("section", x - v > 1)  # nothing depends on it
    k = load(derive_model(m, tmp_path))
    assert dict(zip(k.event_names, k.event_switches, strict=True)) == {
        "kink": True, "friction": True, "section": False}
    lorenz = load(str(Path(__file__).resolve().parents[1] / "examples" / "generated"
                      / "lorenz.py"))
    assert lorenz.event_switches == (False,)
    kw = dict(t_end=60.0, t_transient=10.0, method="dopri5", rtol=1e-9, atol=1e-11)
    auto = pipsym.lyapunov(lorenz, None, [1.0, 1.0, 20.0], **kw)
    located = pipsym.lyapunov(lorenz, None, [1.0, 1.0, 20.0], events="detect", **kw)
    assert auto.n_events == 0 and auto.options["events"] is False
    np.testing.assert_allclose(auto.exponents, located.exponents, atol=0.05)
