"""Forced damped linear oscillator x'' + 2 zeta omega x' + omega^2 x = F cos(Omega t).

Toy kernel (kernel contract v2) for the periodic-orbit tests: the periodic response and the
Floquet multipliers exp(lambda_i T) of the homogeneous system are known in closed form.
"""

import math

import numba

VARIANT = "toy_forced_linear"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("omega", "zeta", "F", "Omega")
EVENT_NAMES = ()
OUTPUT_NAMES = ("x",)
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 4
N_EVENTS = 0
N_OUTPUTS = 1
METADATA = {
    "family": None,
    "param_set": None,
    "description": "forced damped linear oscillator",
    "default_params": {"omega": 1.0, "zeta": 0.05, "F": 1.0, "Omega": 0.8},
    "param_ranges": {"omega": [0.0, None], "zeta": [0.0, None], "F": [None, None],
                     "Omega": [0.0, None]},
    "default_state": [0.0, 0.0],
    "angle_states": [],
    "drive": {"frequency": "Omega", "angle_states": []},
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    w, z, F, W = p[0], p[1], p[2], p[3]
    out[0] = y[1]
    out[1] = -2.0 * z * w * y[1] - w * w * y[0] + F * math.cos(W * t)


@numba.njit(cache=True)
def jac(t, y, p, out):
    w, z = p[0], p[1]
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -w * w
    out[1, 1] = -2.0 * z * w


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
