"""Ensembles in lockstep: the generated ``rhs`` for ``L`` trajectories at once (SIMD across lanes).

A *lane kernel* evaluates the kernel's right-hand side for ``L`` trajectories that share the
time ``t``: lane ``l`` of state ``i`` is ``y[i * L + l]`` in a flat float64 array (an ``(n, L)``
C-ordered block, lanes innermost; parameters ``p[k * L + l]``, results ``out[i * L + l]``).
The lane module's ``rk4`` steps such a block with the classical RK4, one fixed step for all.

Where the lane kernel comes from. It is the generated ``rhs`` itself -- the expressions the
generator printed after common-subexpression elimination -- rewritten on its syntax tree (no
SymPy at run time, any kernel that follows the contract, user kernels included):

* every ``y[i]``, ``p[k]``, ``out[i]`` (constant indices, as the emitter writes them) becomes
  ``y[i * L + l]`` etc., and the whole body goes inside ``for l in range(L)``, the innermost and
  only loop, with ``L`` a literal: LLVM widens every temporary to a vector of lanes (4 doubles
  per ymm register) and the loads and stores sit at constant offsets from three base pointers,
  so the loop vectorizer's runtime alias checks stay few;
* ``and`` / ``or`` (short-circuit branches) become ``&`` / ``|`` on the booleans, so the
  contact and stick-slip switches (Piecewise, ``sign``: conditional expressions with pure
  arithmetic arms) are if-converted into vector selects: every lane computes both arms and keeps
  its own, no branch divergence.

Numerics: each lane performs exactly the scalar kernel's IEEE operations in the same order (no
fast-math, no contraction; ``math.sin``/``math.cos`` without SVML are called once per lane, the
same libm calls as the scalar path), so a lane reproduces the scalar kernel bit for bit.

The lane modules are written to a cache folder (``PIPSYM_LANES_DIR``, default
``<tmp>/pipsym-lanes``) named by the SHA-256 of their source, so numba caches their machine
code like the generated kernels'. Measured (``benchmarks/bench_lockstep.py``): about 3x the
per-core RK4 throughput of the scalar loop on the Fig. 8 workload at L = 16 or 32.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
import textwrap
from pathlib import Path
from types import ModuleType

import numpy as np

from .kernels import Kernel, load
from .validation import ParameterError

__all__ = ["LANE_COUNTS", "lane_block", "lane_module", "lanes_source", "run_lanes"]

LANE_COUNTS = (4, 8, 16, 32)
"""Lane counts a lane kernel can be built for. LLVM vectorizes the lane loop from 16 on (below,
its tiny constant trip count forbids the runtime alias checks of ``out`` against ``y`` and
``p``): 16 is the sweep executor's choice (``benchmarks/bench_lockstep.py``)."""

_ARRAYS = ("y", "p", "out")
_CACHE: dict[tuple[str, int], ModuleType] = {}


class _ToLanes(ast.NodeTransformer):
    """``y[i]`` -> ``y[i * L + l]`` (also ``p``, ``out``); ``and``/``or`` -> ``&``/``|``."""

    def __init__(self, lane: str, count: str) -> None:
        self.lane, self.count = lane, count

    def visit_Subscript(self, node: ast.Subscript) -> ast.AST:
        if isinstance(node.value, ast.Name) and node.value.id in _ARRAYS:
            idx = node.slice
            if not (isinstance(idx, ast.Constant) and isinstance(idx.value, int)):
                raise ParameterError(f"lane kernel: {ast.unparse(node)} is not an access at a "
                                     "constant index (the rhs must be emitted by pipsym.derive)")
            offset = ast.BinOp(ast.BinOp(idx, ast.Mult(), ast.Name(self.count, ast.Load())),
                               ast.Add(), ast.Name(self.lane, ast.Load()))
            return ast.copy_location(ast.Subscript(node.value, offset, node.ctx), node)
        return self.generic_visit(node)

    def visit_BoolOp(self, node: ast.BoolOp) -> ast.AST:
        self.generic_visit(node)
        op = ast.BitAnd() if isinstance(node.op, ast.And) else ast.BitOr()
        expr = node.values[0]
        for value in node.values[1:]:
            expr = ast.BinOp(expr, op, value)
        return ast.copy_location(expr, node)

    def visit_Name(self, node: ast.Name) -> ast.AST:
        if node.id in _ARRAYS:
            raise ParameterError(f"lane kernel: the rhs uses {node.id!r} other than by a "
                                 "constant index (the rhs must be emitted by pipsym.derive)")
        return node


_RK4_SOURCE = '''

@numba.njit(cache=True)
def rk4(t0, y0, p, dt, n):
    """n classical RK4 steps of a flat lane block, every lane at the same step dt."""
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
        rhs_lanes(t, y, p, k1)
        for j in range(size):
            tmp[j] = y[j] + h2 * k1[j]
        rhs_lanes(t + h2, tmp, p, k2)
        for j in range(size):
            tmp[j] = y[j] + h2 * k2[j]
        rhs_lanes(t + h2, tmp, p, k3)
        for j in range(size):
            tmp[j] = y[j] + dt * k3[j]
        rhs_lanes(t + dt, tmp, p, k4)
        for j in range(size):
            y[j] += h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
    return y
'''
"""The lockstep RK4 driver of a lane module, ``rk4(t0, y0, p, dt, n)`` -> the block after ``n``
steps: ``k1 = f(t, y); k2 = f(t + h/2, y + h/2 k1); k3 = f(t + h/2, y + h/2 k2);
k4 = f(t + h, y + h k3); y += h/6 (k1 + 2 (k2 + k3) + k4)`` with ``t = t0 + i h``, per lane the
statements of the scalar bare RK4 loop (``benchmarks/loops.py``), each stage update one flat
(vectorized) loop over the block. It lives in the lane module and calls ``rhs_lanes`` directly,
so numba caches it with the module (a dispatcher argument would defeat the cache)."""


def _fresh(base: str, taken: set[str]) -> str:
    name = base
    while name in taken:
        name += "_"
    return name


def lanes_source(rhs_source: str, lanes: int) -> str:
    """The module source of the lane kernel of a generated ``rhs(t, y, p, out)``.

    Parameters
    ----------
    rhs_source : str
        The source text of the scalar ``rhs`` function (decorator and docstring allowed).
    lanes : int
        The number of lanes ``L``, one of :data:`LANE_COUNTS`.

    Returns
    -------
    str
        A module with ``@numba.njit(cache=True, error_model="numpy") def
        rhs_lanes(t, y, p, out)`` for flat ``(n, L)`` blocks and the driver ``rk4`` of
        :data:`_RK4_SOURCE`.
    """
    if lanes not in LANE_COUNTS:
        raise ParameterError(f"lanes = {lanes!r}: must be one of {LANE_COUNTS}")
    tree = ast.parse(textwrap.dedent(rhs_source))
    funcs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    if len(funcs) != 1 or [a.arg for a in funcs[0].args.args] != ["t", "y", "p", "out"]:
        raise ParameterError("lane kernel: expected one function rhs(t, y, p, out)")
    fn = funcs[0]
    taken = {n.id for n in ast.walk(fn) if isinstance(n, ast.Name)}
    lane, count = _fresh("lane", taken), _fresh("n_lanes", taken)
    body = fn.body
    skip = 1 if body and isinstance(body[0], ast.Expr) else 0  # the docstring
    body = [_ToLanes(lane, count).visit(stmt) for stmt in body[skip:]]
    doc = [ast.Expr(ast.Constant(f"rhs of {lanes} lanes in lockstep: y[i * {lanes} + lane]."))]
    loop = ast.For(target=ast.Name(lane, ast.Store()),
                   iter=ast.Call(ast.Name("range", ast.Load()), [ast.Name(count, ast.Load())], []),
                   body=body, orelse=[])
    fn.body = [*doc, ast.Assign([ast.Name(count, ast.Store())], ast.Constant(int(lanes))), loop]
    fn.name = "rhs_lanes"
    fn.decorator_list = []
    module = ast.Module([fn], type_ignores=[])
    ast.fix_missing_locations(module)
    return ("import math\n\nimport numba\nimport numpy as np\n\n\n"
            '@numba.njit(cache=True, error_model="numpy")\n' + ast.unparse(module) + "\n"
            + _RK4_SOURCE)


def _cache_dir() -> Path:
    return Path(os.environ.get("PIPSYM_LANES_DIR", Path(tempfile.gettempdir()) / "pipsym-lanes"))


def lane_module(kernel: Kernel | str, lanes: int = 16) -> ModuleType:
    """The lane module of ``kernel`` for ``lanes`` lanes: ``rhs_lanes(t, y, p, out)`` and
    ``rk4(t0, y0, p, dt, n)``.

    Built once per process and kernel body (:func:`lanes_source` of the kernel's ``rhs``),
    written to the cache folder and imported from there (numba caches both functions).
    """
    kernel = kernel if isinstance(kernel, Kernel) else load(kernel)
    source = lanes_source(inspect.getsource(kernel.rhs.py_func), lanes)
    digest = hashlib.sha256(source.encode()).hexdigest()[:20]
    key = (digest, lanes)
    if key not in _CACHE:
        folder = _cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"lanes_{digest}.py"
        if not path.is_file():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(source, encoding="utf-8")
            tmp.replace(path)
        mod_name = f"pipsym_lanes_{digest}"
        spec = importlib.util.spec_from_file_location(mod_name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = module
        spec.loader.exec_module(module)
        _CACHE[key] = module
    return _CACHE[key]


def lane_block(rows: np.ndarray, lanes: int) -> np.ndarray:
    """(k, width) per-trajectory rows -> flat (width, lanes) block, padded with row 0."""
    k = rows.shape[0]
    if k < lanes:
        rows = np.vstack([rows, np.repeat(rows[:1], lanes - k, axis=0)])
    return np.ascontiguousarray(rows.T).ravel()


def run_lanes(kernel: Kernel | str, y0: np.ndarray, p: np.ndarray, t0: float, dt: float,
              n_steps: int, lanes: int = 16) -> np.ndarray:
    """RK4 of ``k`` trajectories in lockstep, ``lanes`` at a time.

    Parameters
    ----------
    kernel : Kernel or str
        The model.
    y0 : ndarray, shape (k, n_states)
        Initial states, one row per trajectory.
    p : ndarray, shape (k, n_params)
        Parameter vectors, one row per trajectory.
    t0, dt : float
        The common initial time and step.
    n_steps : int
        Number of steps.
    lanes : int
        Lanes per block (:data:`LANE_COUNTS`); the last block is padded.

    Returns
    -------
    ndarray, shape (k, n_states)
        The states after ``n_steps`` steps, each equal bit for bit to a scalar RK4 run of the
        same statements.
    """
    kernel = kernel if isinstance(kernel, Kernel) else load(kernel)
    y0 = np.atleast_2d(np.asarray(y0, dtype=float))
    p = np.atleast_2d(np.asarray(p, dtype=float))
    m = kernel.n_states
    if y0.shape[1] != m or p.shape[1] != len(kernel.param_names) or y0.shape[0] != p.shape[0]:
        raise ParameterError(f"run_lanes: y0 must be (k, {m}) and p (k, "
                             f"{len(kernel.param_names)}) with the same k, got {y0.shape} "
                             f"and {p.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise ParameterError(f"run_lanes: dt = {dt!r} must be a finite number > 0")
    if int(n_steps) != n_steps or n_steps < 0:
        raise ParameterError(f"run_lanes: n_steps = {n_steps!r} must be an integer >= 0")
    rk4 = lane_module(kernel, lanes).rk4
    out = np.empty_like(y0)
    for g in range(0, y0.shape[0], lanes):
        k = min(lanes, y0.shape[0] - g)
        yb = rk4(float(t0), lane_block(y0[g:g + k], lanes), lane_block(p[g:g + k], lanes),
                 float(dt), int(n_steps))
        out[g:g + k] = yb.reshape(m, lanes).T[:k]
    return out
