"""Compiled peers for the work-precision benchmark (issue 12, item 3): JiTCODE and numbalsoda.

* **JiTCODE** (SymPy/SymEngine -> C, compiled with gcc, integrated by SciPy's ``ode`` Fortran
  codes ``dopri5`` and ``dop853``) gets the *symbolic* first-order system of the variant: the
  SymPy expressions the generator prints (``first_order(build_variant(v))``), with the states as
  ``y(i)``, the time as ``t`` and the parameters as control parameters. Its ``lsoda`` wants a
  symbolic Jacobian, whose SymEngine simplification runs for minutes on this model, so LSODA is
  numbalsoda's here. JiTCODE's own SymPy CSE (``do_cse=True``) rejects Piecewise conditions it
  has turned into helpers, so the C is generated without CSE and gcc -O3 eliminates the common
  subexpressions (what JiTCODE's documentation recommends anyway), with JiTCODE's default flags
  (``-O3 -ffast-math -march=native``: the peer as shipped). The compiled module is cached under
  ``benchmarks/build/`` by the key of the C anchor (kernel stamps + this file).
* **numbalsoda** (LSODA and Hairer's DOP853 in C/Fortran, callable from numba): it gets the
  generated numba ``rhs`` itself, wrapped in a ``numba.cfunc`` with numbalsoda's signature. Same
  right-hand side as ours, a different integrator and no Python in the loop.

Neither has event location: they integrate across the switching surfaces (contact onset, stick
to slip) with their error control alone, which makes them reject steps near every switch and
limits the accuracy they can reach. ``bench_work_precision.py`` shows the cost.
"""

from __future__ import annotations

import functools
import importlib
import os
from pathlib import Path

import numpy as np
from c_anchor import BUILD_DIR, kernel_key  # sibling module (benchmarks/ on sys.path)

__all__ = ["jitcode_run", "numbalsoda_run", "peers_available"]

JITCODE_METHODS = ("dopri5", "dop853")  # its "lsoda" compiles a symbolic Jacobian: minutes
NUMBALSODA_METHODS = ("lsoda", "dop853")


def peers_available() -> dict[str, str]:
    """``{peer: ""}`` when importable, else ``{peer: reason}``."""
    out = {}
    for name in ("jitcode", "numbalsoda"):
        try:
            importlib.import_module(name)
            out[name] = ""
        except Exception as err:  # noqa: BLE001 - reported in the benchmark output
            out[name] = f"{type(err).__name__}: {err}"
    return out


@functools.cache
def _symbolic(variant: str):
    from pipsym.derive import build_variant, first_order

    return first_order(build_variant(variant))


@functools.cache
def _jitcode_ode(variant: str):
    """A compiled JiTCODE object for ``variant`` (built once, then loaded from the cache)."""
    import symengine as se
    from jitcode import jitcode, t, y

    fo = _symbolic(variant)
    pars = [se.Symbol(s.name) for s in fo.params]
    subs = {se.sympify(s): y(i) for i, s in enumerate(fo.states)}
    subs[se.Symbol(fo.tau.name)] = t
    f = [se.sympify(e).subs(subs) for e in fo.f]
    path = jitcode_module_path(variant)
    if path.is_file():
        return jitcode(f, control_pars=pars, verbose=False, module_location=str(path))
    ode = jitcode(f, control_pars=pars, verbose=False)
    ode.generate_f_C(simplify=False, do_cse=False, chunk_size=0)  # simplify: minutes at n <= 10
    here = os.getcwd()
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    try:  # setuptools builds in the current folder and must not see pipsym's pyproject.toml
        os.chdir(BUILD_DIR)
        # JiTCODE's default flags (-O3 -ffast-math -march=native): the peer as shipped.
        ode.compile_C(modulename=path.stem)
        ode.save_compiled(str(path), overwrite=True)
    finally:
        os.chdir(here)
    return ode


def jitcode_run(variant: str, y0, p, t0: float, T: float, ck: int, method: str,
                rtol: float) -> np.ndarray | None:
    """JiTCODE from ``(t0, y0)`` to the ``ck + 1`` checkpoints of ``[t0, t0 + T]``: the
    states there (None on failure). The caller times the call (``set_integrator``,
    ``set_initial_value`` and the ``integrate`` calls; the compiled module is cached)."""
    ode = _jitcode_ode(variant)
    ode.set_parameters(*np.asarray(p, dtype=float))
    times = t0 + np.linspace(0.0, T, ck + 1)
    ode.set_integrator(method, rtol=rtol, atol=rtol * 1e-3)
    ode.set_initial_value(np.asarray(y0, dtype=float), t0)
    ys = [np.asarray(y0, dtype=float)]
    try:
        for tk in times[1:]:
            ys.append(np.array(ode.integrate(tk)))
    except Exception:  # noqa: BLE001 - UnsuccessfulIntegration: a missing point on the curve
        return None
    return np.array(ys)


@functools.cache
def _numbalsoda_rhs(variant: str) -> int:
    """The address of a ``numba.cfunc`` calling the generated rhs (numbalsoda's signature)."""
    import numba
    from numbalsoda import lsoda_sig

    module = importlib.import_module(f"pipsym.generated.{variant}")
    rhs, n, m = module.rhs, int(module.N_STATES), int(module.N_PARAMS)

    @numba.cfunc(lsoda_sig)
    def f(t, u_, du_, p_):
        rhs(t, numba.carray(u_, (n,)), numba.carray(p_, (m,)), numba.carray(du_, (n,)))

    return f.address


def numbalsoda_run(variant: str, y0, p, t0: float, T: float, ck: int, method: str,
                   rtol: float) -> np.ndarray | None:
    """numbalsoda (``lsoda`` or ``dop853``) over the checkpoints: the states there (None on
    failure)."""
    import numbalsoda

    address = _numbalsoda_rhs(variant)
    solver = getattr(numbalsoda, method)
    times = t0 + np.linspace(0.0, T, ck + 1)
    y0 = np.ascontiguousarray(y0, dtype=float)
    data = np.ascontiguousarray(p, dtype=float)
    usol, success = solver(address, y0, times, data=data, rtol=rtol, atol=rtol * 1e-3,
                           mxstep=10_000_000)
    return usol if success else None


def jitcode_module_path(variant: str) -> Path:
    """Where the compiled JiTCODE module of ``variant`` is cached."""
    return BUILD_DIR / f"jitcode_{variant}_{kernel_key(variant)[0]}.so"
