"""Forced Duffing oscillator x'' + c x' + k x + alpha x^3 = F cos(Omega t).

Toy kernel (kernel contract v2) for the continuation tests: its frequency response folds where
harmonic balance predicts (a_fold from the backbone of the one-term balance).
"""

import math

import numba

VARIANT = "toy_duffing"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("c", "k", "alpha", "F", "Omega")
EVENT_NAMES = ()
OUTPUT_NAMES = ("x", "energy")
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 5
N_EVENTS = 0
N_OUTPUTS = 2
METADATA = {
    "family": None,
    "param_set": None,
    "description": "forced Duffing oscillator",
    "default_params": {"c": 0.1, "k": 1.0, "alpha": 0.1, "F": 0.5, "Omega": 1.0},
    "param_ranges": {"c": [0.0, None], "k": [None, None], "alpha": [None, None],
                     "F": [None, None], "Omega": [0.0, None]},
    "default_state": [0.0, 0.0],
    "angle_states": [],
    "drive": {"frequency": "Omega", "angle_states": []},
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    x = y[0]
    out[0] = y[1]
    out[1] = -p[0] * y[1] - p[1] * x - p[2] * x * x * x + p[3] * math.cos(p[4] * t)


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -p[1] - 3.0 * p[2] * y[0] * y[0]
    out[1, 1] = -p[0]


@numba.njit(cache=True)
def events(t, y, p, out):
    pass


@numba.njit(cache=True)
def events_jac(t, y, p, out):
    pass


@numba.njit(cache=True)
def events_dt(t, y, p, out):
    pass


@numba.njit(cache=True)
def outputs(t, y, p, out):
    out[0] = y[0]
    out[1] = 0.5 * y[1] * y[1] + 0.5 * p[1] * y[0] * y[0] + 0.25 * p[2] * y[0] ** 4
