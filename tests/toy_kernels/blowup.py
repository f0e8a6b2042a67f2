"""y' = y^2: blows up at t = 1/y0 (toy kernel following the kernel contract)."""

import numba

VARIANT = "toy_blowup"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("y",)
PARAM_NAMES = ()
EVENT_NAMES = ()
OUTPUT_NAMES = ()
ANGLE_OUTPUTS = ()
N_STATES = 1
N_PARAMS = 0
N_EVENTS = 0
N_OUTPUTS = 0


@numba.njit(cache=True)
def rhs(t, y, p, out):
    out[0] = y[0] * y[0]


@numba.njit(cache=True)
def jac(t, y, p, out):
    out[0, 0] = 2.0 * y[0]


@numba.njit(cache=True)
def events(t, y, p, out):
    pass


@numba.njit(cache=True)
def outputs(t, y, p, out):
    pass
