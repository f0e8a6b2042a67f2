"""The stiff method on stick-slip (issue 12, item 4): Rodas4 against DOPRI5, both with events.

Run from the repository root::

    python benchmarks/bench_stiff.py            # windows of 10 tau (a few minutes)
    python benchmarks/bench_stiff.py --quick    # windows of 3 tau, fewer tolerances

The Fig. 10 case (pip_viv, Ur = 6, mu0 = 0.2, Omega_0 = 3.64 Omega_ld, backward whirl in
rubbing contact) at Table 2's critical stick velocity v_st and at v_st / 10 and v_st / 100. In
the stick zone |v_r| <= v_st the regularized friction is a damper of rate ``mu0 f_n / v_st``
on the slip velocity: the smaller v_st, the stiffer the stick phase, and an explicit method is
held to a step proportional to v_st there whatever the tolerance.

For each v_st: a run from the default state onto the attractor (Rodas4, rtol 1e-8), then a
window compared at 51 checkpoints with two tight references (Rodas4 and DOPRI5, both rtol
1e-11 with event location; their gap is printed and bounds what the errors mean). Each method
runs at rtol 1e-4 .. 1e-10 (atol = rtol / 1000), best CPU time of 3. Also measured: the
fraction of the window spent stuck (in contact with |v_r| <= v_st), from 4000 samples of the
kernel's outputs, and the tolerance from which it stays within 1 % (relative) of the
references' value. Target (issue 12): Rodas4 >= 5x faster than DOPRI5+events at error 1e-6
where the stick phase dominates. Results go to ``benchmarks/results/stiff.json`` and ``.md``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import sys
import time
from pathlib import Path

import numpy as np

from pipsym.integrate import METHODS, integrate
from pipsym.kernels import load

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import machine_info, paper_groups  # noqa: E402

RESULTS = HERE / "results"
STIFF = "rodas4"
FACTORS = (1, 10, 100)
CHECKPOINTS = 50
SAMPLES = 4000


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


def bench_factor(kernel, factor: int, T: float, rtols, repeats: int) -> dict:
    g = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=3.64)
    p = np.asarray(g.to_array(), dtype=float).copy()
    i_vst = kernel.param_names.index("v_st")
    p[i_vst] /= factor
    v_st = float(p[i_vst])
    y_start = np.zeros(kernel.n_states)
    y_start[kernel.state_names.index("x_d")] = 0.01
    pre = integrate(kernel, y_start, p, (0.0, 300.0), method=STIFF, rtol=1e-8, atol=1e-11,
                    events=True, outputs=False, max_steps=50_000_000)
    y0, t0 = np.asarray(pre.y_final), float(pre.t_final)
    refs = {m: _run(kernel, y0, p, t0, T, m, 1e-11, SAMPLES, repeats=1)
            for m in (STIFF, "dopri5")}
    ref = _checkpoints(refs[STIFF][0], SAMPLES)
    gap = float(np.abs(ref - _checkpoints(refs["dopri5"][0], SAMPLES)).max())
    stuck_ref = stuck_fraction(kernel, refs[STIFF][0], v_st)
    rows = []
    for method in (STIFF, "dopri5"):
        for rtol in rtols:
            raw, cpu = _run(kernel, y0, p, t0, T, method, rtol, SAMPLES, repeats)
            ok = raw.status >= 0
            err = float(np.abs(_checkpoints(raw, SAMPLES) - ref).max()) if ok else float("nan")
            rows.append({"method": method, "rtol": rtol, "error": err, "cpu_s": cpu,
                         "n_rhs": int(raw.n_rhs), "n_steps": int(raw.n_steps),
                         "stuck": stuck_fraction(kernel, raw, v_st) if ok else float("nan")})
            r = rows[-1]
            print(f"  v_st/{factor:<4d} {method:7s} rtol {rtol:.0e}  err {err:9.2e}  "
                  f"{cpu:8.4f} s  rhs {r['n_rhs']:8d}  stuck {r['stuck']:.4f}", flush=True)
    return {"factor": factor, "v_st": v_st, "window": [t0, t0 + T], "reference_gap": gap,
            "stuck_reference": stuck_ref,
            "stuck_reference_dopri5": stuck_fraction(kernel, refs["dopri5"][0], v_st),
            "rows": rows}


def _time_at(rows, method, target):
    ok = [r["cpu_s"] for r in rows if r["method"] == method and r["error"] <= target]
    return min(ok) if ok else float("nan")


def _stuck_converged(rows, method, ref, rel=0.01):
    """The loosest rtol from which every tighter run's stuck fraction is within ``rel``."""
    mine = sorted((r for r in rows if r["method"] == method), key=lambda r: -r["rtol"])
    for k, r in enumerate(mine):
        if all(abs(x["stuck"] - ref) <= rel * max(ref, 1e-12) for x in mine[k:]):
            return r["rtol"]
    return float("nan")


def report(results: list[dict], target: float = 1e-6) -> str:
    lines = ["# Rodas4 vs DOPRI5 on stick-slip (Fig. 10 case, issue 12 item 4)", "",
             "| v_st | method | rtol | error | CPU [s] | rhs evals | steps | stuck fraction |",
             "|---|---|---|---|---|---|---|---|"]
    for res in results:
        for r in res["rows"]:
            lines.append(f"| v_st/{res['factor']} | {r['method']} | {r['rtol']:.0e} | "
                         f"{r['error']:.2e} | {r['cpu_s']:.4f} | {r['n_rhs']} | "
                         f"{r['n_steps']} | {r['stuck']:.4f} |")
    lines.append("")
    for res in results:
        t_rb, t_dp = (_time_at(res["rows"], m, target) for m in (STIFF, "dopri5"))
        ratio = t_dp / t_rb
        conv = {m: _stuck_converged(res["rows"], m, res["stuck_reference"])
                for m in (STIFF, "dopri5")}
        verdict = ("PASS" if ratio >= 5 else "FAIL") if np.isfinite(ratio) else "n/a"
        lines.append(
            f"- v_st/{res['factor']} (v_st = {res['v_st']:.3g}): stuck fraction "
            f"{res['stuck_reference']:.4f} (DOPRI5 reference {res['stuck_reference_dopri5']:.4f}"
            f", references {res['reference_gap']:.1e} apart). At error <= {target:g}: "
            f"{STIFF} {t_rb:.4f} s, DOPRI5+events {t_dp:.4f} s: {ratio:.1f}x (target >= 5x "
            f"where the stick phase dominates: {verdict}). The stuck fraction stays within 1 % "
            f"of the reference from rtol {conv[STIFF]:.0e} ({STIFF}) and "
            f"{conv['dopri5']:.0e} (DOPRI5).")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if STIFF not in METHODS:
        print(f"{STIFF} is not among the integrator's methods ({', '.join(METHODS)})")
        return 1
    kernel = load("pip_viv")
    T = 3.0 if args.quick else 10.0
    rtols = (1e-4, 1e-6, 1e-8) if args.quick else (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
    results = [bench_factor(kernel, f, T, rtols, 1 if args.quick else 3) for f in FACTORS]
    md = report(results)
    print("\n" + md)
    if not args.quick:
        RESULTS.mkdir(exist_ok=True)
        (RESULTS / "stiff.json").write_text(json.dumps(
            {"date": _dt.datetime.now().isoformat(timespec="seconds"),
             "machine": machine_info(), "results": results}, indent=2) + "\n")
        (RESULTS / "stiff.md").write_text(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
