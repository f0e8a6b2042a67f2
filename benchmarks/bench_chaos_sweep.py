"""The cost of the lambda_1 sweep reduction, and the exponents of Fig. 8's regions (issue 10).

Target: the lambda_1 reduction along the full Fig. 8 sweep costs at most 2.5 times the plain
sweep. "Plain" is the same sweep without ``RunConfig(chaos=...)``: the ``lyap8`` figure's sweep
(Ur = 6, mu0 = 0.2, continuation up and down, 30 riser periods of transient and 30 observed per
point, DOPRI5 rtol 1e-8 with located switches).

Sections (each writes its part of ``benchmarks/results/chaos_sweep.json`` and regenerates
``chaos_sweep.md``)::

    python benchmarks/bench_chaos_sweep.py store out/data/lyap8.zarr   # the full sweep
    python benchmarks/bench_chaos_sweep.py inrun                        # error control
    python benchmarks/bench_chaos_sweep.py subset --n-drive 11          # side by side
    python benchmarks/bench_chaos_sweep.py profile                      # where the time goes
    python benchmarks/bench_chaos_sweep.py points                       # C4's exponents

``store``
    The in-run split of a finished ``lyap8`` store (``pipsym figure lyap8``): every point
    stores its wall time ``elapsed`` and, measured in the same worker around the chaos
    reductions, ``chaos_seconds``; the plain sweep spends ``elapsed - chaos_seconds`` on the
    same point. Ratio = sum(elapsed) / sum(elapsed - chaos_seconds), overall and per region.
``inrun``
    The same split on a continuation over five drive speeds of regions II and III, for the
    half window with and without the tangent vector in DOPRI5's step-size control
    (``error_control``) and for the whole window.
``subset``
    Three sweeps over ``n_drive`` drive speeds of the same range, in this process, one after
    the other: plain, lambda_1 over half the window (the default ``lyapunov_window``) and over
    the whole window; CPU and wall time, and the two lambda_1 of every point against each other
    in units of their blocked standard errors (same trajectory: the chaos reductions do not
    change the carried state).
``profile``
    At one point per region: CPU time of the plain window and of the tangent run (k = 1) over
    it, their step and evaluation counts, renormalization every 1/4 and every 1 riser period,
    and the cost of one ``rhs`` and one ``jac`` call in a bare compiled loop.
``points``
    The exponents of regions I, II and III (claim C4): lambda_1 +- stderr from the variational
    equations over 1000 tau (133 riser periods) after 300 tau from the default state, with
    DOPRI5 at rtol 1e-8 and 1e-10, renormalized every quarter and every whole riser period,
    and with RK4 at an eighth of the default step (the convergence check), the two-trajectory
    estimate (DOPRI5 rtol 1e-10, d0 = 1e-6) and the 0-1 test K of x_r sampled every quarter
    riser period over the same window.

The machine may be shared: the load average is recorded with every section.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from pipsym import sweep as S
from pipsym.dynamics.lyapunov import lyapunov
from pipsym.dynamics.two_trajectory import two_trajectory
from pipsym.dynamics.zero_one import zero_one_test
from pipsym.integrate import integrate
from pipsym.integrate.tangent import tangent
from pipsym.kernels import load
from pipsym.pip import paper_groups
from pipsym.pip.paper.chaos_figures import lyap8_sweeps
from pipsym.plugins import family_of

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "chaos_sweep.json"
FIXED = {"Ur": 6.0, "mu0": 0.2}
REGIONS = (("I", 0.0, 1.925), ("II", 1.925, 3.675), ("III", 3.675, 99.0))
"""Fig. 8's regions over Omega_0 / Omega_ld (claim C4: I up to 1.9, II [1.95, 3.65], III)."""


def _machine() -> dict[str, Any]:
    return {"loadavg": [round(x, 2) for x in os.getloadavg()], "nproc": os.cpu_count(),
            "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}


def _timed(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[Any, float, float]:
    """fn(*args, **kwargs), its CPU and wall seconds."""
    w, c = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.process_time() - c, time.perf_counter() - w


def _region(drive: float) -> str:
    return next(name for name, lo, hi in REGIONS if lo <= drive < hi)


# ----------------------------------------------------------------------------------------------
# store: the in-run split of the full sweep
# ----------------------------------------------------------------------------------------------


def section_store(path: str) -> dict[str, Any]:
    """Cost ratio of the chaos reductions from a finished lyap8 store."""
    ds = S.open_sweep(path).load()
    drive = ds["drive"].values
    out: dict[str, Any] = {"store": str(path), "n_points": int(ds["elapsed"].size),
                           "n_failed": int(np.sum(ds["status"].values < 0))}
    el = ds["elapsed"].transpose("drive", ...).values.reshape(drive.size, -1)
    ch = ds["chaos_seconds"].transpose("drive", ...).values.reshape(drive.size, -1)
    rows = {"all": np.ones(drive.size, dtype=bool)}
    rows.update({name: (drive >= lo) & (drive < hi) for name, lo, hi in REGIONS})
    for name, m in rows.items():
        e, c = el[m].ravel(), ch[m].ravel()
        ok = np.isfinite(e) & np.isfinite(c)
        total, chaos = float(e[ok].sum()), float(c[ok].sum())
        out[name] = {"points": int(ok.sum()), "sweep_s": total, "chaos_s": chaos,
                     "plain_s": total - chaos, "ratio": total / (total - chaos)}
    lam = ds["lyapunov"].sel(exponent=1)
    out["lambda1_nan"] = int(np.sum(~np.isfinite(lam.values)))
    return out


# ----------------------------------------------------------------------------------------------
# subset: plain, half window, whole window, side by side
# ----------------------------------------------------------------------------------------------


def _subset_sweep(n_drive: int, window: float | None) -> S.Sweep:
    base = next(iter(lyap8_sweeps(False).values()))
    run = base.run
    chaos = None if window is None else {**run.chaos, "lyapunov_window": window}
    drives = np.round(np.linspace(0.05, 10.0, n_drive), 6)
    return S.continuation("pip_viv", "drive", drives, fixed=FIXED,
                          run=S.RunConfig(**{**run.to_dict(), "chaos": chaos}),
                          name=f"bench-chaos-{window}")


def section_subset(n_drive: int) -> dict[str, Any]:
    """The three sweeps in this process; times and the lambda_1 comparison."""
    S.run_sweep(_subset_sweep(2, None), n_workers=1, progress=False)  # compile / cache load
    res: dict[str, Any] = {"n_drive": n_drive, "n_points": 2 * n_drive}
    data = {}
    for label, w in (("plain", None), ("half", 0.5), ("whole", 1.0)):
        ds, cpu, wall = _timed(S.run_sweep, _subset_sweep(n_drive, w), n_workers=1,
                               progress=False)
        ds = ds.load()
        data[label] = ds
        res[label] = {"cpu_s": cpu, "wall_s": wall}
        if w is not None:
            el, ch = ds["elapsed"].values, ds["chaos_seconds"].values
            res[label]["in_run_ratio"] = float(el.sum() / (el.sum() - ch.sum()))
    for label in ("half", "whole"):
        res[label]["ratio_cpu"] = res[label]["cpu_s"] / res["plain"]["cpu_s"]
        res[label]["ratio_wall"] = res[label]["wall_s"] / res["plain"]["wall_s"]
    same = np.array_equal(data["half"]["y_final"].values, data["whole"]["y_final"].values)
    drive = xr.broadcast(data["half"]["drive"], data["half"]["status"])[0].values.ravel()
    lh = data["half"]["lyapunov"].sel(exponent=1).values.ravel()
    lw = data["whole"]["lyapunov"].sel(exponent=1).values.ravel()
    eh = data["half"]["lyapunov_stderr"].sel(exponent=1).values.ravel()
    ew = data["whole"]["lyapunov_stderr"].sel(exponent=1).values.ravel()
    z = (lh - lw) / np.sqrt(eh**2 + ew**2)
    ok = np.isfinite(z)
    positive_h = (lh - 2 * eh > 0)[ok]
    positive_w = (lw - 2 * ew > 0)[ok]
    res["compare"] = {
        "same_trajectory": bool(same), "points": int(ok.sum()),
        "median_abs_z": float(np.median(np.abs(z[ok]))),
        "max_abs_z": float(np.max(np.abs(z[ok]))),
        "median_stderr_ratio": float(np.nanmedian(eh / ew)),
        "chaotic_half": int(positive_h.sum()), "chaotic_whole": int(positive_w.sum()),
        "classified_alike": int(np.sum(positive_h == positive_w)),
        "drive": drive[ok].tolist(),
        "lambda_half": lh[ok].tolist(), "lambda_whole": lw[ok].tolist(),
        "stderr_half": eh[ok].tolist(), "stderr_whole": ew[ok].tolist(),
    }
    return res


# ----------------------------------------------------------------------------------------------
# inrun: the in-run split on a few points, with and without the tangent in the step control
# ----------------------------------------------------------------------------------------------

INRUN_DRIVES = (2.0, 2.5, 3.0, 5.0, 8.0)
INRUN_CASES = (("half window, tangent in the step control", {"error_control": True}),
               ("half window, state-only step control", {"error_control": False}),
               ("whole window, tangent in the step control",
                {"lyapunov_window": 1.0, "error_control": True}),
               ("whole window, state-only step control",
                {"lyapunov_window": 1.0, "error_control": False}))
"""Each case sets ``error_control`` itself (the ``lyap8`` figure's configuration, the base of
these runs, switches it off)."""


def section_inrun() -> dict[str, Any]:
    """One continuation up over INRUN_DRIVES per case; the first point (60-period transient)
    is left out of the ratio."""
    base = next(iter(lyap8_sweeps(False).values())).run
    out: dict[str, Any] = {"drives": list(INRUN_DRIVES)}
    for label, extra in INRUN_CASES:
        run = S.RunConfig(**{**base.to_dict(), "chaos": {**base.chaos, **extra}})
        s = S.continuation("pip_viv", "drive", INRUN_DRIVES, fixed=FIXED, directions=("up",),
                           run=run, name="bench-chaos-inrun")
        ds = S.run_sweep(s, n_workers=1, progress=False).squeeze()
        el, ch = ds["elapsed"].values[1:], ds["chaos_seconds"].values[1:]
        out[label] = {"ratio": float(el.sum() / (el.sum() - ch.sum())),
                      "per_point": (el / (el - ch)).tolist(),
                      "lambda1": ds["lyapunov"].values.ravel()[1:].tolist()}
    return out


# ----------------------------------------------------------------------------------------------
# profile: where the time of the reduction goes
# ----------------------------------------------------------------------------------------------


def _window_state(drive: float) -> tuple[Any, np.ndarray, np.ndarray, float]:
    """Kernel, parameters, a state after 30 riser periods from the default state, the unit."""
    k = load("pip_viv")
    p = paper_groups("pip_viv", **FIXED, drive=drive).to_array()
    unit = family_of(k).time_unit(k, {**FIXED, "drive": drive}, p)
    y = integrate(k, family_of(k).default_state(k, p), p, (0.0, 30 * unit), method="dopri5",
                  rtol=1e-8, atol=1e-10, max_samples=0, outputs=False).y_final
    return k, p, np.asarray(y), unit


def _call_costs() -> dict[str, float]:
    """ns per rhs, per jac and per jvp call (one tangent vector: the products of a k = 1 tangent
    run) of pip_viv in a bare compiled loop."""
    import numba

    k = load("pip_viv")
    m = k.module
    p = paper_groups("pip_viv", **FIXED, drive=3.0).to_array()
    y = np.asarray(family_of(k).default_state(k, p), dtype=float)

    @numba.njit
    def loop(f, y, p, out, n):  # pragma: no cover - compiled
        s = 0.0
        for _ in range(n):
            y[0] += 1e-12
            f(0.1, y, p, out)
            s += out.ravel()[3]
        return s

    @numba.njit
    def loop_jvp(f, y, p, Z, out, n):  # pragma: no cover - compiled
        s = 0.0
        for _ in range(n):
            y[0] += 1e-12
            s += f(0.1, y, p, Z, out) + out[3, 0]
        return s

    out = {}
    n = 500_000
    for name, f, buf in (("rhs", m.rhs, np.zeros(12)), ("jac", m.jac, np.zeros((12, 12)))):
        loop(f, y, p, buf, 10)
        _, cpu, _ = _timed(loop, f, y, p, buf, n)
        out[f"{name}_ns"] = cpu / n * 1e9
    Z, buf = np.ones((12, 1)), np.zeros((12, 1))
    loop_jvp(m.jvp, y, p, Z, buf, 10)
    _, cpu, _ = _timed(loop_jvp, m.jvp, y, p, Z, buf, n)
    out["jvp_ns"] = cpu / n * 1e9
    return out


def section_profile(drives: tuple[float, ...] = (1.04, 3.0, 6.0)) -> dict[str, Any]:
    """Plain window vs tangent run (k = 1) at one point per region."""
    res: dict[str, Any] = {"calls": _call_costs(), "points": []}
    for d in drives:
        k, p, y, unit = _window_state(d)
        span = (30 * unit, 60 * unit)
        plain, c_plain, _ = _timed(integrate, k, y, p, span, method="dopri5", rtol=1e-8,
                                   atol=1e-10, max_samples=0, outputs=False)
        row = {"drive": d, "region": _region(d), "plain_cpu_s": c_plain,
               "plain_steps": int(plain.n_steps)}
        for label, rn in (("tangent_renorm_quarter", 0.25), ("tangent_renorm_one", 1.0)):
            r, c, _ = _timed(tangent, k.module, y, p, span, method="dopri5", rtol=1e-8,
                             atol=1e-10, n_vectors=1, renorm_dt=rn * unit)
            row[label] = {"cpu_s": c, "steps": int(r.n_steps), "n_rhs": int(r.n_rhs),
                          "n_jac": int(r.n_jac), "n_events": int(r.n_events),
                          "ratio_to_plain": c / c_plain}
        t = row["tangent_renorm_quarter"]
        row["plain_ns_per_step"] = c_plain / plain.n_steps * 1e9
        row["tangent_ns_per_step"] = t["cpu_s"] / t["steps"] * 1e9
        row["jvp_share_of_tangent"] = t["n_jac"] * res["calls"]["jvp_ns"] * 1e-9 / t["cpu_s"]
        res["points"].append(row)
    return res


# ----------------------------------------------------------------------------------------------
# points: the exponents of regions I, II, III (claim C4) and the convergence check
# ----------------------------------------------------------------------------------------------

POINTS = ((1.04, "I"), (2.5, "II"), (5.0, "III"))
T_TRANSIENT, T_WINDOW = 300.0, 1000.0


def _estimates(drive: float) -> dict[str, Any]:
    k = load("pip_viv")
    p = paper_groups("pip_viv", **FIXED, drive=drive).to_array()
    unit = family_of(k).time_unit(k, {**FIXED, "drive": drive}, p)
    y = integrate(k, family_of(k).default_state(k, p), p, (0.0, T_TRANSIENT), method="dopri5",
                  rtol=1e-10, atol=1e-12, max_samples=0, outputs=False).y_final
    t1 = T_TRANSIENT + T_WINDOW
    rn = 0.25 * unit
    dt0 = family_of(k).default_dt(k, p)
    row: dict[str, Any] = {"drive": drive, "unit_tau": unit, "default_dt": dt0}
    settings = (("dopri5 rtol 1e-8", {"method": "dopri5", "rtol": 1e-8, "atol": 1e-10}),
                ("dopri5 rtol 1e-10", {"method": "dopri5", "rtol": 1e-10, "atol": 1e-12}),
                ("dopri5 rtol 1e-8, renorm 1 period",
                 {"method": "dopri5", "rtol": 1e-8, "atol": 1e-10, "renorm_dt": unit}),
                ("rk4 dt/8", {"method": "rk4", "dt": dt0 / 8}))
    for label, kw in settings:
        kw = {"renorm_dt": rn, **kw}
        try:
            r, c, _ = _timed(lyapunov, k, p, y, t0=T_TRANSIENT, t_end=t1, n_exponents=1, **kw)
        except (RuntimeError, ValueError) as err:  # RK4: the tangent overflows in the stick band
            row[label] = {"lambda1": math.nan, "stderr": math.nan, "independent": False,
                          "cpu_s": math.nan, "error": f"{type(err).__name__}: {err}"}
            continue
        row[label] = {"lambda1": r.lambda1, "stderr": float(r.stderr[0]),
                      "independent": bool(r.independent[0]), "cpu_s": c}
    tt, c, _ = _timed(two_trajectory, k, p, y, t0=T_TRANSIENT, t_end=t1, renorm_dt=rn,
                      d0=1e-6, rtol=1e-10, atol=1e-12)
    row["two-trajectory dopri5 rtol 1e-10"] = {"lambda1": tt.lambda1, "stderr": tt.stderr,
                                               "independent": bool(tt.independent), "cpu_s": c}
    obs = integrate(k, y, p, (T_TRANSIENT, t1), method="dopri5", rtol=1e-8, atol=1e-10,
                    dt_out=0.25 * unit, t_transient=T_TRANSIENT, outputs=False)
    x = obs.y[:, k.state_names.index("x_r")]
    row["zero_one_K"] = float(zero_one_test(x).K) if x.size >= 100 else float("nan")
    row["zero_one_samples"] = int(x.size)
    return row


def section_points() -> dict[str, Any]:
    """C4's exponents at one point per region."""
    return {"t_transient": T_TRANSIENT, "t_window": T_WINDOW,
            "points": [{"region": reg, **_estimates(d)} for d, reg in POINTS]}


# ----------------------------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------------------------


def _head(title: str, text: str, columns: list[str]) -> list[str]:
    """A results section's title, its paragraph and the header of its table."""
    return [f"## {title}", "", text, "", "| " + " | ".join(columns) + " |",
            "|" + "---|" * len(columns)]


def _md_store(st: dict[str, Any]) -> list[str]:
    lines = _head("The full Fig. 8 sweep (`lyap8`), in-run split",
                  f"{st['n_points']} points ({st['n_failed']} failed, lambda_1 missing at "
                  f"{st['lambda1_nan']}), load {st['machine']['loadavg']} at the end, "
                  f"{st['machine']['date']}. Per point, `chaos_seconds` is timed around the "
                  "chaos reductions in the worker; the plain sweep is the rest of `elapsed`.",
                  ["points", "n", "sweep [s]", "of which chaos [s]", "plain [s]", "ratio"])
    for name in ("all", "I", "II", "III"):
        r = st[name]
        lines.append(f"| {name} | {r['points']} | {r['sweep_s']:.1f} | {r['chaos_s']:.1f} | "
                     f"{r['plain_s']:.1f} | **{r['ratio']:.2f}x** |")
    return lines


def _md_subset(sb: dict[str, Any]) -> list[str]:
    c = sb["compare"]
    lines = _head("Side by side: plain, lambda_1 over half and over the whole window",
                  f"{sb['n_points']} points ({sb['n_drive']} drive speeds in [0.05, 10], up "
                  "and down), one process, the three sweeps one after the other; load "
                  f"{sb['machine']['loadavg']}, {sb['machine']['date']}.",
                  ["sweep", "CPU [s]", "wall [s]", "ratio (CPU)", "ratio (wall)",
                   "in-run ratio"])
    lines.append(f"| plain | {sb['plain']['cpu_s']:.1f} | {sb['plain']['wall_s']:.1f} | 1 | 1 "
                 "| |")
    for label, text in (("half", "lambda_1 over half the window (default)"),
                        ("whole", "lambda_1 over the whole window")):
        r = sb[label]
        lines.append(f"| {text} | {r['cpu_s']:.1f} | {r['wall_s']:.1f} | "
                     f"**{r['ratio_cpu']:.2f}x** | {r['ratio_wall']:.2f}x | "
                     f"{r['in_run_ratio']:.2f}x |")
    return lines + [
        "", f"Same trajectory in both chaos sweeps: {c['same_trajectory']}. Over {c['points']} "
        f"points the two lambda_1 differ by a median of {c['median_abs_z']:.2f} (max "
        f"{c['max_abs_z']:.2f}) combined standard errors; the half-window error bar is "
        f"{c['median_stderr_ratio']:.2f} times the whole-window one (median); lambda_1 > 2 "
        f"stderr at {c['chaotic_half']} (half) and {c['chaotic_whole']} (whole) points, the "
        f"same verdict at {c['classified_alike']} of {c['points']}."]


def _md_inrun(r: dict[str, Any]) -> list[str]:
    lines = _head("In-run split on a few points, with the tangent in the step control or not",
                  f"Continuation up over drives {r['drives']} (the first point left out); load "
                  f"{r['machine']['loadavg']}, {r['machine']['date']}.",
                  ["lambda_1 reduction", "ratio to the plain sweep", "per point",
                   "lambda_1 per point"])
    for label, _ in INRUN_CASES:
        c = r[label]
        lines.append(f"| {label} | **{c['ratio']:.2f}x** | "
                     f"{', '.join(f'{v:.2f}' for v in c['per_point'])} | "
                     f"{', '.join(f'{v:.4f}' for v in c['lambda1'])} |")
    return lines


def _md_profile(pr: dict[str, Any]) -> list[str]:
    c = pr["calls"]
    lines = _head("Where the time of the reduction goes",
                  f"One rhs call {c['rhs_ns']:.0f} ns, one jac call {c['jac_ns']:.0f} ns, one "
                  f"jvp call with one tangent vector {c.get('jvp_ns', math.nan):.0f} ns (what "
                  "the tangent run calls per stage) in a bare compiled loop; load "
                  f"{pr['machine']['loadavg']}. Per point: the window (30 riser periods) after "
                  "30 periods from the default state, DOPRI5 rtol 1e-8.",
                  ["drive", "region", "plain CPU [s]", "steps", "ns/step", "tangent CPU [s]",
                   "steps", "jvp/step", "ns/step", "tangent / plain", "jvp share",
                   "renorm 1 period: tangent / plain"])
    for r in pr["points"]:
        t, t1 = r["tangent_renorm_quarter"], r["tangent_renorm_one"]
        lines.append(
            f"| {r['drive']} | {r['region']} | {r['plain_cpu_s']:.3f} | {r['plain_steps']} | "
            f"{r['plain_ns_per_step']:.0f} | {t['cpu_s']:.3f} | {t['steps']} | "
            f"{t['n_jac'] / t['steps']:.1f} | {r['tangent_ns_per_step']:.0f} | "
            f"{t['ratio_to_plain']:.2f} | {r.get('jvp_share_of_tangent', math.nan):.0%} | "
            f"{t1['ratio_to_plain']:.2f} |")
    return lines


def _md_points(po: dict[str, Any]) -> list[str]:
    keys = [k for k in po["points"][0] if isinstance(po["points"][0][k], dict)]
    lines = _head("The exponents of regions I, II and III (claim C4)",
                  f"lambda_1 per unit tau over {po['t_window']:g} tau after "
                  f"{po['t_transient']:g} tau from the default state (renormalized every quarter"
                  " riser period unless said), +- blocked standard error; load "
                  f"{po['machine']['loadavg']}.", ["region", "drive", *keys, "0-1 K"])
    for r in po["points"]:
        cells = [f"{r[k]['lambda1']:+.4f} +- {r[k]['stderr']:.4f}" for k in keys]
        lines.append(f"| {r['region']} | {r['drive']} | " + " | ".join(cells) +
                     f" | {r['zero_one_K']:.3f} |")
    return lines + ["", "CPU seconds: " + "; ".join(
        f"{r['region']}: " + ", ".join(f"{k} {r[k]['cpu_s']:.1f}" for k in keys)
        for r in po["points"])]


def _markdown(res: dict[str, Any]) -> str:
    lines = ["# The cost of the lambda_1 sweep reduction; the exponents of Fig. 8's regions", "",
             "Generated by `python benchmarks/bench_chaos_sweep.py SECTION` (sections below; "
             "the machine is shared by several jobs: the load average is given with each).", ""]
    for key, fn in (("store", _md_store), ("inrun", _md_inrun), ("subset", _md_subset),
                    ("profile", _md_profile), ("points", _md_points)):
        if res.get(key):
            lines += [*fn(res[key]), ""]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("section", choices=("store", "inrun", "subset", "profile", "points"))
    ap.add_argument("path", nargs="?", help="the lyap8 store (section store)")
    ap.add_argument("--n-drive", type=int, default=11)
    args = ap.parse_args()
    res = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    if args.section == "store":
        if not args.path:
            ap.error("section store needs the path of a lyap8 store")
        out = section_store(args.path)
    elif args.section == "inrun":
        out = section_inrun()
    elif args.section == "subset":
        out = section_subset(args.n_drive)
    elif args.section == "profile":
        out = section_profile()
    else:
        out = section_points()
    out["machine"] = _machine()
    res[args.section] = out
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(res, indent=1, default=float))
    md = _markdown(res)
    RESULTS.with_suffix(".md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
