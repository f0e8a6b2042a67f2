"""Prothero-Robinson test equation y' = lambda (y - g(t)) + g'(t), g(t) = sin(omega t).

Toy kernel (kernel contract v2) for the stiff-method tests: the exact solution from y(0) = 0 is
y = g(t) for every lambda, and with lambda << 0 the stiff component follows a moving
quasi-static value, as the slip velocity does in a regularized stick band. Rosenbrock methods
that do not satisfy the Prothero-Robinson order conditions lose order there for
1 << |lambda| h (Hairer & Wanner, Solving ODEs II, Sec. IV.15; Steinebach's "P" methods).
"""

import math

import numba

VARIANT = "toy_prothero_robinson"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("y",)
PARAM_NAMES = ("lam", "omega")
EVENT_NAMES = ()
OUTPUT_NAMES = ("y",)
ANGLE_OUTPUTS = ()
N_STATES = 1
N_PARAMS = 2
N_EVENTS = 0
N_OUTPUTS = 1
METADATA = {
    "family": None,
    "param_set": None,
    "description": "Prothero-Robinson stiff test equation",
    "default_params": {"lam": -1e6, "omega": 1.0},
    "param_ranges": {"lam": [None, 0.0], "omega": [0.0, None]},
    "default_state": [0.0],
    "angle_states": [],
    "drive": None,
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    lam, w = p[0], p[1]
    out[0] = lam * (y[0] - math.sin(w * t)) + w * math.cos(w * t)


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = p[0]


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
