"""The Rosenbrock methods Rodas4 and Rodas5P (pipsym/integrate/rosenbrock.py) converge at their
orders.

References are independent of the method under test: closed-form solutions (harmonic
oscillator; the Prothero-Robinson equation, whose solution is sin t for every stiffness; the
piecewise-linear oscillator against a spring-damper wall, tests/toy_kernels/bouncer.py, whose
switch times come from Brent's method on the closed forms) and, for the stiff Van der Pol
oscillator and the forced oscillator, the explicit DOPRI5 at rtol 1e-13 (a second method). The
observed order is the slope of log(error) against log(h) over halvings of a fixed step.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pipsym.integrate import METHODS, integrate
from pipsym.kernels import load

try:
    from toy_kernels import bouncer, forced_linear, harmonic, van_der_pol
    from toy_kernels import prothero_robinson as pr
except ImportError:  # run from the repository root
    from tests.toy_kernels import bouncer, forced_linear, harmonic, van_der_pol
    from tests.toy_kernels import prothero_robinson as pr

pytestmark = pytest.mark.skipif("rodas4" not in METHODS, reason="no Rosenbrock method")

#: method -> (order, the steps over which it is in its asymptotic range on the harmonic test)
ORDERS = {"rodas4": (4, (0.1, 0.05, 0.025, 0.0125)), "rodas5p": (5, (0.2, 0.1, 0.05, 0.025))}


def _orders(errors):
    e = np.asarray(errors, dtype=float)
    return np.log2(e[:-1] / e[1:])


def _fixed(kernel, y0, p, t_end, h, method, events=False, **kw):
    return integrate(kernel, y0, p, (0.0, t_end), method=method, adaptive=False, dt=h,
                     events=events, **kw)


@pytest.mark.parametrize("method", ORDERS)
def test_order_on_the_harmonic_oscillator(method):
    order, hs = ORDERS[method]
    exact = harmonic.exact(5.0, 1.0, 0.0, 2.0)
    errs = [np.abs(_fixed(harmonic, [1.0, 0.0], [2.0], 5.0, h, method).y_final - exact).max()
            for h in hs]
    assert np.all((_orders(errs) > order - 0.15) & (_orders(errs) < order + 1.0)), errs


@pytest.mark.parametrize("method", ORDERS)
def test_dense_output_order(method):
    """Samples between the steps (dt_out off the step grid) come from the method's own
    continuous extension (order 3 for Rodas4, 4 for Rodas5P): their error against the closed
    form falls at least at the order of the global error, 4 resp. 5."""
    order, hs = ORDERS[method]
    errs = []
    for h in hs[:3]:
        r = _fixed(harmonic, [1.0, 0.0], [2.0], 5.0, h, method, dt_out=0.0371)
        exact = np.array([harmonic.exact(t, 1.0, 0.0, 2.0) for t in np.asarray(r.t)])
        assert len(r.t) > 100
        errs.append(np.abs(np.asarray(r.y) - exact).max())
    assert np.all(_orders(errs) > order - 0.3), errs


#: x'' + 0.1 x' + x = cos(0.8 t) twice: the hand-written toy kernel (f_t by the integrator's
#: forward difference) and the emitted test model (f_t from its jac_dt), with their parameters
FORCED = {"toy": (forced_linear, [1.0, 0.05, 1.0, 0.8]),
          "emitted": (str(Path(__file__).resolve().parent / "models/generated/forced_linear.py"),
                      [1.0, 0.1, 1.0, 1.0, 0.8])}


@pytest.mark.parametrize("kernel", FORCED)
@pytest.mark.parametrize("method", ORDERS)
def test_order_non_autonomous(method, kernel):
    # x'' + 2 zeta omega x' + omega^2 x = F cos(Omega t): the d_i f_t terms of the method
    # (a wrong sign there, or f_t = 0, drops the order to 1 on non-autonomous problems).
    order, _ = ORDERS[method]
    k, p = load(FORCED[kernel][0]), FORCED[kernel][1]
    assert bool(getattr(k.module, "HAS_JAC_DT", False)) == (kernel == "emitted")
    ref = integrate(k, [0.0, 0.0], p, (0.0, 4.0), method="dopri5", rtol=1e-13,
                    atol=1e-15, events=False).y_final
    errs = [np.abs(_fixed(k, [0.0, 0.0], p, 4.0, h, method).y_final - ref).max()
            for h in (0.2, 0.1, 0.05, 0.025)]
    assert np.all(_orders(errs) > order - 0.4), errs


def test_prothero_robinson_order_reduction():
    """y' = lambda (y - sin t) + cos t, lambda = -1e6, |lambda| h = 1e4 .. 1e5: Rodas4 (not
    built for the Prothero-Robinson conditions) drops to order about 1, Rodas5P keeps about 3
    and is 50x more accurate. This is the stick band's slip velocity in miniature."""
    p = [-1e6, 1.0]
    errs = {m: [abs(_fixed(pr, [0.0], p, 2.0, h, m).y_final[0] - math.sin(2.0))
                for h in (0.1, 0.05, 0.025, 0.0125)] for m in ORDERS}
    assert np.all(_orders(errs["rodas4"]) < 1.3), errs
    assert np.all(_orders(errs["rodas5p"]) > 2.5), errs
    assert np.all(np.asarray(errs["rodas5p"]) * 50 < np.asarray(errs["rodas4"]))


@pytest.fixture(scope="module")
def vdp_reference():
    mu = 1000.0
    y0 = [2.0, 2.0 / (mu * (1.0 - 4.0))]
    ref = integrate(van_der_pol, y0, [mu], (0.0, 400.0), method="dopri5", rtol=1e-13,
                    atol=1e-15, events=False, max_steps=10**7)
    return mu, y0, ref


@pytest.mark.parametrize("method", ORDERS)
def test_order_on_stiff_van_der_pol(method, vdp_reference):
    """mu = 1000 from the slow manifold: the method's order (Rodas4 3.5 .. 4.5, Rodas5P
    4.3 .. 5.5) at steps 10 .. 80, about 10^4 times the explicit stability limit
    (|lambda| ~ 3 mu), and the adaptive method needs under 1/1000 of DOPRI5's right-hand-side
    evaluations."""
    mu, y0, ref = vdp_reference
    order, _ = ORDERS[method]
    hs = (80.0, 40.0, 20.0, 10.0) if order == 4 else (80.0, 40.0, 20.0)
    errs = [abs(_fixed(van_der_pol, y0, [mu], 400.0, h, method).y_final[0] - ref.y_final[0])
            for h in hs]
    orders = _orders(errs)
    lo = 3.5 if order == 4 else 4.3
    assert np.all((orders > lo) & (orders < order + 0.5)), orders
    ro = integrate(van_der_pol, y0, [mu], (0.0, 400.0), method=method, rtol=1e-6,
                   atol=1e-9, events=False)
    assert abs(ro.y_final[0] - ref.y_final[0]) < 1e-6
    assert ro.n_rhs * 1000 < ref.n_rhs


@pytest.mark.parametrize("method", ORDERS)
def test_order_through_located_events(method):
    """Six located contact switches (discontinuous rhs); the error at t_end and the switch
    times converge at the method's order or better (Rodas4: 3.4 at the coarsest pair,
    approaching 4)."""
    order, _ = ORDERS[method]
    P = (0.5, 400.0, 2.0)
    x, v, switches, _ = bouncer.exact(10.0, 0.0, 1.0, *P)
    errs, sw_errs = [], []
    for h in (0.04, 0.02, 0.01, 0.005):
        r = _fixed(bouncer, [0.0, 1.0], P, 10.0, h, method, events=True)
        assert r.status == 0 and len(r.event_t) == len(switches)
        errs.append(max(abs(r.y_final[0] - x), abs(r.y_final[1] - v)))
        sw_errs.append(np.abs(np.asarray(r.event_t) - switches).max())
    orders = _orders(errs)
    assert np.all(orders > order - 0.6) and orders[-1] > order - 0.3, orders
    assert np.all(_orders(sw_errs) > order - 0.6)


@pytest.mark.parametrize("method", ORDERS)
def test_adaptive_with_events_meets_tolerance(method):
    P = (0.5, 400.0, 2.0)
    x, v, switches, _ = bouncer.exact(10.0, 0.0, 1.0, *P)
    errs = []
    for rtol in (1e-5, 1e-7, 1e-9):
        r = integrate(bouncer, [0.0, 1.0], P, (0.0, 10.0), method=method, rtol=rtol,
                      atol=rtol * 1e-2)
        errs.append(max(abs(r.y_final[0] - x), abs(r.y_final[1] - v)))
        assert np.abs(np.asarray(r.event_t) - switches).max() < 100 * rtol
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-7


def test_needs_the_kernels_jacobian():
    import types

    mod = types.ModuleType("toy_no_jac")
    for name in dir(harmonic):
        if not name.startswith("_") and name != "jac":
            setattr(mod, name, getattr(harmonic, name))
    with pytest.raises(ValueError, match="has no jac"):
        integrate(mod, [1.0, 0.0], [2.0], (0.0, 1.0), method="rodas4")


@pytest.fixture(scope="module")
def w_solver():
    """factor_w + solve_w of rosenbrock.py behind a compiled wrapper (the helpers have no
    Python entry point): returns (factored, x) for W = fac I - J and right-hand side b."""
    import numba

    from pipsym.integrate.rosenbrock import factor_w, second_order_half, solve_w

    @numba.njit
    def solve(J, fac, b, structured):
        n = J.shape[0]
        m = second_order_half(J) if structured else 0
        lu = np.zeros((n, n))
        piv = np.zeros(n)
        w = np.zeros(n)
        ok = factor_w(J, fac, m, lu, piv)
        x = b.copy()
        if ok:
            solve_w(J, fac, m, lu, piv, x, w)
        return ok, m, x

    return solve


@pytest.mark.parametrize("structured", [True, False])
def test_w_solves_match_numpy(w_solver, structured):
    """W x = b through the Schur-complement operator (J = [[0, I], [A, B]]) and through the
    full LU, against numpy.linalg.solve; fac from 1e-2 (S far from diagonally dominant: the
    Gauss-Jordan pivoting matters) to 1e4; an exactly singular W is reported."""
    rng = np.random.default_rng(7)
    n, m = 12, 6
    J = rng.normal(size=(n, n))
    if structured:
        J[:m] = 0.0
        J[:m, m:] = np.eye(m)
    b = rng.normal(size=n)
    for fac in (1e-2, 0.3, 3.0, 1e2, 1e4):
        ok, m_used, x = w_solver(J, fac, b, structured)
        assert ok and m_used == (m if structured else 0)
        ref = np.linalg.solve(fac * np.eye(n) - J, b)
        assert np.abs(x - ref).max() < 1e-10 * max(1.0, np.abs(ref).max()), fac
    # a singular W: J with eigenvalue fac (S singular for the structured form)
    Js = np.zeros((n, n))
    Js[:m, m:] = np.eye(m)
    Js[m:, :m] = np.eye(m)  # x'' = x: J's eigenvalues +-1, W = I - J singular at fac = 1
    if not structured:
        Js[0, 0] = 1e-300  # break the structure, not the singularity
    assert not w_solver(Js, 1.0, b, structured)[0]
