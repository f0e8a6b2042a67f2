"""The Rosenbrock method Rodas4 (pipsym/integrate/rosenbrock.py) converges at its order.

References are independent of the method under test: closed-form solutions (harmonic
oscillator; the piecewise-linear oscillator against a spring-damper wall, tests/toy_kernels/
bouncer.py, whose switch times come from Brent's method on the closed forms) and, for the stiff
Van der Pol oscillator, the explicit DOPRI5 at rtol 1e-13 (a second method). The observed
order is the slope of log(error) against log(h) over halvings of a fixed step.
"""

from __future__ import annotations

import numpy as np
import pytest

from pipsym.integrate import METHODS, integrate

try:
    from toy_kernels import bouncer, forced_linear, harmonic, van_der_pol
except ImportError:  # run from the repository root
    from tests.toy_kernels import bouncer, forced_linear, harmonic, van_der_pol

pytestmark = pytest.mark.skipif("rodas4" not in METHODS, reason="no Rosenbrock method")


def _orders(errors):
    e = np.asarray(errors, dtype=float)
    return np.log2(e[:-1] / e[1:])


def _fixed(kernel, y0, p, t_end, h, events=False):
    return integrate(kernel, y0, p, (0.0, t_end), method="rodas4", adaptive=False, dt=h,
                     events=events)


def test_order_4_on_the_harmonic_oscillator():
    exact = harmonic.exact(5.0, 1.0, 0.0, 2.0)
    errs = [np.abs(_fixed(harmonic, [1.0, 0.0], [2.0], 5.0, h).y_final - exact).max()
            for h in (0.1, 0.05, 0.025, 0.0125)]
    assert np.all(np.abs(_orders(errs) - 4.0) < 0.15)


def test_order_4_non_autonomous():
    # x'' + 2 zeta omega x' + omega^2 x = F cos(Omega t): the d_i f_t terms of the method
    # (a wrong sign there drops the order to 1 on non-autonomous problems).
    p = [1.0, 0.05, 1.0, 0.8]
    ref = integrate(forced_linear, [0.0, 0.0], p, (0.0, 4.0), method="dopri5", rtol=1e-13,
                    atol=1e-15, events=False).y_final
    errs = [np.abs(_fixed(forced_linear, [0.0, 0.0], p, 4.0, h).y_final - ref).max()
            for h in (0.2, 0.1, 0.05, 0.025)]
    assert np.all(_orders(errs) > 3.6)


def test_order_on_stiff_van_der_pol():
    """mu = 1000 from the slow manifold: order 4 (3.5 .. 4.5) at steps 10 .. 80, about 10^4
    times the explicit stability limit (|lambda| ~ 3 mu), and the adaptive method needs under
    1/1000 of DOPRI5's right-hand-side evaluations."""
    mu = 1000.0
    y0 = [2.0, 2.0 / (mu * (1.0 - 4.0))]
    t_end = 400.0
    ref = integrate(van_der_pol, y0, [mu], (0.0, t_end), method="dopri5", rtol=1e-13,
                    atol=1e-15, events=False, max_steps=10**7)
    errs = [abs(_fixed(van_der_pol, y0, [mu], t_end, h).y_final[0] - ref.y_final[0])
            for h in (80.0, 40.0, 20.0, 10.0)]
    orders = _orders(errs)
    assert np.all((orders > 3.5) & (orders < 4.5)), orders
    ro = integrate(van_der_pol, y0, [mu], (0.0, t_end), method="rodas4", rtol=1e-6,
                   atol=1e-9, events=False)
    assert abs(ro.y_final[0] - ref.y_final[0]) < 1e-6
    assert ro.n_rhs * 1000 < ref.n_rhs


def test_order_through_located_events():
    """Six located contact switches (discontinuous rhs); the error at t_end and the switch
    times converge at order about 4 (3.4 at the coarsest pair, approaching 4)."""
    P = (0.5, 400.0, 2.0)
    x, v, switches, _ = bouncer.exact(10.0, 0.0, 1.0, *P)
    errs, sw_errs = [], []
    for h in (0.04, 0.02, 0.01, 0.005):
        r = _fixed(bouncer, [0.0, 1.0], P, 10.0, h, events=True)
        assert r.status == 0 and len(r.event_t) == len(switches)
        errs.append(max(abs(r.y_final[0] - x), abs(r.y_final[1] - v)))
        sw_errs.append(np.abs(np.asarray(r.event_t) - switches).max())
    orders = _orders(errs)
    assert np.all(orders > 3.4) and orders[-1] > 3.7, orders
    assert np.all(_orders(sw_errs) > 3.4)


def test_adaptive_with_events_meets_tolerance():
    P = (0.5, 400.0, 2.0)
    x, v, switches, _ = bouncer.exact(10.0, 0.0, 1.0, *P)
    errs = []
    for rtol in (1e-5, 1e-7, 1e-9):
        r = integrate(bouncer, [0.0, 1.0], P, (0.0, 10.0), method="rodas4", rtol=rtol,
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
