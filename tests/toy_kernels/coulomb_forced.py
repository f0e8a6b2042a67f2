"""Forced oscillator with Coulomb friction: x'' + 2 zeta x' + x + mu sign(x') = F cos(Omega t).

The friction force jumps by 2 mu where the velocity changes sign (event function ``v``). The
switching surface is a velocity, so the transversal speed grad_g . f = x'' jumps too and the
saltation matrix has det S = (grad_g . f+) / (grad_g . f-) != 1: without it, the transition
matrix has the wrong determinant and the Lyapunov exponents of an orbit are wrong (at the
default parameters the forcing dominates the friction, so the orbit never sticks).
"""

import math

import numba

VARIANT = "toy_coulomb_forced"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("zeta", "mu", "F", "Omega")
EVENT_NAMES = ("v",)
OUTPUT_NAMES = ()
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 4
N_EVENTS = 1
N_OUTPUTS = 0
METADATA = {
    "family": None,
    "param_set": None,
    "description": "forced oscillator with Coulomb friction",
    "default_params": {"zeta": 0.05, "mu": 0.1, "F": 1.0, "Omega": 0.8},
    "param_ranges": {"zeta": [0.0, None], "mu": [0.0, None], "F": [None, None],
                     "Omega": [0.0, None]},
    "default_state": [0.0, 0.0],
    "angle_states": [],
    "drive": {"frequency": "Omega", "angle_states": []},
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    s = 1.0 if y[1] > 0.0 else -1.0
    out[0] = y[1]
    out[1] = -2.0 * p[0] * y[1] - y[0] - p[1] * s + p[2] * math.cos(p[3] * t)


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -1.0
    out[1, 1] = -2.0 * p[0]


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = y[1]


@numba.njit(cache=True)
def events_jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = 1.0


@numba.njit(cache=True)
def events_dt(t, y, p, out):
    out[0] = 0.0


@numba.njit(cache=True)
def outputs(t, y, p, out):
    pass
