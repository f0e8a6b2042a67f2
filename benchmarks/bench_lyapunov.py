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

* **jitcode_lyap** and **lyapynov**, as :mod:`lyapunov_peers` describes them. SymEngine
  cannot differentiate ``Abs`` (the wake's relative flow speed), so |u| is handed to it as
  sqrt(u^2), and its default simplification of the tangent expressions (``simplify`` for
  n <= 10) crashes on the riser too, so it is off (as for the state system). The compiled module
  is cached under ``benchmarks/build/`` (the compile time is reported separately, not in the
  wall time). lyapynov's step is the largest of a few that reaches the accuracy target.

pipsym runs ``pipsym.lyapunov`` (variational equations with the method's own stages, compiled
driver, the kernel's fused ``jvp``) with DOPRI5 over the same tolerance ladder as JiTCODE
(:data:`RTOLS`, best of 5 per rung); first-call (numba cache load) time is reported separately.
"Equal accuracy" is the loosest rung within the case's tolerance, and on riser_viv also the time
at a given error on each tool's work-precision curve (:func:`time_at_error`).

    python benchmarks/bench_lyapunov.py            # both systems, table -> results/lyapunov.md
    python benchmarks/bench_lyapunov.py --quick    # T = 200 (smoke test)

Target (issue 10): pipsym >= 10x faster than jitcode_lyap. Exit 0 on PASS, 1 on FAIL, 2 when
pipsym.lyapunov is not available.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lyapunov_peers as LP  # noqa: E402  (sibling module)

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
RTOLS = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
"""The tolerance ladder of the adaptive tools (atol = rtol / 100). Each runs the whole ladder
(its work-precision curve); "equal accuracy" is the loosest rung within the case's tolerance,
and on riser_viv (a deterministic reference) also the time to reach a given error, log-log
interpolated on each tool's curve (:func:`time_at_error`)."""
ERROR_LEVELS = (1e-5, 1e-7, 1e-9)
"""The errors at which the riser_viv work-precision curves are compared."""
CONFIGS = {
    "jitcode_lyap dopri5": ("jitcode_lyap", {"method": "dopri5"}),
    "jitcode_lyap dop853": ("jitcode_lyap", {"method": "dop853"}),
    "pipsym dopri5": ("pipsym", {"method": "dopri5"}),
    "pipsym dop853": ("pipsym", {"method": "dop853"}),
    "pipsym dopri5, state error only": ("pipsym", {"method": "dopri5", "error_control": False}),
}
"""The adaptive runs: each tool with SciPy's / its own DOPRI5 and DOP853 (the comparison takes
each tool's faster method at equal accuracy, :func:`best`), and pipsym with the step size from
the state's error alone (shown, not compared: it is not accurate on riser_viv)."""


def best(values: dict, tool: str) -> tuple[float, str]:
    """The smallest of ``values`` (label -> seconds) over ``tool``'s compared configurations,
    and its label."""
    pairs = [(v, k) for k, v in values.items() if CONFIGS.get(k, ("",))[0] == tool
             and "state error only" not in k and not math.isnan(v)]
    return min(pairs) if pairs else (math.nan, "-")
RTOL, ATOL = 1e-8, 1e-10  # the cost split (where_the_time_goes)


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


def run_jitcode(name: str, p, y0, **kw) -> dict:
    """:func:`lyapunov_peers.run_jitcode` on case ``name``'s symbolic system."""
    return LP.run_jitcode(name, _symbolic(name), p, y0, build_dir=BUILD_DIR, **kw)


def run_lyapynov(name: str, p, y0, **kw) -> dict:
    """:func:`lyapunov_peers.run_lyapynov` on case ``name``'s symbolic system."""
    return LP.run_lyapynov(name, _symbolic(name), p, y0, **kw)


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


def _per_call_ns(fn, y, p, n: int, kind: str, reps: int = 200_000) -> float:
    """ns per call of a kernel function from compiled code, as the loops call it (a
    first-class function value); best of 5. ``kind``: "rhs", "jac" (an n x n matrix), "jvp"
    (the fused product with an n x n block of tangent vectors) or "rhs_jvp" (both at one
    point: a tangent step's stage), or "qr" (``fn`` unused: the Benettin QR of an n x n block,
    tangent_step.orthonormalize, with the copy of the block it works on)."""
    import numba
    from numba import types

    from pipsym.integrate.signatures import JAC_FN, JVP_FN, KERNEL_FN, RHS_JVP_FN
    from pipsym.integrate.tangent_step import orthonormalize

    a1 = types.Array(types.float64, 1, "C")
    kinds = ("rhs", "jac", "jvp", "rhs_jvp", "qr")
    fn_type = {"rhs": KERNEL_FN, "jac": JAC_FN, "jvp": JVP_FN, "rhs_jvp": RHS_JVP_FN,
               "qr": KERNEL_FN}[kind]
    code = kinds.index(kind)

    @numba.njit(types.float64(fn_type, a1, a1, types.int64))
    def loop(f, y, p, m):
        out = np.zeros((n, n))
        Z = np.eye(n) + 0.1
        dy = np.zeros(n)
        acc = 0.0
        for _ in range(m):
            if code == 4:
                for i in range(n):
                    for j in range(n):
                        out[i, j] = Z[i, j]
                orthonormalize(out, dy)
            elif code == 3:
                acc += f(0.0, y, p, Z, dy, out)
            elif code == 2:
                acc += f(0.0, y, p, Z, out)
            elif code == 1:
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
    cost of one rhs, one jac and one jvp call (a DOPRI5 tangent step takes 6 jvp calls: the
    stages 2-6 and the step end, which is the next step's first)."""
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
    for kind in ("rhs", "jac", "jvp", "rhs_jvp", "qr"):
        out[f"ns_per_{kind}"] = _per_call_ns(getattr(mod, kind, mod.rhs), y, p, n, kind)
    out.update(_fixed_costs(mod, y, p, span[0], k, case["renorm"]))
    return out


def _fixed_costs(mod, y, p, t0: float, k: int, renorm: float) -> dict:
    """The cost of a tangent() call that makes no steps to speak of (over 1e-3 time units;
    median CPU time of 50), and the part of it numba spends turning each kernel function
    passed to the compiled driver into its addresses (7 per tangent() call, 5 per
    integrate() call; median of 200)."""
    import statistics

    from numba.experimental.function_type import _get_jit_address, _get_wrapper_address

    from pipsym.integrate.signatures import KERNEL_FN
    from pipsym.integrate.tangent import tangent

    def cpu(run, reps):
        run()
        times = []
        for _ in range(reps):
            start = time.process_time()
            run()
            times.append(time.process_time() - start)
        return statistics.median(times)

    sig = KERNEL_FN.signature
    return {"ms_per_tangent_call": 1e3 * cpu(lambda: tangent(
                mod, y, p, (t0, t0 + 1e-3), n_vectors=k, renorm_dt=renorm, rtol=RTOL,
                atol=ATOL), 50),
            "us_per_function_argument": 1e6 * cpu(lambda: (_get_wrapper_address(mod.rhs, sig),
                                                          _get_jit_address(mod.rhs, sig)), 200)}


# ------------------------------------------------------------------------------------------


def _error(exps: list[float], ref: list[float]) -> float:
    return float(np.max(np.abs(np.asarray(exps) - np.asarray(ref))))


def best_of(run, repeats: int = 5) -> dict:
    """``run()`` ``repeats`` times; the result of the fastest (the least disturbed on a shared
    machine: the exponents are the same every time)."""
    return min((run() for _ in range(repeats)), key=lambda r: r["wall"])


def time_at_error(curve: list[dict], target: float) -> float:
    """The wall time at which a tool's work-precision curve (runs of one ladder, loose to
    tight) first reaches max error ``target``: log-log interpolated between the last run above
    it and the first at or below it; NaN when no run reaches it, the first run's time when
    every run does."""
    for i, r in enumerate(curve):
        if r["max_error"] <= target:
            if i == 0:
                return r["wall"]
            a, b = curve[i - 1], r
            w = math.log(target / a["max_error"]) / math.log(b["max_error"] / a["max_error"])
            return math.exp(math.log(a["wall"]) + w * math.log(b["wall"] / a["wall"]))
    return math.nan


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

    def scored(r: dict) -> dict:
        r["max_error"] = _error(r["exponents"], ref)
        r["accurate"] = bool(np.all(np.abs(np.asarray(r["exponents"]) - ref) <= tol))
        return r

    def loosest_accurate(curve: list[dict]) -> dict:
        return next((r for r in curve if r["accurate"]), curve[-1])

    rn = case["renorm"]
    runners = {"jitcode_lyap": functools.partial(run_jitcode, name),
               "pipsym": functools.partial(run_pipsym, kernel)}
    curves = {}
    for label, (tool, kw) in CONFIGS.items():
        if tool == "pipsym" and pipsym_lyapunov() is None:
            continue
        curves[label] = [scored(best_of(functools.partial(
            runners[tool], p, y0, renorm=rn, rtol=rt, atol=rt * 1e-2, **kw, **common)))
            for rt in RTOLS]
    for label, curve in curves.items():
        rows[label] = loosest_accurate(curve)
    for dt in case["lyapynov_dt"]:
        rows["lyapynov"] = scored(run_lyapynov(name, p, y0, dt=dt, **common))
        if rows["lyapynov"]["accurate"]:
            break
    at_error = {}
    if case["literature"] is None:  # deterministic: compare the curves at equal error
        at_error = {f"{e:g}": {label: time_at_error(c, e) for label, c in curves.items()}
                    for e in ERROR_LEVELS}
    return {"case": name, "T": T, "k": case["k"], "renorm": case["renorm"],
            "profile": where_the_time_goes(name) if pipsym_lyapunov() else None,
            "transient": case["transient"], "reference": list(map(float, ref)),
            "reference_label": ref_label, "tolerance": tol.tolist(), "rows": rows,
            "curves": curves, "time_at_error": at_error}


def _curve_table(results: list[dict]) -> str:
    """The work-precision curves: wall time and max error per rtol and configuration."""
    labels = list(CONFIGS)
    lines = ["| system | rtol | " + " | ".join(f"{t} [s] / error" for t in labels) + " |",
             "|---|---|" + "---|" * len(labels)]
    for res in results:
        c = res["curves"]
        for i, rt in enumerate(RTOLS):
            cells = [f"{c[t][i]['wall']:.4f} / {c[t][i]['max_error']:.1e}" if t in c else "-"
                     for t in labels]
            lines.append(f"| {res['case']} | {rt:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def speedups(res: dict) -> dict[str, float]:
    """jitcode_lyap's time over pipsym's at equal accuracy, each tool with its faster method:
    at every error level of the work-precision curves (riser_viv), or at the loosest rung
    within the tolerance (Lorenz)."""
    if res["time_at_error"]:
        return {e: best(t, "jitcode_lyap")[0] / best(t, "pipsym")[0]
                for e, t in res["time_at_error"].items()}
    walls = {k: r["wall"] for k, r in res["rows"].items() if r.get("accurate")}
    return {"loosest accurate": best(walls, "jitcode_lyap")[0] / best(walls, "pipsym")[0]}


def _equal_error_table(results: list[dict]) -> str:
    lines = ["| system | accuracy | jitcode_lyap [s] (method) | pipsym [s] (method) | "
             "speed-up of pipsym |", "|---|---|---|---|---|"]
    for res in results:
        if res["time_at_error"]:
            items = [(f"max error {e}", t) for e, t in res["time_at_error"].items()]
        else:
            items = [("loosest rung within the tolerance",
                      {k: r["wall"] for k, r in res["rows"].items() if r.get("accurate")})]
        for what, t in items:
            (jc, jl), (ps, pl) = best(t, "jitcode_lyap"), best(t, "pipsym")
            lines.append(f"| {res['case']} | {what} | {jc:.4f} ({jl}) | {ps:.4f} ({pl}) | "
                         f"{jc / ps:.1f}x |")
    return "\n".join(lines)


def _table(results: list[dict]) -> str:
    lines = ["| system | run | settings | wall [s] | build/first [s] | exponents | "
             "max error | within tolerance |",
             "|---|---|---|---|---|---|---|---|"]
    for res in results:
        for tool, r in res["rows"].items():
            ex = ", ".join(f"{v:.4f}" for v in r["exponents"])
            lines.append(f"| {res['case']} (T = {res['T']:g}, k = {res['k']}) | {tool} | "
                         f"{r['settings']} | {r['wall']:.3f} | {r['build']:.2f} | {ex} | "
                         f"{r['max_error']:.2g} | {'yes' if r['accurate'] else 'NO'} |")
        ref = ", ".join(f"{v:.4f}" for v in res["reference"])
        lines.append(f"| {res['case']} | reference ({res['reference_label']}) | | | | {ref} | "
                     "| |")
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
        lines.append(f"| {res['case']} | one rhs / jac / jvp / rhs_jvp (k = n) call, one QR "
                     f"[ns] | | | {prof['ns_per_rhs']:.0f} / {prof['ns_per_jac']:.0f} / "
                     f"{prof['ns_per_jvp']:.0f} / {prof['ns_per_rhs_jvp']:.0f} / "
                     f"{prof['ns_per_qr']:.0f} |")
        lines.append(f"| {res['case']} | a tangent() call without steps [ms CPU]; of it, per "
                     f"kernel function passed (7) [us] | | | "
                     f"{prof['ms_per_tangent_call']:.2f}; {prof['us_per_function_argument']:.0f} |")
    return "\n".join(lines)


WHERE_NOTE = """\
How the comparison is made. Both adaptive tools run DOPRI5 and DOP853 (SciPy's Fortran codes
for jitcode_lyap, pipsym's own) over the whole tolerance ladder, best of 5 per rung, and each
tool is compared with its faster method. Their tangent vectors are both in the step-size
control: jitcode_lyap
integrates them as part of one system (one RMS over the n + n k components), pipsym takes the
larger of the state's and the tangent block's RMS norms, each column measured against its own
length (without it, Lorenz at rho = 10 gives lambda ~ 0 instead of -0.5955 and the PIP's stick
band misses the trace identity; the "state error only" column shows what the step-size control
alone would cost and how inaccurate it is). pipsym is 20-40x more accurate than jitcode_lyap at
the same rtol on riser_viv, so a comparison at equal rtol understates it; the fair one is at
equal error: on riser_viv, the work-precision curves interpolated at the same max error; on
Lorenz (chaotic: every run's error against the literature is the statistical error of a
finite-time average, ~0.005 at T = 1000, at every tolerance) the loosest rung within that
error.

Where pipsym's time goes. A tangent trial step makes the state's and the k tangent vectors'
stages together: per stage one call of the kernel's `rhs_jvp` (rhs and J Z at the stage state,
both bit for bit the separate `rhs` and `jvp`: J is never formed, only its structural nonzeros
are multiplied) and one pass over the stage's coefficients that sums the state and the n k
tangent entries; then both error norms (the tangent block's per column against its own
length, DOP853's mixed err5/err3 estimate summed row by row) and one PI controller on the
larger. A step end takes the column lengths (shared by the next error norm and the
orthogonality defect), and a QR where due: every renormalization interval, and for k = n also
whenever the defect exceeds DEFECT_MAX (riser_viv: ~3.5 QRs per time unit, 0.3 us each).
Measured on the shared machine (CPU time, 2026-12-16, `lyapunov_baseline.py` and the profile
rows above): per trial step ~0.42 us on Lorenz (DOPRI5: stage sums ~0.13 us, 6 rhs_jvp
calls ~0.08 us, error norms ~0.1 us) and ~1.8 us on riser_viv (DOP853: 12 rhs_jvp calls ~0.58
us, stage sums ~0.52 us, error norms ~0.28 us, QRs ~0.2 us per step on average, the loop
~0.2 us), against 0.50 / 2.3 us before this round's
changes; plus a fixed ~1 ms per `pipsym.lyapunov` call (the state-only transient, ~0.5 ms, the
tangent run's set-up, ~0.45 ms, of which numba spends ~25-35 us per kernel function it turns
into addresses, 7 per tangent run and 5 per integration, and the block-average error bars).
The 10x target at equal error would need the whole tangent run to cost about what the
state's integration alone costs at the same steps plus one more rhs-sized call per stage: the
k = n tangent block is n k = 36 more components (riser_viv) integrated with the method's own
stages against the state's 6, and every stage's call of the kernel is already one call."""



def _before_after(baseline: str | None, suffix: str) -> str:
    """With ``--baseline``: the side-by-side run of :mod:`lyapunov_baseline` (its JSON next to
    the results) as a section of the results file."""
    if not baseline:
        return ""
    import lyapunov_baseline

    res = lyapunov_baseline.compare(baseline)
    (RESULTS / f"lyapunov_baseline{suffix}.json").write_text(json.dumps(res, indent=1))
    text = lyapunov_baseline.table(res)
    print(text)
    return ("\n## Before / after\n\npipsym's runs in this tree and in the checkout "
            f"`{Path(res['baseline']).name}` (`--baseline`), {res['reps']} runs each, the two "
            "trees alternated run by run (lyapunov_baseline.py; medians):\n\n" + text + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="T = 200 instead of 1000")
    ap.add_argument("--case", choices=list(CASES), action="append",
                    help="only this system (repeatable)")
    ap.add_argument("--baseline", metavar="DIR",
                    help="also time pipsym's runs side by side with the checkout in DIR "
                         "(lyapunov_baseline.py: before / after)")
    args = ap.parse_args(argv)
    results = [bench_case(name, args.quick) for name in (args.case or list(CASES))]
    table = _table(results)
    equal = _equal_error_table(results)
    print(table, _curve_table(results), equal, sep="\n\n")
    have = pipsym_lyapunov() is not None
    verdicts = []
    for res in results:
        if not have:
            break
        ratios = speedups(res)
        ok = min(ratios.values()) >= 10.0
        verdicts.append(ok)
        print(f"{res['case']}: pipsym " + ", ".join(f"{v:.1f}x ({k})" for k, v in ratios.items())
              + f" faster than jitcode_lyap ({'PASS' if ok else 'FAIL'}: target >= 10x at "
              "equal accuracy)")
    if not have:
        print("pipsym.lyapunov is missing: peers timed only")
    RESULTS.mkdir(exist_ok=True)
    suffix = "_quick" if args.quick else ""
    (RESULTS / f"lyapunov{suffix}.json").write_text(json.dumps(results, indent=1))
    (RESULTS / f"lyapunov{suffix}.md").write_text(
        "# Lyapunov spectra: pipsym vs jitcode_lyap vs lyapynov\n\n"
        "Generated by `python benchmarks/bench_lyapunov.py"
        f"{' --quick' if args.quick else ''}` (wall times of one run on the shared 2-core "
        "machine, best of 5 per adaptive run; build/first = compile or cache-load time, not in "
        "the wall time).\n\n## At equal accuracy\n\nEach tool with its faster method:\n\n"
        + equal + "\n\nEvery run at the loosest rtol of the ladder within the case's "
        "tolerance:\n\n" + table
        + "\n\n## Work-precision\n\nEvery rung of the ladder:\n\n" + _curve_table(results)
        + "\n\n## Where the time goes\n\n" + _profile_table(results) + "\n\n"
        + WHERE_NOTE + "\n" + _before_after(args.baseline, suffix))
    if not have:
        return 2
    return 0 if verdicts and all(verdicts) else 1


if __name__ == "__main__":
    sys.exit(main())
