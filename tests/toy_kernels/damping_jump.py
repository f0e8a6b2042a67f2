"""Oscillator whose damping jumps at x = 0: x'' + c(x) x' + x = 0, c = c_pos (x > 0) else c_neg.

The right-hand side (v, -x - c(x) v) jumps by (c_neg - c_pos) v on the switching surface x = 0
(event function ``x``), so tangent vectors jump there (the saltation matrix is not I, although
its determinant is 1: grad_g . f = v on both sides).

Exact Lyapunov exponents: the system is piecewise linear and positively homogeneous, so the
flow over one revolution scales every nearby state by the same factor mu = exp(-(c_pos tau_pos
+ c_neg tau_neg) / 2), tau = pi / sqrt(1 - c^2 / 4) the time of a half turn on each side. Both
exponents equal log(mu) / (tau_pos + tau_neg) (:func:`exact_exponent`).
"""

import math

import numba

VARIANT = "toy_damping_jump"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("c_pos", "c_neg")
EVENT_NAMES = ("x",)
OUTPUT_NAMES = ()
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 2
N_EVENTS = 1
N_OUTPUTS = 0
METADATA = {
    "family": None,
    "param_set": None,
    "description": "oscillator with a damping jump at x = 0",
    "default_params": {"c_pos": 0.1, "c_neg": 1.0},
    "param_ranges": {"c_pos": [0.0, 2.0], "c_neg": [0.0, 2.0]},
    "default_state": [1.0, 0.0],
    "angle_states": [],
    "drive": None,
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    c = p[0] if y[0] > 0.0 else p[1]
    out[0] = y[1]
    out[1] = -y[0] - c * y[1]


@numba.njit(cache=True)
def jac(t, y, p, out):
    c = p[0] if y[0] > 0.0 else p[1]
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -1.0
    out[1, 1] = -c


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
    pass


def exact_exponent(c_pos, c_neg):
    """Both Lyapunov exponents (module docstring)."""
    tau_p = math.pi / math.sqrt(1.0 - 0.25 * c_pos * c_pos)
    tau_n = math.pi / math.sqrt(1.0 - 0.25 * c_neg * c_neg)
    return -0.5 * (c_pos * tau_p + c_neg * tau_n) / (tau_p + tau_n)
