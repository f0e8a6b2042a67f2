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

Methods: RK4 at several dt (no event location: the paper's method), DOPRI5 and DOP853 at
several tolerances with and without event location, ``scipy.integrate.solve_ivp`` RK45, DOP853
and LSODA on the numba-compiled rhs, and the compiled peers (benchmarks/peers.py).

Methods are compared at *equal achieved error* (not equal tolerance): the CPU time of each
family at error = 1e-6 is interpolated log-log between its two runs that bracket 1e-6.

``--overhead`` adds where our time goes in these millisecond runs (the full ``integrate()``
call vs the compiled driver alone, steps, rejected steps, rhs calls in event location) and what
the missing event location costs numbalsoda (its rhs calls near the switches, from a counting
rhs); written to ``results/work_precision_overhead.{md,json}``.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import pipsym
from pipsym.integrate import METHODS, integrate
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


#: Our adaptive methods (label, method), each with and without event location.
OURS = (("DOPRI5", "dopri5"), ("DOP853", "dop853"))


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
        for label, method in OURS:
            for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
                for ev in (True, False):
                    add(f"{label} events={'on' if ev else 'off'}", f"rtol={rtol:.0e}",
                        _ours(kernel, y0, p, t0, T, ck, method=method, rtol=rtol,
                              atol=rtol * 1e-3, events=ev, max_steps=20_000_000))
        for method in ("RK45", "DOP853", "LSODA"):
            for rtol in ((1e-4, 1e-6) if quick else (1e-4, 1e-6, 1e-8)):
                add(f"solve_ivp {method}", f"rtol={rtol:.0e}",
                    _scipy(kernel, y0, p, t0, T, ck, method, rtol))
        _peer_rows(add, variant, y0, p, t0, T, ck, quick)
        results[name] = {"window": [t0, t0 + T], "reference_gap": ref_gap, "rows": rows}
    return results


def _time_at(rows, method_prefix, target):
    """CPU time of a method family at *equal achieved error* ``target``, and the best error the
    family reached (its row).

    The cheapest run reaching error <= target and the most expensive cheaper run that misses
    it bracket the target; log CPU is interpolated linearly in log error between them (the
    cheapest run's time if none is cheaper; NaN if no run reaches the target)."""
    fam = [r for r in rows if r["method"].startswith(method_prefix) and np.isfinite(r["error"])]
    best = min(fam, key=lambda r: r["error"]) if fam else None
    ok = [r for r in fam if r["error"] <= target]
    if not ok:
        return float("nan"), best
    a = min(ok, key=lambda r: r["cpu_s"])
    miss = [r for r in fam if r["error"] > target and r["cpu_s"] < a["cpu_s"]]
    if not miss:
        return a["cpu_s"], best
    b = max(miss, key=lambda r: r["cpu_s"])
    if a["error"] <= 0.0:
        return a["cpu_s"], best
    w = (np.log(target) - np.log(b["error"])) / (np.log(a["error"]) - np.log(b["error"]))
    return float(np.exp(np.log(b["cpu_s"]) + w * (np.log(a["cpu_s"]) - np.log(b["cpu_s"])))), best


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
        t_rk, b_rk = _time_at(rows, "RK4", target)
        t_sp, b_sp = _time_at(rows, "solve_ivp", target)
        peers = {m: _time_at(rows, m, target) for m in _peer_families(rows)}
        line = (f"CPU time at equal achieved error {target:g} (log-log interpolated): RK4 "
                f"{_fmt_at(t_rk, b_rk)}, fastest solve_ivp {_fmt_at(t_sp, b_sp)}.")
        line += "".join(f" {m}: {_fmt_at(*tb)}." for m, tb in peers.items())
        reached = {m: tb[0] for m, tb in peers.items() if np.isfinite(tb[0])}
        fastest = min(reached, key=reached.get) if reached else None
        if fastest:
            line += f" Fastest compiled peer: {fastest}, {reached[fastest]:.4f} s."
        for label, _method in OURS:
            t_on, b_on = _time_at(rows, f"{label} events=on", target)
            t_off, b_off = _time_at(rows, f"{label} events=off", target)
            line += (f" {label}+events {_fmt_at(t_on, b_on)} (without event location "
                     f"{_fmt_at(t_off, b_off)})")
            if np.isfinite(t_on) and fastest:
                ratio = reached[fastest] / t_on
                line += (f": {ratio:.2f}x the fastest compiled peer's speed (target >= 3x: "
                         f"{'PASS' if ratio >= 3 else 'FAIL'})")
            elif np.isfinite(t_on) and peers:
                line += ": no compiled peer reaches this error (PASS)"
            if np.isfinite(t_on) and np.isfinite(t_sp):
                line += f", {t_sp / t_on:.0f}x over solve_ivp"
            if np.isfinite(t_on) and np.isfinite(t_rk):
                line += f", {t_rk / t_on:.1f}x over RK4"
            line += "."
        lines += ["", line, ""]
    return "\n".join(lines)


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, len(results), figsize=(5 * len(results), 4.2),
                            constrained_layout=True)
    styles = {"RK4": "o-", "DOPRI5 events=on": "s-", "DOPRI5 events=off": "s--",
              "DOP853 events=on": "D-", "DOP853 events=off": "D--",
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


# ----------------------------------------------------------------------------------------------
# --overhead: where the time goes, and what the peers' missing event location costs them
# ----------------------------------------------------------------------------------------------

_LOG = 400_000  # rhs call times logged by the counting numbalsoda rhs


@functools.cache
def _counting_rhs(variant: str) -> tuple[int, int]:
    """A numbalsoda cfunc of the generated rhs that counts its calls in data[m] and logs their
    times in data[m + 1:] (numbalsoda passes ``data`` by pointer): (address, m)."""
    import numba
    from numbalsoda import lsoda_sig

    module = importlib.import_module(f"pipsym.generated.{variant}")
    rhs, n, m = module.rhs, int(module.N_STATES), int(module.N_PARAMS)

    @numba.cfunc(lsoda_sig)
    def f(t, u_, du_, p_):
        rhs(t, numba.carray(u_, (n,)), numba.carray(p_, (m,)), numba.carray(du_, (n,)))
        d = numba.carray(p_, (m + 1 + _LOG,))
        k = int(d[m])
        d[m] = k + 1
        if k < _LOG:
            d[m + 1 + k] = t

    return f.address, m


def _numbalsoda_counted(variant, y0, p, times, method, rtol):
    """numbalsoda with the counting rhs: (states at ``times`` or None, rhs call times)."""
    import numbalsoda

    address, m = _counting_rhs(variant)
    data = np.zeros(m + 1 + _LOG)
    data[:m] = p
    usol, ok = getattr(numbalsoda, method)(address, np.ascontiguousarray(y0, dtype=float),
                                           times, data=data, rtol=rtol, atol=rtol * 1e-3,
                                           mxstep=10_000_000)
    k = int(data[m])
    return (usol if ok else None), data[m + 1:m + 1 + min(k, _LOG)], k


def _driver_split(call):
    """Best-of-REPEATS CPU seconds of ``call()`` (one integrate()) and of the compiled driver
    inside it, timed by wrapping ``pipsym.integrate.api.driver``."""
    import pipsym.integrate.api as api

    real = api.driver
    inner: list[float] = []

    def timed(locate):
        d = real(locate)

        def run(*args):
            c0 = time.process_time()
            d(*args)
            inner.append(time.process_time() - c0)
        return run

    api.driver = timed
    try:
        full = drv = float("inf")
        out = None
        for _ in range(REPEATS + 2):
            inner.clear()
            c0 = time.process_time()
            out = call()
            full = min(full, time.process_time() - c0)
            drv = min(drv, sum(inner))
    finally:
        api.driver = real
    return out, full, drv


def _jump_at_switches(t_ck, err_ck, switches) -> float:
    """Median over the switches of err(after) / err(before) at the checkpoints around it."""
    ratios = []
    for ts in switches:
        k = np.searchsorted(t_ck, ts)
        if 1 <= k < len(t_ck) and err_ck[k - 1] > 0:
            ratios.append(err_ck[k] / err_ck[k - 1])
    return float(np.median(ratios)) if ratios else float("nan")


def overhead(quick: bool) -> dict:
    """Per case: our runs near error 1e-6 (full call vs compiled driver, counters) and
    numbalsoda's (rhs calls, those within 0.01 of a switch, error growth across switches)."""
    ck = 500  # checkpoints every 0.02: the error before and after each switch
    out: dict = {}
    for name, (variant, g, y0, t0, T) in cases(quick).items():
        kernel = load(variant)
        p = g.to_array()
        times = t0 + np.linspace(0.0, T, ck + 1)
        ref = integrate(kernel, y0, p, (t0, t0 + T), method="dopri5", rtol=1e-13, atol=1e-15,
                        dt_out=T / ck, outputs=False, max_steps=50_000_000)
        sw = np.asarray(ref.event_t)
        rows = []
        for label, method in OURS:
            for rtol in (1e-6, 1e-7, 1e-8):
                for ev in (True, False):
                    r, full, drv = _driver_split(functools.partial(
                        integrate, kernel, y0, p, (t0, t0 + T), dt_out=T / ck, outputs=False,
                        method=method, rtol=rtol, atol=rtol * 1e-3, events=ev))
                    e_ck = np.abs(r.y[: ck + 1] - ref.y[: ck + 1]).max(axis=1)
                    stages = METHODS[method].stages
                    rows.append({
                        "method": f"{label} events={'on' if ev else 'off'}", "rtol": rtol,
                        "error": float(e_ck.max()), "cpu_full_s": full, "cpu_driver_s": drv,
                        "steps": r.n_steps, "rejected": r.n_rejected, "rhs": r.n_rhs,
                        "located": r.n_located,
                        "rhs_outside_steps": r.n_rhs - stages * (r.n_steps + r.n_rejected),
                        "jump_at_switch": _jump_at_switches(times, e_ck, sw)})
        if not peers_available()["numbalsoda"]:
            for method in NUMBALSODA_METHODS:
                for rtol in (1e-6, 1e-7, 1e-8, 1e-9):
                    ys, tl, k = _numbalsoda_counted(variant, y0, p, times, method, rtol)
                    if ys is None:
                        continue
                    e_ck = np.abs(ys - ref.y[: ck + 1]).max(axis=1)
                    near = (np.abs(tl[:, None] - sw[None, :]).min(axis=1) < 0.01
                            if sw.size else np.zeros(tl.size, bool))
                    rows.append({
                        "method": f"numbalsoda {method}", "rtol": rtol,
                        "error": float(e_ck.max()), "rhs": k,
                        "rhs_near_switch": int(near.sum()),
                        "near_switch_time_fraction": float(min(1.0, 0.02 * sw.size / T)),
                        "jump_at_switch": _jump_at_switches(times, e_ck, sw)})
        out[name] = {"switches": int(sw.size), "rows": rows}
        print(f"  overhead {name}: {len(rows)} rows, {sw.size} switches", flush=True)
    return out


def overhead_table(ov: dict) -> str:
    lines = ["# Where the time goes in the short work-precision runs", "",
             "CPU seconds, best of 5, in one run. `full` = one `integrate()` call; `driver` = "
             "the compiled driver alone inside it (the rest is Python: validation, planning, "
             "allocation, results). `rhs outside steps` = rhs calls beyond stages x (accepted "
             "+ rejected) steps: event location, nudges, dense output. `jump` = median over "
             "the switches of error(after) / error(before) at checkpoints 0.02 apart. "
             "numbalsoda: rhs calls counted by a counting rhs; `near` = those within 0.01 of "
             "a switch (the fraction of the window that close to a switch in brackets).", ""]
    for name, r in ov.items():
        lines += [f"## {name} ({r['switches']} switches)", "",
                  "| method | rtol | error | full [s] | driver [s] | Python [s] | steps | "
                  "rejected | rhs | rhs outside steps / near switch | located | jump |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for x in r["rows"]:
            if "cpu_full_s" in x:
                lines.append(
                    f"| {x['method']} | {x['rtol']:.0e} | {x['error']:.2e} | "
                    f"{x['cpu_full_s']:.4f} | {x['cpu_driver_s']:.4f} | "
                    f"{x['cpu_full_s'] - x['cpu_driver_s']:.4f} | {x['steps']} | "
                    f"{x['rejected']} | {x['rhs']} | {x['rhs_outside_steps']} | "
                    f"{x['located']} | {x['jump_at_switch']:.2f} |")
            else:
                lines.append(
                    f"| {x['method']} | {x['rtol']:.0e} | {x['error']:.2e} | | | | | | "
                    f"{x['rhs']} | {x['rhs_near_switch']} "
                    f"({100 * x['near_switch_time_fraction']:.0f} % of the window) | | "
                    f"{x['jump_at_switch']:.2f} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--statistics", action="store_true",
                    help="also compare long-run statistics between integrator settings")
    ap.add_argument("--overhead", action="store_true",
                    help="also measure where the time goes (results/work_precision_overhead)")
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
    if args.overhead:
        ov = overhead(args.quick)
        (out / "work_precision_overhead.json").write_text(json.dumps(ov, indent=2))
        (out / "work_precision_overhead.md").write_text(overhead_table(ov))
        print(overhead_table(ov))
    md = report(results)
    (out / "work_precision.md").write_text(md)
    plot(results, out / "work_precision.png")
    print(md)


if __name__ == "__main__":
    main()
