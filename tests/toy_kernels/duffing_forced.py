"""Forced Duffing oscillator x'' + 2 zeta x' + x + beta x^3 = F cos(Omega t), hand-written to the
kernel contract v2 (with METADATA), family None: the generic runtime must run and sweep it."""

import math

import numba

VARIANT = "toy_duffing_forced"
OPTIONS: dict = {}
MODEL_HASH = "toy-duffing"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("zeta", "beta", "F", "Omega")
EVENT_NAMES = ("x",)
OUTPUT_NAMES = ("energy",)
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 4
N_EVENTS = 1
N_OUTPUTS = 1
METADATA = {
    "family": None,
    "param_set": None,
    "description": "forced Duffing oscillator (test kernel)",
    "default_params": {"zeta": 0.05, "beta": 0.0, "F": 0.1, "Omega": 0.5},
    "param_ranges": {"zeta": [0.0, None], "beta": [0.0, 10.0], "F": [None, None],
                     "Omega": [0.0, None]},
    "default_state": [0.0, 0.0],
    "angle_states": [],
    "drive": {"frequency": "Omega", "angle_states": []},
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    out[0] = y[1]
    out[1] = -2.0 * p[0] * y[1] - y[0] - p[1] * y[0] ** 3 + p[2] * math.cos(p[3] * t)


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -1.0 - 3.0 * p[1] * y[0] * y[0]
    out[1, 1] = -2.0 * p[0]


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = y[0]


@numba.njit(cache=True)
def events_jac(t, y, p, out):
    out[0, 0] = 1.0
    out[0, 1] = 0.0


@numba.njit(cache=True)
def events_dt(t, y, p, out):
    out[0] = 0.0


@numba.njit(cache=True)
def outputs(t, y, p, out):
    out[0] = 0.5 * y[1] * y[1] + 0.5 * y[0] * y[0] + 0.25 * p[1] * y[0] ** 4


def steady_amplitude(zeta, F, Omega):
    """Amplitude of the linear (beta = 0) steady response F / sqrt((1 - W^2)^2 + (2 zeta W)^2)."""
    return F / math.sqrt((1.0 - Omega**2) ** 2 + (2.0 * zeta * Omega) ** 2)
