"""Error bars for time averages of correlated series: block averages and running estimates.

A Lyapunov exponent is the time average of a local growth rate: lambda = mean(r_i), where
r_i = log(|growth over interval i|) / tau_i is measured on consecutive renormalization intervals
(the Benettin/QR or the two-trajectory method). The r_i are correlated: a chaotic orbit lingers
near unstable sets, and the deviation vector takes a few intervals to forget its direction. The
naive standard error sigma / sqrt(n) then underestimates the real one, by the square root of
the integrated autocorrelation time.

*Blocking* (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461, 1989) replaces the series by the means
of pairs of neighbours, again and again. The mean stays the same; the naive standard error of
the blocked series grows with the block size until the blocks are longer than the correlation
time, and then stays on a plateau, which is the true standard error. The plateau is found
automatically by Jonsson's test (Phys. Rev. E 98, 043304, 2018): at blocking level k the
statistic

    M_k = sum_{j >= k} n_j (gamma_j / sigma_j^2)^2

(n_j blocks at level j, sigma_j^2 their variance, gamma_j their lag-1 autocovariance) is
chi-square distributed with (number of levels - k) degrees of freedom when the blocks from
level k on are independent. The first level where M_k is below the (1 - alpha) quantile is the
answer. If only the coarsest level passes (where the test has little power) or none does, the
blocks were never shown to be independent and the run is too short for an error bar
(``independent=False``: the estimate of the coarsest level is returned, flagged). Cost: O(n).

:func:`block_average` is the classical alternative with a fixed number of blocks (default 16)
and a check that consecutive block means are uncorrelated (|lag-1 autocorrelation| below
2 / sqrt(n_blocks), the 95 % band of white noise). :func:`running_mean` gives the running
estimate that a convergence plot shows.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy.stats import chi2

__all__ = [
    "BlockEstimate",
    "block_average",
    "blocking",
    "lag1_autocorrelation",
    "mean_and_stderr",
    "running_mean",
]


@dataclass(frozen=True)
class BlockEstimate:
    """A mean with a standard error from block averages.

    Attributes
    ----------
    mean : float
        The mean of all samples.
    stderr : float
        Standard error of the mean from the chosen blocking level.
    stderr_error : float
        The uncertainty of ``stderr`` itself, stderr / sqrt(2 (n_blocks - 1)).
    naive_stderr : float
        sigma / sqrt(n): what the error would be if the samples were independent.
    n_blocks, block_size : int
        The blocks the estimate comes from.
    independent : bool
        True when the blocks passed the independence test; False means the series is too short
        (relative to its correlation time) for a reliable error bar.
    level_stderr : ndarray
        Standard error at every blocking level (block sizes 1, 2, 4, ...): the
        Flyvbjerg-Petersen curve, flat on the plateau.
    """

    mean: float
    stderr: float
    stderr_error: float
    naive_stderr: float
    n_blocks: int
    block_size: int
    independent: bool
    level_stderr: np.ndarray


def _series(x: np.ndarray | list[float], name: str, minimum: int, ndim: int = 1
            ) -> np.ndarray:
    """``x`` as float64, checked: ``ndim`` dimensions (1: one series; 2: one per column), at
    least ``minimum`` samples along axis 0, all finite."""
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != ndim:
        raise ValueError(f"{name} must be " + ("one-dimensional" if ndim == 1 else
                                               "of shape (n, k)") + f", got shape {a.shape}")
    if a.shape[0] < minimum:
        raise ValueError(f"{name} needs at least {minimum} samples, got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has {int(np.sum(~np.isfinite(a)))} non-finite entries")
    return a


def lag1_autocorrelation(x: np.ndarray | list[float]) -> float:
    """Lag-1 autocorrelation sum((x_i - m)(x_{i+1} - m)) / sum((x_i - m)^2); 0 for a constant."""
    a = _series(x, "x", 2)
    d = a - a.mean()
    den = float(np.dot(d, d))
    return float(np.dot(d[:-1], d[1:]) / den) if den > 0 else 0.0


@functools.lru_cache(maxsize=256)
def _chi2_thresholds(alpha: float, n_levels: int) -> np.ndarray:
    """The (1 - alpha) quantiles of chi-square with n_levels, n_levels - 1, ..., 1 degrees of
    freedom (the independence test's thresholds; SciPy's ppf costs ~0.1 ms, so they are
    computed once per (alpha, number of levels) instead of once per series)."""
    q = chi2.ppf(1.0 - alpha, np.arange(n_levels, 0, -1))
    q.setflags(write=False)
    return q


def blocking(x: np.ndarray | list[float], *, alpha: float = 0.01, min_blocks: int = 8
             ) -> BlockEstimate:
    """Mean and standard error of a correlated series by automated blocking.

    Parameters
    ----------
    x : array_like, shape (n,)
        The series (e.g. local growth rates per renormalization interval), n >= 2 min_blocks.
    alpha : float
        Significance level of the independence test (Jonsson 2018), in (0, 0.5).
    min_blocks : int
        Blocking stops when fewer blocks would remain (>= 4).

    Returns
    -------
    BlockEstimate

    Notes
    -----
    At an odd length the first (oldest) element of the level is dropped before pairing, so any
    n works; the mean is always that of all n samples. A constant series has stderr 0.
    """
    _check_options(alpha, min_blocks)
    a = _series(x, "x", 2 * int(min_blocks))
    c = _blocked_columns(a[:, None], float(alpha), int(min_blocks))
    return BlockEstimate(float(c["mean"][0]), float(c["stderr"][0]),
                         float(c["stderr_error"][0]), float(c["naive"][0]),
                         int(c["n_blocks"][0]), int(c["block_size"][0]),
                         bool(c["independent"][0]), c["level_stderr"][:, 0])


@numba.njit(cache=True)
def _levels(a, min_blocks):
    """Per blocking level (while at least ``min_blocks`` blocks remain) and column of ``a``:
    the variance and the lag-1 autocovariance of the block means, and the number of blocks.
    An odd level drops its first block before pairing."""
    n, k = a.shape
    n_levels = 0
    m = n
    while m >= min_blocks:
        n_levels += 1
        m //= 2
    var = np.zeros((n_levels, k))
    gam = np.zeros((n_levels, k))
    nb = np.zeros(n_levels, dtype=np.int64)
    level = a.copy()
    m = n
    for lv in range(n_levels):
        nb[lv] = m
        for c in range(k):
            mu = 0.0
            for i in range(m):
                mu += level[i, c]
            mu /= m
            v = 0.0
            g = 0.0
            for i in range(m):
                d = level[i, c] - mu
                v += d * d
                if i > 0:
                    g += (level[i - 1, c] - mu) * d
            var[lv, c] = v / m
            gam[lv, c] = g / m
        first = m % 2
        m = (m - first) // 2
        for i in range(m):
            for c in range(k):
                level[i, c] = 0.5 * (level[first + 2 * i, c] + level[first + 2 * i + 1, c])
    return var, gam, nb


def _check_options(alpha: float, min_blocks: int) -> None:
    if not 0.0 < alpha < 0.5:
        raise ValueError(f"alpha = {alpha!r} is out of range: allowed (0, 0.5)")
    if int(min_blocks) < 4:
        raise ValueError(f"min_blocks = {min_blocks!r} is out of range: allowed >= 4")


def _blocked_columns(a: np.ndarray, alpha: float, min_blocks: int) -> dict[str, np.ndarray]:
    """:func:`blocking` of every column of the (n, k) array ``a`` at once: the levels of all
    columns in one compiled pass (:func:`_levels`), the test on them as array operations."""
    mean = a.mean(axis=0)
    var_a, gam_a, nb_a = _levels(np.ascontiguousarray(a), min_blocks)  # (levels, k)
    se = np.sqrt(var_a / np.maximum(nb_a - 1, 1)[:, None])
    ratio = np.divide(gam_a, var_a, out=np.zeros_like(gam_a), where=var_a > 0)
    terms = nb_a[:, None] * ratio**2
    m_stat = np.cumsum(terms[::-1], axis=0)[::-1]
    passed = m_stat < _chi2_thresholds(alpha, len(nb_a))[:, None]
    n_levels = len(nb_a)
    # the first passing level; none passing: the coarsest
    k = np.where(passed.any(axis=0), np.argmax(passed, axis=0), n_levels - 1)
    # the coarsest level has too few blocks for the test to have power: a plateau needs one
    # more level behind it
    independent = k < n_levels - 1
    constant = var_a[0] == 0.0  # a constant series: stderr 0 at level 0
    k = np.where(constant, 0, k)
    cols = np.arange(a.shape[1])
    err = np.where(constant, 0.0, se[k, cols])
    n_k = nb_a[k]
    return {"mean": mean, "stderr": err,
            "stderr_error": err / np.sqrt(2.0 * np.maximum(n_k - 1, 1)),
            "naive": np.where(constant, 0.0, se[0]), "n_blocks": n_k,
            "block_size": 2**k, "independent": independent | constant, "level_stderr": se}


def block_average(x: np.ndarray | list[float], n_blocks: int = 16) -> BlockEstimate:
    """Mean and standard error from ``n_blocks`` equal consecutive blocks.

    The standard error is std(block means, ddof=1) / sqrt(n_blocks); the blocks count as
    independent when the lag-1 autocorrelation of their means lies within 2 / sqrt(n_blocks)
    of zero. Leading samples that do not fill a block are dropped (for the error only).

    Parameters
    ----------
    x : array_like, shape (n,)
        The series, n >= n_blocks.
    n_blocks : int
        Number of blocks (>= 4).
    """
    nb = int(n_blocks)
    if nb < 4:
        raise ValueError(f"n_blocks = {n_blocks!r} is out of range: allowed >= 4")
    a = _series(x, "x", nb)
    size = a.size // nb
    means = a[a.size - nb * size:].reshape(nb, size).mean(axis=1)
    err = float(means.std(ddof=1) / math.sqrt(nb))
    independent = abs(lag1_autocorrelation(means)) <= 2.0 / math.sqrt(nb)
    naive = float(a.std(ddof=1) / math.sqrt(a.size))
    return BlockEstimate(float(a.mean()), err, err / math.sqrt(2.0 * (nb - 1)), naive, nb, size,
                         bool(independent), np.array([naive, err]))


def mean_and_stderr(samples: np.ndarray, *, alpha: float = 0.01, min_blocks: int = 8
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Column-wise :func:`blocking`: means, standard errors and independence flags.

    Parameters
    ----------
    samples : ndarray, shape (n, k)
        k series of n samples each (e.g. the per-interval log growth rates of k exponents).

    Returns
    -------
    mean, stderr : ndarray, shape (k,)
    independent : ndarray of bool, shape (k,)
    """
    s = np.asarray(samples, dtype=np.float64)
    if s.ndim == 1:
        s = s[:, None]
    _check_options(alpha, min_blocks)
    s = _series(s, "samples", 2 * int(min_blocks), ndim=2)
    c = _blocked_columns(s, float(alpha), int(min_blocks))
    return c["mean"], c["stderr"], c["independent"]


def running_mean(samples: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Running (cumulative) mean along axis 0: out[i] = sum_{j<=i} w_j x_j / sum_{j<=i} w_j.

    With ``weights`` the interval lengths tau_j and ``samples`` the rates r_j, this is the
    finite-time exponent sum(log growth) / elapsed time after each renormalization.
    """
    s = np.asarray(samples, dtype=np.float64)
    if s.ndim == 0 or s.shape[0] == 0:
        raise ValueError("samples must have at least one entry along axis 0")
    if weights is None:
        w = np.ones(s.shape[0])
    else:
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (s.shape[0],) or np.any(w <= 0) or not np.all(np.isfinite(w)):
            raise ValueError(f"weights must be {s.shape[0]} positive finite numbers")
    wb = w.reshape((-1,) + (1,) * (s.ndim - 1))
    return np.cumsum(wb * s, axis=0) / np.cumsum(wb, axis=0)
