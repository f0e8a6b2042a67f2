"""Floquet multipliers of a periodic orbit and the test functions of its bifurcations.

The multipliers are the eigenvalues of the monodromy matrix M = dPhi_T / dy0 (for a multiple
shooting orbit the product of the segment transition matrices, taken in order). An orbit is
asymptotically stable when every nontrivial multiplier lies inside the unit circle.

*Trivial multiplier.* For an autonomous orbit, M f(y0) = f(y0) exactly (a shift along the orbit
is again a solution), so one multiplier equals 1 whatever the orbit's stability; it is
identified (the eigenvalue whose eigenvector is most nearly parallel to f(y0), among those close
to 1) and reported separately. A forced orbit has no trivial multiplier.

*Test functions* (smooth functions of the multipliers whose sign changes between two orbits of a
branch bracket a bifurcation; each factor is scaled by 1 + |.| so that they stay bounded):

- ``pd`` = prod (1 + mu_i) / (1 + |mu_i|) = det(I + M) / prod(1 + |mu_i|) over the nontrivial
  multipliers: zero when a real multiplier is -1 (period doubling); a complex pair contributes
  |1 + mu|^2 > 0, so it stays continuous when two real multipliers merge into a pair;
- ``bp`` = prod (mu_i - 1) / (1 + |mu_i|): zero when a nontrivial multiplier is +1 (a fold of
  the branch, or a branch point when the branch does not turn);
- ``ns`` = prod_{i<j} (mu_i mu_j - 1) / (1 + |mu_i mu_j|) (the bialternate product): zero when
  a complex pair lies on the unit circle (Neimark-Sacker), or at a real pair mu, 1/mu (a
  neutral saddle, told apart by ``n_ns``, the number of complex pairs outside the circle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Floquet", "floquet"]

_REAL_TOL = 1e-8  # |Im mu| below this (relative to |mu|) counts as a real multiplier


@dataclass
class Floquet:
    """Floquet multipliers of one periodic orbit.

    Attributes
    ----------
    multipliers : ndarray of complex (n,)
        All eigenvalues of the monodromy, sorted by decreasing modulus.
    nontrivial : ndarray of complex
        The multipliers without the trivial one (autonomous orbits), same order.
    trivial : complex or None
        The trivial multiplier of an autonomous orbit (close to 1 up to the accuracy of the
        monodromy), None for a forced orbit.
    stable : bool
        Every nontrivial multiplier has modulus < 1 - ``margin`` (see :func:`floquet`).
    n_unstable : int
        Nontrivial multipliers with modulus > 1.
    """

    multipliers: np.ndarray
    nontrivial: np.ndarray
    trivial: complex | None
    stable: bool
    n_unstable: int

    @property
    def max_modulus(self) -> float:
        """The largest nontrivial |mu| (the growth factor of a perturbation per period)."""
        return float(np.max(np.abs(self.nontrivial))) if self.nontrivial.size else 0.0

    def test_functions(self) -> dict[str, float]:
        """The bifurcation test functions ``pd``, ``bp``, ``ns`` and ``n_ns`` (module notes)."""
        mu = self.nontrivial
        scale = 1.0 + np.abs(mu)
        pd = float(np.real(np.prod((1.0 + mu) / scale)))
        bp = float(np.real(np.prod((mu - 1.0) / scale)))
        ns = 1.0
        for i in range(mu.size):
            for j in range(i + 1, mu.size):
                prod = mu[i] * mu[j]
                ns *= float(np.real((prod - 1.0) / (1.0 + abs(prod))))
        cplx = mu[~_is_real(mu) & (np.imag(mu) > 0)]
        n_ns = int(np.sum(np.abs(cplx) > 1.0))
        return {"pd": pd, "bp": bp, "ns": ns, "n_ns": float(n_ns)}


def _is_real(mu: np.ndarray) -> np.ndarray:
    return np.abs(np.imag(mu)) <= _REAL_TOL * np.maximum(np.abs(mu), 1e-300)


def floquet(monodromy: np.ndarray, *, autonomous: bool = False, f0: np.ndarray | None = None,
            margin: float = 0.0) -> Floquet:
    """The Floquet multipliers of a monodromy matrix.

    Parameters
    ----------
    monodromy : ndarray (n, n)
        dy(t0 + T) / dy(t0) over one period.
    autonomous : bool
        Identify and separate the trivial multiplier 1.
    f0 : ndarray (n,), optional
        The vector field at y(t0) (autonomous orbits): the trivial multiplier's eigenvector is
        parallel to it; used to pick it among multipliers near 1.
    margin : float
        Stability margin: stable means max |mu| < 1 - margin over the nontrivial multipliers.

    Returns
    -------
    Floquet
    """
    M = np.asarray(monodromy, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or not np.all(np.isfinite(M)):
        raise ValueError(f"monodromy must be a finite square matrix, got shape {M.shape}")
    mu, vec = np.linalg.eig(M)
    order = np.argsort(-np.abs(mu), kind="stable")
    mu, vec = mu[order], vec[:, order]
    # a real multiplier computed with a rounding-level imaginary part is real
    mu = np.where(_is_real(mu), np.real(mu) + 0j, mu)
    trivial = None
    keep = np.ones(mu.size, dtype=bool)
    if autonomous and mu.size:
        score = np.abs(mu - 1.0)
        if f0 is not None and np.linalg.norm(f0) > 0:
            f = np.asarray(f0, dtype=float) / np.linalg.norm(f0)
            cos = np.abs(vec.conj().T @ f) / np.maximum(np.linalg.norm(vec, axis=0), 1e-300)
            near = score < max(1e-3, 2 * np.min(score))
            score = np.where(near, score + (1.0 - cos), np.inf)
        i = int(np.argmin(score))
        trivial = complex(mu[i])
        keep[i] = False
    nontrivial = mu[keep]
    mod = np.abs(nontrivial)
    stable = bool(np.all(mod < 1.0 - margin)) if mod.size else True
    return Floquet(multipliers=mu, nontrivial=nontrivial, trivial=trivial, stable=stable,
                   n_unstable=int(np.sum(mod > 1.0)))
