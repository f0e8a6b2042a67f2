"""Block on a moving belt with regularised Coulomb friction (toy kernel, kernel contract).

x'' + x = N mu(v_b - x'),  mu(v) = mu0 v / v_st for |v| <= v_st, else mu0 sign(v).

The right-hand side is continuous with a kink at |v_b - x'| = v_st (event ``slip``), so it
exhibits stick-slip oscillations.
"""

import numba

VARIANT = "toy_slip"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("mu0", "v_st", "v_belt", "N")
EVENT_NAMES = ("slip",)
OUTPUT_NAMES = ("v_rel", "mu", "stick")
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 4
N_EVENTS = 1
N_OUTPUTS = 3


@numba.njit(cache=True)
def _mu(vr, mu0, v_st):
    if abs(vr) <= v_st:
        return mu0 * vr / v_st
    return mu0 if vr > 0.0 else -mu0


@numba.njit(cache=True)
def rhs(t, y, p, out):
    vr = p[2] - y[1]
    out[0] = y[1]
    out[1] = -y[0] + p[3] * _mu(vr, p[0], p[1])


@numba.njit(cache=True)
def jac(t, y, p, out):
    vr = p[2] - y[1]
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -1.0
    out[1, 1] = -p[3] * p[0] / p[1] if abs(vr) <= p[1] else 0.0


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = abs(p[2] - y[1]) - p[1]


@numba.njit(cache=True)
def events_jac(t, y, p, out):
    out[0, 0] = 0.0
    out[0, 1] = -1.0 if p[2] - y[1] > 0.0 else 1.0


@numba.njit(cache=True)
def events_dt(t, y, p, out):
    out[0] = 0.0


@numba.njit(cache=True)
def outputs(t, y, p, out):
    vr = p[2] - y[1]
    out[0] = vr
    out[1] = _mu(vr, p[0], p[1])
    out[2] = 1.0 if abs(vr) <= p[1] else 0.0
