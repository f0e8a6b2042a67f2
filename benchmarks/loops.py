"""Bare compiled RK4 loops shared by the speed benchmarks and the C anchor test.

:func:`rk4_loop` is the reference "generated rhs in a bare numba RK4 loop" of issue 12: the rhs
is a numba dispatcher argument (numba specializes the loop on it and inlines nothing across the
call boundary that it would not inline in the integrator), no observers, no outputs, no step
control. ``benchmarks/c_anchor.py`` runs the same statements in C.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["rk4_loop", "rk4_trajectory"]


@numba.njit
def rk4_loop(rhs, t0, y0, p, dt, n):
    """``n`` classical RK4 steps of ``y' = rhs(t, y, p)`` from ``(t0, y0)``.

    Parameters
    ----------
    rhs : numba dispatcher
        ``rhs(t, y, p, out)``.
    t0 : float
        Initial time.
    y0 : ndarray
        Initial state (not modified).
    p : ndarray
        Parameter vector.
    dt : float
        Step.
    n : int
        Number of steps.

    Returns
    -------
    ndarray
        The state after ``n`` steps.
    """
    m = y0.size
    y = y0.copy()
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    h2 = 0.5 * dt
    h6 = dt / 6.0
    for i in range(n):
        t = t0 + i * dt
        rhs(t, y, p, k1)
        for j in range(m):
            tmp[j] = y[j] + h2 * k1[j]
        rhs(t + h2, tmp, p, k2)
        for j in range(m):
            tmp[j] = y[j] + h2 * k2[j]
        rhs(t + h2, tmp, p, k3)
        for j in range(m):
            tmp[j] = y[j] + dt * k3[j]
        rhs(t + dt, tmp, p, k4)
        for j in range(m):
            y[j] += h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
    return y


@numba.njit
def rk4_trajectory(rhs, t0, y0, p, dt, n, every):
    """Like :func:`rk4_loop`, but return every ``every``-th state (and its time).

    Parameters
    ----------
    rhs : numba dispatcher
        ``rhs(t, y, p, out)``.
    t0 : float
        Initial time.
    y0 : ndarray
        Initial state.
    p : ndarray
        Parameter vector.
    dt : float
        Step.
    n : int
        Number of steps.
    every : int
        Sampling stride in steps.

    Returns
    -------
    ts : ndarray, shape (n // every,)
    ys : ndarray, shape (n // every, len(y0))
    """
    k = n // every
    ts = np.empty(k)
    ys = np.empty((k, y0.size))
    y = y0.copy()
    t = t0
    for i in range(k):
        y = rk4_loop(rhs, t, y, p, dt, every)
        t = t0 + (i + 1) * every * dt
        ts[i] = t
        ys[i] = y
    return ts, ys
