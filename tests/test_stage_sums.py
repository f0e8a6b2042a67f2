"""The unrolled stage sums (pipsym.integrate.stage_sums) against the generic loops: bit for bit,
for every built-in method, every row, the error estimate, and vector lengths from 1 to 45."""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest

from pipsym.integrate import stage_sums as S
from pipsym.integrate.tableaus import METHODS, UNROLLED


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
