"""Tests of pipsym.integrate on hand-written toy kernels (tests/toy_kernels).

The toy kernels follow the kernel contract, so everything here exercises the same compiled
driver the generated PIP kernels use.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import time
import types
from pathlib import Path

import numba
import numpy as np
import pytest

from pipsym.integrate import (
    METHODS,
    MemoryBudgetError,
    Method,
    SimulationError,
    integrate,
    warmup,
)

try:
    from toy_kernels import blowup, bouncer, chatter, harmonic, slip
except ImportError:  # pragma: no cover - when tests/ is itself a package
    from tests.toy_kernels import blowup, bouncer, chatter, harmonic, slip

BOUNCER_P = [0.5, 400.0, 2.0]  # wall at x = 0.5, stiffness 400, damping 2
T_BOUNCE = 10.0


@pytest.fixture(scope="module")
def bounce_exact():
    """Exact state at T_BOUNCE, switch times and contact time (from x = 0, v = 1)."""
    return bouncer.exact_np(T_BOUNCE, 0.0, 1.0, *BOUNCER_P)


def _orders(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


# ------------------------------------------------------------------------------------------
# convergence on smooth problems
# ------------------------------------------------------------------------------------------


def test_rk4_fourth_order_on_harmonic_oscillator():
    w = 1.0
    exact = harmonic.exact(10.0, 1.0, 0.0, w)
    errs = []
    for dt in (0.1, 0.05, 0.025, 0.0125):
        r = integrate(harmonic, [1.0, 0.0], [w], (0.0, 10.0), method="rk4", dt=dt)
        assert r.status == 0 and r.success
        assert r.t_final == 10.0
        errs.append(np.abs(r.y_final - exact).max())
    orders = _orders(errs)
    assert np.all((orders > 3.8) & (orders < 4.2)), orders


def test_dopri5_fixed_step_fifth_order_on_harmonic_oscillator():
    exact = harmonic.exact(10.0, 1.0, 0.0, 1.0)
    errs = [np.abs(integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 10.0), method="dopri5",
                             adaptive=False, dt=dt).y_final - exact).max()
            for dt in (0.2, 0.1, 0.05)]
    orders = _orders(errs)
    assert np.all((orders > 4.7) & (orders < 5.3)), orders


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_dopri5_agrees_with_exact_solution_to_tolerance(rtol):
    w = 1.3
    r = integrate(harmonic, [1.0, 0.5], [w], (0.0, 20.0), method="dopri5", rtol=rtol,
                  atol=rtol * 1e-2, every=1)
    assert r.status == 0
    err = np.abs(r.y - harmonic.exact(r.t, 1.0, 0.5, w)).max()
    assert err < 10 * rtol, (err, rtol)
    assert r.n_rejected < 0.2 * r.n_steps


def test_dense_output_grid_is_as_accurate_as_the_steps():
    w = 1.3
    for method, kw in (("dopri5", {"rtol": 1e-9, "atol": 1e-11}), ("rk4", {"dt": 0.01})):
        r = integrate(harmonic, [1.0, 0.0], [w], (0.0, 20.0), method=method, dt_out=0.037,
                      t_transient=1.0, **kw)
        np.testing.assert_allclose(r.t, 1.0 + 0.037 * np.arange(len(r.t)), rtol=0, atol=1e-12)
        assert r.t[-1] <= 20.0 and r.t[-1] > 20.0 - 0.037
        err = np.abs(r.y - harmonic.exact(r.t, 1.0, 0.0, w)).max()
        assert err < (1e-8 if method == "dopri5" else 1e-7), (method, err)


def test_initial_state_and_time_first_sample():
    r = integrate(harmonic, [0.3, -0.2], [1.0], (2.0, 3.0), method="rk4", dt=0.1)
    assert r.t[0] == 2.0
    np.testing.assert_array_equal(r.y[0], [0.3, -0.2])
    np.testing.assert_allclose(r.t, 2.0 + 0.1 * np.arange(11), atol=1e-14)


# ------------------------------------------------------------------------------------------
# event location
# ------------------------------------------------------------------------------------------


def test_event_location_puts_the_state_on_the_surface_harmonic():
    w = 1.3
    r = integrate(harmonic, [1.0, 0.0], [w], (0.0, 20.0), method="dopri5", rtol=1e-10,
                  atol=1e-12)
    k = np.arange(len(r.event_t))
    np.testing.assert_allclose(r.event_t, (0.5 + k) * math.pi / w, rtol=0, atol=1e-9)
    assert np.abs(r.event_y[:, 0]).max() < 1e-12  # on the surface x = 0
    np.testing.assert_array_equal(r.event_direction, np.where(k % 2 == 0, -1, 1))
    assert r.n_located == r.n_events == len(r.event_t) == 8


@pytest.mark.parametrize("method, kw", [
    ("dopri5", {"rtol": 1e-8, "atol": 1e-10}),
    ("dopri5", {"rtol": 1e-5, "atol": 1e-7}),
    ("rk4", {"dt": 0.002, "events": True}),
])
def test_event_location_on_surface_bouncer(method, kw, bounce_exact):
    g = BOUNCER_P[0]
    _, switches, _ = bounce_exact
    r = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method=method, **kw)
    assert r.status == 0
    assert r.n_located == len(switches) == len(r.event_t)
    # on the switching surface x = g to within the time tolerance (times |v| ~ 1)
    assert np.abs(r.event_y[:, 0] - g).max() < 1e-11
    tol = 10 * kw["rtol"] if "rtol" in kw else 1e-7
    np.testing.assert_allclose(r.event_t, switches, rtol=0, atol=tol)
    np.testing.assert_array_equal(r.event_direction, np.tile([1, -1], len(switches) // 2))


def test_rk4_with_event_location_keeps_fourth_order_on_impacts(bounce_exact):
    exact, _, _ = bounce_exact
    errs, plain = [], []
    for dt in (0.002, 0.001, 0.0005, 0.00025):
        r = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method="rk4", dt=dt,
                      events=True)
        errs.append(np.abs(r.y_final - exact).max())
        plain.append(np.abs(integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE),
                                      method="rk4", dt=dt).y_final - exact).max())
    orders = _orders(errs)
    assert np.all((orders > 3.6) & (orders < 4.4)), orders
    # without location the switches cost the order (issue 6): far larger errors
    assert min(plain) > 1e3 * errs[-1]


def test_dopri5_fixed_step_with_events_keeps_fifth_order_on_impacts(bounce_exact):
    exact, _, _ = bounce_exact
    errs = [np.abs(integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method="dopri5",
                             adaptive=False, dt=dt).y_final - exact).max()
            for dt in (0.008, 0.004, 0.002)]
    orders = _orders(errs)
    assert np.all((orders > 4.6) & (orders < 5.4)), orders


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_dopri5_with_events_reaches_its_tolerance_on_impacts(rtol, bounce_exact):
    exact, _, t_contact = bounce_exact
    r = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method="dopri5",
                  rtol=rtol, atol=rtol * 1e-2)
    err = np.abs(r.y_final - exact).max()
    assert err < 20 * rtol, err
    # the contact fraction (a discontinuous output) is exact to the same order
    assert abs(r.out_mean[0] * T_BOUNCE - t_contact) < 20 * rtol
    plain = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method="dopri5",
                      rtol=rtol, atol=rtol * 1e-2, events=False)
    assert np.abs(plain.y_final - exact).max() > 5 * err
    assert plain.n_rhs > r.n_rhs


def test_event_detection_only_records_switches():
    r = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method="rk4", dt=1e-3,
                  events="detect")
    _, switches, _ = bouncer.exact_np(T_BOUNCE, 0.0, 1.0, *BOUNCER_P)
    assert r.n_located == 0 and len(r.event_t) == len(switches)
    np.testing.assert_allclose(r.event_t, switches, atol=1e-3)


def test_slip_switch_located_on_surface():
    p = [0.4, 0.01, 0.2, 1.0]  # mu0, v_st, belt speed, normal force: stick-slip
    r = integrate(slip, [0.0, 0.0], p, (0.0, 30.0), method="dopri5", rtol=1e-9, atol=1e-11,
                  every=1)
    assert r.status == 0 and r.n_located >= 4
    g = np.abs(p[2] - r.event_y[:, 1]) - p[1]
    assert np.abs(g).max() < 1e-12
    tight = integrate(slip, [0.0, 0.0], p, (0.0, 30.0), method="dopri5", rtol=1e-12,
                      atol=1e-14)
    np.testing.assert_allclose(r.event_t, tight.event_t, atol=1e-7)
    np.testing.assert_allclose(r.y_final, tight.y_final, atol=1e-7)


def test_terminal_event_stops_at_first_impact(bounce_exact):
    _, switches, _ = bounce_exact
    r = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, T_BOUNCE), method="dopri5",
                  rtol=1e-10, atol=1e-12, terminal=["contact"])
    assert r.status == 1 and r.success
    assert "terminal event" in r.message
    assert abs(r.t_final - switches[0]) < 1e-9
    assert abs(r.y_final[0] - BOUNCER_P[0]) < 1e-11
    assert len(r.event_t) == 1


def test_zeno_guard_ends_a_sliding_mode():
    # x' = -sign(x) slides on x = 0 from t = 1: every step would switch
    r = integrate(chatter, [1.0], [], (0.0, 3.0), method="dopri5", rtol=1e-3, atol=1e-4,
                  max_steps=200_000)
    assert r.status == 0, r.message
    assert r.n_zeno > 0 and "suspended" in r.message
    assert abs(r.y_final[0]) < 1e-3


# ------------------------------------------------------------------------------------------
# observers against a dense stored trajectory
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kernel, y0, p, t_tr", [
    (harmonic, [1.0, 0.2], [1.3], 0.0),
    (harmonic, [1.0, 0.2], [1.3], 4.321),
    (bouncer, [0.0, 1.0], BOUNCER_P, 0.0),
    (bouncer, [0.0, 1.0], BOUNCER_P, 2.5),
])
def test_observers_equal_quantities_of_the_stored_trajectory(kernel, y0, p, t_tr):
    r = integrate(kernel, y0, p, (0.0, 10.0), method="dopri5", rtol=1e-9, atol=1e-11, every=1,
                  t_transient=t_tr)
    assert r.status == 0 and r.n_samples_dropped == 0
    assert r.t[0] == t_tr and r.t_window == (t_tr, 10.0) and r.t[-1] == 10.0
    assert np.all(np.diff(r.t) >= 0)
    np.testing.assert_array_equal(r.y_min, r.y.min(axis=0))
    np.testing.assert_array_equal(r.y_max, r.y.max(axis=0))
    np.testing.assert_array_equal(r.out_min, r.out.min(axis=0))
    np.testing.assert_array_equal(r.out_max, r.out.max(axis=0))
    span = r.t[-1] - r.t[0]
    np.testing.assert_allclose(r.y_mean, np.trapezoid(r.y, r.t, axis=0) / span, rtol=1e-12,
                               atol=1e-14)
    np.testing.assert_allclose(r.out_mean, np.trapezoid(r.out, r.t, axis=0) / span,
                               rtol=1e-12, atol=1e-14)
    for j, a in enumerate(r.angle_index):
        unwrapped = np.unwrap(r.out[:, a])
        np.testing.assert_allclose(r.angle[:, j], unwrapped, rtol=0, atol=1e-12)
        assert r.angle_start[j] == pytest.approx(unwrapped[0], abs=1e-12)
        assert r.angle_end[j] == pytest.approx(unwrapped[-1], abs=1e-12)
        assert r.angle_rate[j] == pytest.approx((unwrapped[-1] - unwrapped[0]) / span,
                                                rel=1e-12)


def test_mean_whirl_rate_and_time_average_of_harmonic_phase():
    w = 1.7
    T = 2 * math.pi / w
    r = integrate(harmonic, [2.0, 0.0], [w], (0.0, 30 * T), method="dopri5", rtol=1e-10,
                  atol=1e-12, every=50, t_transient=3 * T, h_max=T / 100)
    assert r.angle_rate[0] == pytest.approx(w, rel=1e-9)
    assert r.angle_end[0] - r.angle_start[0] == pytest.approx(27 * 2 * math.pi, rel=1e-9)
    # <x^2> = A^2 / 2 over whole periods; the trapezoidal rule over the steps is 2nd order
    assert r.out_mean[2] == pytest.approx(2.0, rel=1e-5)
    assert r.out_mean[0] == pytest.approx(0.5 * w * w * 4.0, rel=1e-8)  # constant energy


def test_stroboscopic_poincare_samples():
    w = 1.3
    T = 2 * math.pi / w
    r = integrate(harmonic, [1.0, 0.4], [w], (0.0, 20 * T + 0.1), method="dopri5",
                  rtol=1e-10, atol=1e-12, poincare=("period", T, 0.25), dt_out=T / 8,
                  t_transient=T)
    k = np.arange(len(r.poincare_t))
    np.testing.assert_allclose(r.poincare_t, 0.25 + (1 + k) * T, rtol=1e-14)
    assert len(r.poincare_t) == 19  # 0.25 + k T for k = 1 .. 19
    np.testing.assert_allclose(r.poincare_y, harmonic.exact(r.poincare_t, 1.0, 0.4, w),
                               atol=1e-9)
    # the same dense output as the grid samples: where the times coincide, the values agree
    r2 = integrate(harmonic, [1.0, 0.4], [w], (0.0, 20 * T + 0.1), method="dopri5",
                   rtol=1e-10, atol=1e-12, poincare=("period", T), dt_out=T / 8)
    np.testing.assert_allclose(r2.poincare_y, r2.y[::8][: len(r2.poincare_t)], atol=1e-13)


@pytest.mark.parametrize("direction, count", [(1, 6), (-1, 6), (0, 12)])
def test_section_poincare_samples(direction, count):
    w = 1.3
    r = integrate(harmonic, [1.0, 0.0], [w], (0.0, 6 * 2 * math.pi / w + 0.5), method="dopri5",
                  rtol=1e-10, atol=1e-12, poincare=("section", "v", direction))
    assert len(r.poincare_t) == count
    assert np.abs(r.poincare_y[:, 1]).max() < 1e-12  # on the section v = 0
    # v = -w sin(w t): upward crossings at w t = pi (x = -1), downward at 2 pi (x = +1)
    expected_x = {1: -1.0, -1: 1.0}.get(direction)
    if expected_x is not None:
        np.testing.assert_allclose(r.poincare_y[:, 0], expected_x, atol=1e-9)
    phase = (r.poincare_t * w) % math.pi
    assert np.all(np.minimum(phase, math.pi - phase) < 1e-9)


def test_section_on_rk4_hermite_dense_output():
    w = 1.3
    r = integrate(harmonic, [1.0, 0.0], [w], (0.0, 30.0), method="rk4", dt=0.01,
                  poincare=("section", 1))
    np.testing.assert_allclose(r.poincare_t, (math.pi + 2 * math.pi * np.arange(
        len(r.poincare_t))) / w, atol=1e-7)


# ------------------------------------------------------------------------------------------
# buffers
# ------------------------------------------------------------------------------------------


def test_bounded_buffers_stop_storing_and_count_the_overflow():
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 10.0), method="rk4", dt=0.01,
                  max_samples=10, poincare=("section", 1), max_poincare=1, max_events=2,
                  events="detect")
    assert len(r.t) == 10 and r.n_samples_dropped == 1001 - 10
    np.testing.assert_allclose(r.t, 0.01 * np.arange(10), atol=1e-15)
    assert len(r.poincare_t) == 1 and r.n_poincare_dropped == 1
    assert len(r.event_t) == 2 and r.n_events == 3 and r.n_events_dropped == 1
    assert "991 samples not stored" in r.message
    assert "Poincare buffer full" in r.message and "event buffer full" in r.message
    assert r.status == 0
    # the observers still see everything
    assert r.y_min[0] == pytest.approx(-1.0, abs=1e-5)  # over the step points


def test_nothing_stored_when_max_samples_is_zero():
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 10.0), method="rk4", dt=0.01,
                  max_samples=0)
    assert r.t.shape == (0,) and r.y.shape == (0, 2)
    assert r.y_max[0] == pytest.approx(1.0)


def test_outputs_off():
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0), method="rk4", dt=0.1,
                  outputs=False)
    assert r.out.shape == (11, 0) and r.angle.shape == (11, 0)
    assert np.all(np.isnan(r.out_mean)) and np.all(np.isnan(r.angle_rate))
    assert r.y_max[0] == 1.0


# ------------------------------------------------------------------------------------------
# failures
# ------------------------------------------------------------------------------------------


def test_blowup_adaptive_ends_with_status_and_message():
    r = integrate(blowup, [1.0], [], (0.0, 2.0), method="dopri5")
    assert r.status == -1 and not r.success and r.failure == "runaway"
    assert r.message.startswith("blow-up")
    assert "t = 1.0000" in r.message and "y=" in r.message
    assert r.t_fail == pytest.approx(1.0, abs=1e-5)
    assert np.all(np.isfinite(r.y_final)) and np.all(np.isfinite(r.y))
    assert r.t[-1] < r.t_fail


def test_blowup_without_runaway_bound_is_a_step_size_underflow():
    r = integrate(blowup, [1.0], [], (0.0, 2.0), method="dopri5", runaway=None)
    assert r.status == -1 and r.failure == "step-size underflow"
    assert "step-size underflow" in r.message and "t = 1.0000" in r.message


def test_blowup_fixed_step_non_finite_state():
    r = integrate(blowup, [1.0], [], (0.0, 2.0), method="rk4", dt=0.01, runaway=None)
    assert r.status == -1 and "non-finite" in r.message and r.failure == "non-finite"
    assert np.all(np.isfinite(r.y_final)) and np.all(np.isfinite(r.y))
    assert 1.0 < r.t_fail < 2.0
    r = integrate(blowup, [1.0], [], (0.0, 2.0), method="rk4", dt=0.01)
    assert r.status == -1 and "runaway" in r.message and "t = 1.01" in r.message


def test_raise_on_failure():
    with pytest.raises(SimulationError, match=r"blow-up.*t = 1\.0") as info:
        integrate(blowup, [1.0], [], (0.0, 2.0), method="dopri5", raise_on_failure=True)
    assert info.value.result.status == -1
    # no raise when the run succeeds
    assert integrate(blowup, [1.0], [], (0.0, 0.5), method="dopri5",
                     raise_on_failure=True).status == 0


def test_max_steps():
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 10.0), method="rk4", dt=0.01,
                  max_steps=100)
    assert r.status == -1 and "max_steps = 100" in r.message and r.failure == "max_steps"
    assert r.n_steps == 100 and r.t_final == pytest.approx(1.0)


# ------------------------------------------------------------------------------------------
# arguments and kernels
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, match", [
    ({"method": "euler"}, "method"),
    ({"method": "rk4"}, "needs dt"),
    ({"method": "rk4", "dt": -0.1}, "dt"),
    ({"method": "dopri5", "rtol": 0.0}, "rtol"),
    ({"method": "dopri5", "atol": -1.0}, "atol"),
    ({"method": "rk4", "dt": 0.1, "dt_out": 0.1, "every": 2}, "not both"),
    ({"method": "rk4", "dt": 0.1, "t_transient": 99.0}, "t_transient"),
    ({"method": "rk4", "dt": 0.1, "poincare": ("strobe", 1.0)}, "poincare"),
    ({"method": "rk4", "dt": 0.1, "poincare": ("section", "q")}, "unknown"),
    ({"method": "rk4", "dt": 0.1, "poincare": ("period", 0.0)}, "poincare period"),
    ({"method": "rk4", "dt": 0.1, "terminal": ["nope"]}, "terminal"),
    ({"method": "rk4", "dt": 0.1, "events": "maybe"}, "events"),
    ({"method": "rk4", "dt": 0.1, "max_samples": -1}, "max_samples"),
])
def test_invalid_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 1.0), **kwargs)


def test_invalid_state_parameters_span():
    with pytest.raises(ValueError, match="y0 must have 2"):
        integrate(harmonic, [1.0], [1.0], (0.0, 1.0), method="rk4", dt=0.1)
    with pytest.raises(ValueError, match="non-finite"):
        integrate(harmonic, [np.nan, 0.0], [1.0], (0.0, 1.0), method="rk4", dt=0.1)
    with pytest.raises(ValueError, match="p must have 1"):
        integrate(harmonic, [1.0, 0.0], [1.0, 2.0], (0.0, 1.0), method="rk4", dt=0.1)
    with pytest.raises(ValueError, match="t0 < t_end"):
        integrate(harmonic, [1.0, 0.0], [1.0], (1.0, 0.0), method="rk4", dt=0.1)


def test_kernel_contract_is_checked():
    with pytest.raises(TypeError, match="not a kernel module"):
        integrate(types.SimpleNamespace(rhs=None), [1.0], [], (0.0, 1.0), method="rk4", dt=0.1)
    bad = types.SimpleNamespace(**{k: getattr(blowup, k) for k in dir(blowup)
                                   if not k.startswith("__")})
    bad.rhs = lambda t, y, p, out: None
    with pytest.raises(TypeError, match="numba-compiled"):
        integrate(bad, [1.0], [], (0.0, 1.0), method="rk4", dt=0.1)

    @numba.njit
    def returns_value(t, y, p, out):
        out[0] = y[0]
        return 1.0

    bad.rhs = returns_value
    with pytest.raises(TypeError, match="return None"):
        integrate(bad, [1.0], [], (0.0, 1.0), method="rk4", dt=0.1)


def test_h_max_bounds_the_adaptive_step():
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 10.0), method="dopri5", rtol=1e-3,
                  h_max=0.05, every=1)
    assert r.status == 0 and r.failure == ""
    assert np.diff(r.t).max() <= 0.05 * (1 + 1e-12)


def test_accepts_an_object_with_a_module_attribute():
    wrapped = types.SimpleNamespace(module=harmonic)
    r = integrate(wrapped, [1.0, 0.0], [1.0], (0.0, 1.0), method="rk4", dt=0.1)
    assert r.status == 0


# ------------------------------------------------------------------------------------------
# compilation cache
# ------------------------------------------------------------------------------------------


def test_compiled_driver_is_loaded_from_cache_in_a_new_process():
    warmup()  # both driver variants compiled and cached
    code = textwrap.dedent("""
        import sys
        sys.path.insert(0, {tests!r})
        from toy_kernels import bouncer
        from pipsym.integrate import driver, integrate
        integrate(bouncer, [0.0, 1.0], [0.5, 400.0, 2.0], (0.0, 1.0), method="rk4", dt=0.1)
        integrate(bouncer, [0.0, 1.0], [0.5, 400.0, 2.0], (0.0, 1.0), method="dopri5")
        for locate in (False, True):
            st = driver(locate).stats
            print(sum(st.cache_hits.values()), sum(st.cache_misses.values()))
    """).format(tests=str(Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ}, timeout=300)
    lines = out.stdout.split()
    assert lines == ["1", "0", "1", "0"], out.stdout + out.stderr


# ------------------------------------------------------------------------------------------
# a generated PIP kernel (when present)
# ------------------------------------------------------------------------------------------


def test_short_run_on_the_generated_pip_kernel():
    pip = pytest.importorskip("pipsym.generated.pip_viv")
    params = pytest.importorskip("pipsym.params")
    g = params.paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=1.04)
    y0 = np.zeros(pip.N_STATES)
    y0[pip.STATE_NAMES.index("x_d")] = 0.5 * g.R_0
    y0[pip.STATE_NAMES.index("q")] = 0.1
    y0[pip.STATE_NAMES.index("dpsi")] = g.Omega_0
    ref = integrate(pip, y0, g.to_array(), (0.0, 10.0), method="dopri5", rtol=1e-10,
                    atol=1e-12)
    assert ref.status == 0 and ref.n_located > 0
    fast = integrate(pip, y0, g.to_array(), (0.0, 10.0), method="dopri5", rtol=1e-7,
                     atol=1e-9)
    assert np.abs(fast.y_final - ref.y_final).max() < 1e-4
    errs = []
    for dt in (1e-3, 5e-4):
        rk4 = integrate(pip, y0, g.to_array(), (0.0, 10.0), method="rk4", dt=dt, events=True,
                        dt_out=0.01)
        assert rk4.status == 0 and len(rk4.t) == 1001
        errs.append(np.abs(rk4.y_final - ref.y_final).max())
    assert errs[1] < errs[0] / 8 and errs[1] < 1e-4
    i = pip.EVENT_NAMES.index("Delta")
    located = ref.event_index == i
    delta = ref.event_y[located]
    gamma = np.hypot(delta[:, 0] - delta[:, 3], delta[:, 1] - delta[:, 4])
    assert np.abs(gamma - g.R_0).max() < 1e-10  # contact switches on the surface Gamma = R_0


# ------------------------------------------------------------------------------------------
# methods are records: a new one is one registry entry
# ------------------------------------------------------------------------------------------

# Bogacki-Shampine 3(2) (Bogacki & Shampine 1989, scipy's RK23): FSAL, embedded 2nd order
BS32 = Method(
    name="bs32",
    A=((), (0.5,), (0.0, 0.75)),
    b=(2 / 9, 1 / 3, 4 / 9),
    c=(0.0, 0.5, 0.75),
    order=3,
    b_hat=(7 / 24, 1 / 4, 1 / 3, 1 / 8),
    error_order=2,
    fsal=True,
)


def test_error_exponent_follows_from_the_orders():
    assert METHODS["dopri5"].error_exponent == pytest.approx(0.2)  # dopri5.f's 0.2
    assert BS32.error_exponent == pytest.approx(1 / 3)
    assert METHODS["rk4"].stages == 4 and METHODS["dopri5"].stages == 6


def test_a_method_added_to_the_registry_runs_at_its_order(monkeypatch):
    BS32.check()
    monkeypatch.setitem(METHODS, "bs32", BS32)
    x0, v0 = 1.0, 0.3
    exact = harmonic.exact(5.0, x0, v0, 2.0)
    errs = []
    for dt in (0.02, 0.01, 0.005):
        r = integrate(harmonic, [x0, v0], [2.0], (0.0, 5.0), method="bs32", dt=dt,
                      adaptive=False, max_samples=0)
        errs.append(np.abs(r.y_final - exact).max())
    assert np.all(np.abs(_orders(errs) - 3.0) < 0.15), errs
    # adaptive, with its own error estimate: reaches the tolerance
    r = integrate(harmonic, [x0, v0], [2.0], (0.0, 5.0), method="bs32", rtol=1e-6, atol=1e-9,
                  events=False)
    err = np.abs(r.y_final - exact).max()
    assert r.status == 0 and 1e-8 < err < 1e-4, err
    assert r.n_rhs == 3 * (r.n_steps + r.n_rejected) + 1


def test_inconsistent_tableau_is_rejected():
    bad = Method(name="bad", A=((), (0.4,)), b=(0.5, 0.5), c=(0.0, 0.5), order=2)
    with pytest.raises(ValueError, match="row sums"):
        bad.check()


# ------------------------------------------------------------------------------------------
# memory planning (issue 13 item 1)
# ------------------------------------------------------------------------------------------


def test_a_run_over_the_memory_budget_fails_at_once_with_a_plan():
    t0 = time.perf_counter()
    with pytest.raises(MemoryBudgetError) as exc:
        integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 1e9), method="rk4", dt=1e-3)
    assert time.perf_counter() - t0 < 1.0
    msg = str(exc.value)
    # names t_end, the step, the samples it would keep and their size, and what to pass
    for part in ("t_end = 1e+09", "step 0.001", "1e+12 samples", "GiB", "dt_out=",
                 "max_samples=", "outputs=False", "memory_budget"):
        assert part in msg, (part, msg)
    # what the message proposes fits
    fit = int(msg.split("max_samples= (at most ")[1].split(")")[0])
    assert 8 * fit * (1 + 2 + 3 + 1) <= 2**30


def test_memory_budget_is_configurable_and_bounded_runs_pass():
    kw = dict(method="rk4", dt=0.01, dt_out=0.01)
    with pytest.raises(MemoryBudgetError, match="memory_budget = 10000 bytes"):
        integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 100.0), memory_budget=10_000, **kw)
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 100.0), memory_budget=10**6, **kw)
    assert r.status == 0 and len(r.t) == 10001
    # a long run with statistics only starts in bounded memory
    r = integrate(harmonic, [1.0, 0.0], [1.0], (0.0, 1e4), method="rk4", dt=0.01,
                  max_samples=0, memory_budget=10_000)
    assert r.status == 0 and len(r.t) == 0 and r.y_max[0] == pytest.approx(1.0, abs=1e-6)


def test_simulate_of_a_billion_time_units_fails_in_under_a_second():
    pipsym = pytest.importorskip("pipsym")
    params = pytest.importorskip("pipsym.params")
    g = params.paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04)
    pipsym.simulate("pip_viv", g, t_end=0.01)  # imports, kernel cache
    t0 = time.perf_counter()
    with pytest.raises(MemoryBudgetError, match="t_end = 1e[+]09"):
        pipsym.simulate("pip_viv", g, t_end=1e9)
    assert time.perf_counter() - t0 < 1.0


# ------------------------------------------------------------------------------------------
# outputs from the kernel's fused rhs_outputs at step ends
# ------------------------------------------------------------------------------------------


def _with_fused(module, offset):
    """A view of a toy kernel with a fused rhs_outputs: dy from its rhs, out from its outputs
    plus ``offset`` (0: a faithful fusion; otherwise a marker of where it was used)."""
    rhs, outputs = module.rhs, module.outputs

    @numba.njit
    def rhs_outputs(t, y, p, dy, out):
        rhs(t, y, p, dy)
        outputs(t, y, p, out)
        for i in range(out.shape[0]):
            out[i] += offset

    attrs = {k: getattr(module, k) for k in dir(module) if not k.startswith("__")}
    return types.SimpleNamespace(**attrs, rhs_outputs=rhs_outputs, HAS_RHS_OUTPUTS=True)


FUSED_RUNS = [  # located switches (the located step's outputs are evaluated anew), a
    # transient, a dense-output grid (its samples overwrite the outputs workspace), fixed step
    dict(method="dopri5", rtol=1e-9, atol=1e-11, every=1, t_transient=2.5),
    dict(method="rk4", dt=0.01, events=True, dt_out=0.05, t_transient=1.234),
    dict(method="rk4", dt=0.01, every=1),
    dict(method="dop853", rtol=1e-9, atol=1e-11, dt_out=0.1),
]


@pytest.mark.parametrize("kw", FUSED_RUNS)
def test_fused_rhs_outputs_gives_the_same_run_and_observers(kw):
    sep = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, 10.0), **kw)
    fus = integrate(_with_fused(bouncer, 0.0), [0.0, 1.0], BOUNCER_P, (0.0, 10.0), **kw)
    assert sep.status == fus.status == 0 and sep.n_rhs == fus.n_rhs
    for name in ("t", "y", "out", "y_min", "y_max", "y_mean", "out_min", "out_max", "out_mean",
                 "poincare_t", "event_t", "y_final"):
        np.testing.assert_array_equal(getattr(fus, name), getattr(sep, name), err_msg=name)


def test_fused_outputs_are_used_at_step_ends_only():
    # the marked fusion adds 1000 to every output it computes: only the step-end samples show
    # it; the window start and the located event points evaluate the outputs themselves
    kw = dict(method="rk4", dt=0.01, events=True, every=1, t_transient=0.5)
    sep = integrate(bouncer, [0.0, 1.0], BOUNCER_P, (0.0, 10.0), **kw)
    mark = integrate(_with_fused(bouncer, 1000.0), [0.0, 1.0], BOUNCER_P, (0.0, 10.0), **kw)
    np.testing.assert_array_equal(mark.y, sep.y)  # the rhs part is the rhs
    shift = mark.out - sep.out
    marked = np.all(shift == 1000.0, axis=1)
    assert not marked[0] and np.all(shift[~marked] == 0.0)
    # unmarked besides the start: each located switch, observed at the end of the step located
    # on it and at the nudged point just across
    assert sep.n_located > 0 and (~marked).sum() == 1 + 2 * sep.n_located
    np.testing.assert_allclose(mark.t[~marked][1:], np.repeat(sep.event_t, 2), rtol=0,
                               atol=1e-9)
