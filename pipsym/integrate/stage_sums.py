"""The stage sums of the explicit methods, and the tangent loop's stages unrolled per built-in
method.

Every explicit trial step forms sums of the stage derivatives: the stage states
``Y_i = y + h sum_{j < i} a_ij k_j``, the new state (row s: the weights b) and the error estimate
``h sum_j e_j k_j`` (row s + 1). The generic loop (:func:`combine`) reads the coefficients from
the packed tableau and makes one pass over the vector per nonzero coefficient: load,
multiply-add and store every entry, then the next coefficient. At the sizes of these systems
that per-pass cost, not the arithmetic, is the price of a step: DOPRI5's six stage sums over 3
entries cost 66 ns, about as much as over 12 (69 ns), and the tangent loop forms them again over
the n k entries of the tangent block.

For the built-in explicit methods (:data:`~pipsym.integrate.tableaus.UNROLLED`) two pieces are
generated here, at import, from their tableaus:

* the tangent loop's whole trial, straight-line (``fused_unrolled``, for
  tangent_step.fused_stages): per stage the state's and the tangent vectors' sums, each one pass
  over its vector with the coefficients in registers,

      out[m] = y[m] + c_0 K[0, m] + c_2 K[2, m] + ...,   c_j = h a_ij,

  then the stage's ``rhs_jvp`` call, with the nodes and weights as literals and no branch per
  row;
* the error estimate (``embedded_error``), DOP853's two estimates in the same pass and mixed
  there (dop853.mixed_error: err5 |err5| / sqrt(err5^2 + 0.01 err3^2)), without the workspace
  the generic path needs.

The products are added in the same order (left to right) as the generic loops, so every result
is bit for bit the generic one (``tests/test_stage_sums.py``). Measured: DOPRI5's sums over the
3 + 9 entries of Lorenz's state and tangent block 177 -> 67 ns a step, DOP853's over the riser's
6 + 36 entries 645 -> 299 ns; a fused Lorenz trial 169 -> 133 ns, and a whole
``pipsym.lyapunov`` run of Lorenz (T = 1000, DOPRI5 at rtol 3e-3) 7.6 -> 5.5 ms. The per-method
functions are compiled once and called, not inlined: inlined at every call site of every driver
variant (with the plain driver's stages generated the same way) they tripled the drivers'
compile time, for about 2 % of a trial.

The packed tableau of a built-in method carries its position in UNROLLED + 1 in T[0, s] (row 0
of A is empty; :meth:`~pipsym.integrate.tableaus.Method.packed`); every other tableau (a
user's method, a Rosenbrock method) has 0 there and takes the generic loops. The compiled
drivers' cached entry points are named by the hash of this package's sources
(driver.SOURCE_HASH): the built-in tableaus are in those sources, so a changed coefficient
recompiles them.
"""

from __future__ import annotations

from typing import Any

from .config import jit, jit_hot
from .dop853 import _mix, _rows, extended, mixed_error
from .tableaus import UNROLLED

__all__ = ["combine", "embedded_error", "fused_unrolled", "generated_source"]


@jit_hot
def combine(y, h, T, row, K, ncols, out):
    """out = y + h sum_{j < ncols} T[row, j] K[j] (zero coefficients skipped): one pass over
    the vector per coefficient (the loop every tableau can run)."""
    n = y.shape[0]
    for i in range(n):
        out[i] = y[i]
    for j in range(ncols):
        a = h * T[row, j]
        if a != 0.0:
            for i in range(n):
                out[i] += a * K[j, i]


@jit
def _error_generic(T, h, K, yerr, e3):
    """yerr = h sum_j (b_j - b_hat_j) K[j], mixed with DOP853's second estimate
    (dop853.mixed_error, with the workspace ``e3`` when it is given)."""
    s = T.shape[1] - 1
    n = yerr.shape[0]
    for i in range(n):
        yerr[i] = 0.0
    for j in range(s + 1):
        e = h * T[s + 1, j]
        if e != 0.0:
            for i in range(n):
                yerr[i] += e * K[j, i]
    if extended(T):
        mixed_error(T, h, K, yerr, e3)


# ----------------------------------------------------------------------------------------------
# the generated sums
# ----------------------------------------------------------------------------------------------


def _binds(coefs: dict[int, float]) -> list[str]:
    """Statements binding the coefficients scaled by h, ``c<j> = h * a_j``."""
    return [f"c{j} = h * {v!r}" for j, v in coefs.items()]


def _terms(coefs: dict[int, float], K: str, bound: bool = True) -> str:
    """The sum's terms ``+ c<j> * K[j, m]`` (or with the literal coefficients)."""
    return "".join(f" + {f'c{j}' if bound else repr(v)} * {K}[{j}, m]"
                   for j, v in coefs.items())


def _error_source(tag: int, T: Any) -> str:
    """``_error_<tag>(h, K, yerr)``: embedded_error of the tableau T (with DOP853's mixing)."""
    s = T.shape[1] - 1
    err = {j: float(T[s + 1, j]) for j in range(s + 1) if T[s + 1, j] != 0.0}
    terms = _terms(err, "K")
    lines = [f"def _error_{tag}(h, K, yerr):", *[f"    {b}" for b in _binds(err)],
             "    for m in range(yerr.shape[0]):"]
    if T[0, 0] != 1.0:  # not the extended layout (dop853.extended)
        lines.append(f"        yerr[m] = 0.0{terms}")
        return "\n".join(lines)
    r3 = _rows.py_func(T)[5]  # the order-3 error weights' row (extended layout)
    low = {j: float(T[r3, j]) for j in range(s + 1) if T[r3, j] != 0.0}
    terms3 = _terms(low, "K", bound=False)
    lines += [f"        e5 = 0.0{terms}", f"        e3 = 0.0{terms3}",
              "        yerr[m] = _mix(e5, e3 * h)"]
    return "\n".join(lines)


def _stage_lines(T: Any, i: int, pairs: tuple[tuple[str, str, str], ...]) -> list[str]:
    """Row i's sums (the coefficients bound once, then one pass per (out, base, K) pair)."""
    coefs = {j: float(T[i, j]) for j in range(i) if T[i, j] != 0.0}
    lines = [f"    {b}" for b in _binds(coefs)]
    for out, base, K in pairs:
        lines += [f"    for m in range({base}.shape[0]):",
                  f"        {out}[m] = {base}[m]{_terms(coefs, K)}"]
    return lines


def _fused_source(tag: int, T: Any) -> str:
    """``_fused_<tag>(rhs_jvp, t, y, h, p, K, Y, ynew, PhiF, PhinF, Phin, KPF, KP, tr0)``:
    tangent_step.fused_stages, straight-line; returns (the step's quadrature of tr J, tr J at
    the step end), the quadrature summed in the same order."""
    s = T.shape[1] - 1
    lines = [f"def _fused_{tag}(rhs_jvp, t, y, h, p, K, Y, ynew, PhiF, PhinF, Phin, KPF, KP, "
             "tr0):", f"    tr = h * {float(T[s, 0])!r} * tr0"]
    for i in range(1, s + 1):
        out = f"Y[{i}]" if i < s else "ynew"
        lines += [f"    yi = {out}",
                  *_stage_lines(T, i, (("yi", "y", "K"), ("PhinF", "PhiF", "KPF")))]
        ti = f"t + {float(T[s + 2, i])!r} * h" if i < s else "t + h"
        call = f"rhs_jvp({ti}, yi, p, Phin, K[{i}], KP[{i}])"
        lines.append(f"    tr += h * {float(T[s, i])!r} * {call}" if i < s
                     else f"    return tr, {call}")
    return "\n".join(lines)


def _dispatch(head: str, call: str, fallback: str) -> list[str]:
    """A dispatcher ``head`` running ``call`` (with {i}: the tag) for each tag, else
    ``fallback``."""
    lines = [head, "    tag = T[0, T.shape[1] - 1]"]
    for i in range(1, len(UNROLLED) + 1):
        lines += [f"    {'if' if i == 1 else 'elif'} tag == {float(i)!r}:",
                  "        " + call.format(i=i)]
    return [*lines, "    " + fallback, ""]


def _dispatch_source() -> str:
    """The dispatchers: the generated functions chosen by T[0, s]."""
    return "\n".join([
        *_dispatch("def _error_unrolled(T, h, K, yerr):",
                   "return _error_{i}(h, K, yerr) is None", "return False"),
        *_dispatch("def fused_unrolled(rhs_jvp, T, t, y, h, p, K, Y, ynew, PhiF, PhinF, Phin, "
                   "KPF, KP, tr0):",
                   "tr, tr_end = _fused_{i}(rhs_jvp, t, y, h, p, K, Y, ynew, PhiF, PhinF, "
                   "Phin, KPF, KP, tr0)\n        return True, tr, tr_end",
                   "return False, 0.0, 0.0")])


def generated_source() -> str:
    """The source of the generated sums (deterministic: the built-in tableaus, in order)."""
    parts = []
    for i, method in enumerate(UNROLLED, start=1):
        T = method.packed()
        parts += [_error_source(i, T), _fused_source(i, T)]
    return "\n\n".join([*parts, _dispatch_source()])


def _compile() -> dict:
    """Run the generated source; its functions compiled like the helpers they replace."""
    ns: dict[str, Any] = {"_mix": _mix}
    code = compile(generated_source(), "<pipsym.integrate.stage_sums: generated>", "exec")
    # every function is defined first; each is then jitted, and compiled on first use, when
    # the names it calls are already the jitted ones
    exec(code, ns)  # noqa: S102 (our own generated source, above)
    dispatchers = ("_error_unrolled", "fused_unrolled")
    # the per-method functions are compiled once and called (inlined at every call site of
    # every driver variant, they tripled the drivers' compile time for ~2 % of a trial); the
    # dispatchers, a comparison per method, are inlined
    for name in [k for k in ns if k.startswith(("_error_", "_fused_"))
                 and k not in dispatchers]:
        ns[name] = jit(ns[name])
    for name in dispatchers:
        ns[name] = jit_hot(ns[name])
    return ns


_NS = _compile()
_error_unrolled = _NS["_error_unrolled"]
fused_unrolled = _NS["fused_unrolled"]
fused_unrolled.__doc__ = """tangent_step.fused_stages straight-line for a built-in tableau:
(whether it was one, the step's quadrature of tr J, tr J at the step end)."""


@jit
def embedded_error(T, h, K, yerr, e3=None):
    """The error estimate ``yerr`` = h sum_j (b_j - b_hat_j) K[j] (zero without an embedded
    pair); DOP853's is mixed with its second estimate (dop853.mixed_error). A built-in tableau
    runs its unrolled sum (module docstring), any other the generic one, which takes the
    workspace ``e3`` (as long as ``yerr``) for DOP853's second estimate when it is given."""
    if not _error_unrolled(T, h, K, yerr):
        _error_generic(T, h, K, yerr, e3)
