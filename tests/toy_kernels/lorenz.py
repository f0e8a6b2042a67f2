"""Lorenz system x' = s (y - x), y' = x (r - z) - y, z' = x y - b z (kernel contract v2).

Toy kernel for the chaos diagnostics: at the classical parameters (s, r, b) = (10, 28, 8/3) the
Lyapunov spectrum is (0.9056, 0, -14.5723) (Sprott, *Chaos and Time-Series Analysis*, 2003), and
the sum of the exponents is tr J = -(s + 1 + b) = -13.667 exactly. Output ``z`` for Poincare
sections; no switching functions.
"""

import numba

VARIANT = "toy_lorenz"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "y", "z")
PARAM_NAMES = ("sigma", "rho", "beta")
EVENT_NAMES = ()
OUTPUT_NAMES = ("z",)
ANGLE_OUTPUTS = ()
N_STATES = 3
N_PARAMS = 3
N_EVENTS = 0
N_OUTPUTS = 1
METADATA = {
    "family": None,
    "param_set": None,
    "description": "Lorenz system",
    "default_params": {"sigma": 10.0, "rho": 28.0, "beta": 8.0 / 3.0},
    "param_ranges": {"sigma": [0.0, None], "rho": [None, None], "beta": [0.0, None]},
    "default_state": [1.0, 1.0, 20.0],
    "angle_states": [],
    "drive": None,
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    out[0] = p[0] * (y[1] - y[0])
    out[1] = y[0] * (p[1] - y[2]) - y[1]
    out[2] = y[0] * y[1] - p[2] * y[2]


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = -p[0]
    out[0, 1] = p[0]
    out[0, 2] = 0.0
    out[1, 0] = p[1] - y[2]
    out[1, 1] = -1.0
    out[1, 2] = -y[0]
    out[2, 0] = y[1]
    out[2, 1] = y[0]
    out[2, 2] = -p[2]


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
    out[0] = y[2]
