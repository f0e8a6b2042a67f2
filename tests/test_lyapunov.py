"""Lyapunov spectra (pipsym.lyapunov) against literature values, exact values and an
independent estimate; error bars from block averages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pipsym.dynamics.lyapunov import lyapunov
from pipsym.integrate import integrate
from tests.toy_kernels import coulomb_forced, damping_jump

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "generated"


@pytest.fixture(scope="module")
def lorenz_rk4():
    return lyapunov(EXAMPLES / "lorenz.py", t_end=4020.0, t_transient=20.0, method="rk4",
                    dt=0.01)


@pytest.fixture(scope="module")
def lorenz_dop853():
    return lyapunov(EXAMPLES / "lorenz.py", t_end=4020.0, t_transient=20.0, method="dop853",
                    rtol=1e-9, atol=1e-11)


@pytest.mark.parametrize("run, det_error", [("lorenz_rk4", 2e-5), ("lorenz_dop853", 1e-9)])
def test_lorenz_spectrum(run, det_error, request):
    """Lorenz (10, 28, 8/3): (0.9056, 0, -14.5723) (Sprott 2003) within 1 % / 0.01, by RK4
    and by DOP853 (its 12 stages taken by the tangent vectors, its mixed error estimate
    controlling them)."""
    res = request.getfixturevalue(run)
    lam = res.exponents
    assert lam[0] == pytest.approx(0.9056, rel=0.01)
    assert abs(lam[1]) < 0.01
    assert lam[2] == pytest.approx(-14.5723, rel=0.01)
    assert np.all(res.stderr < 0.02) and np.all(res.stderr > 0)
    # the trace identity: tr J = -(sigma + 1 + beta) everywhere
    total, identity = res.trace_check
    assert identity == pytest.approx(-(10 + 1 + 8 / 3), rel=1e-9)
    assert total == pytest.approx(identity, rel=det_error)  # RK4's det error at dt = 0.01
    # the running estimate ends at the result
    assert np.allclose(res.running[-1], lam)


def test_rk4_dopri5_and_dop853_agree_within_the_stated_error(lorenz_rk4, lorenz_dop853):
    d = lyapunov(EXAMPLES / "lorenz.py", t_end=4020.0, t_transient=20.0, method="dopri5",
                 rtol=1e-9, atol=1e-11)
    for other in (lorenz_rk4, lorenz_dop853):
        err = np.hypot(d.stderr, other.stderr)
        assert np.all(np.abs(d.exponents - other.exponents) < 4 * err + 1e-3), (
            d.exponents, other.exponents, err)


def test_lorenz_stable_fixed_point_with_dopri5():
    """Lorenz at rho = 10: the orbit settles on a fixed point (on the plane of its own section
    event), so the exponents are the real parts of J's eigenvalues there (computed here), the
    complex pair's twice. Adaptive steps grow once the state has settled; without the tangent
    vectors in the error control the exponents come out near 0."""
    s, rho, b = 10.0, 10.0, 8.0 / 3.0
    xf = math.sqrt(b * (rho - 1.0))
    J = np.array([[-s, s, 0.0], [1.0, -1.0, -xf], [xf, xf, -b]])
    exact = np.sort(np.linalg.eigvals(J).real)[::-1]
    kw = dict(t_end=1020.0, t_transient=20.0, method="dopri5", rtol=1e-8, atol=1e-10)
    r = lyapunov(EXAMPLES / "lorenz.py", {"rho": rho}, [1.0, 1.0, 1.0], **kw)
    assert r.status == 0
    assert np.allclose(r.exponents, exact, rtol=0.01), (r.exponents, exact)
    plain = lyapunov(EXAMPLES / "lorenz.py", {"rho": rho}, [1.0, 1.0, 1.0],
                     error_control=False, **kw)
    assert plain.exponents[0] > 0.5 * exact[0]  # about 0: wrong


def test_rossler_spectrum():
    """Rossler (0.2, 0.2, 5.7): 0.0714, 0, -5.3943 (Sprott 2003)."""
    r = lyapunov(EXAMPLES / "rossler.py", t_end=10100.0, t_transient=100.0, method="rk4",
                 dt=0.02)
    lam, se = r.exponents, r.stderr
    assert abs(lam[0] - 0.0714) < max(4 * se[0], 0.004)
    assert abs(lam[1]) < 0.002
    assert lam[2] == pytest.approx(-5.3943, rel=0.005)


def test_piecewise_linear_oscillator_exact_exponents():
    """Damping jump at x = 0: both exponents equal log(mu) / period exactly."""
    p = [0.1, 1.0]
    r = lyapunov(damping_jump, p, [1.0, 0.0], t_end=200.0, method="rk4", dt=0.005)
    exact = damping_jump.exact_exponent(*p)
    assert r.n_saltations > 50
    assert np.abs(r.exponents - exact).max() < 3e-3


def test_dop853_and_dopri5_agree_through_switches():
    """The damping-jump oscillator (a saltation at every crossing of x = 0): DOP853 and DOPRI5
    at tight tolerances give the same finite-time exponents from the same start (the orbit is
    regular: the two runs do not separate), both near the exact rate."""
    p = [0.1, 1.0]
    kw = dict(t_end=200.0, rtol=1e-10, atol=1e-12)
    r8 = lyapunov(damping_jump, p, [1.0, 0.0], method="dop853", **kw)
    r5 = lyapunov(damping_jump, p, [1.0, 0.0], method="dopri5", **kw)
    assert r8.n_saltations == r5.n_saltations > 50
    assert r8.n_steps < r5.n_steps / 3  # the higher order takes longer steps
    assert np.abs(r8.exponents - r5.exponents).max() < 1e-6
    assert np.abs(r8.exponents - damping_jump.exact_exponent(*p)).max() < 3e-3


def test_saltation_matters_for_the_exponents():
    """Forced Coulomb friction (det S != 1): with saltation the exponents equal the Floquet
    exponents from central differences of a tightly integrated period map (independent of the
    tangent code); without it they do not."""
    P = coulomb_forced
    p = np.array([0.05, 0.1, 1.0, 0.8])
    T = 2 * math.pi / p[3]
    t0 = 60.3 * T
    y = integrate(P, [0.0, 0.0], p, (0.0, t0), method="dopri5", rtol=1e-12, atol=1e-14,
                  max_samples=0).y_final

    def period(y0):
        return integrate(P, y0, p, (t0, t0 + T), method="dopri5", rtol=1e-13, atol=1e-15,
                         max_samples=0).y_final

    h = 1e-5
    fd = np.column_stack([(period(y + h * e) - period(y - h * e)) / (2 * h) for e in np.eye(2)])
    floquet = np.sort(np.log(np.abs(np.linalg.eigvals(fd))) / T)[::-1]
    kw = dict(t_transient=t0, t_end=t0 + 40 * T, method="rk4", dt=T / 2000)
    with_s = lyapunov(P, p, y, **kw)
    without = lyapunov(P, p, y, saltation=False, **kw)
    assert np.abs(with_s.exponents - floquet).max() < 2e-3
    assert np.abs(without.exponents - floquet).max() > 0.01
    assert with_s.exponents.sum() == pytest.approx(floquet.sum(), abs=1e-4)


def test_to_xarray_and_arguments(lorenz_rk4):
    ds = lorenz_rk4.to_xarray()
    assert list(ds["exponent"].values) == list(lorenz_rk4.exponents)
    assert ds["running"].shape == (len(lorenz_rk4.t_running), 3)
    assert ds.attrs["method"] == "rk4"
    with pytest.raises(ValueError, match="t_transient"):
        lyapunov(EXAMPLES / "lorenz.py", t_end=10.0, t_transient=20.0, dt=0.01)
    one = lyapunov(EXAMPLES / "lorenz.py", t_end=50.0, n_exponents=1, dt=0.01)
    assert one.exponents.shape == (1,) and one.trace_check is None


def test_cli_command(capsys, tmp_path):
    from pipsym.cli import main

    out = tmp_path / "lyap.nc"
    assert main(["lyapunov", str(EXAMPLES / "lorenz.py"), "--t-end", "20", "--dt", "0.01",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "lambda_1 = +" in text and "lambda_3 = -" in text and out.is_file()
    assert main(["lyapunov", str(EXAMPLES / "lorenz.py"), "--t-end", "5",
                 "--param", "nope=1"]) == 2
    assert "nope" in capsys.readouterr().err


def test_last_exponent_from_the_trace_identity():
    """k = n: lambda_n from int tr J + sum log|det S| minus the QR's others (the default) is
    closer to a tight reference than log R_nn at a loose tolerance, on the riser with its wake
    (a stable limit cycle: the finite-time exponents are a deterministic number); the other
    exponents are the QR's, bit for bit, and the interval contractions add up to the run's."""
    from pipsym.pip import single_riser_groups

    p = np.asarray(single_riser_groups(Ur=6.0).to_array(), dtype=float)
    kw = dict(t_end=300.0, t_transient=100.0, method="dop853", renorm_dt=1.0)
    ref = lyapunov("riser_viv", p, rtol=1e-11, atol=1e-13, last_from_trace=False, **kw)
    trace = lyapunov("riser_viv", p, rtol=1e-3, atol=1e-5, **kw)
    qr = lyapunov("riser_viv", p, rtol=1e-3, atol=1e-5, last_from_trace=False, **kw)
    assert trace.options["last_from_trace"] and not qr.options["last_from_trace"]
    assert np.array_equal(trace.exponents[:-1], qr.exponents[:-1])
    err_trace = np.abs(trace.exponents - ref.exponents).max()
    err_qr = np.abs(qr.exponents - ref.exponents).max()
    assert err_trace < err_qr / 5, (err_trace, err_qr)
    # the sum is the identity's side; trace_check still compares the QR's own sum
    total, identity = trace.trace_check
    assert trace.exponents.sum() == pytest.approx(identity, rel=1e-12)
    assert total == pytest.approx(qr.exponents.sum(), rel=1e-12)
    # the recorded contractions add up to the run's (one QR record per interval)
    r = tangent_run_of("riser_viv", p, trace)
    assert np.sum(r.contraction) == pytest.approx(r.trace_integral + r.log_det_saltation,
                                                  rel=1e-12)


def tangent_run_of(kernel, p, res):
    """The tangent run behind a lyapunov result (its window, from the family's default state
    advanced over the transient, at rtol 1e-3)."""
    from pipsym.integrate.tangent import tangent
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    k = load(kernel)
    y0 = family_of(k).default_state(k, p)
    y = integrate(k.module, y0, p, (0.0, res.t_transient), method=res.method, rtol=1e-3,
                  atol=1e-5, max_samples=0).y_final
    return tangent(k.module, y, p, (res.t_transient, res.t_end), method=res.method,
                   rtol=1e-3, atol=1e-5, renorm_dt=1.0)
