"""Emit the lane kernel of a model: its ``rhs`` for ``L`` trajectories in lockstep (SIMD).

A *lane module* sits next to its kernel module, at ``<kernel dir>/lanes/<name>.py``. For each
lane count ``L`` of :data:`LANE_COUNTS` it holds ``rhs_<L>(t, y, p, out)``, the kernel's right-
hand side for a flat block of ``L`` trajectories that share the time ``t`` (lane ``l`` of state
``i`` is ``y[i * L + l]``: an ``(n, L)`` C-ordered block, lanes innermost; likewise
``p[k * L + l]`` and ``out[i * L + l]``), and ``rk4_<L>(t0, y0, p, dt, n)``, the classical RK4
driver of such a block (every lane at the same step).

How the lane rhs is printed. It comes from the same SymPy expressions as the scalar ``rhs``,
through the same common-subexpression elimination and the same statements
(:func:`derive.bodies._function_body`), with a :class:`LanePrinter`:

* every state and parameter is loaded from ``y[i * L + lane]`` / ``p[k * L + lane]`` with the
  offset ``i * L`` a literal, and the whole body sits inside ``for lane in range(L)`` with ``L``
  a literal: the only loop, at constant offsets from three base pointers, which LLVM's loop
  vectorizer widens to one vector of lanes per temporary (4 doubles per ymm register);
* the Boolean connectives of Piecewise conditions are printed as the non-short-circuit ``&``,
  ``|`` (``and``/``or`` would be branches), so every Piecewise and ``sign`` (a conditional
  expression whose arms are pure arithmetic) lowers to a branch-free select: every lane
  computes both arms of the contact and stick-slip switches and keeps its own.

Numerics: each lane performs the scalar kernel's IEEE operations in the same order (the same
printed expressions, no fast-math, ``math.sin`` etc. as libm calls per lane), so a lane
reproduces the scalar ``rhs`` bit for bit, and ``rk4_<L>`` the scalar RK4 of the same statements.

Stamp: the module's header records the model-definition hash, the scalar generator's hash, the
hash of this lane generator and the body hash of the kernel module it mirrors, so ``pipsym
derive --check`` (:func:`lanes_stale`) and the runtime (:mod:`pipsym.lanes`) see a lane module
that no longer matches its kernel.
"""

from __future__ import annotations

import hashlib
import re
import textwrap
from pathlib import Path

import sympy as sp

from .bodies import _function_body
from .emit import (
    body_hash,
    generator_hash,
    kernel_source,
    read_stamp,
)
from .model import FirstOrderSystem, ModelDefinition, first_order
from .printer import KernelPrinter

__all__ = ["LANE_COUNTS", "LanePrinter", "lanes_generator_hash", "lanes_path", "lanes_source",
           "lanes_stale", "render_sources"]

LANE_COUNTS = (16, 32)
"""The lane counts emitted. LLVM vectorizes the lane loop from a trip count of 16 on (below,
its small constant trip count forbids the runtime alias checks of ``out`` against ``y`` and
``p``; ``benchmarks/bench_lockstep.py``); 16 is the sweep executor's default."""

LANES_DIR = "lanes"
"""The folder, next to the kernel modules, that holds their lane modules."""

_KERNEL_BODY = re.compile(r"^Kernel body hash: +([0-9a-f]{64})$", re.M)
_LANES_GENERATOR = re.compile(r"^Lanes generator hash: +([0-9a-f]{64})$", re.M)


def lanes_generator_hash() -> str:
    """SHA-256 of this file and of the scalar generator (:func:`derive.emit.generator_hash`)."""
    h = hashlib.sha256(generator_hash().encode())
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()


class LanePrinter(KernelPrinter):
    """The kernel printer for one lane of an ``L``-lane block.

    Parameters
    ----------
    lanes : int
        The lane count ``L`` (a literal in the printed offsets).
    lane : str
        The name of the lane loop's variable.
    """

    def __init__(self, lanes: int, lane: str) -> None:
        super().__init__()
        self.lanes, self.lane = int(lanes), lane

    def load(self, array: str, index: int) -> str:
        offset = index * self.lanes
        return f"{array}[{offset} + {self.lane}]" if offset else f"{array}[{self.lane}]"

    def _connective(self, expr: sp.Basic, op: str) -> str:
        args = sorted(expr.args, key=sp.default_sort_key)  # the scalar printer's order
        return "(" + f" {op} ".join(f"({self._print(a)})" for a in args) + ")"

    def _print_And(self, expr: sp.And) -> str:
        return self._connective(expr, "&")

    def _print_Or(self, expr: sp.Or) -> str:
        return self._connective(expr, "|")

    def _print_Not(self, expr: sp.Not) -> str:
        return f"(not ({self._print(expr.args[0])}))"


def _lane_variable(fo: FirstOrderSystem) -> str:
    """``lane``, or ``lane_``..., whichever no state, parameter or time symbol is called."""
    taken = {s.name for s in (*fo.states, *fo.params, fo.tau)}
    name = "lane"
    while name in taken:
        name += "_"
    return name


def _rhs_function(fo: FirstOrderSystem, lanes: int) -> str:
    """``rhs_<L>``: the scalar rhs' statements inside the lane loop."""
    lane = _lane_variable(fo)
    printer = LanePrinter(lanes, lane)
    n = len(fo.states)
    targets = [printer.load("out", i) for i in range(n)]
    body = _function_body(list(fo.f), targets, fo.states, fo.params, fo.tau, printer)
    if re.search(r"= [yp]\[\d+\]$", body, re.M):  # a scalar load: the hook is gone
        raise RuntimeError("derive.bodies._function_body no longer loads y and p through "
                           "printer.load: the lane kernel would read lane 0 only")
    return f'''

@numba.njit(cache=True, error_model="numpy")
def rhs_{lanes}(t, y, p, out):
    """dy/d{fo.tau.name} of {lanes} trajectories in lockstep: y[i * {lanes} + lane]."""
    for {lane} in range({lanes}):
{textwrap.indent(body, "    ")}
'''


def _rk4_function(lanes: int) -> str:
    """``rk4_<L>``: ``n`` classical RK4 steps of a block, statement for statement per lane
    ``k1 = f(t, y); k2 = f(t + h/2, y + h/2 k1); k3 = f(t + h/2, y + h/2 k2);
    k4 = f(t + h, y + h k3); y += h/6 (k1 + 2 (k2 + k3) + k4)`` with ``t = t0 + i h`` (the
    scalar bare RK4 loop's), each stage update one flat (vectorized) loop over the block. It
    calls ``rhs_<L>`` directly, so numba caches it with the module."""
    return f'''

@numba.njit(cache=True)
def rk4_{lanes}(t0, y0, p, dt, n):
    """n classical RK4 steps of a ({lanes}-lane) block, every lane at the same step dt."""
    y = y0.copy()
    size = y.size
    k1 = np.empty(size)
    k2 = np.empty(size)
    k3 = np.empty(size)
    k4 = np.empty(size)
    tmp = np.empty(size)
    h2 = 0.5 * dt
    h6 = dt / 6.0
    for i in range(n):
        t = t0 + i * dt
        rhs_{lanes}(t, y, p, k1)
        for j in range(size):
            tmp[j] = y[j] + h2 * k1[j]
        rhs_{lanes}(t + h2, tmp, p, k2)
        for j in range(size):
            tmp[j] = y[j] + h2 * k2[j]
        rhs_{lanes}(t + h2, tmp, p, k3)
        for j in range(size):
            tmp[j] = y[j] + dt * k3[j]
        rhs_{lanes}(t + dt, tmp, p, k4)
        for j in range(size):
            y[j] += h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
    return y
'''


def lanes_source(model: ModelDefinition, kernel: str,
                 system: FirstOrderSystem | None = None) -> str:
    """The source text of the lane module of ``model`` (deterministic).

    Parameters
    ----------
    model : ModelDefinition
        The model.
    kernel : str
        The source text of its kernel module (:func:`derive.emit.kernel_source`), whose body
        hash the lane module records.
    system : FirstOrderSystem, optional
        ``first_order(model)``, if already derived.

    Returns
    -------
    str
        A module with ``VARIANT``, ``MODEL_HASH``, ``KERNEL_BODY_HASH``, ``LANE_COUNTS``,
        ``N_STATES``, ``N_PARAMS`` and ``rhs_<L>``, ``rk4_<L>`` for every ``L`` of
        :data:`LANE_COUNTS`.
    """
    fo = system or first_order(model)
    kernel_body = read_stamp(kernel)["actual_body"]
    header = f'''"""Lane kernel ``{model.name}`` -- GENERATED, DO NOT EDIT.

Generated by ``pipsym derive`` (pipsym.derive.emit_lanes) from the model definition, next to
the kernel module ``{model.name}.py``: its rhs for L trajectories in lockstep, L in {LANE_COUNTS}.
Lane l of state i is y[i * L + l] (also p[k * L + l], out[i * L + l]).

Model definition hash: {model.fingerprint()}
Generator hash:        {generator_hash()}
Lanes generator hash:  {lanes_generator_hash()}
Kernel body hash:      {kernel_body}
Body hash:             {{body_hash}}
"""
'''
    body = f'''
import math

import numba
import numpy as np

VARIANT = {model.name!r}
MODEL_HASH = {model.fingerprint()!r}
KERNEL_BODY_HASH = {kernel_body!r}
LANE_COUNTS = {LANE_COUNTS!r}
N_STATES = {len(fo.states)}
N_PARAMS = {len(fo.params)}
''' + "".join(_rhs_function(fo, L) + _rk4_function(L) for L in LANE_COUNTS)
    return header.replace("{body_hash}", body_hash(body)) + body


def render_sources(model: ModelDefinition) -> tuple[str, str]:
    """``(kernel module, lane module)`` source texts of ``model``, from one derivation."""
    fo = first_order(model)
    kernel = kernel_source(model, fo)
    return kernel, lanes_source(model, kernel, fo)


def lanes_path(kernel_path: str | Path) -> Path:
    """Where the lane module of the kernel module at ``kernel_path`` lives."""
    kernel_path = Path(kernel_path)
    return kernel_path.parent / LANES_DIR / kernel_path.name


def lanes_stale(kernel_path: str | Path, fingerprint: str) -> str | None:
    """Why the lane module of the kernel at ``kernel_path`` is stale, or None.

    Stale: missing, made from another model definition or by another generator, edited by
    hand, or made for another kernel body than the kernel module's at ``kernel_path``.
    """
    path = lanes_path(kernel_path)
    if not path.is_file():
        return f"{path} (missing)"
    source = path.read_text(encoding="utf-8")
    stamp = read_stamp(source)
    kernel_body = _KERNEL_BODY.search(source)
    lanes_gen = _LANES_GENERATOR.search(source)
    if stamp["model"] != fingerprint:
        return f"{path} (the model definition changed)"
    if stamp["generator"] != generator_hash() or lanes_gen is None or \
            lanes_gen.group(1) != lanes_generator_hash():
        return f"{path} (the generator changed)"
    if stamp["body"] != stamp["actual_body"]:
        return f"{path} (edited by hand)"
    kernel = Path(kernel_path)
    if kernel.is_file() and (kernel_body is None or kernel_body.group(1) != read_stamp(
            kernel.read_text(encoding="utf-8"))["actual_body"]):
        return f"{path} (made for another version of {kernel.name})"
    return None
