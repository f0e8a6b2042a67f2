"""Harmonic oscillator x'' = -omega^2 x (toy kernel following the kernel contract)."""

import math

import numba

VARIANT = "toy_harmonic"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("omega",)
EVENT_NAMES = ("x",)
OUTPUT_NAMES = ("energy", "phase", "x2")
ANGLE_OUTPUTS = (1,)
N_STATES = 2
N_PARAMS = 1
N_EVENTS = 1
N_OUTPUTS = 3


@numba.njit(cache=True)
def rhs(t, y, p, out):
    out[0] = y[1]
    out[1] = -p[0] * p[0] * y[0]


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -p[0] * p[0]
    out[1, 1] = 0.0


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = y[0]


@numba.njit(cache=True)
def outputs(t, y, p, out):
    w = p[0]
    out[0] = 0.5 * (y[1] * y[1] + w * w * y[0] * y[0])
    out[1] = math.atan2(-y[1] / w, y[0])  # = omega t + phi0 for x = A cos(omega t + phi0)
    out[2] = y[0] * y[0]


def exact(t, x0, v0, omega):
    """Exact state at time(s) t from (x0, v0) at t = 0."""
    import numpy as np

    t = np.asarray(t, dtype=float)
    c, s = np.cos(omega * t), np.sin(omega * t)
    return np.stack([x0 * c + v0 / omega * s, -x0 * omega * s + v0 * c], axis=-1)
