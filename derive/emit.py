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
import pprint
import re
import sys
import textwrap
from pathlib import Path
from types import ModuleType

import sympy as sp

from .bodies import (
    _assignments,
    _drop_dirac,
    _function_body,
    _fused_body,
    _matrix_body,
    _names,
    _nonzeros,
)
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

_GENERATOR_FILES = ("emit.py", "bodies.py", "printer.py", "model.py", "lagrange.py",
                    "scaling.py")


def generator_hash() -> str:
    """SHA-256 of the generator's own source files and the SymPy version that prints."""
    h = hashlib.sha256(sp.__version__.encode())
    here = Path(__file__).parent
    for name in _GENERATOR_FILES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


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
    ``jac``'s, into locals ``jac_<r>_<q>``; then :func:`_product_loop`. Returns tr J.
    """
    variable = [(i, j, e) for i, j, e in entries if not e.is_number]
    body = _function_body([e for *_, e in variable], [f"jac_{i}_{j}" for i, j, _ in variable],
                          *args) if variable else ""
    text = _product_loop(entries, n)
    return f"{body}\n{text}" if body else text


def _rhs_jvp_body(f_exprs: list[sp.Expr], entries: list[tuple[int, int, sp.Expr]], n: int,
                  args: tuple) -> str:
    """The body of ``rhs_jvp``: ``rhs``'s body into ``dy``, then ``jvp``'s, each printed as
    the function alone prints it (so both results are bit for bit those of ``rhs`` and
    ``jvp``: a tangent run takes the same steps with or without it). jvp's temporaries are
    renumbered after rhs's and its unpacking lines that rhs's body has are dropped; what the
    two compute alike (the same operations on the same operands) the compiler computes once.
    """
    rhs = _function_body(f_exprs, [f"dy[{i}]" for i in range(n)], *args)
    jvp = _jvp_body(entries, n, args)
    temporary = re.compile(r"\bc(\d+)\b")
    m = 1 + max((int(i) for i in temporary.findall(rhs)), default=-1)
    jvp = temporary.sub(lambda t: f"c{int(t.group(1)) + m}", jvp)
    seen = set(rhs.splitlines())
    return rhs + "\n" + "\n".join(line for line in jvp.splitlines() if line not in seen)


def _product_loop(entries: list[tuple[int, int, sp.Expr]], n: int) -> str:
    """Column by column of Z, each row of J Z as the sum over that row's structural nonzeros
    only (a numeric entry is printed as a literal, 1 and -1 as a copy and a negation: the
    kinematic rows of a mechanical model cost nothing; the others read ``jac_<r>_<q>``), and
    ``return`` tr J, the sum of the diagonal entries."""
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
    return textwrap.indent("\n".join(loop), "    ")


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
    :func:`_fused_body`), ``jvp(t, y, p, Z, out)`` (J Z from J's structural nonzeros),
    ``rhs_jvp(t, y, p, Z, dy, out)`` (both at one point in one call: the tangent loop's
    stages) and ``METADATA`` (plain literals the runtime reads instead of
    inferring anything from names).
    """
    fo = system or first_order(model)
    body = _MODULE.format_map(_module_fields(model, fo))
    return _header(model, fo).replace("{body_hash}", body_hash(body)) + body


def _module_fields(model: ModelDefinition, fo: FirstOrderSystem) -> dict:
    """The fields of :data:`_MODULE`: the module's constants and its functions' bodies."""
    printer = KernelPrinter()
    n = len(fo.states)
    jac_matrix = fo.jacobian()
    jac_entries = _nonzeros(jac_matrix)
    args = (fo.states, fo.params, fo.tau, printer)
    n_ev = len(fo.events)
    out_targets = [f"out[{i}]" for i in range(len(fo.outputs))]
    if n_ev:
        ev_jac_body = _matrix_body(_nonzeros(fo.event_jacobian()), args)
        dt = [_drop_dirac(e) for e in fo.event_dt()]
        ev_dt_body = _assignments(dt, [f"out[{i}]" for i in range(n_ev)], args)
    else:
        ev_jac_body = ev_dt_body = "    pass"
    return {
        "variant": model.name, "options": dict(sorted(model.options.items())),
        "model_hash": model.fingerprint(), "generator_hash": generator_hash(),
        "state_names": _names(fo.states), "param_names": _names(fo.params),
        "output_names": tuple(fo.output_names), "angle_outputs": tuple(fo.angle_outputs),
        "event_names": tuple(fo.event_names), "event_switches": tuple(fo.event_switches),
        "n_states": n, "n_params": len(fo.params), "n_outputs": len(fo.outputs),
        "n_events": n_ev,
        "second_order_half": _second_order_half(jac_matrix.applyfunc(_drop_dirac)),
        "jac_nonzeros": len(jac_entries),
        "metadata": pprint.pformat(model.metadata(), width=96, sort_dicts=False),
        "tau": fo.tau.name,
        "rhs_body": _function_body(list(fo.f), [f"out[{i}]" for i in range(n)], *args),
        "jac_body": _matrix_body(jac_entries, args),
        "jvp_body": _jvp_body(jac_entries, n, args),
        "rhs_jvp_body": _rhs_jvp_body(list(fo.f), jac_entries, n, args),
        "jac_dt_body": _jac_dt_body(jac_entries, fo, args),
        "ev_body": _assignments(list(fo.events), [f"out[{i}]" for i in range(n_ev)], args),
        "ev_jac_body": ev_jac_body, "ev_dt_body": ev_dt_body,
        "out_body": _assignments(list(fo.outputs), out_targets, args),
        "fused_body": _fused_body(list(fo.f), [f"dy[{i}]" for i in range(n)],
                                  list(fo.outputs), out_targets, *args),
    }


#: The kernel module after its header (:func:`kernel_source`), a ``str.format`` template.
_MODULE = '''
import math

import numba

VARIANT = {variant!r}
OPTIONS = {options!r}
MODEL_HASH = {model_hash!r}
GENERATOR_HASH = {generator_hash!r}
STATE_NAMES = {state_names}
PARAM_NAMES = {param_names}
OUTPUT_NAMES = {output_names!r}
ANGLE_OUTPUTS = {angle_outputs!r}
EVENT_NAMES = {event_names!r}
EVENT_SWITCHES = {event_switches!r}
N_STATES = {n_states}
N_PARAMS = {n_params}
N_OUTPUTS = {n_outputs}
N_EVENTS = {n_events}
HAS_RHS_OUTPUTS = True
HAS_JVP = True
HAS_RHS_JVP = True
HAS_JAC_DT = True
SECOND_ORDER_HALF = {second_order_half}
JAC_NONZEROS = {jac_nonzeros}
METADATA = {metadata}


@numba.njit(cache=True, error_model="numpy")
def rhs(t, y, p, out):
    """dy/d{tau} of the model's first-order system; writes ``out`` in place."""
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
def rhs_jvp(t, y, p, Z, dy, out):
    """``rhs`` into ``dy`` and ``jvp`` into ``out`` (both bit for bit) in one call; returns
    tr J(t, y) (a tangent step's stage)."""
{rhs_jvp_body}


@numba.njit(cache=True, error_model="numpy")
def jac_dt(t, y, p, out):
    """J = d(rhs)/dy into ``out[:N_STATES]`` and df/d{tau} (at fixed y) into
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
    """d events_i / d{tau} (explicit time dependence), shape (N_EVENTS,)."""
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
