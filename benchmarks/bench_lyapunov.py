"""Lyapunov spectra side by side: pipsym against jitcode_lyap and lyapynov (issue 10, speed).

Two smooth systems, each computed by every tool over the same time span, with the same number
of exponents, the same renormalization interval and the same transient:

``lorenz``
    The declared example ``examples/lorenz.py`` (kernel ``examples/generated/lorenz.py``),
    sigma = 10, rho = 28, beta = 8/3, from (1, 1, 20); 3 exponents. Literature values
    (0.9056, 0, -14.5723) (Sprott 2003); the orbit is chaotic, so finite-time estimates of
    different integrators differ by their statistical error (~0.01 for lambda_1 at T = 1000),
    and "equal accuracy" means: every tool within that error of the literature.
``riser_viv``
    The single riser with the wake oscillator (the smooth model of the paper, eq. 32),
    ``single_riser_groups(Ur=6)``, from the family's default state; all 6 exponents. The motion
    is a stable limit cycle, so the finite-time exponents over a fixed span from a fixed start
    are a deterministic number: "equal accuracy" means agreement with a tight-tolerance
    reference (JiTCODE DOP853, rtol 1e-13) to the error the table lists.

The peers get the *symbolic* first-order system the pipsym kernel was generated from (derive's
``first_order`` of the variant or of the model file; nothing is retyped):

* **jitcode_lyap** (SymEngine -> C compiled by gcc; the tangent system J(t, y) Phi is derived
  symbolically and integrated together with the state by SciPy's Fortran ``dopri5``; the tangent
  vectors are orthonormalized at every ``integrate`` call). SymEngine cannot differentiate
  ``Abs`` (the wake's relative flow speed), so |u| is handed to it as sqrt(u^2), and its
  default simplification of the tangent expressions (``simplify`` for n <= 10) crashes on the
  riser too, so it is off (as for the state system). The compiled module is cached under
  ``benchmarks/build/`` (the compile time is reported separately, not in the wall time).
* **lyapynov** (pure Python/NumPy: classical RK4 for the state with a fixed step, and for the
  tangent vectors RK4 with the Jacobian frozen at the step start, so its tangent map is only
  first-order accurate; QR after every step). f and J are ``sympy.lambdify`` NumPy functions of
  the same expressions. Its step is the largest of a few that reaches the accuracy target.

pipsym runs ``pipsym.lyapunov`` (variational equations with the method's own stages, compiled
driver) with DOPRI5 at the same tolerances as JiTCODE; first-call (numba cache load) time is
reported separately. Until ``pipsym.lyapunov`` exists the script says so and times the peers.

    python benchmarks/bench_lyapunov.py            # both systems, table -> results/lyapunov.md
    python benchmarks/bench_lyapunov.py --quick    # T = 200 (smoke test)

Target (issue 10): pipsym >= 10x faster than jitcode_lyap. Exit 0 on PASS, 1 on FAIL, 2 when
pipsym.lyapunov is not available.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD_DIR = HERE / "build"
RESULTS = HERE / "results"

CASES = {
    "lorenz": {"kernel": str(ROOT / "examples" / "generated" / "lorenz.py"),
               "model": str(ROOT / "examples" / "lorenz.py"), "y0": [1.0, 1.0, 20.0],
               "k": 3, "transient": 10.0, "T": 1000.0, "renorm": 1.0,
               "literature": [0.9056, 0.0, -14.5723], "tol": [0.03, 0.02, 0.06],
               "lyapynov_dt": (0.01, 0.005)},
    "riser_viv": {"kernel": "riser_viv", "variant": "riser_viv", "y0": None, "k": 6,
                  "transient": 100.0, "T": 1000.0, "renorm": 1.0, "literature": None,
                  "tol": [2e-3] * 6, "lyapynov_dt": (0.01, 0.005)},
}
RTOLS = (1e-8, 1e-10, 1e-12)
"""The tolerance ladder of the adaptive tools: each runs at the loosest rtol (atol = rtol / 100)
that reaches the accuracy target of the case."""
RTOL, ATOL = RTOLS[0], RTOLS[0] * 1e-2


# ------------------------------------------------------------------------------------------
# the inputs: kernel, parameters, initial state, symbolic system


def _kernel_inputs(case: dict) -> tuple[object, np.ndarray, np.ndarray]:
    from pipsym.kernels import load
    from pipsym.plugins import family_of

    kernel = load(case["kernel"])
    if case["kernel"] == "riser_viv":
        from pipsym.pip import single_riser_groups

        p = np.asarray(single_riser_groups(Ur=6.0).to_array(), dtype=float)
    else:
        p = family_of(kernel).build_params(kernel, None)
    y0 = (family_of(kernel).default_state(kernel, p) if case["y0"] is None
          else np.asarray(case["y0"], dtype=float))
    return kernel, p, y0


@functools.cache
def _symbolic(name: str):
    """derive's first-order system behind the kernel of case ``name``."""
    from pipsym.derive import first_order
    from pipsym.derive.modelfile import load_model
    from pipsym.derive.models.variants import build_variant

    case = CASES[name]
    model = build_variant(case["variant"]) if "variant" in case else load_model(case["model"])
    return first_order(model)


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


def _jitcode_lyap(name: str, k: int) -> tuple[object, float]:
    """A compiled jitcode_lyap object (cached .so keyed by the expressions) and compile time."""
    import symengine as se
    import sympy as sp
    from jitcode import jitcode_lyap, t, y

    fo = _symbolic(name)
    pars = [se.Symbol(s.name) for s in fo.params]
    subs = {se.sympify(s): y(i) for i, s in enumerate(fo.states)}
    subs[se.Symbol(fo.tau.name)] = t
    f = [_without_abs(sp.sympify(e), se).subs(subs) for e in fo.f]
    key = hashlib.sha256(repr((name, k, [str(e) for e in f])).encode()).hexdigest()[:16]
    path = BUILD_DIR / f"jitcode_lyap_{name}_{k}_{key}.so"
    start = time.perf_counter()
    if path.is_file():
        ode = jitcode_lyap(f, n_lyap=k, control_pars=pars, verbose=False, simplify=False,
                           module_location=str(path))
        return ode, time.perf_counter() - start
    ode = jitcode_lyap(f, n_lyap=k, control_pars=pars, verbose=False, simplify=False)
    ode.generate_f_C(simplify=False, do_cse=False, chunk_size=0)
    here = os.getcwd()
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    try:  # setuptools builds in the current folder and must not see pipsym's pyproject.toml
        os.chdir(BUILD_DIR)
        ode.compile_C(modulename=path.stem)
        ode.save_compiled(str(path), overwrite=True)
    finally:
        os.chdir(here)
    return ode, time.perf_counter() - start


def run_jitcode(name: str, p, y0, *, k: int, transient: float, T: float, renorm: float,
                method: str = "dopri5", rtol: float = RTOL, atol: float = ATOL) -> dict:
    """jitcode_lyap: exponents = time average of its local exponents after the transient.

    Like pipsym and lyapynov, the tangent vectors start as the first k unit vectors at the end
    of the transient (jitcode_lyap's own start is random directions at t = 0): on the riser's
    limit cycle two exponents nearly coincide, and the finite-time values depend on the start.
    """
    from jitcode import jitcode

    ode, build = _jitcode_lyap(name, k)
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


@functools.cache
def _numpy_functions(name: str, p: tuple[float, ...]):
    import sympy as sp

    fo = _symbolic(name)
    vals = dict(zip(fo.params, p, strict=True))
    f = [sp.sympify(e).xreplace(vals) for e in fo.f]
    J = sp.Matrix(f).jacobian(fo.states)
    args = (fo.states, fo.tau)
    lf = sp.lambdify(args, f, "numpy", cse=True)
    lj = sp.lambdify(args, J, "numpy", cse=True)
    return (lambda x, t: np.array(lf(x, t), dtype=float),
            lambda x, t: np.array(lj(x, t), dtype=float))


def run_lyapynov(name: str, p, y0, *, k: int, transient: float, T: float, dt: float) -> dict:
    """lyapynov.LCE with a fixed RK4 step ``dt`` (QR every step)."""
    import lyapynov

    f, jac = _numpy_functions(name, tuple(float(v) for v in p))
    system = lyapynov.ContinuousDS(np.asarray(y0, dtype=float), 0.0, f, jac, dt)
    start = time.perf_counter()
    lce = lyapynov.LCE(system, k, int(round(transient / dt)), int(round(T / dt)), False)
    return {"exponents": np.asarray(lce, dtype=float).tolist(),
            "wall": time.perf_counter() - start, "build": 0.0, "settings": f"RK4 dt {dt:g}"}


# ------------------------------------------------------------------------------------------
# pipsym


def pipsym_lyapunov():
    """``pipsym.lyapunov`` when it exists, else None."""
    import pipsym

    try:
        return pipsym.lyapunov
    except AttributeError:
        pass
    try:
        from pipsym.dynamics.lyapunov import lyapunov
    except ImportError:
        return None
    return lyapunov


def run_pipsym(kernel, p, y0, *, k: int, transient: float, T: float, renorm: float,
               rtol: float = RTOL, atol: float = ATOL, method: str = "dopri5",
               error_control: bool = True) -> dict:
    lyap = pipsym_lyapunov()
    kw = dict(t_end=transient + T, t_transient=transient, n_exponents=k, method=method,
              rtol=rtol, atol=atol, renorm_dt=renorm, error_control=error_control)
    start = time.perf_counter()
    lyap(kernel, p, y0, **{**kw, "t_end": transient + min(T, 2 * renorm)})  # load the cache
    first = time.perf_counter() - start
    start = time.perf_counter()
    res = lyap(kernel, p, y0, **kw)
    wall = time.perf_counter() - start
    what = "" if error_control else ", step size from the state's error only"
    return {"exponents": np.asarray(res.exponents, dtype=float).tolist(),
            "stderr": np.asarray(res.stderr, dtype=float).tolist(), "wall": wall,
            "build": first, "settings": f"{method} rtol {rtol:g} atol {atol:g}{what}",
            "n_steps": res.n_steps}


def _per_call_ns(fn, y, p, n: int, jac: bool, reps: int = 200_000) -> float:
    """ns per call of a kernel function (rhs, or jac when ``jac``) from compiled code, as the
    loops call it (a first-class function value); best of 5."""
    import numba
    from numba import types

    from pipsym.integrate.driver import JAC_FN, KERNEL_FN

    a1 = types.Array(types.float64, 1, "C")
    sig = types.float64(JAC_FN if jac else KERNEL_FN, a1, a1, types.int64)

    @numba.njit(sig)
    def loop(f, y, p, m):
        out = np.zeros((n, n)) if jac else np.zeros((1, n))
        acc = 0.0
        for _ in range(m):
            if jac:
                f(0.0, y, p, out)
            else:
                f(0.0, y, p, out[0])
            acc += out[0, 0]
        return acc

    loop(fn, y, p, 10)
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        loop(fn, y, p, reps)
        best = min(best, (time.perf_counter() - start) / reps * 1e9)
    return best


def where_the_time_goes(name: str) -> dict:
    """pipsym's cost split for case ``name`` at rtol 1e-8 over T = 200 after the transient:
    steps and time per step of the plain state integration, of the tangent run with the
    state's error control only, and with the tangent vectors in the error control; and the
    cost of one rhs and one jac call (a DOPRI5 tangent step takes 6 of each)."""
    from pipsym.integrate import integrate
    from pipsym.integrate.tangent import tangent

    case = CASES[name]
    kernel, p, y0 = _kernel_inputs(case)
    mod, tr, k = kernel.module, case["transient"], case["k"]
    tol = dict(rtol=RTOL, atol=ATOL)
    y = integrate(mod, y0, p, (0.0, tr), method="dopri5", max_samples=0, outputs=False,
                  **tol).y_final
    span = (tr, tr + 200.0)
    runs = {
        "state only (integrate)": lambda: integrate(mod, y, p, span, method="dopri5",
                                                     max_samples=0, outputs=False, **tol),
        "tangent, state error control": lambda: tangent(
            mod, y, p, span, n_vectors=k, renorm_dt=case["renorm"], error_control=False, **tol),
        "tangent, state + tangent error control": lambda: tangent(
            mod, y, p, span, n_vectors=k, renorm_dt=case["renorm"], **tol),
    }
    out = {}
    for label, run in runs.items():
        run()
        best, res = math.inf, None
        for _ in range(3):
            start = time.perf_counter()
            res = run()
            best = min(best, time.perf_counter() - start)
        out[label] = {"wall": best, "n_steps": int(res.n_steps),
                      "us_per_step": 1e6 * best / res.n_steps}
    n = len(y)
    out["ns_per_rhs"] = _per_call_ns(mod.rhs, y, p, n, False)
    out["ns_per_jac"] = _per_call_ns(mod.jac, y, p, n, True)
    out["ns_per_jac_without_clearing"] = _per_call_ns(_jac_without_clearing(mod), y, p, n, True)
    return out


def _jac_without_clearing(mod):
    """The kernel's jac recompiled without its first line ``out[:, :] = 0.0`` (it then writes
    only the nonzeros: the cost of the clearing, for the table; not a correct jac on its own)."""
    import inspect

    import numba

    from pipsym.integrate.driver import JAC_ARGS

    src = inspect.getsource(mod.jac.py_func)
    src = "\n".join(line for line in src.splitlines()
                    if not line.startswith("@") and line.strip() != "out[:, :] = 0.0")
    namespace = dict(vars(mod))
    exec(compile(src, f"<{mod.__name__}.jac without clearing>", "exec"), namespace)
    return numba.njit(numba.types.void(*JAC_ARGS), error_model="numpy")(namespace["jac"])


# ------------------------------------------------------------------------------------------


def _error(exps: list[float], ref: list[float]) -> float:
    return float(np.max(np.abs(np.asarray(exps) - np.asarray(ref))))


def bench_case(name: str, quick: bool) -> dict:
    case = CASES[name]
    kernel, p, y0 = _kernel_inputs(case)
    T = 200.0 if quick else case["T"]
    common = dict(k=case["k"], transient=case["transient"], T=T)
    rows: dict[str, dict] = {}
    if case["literature"] is not None:
        ref, ref_label = case["literature"], "literature"
    else:
        r = run_jitcode(name, p, y0, renorm=case["renorm"], method="dop853", rtol=1e-13,
                        atol=1e-15, **common)
        ref, ref_label = r["exponents"], "JiTCODE dop853 rtol 1e-13"
    tol = np.asarray(case["tol"])

    def first_accurate(runs) -> dict:
        for run in runs:
            r = run()
            r["max_error"] = _error(r["exponents"], ref)
            r["accurate"] = bool(np.all(np.abs(np.asarray(r["exponents"]) - ref) <= tol))
            if r["accurate"]:
                break
        return r

    rn = case["renorm"]
    rows["jitcode_lyap"] = first_accurate(
        functools.partial(run_jitcode, name, p, y0, renorm=rn, rtol=rt, atol=rt * 1e-2,
                          **common) for rt in RTOLS)
    rows["lyapynov"] = first_accurate(
        functools.partial(run_lyapynov, name, p, y0, dt=dt, **common)
        for dt in case["lyapynov_dt"])
    if pipsym_lyapunov() is not None:
        rows["pipsym"] = first_accurate(
            functools.partial(run_pipsym, kernel, p, y0, renorm=rn, rtol=rt, atol=rt * 1e-2,
                              **common) for rt in RTOLS)
        rows["pipsym (state error only)"] = first_accurate(
            functools.partial(run_pipsym, kernel, p, y0, renorm=rn, rtol=rt, atol=rt * 1e-2,
                              error_control=False, **common) for rt in RTOLS)
    return {"case": name, "T": T, "k": case["k"], "renorm": case["renorm"],
            "profile": where_the_time_goes(name) if pipsym_lyapunov() else None,
            "transient": case["transient"], "reference": list(map(float, ref)),
            "reference_label": ref_label, "tolerance": tol.tolist(), "rows": rows}


def _table(results: list[dict]) -> str:
    lines = ["| system | tool | settings | wall [s] | build/first [s] | exponents | "
             "max error | within tolerance | speed-up of pipsym |",
             "|---|---|---|---|---|---|---|---|---|"]
    for res in results:
        rows = res["rows"]
        ps = rows.get("pipsym")
        for tool, r in rows.items():
            su = f"{r['wall'] / ps['wall']:.1f}x" if ps and tool != "pipsym" else ""
            if tool.startswith("pipsym ("):
                su = f"(jitcode_lyap / this: {rows['jitcode_lyap']['wall'] / r['wall']:.1f}x)"
            ex = ", ".join(f"{v:.4f}" for v in r["exponents"])
            lines.append(f"| {res['case']} (T = {res['T']:g}, k = {res['k']}) | {tool} | "
                         f"{r['settings']} | {r['wall']:.3f} | {r['build']:.2f} | {ex} | "
                         f"{r['max_error']:.2g} | {'yes' if r['accurate'] else 'NO'} | {su} |")
        ref = ", ".join(f"{v:.4f}" for v in res["reference"])
        lines.append(f"| {res['case']} | reference ({res['reference_label']}) | | | | {ref} | "
                     "| | |")
    return "\n".join(lines)


def _profile_table(results: list[dict]) -> str:
    """The cost split of :func:`where_the_time_goes` per case."""
    lines = ["| system | run (DOPRI5 rtol 1e-8, T = 200) | steps | wall [s] | us / step |",
             "|---|---|---|---|---|"]
    for res in results:
        prof = res.get("profile")
        if not prof:
            continue
        for label, v in prof.items():
            if isinstance(v, dict):
                lines.append(f"| {res['case']} | {label} | {v['n_steps']} | {v['wall']:.3f} | "
                             f"{v['us_per_step']:.2f} |")
        lines.append(f"| {res['case']} | one rhs call / one jac call (without its clearing) "
                     f"[ns] | | | {prof['ns_per_rhs']:.0f} / {prof['ns_per_jac']:.0f} "
                     f"({prof['ns_per_jac_without_clearing']:.0f}) |")
    return "\n".join(lines)


WHERE_NOTE = """\
The tangent vectors are in pipsym's step-size control by default (without it the step grows
once the state has settled while the tangent vectors still evolve: Lorenz at rho = 10 gives
lambda ~ 0 instead of -0.5955, and the PIP's stick band misses the trace identity). That costs
steps: 2.6x on riser_viv and 1.6x on Lorenz (rows "tangent, state error control" against
"state + tangent error control"). jitcode_lyap integrates its tangent vectors as part of its
system, so they are in its error norm too (one RMS over the n + n k components; SciPy's dopri5
wrapper does not report its step count); the earlier 5.3x (riser_viv) and 13.3x (Lorenz) came
from pipsym's state-only control taking fewer steps ("pipsym (state error only)" rows: the same
run today). At equal error control the speed-up is the cost per step. A DOPRI5 tangent step
evaluates the kernel's jac 6 times (stages 2-6 and the step end, which is the next step's first
stage), forms 7 products J Phi (skipping J's zeros) and sums the stages over the n k entries;
on riser_viv the 6 jac calls alone take about 0.9 us of the step, and most of a jac call is
the generated kernel clearing its whole n x n output (`out[:, :] = 0.0`) before writing the
nonzeros (the value in parentheses: the same jac without that line). The 10x target against
jitcode_lyap is not reached at equal error control: the measured floor is the jac calls plus
the n x k tangent arithmetic per stage. Emitting a jac that writes only its nonzeros into an
array cleared once (a generator change, derive/emit.py) is the next step."""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="T = 200 instead of 1000")
    ap.add_argument("--case", choices=list(CASES), action="append",
                    help="only this system (repeatable)")
    args = ap.parse_args(argv)
    results = [bench_case(name, args.quick) for name in (args.case or list(CASES))]
    table = _table(results)
    print(table)
    have = pipsym_lyapunov() is not None
    verdicts = []
    for res in results:
        ps, jc = res["rows"].get("pipsym"), res["rows"]["jitcode_lyap"]
        if ps:
            ratio = jc["wall"] / ps["wall"]
            ok = ratio >= 10.0 and ps["accurate"]
            verdicts.append(ok)
            print(f"{res['case']}: pipsym {ratio:.1f}x faster than jitcode_lyap "
                  f"({'PASS' if ok else 'FAIL'}: target >= 10x at equal accuracy)")
    if not have:
        print("pipsym.lyapunov is missing (issue 10, integrate engineer): peers timed only")
    RESULTS.mkdir(exist_ok=True)
    suffix = "_quick" if args.quick else ""
    (RESULTS / f"lyapunov{suffix}.json").write_text(json.dumps(results, indent=1))
    (RESULTS / f"lyapunov{suffix}.md").write_text(
        "# Lyapunov spectra: pipsym vs jitcode_lyap vs lyapynov\n\n"
        "Generated by `python benchmarks/bench_lyapunov.py"
        f"{' --quick' if args.quick else ''}` (wall times of one run on the shared 2-core "
        "machine; build/first = compile or cache-load time, not in the wall time).\n\n"
        + table + "\n\n## Where the time goes\n\n" + _profile_table(results) + "\n\n"
        + WHERE_NOTE + "\n")
    if not have:
        return 2
    return 0 if all(verdicts) and not math.isnan(sum(map(float, verdicts))) else 1


if __name__ == "__main__":
    sys.exit(main())
