"""Forced oscillator against a spring-damper wall (toy kernel, kernel contract v2).

x'' + 2 zeta x' + x + H(x - g) (k (x - g) + c x') = F cos(Omega t),  H(s) = 1 for s > 0.

The wall's damping force c x' makes the right-hand side jump at contact onset and exit, so the
monodromy of an orbit that hits the wall contains saltation matrices.
"""

import math

import numba

VARIANT = "toy_forced_impact"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("zeta", "g", "k", "c", "F", "Omega")
EVENT_NAMES = ("contact",)
OUTPUT_NAMES = ("contact", "x")
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 6
N_EVENTS = 1
N_OUTPUTS = 2
METADATA = {
    "family": None,
    "param_set": None,
    "description": "forced oscillator against a spring-damper wall",
    "default_params": {"zeta": 0.05, "g": 1.0, "k": 20.0, "c": 1.0, "F": 0.5, "Omega": 0.9},
    "param_ranges": {"zeta": [0.0, None], "g": [None, None], "k": [0.0, None],
                     "c": [0.0, None], "F": [None, None], "Omega": [0.0, None]},
    "default_state": [0.0, 0.0],
    "angle_states": [],
    "drive": {"frequency": "Omega", "angle_states": []},
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    x = y[0]
    v = y[1]
    f = 0.0
    if x - p[1] > 0.0:
        f = p[2] * (x - p[1]) + p[3] * v
    out[0] = v
    out[1] = -2.0 * p[0] * v - x - f + p[4] * math.cos(p[5] * t)


@numba.njit(cache=True)
def jac(t, y, p, out):
    inside = y[0] - p[1] > 0.0
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -1.0 - (p[2] if inside else 0.0)
    out[1, 1] = -2.0 * p[0] - (p[3] if inside else 0.0)


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = y[0] - p[1]


@numba.njit(cache=True)
def events_jac(t, y, p, out):
    out[0, 0] = 1.0
    out[0, 1] = 0.0


@numba.njit(cache=True)
def events_dt(t, y, p, out):
    out[0] = 0.0


@numba.njit(cache=True)
def outputs(t, y, p, out):
    out[0] = 1.0 if y[0] - p[1] > 0.0 else 0.0
    out[1] = y[0]
