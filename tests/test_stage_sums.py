"""The unrolled stage sums (pipsym.integrate.stage_sums) against the generic loops: bit for bit,
for every built-in method, every row, the error estimate, and vector lengths from 1 to 45."""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest

from pipsym.integrate import stage_sums as S
from pipsym.integrate.methods import explicit_stages
from pipsym.integrate.tableaus import METHODS, UNROLLED
from pipsym.integrate.tangent_step import fused_stages


@numba.njit
def _rows(y, h, T, K, out_fast, out_generic):
    s = T.shape[1] - 1
    for i in range(1, s + 1):
        S.combine(y, h, T, i, K, i, out_fast[i - 1])
        S.combine_generic(y, h, T, i, K, i, out_generic[i - 1])


@numba.njit
def _errors(T, h, K, fast, generic, generic_rows, e3):
    S.embedded_error(T, h, K, fast)
    S._error_generic(T, h, K, generic, None)  # component by component
    S._error_generic(T, h, K, generic_rows, e3)  # a row of K at a time


@pytest.mark.parametrize("name", [m.name for m in UNROLLED])
@pytest.mark.parametrize("n", [1, 3, 12, 45])
def test_unrolled_sums_are_the_generic_ones_bit_for_bit(name, n):
    T = METHODS[name].packed()
    s = T.shape[1] - 1
    assert T[0, s] == [m.name for m in UNROLLED].index(name) + 1  # the tag
    rng = np.random.default_rng(n)
    y = rng.normal(size=n)
    K = rng.normal(size=(s + 1, n)) * 10.0 ** rng.integers(-8, 8, size=(s + 1, 1))
    for h in (0.1, 1.3e-7, 17.0):
        fast, generic = np.full((s, n), np.nan), np.full((s, n), np.nan)
        _rows(y, h, T, K, fast, generic)
        assert np.array_equal(fast, generic)
        # and they are the sums: y + h sum_j a_ij K_j
        A = T[1:s + 1, :s]
        assert np.allclose(fast, y + h * A @ K[:s], rtol=1e-12, atol=1e-12 * np.abs(K).max())
        e = [np.full(n, np.nan) for _ in range(3)]
        _errors(T, h, K, *e, np.zeros(n))
        assert np.array_equal(e[0], e[1]) and np.array_equal(e[0], e[2])


def test_other_tableaus_take_the_generic_loops():
    """A user's method (any changed coefficient) and Rosenbrock layouts carry no tag."""
    mine = dataclasses.replace(METHODS["dopri5"], name="mine")
    T = mine.packed()
    assert T[0, -1] == 0.0
    assert METHODS["rodas5p"].packed()[0, METHODS["rodas5p"].stages] == 0.0
    n = 5
    rng = np.random.default_rng(0)
    y, K = rng.normal(size=n), rng.normal(size=(T.shape[1], n))
    fast, generic = np.zeros((T.shape[1] - 1, n)), np.zeros((T.shape[1] - 1, n))
    _rows(y, 0.3, T, K, fast, generic)
    assert np.array_equal(fast, generic)
    Tb = METHODS["dopri5"].packed()
    Tb[2, 1] += 1e-3  # a wrong coefficient under the dopri5 tag would be ignored: not the case
    _rows(y, 0.3, Tb, K, fast, generic)
    assert not np.array_equal(fast[1], generic[1])  # the tag runs dopri5's own coefficients


def test_generated_source_is_deterministic():
    src = S.generated_source()
    assert src == S.generated_source()
    for i in range(1, len(UNROLLED) + 1):
        assert f"def _rows_{i}(" in src and f"def _error_{i}(" in src
    assert "_mix(e5, e3 * h)" in src  # DOP853's mixed estimate


@numba.njit
def _stages(rhs, T, Tg, y, h, p, K, Kg, Y, Yg, ynew, ynew_g):
    explicit_stages(rhs, T, 0.3, y, h, p, K, Y, ynew)  # tagged: straight-line
    explicit_stages(rhs, Tg, 0.3, y, h, p, Kg, Yg, ynew_g)  # untagged: the generic loop


@numba.njit
def _fused(rhs_jvp, T, y, h, p, K, Y, ynew, PhiF, PhinF, KPF, trw):
    n = y.shape[0]
    k = PhiF.shape[0] // n
    fused_stages(rhs_jvp, T, 0.3, y, h, p, K, Y, ynew, PhiF, PhinF, PhinF.reshape(n, k), KPF,
                 KPF.reshape(KPF.shape[0], n, k), trw)


@pytest.mark.parametrize("name", [m.name for m in UNROLLED])
def test_straight_line_stages_are_the_generic_loops_bit_for_bit(name):
    """methods.explicit_stages and tangent_step.fused_stages: a built-in tableau runs the
    generated straight-line stages; the same tableau untagged runs the generic loops."""
    from pathlib import Path

    from pipsym.kernels import load

    lorenz = load(Path(__file__).resolve().parent.parent / "examples" / "generated" / "lorenz.py")
    mod, p = lorenz.module, np.array([10.0, 28.0, 8.0 / 3.0])
    T = METHODS[name].packed()
    Tg = T.copy()
    Tg[0, -1] = 0.0
    s, n = T.shape[1] - 1, 3
    y = np.array([1.0, -2.0, 20.0])
    K = np.zeros((s + 1, n))
    mod.rhs(0.3, y, p, K[0])
    Kg = K.copy()
    Y, Yg, ynew, ynew_g = np.zeros((s, n)), np.zeros((s, n)), np.zeros(n), np.zeros(n)
    _stages(mod.rhs, T, Tg, y, 0.01, p, K, Kg, Y, Yg, ynew, ynew_g)
    assert np.array_equal(K, Kg) and np.array_equal(Y, Yg) and np.array_equal(ynew, ynew_g)
    out = []
    for tab in (T, Tg):
        Kf, Yf, yf = np.zeros((s + 1, n)), np.zeros((s, n)), np.zeros(n)
        mod.rhs(0.3, y, p, Kf[0])
        PhiF = np.eye(n).reshape(-1).copy()
        KPF = np.zeros((s + 1, n * n))
        trw = np.zeros(7)
        trw[3] = mod.rhs_jvp(0.3, y, p, PhiF.reshape(n, n), np.zeros(n), KPF[0].reshape(n, n))
        PhinF = np.zeros(n * n)
        _fused(mod.rhs_jvp, tab, y, 0.01, p, Kf, Yf, yf, PhiF, PhinF, KPF, trw)
        out.append((Kf, Yf, yf, PhinF, KPF, trw))
    for a, b in zip(*out, strict=True):
        assert np.array_equal(a, b)
    assert out[0][5][2] == 1.0 and np.array_equal(out[0][2], ynew)  # ready; the state's step
