"""The generated stage sums (pipsym.integrate.stage_sums) against the generic loops: bit for bit,
for every built-in method: the error estimate at vector lengths 1 to 45, and the tangent loop's
fused trial (state and tangent stages with rhs_jvp) on Lorenz with 1 and 3 tangent vectors."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numba
import numpy as np
import pytest

from pipsym.integrate import stage_sums as S
from pipsym.integrate.tableaus import METHODS, UNROLLED
from pipsym.integrate.tangent_step import fused_stages
from pipsym.kernels import load

LORENZ = Path(__file__).resolve().parent.parent / "examples" / "generated" / "lorenz.py"


@numba.njit
def _errors(T, h, K, fast, generic, generic_rows, e3):
    S.embedded_error(T, h, K, fast)
    S._error_generic(T, h, K, generic, None)  # component by component
    S._error_generic(T, h, K, generic_rows, e3)  # a row of K at a time


@numba.njit
def _fused(rhs_jvp, T, y, h, p, K, Y, ynew, PhiF, PhinF, KPF, trw):
    n = y.shape[0]
    k = PhiF.shape[0] // n
    fused_stages(rhs_jvp, T, 0.3, y, h, p, K, Y, ynew, PhiF, PhinF, PhinF.reshape(n, k), KPF,
                 KPF.reshape(KPF.shape[0], n, k), trw)


def _fused_trial(T, k, h=0.01):
    """One fused trial of Lorenz from a fixed state with k tangent vectors: every output."""
    mod, p = load(LORENZ).module, np.array([10.0, 28.0, 8.0 / 3.0])
    s, n = T.shape[1] - 1, 3
    y = np.array([1.0, -2.0, 20.0])
    K, Y, ynew = np.zeros((s + 1, n)), np.zeros((s, n)), np.zeros(n)
    mod.rhs(0.3, y, p, K[0])
    PhiF = np.ascontiguousarray(np.eye(n)[:, :k] + 0.1).reshape(-1)
    KPF = np.zeros((s + 1, n * k))
    trw = np.zeros(7)
    trw[3] = mod.rhs_jvp(0.3, y, p, PhiF.reshape(n, k), np.zeros(n), KPF[0].reshape(n, k))
    PhinF = np.zeros(n * k)
    _fused(mod.rhs_jvp, T, y, h, p, K, Y, ynew, PhiF, PhinF, KPF, trw)
    return K, Y, ynew, PhinF, KPF, trw


def _untagged(T):
    U = T.copy()
    U[0, -1] = 0.0
    return U


@pytest.mark.parametrize("name", [m.name for m in UNROLLED])
@pytest.mark.parametrize("n", [1, 3, 12, 45])
def test_unrolled_error_estimates_are_the_generic_ones_bit_for_bit(name, n):
    T = METHODS[name].packed()
    s = T.shape[1] - 1
    assert T[0, s] == [m.name for m in UNROLLED].index(name) + 1  # the tag
    rng = np.random.default_rng(n)
    K = rng.normal(size=(s + 1, n)) * 10.0 ** rng.integers(-8, 8, size=(s + 1, 1))
    for h in (0.1, 1.3e-7, 17.0):
        e = [np.full(n, np.nan) for _ in range(3)]
        _errors(T, h, K, *e, np.zeros(n))
        assert np.array_equal(e[0], e[1]) and np.array_equal(e[0], e[2])
        if not name == "dop853":  # the plain estimate h sum_j (b_j - b_hat_j) K_j
            assert np.allclose(e[0], h * T[s + 1] @ K, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("name", [m.name for m in UNROLLED])
@pytest.mark.parametrize("k", [1, 3])
def test_straight_line_fused_trial_is_the_generic_loop_bit_for_bit(name, k):
    """tangent_step.fused_stages: a built-in tableau runs the generated straight-line trial;
    the same tableau untagged runs the generic stage loop."""
    T = METHODS[name].packed()
    fast, generic = _fused_trial(T, k), _fused_trial(_untagged(T), k)
    for a, b in zip(fast, generic, strict=True):
        assert np.array_equal(a, b)
    K, Y, ynew, _, _, trw = fast
    s = T.shape[1] - 1
    assert trw[2] == 1.0  # ready
    y0 = np.array([1.0, -2.0, 20.0])
    assert np.allclose(ynew, y0 + 0.01 * T[s, :s] @ K[:s], rtol=1e-13)  # y + h sum_i b_i k_i
    assert np.allclose(Y[1], y0 + 0.01 * T[1, 0] * K[0], rtol=1e-13)


def test_other_tableaus_take_the_generic_loops():
    """A user's method (any changed coefficient) and Rosenbrock layouts carry no tag; a tag
    runs the built-in method's own coefficients, whatever the array says."""
    mine = dataclasses.replace(METHODS["dopri5"], name="mine")
    assert mine.packed()[0, -1] == 0.0
    assert METHODS["rodas5p"].packed()[0, METHODS["rodas5p"].stages] == 0.0
    T = METHODS["dopri5"].packed()
    T[2, 1] += 1e-3
    tagged, untagged = _fused_trial(T, 3), _fused_trial(_untagged(T), 3)
    assert not np.array_equal(tagged[1][2], untagged[1][2])  # stage 2's state


def test_generated_source_is_deterministic():
    src = S.generated_source()
    assert src == S.generated_source()
    for i in range(1, len(UNROLLED) + 1):
        assert f"def _fused_{i}(" in src and f"def _error_{i}(" in src
    assert "_mix(e5, e3 * h)" in src  # DOP853's mixed estimate
