"""Work-precision of the integrators on contact dynamics (issue 6).

Run: ``python benchmarks/bench_work_precision.py [--quick]``. Writes
``benchmarks/results/work_precision.png``, ``work_precision.md`` and ``work_precision.json``.

For three cases -- Fig. 9 (following whirling, Ur = 6, mu0 = 0.2, 1.04 Omega_ld), Fig. 10
(backward whirl, 3.64 Omega_ld) and the Ur = 0 continuous-contact backward whirl (pip_dry,
mu0 = 0.02, 3 Omega_ld) -- each run starts from a state on the attractor (after a transient) and
is compared with a tight reference at checkpoints over a short window in which nearby
trajectories stay close (the model is chaotic in places; the window is checked by comparing two
references: the project's DOPRI5 with event location at rtol 1e-12 and SciPy's DOP853 at rtol
1e-12 on the compiled rhs). Error = max over checkpoints and states of |y - y_ref|.

Methods: RK4 at several dt (no event location: the paper's method), DOPRI5 at several
tolerances with and without event location, and ``scipy.integrate.solve_ivp`` RK45, DOP853 and
LSODA on the numba-compiled rhs.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import pipsym
from pipsym.integrate import integrate
from pipsym.kernels import load

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import paper_groups, pip_function  # noqa: E402
from peers import (  # noqa: E402
    JITCODE_METHODS,
    NUMBALSODA_METHODS,
    jitcode_run,
    numbalsoda_run,
    peers_available,
)

whirl_state = pip_function("whirl_state")
max_stable_rk4_step = pip_function("max_stable_rk4_step")


def _rolling_start(g) -> np.ndarray:
    return whirl_state("pip_dry", g, "backward")


def cases(quick: bool) -> dict:
    """name -> (variant, groups, y0 on the attractor, t0, window)."""
    out = {}
    for name, drive in (("fig9", 1.04), ("fig10", 3.64)):
        g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=drive)
        pre = pipsym.simulate("pip_viv", g, t_end=200 if quick else 400, dt=5e-4, dt_out=None,
                              max_samples=0)
        out[name] = ("pip_viv", g, pre.raw.y_final, pre.raw.t_final, 5.0 if quick else 10.0)
    g = paper_groups("pip_dry", Ur=0, mu0=0.02, drive=3.0)
    pre = pipsym.simulate("pip_dry", g, t_end=100, dt=2e-4, dt_out=None, max_samples=0,
                          y0=_rolling_start(g))
    out["ur0_backward"] = ("pip_dry", g, pre.raw.y_final, pre.raw.t_final, 5.0 if quick else 10.0)
    return out


REPEATS = 3  # wall time = the best of REPEATS runs (the machine is shared)


def _timed(fn, repeats):
    """``fn()`` ``repeats`` times: its last result and the best (wall, CPU) seconds. On the
    shared machine the CPU time of this process is the robust measure (the runs are
    single-threaded); the tables report it, with the wall time alongside."""
    wall = cpu = float("inf")
    out = None
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        cpu = min(cpu, time.process_time() - c0)
        wall = min(wall, time.perf_counter() - w0)
    return out, (wall, cpu)


def _ours(kernel, y0, p, t0, T, ck, **kw):
    raw, clock = _timed(lambda: integrate(kernel, y0, p, (t0, t0 + T), dt_out=T / ck,
                                          outputs=False, **kw), REPEATS)
    if raw.status < 0:
        return None, clock, raw.n_rhs
    return raw.y[: ck + 1], clock, raw.n_rhs


def _scipy(kernel, y0, p, t0, T, ck, method, rtol):
    rhs = kernel.rhs
    out = np.empty(y0.size)

    def f(t, y):
        rhs(t, y, p, out)
        return out.copy()

    t_eval = t0 + np.linspace(0, T, ck + 1)
    sol, clock = _timed(lambda: solve_ivp(f, (t0, t0 + T), y0, method=method, rtol=rtol,
                                          atol=rtol * 1e-3, t_eval=t_eval),
                        REPEATS if rtol > 1e-11 else 1)
    if not sol.success:
        return None, clock, sol.nfev
    return sol.y.T, clock, sol.nfev


def _peer(run_fn, variant, y0, p, t0, T, ck, method, rtol):
    """A compiled peer (benchmarks/peers.py): best times of REPEATS runs; no rhs count."""
    ys, clock = _timed(lambda: run_fn(variant, y0, p, t0, T, ck, method, rtol),
                       REPEATS if rtol > 1e-11 else 1)
    return ys, clock, -1


def _peer_rows(add, variant, y0, p, t0, T, ck, quick):
    """JiTCODE and numbalsoda at the tolerances of DOPRI5 (no event location: they have none)."""
    avail = peers_available()
    rtols = (1e-4, 1e-6, 1e-8) if quick else (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
    for peer, methods, run_fn in (("JiTCODE", JITCODE_METHODS, jitcode_run),
                                  ("numbalsoda", NUMBALSODA_METHODS, numbalsoda_run)):
        if avail[peer.lower()]:
            print(f"  {peer} not available: {avail[peer.lower()]}")
            continue
        run_fn(variant, y0, p, t0, 0.1, 2, methods[0], 1e-6)  # compile / load, not timed
        for method in methods:
            for rtol in rtols:
                add(f"{peer} {method}", f"rtol={rtol:.0e}",
                    _peer(run_fn, variant, y0, p, t0, T, ck, method, rtol))


def run(quick: bool) -> dict:
    ck = 50
    results: dict = {}
    for name, (variant, g, y0, t0, T) in cases(quick).items():
        kernel = load(variant)
        p = g.to_array()
        dt_max = max_stable_rk4_step(g)
        _ours(kernel, y0, p, t0, 0.1, 5, method="dopri5")  # compile
        ref, _, _ = _ours(kernel, y0, p, t0, T, ck, method="dopri5", rtol=1e-13, atol=1e-15,
                          max_steps=50_000_000)
        ref2, _, _ = _scipy(kernel, y0, p, t0, T, ck, "DOP853", 1e-12)
        ref_gap = float(np.abs(ref - ref2).max()) if ref2 is not None else float("nan")
        rows = []

        def add(method, setting, res, ref=ref, rows=rows, name=name):
            y, (wall, cpu), nfev = res
            err = float(np.abs(y - ref).max()) if y is not None else float("nan")
            rows.append({"method": method, "setting": setting, "error": err, "cpu_s": cpu,
                         "wall_s": wall, "nfev": int(nfev)})
            print(f"  {name:13s} {method:22s} {setting:>10s}  err {err:9.2e}  "
                  f"{cpu:8.4f} s CPU  {wall:8.4f} s wall  nfev {nfev}", flush=True)

        for f in (0.8, 0.4, 0.2, 0.1, 0.05, 0.025) + (() if quick else (0.0125,)):
            dt = f * dt_max
            add("RK4", f"dt={dt:.2e}", _ours(kernel, y0, p, t0, T, ck, method="rk4", dt=dt))
        for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
            for ev in (True, False):
                add(f"DOPRI5 events={'on' if ev else 'off'}", f"rtol={rtol:.0e}",
                    _ours(kernel, y0, p, t0, T, ck, method="dopri5", rtol=rtol,
                          atol=rtol * 1e-3, events=ev, max_steps=20_000_000))
        for method in ("RK45", "DOP853", "LSODA"):
            for rtol in ((1e-4, 1e-6) if quick else (1e-4, 1e-6, 1e-8)):
                add(f"solve_ivp {method}", f"rtol={rtol:.0e}",
                    _scipy(kernel, y0, p, t0, T, ck, method, rtol))
        _peer_rows(add, variant, y0, p, t0, T, ck, quick)
        results[name] = {"window": [t0, t0 + T], "reference_gap": ref_gap, "rows": rows}
    return results


def _time_at(rows, method_prefix, target):
    """Least wall time among runs of a method family reaching error <= target, and the best
    error that family reached (with its wall time)."""
    fam = [r for r in rows if r["method"].startswith(method_prefix) and np.isfinite(r["error"])]
    ok = [r["cpu_s"] for r in fam if r["error"] <= target]
    best = min(fam, key=lambda r: r["error"]) if fam else None
    return (min(ok) if ok else float("nan")), best


def _peer_families(rows) -> list[str]:
    """The compiled peers' method families present in ``rows`` (e.g. "JiTCODE dopri5")."""
    seen = []
    for r in rows:
        if r["method"].startswith(("JiTCODE", "numbalsoda")) and r["method"] not in seen:
            seen.append(r["method"])
    return seen


def _fmt_at(t, best) -> str:
    if np.isfinite(t):
        return f"{t:.4f} s"
    if best is None:
        return "no run"
    return f"not reached (best {best['error']:.1e} in {best['cpu_s']:.3f} s)"


def report(results: dict, target: float = 1e-6) -> str:
    lines = ["# Work-precision (issue 6)", "",
             f"Machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}. "
             f"Error = max abs state error at 51 checkpoints over the window.", ""]
    for name, r in results.items():
        rows = r["rows"]
        lines += [f"## {name} (window tau in [{r['window'][0]:.1f}, {r['window'][1]:.1f}], "
                  f"reference gap DOPRI5 vs DOP853 = {r['reference_gap']:.1e})", "",
                  "| method | setting | error | CPU [s] | wall [s] | rhs evals |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {x['method']} | {x['setting']} | {x['error']:.2e} | "
                  f"{x.get('cpu_s', x['wall_s']):.4f} | {x['wall_s']:.4f} | {x['nfev']} |"
                  for x in rows]
        t_ad, b_ad = _time_at(rows, "DOPRI5 events=on", target)
        t_rk, b_rk = _time_at(rows, "RK4", target)
        t_sp, b_sp = _time_at(rows, "solve_ivp", target)
        t_off, b_off = _time_at(rows, "DOPRI5 events=off", target)
        peers = {m: _time_at(rows, m, target) for m in _peer_families(rows)}
        line = (f"At error <= {target:g}: DOPRI5+events {_fmt_at(t_ad, b_ad)}, DOPRI5 without "
                f"event location {_fmt_at(t_off, b_off)}, RK4 "
                f"{_fmt_at(t_rk, b_rk)}, fastest solve_ivp {_fmt_at(t_sp, b_sp)}.")
        line += "".join(f" {m}: {_fmt_at(*tb)}." for m, tb in peers.items())
        reached = {m: tb[0] for m, tb in peers.items() if np.isfinite(tb[0])}
        if np.isfinite(t_ad) and reached:
            fastest = min(reached, key=reached.get)
            ratio = reached[fastest] / t_ad
            line += (f" Fastest compiled peer: {fastest}, {reached[fastest]:.4f} s; DOPRI5+events "
                     f"is {ratio:.1f}x faster (target >= 3x: {'PASS' if ratio >= 3 else 'FAIL'}).")
        elif np.isfinite(t_ad) and peers:
            line += " No compiled peer reaches this error: DOPRI5+events wins outright (PASS)."
        if np.isfinite(t_ad):
            ref_sp = t_sp if np.isfinite(t_sp) else (b_sp["cpu_s"] if b_sp else np.nan)
            ref_rk = t_rk if np.isfinite(t_rk) else (b_rk["cpu_s"] if b_rk else np.nan)
            bound = "" if np.isfinite(t_sp) else "more than "
            vs_rk = (f"{ref_rk / t_ad:.1f}x over RK4" if np.isfinite(t_rk)
                     else "RK4 does not reach it at the steps tried")
            line += (f" Speed-up of DOPRI5+events: {bound}{ref_sp / t_ad:.0f}x over solve_ivp "
                     f"(target >= 10x); {vs_rk} (target > 1x).")
        lines += ["", line, ""]
    return "\n".join(lines)


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, len(results), figsize=(5 * len(results), 4.2),
                            constrained_layout=True)
    styles = {"RK4": "o-", "DOPRI5 events=on": "s-", "DOPRI5 events=off": "s--",
              "solve_ivp RK45": "^:", "solve_ivp DOP853": "v:", "solve_ivp LSODA": "d:",
              "JiTCODE dopri5": "x-.", "JiTCODE dop853": "+-.", "JiTCODE lsoda": "1-.",
              "numbalsoda lsoda": "*--", "numbalsoda dop853": "p--"}
    for ax, (name, r) in zip(np.atleast_1d(axs), results.items(), strict=True):
        for m, st in styles.items():
            rows = [x for x in r["rows"] if x["method"] == m and np.isfinite(x["error"])]
            if rows:
                ax.loglog([x.get("cpu_s", x["wall_s"]) for x in rows],
                          [max(x["error"], 1e-16) for x in rows],
                          st, label=m, ms=4)
        ax.axhline(1e-6, color="0.5", lw=0.8)
        ax.set_title(name)
        ax.set_xlabel("CPU time [s] (best of 3)")
        ax.set_ylabel("max abs error over window")
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


def statistics(quick: bool) -> dict:
    """Long-run statistics (beyond the window where trajectories can be compared pointwise):
    mean whirl speed / Omega_0, CF and IL amplitudes and contact fraction over
    tau in [t_end/2, t_end], for each integrator setting, with its wall time."""
    t_end = 400.0 if quick else 1000.0
    settings = [("RK4 dt=0.3 dt_max", dict(method="rk4", f=0.3)),
                ("RK4 dt=0.1 dt_max", dict(method="rk4", f=0.1)),
                ("DOPRI5+events rtol=1e-6", dict(method="dopri5", rtol=1e-6, atol=1e-9)),
                ("DOPRI5+events rtol=1e-8", dict(method="dopri5", rtol=1e-8, atol=1e-11))]
    out: dict = {}
    specs = {"fig9": ("pip_viv", dict(Ur=6, mu0=0.2, drive=1.04), None),
             "fig10": ("pip_viv", dict(Ur=6, mu0=0.2, drive=3.64), None),
             "ur0_backward": ("pip_dry", dict(Ur=0, mu0=0.02, drive=3.0), "rolling")}
    for name, (variant, kw, start) in specs.items():
        g = paper_groups(variant, **kw)
        y0 = _rolling_start(g) if start else None
        rows = []
        for label, st in settings:
            st = dict(st)
            f = st.pop("f", None)
            if f is not None:
                st["dt"] = f * max_stable_rk4_step(g)
            pipsym.simulate(variant, g, t_end=1.0, y0=y0, **st)  # compile
            t0 = time.perf_counter()
            r = pipsym.simulate(variant, g, t_end=t_end, t_transient=t_end / 2, y0=y0,
                                dt_out=None, max_samples=0, **st)
            wall = time.perf_counter() - t0
            rows.append({"setting": label, "wall_s": wall,
                         "mean_whirl_over_drive": r.mean_whirl_speed / g.Omega_0,
                         "cf_amplitude": r.cf_amplitude, "il_amplitude": r.il_amplitude,
                         "contact_fraction": r.contact_fraction})
            print(f"  {name:13s} {label:26s} {wall:7.3f} s  chi'/W0 "
                  f"{rows[-1]['mean_whirl_over_drive']:8.4f}  CF {r.cf_amplitude:.4f}  "
                  f"IL {r.il_amplitude:.4f}  contact {r.contact_fraction:.4f}", flush=True)
        out[name] = rows
    return out


def statistics_table(stats: dict) -> str:
    lines = ["# Long-run statistics by integrator setting", "",
             "| case | setting | wall [s] | mean chi'/Omega_0 | CF amp | IL amp | contact |",
             "|---|---|---|---|---|---|---|"]
    for name, rows in stats.items():
        lines += [f"| {name} | {r['setting']} | {r['wall_s']:.3f} | "
                  f"{r['mean_whirl_over_drive']:.4f} | {r['cf_amplitude']:.4f} | "
                  f"{r['il_amplitude']:.4f} | {r['contact_fraction']:.4f} |" for r in rows]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--statistics", action="store_true",
                    help="also compare long-run statistics between integrator settings")
    ap.add_argument("--report-only", action="store_true",
                    help="redraw the table and plot from results/work_precision.json")
    args = ap.parse_args()
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    ap_stats = args.statistics
    if args.report_only:
        results = json.loads((out / "work_precision.json").read_text())
    else:
        results = run(args.quick)
        (out / "work_precision.json").write_text(json.dumps(results, indent=2))
    if ap_stats:
        stats = statistics(args.quick)
        (out / "work_precision_statistics.json").write_text(json.dumps(stats, indent=2))
        (out / "work_precision_statistics.md").write_text(statistics_table(stats))
        print(statistics_table(stats))
    md = report(results)
    (out / "work_precision.md").write_text(md)
    plot(results, out / "work_precision.png")
    print(md)


if __name__ == "__main__":
    main()
