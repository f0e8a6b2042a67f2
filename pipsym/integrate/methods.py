"""The one compiled stage loop that runs every method of the registry, and its dense output.

The methods themselves are records (:mod:`pipsym.integrate.tableaus`: Butcher tableaus, the
packed layout that compiled code receives, the registry :data:`METHODS`); the helpers here
read only the packed tableau ``T``, so adding a method is one registry entry there. The
records are re-exported here.
"""

from __future__ import annotations

from .config import jit, jit_hot
from .dop853 import extended, extended_rc, hermite_rows
from .rosenbrock import rosenbrock_rc, rosenbrock_trial
from .stage_sums import combine, embedded_error
from .tableaus import METHODS, Method, RosenbrockMethod, rosenbrock, step_budget

__all__ = ["METHODS", "Method", "RosenbrockMethod", "combine", "embedded_error", "rosenbrock",
           "step_budget"]


# ----------------------------------------------------------------------------------------------
# compiled: one stage loop for every method
# ----------------------------------------------------------------------------------------------


@jit
def trial(rhs, jac, T, t, y, h, p, K, Y, ynew, yerr, Wk):
    """One trial step of the packed method ``T`` from (t, y) of size h.

    ``K[0]`` = f(t, y) on entry. Fills the stage derivatives K[1:s], ``ynew``, ``K[s]`` =
    f(t + h, ynew) and the error estimate ``yerr`` = h sum_j (b_j - b_hat_j) K[j] (zero
    without an embedded pair); an explicit method leaves its internal stage states in
    Y[1:s] (:func:`explicit_stages`). Returns the number of new rhs evaluations (s). A
    Rosenbrock method (more rows in ``T``) runs :func:`rosenbrock.rosenbrock_trial` with the
    kernel's ``jac`` and the workspace ``Wk`` (and leaves ``Y`` alone); explicit methods use
    neither.
    """
    s = T.shape[1] - 1
    if is_rosenbrock(T):
        return rosenbrock_trial(rhs, jac, T, t, y, h, p, K, ynew, yerr, Wk)
    explicit_stages(rhs, T, t, y, h, p, K, Y, ynew)
    rhs(t + h, ynew, p, K[s])
    embedded_error(T, h, K, yerr)
    return s


@jit_hot
def explicit_stages(rhs, T, t, y, h, p, K, Y, ynew):
    """The stages of an explicit trial step: K[1:s] and ``ynew`` (not K[s] = f(t + h, ynew),
    which the caller evaluates: :func:`trial`, or the driver with the kernel's fused
    ``rhs_outputs`` when it observes outputs). The internal stage states
    Y[i] = y + h sum_j a_ij K[j] are built in Y[1:s] and kept there: the event locator's
    stage check (events._stage_pullback) and the tangent loop's stages
    (tangent_step.tangent_trial) are taken at them."""
    s = T.shape[1] - 1
    for i in range(1, s):
        combine(y, h, T, i, K, i, Y[i])
        rhs(t + T[s + 2, i] * h, Y[i], p, K[i])
    combine(y, h, T, s, K, s, ynew)


@jit
def stage_states(T, y, h, K, Y):
    """The internal stage states Y[i] = y + h sum_j a_ij K[j], i = 1 .. s - 1 (Y[0] = y): what
    an explicit trial leaves in Y, rebuilt for a Rosenbrock method's (its packed A holds the
    stage states' a_ij), whose trial does not write them."""
    s = T.shape[1] - 1
    for i in range(y.shape[0]):
        Y[0, i] = y[i]
    for r in range(1, s):
        combine(y, h, T, r, K, r, Y[r])


@jit_hot
def is_rosenbrock(T):
    """Whether the packed tableau is a Rosenbrock method's (more rows, standard header)."""
    return T[0, 0] == 0.0 and T.shape[0] > T.shape[1] + 3


@jit
def dense1(rc, theta, i):
    """Component i of the dense output at theta (units of the step): Horner in the nested
    form of the module docstring, theta and 1 - theta alternating (any number of rows)."""
    th1 = 1.0 - theta
    m = rc.shape[0]
    if m == 5:
        return rc[0, i] + theta * (rc[1, i] + th1 * (rc[2, i] + theta * (rc[3, i]
                                                                          + th1 * rc[4, i])))
    v = rc[m - 1, i]
    for r in range(m - 2, -1, -1):
        v = rc[r, i] + (theta if r % 2 == 0 else th1) * v
    return v


@jit
def dense(rc, theta, out):
    """The dense output at theta (units of the step) into ``out``."""
    for i in range(out.shape[0]):
        out[i] = dense1(rc, theta, i)


@jit
def build_rc(T, y, ynew, K, h, rc):
    """Dense-output coefficients of the step (t, y) -> (t + h, ynew) (module docstring; a
    Rosenbrock method's own extension: rosenbrock.rosenbrock_rc)."""
    s = T.shape[1] - 1
    if is_rosenbrock(T):
        rosenbrock_rc(T, y, ynew, K, h, rc)
        return
    ext = extended(T)
    for i in range(y.shape[0]):
        hermite_rows(y, ynew, K, h, s, rc, i)
        a = 0.0
        for j in range(s + 1):
            a += T[s + 3, j] * K[j, i]
        rc[4, i] = h * a
        if ext:  # without the extra stages: the cubic Hermite interpolant
            for r in range(4, rc.shape[0]):
                rc[r, i] = 0.0


@jit
def dense_rc(rhs, T, p, t, y, ynew, K, h, rc):
    """The method's full dense output of the step (t, y) -> (t + h, ynew): :func:`build_rc`,
    or for an extended-layout method (DOP853) with room in ``rc`` its extension with the extra
    stages (dop853.extended_rc). Returns the number of rhs calls it made."""
    if extended(T) and rc.shape[0] >= 4 + int(T[0, 2]):
        return extended_rc(rhs, T, p, t, y, ynew, K, h, rc)
    build_rc(T, y, ynew, K, h, rc)
    return 0


@jit_hot
def dense_rows(T):
    """Rows of dense-output coefficients the method's full dense output needs."""
    return 4 + int(T[0, 2]) if extended(T) else 5


@jit
def line_rc(y, yb, rc):
    """Dense-output coefficients of the straight segment y -> yb (the nudge)."""
    for i in range(y.shape[0]):
        rc[0, i] = y[i]
        rc[1, i] = yb[i] - y[i]
        for r in range(2, rc.shape[0]):
            rc[r, i] = 0.0
