"""Emit a dimensionless first-order system as a numba kernel module.

Each layer is usable alone: :func:`kernel_source` returns the module's source text,
:func:`write_kernel` writes it, and :func:`load_kernel` imports a written module from any folder.
The printer turns Piecewise, sign and abs into plain scalar branches (conditional expressions
that numba compiles to real branches; ``lambdify``'s ``np.select`` output does not compile under
numba), common subexpressions are eliminated, and every file starts with a header naming its
generator and the content hashes of the model definition and of the generator.
"""

from __future__ import annotations

import hashlib
import importlib.util
import keyword
import pprint
import re
import sys
import textwrap
from pathlib import Path
from types import ModuleType

import sympy as sp

from .model import FirstOrderSystem, ModelDefinition, branchwise_jacobian, first_order
from .printer import INTEGER_POWERS, KernelPrinter, integer_power

__all__ = [
    "INTEGER_POWERS",
    "KernelPrinter",
    "generator_hash",
    "integer_power",
    "kernel_source",
    "load_kernel",
    "read_stamp",
    "write_kernel",
]

_GENERATOR_FILES = ("emit.py", "printer.py", "model.py", "lagrange.py", "scaling.py")


def generator_hash() -> str:
    """SHA-256 of the generator's own source files and the SymPy version that prints."""
    h = hashlib.sha256(sp.__version__.encode())
    here = Path(__file__).parent
    for name in _GENERATOR_FILES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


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


def _product_term(coefficient: sp.Expr, name: str, factor: str) -> str:
    """One term ``J_rq z_q`` of a row of J Z as text (a unit coefficient is not multiplied)."""
    if coefficient == 1:
        return factor
    if coefficient == -1:
        return f"-{factor}"
    return f"{float(coefficient)!r}*{factor}" if coefficient.is_number else f"{name}*{factor}"


def _jvp_body(entries: list[tuple[int, int, sp.Expr]], n: int, args: tuple) -> str:
    """The body of ``jvp``: J(t, y) Z without J in memory.

    The nonzero entries that are not numbers are computed once, through the same CSE as
    ``jac``'s, into locals ``jac_<r>_<q>``; then, column by column of Z, each row of J Z is
    the sum over that row's structural nonzeros only (a numeric entry is printed as a
    literal, 1 and -1 as a copy and a negation: the kinematic rows of a mechanical model
    cost nothing). Returns tr J, the sum of the diagonal entries.
    """
    variable = [(i, j, e) for i, j, e in entries if not e.is_number]
    body = _function_body([e for *_, e in variable], [f"jac_{i}_{j}" for i, j, _ in variable],
                          *args) if variable else ""
    rows: dict[int, list[str]] = {i: [] for i in range(n)}
    for i, j, e in entries:
        rows[i].append(_product_term(e, f"jac_{i}_{j}", f"z{j}"))
    used = sorted({j for _, j, _ in entries})
    loop = ["for col in range(Z.shape[1]):"]
    loop += [f"    z{j} = Z[{j}, col]" for j in used]
    loop += [f"    out[{i}, col] = {' + '.join(terms) if terms else '0.0'}"
             for i, terms in rows.items()]
    diagonal = [repr(float(e)) if e.is_number else f"jac_{i}_{j}" for i, j, e in entries
                if i == j]
    loop.append(f"return {' + '.join(diagonal) if diagonal else '0.0'}")
    text = textwrap.indent("\n".join(loop), "    ")
    return f"{body}\n{text}" if body else text


def _jac_dt_body(jac_entries: list[tuple[int, int, sp.Expr]], fo: FirstOrderSystem,
                 args: tuple) -> str:
    """The body of ``jac_dt``: J's structural nonzeros into ``out[:n]`` and the nonzeros of
    f_t = df/dtau at fixed y into ``out[n]``, through one CSE (the drive's time derivative
    shares the contact and friction branches' temporaries with J). Entries that are
    structurally zero are not written: the caller zeroes ``out`` once (a Rosenbrock method
    calls this at every step into the same workspace, and the zeroing of the dense n x n
    block would cost as much as a tenth of the call).
    """
    n = len(fo.states)
    ft = _nonzeros(branchwise_jacobian(fo.f, (fo.tau,)).T)
    entries = [*jac_entries, *((n, j, e) for _, j, e in ft)]
    return _function_body([e for *_, e in entries], [f"out[{i}, {j}]" for i, j, _ in entries],
                          *args)


def _second_order_half(jac: sp.Matrix) -> int:
    """m = n / 2 if the first m rows of J are [0 | I] identically (the first m equations are
    x_i' = v_i, as in every mechanical model), else 0: ``SECOND_ORDER_HALF``, with which a
    Rosenbrock method solves W through its Schur complement without reading the structure
    off J at every step."""
    n = jac.rows
    m = n // 2
    if n < 2 or 2 * m != n:
        return 0
    ok = all(jac[i, j] == (1 if j == m + i else 0) for i in range(m) for j in range(n))
    return m if ok else 0


def _header(model: ModelDefinition, fo: FirstOrderSystem) -> str:
    """The module docstring: name, source, the model's own description, options, the stamp
    (``{body_hash}`` is filled in last) and the layout of ``y`` and ``p``."""
    state_doc = "\n".join(f"    y[{i:2d}] = {s.name}" for i, s in enumerate(fo.states))
    param_doc = "\n".join(f"    p[{i:2d}] = {s.name}" for i, s in enumerate(fo.params))
    options = ", ".join(f"{k}={v!r}" for k, v in model.options.items())
    source = f" in\n``{model.source}``" if model.source else ""
    description = textwrap.fill(model.description, 96) if model.description else ""
    header = f'''"""Kernel ``{model.name}`` -- GENERATED, DO NOT EDIT.

Generated by ``pipsym derive`` (pipsym.derive.emit) from the model definition{source}.
Edit the model and regenerate instead.

{description}
{f"Model options: {options}." if options else ""}

Model definition hash: {model.fingerprint()}
Generator hash:        {generator_hash()}
Body hash:             {{body_hash}}

Independent variable: {fo.tau.name}. State vector y:
{state_doc}
Parameter vector p (PARAM_NAMES):
{param_doc}
"""
'''
    return re.sub(r"\n{3,}", "\n\n", header)


def kernel_source(model: ModelDefinition, system: FirstOrderSystem | None = None) -> str:
    """The full source text of the kernel module for ``model`` (deterministic).

    Besides ``rhs``, ``jac``, ``events`` and ``outputs`` the module carries ``jac_dt`` (J and
    the time derivative f_t in one pass, for Rosenbrock methods: :func:`_jac_dt_body`),
    ``events_jac`` (d g_i / d y_j) and ``events_dt`` (d g_i / d tau), the switching-function
    gradients of the saltation matrix ``S = I + (f+ - f-) grad(g)^T / (grad(g) . f- + dg/dt)``,
    ``rhs_outputs(t, y, p, dy, out)`` (the rhs and the outputs at one point, sharing the
    rhs' temporaries: for observers that need both where they sample; see
    :func:`_fused_body`) and ``METADATA`` (plain literals the runtime reads instead of
    inferring anything from names).
    """
    fo = system or first_order(model)
    printer = KernelPrinter()
    n = len(fo.states)
    jac_matrix = fo.jacobian()
    jac_entries = _nonzeros(jac_matrix)
    args = (fo.states, fo.params, fo.tau, printer)
    rhs_body = _function_body(list(fo.f), [f"out[{i}]" for i in range(n)], *args)
    jac_body = _matrix_body(jac_entries, args)
    jvp_body = _jvp_body(jac_entries, n, args)
    jac_dt_body = _jac_dt_body(jac_entries, fo, args)
    n_ev = len(fo.events)
    ev_body = _assignments(list(fo.events), [f"out[{i}]" for i in range(n_ev)], args)
    out_targets = [f"out[{i}]" for i in range(len(fo.outputs))]
    out_body = _assignments(list(fo.outputs), out_targets, args)
    fused_body = _fused_body(list(fo.f), [f"dy[{i}]" for i in range(n)], list(fo.outputs),
                             out_targets, *args)
    if n_ev:
        ev_jac_body = _matrix_body(_nonzeros(fo.event_jacobian()), args)
        dt = [_drop_dirac(e) for e in fo.event_dt()]
        ev_dt_body = _assignments(dt, [f"out[{i}]" for i in range(n_ev)], args)
    else:
        ev_jac_body = ev_dt_body = "    pass"
    header = _header(model, fo)
    metadata = pprint.pformat(model.metadata(), width=96, sort_dicts=False)
    body = f'''
import math

import numba

VARIANT = {model.name!r}
OPTIONS = {dict(sorted(model.options.items()))!r}
MODEL_HASH = {model.fingerprint()!r}
GENERATOR_HASH = {generator_hash()!r}
STATE_NAMES = {_names(fo.states)}
PARAM_NAMES = {_names(fo.params)}
OUTPUT_NAMES = {tuple(fo.output_names)!r}
ANGLE_OUTPUTS = {tuple(fo.angle_outputs)!r}
EVENT_NAMES = {tuple(fo.event_names)!r}
EVENT_SWITCHES = {tuple(fo.event_switches)!r}
N_STATES = {n}
N_PARAMS = {len(fo.params)}
N_OUTPUTS = {len(fo.outputs)}
N_EVENTS = {n_ev}
HAS_RHS_OUTPUTS = True
HAS_JVP = True
HAS_JAC_DT = True
SECOND_ORDER_HALF = {_second_order_half(jac_matrix.applyfunc(_drop_dirac))}
JAC_NONZEROS = {len(jac_entries)}
METADATA = {metadata}


@numba.njit(cache=True, error_model="numpy")
def rhs(t, y, p, out):
    """dy/d{fo.tau.name} of the model's first-order system; writes ``out`` in place."""
{rhs_body}


@numba.njit(cache=True, error_model="numpy")
def jac(t, y, p, out):
    """d(rhs)/dy, shape (N_STATES, N_STATES), written in full into ``out``."""
{jac_body}


@numba.njit(cache=True, error_model="numpy")
def jvp(t, y, p, Z, out):
    """J(t, y) Z into ``out`` (both (N_STATES, k)) from J's structural nonzeros only, without
    forming J; returns tr J(t, y) (the tangent dynamics' product and volume rate)."""
{jvp_body}


@numba.njit(cache=True, error_model="numpy")
def jac_dt(t, y, p, out):
    """J = d(rhs)/dy into ``out[:N_STATES]`` and df/d{fo.tau.name} (at fixed y) into
    ``out[N_STATES]``, out of shape (N_STATES + 1, N_STATES), in one pass; only the structural
    nonzeros are written (zero ``out`` once before the first call). For Rosenbrock methods."""
{jac_dt_body}


@numba.njit(cache=True, error_model="numpy")
def events(t, y, p, out):
    """Switching functions EVENT_NAMES: a sign change marks a switch of the vector field."""
{ev_body}


@numba.njit(cache=True, error_model="numpy")
def events_jac(t, y, p, out):
    """d events_i / d y_j, shape (N_EVENTS, N_STATES), written in full (saltation gradients)."""
{ev_jac_body}


@numba.njit(cache=True, error_model="numpy")
def events_dt(t, y, p, out):
    """d events_i / d{fo.tau.name} (explicit time dependence), shape (N_EVENTS,)."""
{ev_dt_body}


@numba.njit(cache=True, error_model="numpy")
def outputs(t, y, p, out):
    """Derived quantities OUTPUT_NAMES."""
{out_body}


@numba.njit(cache=True, error_model="numpy")
def rhs_outputs(t, y, p, dy, out):
    """``rhs`` into ``dy`` (bit for bit) and ``outputs`` into ``out`` in one pass."""
{fused_body}
'''
    return header.replace("{body_hash}", body_hash(body)) + body


def body_hash(body: str) -> str:
    """SHA-256 of the code below a kernel module's header (detects hand edits)."""
    return hashlib.sha256(body.encode("utf-8")).hexdigest()


_HEADER_FIELDS = {
    "model": re.compile(r"^Model definition hash: ([0-9a-f]{64})$", re.M),
    "generator": re.compile(r"^Generator hash: +([0-9a-f]{64})$", re.M),
    "body": re.compile(r"^Body hash: +([0-9a-f]{64})$", re.M),
}


def read_stamp(source: str) -> dict[str, str | None]:
    """The hashes a kernel module's header records, and the hash of its actual body."""
    stamp: dict[str, str | None] = {}
    for key, pattern in _HEADER_FIELDS.items():
        m = pattern.search(source)
        stamp[key] = m.group(1) if m else None
    end = source.find('"""\n', source.find('"""') + 3)
    stamp["actual_body"] = body_hash(source[end + 4:]) if end >= 0 else None
    return stamp


def write_kernel(model: ModelDefinition, folder: str | Path) -> Path:
    """Write ``<folder>/<model.name>.py`` and return its path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{model.name}.py"
    path.write_text(kernel_source(model), encoding="utf-8")
    return path


def load_kernel(path: str | Path, module_name: str | None = None) -> ModuleType:
    """Import a kernel module written by :func:`write_kernel` from any folder."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no kernel module at {path}")
    name = module_name or f"pipsym_user_kernels.{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load a module from {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
