"""The peers of the Lyapunov benchmark (``bench_lyapunov.py``, issue 10): jitcode_lyap and
lyapynov, each given derive's symbolic first-order system ``fo`` of the case (nothing retyped).

* **jitcode_lyap** (SymEngine -> C compiled by gcc; the tangent system J(t, y) Phi is derived
  symbolically and integrated together with the state by SciPy's Fortran ``dopri5``; the
  tangent vectors are orthonormalized at every ``integrate`` call).
* **lyapynov** (pure Python/NumPy: classical RK4 for the state with a fixed step, and RK4 with
  the Jacobian frozen at the step start for the tangent vectors; QR after every step), with f
  and J as ``sympy.lambdify`` NumPy functions of the same expressions.
"""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

import numpy as np

# ------------------------------------------------------------------------------------------
# jitcode_lyap


def _without_abs(expr, se):
    """The SymEngine form of ``expr`` with every |u| written as sqrt(u^2).

    SymEngine has no derivative of ``Abs`` (jitcode_lyap leaves ``Derivative(abs(u))`` in the
    tangent system, which cannot be printed as C); sqrt(u^2) is the same real function with the
    derivative u / |u|. (In SymPy, sqrt(u^2) of a real u evaluates back to Abs, so the rewrite
    happens on the SymEngine side, whose symbols carry no assumptions.)
    """
    import sympy as sp

    marks = {a: sp.Symbol(f"_abs_{i}") for i, a in enumerate(expr.atoms(sp.Abs))}
    out = se.sympify(expr.xreplace(marks))
    return out.subs({se.Symbol(m.name): se.sqrt(se.sympify(a.args[0]) ** 2)
                     for a, m in marks.items()})


def _jitcode_lyap(name: str, fo, k: int, build_dir: Path) -> tuple[object, float]:
    """A compiled jitcode_lyap object (cached .so keyed by the expressions) and compile time."""
    import symengine as se
    import sympy as sp
    from jitcode import jitcode_lyap, t, y

    pars = [se.Symbol(s.name) for s in fo.params]
    subs = {se.sympify(s): y(i) for i, s in enumerate(fo.states)}
    subs[se.Symbol(fo.tau.name)] = t
    f = [_without_abs(sp.sympify(e), se).subs(subs) for e in fo.f]
    key = hashlib.sha256(repr((name, k, [str(e) for e in f])).encode()).hexdigest()[:16]
    path = build_dir / f"jitcode_lyap_{name}_{k}_{key}.so"
    start = time.perf_counter()
    if path.is_file():
        ode = jitcode_lyap(f, n_lyap=k, control_pars=pars, verbose=False, simplify=False,
                           module_location=str(path))
        return ode, time.perf_counter() - start
    ode = jitcode_lyap(f, n_lyap=k, control_pars=pars, verbose=False, simplify=False)
    ode.generate_f_C(simplify=False, do_cse=False, chunk_size=0)
    here = os.getcwd()
    build_dir.mkdir(parents=True, exist_ok=True)
    try:  # setuptools builds in the current folder and must not see pipsym's pyproject.toml
        os.chdir(build_dir)
        ode.compile_C(modulename=path.stem)
        ode.save_compiled(str(path), overwrite=True)
    finally:
        os.chdir(here)
    return ode, time.perf_counter() - start


def run_jitcode(name: str, fo, p, y0, *, k: int, transient: float, T: float, renorm: float,
                build_dir: Path, method: str = "dopri5", rtol: float = 1e-8,
                atol: float = 1e-10) -> dict:
    """jitcode_lyap: exponents = time average of its local exponents after the transient.

    Like pipsym and lyapynov, the tangent vectors start as the first k unit vectors at the end
    of the transient (jitcode_lyap's own start is random directions at t = 0): on the riser's
    limit cycle two exponents nearly coincide, and the finite-time values depend on the start.
    """
    from jitcode import jitcode

    ode, build = _jitcode_lyap(name, fo, k, build_dir)
    ode.set_parameters(*np.asarray(p, dtype=float))
    n = int(round(T / renorm))
    y = np.asarray(y0, dtype=float)
    start = time.perf_counter()
    ode.set_integrator(method, rtol=rtol, atol=atol)
    ode.set_initial_value(y, 0.0)
    if transient > 0:
        y = np.array(ode.integrate(transient)[0])
    jitcode.set_initial_value(ode, np.hstack([y, np.eye(len(y))[:k].ravel()]), transient)
    acc = np.zeros(k)
    for i in range(1, n + 1):
        _, lyaps, _ = ode.integrate(transient + i * renorm)
        acc += lyaps * renorm
    wall = time.perf_counter() - start
    return {"exponents": (acc / (n * renorm)).tolist(), "wall": wall, "build": build,
            "settings": f"{method} rtol {rtol:g} atol {atol:g}"}


# ------------------------------------------------------------------------------------------
# lyapynov


_NUMPY_FUNCTIONS: dict = {}


def _numpy_functions(name: str, fo, p: tuple[float, ...]):
    """f and J of ``fo`` at the parameters ``p`` as NumPy functions (cached per case)."""
    import sympy as sp

    if (name, p) in _NUMPY_FUNCTIONS:
        return _NUMPY_FUNCTIONS[name, p]
    vals = dict(zip(fo.params, p, strict=True))
    f = [sp.sympify(e).xreplace(vals) for e in fo.f]
    J = sp.Matrix(f).jacobian(fo.states)
    args = (fo.states, fo.tau)
    lf = sp.lambdify(args, f, "numpy", cse=True)
    lj = sp.lambdify(args, J, "numpy", cse=True)
    out = _NUMPY_FUNCTIONS[name, p] = (lambda x, t: np.array(lf(x, t), dtype=float),
                                       lambda x, t: np.array(lj(x, t), dtype=float))
    return out


def run_lyapynov(name: str, fo, p, y0, *, k: int, transient: float, T: float,
                 dt: float) -> dict:
    """lyapynov.LCE with a fixed RK4 step ``dt`` (QR every step)."""
    import lyapynov

    f, jac = _numpy_functions(name, fo, tuple(float(v) for v in p))
    system = lyapynov.ContinuousDS(np.asarray(y0, dtype=float), 0.0, f, jac, dt)
    start = time.perf_counter()
    lce = lyapynov.LCE(system, k, int(round(transient / dt)), int(round(T / dt)), False)
    return {"exponents": np.asarray(lce, dtype=float).tolist(),
            "wall": time.perf_counter() - start, "build": 0.0, "settings": f"RK4 dt {dt:g}"}
