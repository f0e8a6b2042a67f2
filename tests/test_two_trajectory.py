"""Two-trajectory lambda_1 (pipsym.dynamics.two_trajectory) and the block-average statistics
(pipsym.dynamics.statistics), against analytic references."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from pipsym.dynamics.statistics import block_average, blocking, mean_and_stderr, running_mean
from pipsym.dynamics.two_trajectory import two_trajectory
from pipsym.kernels import load
from pipsym.validation import ParameterError

sys.path.insert(0, str(Path(__file__).parent))
from toy_kernels import harmonic, lorenz  # noqa: E402

LORENZ = (10.0, 28.0, 8.0 / 3.0)


def _ar1(phi: float, n: int, rng: np.random.Generator) -> np.ndarray:
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0] / math.sqrt(1.0 - phi**2)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


# ------------------------------------------------------------------------------------------
# statistics


def test_blocking_recovers_the_ar1_standard_error():
    """AR(1), x_i = phi x_{i-1} + e_i: the standard error of the mean is
    sqrt(var / n (1 + phi) / (1 - phi)), 4.4x the naive one at phi = 0.9."""
    rng = np.random.default_rng(3)
    n, phi = 2**15, 0.9
    exact = math.sqrt(1.0 / (1.0 - phi**2) / n * (1.0 + phi) / (1.0 - phi))
    est = [blocking(_ar1(phi, n, rng)) for _ in range(8)]
    ratio = np.median([e.stderr for e in est]) / exact
    assert 0.8 < ratio < 1.15
    assert all(e.independent for e in est)
    assert np.median([e.naive_stderr for e in est]) < 0.3 * exact
    assert all(e.block_size > 8 for e in est)


def test_blocking_of_independent_samples_stays_at_the_naive_error():
    x = np.random.default_rng(0).standard_normal(4096)
    b = blocking(x)
    assert b.independent and b.block_size == 1
    assert b.stderr == pytest.approx(x.std(ddof=1) / 64.0, rel=1e-12)
    assert b.mean == pytest.approx(x.mean(), rel=1e-12)


def test_blocking_flags_a_series_too_short_for_its_correlation():
    x = np.cumsum(np.random.default_rng(1).standard_normal(256))  # a random walk
    assert not blocking(x).independent


def test_block_average_and_columns_and_running_mean():
    rng = np.random.default_rng(2)
    x = rng.standard_normal((1024, 2)) + np.array([1.0, -2.0])
    ba = block_average(x[:, 0], n_blocks=16)
    means = x[:, 0].reshape(16, 64).mean(axis=1)
    assert ba.stderr == pytest.approx(means.std(ddof=1) / 4.0, rel=1e-12)
    m, se, ind = mean_and_stderr(x)
    np.testing.assert_allclose(m, x.mean(axis=0), rtol=1e-12)
    assert np.all(se > 0) and np.all(np.abs(m - [1.0, -2.0]) < 4 * se)
    w = rng.uniform(0.5, 2.0, 1024)
    r = running_mean(x, w)
    np.testing.assert_allclose(r[10], (w[:11, None] * x[:11]).sum(0) / w[:11].sum(), rtol=1e-12)
    with pytest.raises(ValueError, match="non-finite"):
        blocking(np.r_[np.zeros(20), np.nan])
    with pytest.raises(ValueError, match="n_blocks"):
        block_average(x[:, 0], n_blocks=2)


# ------------------------------------------------------------------------------------------
# two-trajectory lambda_1


def test_lorenz_lambda1():
    """Lorenz: lambda_1 = 0.9056 (Sprott 2003); the estimate and its blocked error bar."""
    r = two_trajectory(load(lorenz), LORENZ, [1.0, 1.0, 20.0], t_end=320.0, t_transient=20.0,
                       renorm_dt=0.5, method="dopri5", rtol=1e-9, atol=1e-11)
    assert r.independent and 0.003 < r.stderr < 0.05
    assert abs(r.lambda1 - 0.9056) < 3.0 * r.stderr
    assert r.running[-1] == pytest.approx(r.lambda1, rel=1e-12)
    assert r.n_intervals == 600 and r.reference.shape == (601, 3)


def test_stable_focus_gives_the_slowest_eigenvalue():
    """Lorenz at rho = 0.5: the origin attracts; near it the flow is linear and lambda_1 is the
    largest eigenvalue of J(0), (-(s + 1) + sqrt((s + 1)^2 - 4 s (1 - rho))) / 2 = -0.47506."""
    s, rho, b = 10.0, 0.5, 8.0 / 3.0
    exact = 0.5 * (-(s + 1.0) + math.sqrt((s + 1.0) ** 2 - 4.0 * s * (1.0 - rho)))
    r = two_trajectory(load(lorenz), (s, rho, b), [1e-3, -1e-3, 1e-3], t_end=60.0,
                       renorm_dt=1.0, d0=1e-9, method="rk4", dt=0.01)
    # the decay direction aligns within a few intervals: drop them
    assert np.mean(r.rates[10:]) == pytest.approx(exact, rel=1e-4)


def test_harmonic_oscillator_has_zero_exponent():
    """x'' = -4 x: the flow map is a bounded linear map (singular values within [1/2, 2]), so
    the finite-time exponent is bounded by log(4) / T; also a kernel without METADATA."""
    T = 100.0
    r = two_trajectory(load(harmonic), [2.0], [1.0, 0.0], t_end=T, renorm_dt=0.5,
                       method="rk4", dt=1e-2)
    assert abs(r.lambda1) < math.log(4.0) / T


def test_bad_input_is_named():
    k = load(lorenz)
    with pytest.raises(ValueError, match="d0"):
        two_trajectory(k, LORENZ, t_end=10.0, d0=0.0)
    with pytest.raises(ValueError, match="renorm_dt"):
        two_trajectory(k, LORENZ, t_end=10.0, renorm_dt=-1.0)
    with pytest.raises(ValueError, match="t_end"):
        two_trajectory(k, LORENZ, t_end=5.0, t_transient=5.0)
    with pytest.raises(ValueError, match="needs dt"):
        two_trajectory(k, LORENZ, t_end=10.0, method="rk4")
    with pytest.raises(ParameterError, match="sigma"):
        two_trajectory(k, {"sigma": math.inf}, t_end=10.0)
    with pytest.raises(ValueError, match="direction"):
        two_trajectory(k, LORENZ, t_end=10.0, direction=[0.0, 0.0, 0.0])
