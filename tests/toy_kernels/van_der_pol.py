"""Van der Pol oscillator x'' - mu (1 - x^2) x' + x = 0 (autonomous).

Toy kernel (kernel contract v2): the limit cycle's period at mu = 1 is 6.663286859...
(literature value), an autonomous orbit with an unknown period.
"""

import numba

VARIANT = "toy_van_der_pol"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("mu",)
EVENT_NAMES = ()
OUTPUT_NAMES = ("x",)
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 1
N_EVENTS = 0
N_OUTPUTS = 1
METADATA = {
    "family": None,
    "param_set": None,
    "description": "van der Pol oscillator",
    "default_params": {"mu": 1.0},
    "param_ranges": {"mu": [0.0, None]},
    "default_state": [2.0, 0.0],
    "angle_states": [],
    "drive": None,
}


@numba.njit(cache=True)
def rhs(t, y, p, out):
    out[0] = y[1]
    out[1] = p[0] * (1.0 - y[0] * y[0]) * y[1] - y[0]


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -2.0 * p[0] * y[0] * y[1] - 1.0
    out[1, 1] = p[0] * (1.0 - y[0] * y[0])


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
