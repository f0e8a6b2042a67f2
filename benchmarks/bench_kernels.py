"""Speed of the generated right-hand sides against the alternatives (issue 2, "Speed").

Run from the repository root::

    python benchmarks/bench_kernels.py            # full run (about 2 minutes on 2 cores)
    python benchmarks/bench_kernels.py --quick    # fewer repeats, for a smoke test

For ``pip_viv`` and ``pip_dry`` it prints, and writes to ``benchmarks/results/kernels.json``:

(a) the generated kernel ``pipsym.generated.<variant>.rhs``;
(b) the independent hand transcription ``tests/reference_model.py`` compiled with
    ``numba.njit`` (numba's defaults, and again with ``error_model="numpy"``, the option the
    generated kernels are compiled with, so that the comparison is like for like);
(c) ``sympy.lambdify(args, f, cse=True)`` of the same SymPy right-hand side wrapped in
    ``numba.njit`` (``modules="numpy"`` is tried first: its ``select``/``logical_and.reduce``
    does not compile under numba, so ``modules="math"``, which prints Piecewise as Python
    conditional expressions, is used and the failure is reported);
(d) ``scipy.integrate.solve_ivp`` (RK45 and LSODA, rtol 1e-6, atol 1e-9) on the plain-Python
    lambdified right-hand side over a short window, as wall time per unit of dimensionless time,
    next to the compiled RK4 loop of (a) at the benchmark step.

Method: a fixed-step RK4 run of the generated kernel from a small initial condition gives a
trajectory that starts in free flight and settles into rubbing contact with stick and slip; the
per-call benchmark evaluates ``rhs`` on ``N_STATES`` states taken in trajectory order (so that
branch prediction sees what an integrator sees). Both the per-call loop and the RK4 loop (``N``
steps from the initial condition, i.e. the same free-flight-to-contact history) are compiled
numba loops taking the ``rhs`` dispatcher as an argument, timed as a whole with
``time.perf_counter`` after a warm-up; the implementations are timed round-robin, and the median
of the repeats is reported. Target: (a) no slower than (b) within 5 % (PASS/FAIL printed).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib
import importlib.util
import inspect
import json
import os
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path

import numba
import numpy as np
import scipy
import sympy as sp
from scipy.integrate import solve_ivp

from pipsym.params import max_stable_rk4_step, paper_groups

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.loops import rk4_loop, rk4_trajectory  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "kernels.json"
TOLERANCE = 0.05  # "no slower than (b) within 5 % noise"

#: Benchmark cases: parameters, RK4 step (dimensionless), initial condition, window for (d).
CASES = {
    "pip_viv": {
        "groups": {"Ur": 6.0, "mu0": 0.2, "drive": 1.04},
        "dt": 2e-3,
        "y0": {"x_d": 0.01, "y_r": 0.01, "q": 0.1},
        "t_traj": 200.0,
        "window": 2.0,
    },
    "pip_dry": {
        # Ur = 0 is the paper's no-flow convention (w_s = 1 rad/s, tau in seconds); the contact
        # limit of RK4 is dt <= 2.2e-3 there, so 2e-3 would sit at its edge: 1e-3.
        "groups": {"Ur": 0.0, "mu0": 0.02, "drive": 1.04},
        "dt": 1e-3,
        "y0": {"x_d": 0.01},
        "t_traj": 200.0,
        "window": 2.0,
    },
}


# ---------------------------------------------------------------------------
# Compiled loops (the rhs is a dispatcher argument: numba specializes on it)
# ---------------------------------------------------------------------------
@numba.njit
def call_loop(rhs, ts, ys, p, reps, out):
    """Evaluate ``rhs`` at every row of ``ys``, ``reps`` times.

    Parameters
    ----------
    rhs : numba dispatcher
        ``rhs(t, y, p, out)``.
    ts : ndarray, shape (k,)
        Times of the states.
    ys : ndarray, shape (k, n)
        States, in trajectory order.
    p : ndarray
        Parameter vector.
    reps : int
        Number of passes over the states.
    out : ndarray, shape (n,)
        Work array.

    Returns
    -------
    float
        A checksum (keeps the calls observable).
    """
    acc = 0.0
    m = out.size - 1
    for _ in range(reps):
        for i in range(ys.shape[0]):
            rhs(ts[i], ys[i], p, out)
            acc += out[m]
    return acc


# ---------------------------------------------------------------------------
# Implementations
# ---------------------------------------------------------------------------
def load_reference():
    """``tests/reference_model.py`` as a module, or ``(None, reason)`` if it does not import."""
    path = ROOT / "tests" / "reference_model.py"
    try:
        spec = importlib.util.spec_from_file_location("reference_model", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules["reference_model"] = module
        spec.loader.exec_module(module)
    except Exception as err:  # noqa: BLE001 - reported, the benchmark goes on
        return None, f"{path} does not import: {type(err).__name__}: {err}"
    return module, ""


def lambdify_sources(variant):
    """The SymPy right-hand side of ``variant`` and its argument tuple.

    Returns
    -------
    args : tuple of sympy.Symbol
        ``(tau, *states, *params)``.
    f : tuple of sympy.Expr
        The first-order right-hand side.
    seconds : float
        Time spent building the model and the first-order system.
    """
    from pipsym.derive import build_variant, first_order

    start = time.perf_counter()
    system = first_order(build_variant(variant))
    args = (system.tau, *system.states, *system.params)
    return args, tuple(system.f), time.perf_counter() - start


def wrap_scalar_function(fn, n_states, n_params, **jit_options):
    """A numba ``rhs(t, y, p, out)`` around a compiled scalar ``fn(t, *y, *p) -> tuple``.

    Parameters
    ----------
    fn : numba dispatcher
        Takes ``1 + n_states + n_params`` floats, returns a tuple of ``n_states`` floats.
    n_states, n_params : int
        Sizes.
    **jit_options
        Passed to ``numba.njit``.

    Returns
    -------
    numba dispatcher
    """
    call = ", ".join(["t"] + [f"y[{i}]" for i in range(n_states)]
                     + [f"p[{i}]" for i in range(n_params)])
    lines = ["def rhs(t, y, p, out):", f"    r = fn({call})"]
    lines += [f"    out[{i}] = r[{i}]" for i in range(n_states)]
    namespace = {"fn": fn}
    exec("\n".join(lines), namespace)  # noqa: S102 - generated wrapper, fixed text
    return numba.njit(**jit_options)(namespace["rhs"])


def build_lambdify_numba(args, f, t, y, p):
    """(c): ``lambdify(cse=True)`` wrapped in ``numba.njit``; the first configuration that compiles.

    Parameters
    ----------
    args, f
        From :func:`lambdify_sources`.
    t, y, p
        A realistic time, state and parameter vector for the trial call.

    Returns
    -------
    rhs : numba dispatcher or None
    report : list of (str, str)
        ``(configuration, "compiles" or the error)`` for each configuration tried.
    info : dict
        Lambdify and compile times of the configuration used.
    """
    report = []
    out = np.empty(y.size)
    for modules in ("numpy", "math"):
        label = f'lambdify(modules="{modules}", cse=True) + numba.njit'
        start = time.perf_counter()
        lam = sp.lambdify(args, f, modules=modules, cse=True)
        t_lam = time.perf_counter() - start
        try:
            start = time.perf_counter()
            rhs = wrap_scalar_function(numba.njit(lam), y.size, p.size)
            rhs(t, y, p, out)
            t_jit = time.perf_counter() - start
        except Exception as err:  # noqa: BLE001 - numba typing errors; reported
            lines = [ln.strip() for ln in str(err).strip().splitlines()]
            detail = next((ln for ln in lines if ln and "Failed in" not in ln),
                          type(err).__name__)
            report.append((label, f"FAILS under numba: {detail}"))
            continue
        report.append((label, "compiles"))
        return rhs, report, {"lambdify_s": t_lam, "compile_s": t_jit, "label": label,
                             "source_lines": len(inspect.getsource(lam).splitlines())}
    return None, report, {}


# ---------------------------------------------------------------------------
# Timing
# ---------------------------------------------------------------------------
def median_times(jobs, repeats):
    """Round-robin timing: run every job once per repeat, return the median seconds per job.

    Parameters
    ----------
    jobs : dict of str -> callable
        Zero-argument callables (already warmed up).
    repeats : int
        Number of rounds.

    Returns
    -------
    dict of str -> (float, float)
        Median and minimum seconds.
    """
    samples = {k: [] for k in jobs}
    for _ in range(repeats):
        for key, job in jobs.items():
            start = time.perf_counter()
            job()
            samples[key].append(time.perf_counter() - start)
    return {k: (statistics.median(v), min(v)) for k, v in samples.items()}


def branch_fractions(ys, p, variant):
    """Fractions of free flight, stick and slip among the states (default model options)."""
    iv = 6 if variant == "pip_viv" else 5
    rx = ys[:, 0] - ys[:, 3]
    ry = ys[:, 1] - ys[:, 4]
    gam = np.hypot(rx, ry)
    with np.errstate(all="ignore"):
        cx, cy = rx / gam, ry / gam
    wx = ys[:, iv] - ys[:, iv + 3]
    wy = ys[:, iv + 1] - ys[:, iv + 4]
    vr = -wx * cy + wy * cx + p[15] * ys[:, iv + 2]
    contact = gam >= p[16]
    stick = contact & (np.abs(vr) <= p[12])
    return {"free": float(np.mean(~contact)), "stick": float(np.mean(stick)),
            "slip": float(np.mean(contact & ~stick))}


def machine_info():
    """CPU, core count, load and library versions."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = os.getloadavg()
    except OSError:
        load = (float("nan"),) * 3
    return {
        "cpu": cpu,
        "nproc": os.cpu_count(),
        "loadavg_at_start": [round(x, 2) for x in load],
        "python": platform.python_version(),
        "numba": numba.__version__,
        "llvmlite": importlib.import_module("llvmlite").__version__,
        "numpy": np.__version__,
        "sympy": sp.__version__,
        "scipy": scipy.__version__,
    }


# ---------------------------------------------------------------------------
# One variant
# ---------------------------------------------------------------------------
def bench_variant(variant, ref, ref_note, args_ns):
    """Run every measurement for one variant; return a JSON-able dict."""
    case = CASES[variant]
    mod = importlib.import_module(f"pipsym.generated.{variant}")
    groups = paper_groups(variant, **case["groups"])
    p = groups.to_array()
    n = mod.N_STATES
    dt = case["dt"]
    y0 = np.zeros(n)
    for name, value in case["y0"].items():
        y0[mod.STATE_NAMES.index(name)] = value
    res = {"groups": dict(case["groups"]), "dt": dt, "dt_max_rk4": max_stable_rk4_step(groups),
           "y0": dict(case["y0"]), "rows": {}, "notes": []}
    print(f"\n== {variant}: paper_groups({variant!r}, "
          + ", ".join(f"{k}={v}" for k, v in case["groups"].items())
          + f"), RK4 dt = {dt:g} (linear stability limit {res['dt_max_rk4']:.3g})")

    # Realistic states: a trajectory of the generated kernel from a small initial condition.
    n_traj = int(round(case["t_traj"] / dt))
    every = max(n_traj // args_ns.states, 1)
    ts, ys = rk4_trajectory(mod.rhs, 0.0, y0, p, dt, n_traj, every)
    if not np.all(np.isfinite(ys)):
        raise RuntimeError(f"{variant}: the RK4 trajectory blew up at dt = {dt}")
    frac = branch_fractions(ys, p, variant)
    res["states"] = {"count": int(len(ts)), "t_range": [0.0, case["t_traj"]], **frac}
    print(f"   {len(ts)} states along tau in [0, {case['t_traj']:g}]: "
          + ", ".join(f"{k} {v:.0%}" for k, v in frac.items()))

    # The compiled implementations.
    impls = {"(a) generated": mod.rhs}
    if ref is not None:
        ref_rhs = getattr(ref, f"rhs_{variant}")
        impls["(b) reference, njit"] = numba.njit(ref_rhs)
        impls["(b) reference, njit error_model=numpy"] = numba.njit(error_model="numpy")(ref_rhs)
    else:
        res["notes"].append(f"(b) unavailable: {ref_note}")
    sym_args, f, t_model = lambdify_sources(variant)
    lam_rhs, lam_report, lam_info = build_lambdify_numba(sym_args, f, ts[0], ys[0], p)
    res["lambdify_numba"] = {"tried": lam_report, **lam_info, "model_build_s": t_model}
    for label, status in lam_report:
        print(f"   (c) {label}: {status}")
    if lam_rhs is not None:
        impls["(c) lambdify(math, cse) + njit"] = lam_rhs
        # The same with the generated kernels' error model, for a like-for-like comparison.
        lam_np_err = numba.njit(error_model="numpy")(
            sp.lambdify(sym_args, f, modules="math", cse=True))
        impls["(c) lambdify(math, cse) + njit error_model=numpy"] = wrap_scalar_function(
            lam_np_err, n, p.size)

    # Warm up (compiles the loops for each dispatcher) and check that all agree.
    out = np.empty(n)
    k_agree = min(len(ts), 2000)
    agree = {}
    base = np.empty((k_agree, n))
    for i in range(k_agree):
        mod.rhs(ts[i], ys[i], p, base[i])
    scale = np.maximum(np.max(np.abs(base), axis=0), 1e-300)  # per component
    for key, rhs in impls.items():
        call_loop(rhs, ts, ys, p, 1, out)
        rk4_loop(rhs, 0.0, y0, p, dt, 10)
        vals = np.empty((k_agree, n))
        for i in range(k_agree):
            rhs(ts[i], ys[i], p, vals[i])
        agree[key] = float(np.max(np.abs(vals - base) / scale))
    res["max_rel_diff_vs_a"] = agree

    # Per-call timing.
    reps = args_ns.reps
    jobs = {k: (lambda r=r: call_loop(r, ts, ys, p, reps, out)) for k, r in impls.items()}
    calls = median_times(jobs, args_ns.repeats)
    n_calls = reps * len(ts)
    # RK4 timing: N steps from y0 (free flight into contact), as a whole.
    n_rk4 = args_ns.steps
    jobs = {k: (lambda r=r: rk4_loop(r, 0.0, y0, p, dt, n_rk4)) for k, r in impls.items()}
    steps = median_times(jobs, args_ns.rk4_repeats)
    for key in impls:
        med_c, min_c = calls[key]
        med_s, min_s = steps[key]
        res["rows"][key] = {
            "ns_per_rhs": med_c / n_calls * 1e9, "ns_per_rhs_min": min_c / n_calls * 1e9,
            "ns_per_rk4_step": med_s / n_rk4 * 1e9, "ns_per_rk4_step_min": min_s / n_rk4 * 1e9,
            "s_per_unit_tau": med_s / (n_rk4 * dt),
            "max_rel_diff_vs_a": agree[key],
        }
    res["rk4_steps_timed"] = n_rk4
    res["rhs_calls_timed"] = n_calls

    # (d) solve_ivp on the plain-Python lambdified right-hand side.
    res["rows"].update(bench_solve_ivp(variant, mod, sym_args, f, p, ts, ys, case, dt, args_ns))
    return res


def pick_windows(ts, ys, p, variant, width):
    """Two windows of length ``width`` for (d): contact onset (mixed) and settled motion.

    "onset" starts at the sampled state whose following window is closest to half contact,
    half free flight; "settled" is the last ``width`` of the trajectory.
    """
    contact = np.array([branch_fractions(ys[i:i + 1], p, variant)["free"] == 0.0
                        for i in range(len(ts))])
    dt_s = ts[1] - ts[0]
    k = max(int(round(width / dt_s)), 1)
    frac = np.convolve(contact.astype(float), np.ones(k) / k, mode="valid")
    i_mix = int(np.argmin(np.abs(frac - 0.5)))
    i_end = int(np.argmin(np.abs(ts - (ts[-1] - width))))
    return {"onset": i_mix, "settled": i_end}


def bench_solve_ivp(variant, mod, sym_args, f, p, ts, ys, case, dt, args_ns):
    """(d): solve_ivp RK45/LSODA on a lambdified Python rhs, per unit of simulated time.

    Returns
    -------
    rows : dict
        Python cost per call of the lambdified rhs, and per window: the RK4 error and, per
        method, wall time per unit tau, ``nfev`` and the error at the window's end against RK4
        with a 32 times smaller step.
    """
    rows = {}
    lam_py = sp.lambdify(sym_args, f, modules="math", cse=True)
    lam_np = sp.lambdify(sym_args, f, modules="numpy", cse=True)
    plist = p.tolist()

    def fun(t, y):
        return lam_py(t, *y.tolist(), *plist)

    def fun_numpy(t, y):
        return lam_np(t, *y, *p)

    # Python cost per call, for scale (a stretch of the states).
    k = 300
    for label, fn in (("(d) Python rhs: lambdify(math, cse)", fun),
                      ("(d) Python rhs: lambdify(numpy, cse)", fun_numpy)):
        with np.errstate(all="ignore"):
            best = []
            for _ in range(3):
                start = time.perf_counter()
                for i in range(k):
                    fn(ts[i], ys[i])
                best.append(time.perf_counter() - start)
        rows[label] = {"ns_per_rhs": statistics.median(best) / k * 1e9}

    width = case["window"]
    for wname, i0 in pick_windows(ts, ys, p, variant, width).items():
        t_a = float(ts[i0])
        t_b = t_a + width
        y_a = ys[i0].copy()
        # Reference solution at the window's end: RK4 with a 32 times smaller step.
        n_fine = int(round(width / (dt / 32)))
        y_ref = rk4_loop(mod.rhs, t_a, y_a, p, width / n_fine, n_fine)
        n_win = int(round(width / dt))
        y_rk4 = rk4_loop(mod.rhs, t_a, y_a, p, width / n_win, n_win)
        win_fr = branch_fractions(
            rk4_trajectory(mod.rhs, t_a, y_a, p, dt, n_win, 1)[1], p, variant)
        print(f"   (d) {wname} window tau in [{t_a:g}, {t_b:g}]: "
              + ", ".join(f"{k} {v:.0%}" for k, v in win_fr.items()))
        rows[f"(a) generated, RK4 [{wname}]"] = {
            "window": [t_a, t_b], "window_branches": win_fr,
            "max_abs_err_end": float(np.max(np.abs(y_rk4 - y_ref))),
        }
        for method in ("RK45", "LSODA"):
            start = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sol = solve_ivp(fun, (t_a, t_b), y_a, method=method, rtol=args_ns.rtol,
                                atol=args_ns.atol)
            wall = time.perf_counter() - start
            err = float(np.max(np.abs(sol.y[:, -1] - y_ref))) if sol.success else float("nan")
            rows[f"(d) solve_ivp {method} [{wname}]"] = {
                "s_per_unit_tau": wall / width, "wall_s": wall, "nfev": int(sol.nfev),
                "success": bool(sol.success), "message": str(sol.message),
                "rtol": args_ns.rtol, "atol": args_ns.atol, "window": [t_a, t_b],
                "window_branches": win_fr, "max_abs_err_end": err,
            }
    return rows


# ---------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------
def _fmt(x, width, spec):
    if x is None or not np.isfinite(x):
        return f"{'-':>{width}s}"
    return f"{x:{width}{spec}}"


def print_table(results):
    """Print the result table of every variant and the PASS/FAIL lines; return the checks."""
    checks = {}
    head = (f"{'variant':8s}  {'implementation':48s} {'ns/rhs':>7s} {'(min)':>7s} "
            f"{'ns/RK4 step':>11s} {'(min)':>7s} {'s/unit tau':>10s}  note")
    print("\n" + head)
    print("-" * len(head))
    for variant, res in results.items():
        rows = res["rows"]
        for key, row in rows.items():
            label, note = key, ""
            s_unit = row.get("s_per_unit_tau")
            if "max_rel_diff_vs_a" in row:
                note = f"max rel diff vs (a) {row['max_rel_diff_vs_a']:.1e}"
            if key.startswith("(a) generated, RK4"):
                label = key.replace("RK4", f"RK4 dt={res['dt']:g}")
                s_unit = rows["(a) generated"]["s_per_unit_tau"]
            if "window" in row:
                w = row["window"]
                br = row["window_branches"]
                note = (f"tau {w[0]:g}-{w[1]:g} (contact {1 - br['free']:.0%}), "
                        f"err {row['max_abs_err_end']:.1e}")
            if "nfev" in row:
                note += f", nfev {row['nfev']}"
                if not row["success"]:
                    note += f" FAILED: {row['message']}"
            print(f"{variant:8s}  {label:48s} {_fmt(row.get('ns_per_rhs'), 7, '.1f')} "
                  f"{_fmt(row.get('ns_per_rhs_min'), 7, '.1f')} "
                  f"{_fmt(row.get('ns_per_rk4_step'), 11, '.1f')} "
                  f"{_fmt(row.get('ns_per_rk4_step_min'), 7, '.1f')} "
                  f"{_fmt(s_unit, 10, '.2e')}  {note}")
        a = rows.get("(a) generated")
        refs = {k: v for k, v in rows.items() if k.startswith("(b)")}
        print("-" * len(head))
        if a is None or not refs:
            checks[variant] = {"status": "FAIL", "why": "(b) unavailable"}
            continue
        # (a) against the faster (b) configuration, for both measures.
        ratios = {}
        for what in ("ns_per_rhs", "ns_per_rk4_step", "ns_per_rhs_min", "ns_per_rk4_step_min"):
            ratios[what] = a[what] / min(v[what] for v in refs.values())
        worst = max(ratios["ns_per_rhs"], ratios["ns_per_rk4_step"])  # the medians
        status = "PASS" if worst <= 1.0 + TOLERANCE else "FAIL"
        checks[variant] = {"status": status, "ratio_a_over_best_b": ratios,
                           "worst_ratio_a_over_best_b": worst}
    print("(median and minimum over the timing rounds; s/unit tau: RK4 from its median step, "
          "(d) one solve_ivp call / window length;\n err: max abs state error at the window "
          "end against RK4 with dt/32)")
    for variant, c in checks.items():
        if "worst_ratio_a_over_best_b" in c:
            r = c["ratio_a_over_best_b"]
            print(f"{c['status']}: {variant}: (a) generated / faster (b) reference, medians: "
                  f"{r['ns_per_rhs']:.3f} per rhs call, {r['ns_per_rk4_step']:.3f} per RK4 step "
                  f"(target <= {1 + TOLERANCE:.2f}; minima: {r['ns_per_rhs_min']:.3f}, "
                  f"{r['ns_per_rk4_step_min']:.3f})")
        else:
            print(f"{c['status']}: {variant}: {c['why']}")
    return checks


def main(argv=None):
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--states", type=int, default=4000, help="states for the per-call loop")
    ap.add_argument("--reps", type=int, default=10, help="passes over the states per timing")
    ap.add_argument("--steps", type=int, default=100_000, help="RK4 steps per timing")
    ap.add_argument("--repeats", type=int, default=31,
                    help="timing rounds of the per-call loop (median reported)")
    ap.add_argument("--rk4-repeats", type=int, default=15,
                    help="timing rounds of the RK4 loop (median reported)")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-9)
    ap.add_argument("--quick", action="store_true", help="fewer repeats and steps")
    ap.add_argument("--out", type=Path, default=RESULTS, help="JSON results file")
    args_ns = ap.parse_args(argv)
    if args_ns.quick:
        args_ns.reps, args_ns.steps, args_ns.repeats, args_ns.rk4_repeats = 5, 20_000, 5, 3

    start = time.perf_counter()
    info = machine_info()
    print("pipsym kernel benchmark, " + _dt.datetime.now().isoformat(timespec="seconds"))
    print(f"machine: {info['cpu']}, nproc {info['nproc']}, load average at start "
          f"{info['loadavg_at_start']}")
    print(f"python {info['python']}, numba {info['numba']} (llvmlite {info['llvmlite']}), "
          f"numpy {info['numpy']}, sympy {info['sympy']}, scipy {info['scipy']}")
    if info["loadavg_at_start"][0] > 0.5 * (info["nproc"] or 1):
        print("note: the machine is busy (load average above half the cores): medians are "
              "inflated and noisy; the (min) columns are closer to the uncontended cost, and "
              "the round-robin timing keeps the ratios between implementations comparable")
    ref, ref_note = load_reference()
    if ref is None:
        print(f"warning: {ref_note}")
    results = {v: bench_variant(v, ref, ref_note, args_ns) for v in args_ns.variants}
    checks = print_table(results)
    total = time.perf_counter() - start
    print(f"total benchmark time {total:.0f} s")
    payload = {
        "date": _dt.datetime.now().isoformat(timespec="seconds"),
        "machine": info,
        "settings": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args_ns).items()},
        "variants": results,
        "checks": checks,
        "total_s": total,
    }
    args_ns.out.parent.mkdir(parents=True, exist_ok=True)
    args_ns.out.write_text(json.dumps(payload, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {args_ns.out}")
    return 0 if all(c["status"] == "PASS" for c in checks.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
