"""Signal analysis of runs: spectra, dominant frequencies, amplitudes (model-neutral).

Frequencies are angular (rad per unit dimensionless time), like the paper's Omega's, so a peak
at ``Omega_c`` is read directly; divide by ``Omega_ld`` to get the paper's axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Spectrum",
    "amplitude",
    "dominant_frequencies",
    "resample_uniform",
    "spectrum",
]


@dataclass(frozen=True)
class Spectrum:
    """One-sided amplitude spectrum.

    Attributes
    ----------
    omega : ndarray
        Angular frequencies (rad per unit time).
    amplitude : ndarray
        Single-sided amplitude: a sinusoid ``a cos(w t)`` shows as a peak of height ~``a``.
    """

    omega: np.ndarray
    amplitude: np.ndarray

    def peaks(self, n: int = 3, min_separation: float | None = None) -> np.ndarray:
        """The ``n`` strongest local maxima's frequencies, strongest first."""
        return dominant_frequencies(self, n=n, min_separation=min_separation)


def resample_uniform(t: np.ndarray, x: np.ndarray, n: int | None = None) -> tuple:
    """Linear resampling of ``x(t)`` onto a uniform grid (for spectra of adaptive runs)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.size < 2:
        raise ValueError(f"need at least 2 samples, got {t.size}")
    dt = np.diff(t)
    if np.allclose(dt, dt[0], rtol=1e-9, atol=0):
        return t, x
    grid = np.linspace(t[0], t[-1], n or t.size)
    return grid, np.interp(grid, t, x)


def spectrum(t: np.ndarray, x: np.ndarray, *, detrend: bool = True,
             window: str = "hann") -> Spectrum:
    """Amplitude spectrum of a sampled signal (FFT, Hann window, amplitude-corrected).

    Parameters
    ----------
    t, x : ndarray
        Sample times and values (resampled to a uniform grid if needed).
    detrend : bool
        Remove the mean first (so the static offset does not hide the peaks).
    window : {"hann", "none"}
    """
    t, x = resample_uniform(t, x)
    if detrend:
        x = x - x.mean()
    n = x.size
    w = np.hanning(n) if window == "hann" else np.ones(n)
    X = np.fft.rfft(x * w)
    amp = 2.0 * np.abs(X) / w.sum()
    dt = (t[-1] - t[0]) / (n - 1)
    omega = 2.0 * np.pi * np.fft.rfftfreq(n, dt)
    return Spectrum(omega=omega, amplitude=amp)


def dominant_frequencies(spec: Spectrum, n: int = 3,
                         min_separation: float | None = None) -> np.ndarray:
    """Frequencies of the ``n`` largest spectral peaks (local maxima), strongest first.

    Peaks closer than ``min_separation`` (default: 4 frequency bins) to a stronger one are
    skipped (window side lobes).
    """
    a, w = spec.amplitude, spec.omega
    if a.size < 3:
        return w[:0]
    sep = min_separation if min_separation is not None else 4 * (w[1] - w[0])
    interior = np.flatnonzero((a[1:-1] >= a[:-2]) & (a[1:-1] > a[2:])) + 1
    order = interior[np.argsort(a[interior])[::-1]]
    chosen: list[int] = []
    for i in order:
        if w[i] == 0:
            continue
        if all(abs(w[i] - w[j]) >= sep for j in chosen):
            chosen.append(i)
        if len(chosen) == n:
            break
    return w[np.array(chosen, dtype=int)]


def amplitude(x: np.ndarray) -> float:
    """Half the peak-to-peak excursion (the CF/IL amplitude about the mean position)."""
    x = np.asarray(x, dtype=float)
    return 0.5 * float(x.max() - x.min()) if x.size else float("nan")
