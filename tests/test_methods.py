"""The methods registry's DOP853 (order 8, 7th-order dense output, through located events) and
the event locator's guards: round-off sign changes on a switching surface (the Lorenz rho = 10
fixed point lies on its section z = rho - 1) and the finite default step budget."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pipsym.integrate import integrate
from pipsym.integrate.methods import METHODS, step_budget
from pipsym.kernels import load

try:
    from toy_kernels import blowup, bouncer, harmonic
except ImportError:  # run from the repository root
    from tests.toy_kernels import blowup, bouncer, harmonic

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "generated"


def _orders(errors):
    e = np.asarray(errors, dtype=float)
    return np.log2(e[:-1] / e[1:])


def _fixed(kernel, y0, p, t_end, h, **kw):
    return integrate(kernel, y0, p, (0.0, t_end), method="dop853", adaptive=False, dt=h, **kw)


def test_dop853_is_one_registry_entry():
    m = METHODS["dop853"]
    assert (m.order, m.stages, m.dense_order, m.dense_rows) == (8, 12, 7, 8)
    assert m.error_exponent == pytest.approx(1 / 8)


def test_dop853_order_8_on_smooth_problems():
    """Harmonic oscillator (exact solution) and y' = y^2 (exact 1 / (1 - t), nonlinear)."""
    exact = harmonic.exact(5.0, 1.0, 0.0, 2.0)
    errs = [np.abs(_fixed(harmonic, [1.0, 0.0], [2.0], 5.0, h, events=False).y_final
                   - exact).max() for h in (0.4, 0.2, 0.1)]
    assert np.all(np.abs(_orders(errs) - 8.0) < 0.3), errs
    errs = [abs(_fixed(blowup, [1.0], [], 0.5, h, events=False).y_final[0] - 2.0)
            for h in (0.1, 0.05)]
    assert _orders(errs)[0] > 7.5, errs


def test_dop853_dense_output_order_7():
    """Samples between the steps (dt_out = 0.01 inside steps of 0.4 .. 0.1) from the 7th-order
    extension: the local error O(h^8), so the max sample error falls about 2^8 per halving
    (the cubic Hermite fallback would give 2^4)."""
    errs = []
    for h in (0.4, 0.2, 0.1):
        r = _fixed(harmonic, [1.0, 0.0], [2.0], 5.0, h, events=False, dt_out=0.01,
                   outputs=False)
        exact = np.array([harmonic.exact(t, 1.0, 0.0, 2.0) for t in r.t])
        errs.append(np.abs(r.y - exact).max())
    assert np.all(_orders(errs) > 7.0), errs


def test_dop853_through_located_events():
    """The spring-damper wall (the rhs jumps at contact onset and exit, exact solution): with
    event location fixed-step DOP853 keeps about order 8 in the state and the switch times."""
    P = (0.5, 25.0, 2.0)
    x, v, switches, _ = bouncer.exact(10.0, 0.0, 1.0, *P)
    errs = []
    for h in (0.2, 0.1, 0.05):
        r = _fixed(bouncer, [0.0, 1.0], P, 10.0, h, events=True)
        assert r.status == 0 and len(r.event_t) == len(switches)
        errs.append(max(abs(r.y_final[0] - x), abs(r.y_final[1] - v),
                        np.abs(np.asarray(r.event_t) - switches).max()))
    assert np.all(_orders(errs) > 7.0), errs
    for rtol in (1e-6, 1e-9):
        r = integrate(bouncer, [0.0, 1.0], P, (0.0, 10.0), method="dop853", rtol=rtol,
                      atol=rtol * 1e-2)
        assert abs(r.y_final[0] - x) < 10 * rtol
        assert np.abs(np.asarray(r.event_t) - switches).max() < 10 * rtol


def _lorenz(rho):
    k = load(EXAMPLES / "lorenz.py")
    vals = {**k.default_params, "rho": rho}
    return k, np.array([vals[n] for n in k.param_names])


def test_no_crawl_on_a_switching_surface():
    """Lorenz rho = 10 spirals into C+ = (sqrt(24), sqrt(24), 9), which lies on its section
    event z = rho - 1: crossings ever slower (the state's rounding limits how close a located
    step can get) and at last sign changes at round-off level. The run used to crawl at
    steps of 4e-12 until max_steps; now it reaches t = 100 in a few hundred steps and agrees
    with SciPy's DOP853 to the tolerance."""
    k, p = _lorenz(10.0)
    r = integrate(k, [1.0, 1.0, 1.0], p, (0.0, 100.0), method="dopri5", rtol=1e-8,
                  atol=1e-10, max_samples=0)
    assert r.status == 0 and r.n_steps < 5000 and r.n_located > 20
    s, b = 10.0, 8.0 / 3.0
    ref = solve_ivp(lambda t, u: [s * (u[1] - u[0]), u[0] * (10.0 - u[2]) - u[1],
                                  u[0] * u[1] - b * u[2]],
                    (0.0, 100.0), [1.0, 1.0, 1.0], method="DOP853", rtol=1e-12, atol=1e-14)
    assert np.abs(r.y_final - ref.y[:, -1]).max() < 1e-6
    assert abs(r.y_final[2] - 9.0) < 1e-6


def test_default_step_budget_is_finite_and_named():
    assert step_budget(100.0, None) == 10**8
    assert step_budget(100.0, 1e-3) == 10**8
    assert step_budget(1.0, 1e-10) == 10 * 10**10 + 1000
    k, p = _lorenz(28.0)
    r = integrate(k, [1.0, 1.0, 1.0], p, (0.0, 1.0), method="rk4", dt=1e-3, max_steps=50,
                  raise_on_failure=False, max_samples=0)
    assert r.status == -1 and "max_steps = 50" in r.message
    assert "pass a larger max_steps=" in r.message
