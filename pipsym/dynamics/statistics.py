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


def _series(x: np.ndarray | list[float], name: str, minimum: int) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {a.shape}")
    if a.size < minimum:
        raise ValueError(f"{name} needs at least {minimum} samples, got {a.size}")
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
    if not 0.0 < alpha < 0.5:
        raise ValueError(f"alpha = {alpha!r} is out of range: allowed (0, 0.5)")
    if int(min_blocks) < 4:
        raise ValueError(f"min_blocks = {min_blocks!r} is out of range: allowed >= 4")
    a = _series(x, "x", 2 * int(min_blocks))
    mean = float(a.mean())
    var, gam, nb = [], [], []
    level = a
    while level.size >= int(min_blocks):
        d = level - level.mean()
        var.append(float(np.dot(d, d)) / level.size)
        gam.append(float(np.dot(d[:-1], d[1:])) / level.size)
        nb.append(level.size)
        if level.size % 2:
            level = level[1:]
        level = 0.5 * (level[0::2] + level[1::2])
    var_a, gam_a, nb_a = np.array(var), np.array(gam), np.array(nb, dtype=np.int64)
    se = np.sqrt(var_a / np.maximum(nb_a - 1, 1))
    naive = float(se[0])
    if var_a[0] == 0.0:
        return BlockEstimate(mean, 0.0, 0.0, 0.0, int(nb_a[0]), 1, True, se)
    ratio = np.divide(gam_a, var_a, out=np.zeros_like(gam_a), where=var_a > 0)
    terms = nb_a * ratio**2
    m_stat = np.cumsum(terms[::-1])[::-1]
    passed = np.flatnonzero(m_stat < _chi2_thresholds(float(alpha), len(terms)))
    k = int(passed[0]) if passed.size else len(terms) - 1
    # the coarsest level has too few blocks for the test to have power: a plateau needs one
    # more level behind it
    independent = k < len(terms) - 1
    n_k = int(nb_a[k])
    err = float(se[k])
    return BlockEstimate(mean, err, err / math.sqrt(2.0 * max(n_k - 1, 1)), naive, n_k,
                         2**k, independent, se)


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
    if s.ndim != 2:
        raise ValueError(f"samples must have shape (n, k), got {s.shape}")
    est = [blocking(s[:, j], alpha=alpha, min_blocks=min_blocks) for j in range(s.shape[1])]
    return (np.array([e.mean for e in est]), np.array([e.stderr for e in est]),
            np.array([e.independent for e in est], dtype=bool))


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
