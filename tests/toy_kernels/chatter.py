"""x' = -sign(x) (x' = 1 at x <= 0): a sliding mode at x = 0 (toy kernel, kernel contract)."""

import numba

VARIANT = "toy_chatter"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x",)
PARAM_NAMES = ()
EVENT_NAMES = ("x",)
OUTPUT_NAMES = ("x",)
ANGLE_OUTPUTS = ()
N_STATES = 1
N_PARAMS = 0
N_EVENTS = 1
N_OUTPUTS = 1


@numba.njit(cache=True)
def rhs(t, y, p, out):
    out[0] = -1.0 if y[0] > 0.0 else 1.0


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 0.0


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = y[0]


@numba.njit(cache=True)
def outputs(t, y, p, out):
    out[0] = y[0]
