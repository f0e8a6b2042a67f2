"""The statements of a kernel function: common subexpressions, then assignments.

:func:`_function_body` is the one way every emitted function (``derive.emit``: rhs, jac, jvp,
jac_dt, events, outputs; ``derive.emit_lanes``: the lane kernels; the C anchor of the
benchmarks) turns SymPy expressions into statements: one CSE over the expressions written
together (sin and cos of one angle printed side by side, so LLVM fuses them into one
``sincos``), the states and parameters that the statements use unpacked from ``y`` and ``p``,
then the printed temporaries and the targets. :func:`_fused_body` writes two sets of targets
that share temporaries (the rhs and the outputs) in one function.
"""

from __future__ import annotations

import keyword
import re
import textwrap

import sympy as sp

from .printer import KernelPrinter


def _drop_dirac(expr: sp.Expr) -> sp.Expr:
    """Derivatives of sign/Heaviside vanish away from the switching surfaces."""
    return expr.replace(lambda e: isinstance(e, sp.DiracDelta), lambda e: sp.S.Zero)


_RESERVED = frozenset({"t", "y", "p", "dy", "out", "Z", "col", "math", "numba", "abs", "float",
                       "int", "min", "max", "pow", "round"}) | frozenset(keyword.kwlist)


def _reserved(name: str) -> bool:
    """Whether a symbol's name cannot be a local variable of a kernel function as it stands."""
    return name in _RESERVED or re.fullmatch(r"c\d+|z\d+|jac_\d+_\d+", name) is not None


def _local_names(
    exprs: list[sp.Expr], states: tuple[sp.Symbol, ...], params: tuple[sp.Symbol, ...]
) -> tuple[list[sp.Expr], tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """Rename the states and parameters whose names would shadow the function's arguments,
    ``math``, a CSE temporary ``c<k>`` or a Python keyword (a trailing underscore)."""
    rename = {s: sp.Symbol(f"{s.name}_", **s.assumptions0)
              for s in (*states, *params) if _reserved(s.name)}
    if not rename:
        return [sp.sympify(e) for e in exprs], states, params
    return ([sp.sympify(e).xreplace(rename) for e in exprs],
            tuple(rename.get(s, s) for s in states), tuple(rename.get(s, s) for s in params))


def _sincos_pairs(exprs: list[sp.Expr]) -> list[sp.Expr]:
    """``sin(a)`` and ``cos(a)`` for every argument ``a`` whose sine and cosine both occur.

    Passed to :func:`sympy.cse` as extra expressions, they become temporaries of their own
    (an occurrence inside one larger expression would otherwise stay inline), which
    :func:`_pair_sincos` then puts side by side.
    """
    atoms = set().union(*(e.atoms(sp.sin, sp.cos) for e in exprs)) if exprs else set()
    args = {f.args[0] for f in atoms if isinstance(f, sp.sin)} & \
        {f.args[0] for f in atoms if isinstance(f, sp.cos)}
    return [f(a) for a in sorted(args, key=sp.default_sort_key) for f in (sp.sin, sp.cos)]


def _pair_sincos(replacements: list[tuple[sp.Symbol, sp.Expr]]) -> list[tuple[sp.Symbol, sp.Expr]]:
    """Move each ``cos(a)`` temporary next to its ``sin(a)`` (or the other way round).

    LLVM fuses ``sin(a)`` and ``cos(a)`` into one libm ``sincos`` call -- as gcc does for the
    C anchor -- only when both calls sit in one basic block; the branches of a Piecewise
    between them split blocks. The later of the two moves up to just after the earlier one:
    its argument is defined there, so the order stays valid and every value is unchanged.
    """
    out = list(replacements)
    for sine in [e for _, e in out if isinstance(e, sp.sin)]:
        where = [i for i, (_, e) in enumerate(out) if e in (sine, sp.cos(sine.args[0]))]
        if len(where) == 2:
            out.insert(where[0] + 1, out.pop(where[1]))
    return out


def _cse(exprs: list[sp.Expr], start: int = 0) -> tuple[list[tuple[sp.Symbol, sp.Expr]],
                                                        list[sp.Expr]]:
    """``sympy.cse`` with the emitter's options and the sine/cosine pairing (temporaries
    ``c<start>``, ``c<start+1>``, ...)."""
    extra = _sincos_pairs(exprs)
    replacements, reduced = sp.cse(
        exprs + extra, symbols=sp.numbered_symbols("c", start=start), order="canonical"
    )
    return _pair_sincos(replacements), reduced[:len(exprs)]


def _unpack_lines(used: set, states: tuple[sp.Symbol, ...], params: tuple[sp.Symbol, ...],
                  tau: sp.Symbol, printer: KernelPrinter) -> list[str]:
    """Local names for the time, the states and the parameters the body uses (read through
    ``printer.load``)."""
    lines = []
    if tau in used and tau.name != "t":
        lines.append(f"{tau.name} = t")
    lines += [f"{s.name} = {printer.load('y', i)}" for i, s in enumerate(states) if s in used]
    lines += [f"{s.name} = {printer.load('p', i)}" for i, s in enumerate(params) if s in used]
    return lines


def _free(pairs) -> set:
    """The free symbols of the expressions of ``(name, expr)`` pairs."""
    return set().union(set(), *(sp.sympify(e).free_symbols for _, e in pairs))


def _body_text(pairs, states: tuple[sp.Symbol, ...], params: tuple[sp.Symbol, ...],
               tau: sp.Symbol, printer: KernelPrinter) -> str:
    """The indented statements: the unpacking of what ``pairs`` use, then one assignment per
    ``(target, expression)`` pair, in order."""
    lines = _unpack_lines(_free(pairs), states, params, tau, printer)
    lines += [f"{getattr(target, 'name', target)} = {printer.doprint(e)}" for target, e in pairs]
    return textwrap.indent("\n".join(lines), "    ")


def _function_body(
    exprs: list[sp.Expr],
    targets: list[str],
    states: tuple[sp.Symbol, ...],
    params: tuple[sp.Symbol, ...],
    tau: sp.Symbol,
    printer: KernelPrinter,
) -> str:
    """Unpack ``y`` and ``p``, compute the CSE temporaries and assign the targets.

    A state or parameter whose name would shadow the function's arguments, ``math``, a CSE
    temporary ``c<k>`` or a Python keyword gets a trailing underscore as its local name.
    """
    exprs, states, params = _local_names(exprs, states, params)
    replacements, reduced = _cse(exprs)
    return _body_text([*replacements, *zip(targets, reduced, strict=True)], states, params, tau,
                      printer)


def _full_expressions(replacements: list[tuple[sp.Symbol, sp.Expr]]) -> dict[sp.Expr, sp.Symbol]:
    """Each CSE temporary's expression in the original symbols, mapped to the temporary."""
    full: dict[sp.Symbol, sp.Expr] = {}
    for sym, e in replacements:
        full[sym] = e.xreplace(full)
    return {e: sym for sym, e in full.items()}


def _fused_body(
    f_exprs: list[sp.Expr],
    f_targets: list[str],
    g_exprs: list[sp.Expr],
    g_targets: list[str],
    states: tuple[sp.Symbol, ...],
    params: tuple[sp.Symbol, ...],
    tau: sp.Symbol,
    printer: KernelPrinter,
) -> str:
    """Two expression sets in one body, the second reusing the first one's temporaries.

    The first set (the rhs) is printed exactly as :func:`_function_body` prints it alone, so
    its values are bit for bit those of the stand-alone function. In the second set (the
    outputs) every subexpression that is also a temporary of the first is replaced by that
    temporary (the same IEEE operations, computed once); the rest gets its own CSE, with
    temporaries numbered on.
    """
    f_exprs, states_, params_ = _local_names(f_exprs, states, params)
    g_exprs, _, _ = _local_names(g_exprs, states, params)
    replacements, reduced = _cse(f_exprs)
    shared = _full_expressions(replacements)
    g_replacements, g_reduced = _cse([e.xreplace(shared) for e in g_exprs],
                                     start=len(replacements))
    pairs = [*replacements, *zip(f_targets, reduced, strict=True), *g_replacements,
             *zip(g_targets, g_reduced, strict=True)]
    return _body_text(pairs, states_, params_, tau, printer)


def _names(symbols) -> str:
    return "(" + "".join(f"{s.name!r}, " for s in symbols).rstrip(" ") + ")"


def _assignments(exprs: list[sp.Expr], targets: list[str], args: tuple) -> str:
    """The body of one kernel function (``pass`` when there is nothing to write)."""
    return _function_body(exprs, targets, *args) if exprs else "    pass"


def _nonzeros(mat: sp.Matrix) -> list[tuple[int, int, sp.Expr]]:
    """The nonzero entries of a derivative matrix (Dirac terms of sign, Heaviside and
    Piecewise switches are dropped: they vanish off the switching surfaces)."""
    entries = [(i, j, _drop_dirac(mat[i, j])) for i in range(mat.rows) for j in range(mat.cols)]
    return [(i, j, e) for i, j, e in entries if e != 0]


def _matrix_body(entries: list[tuple[int, int, sp.Expr]], args: tuple) -> str:
    """Zero ``out`` and write the given entries of a matrix."""
    body = _function_body([e for _, _, e in entries],
                          [f"out[{i}, {j}]" for i, j, _ in entries], *args)
    return "    out[:, :] = 0.0\n" + body
