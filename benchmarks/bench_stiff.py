"""The stiff methods on stick-slip (issue 12, item 4): Rodas5P and Rodas4 against DOPRI5.

Run from the repository root::

    python benchmarks/bench_stiff.py            # windows of 10 tau (15-20 minutes)
    python benchmarks/bench_stiff.py --quick    # windows of 3 tau, fewer tolerances
    python benchmarks/bench_stiff.py --baseline /path/to/older/tree   # + "before" rows

``--baseline SRC`` reruns the stiff methods' rows, in the same run, with the pipsym of another
source tree (``git archive <commit> | tar -x -C SRC``): this script in a subprocess with
``PYTHONPATH=SRC`` (``--methods rodas5p,rodas4 --json-out``), so the report shows before and
after side by side.

The Fig. 10 case (pip_viv, Ur = 6, mu0 = 0.2, Omega_0 = 3.64 Omega_ld, backward whirl in
rubbing contact) at Table 2's critical stick velocity v_st and at v_st / 10, / 100, / 1000. In
the stick zone |v_r| <= v_st the regularized friction is a damper of rate ``mu0 f_n / v_st``
on the slip velocity: the smaller v_st, the stiffer the stick phase, and an explicit method is
held to a step proportional to v_st there whatever the tolerance.

For each v_st: a run from the default state onto the attractor (Rodas4, rtol 1e-8), then a
window compared at 51 checkpoints with two tight references (Rodas5P and DOPRI5, both rtol
1e-11 with event location; their gap bounds what the errors mean). Each method runs at rtol
1e-4 .. 1e-10 (atol = rtol / 1000), best CPU time of 3, all with event location. The CPU time
at error 1e-6 is read off each work-precision curve by log-log interpolation between the two
runs that bracket it (and, for reference, the first run that meets it). Also measured: the
fraction of the window spent stuck (in contact with |v_r| <= v_st) from 4000 samples of the
kernel's outputs, the tolerance from which it stays within 1 % of the references' value,
where the time of a Rosenbrock step goes (:func:`step_costs`: the kernel calls and the
linear algebra alone, and the whole compiled trial step) and the local error of one step
against h at a stuck point (:func:`local_orders`: RODAS4's order reduction). Target (issue
12): >= 5x faster than DOPRI5+events at error 1e-6 where the stick phase dominates. Results go
to ``benchmarks/results/stiff.json``, ``.md`` and ``.png`` (the work-precision curves, before and
after; ``--from-json`` redraws the report and the figure from the JSON).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from pipsym.integrate import METHODS, integrate
from pipsym.integrate.rosenbrock import (
    factor_w,
    rosenbrock_trial,
    second_order_half,
    solve_w,
    workspace_rows,
)
from pipsym.kernels import load

try:  # the kernel's jac_dt (J and f_t in one pass); an older tree (--baseline) lacks it
    from pipsym.integrate.rosenbrock import jacobian_source
except ImportError:  # pragma: no cover - older trees
    jacobian_source = None

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import machine_info, paper_groups  # noqa: E402

RESULTS = HERE / "results"
STIFF = ("rodas5p", "rodas4")
EXPLICIT = "dopri5"
FACTORS = (1, 10, 100, 1000)
CHECKPOINTS = 50
SAMPLES = 4000
TARGET = 1e-6


def _run(kernel, y0, p, t0, T, method, rtol, n_samples, repeats=3):
    """Best CPU seconds of ``repeats`` runs and the last result (events located)."""
    best = float("inf")
    raw = None
    for _ in range(repeats):
        c0 = time.process_time()
        raw = integrate(kernel, y0, p, (t0, t0 + T), method=method, rtol=rtol,
                        atol=rtol * 1e-3, events=True, dt_out=T / n_samples, outputs=True,
                        max_steps=50_000_000)
        best = min(best, time.process_time() - c0)
    return raw, best


def stuck_fraction(kernel, raw, v_st: float) -> float:
    """Fraction of the samples in contact with |v_r| <= v_st."""
    names = kernel.output_names
    out = np.asarray(raw.out)
    contact = out[:, names.index("contact")] > 0.5
    stick = np.abs(out[:, names.index("v_r")]) <= v_st
    return float(np.mean(contact & stick))


def _checkpoints(raw, n_samples):
    every = n_samples // CHECKPOINTS
    return np.asarray(raw.y)[: n_samples + 1: every]


def _case(kernel, factor: int):
    """``(p, v_st, y0, t0)``: the Fig. 10 parameters with v_st / factor, on the attractor."""
    g = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=3.64)
    p = np.asarray(g.to_array(), dtype=float).copy()
    i_vst = kernel.param_names.index("v_st")
    p[i_vst] /= factor
    y_start = np.zeros(kernel.n_states)
    y_start[kernel.state_names.index("x_d")] = 0.01
    pre = integrate(kernel, y_start, p, (0.0, 300.0), method="rodas4", rtol=1e-8, atol=1e-11,
                    events=True, outputs=False, max_steps=50_000_000)
    return p, float(p[i_vst]), np.asarray(pre.y_final), float(pre.t_final)


def _uses_jac_dt(kernel) -> bool:
    """Whether this tree's Rosenbrock step takes f_t from the kernel's jac_dt."""
    return jacobian_source is not None and bool(getattr(kernel.module, "HAS_JAC_DT", False))


def _location_trials(kernel, method: str, raw) -> int:
    """Trial steps of the event location, from the rhs count: a trial of an explicit method
    costs ``stages`` rhs (FSAL), a Rosenbrock trial ``stages - 1`` (stage 1 is f(t, y)), plus
    one per accepted step for the forward difference of f_t when the kernel has no jac_dt;
    one rhs at the start and one after each located switch (the nudge)."""
    meth = METHODS[method]
    stiff = meth.name in STIFF
    per = meth.stages - (1 if stiff else 0)
    fd = int(raw.n_steps) if stiff and not _uses_jac_dt(kernel) else 0
    trials = int(raw.n_steps) + int(raw.n_rejected)
    extra = int(raw.n_rhs) - 1 - int(raw.n_events) - fd - per * trials
    return max(0, round(extra / per))


def bench_factor(kernel, factor: int, T: float, rtols, repeats: int,
                 methods=(*STIFF, EXPLICIT)) -> dict:
    p, v_st, y0, t0 = _case(kernel, factor)
    refs = {m: _run(kernel, y0, p, t0, T, m, 1e-11, SAMPLES, repeats=1)
            for m in (STIFF[0], EXPLICIT)}
    ref = _checkpoints(refs[STIFF[0]][0], SAMPLES)
    gap = float(np.abs(ref - _checkpoints(refs[EXPLICIT][0], SAMPLES)).max())
    stuck_ref = stuck_fraction(kernel, refs[STIFF[0]][0], v_st)
    rows = []
    for method in methods:
        for rtol in rtols:
            raw, cpu = _run(kernel, y0, p, t0, T, method, rtol, SAMPLES, repeats)
            ok = raw.status >= 0
            err = float(np.abs(_checkpoints(raw, SAMPLES) - ref).max()) if ok else float("nan")
            rows.append({"method": method, "rtol": rtol, "error": err, "cpu_s": cpu,
                         "n_rhs": int(raw.n_rhs), "n_steps": int(raw.n_steps),
                         "n_rejected": int(raw.n_rejected),
                         "location_trials": _location_trials(kernel, method, raw) if ok else 0,
                         "n_events": int(raw.n_events),
                         "stuck": stuck_fraction(kernel, raw, v_st) if ok else float("nan")})
            r = rows[-1]
            print(f"  v_st/{factor:<5d} {method:7s} rtol {rtol:.0e}  err {err:9.2e}  "
                  f"{cpu:8.4f} s  steps {r['n_steps']:8d}  rej {r['n_rejected']:6d}  "
                  f"loc {r['location_trials']:7d}  stuck {r['stuck']:.4f}", flush=True)
    return {"factor": factor, "v_st": v_st, "window": [t0, t0 + T], "reference_gap": gap,
            "stuck_reference": stuck_ref,
            "stuck_reference_dopri5": stuck_fraction(kernel, refs[EXPLICIT][0], v_st),
            "rows": rows, "local_orders": local_orders(kernel, p, y0, t0)}


def local_orders(kernel, p, y0, t0, hs=(1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5, 3.125e-5)):
    """One fixed step of each stiff method from a stuck point (t0 + 1 on the window) against h,
    error vs DOPRI5 at rtol 1e-13 over the same step: the observed local order."""
    a = integrate(kernel, y0, p, (t0, t0 + 1.0), method=EXPLICIT, rtol=1e-12, atol=1e-15,
                  events=True, outputs=False, max_steps=50_000_000)
    ys, ts = np.asarray(a.y_final), float(a.t_final)
    out = {}
    for method in STIFF:
        errs = []
        for h in hs:
            one = integrate(kernel, ys, p, (ts, ts + h), method=method, adaptive=False, dt=h,
                            events=False, outputs=False)
            ex = integrate(kernel, ys, p, (ts, ts + h), method=EXPLICIT, rtol=1e-13,
                           atol=1e-17, events=True, outputs=False, max_steps=10**7)
            errs.append(float(np.abs(np.asarray(one.y_final) - np.asarray(ex.y_final)).max()))
        out[method] = {"h": list(hs), "error": errs}
    return out


@numba.njit
def _cost_loop(rhs, jac, t, y, p, n_rep, what):
    n = y.shape[0]
    f = np.zeros(n)
    J = np.zeros((n + 1, n))  # jac_dt writes J and f_t (row n); jac the first n rows
    lu = np.zeros((n, n))
    piv = np.zeros(n)
    b = np.zeros(n)
    w = np.zeros(n)
    jac(t, y, p, J[:n])
    m = second_order_half(J[:n]) if what != 3 else 0
    acc = 0.0
    for it in range(n_rep):
        if what == 0:
            rhs(t + it * 1e-15, y, p, f)
            acc += f[0]
        elif what == 1:
            jac(t + it * 1e-15, y, p, J[:n])
            acc += J[0, 0]
        elif what == 2 or what == 3:
            factor_w(J[:n], 1e3 + it, m, lu, piv)
            acc += lu[0, 0]
        elif what == 4:
            for i in range(n):
                b[i] = 1.0
            solve_w(J[:n], 1e3, m, lu, piv, b, w)
            acc += b[0]
        else:
            jac(t + it * 1e-15, y, p, J)  # the kernel's jac_dt
            acc += J[n, n - 1]
    return acc


@numba.njit
def _trial_loop(rhs, jac, T, t, y, p, n_rep, h, Wk):
    """``n_rep`` Rosenbrock trial steps of size h from (t, y), J and f_t evaluated afresh each
    time (their point record in the workspace cleared), as for every new step of a run."""
    n = y.shape[0]
    K = np.zeros((T.shape[1], n))
    ynew = np.zeros(n)
    yerr = np.zeros(n)
    rhs(t, y, p, K[0])
    acc = 0.0
    for _ in range(n_rep):
        Wk[2 * n + 5, 1] = 0.0
        acc += rosenbrock_trial(rhs, jac, T, t, y, h, p, K, ynew, yerr, Wk) + ynew[0]
    return acc


def _workspace(kernel, jac_dt: bool) -> np.ndarray:
    """A zeroed Rosenbrock workspace that records which function the jac slot holds (as the
    driver does: CONFIG.jac_dt, 1 + the kernel's SECOND_ORDER_HALF with jac_dt)."""
    n = kernel.n_states
    Wk = np.zeros((workspace_rows(n), n))
    if jacobian_source is not None:
        jacobian_source(Wk, n, 1 + kernel.module.SECOND_ORDER_HALF if jac_dt else 0)
    return Wk


def _best_ns(fn, n_rep: int, repeats: int = 3) -> float:
    fn(10)
    best = float("inf")
    for _ in range(repeats):
        c0 = time.process_time()
        fn(n_rep)
        best = min(best, time.process_time() - c0)
    return best / n_rep * 1e9


def step_costs(kernel, p, y, t, n_rep: int = 200_000) -> dict:
    """CPU ns of one rhs, one jac (and jac_dt, J and f_t in one pass, where the tree and the
    kernel have it), one factorization of W (Schur complement and full LU) and one solve with
    the Schur factors, on the PIP kernel at (t, y), and of a whole trial step of each stiff
    method (h = 1e-4, J fresh; with jac_dt, and as ``trial_<method>_fd`` with jac and the
    forward difference of f_t); best of 3, interleaved."""
    names = ("rhs", "jac", "factor_schur", "factor_full_lu", "solve_schur")
    fns = {name: (lambda n, w=what: _cost_loop(kernel.rhs, kernel.jac, t, y, p, n, w))
           for what, name in enumerate(names)}
    jac_dt = _uses_jac_dt(kernel)
    if jac_dt:
        fns["jac_dt"] = lambda n: _cost_loop(kernel.rhs, kernel.module.jac_dt, t, y, p, n, 5)
    trials = {}
    variants = [("", kernel.module.jac_dt if jac_dt else kernel.jac, jac_dt)]
    if jac_dt:
        variants.append(("_fd", kernel.jac, False))
    for m in STIFF:
        for tag, fn, flag in variants:
            W = _workspace(kernel, flag)
            trials[f"trial_{m}{tag}"] = (
                lambda n, T=METHODS[m].packed(), f=fn, W=W:  # noqa: B008 (bound per item)
                _trial_loop(kernel.rhs, f, T, t, y, p, n, 1e-4, W))
    best = {}
    for _ in range(3):  # rounds over all items, so a busy period hits them alike
        for name, fn in fns.items():
            best[name] = min(best.get(name, np.inf), _best_ns(fn, n_rep, repeats=1))
        for name, fn in trials.items():
            best[name] = min(best.get(name, np.inf), _best_ns(fn, n_rep // 4, repeats=1))
    return best


def time_at(rows, method, target=TARGET):
    """CPU seconds at error ``target``: log-log interpolation between the loosest run that
    meets it and the next looser run; ``(interpolated, first run meeting it)``."""
    mine = sorted((r for r in rows if r["method"] == method), key=lambda r: -r["rtol"])
    for k, r in enumerate(mine):
        if r["error"] <= target:
            first = r["cpu_s"]
            if k == 0 or not mine[k - 1]["error"] > target:
                return first, first
            a, b = mine[k - 1], r
            x = math.log(a["error"] / target) / math.log(a["error"] / b["error"])
            return a["cpu_s"] * (b["cpu_s"] / a["cpu_s"]) ** x, first
    return float("nan"), float("nan")


def _stuck_converged(rows, method, ref, rel=0.01):
    """The loosest rtol from which every tighter run's stuck fraction is within ``rel``."""
    mine = sorted((r for r in rows if r["method"] == method), key=lambda r: -r["rtol"])
    for k, r in enumerate(mine):
        if all(abs(x["stuck"] - ref) <= rel * max(ref, 1e-12) for x in mine[k:]):
            return r["rtol"]
    return float("nan")


def _table(results) -> list[str]:
    lines = ["| v_st | method | rtol | error | CPU [s] | steps | rejected | location trials "
             "| rhs evals | stuck fraction |", "|---|---|---|---|---|---|---|---|---|---|"]
    for res in results:
        for r in res["rows"]:
            lines.append(f"| v_st/{res['factor']} | {r['method']} | {r['rtol']:.0e} | "
                         f"{r['error']:.2e} | {r['cpu_s']:.4f} | {r['n_steps']} | "
                         f"{r['n_rejected']} | {r['location_trials']} | {r['n_rhs']} | "
                         f"{r['stuck']:.4f} |")
    return lines


def _summary(results, before=None) -> list[str]:
    """The summary table; with ``before`` (the baseline run's results) its stiff methods'
    times and ratios too (the ratio against this run's DOPRI5)."""
    head = "| v_st | stuck fraction | " + " | ".join(f"{m} [s]" for m in (*STIFF, EXPLICIT))
    head += "".join(f" | ratio {EXPLICIT}/{m}" for m in STIFF)
    if before:
        head += "".join(f" | {m} before [s] | ratio before" for m in STIFF)
    lines = [head + " |", "|" + "---|" * head.count("|")]
    for k, res in enumerate(results):
        t = {m: time_at(res["rows"], m) for m in (*STIFF, EXPLICIT)}
        cells = " | ".join(f"{t[m][0]:.4f} ({t[m][1]:.4f})" if np.isfinite(t[m][0])
                           else "not reached" for m in (*STIFF, EXPLICIT))
        ratios = " | ".join(f"{t[EXPLICIT][0] / t[m][0]:.1f}x" if np.isfinite(t[m][0]) else "-"
                            for m in STIFF)
        row = (f"| v_st/{res['factor']} ({res['v_st']:.3g}) | {res['stuck_reference']:.4f}"
               f" | {cells} | {ratios}")
        if before:
            for m in STIFF:
                tb = time_at(before[k]["rows"], m)[0]
                row += (f" | {tb:.4f} | {t[EXPLICIT][0] / tb:.1f}x" if np.isfinite(tb)
                        else " | not reached | -")
        lines.append(row + " |")
    return lines


def _cost_lines(costs: dict, label: str) -> list[str]:
    if "jac_dt" in costs:
        budget = 8 * costs["rhs"] + costs["jac_dt"]
        calls = "8 rhs (7 stages, the step end), 1 jac_dt (J and f_t)"
    else:
        budget = 9 * costs["rhs"] + costs["jac"]
        calls = "9 rhs (7 stages, the step end, the f_t difference), 1 jac"
    budget += costs["factor_schur"] + 8 * costs["solve_schur"]
    line = (f"{label}CPU ns on the PIP kernel (12 states): "
            + ", ".join(f"{k} {v:.0f}" for k, v in costs.items()) + f". A Rodas5P step is "
            f"{calls}, 1 factorization and 8 solves: "
            f"{budget:.0f} ns of kernel calls and linear algebra")
    if "trial_rodas5p" in costs:
        line += f"; the whole compiled trial step {costs['trial_rodas5p']:.0f} ns"
    return [line + f"; DOPRI5's 6 rhs: {6 * costs['rhs']:.0f} ns.", ""]


def report(results: list[dict], costs: dict, before: dict | None = None) -> str:
    lines = ["# Stiff methods on stick-slip (Fig. 10 case, issue 12 item 4)", "",
             f"CPU seconds at error {TARGET:g} (log-log interpolated on the work-precision "
             "curve; in brackets the first run that meets it), all with event location"
             + (", and the stiff methods of the baseline tree in the same run" if before
                else "") + ":", ""]
    lines += _summary(results, before["results"] if before else None)
    lines += [""]
    for res in results:
        conv = {m: _stuck_converged(res["rows"], m, res["stuck_reference"])
                for m in (*STIFF, EXPLICIT)}
        lines.append(
            f"- v_st/{res['factor']}: stuck fraction {res['stuck_reference']:.4f} (DOPRI5 "
            f"reference {res['stuck_reference_dopri5']:.4f}; references "
            f"{res['reference_gap']:.1e} apart). It stays within 1 % of the reference from rtol "
            + ", ".join(f"{conv[m]:.0e} ({m})" for m in (*STIFF, EXPLICIT)) + ".")
    lines += ["", "## Where the time of a Rosenbrock step goes", ""]
    lines += _cost_lines(costs, "")
    if before:
        lines += _cost_lines(before["step_costs_ns"], "Baseline tree, same run: ")
    runs = [("", results)] + ([("before: ", before["results"])] if before else [])
    for tag, rs in runs:
        for res in rs:
            for m in (*STIFF, EXPLICIT):
                for r in res["rows"]:
                    if r["method"] != m or r["rtol"] not in (1e-8, 1e-9):
                        continue
                    lines.append(f"- {tag}v_st/{res['factor']} {m} rtol {r['rtol']:.0e}: "
                                 f"{r['cpu_s'] / r['n_steps'] * 1e9:.0f} ns per accepted step, "
                                 f"{r['n_steps']} steps, {r['n_rejected']} rejected, "
                                 f"{r['location_trials']} location re-steps, "
                                 f"{r['n_events']} events, error {r['error']:.1e}.")
    lines += ["", "## Local error of one step at a stuck point (RODAS4's order reduction)", ""]
    for res in results:
        for m, d in res["local_orders"].items():
            e = np.asarray(d["error"])
            orders = np.log2(e[:-1] / e[1:])
            lines.append(f"- v_st/{res['factor']} {m}: h {d['h'][0]:.0e} .. {d['h'][-1]:.1e}: "
                         "errors " + ", ".join(f"{x:.1e}" for x in e) + "; orders + 1 "
                         + ", ".join(f"{o:.1f}" for o in orders))
    return "\n".join(lines) + "\n"


def plot(data: dict, path: Path) -> None:
    """Work-precision curves (CPU s against the error at the checkpoints) of every method at
    each v_st, the baseline tree's stiff methods dashed, the target error dotted."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    results = data["results"]
    before = data.get("baseline", {}).get("results")
    fig, axs = plt.subplots(1, len(results), figsize=(4 * len(results), 3.6),
                            constrained_layout=True, squeeze=False)
    colors = {"rodas5p": "C0", "rodas4": "C1", EXPLICIT: "C2"}
    for k, (ax, res) in enumerate(zip(axs[0], results, strict=True)):
        runs = [(res["rows"], "-", "")] + ([(before[k]["rows"], "--", " before")] if before
                                             else [])
        for rows, style, tag in runs:
            for m in colors:
                mine = sorted((r for r in rows if r["method"] == m), key=lambda r: -r["rtol"])
                if mine:
                    ax.loglog([r["error"] for r in mine], [r["cpu_s"] for r in mine], style,
                              marker="o", ms=3, color=colors[m], label=f"{m}{tag}")
        ax.axvline(TARGET, color="k", lw=0.6, ls=":")
        t = {m: time_at(res["rows"], m)[0] for m in ("rodas5p", EXPLICIT)}
        ax.set_title(f"v_st/{res['factor']}: DOPRI5 / Rodas5P at {TARGET:g} = "
                     f"{t[EXPLICIT] / t['rodas5p']:.1f}x", fontsize=8)
        ax.set_xlabel("max error at the checkpoints")
        ax.set_ylabel("CPU s (best of 3)")
        ax.legend(fontsize=6)
    fig.suptitle(f"Fig. 10 window, all with event location ({data['date']})", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _baseline(src: Path, quick: bool) -> dict:
    """The stiff methods' rows and step costs measured with the pipsym of the tree ``src``
    (this script in a subprocess, ``PYTHONPATH=src``)."""
    out = Path(tempfile.mkdtemp()) / "stiff_baseline.json"
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--methods", ",".join(STIFF),
           "--json-out", str(out)] + (["--quick"] if quick else [])
    subprocess.run(cmd, env=env, check=True)
    return json.loads(out.read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--from-json", action="store_true",
                    help="only rewrite results/stiff.md from results/stiff.json")
    ap.add_argument("--methods", default=",".join((*STIFF, EXPLICIT)),
                    help="comma-separated methods to run (default: all)")
    ap.add_argument("--json-out", type=Path, default=None,
                    help="write the JSON here (and no report)")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="source tree of an earlier pipsym: its stiff methods' rows, same run")
    args = ap.parse_args(argv)
    if args.from_json:
        saved = json.loads((RESULTS / "stiff.json").read_text())
        (RESULTS / "stiff.md").write_text(report(saved["results"], saved["step_costs_ns"],
                                                 saved.get("baseline")))
        plot(saved, RESULTS / "stiff.png")
        return 0
    methods = tuple(args.methods.split(","))
    missing = [m for m in methods if m not in METHODS]
    if missing:
        print(f"{', '.join(missing)} not among the integrator's methods ({', '.join(METHODS)})")
        return 1
    kernel = load("pip_viv")
    T = 3.0 if args.quick else 10.0
    rtols = (1e-5, 1e-7, 1e-9) if args.quick else (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
    factors = (1, 100) if args.quick else FACTORS
    results = [bench_factor(kernel, f, T, rtols, 1 if args.quick else 3, methods)
               for f in factors]
    p, _, y0, t0 = _case(kernel, 1)
    costs = step_costs(kernel, p, y0, t0, 20_000 if args.quick else 200_000)
    data = {"date": _dt.datetime.now().isoformat(timespec="seconds"),
            "machine": machine_info(), "step_costs_ns": costs, "results": results}
    if args.json_out is not None:
        args.json_out.write_text(json.dumps(data, indent=2) + "\n")
        return 0
    if args.baseline is not None:
        data["baseline"] = _baseline(args.baseline, args.quick)
        data["baseline"]["source"] = str(args.baseline)
    md = report(results, costs, data.get("baseline"))
    print("\n" + md)
    if not args.quick:
        RESULTS.mkdir(exist_ok=True)
        (RESULTS / "stiff.json").write_text(json.dumps(data, indent=2) + "\n")
        (RESULTS / "stiff.md").write_text(md)
        plot(data, RESULTS / "stiff.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
