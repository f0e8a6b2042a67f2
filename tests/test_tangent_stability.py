"""The stability guard of fixed-step tangent runs (pipsym.integrate.tangent_stability).

References: the analytic stability boundaries of RK4 (the real root of x^3 - 4x^2 + 12x - 24 on
the negative real axis, 2 sqrt 2 on the imaginary one), the order conditions (R(z) = e^z +
O(z^(p+1))), linear equations whose eigenvalue is known exactly, and on the PIP the
DOPRI5 spectrum of the same window (the guard must fire where RK4's exponents are wrong and stay
silent where they are right).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from pipsym.integrate import METHODS
from pipsym.integrate.tangent import (
    TangentStabilityError,
    TangentStabilityWarning,
    tangent,
)
from pipsym.integrate.tangent_stability import N_ANGLES, boundary_table, stability_polynomial
from tests.toy_kernels import harmonic
from tests.toy_kernels import prothero_robinson as linear_stiff

RK4_REAL = float(max(r.real for r in np.roots([1, -4, 12, -24]) if abs(r.imag) < 1e-12))


def test_stability_polynomials_and_boundaries_from_the_tableaus():
    for name, order in (("rk4", 4), ("dopri5", 5), ("dop853", 8)):
        g = stability_polynomial(METHODS[name])
        assert np.allclose(g[:order + 1], [1 / math.factorial(j) for j in range(order + 1)],
                           rtol=1e-12)  # R(z) = e^z + O(z^(p+1)): the order conditions
        table = boundary_table(METHODS[name])
        R = np.polynomial.Polynomial(g)
        thetas = np.linspace(0.5 * math.pi, math.pi, N_ANGLES)
        # |R| = 1 on the tabulated boundary, > 1 just beyond it
        assert np.allclose(np.abs(R(table * np.exp(1j * thetas))), 1.0, atol=1e-9)
        assert np.all(np.abs(R(1.001 * table * np.exp(1j * thetas))) > 1.0)
    assert stability_polynomial(METHODS["dopri5"])[6] == pytest.approx(1 / 600, rel=1e-12)
    rk4 = boundary_table(METHODS["rk4"])
    assert rk4[-1] == pytest.approx(RK4_REAL, rel=1e-10)  # 2.7853
    assert rk4[0] == pytest.approx(2 * math.sqrt(2), rel=1e-10)


def _run(kernel, p, dt, span=0.2, **kw):
    return tangent(kernel, [1.0, 0.0][:len(kernel.STATE_NAMES)], p, (0.0, span), method="rk4",
                   dt=dt, events=False, saltation=False, renorm_dt=0.05, **kw)


@pytest.mark.parametrize("kernel, p, boundary, eigenvalue", [
    (linear_stiff, [-1000.0, 1.0], RK4_REAL / 1000.0, -1000.0),  # y' = -a (y - g(t)) + g'
    (harmonic, [1000.0], 2 * math.sqrt(2) / 1000.0, 1000j),  # J = [[0, 1], [-w^2, 0]]
], ids=["real-axis", "imaginary-axis"])
def test_rk4_flagged_just_above_the_boundary_and_not_just_below(kernel, p, boundary,
                                                                eigenvalue):
    """On the real axis (the stiff linear equation) and on the imaginary one (the oscillator,
    whose raw Gershgorin bound w^2 is 1000 times its spectral radius: balanced first)."""
    below = _run(kernel, p, 0.98 * boundary, stability="ignore")
    assert below.n_unstable == 0 and below.n_stability_checks > 10
    assert below.stability_ratio == pytest.approx(0.98, rel=1e-6)
    with pytest.warns(TangentStabilityWarning, match="leaves the method's stability region"
                      ) as rec:
        above = _run(kernel, p, 1.02 * boundary)
    assert above.n_unstable == above.n_stability_checks > 10
    assert above.stability_ratio == pytest.approx(1.02, rel=1e-6)
    assert above.stability_eigenvalue == pytest.approx(eigenvalue, rel=1e-9, abs=1e-6)
    text = str(rec[0].message)
    assert f"dt = {1.02 * boundary:.4g}" in text
    assert f"largest stable dt there is about {boundary:.3g}" in text
    assert "stability region" in above.message
    with pytest.raises(TangentStabilityError, match="stability region"):
        _run(kernel, p, 1.02 * boundary, stability="raise")
    off = _run(kernel, p, 1.02 * boundary, stability="ignore", stability_every=0)
    assert off.n_stability_checks == 0 and math.isnan(off.stability_ratio)


def test_the_trace_identity_flags_an_unresolved_stable_step():
    """Just inside the region the RK4 step is stable but far from e^(h lambda) (R(-2.73) = 0.93
    per step for a decay of e^-2.73 = 0.065): the stability flag stays off, the trace identity
    (k = n) reports the wrong volume contraction; at dt a / 10 it does not."""
    a = 1000.0
    h = 0.98 * RK4_REAL / a
    with pytest.warns(TangentStabilityWarning) as rec:
        r = _run(linear_stiff, [-a, 1.0], h, span=64 * h)
    assert r.n_unstable == 0 and r.n_steps == 64
    assert "trace identity" in str(rec[0].message) and "stability region" not in str(
        rec[0].message)
    R = np.polynomial.Polynomial(stability_polynomial(METHODS["rk4"]))
    # per step log|R(h lambda)| where the flow has h lambda
    assert r.trace_gap == pytest.approx(math.log(abs(R(-a * h))) / h + a, rel=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", TangentStabilityWarning)
        fine = _run(linear_stiff, [-a, 1.0], 0.1 / a)
    assert abs(fine.trace_gap) < 1e-2 * a and fine.stability_ratio < 0.1


@pytest.fixture(scope="module")
def pip_settled():
    from tests.test_lyapunov_pip import T_START, _settled

    return T_START, {drive: _settled(drive) for drive in (2.5, 1.04)}


def test_pip_region_ii_rk4_is_flagged_region_i_and_dopri5_are_not(pip_settled):
    """Fig. 8's region II (2.5 Omega_ld): during the impacts of a stick phase the stick mode's
    eigenvalue reaches ~ -7e4, 6 times RK4's boundary at dt = 2.5e-4 (where RK4's lambda_1 is
    off by a factor of ~10 against DOPRI5's). Region I (1.04 Omega_ld): |lambda| < 1e3, never
    flagged. DOPRI5 is error-controlled: never checked, and its trace identity holds."""
    t0, settled = pip_settled
    k, p, y = settled[2.5]
    with pytest.warns(TangentStabilityWarning, match="dt = 0.00025") as rec:
        r2 = tangent(k, y, p, (t0, t0 + 1.0), method="rk4", dt=2.5e-4, n_vectors=1,
                     renorm_dt=0.5)
    assert r2.n_unstable > 0 and r2.stability_ratio > 3.0
    assert t0 < r2.stability_t < t0 + 1.0
    assert r2.stability_eigenvalue.real < -2e4  # the stick mode during an impact
    assert "largest stable dt" in str(rec[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error", TangentStabilityWarning)
        d2 = tangent(k, y, p, (t0, t0 + 1.0), method="dopri5", renorm_dt=0.5)
        k1, p1, y1 = settled[1.04]
        r1 = tangent(k1, y1, p1, (t0, t0 + 1.0), method="rk4", dt=2.5e-4, n_vectors=1,
                     renorm_dt=0.5)
    assert d2.n_stability_checks == 0 and math.isnan(d2.stability_ratio)
    assert abs(d2.trace_gap) < 1e-4  # per unit time, of an identity ~ -370
    assert r1.n_unstable == 0 and r1.n_stability_checks > 900 and r1.stability_ratio < 0.5
    assert d2.exponents[0] < 0.2 * r2.exponents[0]


def test_cli_prints_the_guard(capsys):
    from pipsym.cli import main

    assert main(["lyapunov", linear_stiff.__file__, "--t-end", "0.2",
                 "--dt", str(1.02 * RK4_REAL / 1000.0), "--param", "lam=-1000",
                 "--renorm-dt", "0.05"]) == 0
    text = capsys.readouterr().out
    assert "stability: max h |lambda| / boundary = 1.02" in text
    assert "WARNING: tangent run: rk4 with dt = " in text
