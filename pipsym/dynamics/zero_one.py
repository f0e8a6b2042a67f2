"""The 0-1 test for chaos (Gottwald & Melbourne), a cheap cross-check of the Lyapunov exponent.

The test needs no phase-space reconstruction and no tangent dynamics: only a scalar observable
phi(j), j = 1..N, sampled along the orbit. It drives the Euclidean group with phi,

    p_c(n) = sum_{j<=n} phi(j) cos(j c),    q_c(n) = sum_{j<=n} phi(j) sin(j c),

for a frequency c in (0, pi). For regular dynamics (periodic or quasi-periodic) (p_c, q_c) stays
bounded; for chaotic dynamics it diffuses like a Brownian motion. The mean square displacement

    M_c(n) = < (p_c(j+n) - p_c(j))^2 + (q_c(j+n) - q_c(j))^2 >_j

therefore stays bounded or grows linearly in n. Following Gottwald & Melbourne, SIAM J. Appl.
Dyn. Syst. 8, 129 (2009) ("On the implementation of the 0-1 test for chaos"):

- the oscillating term that the mean of phi contributes is removed,
  D_c(n) = M_c(n) - (E phi)^2 (1 - cos nc) / (1 - cos c) (their modified displacement);
- the growth rate is measured by the *correlation method*, K_c = corr(n, D_c(n)) for
  n = 1..n_cut with n_cut = N / 10 (far more robust than the original log-log regression of
  Gottwald & Melbourne, Proc. R. Soc. A 460, 603, 2004);
- K_c is computed for many random c (default 100, uniform in (pi/5, 4 pi/5), away from the
  resonances at c = 0 and pi), and the result is the median K = median_c K_c, which discards
  the isolated resonant c at which a regular signal also gives K_c ~ 1.

K is close to 1 for chaos and close to 0 for regular dynamics; for finite N the values spread
by a few hundredths (e.g. K ~ 0.99 for the logistic map at r = 4 with N = 2000).

Choosing the sampling interval (the test is applied to samples, not to a continuous signal)
-------------------------------------------------------------------------------------------
Oversampling breaks the test. When a flow is sampled at a step much finer than its correlation
time, neighbouring samples are nearly equal, phi acts at the frequency c on a slowly varying
signal, and (p_c, q_c) describes large coherent arcs rather than a random walk within
n_cut = N / 10 samples: chaotic flows then give K well below 1, and K_c depends on c
(Gottwald & Melbourne 2009, sec. 4). Good choices:

- one sample per return: a Poincare section (for the PIP the section dy_r = 0 upward that the
  sweeps already record, i.e. one value of x_r per riser cycle) or a stroboscopic map at the
  drive period;
- for a uniformly sampled signal, a spacing near the first minimum of its autocorrelation
  (a quarter to a half of the dominant period); :func:`zero_one_flow` picks it that way.

:class:`ZeroOneResult` flags likely oversampling with two heuristic checks (P. Matthews'
z1test, 2009): the signal moves less than a tenth of its range per sample, or K_c falls by more
than 0.5 from the low to the high half of the c range. A few thousand samples are enough;
N >= 100 is required.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ZeroOneResult", "autocorrelation_spacing", "zero_one_flow", "zero_one_test"]

_C_CHUNK = 16


@dataclass(frozen=True)
class ZeroOneResult:
    """Result of the 0-1 test.

    Attributes
    ----------
    K : float
        median_c K_c: ~1 chaotic, ~0 regular.
    K_c : ndarray
        The correlation coefficient for every c.
    c : ndarray
        The frequencies c used.
    n_samples, n_cut : int
        Length of the series and the largest displacement n used.
    oversampled : bool
        A heuristic warning that the series is probably oversampled (module docstring).
    """

    K: float
    K_c: np.ndarray
    c: np.ndarray
    n_samples: int
    n_cut: int
    oversampled: bool

    @property
    def chaotic(self) -> bool:
        """K > 0.5 (the usual reading; look at K itself near the threshold)."""
        return self.K > 0.5


def _displacement(phi: np.ndarray, c: np.ndarray, n_cut: int) -> np.ndarray:
    """M_c(n), n = 1..n_cut, for every c (rows), by FFT correlation of z = p + i q.

    |z(j+n) - z(j)|^2 = |z(j+n)|^2 + |z(j)|^2 - 2 Re(z(j+n) conj z(j)), averaged over
    j = 1..N-n: the squares by cumulative sums, the cross term as the (linear, zero-padded)
    autocorrelation of z. O(N log N) per c instead of O(N n_cut).
    """
    N = phi.size
    j = np.arange(1, N + 1)
    n = np.arange(1, n_cut + 1)
    z = np.cumsum(phi[None, :] * np.exp(1j * c[:, None] * j[None, :]), axis=1)
    a2 = np.abs(z) ** 2
    cum = np.concatenate([np.zeros((c.size, 1)), np.cumsum(a2, axis=1)], axis=1)
    head = cum[:, N - n]                 # sum_{j < N-n} |z_j|^2
    tail = cum[:, N][:, None] - cum[:, n]  # sum_{j >= n} |z_j|^2
    size = 1 << int(math.ceil(math.log2(2 * N)))
    Z = np.fft.fft(z, size, axis=1)
    cross = np.fft.ifft(Z * np.conj(Z), axis=1)[:, n].real  # sum_j z_{j+n} conj z_j
    return (head + tail - 2.0 * cross) / (N - n)[None, :]


def _corr_rows(x: np.ndarray, Y: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Correlation coefficient of x with every row of Y.

    A row whose spread is at rounding level relative to ``scale`` (the size of M_c before the
    oscillating term was removed, e.g. for a constant signal) has no trend: K_c = 0.
    """
    xd = x - x.mean()
    Yd = Y - Y.mean(axis=1, keepdims=True)
    spread = np.sqrt(np.sum(Yd * Yd, axis=1) / x.size)
    den = np.sqrt(np.dot(xd, xd)) * np.sqrt(np.sum(Yd * Yd, axis=1))
    out = np.zeros(Y.shape[0])
    ok = spread > 1e-10 * np.maximum(scale, np.finfo(float).tiny)
    out[ok] = (Yd[ok] @ xd) / den[ok]
    return out


def zero_one_test(
    phi: np.ndarray | list[float],
    *,
    n_c: int = 100,
    c_range: tuple[float, float] = (math.pi / 5, 4 * math.pi / 5),
    n_cut: int | None = None,
    seed: int | None = 0,
) -> ZeroOneResult:
    """The 0-1 test for chaos on a sampled observable (correlation method, median over c).

    Parameters
    ----------
    phi : array_like, shape (N,)
        The observable, one sample per return or at a spacing near the correlation time
        (module docstring: oversampling breaks the test). N >= 100, all finite.
    n_c : int
        Number of random frequencies c (>= 1).
    c_range : (float, float)
        c is drawn uniformly from this interval, inside (0, pi).
    n_cut : int, optional
        Largest displacement n (default N / 10; at most N / 2).
    seed : int or None
        Seed of the c draw (fixed by default: the same series always gives the same K).

    Returns
    -------
    ZeroOneResult

    Raises
    ------
    ValueError
        For a short or non-finite series, or parameters out of range (named, with the range).
    """
    x = np.asarray(phi, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"phi must be one-dimensional, got shape {x.shape}")
    N = x.size
    if N < 100:
        raise ValueError(f"phi has {N} samples: the 0-1 test needs at least 100")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"phi has {int(np.sum(~np.isfinite(x)))} non-finite samples")
    if int(n_c) < 1:
        raise ValueError(f"n_c = {n_c!r} is out of range: allowed >= 1")
    lo, hi = (float(v) for v in c_range)
    if not 0.0 < lo < hi < math.pi:
        raise ValueError(f"c_range = {c_range!r} is out of range: need 0 < low < high < pi")
    nc = N // 10 if n_cut is None else int(n_cut)
    if not 2 <= nc <= N // 2:
        raise ValueError(f"n_cut = {n_cut!r} is out of range: allowed [2, {N // 2}]")

    c = np.random.default_rng(seed).uniform(lo, hi, int(n_c))
    n = np.arange(1, nc + 1, dtype=np.float64)
    mean2 = float(x.mean()) ** 2
    K_c = np.empty(c.size)
    for s in range(0, c.size, _C_CHUNK):
        cc = c[s:s + _C_CHUNK]
        M = _displacement(x, cc, nc)
        D = M - mean2 * (1.0 - np.cos(np.outer(cc, n))) / (1.0 - np.cos(cc))[:, None]
        K_c[s:s + _C_CHUNK] = _corr_rows(n, D, np.max(np.abs(M), axis=1))

    mad = float(np.mean(np.abs(np.diff(x))))
    span = float(x.max() - x.min())
    low_half = c < 0.5 * (lo + hi)
    split = (float(np.median(K_c[low_half]) - np.median(K_c[~low_half]))
             if low_half.any() and (~low_half).any() else 0.0)
    oversampled = bool((mad > 0 and span / mad > 10.0) or split > 0.5)
    return ZeroOneResult(float(np.median(K_c)), K_c, c, N, nc, oversampled)


def autocorrelation_spacing(x: np.ndarray, max_lag: int | None = None) -> int:
    """The lag (in samples) of the first minimum of the autocorrelation of ``x``.

    A suitable sampling spacing for the 0-1 test on a finely sampled continuous signal. Falls
    back to the first lag where the autocorrelation drops below 1/e, and to 1.
    """
    a = np.asarray(x, dtype=np.float64)
    a = a - a.mean()
    N = a.size
    if N < 4 or not np.any(a):
        return 1
    size = 1 << int(math.ceil(math.log2(2 * N)))
    F = np.fft.rfft(a, size)
    r = np.fft.irfft(F * np.conj(F), size)[:N]
    r = r / r[0]
    top = N // 4 if max_lag is None else min(int(max_lag), N - 2)
    for k in range(1, max(top, 2)):
        if r[k] <= r[k - 1] and r[k] <= r[k + 1]:
            return k
    below = np.flatnonzero(r[:top] < math.exp(-1.0))
    return int(below[0]) if below.size else 1


def zero_one_flow(t: np.ndarray, x: np.ndarray, *, spacing: float | None = None,
                  **kwargs) -> ZeroOneResult:
    """The 0-1 test on a uniformly sampled signal of a flow, subsampled to avoid oversampling.

    Parameters
    ----------
    t, x : ndarray, shape (N,)
        Uniform sample times and the observable.
    spacing : float, optional
        Time between the samples the test uses; default: the first minimum of the
        autocorrelation of ``x`` (:func:`autocorrelation_spacing`).
    **kwargs
        Passed to :func:`zero_one_test`.
    """
    tt = np.asarray(t, dtype=np.float64)
    xx = np.asarray(x, dtype=np.float64)
    if tt.shape != xx.shape or tt.ndim != 1 or tt.size < 2:
        raise ValueError(f"t and x must be 1-D of equal length >= 2, got {tt.shape}, {xx.shape}")
    dt = np.diff(tt)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("t must be uniformly spaced and increasing")
    if spacing is None:
        k = autocorrelation_spacing(xx)
    else:
        if not (math.isfinite(spacing) and spacing > 0):
            raise ValueError(f"spacing = {spacing!r} is out of range: allowed (0, inf)")
        k = max(1, int(round(float(spacing) / dt.mean())))
    return zero_one_test(xx[::k], **kwargs)
