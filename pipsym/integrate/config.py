"""Named, numba-friendly records of one run: its configuration, its mutable state, the
running-statistics columns, and the small compiled helpers every part of the driver uses.

The compiled driver takes the configuration as a one-element NumPy structured array of
:data:`CONFIG` (read-only in the loop) and its state and counters as one of :data:`STATE`
(written by the loop, read back by :mod:`pipsym.integrate.api`). numba types such an array as
``Array(Record(...), 1, "C")``: fields are read and written by name (``cfg.t_end``,
``st.n_steps += 1``), a record taken from the array is a reference into it (so a helper that
increments a counter changes the caller's array), and the record type pickles, so a driver
compiled for it caches on disk like one compiled for plain arrays.
"""

from __future__ import annotations

import math

import numba
import numpy as np

F8 = np.float64
I8 = np.int64

EPS = 2.220446049250313e-16
TWO_PI = 2.0 * math.pi

# run status (STATE.status)
RUNNING = 2

# event modes (CONFIG.evmode)
EV_OFF = 0
EV_DETECT = 1
EV_LOCATE = 2

# failure codes (STATE.fail, with status -1)
FAIL_NONE = 0
FAIL_NONFINITE = 1
FAIL_RUNAWAY = 2
FAIL_UNDERFLOW = 3
FAIL_MAX_STEPS = 4

#: The configuration of a run (one record; built by :func:`pipsym.integrate.api.integrate`).
CONFIG = np.dtype([
    ("t0", F8), ("t_end", F8),
    ("dt", F8),  # fixed step, or the first step of an adaptive method
    ("rtol", F8), ("h_max", F8), ("h_min", F8),
    ("err_exponent", F8),  # 1 / (q + 1), q = the order of the error estimate (see tableaus.py)
    ("runaway", F8),
    ("ttol", F8),  # absolute time tolerance of the root finders (0: to rounding)
    ("t_obs", F8),  # the observation window starts here
    ("dt_out", F8), ("strobe_period", F8), ("strobe_phase", F8), ("section_value", F8),
    ("event_gap", F8),
    ("n_stages", I8), ("adaptive", I8), ("evmode", I8), ("max_steps", I8),
    ("every", I8), ("section_index", I8), ("section_direction", I8), ("track_outputs", I8),
    ("max_rapid", I8),
    ("fused", I8),  # outputs at step ends from the kernel's rhs_outputs (explicit methods)
    # Rosenbrock methods: 0 = the jac slot holds jac (f_t by a difference); 1 + m = it holds
    # the kernel's jac_dt (J and f_t), m its SECOND_ORDER_HALF (J = [[0, I], [A, B]]: m > 0)
    ("jac_dt", I8),
], align=True)

#: The state and counters of a run (one record): written by the compiled loop.
STATE = np.dtype([
    # results and statistics
    ("status", I8), ("fail", I8), ("n_steps", I8), ("n_rejected", I8), ("n_rhs", I8),
    ("n_events", I8), ("n_events_dropped", I8), ("n_located", I8),
    ("n_samples", I8), ("n_samples_dropped", I8), ("n_poincare", I8), ("n_poincare_dropped", I8),
    ("n_zeno", I8), ("n_nudge_failed", I8),
    ("t", F8), ("t_fail", F8), ("h", F8), ("h_fail", F8),
    # observers
    ("started", I8), ("every_count", I8), ("grid_k", I8), ("strobe_k", I8),
    ("out_fresh", I8),  # the outputs workspace holds the outputs at the last step end
    ("t_start", F8), ("t_prev", F8),
    # the step loop (see driver.py)
    ("pending", I8),  # a nudge across a located switch is due
    ("code", I8),  # outcome of the last event location (events.locate_step)
    ("kev", I8),  # its switching component
    ("suspend", I8),  # accepted steps left without event location (Zeno guard)
    ("rapid", I8),  # consecutive rapid switches
    ("m_base", I8),  # fixed-step grid: steps since t_base
    ("last_rejected", I8),
    ("width", F8), ("slope", F8),  # of the located switch
    ("h_orig", F8),  # the step size before location shortened it
    ("h_next", F8),  # the step size proposed by the error control
    ("log_facold", F8),  # PI controller memory: log of the last accepted error norm (>= 1e-4)
    ("t_base", F8), ("t_last_event", F8),
    ("cnt_rhs", I8), ("cnt_events", I8),  # scratch counters of the event locator
], align=True)

#: Rows of the running-statistics array (4, n + n_out): columns are the states, then the
#: outputs (one row per statistic, so the per-step update is a vectorizable loop).
STAT_MIN = 0
STAT_MAX = 1
STAT_INTEGRAL = 2
STAT_LAST = 3
STAT_ROWS = 4

#: Unwrapped angle outputs, one record per ANGLE_OUTPUTS entry.
ANGLE = np.dtype([("raw", F8), ("unwrapped", F8), ("start", F8)], align=True)

CONFIG_T = numba.from_dtype(CONFIG)
STATE_T = numba.from_dtype(STATE)
ANGLE_T = numba.from_dtype(ANGLE)

# Compiled helpers: no Python wrappers (they are only called from compiled code) and no cache
# of their own (they are compiled into the cached driver, whose name carries a hash of every
# compiled source file of the package: see driver.py).
#
# They are compiled without numba's reference counting (``_nrt=False``): they never allocate,
# they only read and write the driver's workspace. With it, every entry into a function that
# passes arrays to an opaque call (a kernel function, a first-class function value) increfs
# and decrefs each of those arrays atomically, about 20-30 ns apiece: measured, 4 rhs calls
# through one helper cost 170 ns with reference counting and 60 ns without, and splitting the
# loop into helpers made an RK4 step 2-3x slower until this was switched off.
_HELPER = {"error_model": "numpy", "no_cpython_wrapper": True, "no_cfunc_wrapper": True,
           "_nrt": False}
jit = numba.njit(**_HELPER)
# Tiny helpers are inlined by LLVM (``forceinline``); larger ones stay separate functions
# (inlining them at every call site multiplies the compile time for no measurable gain).
jit_hot = numba.njit(**_HELPER, forceinline=True)


@jit_hot
def all_finite(y):
    """Whether every component of ``y`` is finite."""
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    return True


@jit_hot
def flipped(a, b):
    """Whether a switching value changed side (side = value > 0) between ``a`` and ``b``."""
    return (a > 0.0) != (b > 0.0) and math.isfinite(a) and math.isfinite(b)


@jit_hot
def crossed(ga, gb):
    """Whether any finite component changed side (side = value > 0)."""
    for k in range(ga.shape[0]):
        if flipped(ga[k], gb[k]):
            return True
    return False


@jit_hot
def wrap(d):
    """``d`` reduced to [-pi, pi) (returned as is when it is in range already: the common case
    of an angle increment over one step, without the division)."""
    if -math.pi <= d < math.pi:
        return d
    return d - TWO_PI * math.floor((d + math.pi) / TWO_PI)
