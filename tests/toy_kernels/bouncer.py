"""Oscillator against a stiff spring-damper wall (toy kernel following the kernel contract).

x'' = -x - H(x - g) (k (x - g) + c x'),  H(s) = 1 for s > 0 else 0.

The wall force jumps by c x' at contact onset and exit, so the right-hand side is discontinuous
on the switching surface x = g (event function ``x - g``).
"""

import math

import numba
import numpy as np

VARIANT = "toy_bouncer"
OPTIONS: dict = {}
MODEL_HASH = "toy"
GENERATOR_HASH = "hand-written"
STATE_NAMES = ("x", "v")
PARAM_NAMES = ("g", "k", "c")
EVENT_NAMES = ("contact",)
OUTPUT_NAMES = ("contact", "force", "energy")
ANGLE_OUTPUTS = ()
N_STATES = 2
N_PARAMS = 3
N_EVENTS = 1
N_OUTPUTS = 3


@numba.njit(cache=True)
def rhs(t, y, p, out):
    x = y[0]
    v = y[1]
    g = p[0]
    f = 0.0
    if x - g > 0.0:
        f = p[1] * (x - g) + p[2] * v
    out[0] = v
    out[1] = -x - f


@numba.njit(cache=True)
def jac(t, y, p, out):
    inside = y[0] - p[0] > 0.0
    out[0, 0] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = -1.0 - (p[1] if inside else 0.0)
    out[1, 1] = -(p[2] if inside else 0.0)


@numba.njit(cache=True)
def events(t, y, p, out):
    out[0] = y[0] - p[0]


@numba.njit(cache=True)
def events_jac(t, y, p, out):
    out[0, 0] = 1.0
    out[0, 1] = 0.0


@numba.njit(cache=True)
def events_dt(t, y, p, out):
    out[0] = 0.0


@numba.njit(cache=True)
def outputs(t, y, p, out):
    x = y[0]
    v = y[1]
    g = p[0]
    inside = x - g > 0.0
    out[0] = 1.0 if inside else 0.0
    out[1] = (p[1] * (x - g) + p[2] * v) if inside else 0.0
    out[2] = 0.5 * (v * v + x * x) + (0.5 * p[1] * (x - g) ** 2 if inside else 0.0)


# ------------------------------------------------------------------------------------------
# exact piecewise solution (pure Python, for the tests)
# ------------------------------------------------------------------------------------------


def _free(tau, x0, v0):
    c, s = math.cos(tau), math.sin(tau)
    return x0 * c + v0 * s, -x0 * s + v0 * c


def _contact(tau, x0, v0, g, k, c):
    w2 = 1.0 + k
    xe = k * g / w2
    u0 = x0 - xe
    a = 0.5 * c
    wd = math.sqrt(w2 - a * a)
    e = math.exp(-a * tau)
    cs, sn = math.cos(wd * tau), math.sin(wd * tau)
    b = (v0 + a * u0) / wd
    u = e * (u0 * cs + b * sn)
    du = e * (-a * (u0 * cs + b * sn) + (-u0 * wd * sn + b * wd * cs))
    return xe + u, du


def exact(t_end, x0, v0, g, k, c):
    """State at t_end from (x0, v0) at t = 0 with x0 < g, plus the switch times.

    Returns ``(x, v, switches, contact_time)``. Between switches the motion is linear and known
    in closed form; the switch times are found by bracketing and Brent's method on the closed
    forms (to about 1e-15).
    """
    from scipy.optimize import brentq

    t = 0.0
    x, v = float(x0), float(v0)
    assert x < g
    switches = []
    contact_time = 0.0
    inside = False
    while True:
        if not inside:
            r = math.hypot(x, v)
            if r <= g:
                tau_hit = math.inf
            else:
                phi = math.atan2(v, x)  # x(tau) = r cos(tau - phi)
                tau_hit = (phi - math.acos(g / r)) % (2 * math.pi)
                if tau_hit <= 1e-14:
                    tau_hit += 2 * math.pi
            if t + tau_hit >= t_end:
                x, v = _free(t_end - t, x, v)
                return x, v, switches, contact_time
            # refine on the closed form
            xs, vs = x, v
            tau_hit = brentq(lambda s, xs=xs, vs=vs: _free(s, xs, vs)[0] - g,
                             tau_hit - 1e-6, tau_hit + 1e-6, xtol=1e-16, rtol=9e-16)
            x, v = _free(tau_hit, x, v)
            x = g
            t += tau_hit
            switches.append(t)
            inside = True
        else:
            # first downward crossing of x = g after entering
            fn = lambda s, xs=x, vs=v: _contact(s, xs, vs, g, k, c)[0] - g  # noqa: E731
            step = 0.01 / math.sqrt(1.0 + k)
            s0 = step * 1e-3
            s1 = s0 + step
            while fn(s1) > 0.0:
                s0 = s1
                s1 += step
            tau_out = brentq(fn, s0, s1, xtol=1e-16, rtol=9e-16)
            if t + tau_out >= t_end:
                x, v = _contact(t_end - t, x, v, g, k, c)
                contact_time += t_end - t
                return x, v, switches, contact_time
            x, v = _contact(tau_out, x, v, g, k, c)
            x = g
            t += tau_out
            contact_time += tau_out
            switches.append(t)
            inside = False


def exact_np(t_end, x0, v0, g, k, c):
    x, v, sw, ct = exact(t_end, x0, v0, g, k, c)
    return np.array([x, v]), np.array(sw), ct
