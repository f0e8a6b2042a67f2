"""Per-RK4-step cost of every layer of the user path, as ratios to the C anchor (issue 12).

Run from the repository root::

    python benchmarks/bench_speed.py            # 1e6 steps, median of 5 (about 1-2 min)
    python benchmarks/bench_speed.py --quick    # 2e5 steps, median of 3

For the Fig. 9 case (pip_viv, Ur = 6, mu0 = 0.2, 1.04 Omega_ld, dt = 2e-3) and Ur = 0
(pip_dry, mu0 = 0.02, dt = 1e-3), from the same initial condition and with the same step, the
rows are timed round-robin (a busy period of the shared machine hits all of them alike):

* C, gcc -O3: benchmarks/c_anchor.py, the generated equations printed as C, same RK4 loop;
* the same C with the rhs a called (``noinline``) function, as the numba kernel is a called
  function for every numba loop (benchmarks/bench_limit.py shows what the call boundary costs);
* the generated rhs in the bare numba RK4 loop (benchmarks/loops.py);
* ``integrate(method="rk4", outputs=False)`` and ``integrate(method="rk4")`` with defaults;
* ``simulate()`` with its defaults (decimated trajectory, observers, outputs);
* a sweep point (Fig. 9 only): a one-point continuation with the Fig. 8 sweep's run length,
  worker seconds over steps as the sweep records them.

Each is printed as ns per step and as the ratio to the C anchor measured in the same run, next
to the targets of issue 12 (bare loop <= 1.1x, simulate and a sweep point <= 1.3x, the sweep
point's observers <= 15 % over the bare loop). Results go to ``benchmarks/results/speed.json``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import machine_info, median_times  # noqa: E402
from runners import ROWS, sweep_point_ns  # noqa: E402

RESULTS = HERE / "results" / "speed.json"
TARGETS = {"bare": 1.1, "simulate": 1.3, "sweep_point": 1.3}


def c_called(case: str, steps: int):
    """The C anchor with the rhs a called (``noinline``) function."""
    from c_anchor import load_anchor
    from common import case_inputs

    variant, p, y0, dt = case_inputs(case)
    anchor = load_anchor(variant, inline=False)
    anchor.rk4(y0, p, 0.0, dt, 10)
    return lambda: anchor.rk4(y0, p, 0.0, dt, steps)


#: runners.ROWS with the called-rhs C row after the anchor.
SPEED_ROWS = {"c": ROWS["c"], "c_called": ("C, rhs a called function (noinline)", c_called),
              **{k: v for k, v in ROWS.items() if k != "c"}}


def measure_case(case: str, steps: int, repeats: int, sweep: bool) -> dict:
    """ns per step (median, min) of every row of one case, and the ratios to the C anchor."""
    jobs = {key: SPEED_ROWS[key][1](case, steps) for key in SPEED_ROWS}
    times = median_times(jobs, repeats)
    rows = {k: {"label": SPEED_ROWS[k][0], "ns_median": 1e9 * t["cpu"][0] / steps,
                "ns_min": 1e9 * t["cpu"][1] / steps, "wall_ns_median": 1e9 * t["wall"][0] / steps}
            for k, t in times.items()}
    if sweep:
        sweep_point_ns(case, periods=2.0)  # warm
        samples = [sweep_point_ns(case) for _ in range(max(3, repeats // 2))]
        cpu = [s["ns_cpu"] for s in samples]
        rows["sweep_point"] = {"label": "a sweep point (Fig. 8 run length)",
                               "ns_median": statistics.median(cpu), "ns_min": min(cpu),
                               "wall_ns_median": statistics.median(s["ns_elapsed"]
                                                                   for s in samples)}
    c = rows["c"]["ns_median"]
    for r in rows.values():
        r["ratio_to_c"] = r["ns_median"] / c
    return rows


def report(case: str, rows: dict) -> list[str]:
    lines = [f"\n== {case} (CPU ns per step: median, min; wall median)",
             f"{'per RK4 step':<44} {'ns (median)':>12} {'min':>8} {'wall':>8} {'x C':>6}"]
    for key, r in rows.items():
        target = f"  target <= {TARGETS[key]}" if key in TARGETS else ""
        ok = ("" if key not in TARGETS
              else ("  PASS" if r["ratio_to_c"] <= TARGETS[key] else "  FAIL"))
        lines.append(f"{r['label']:<44} {r['ns_median']:>12.0f} {r['ns_min']:>8.0f} "
                     f"{r['wall_ns_median']:>8.0f} "
                     f"{r['ratio_to_c']:>6.2f}{target}{ok}")
    if "sweep_point" in rows:
        over = rows["sweep_point"]["ns_median"] / rows["bare"]["ns_median"] - 1.0
        lines.append(f"sweep point over the bare loop: {100 * over:+.0f} %  (target <= +15 %)"
                     f"  {'PASS' if over <= 0.15 else 'FAIL'}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2e5 steps, median of 3")
    ap.add_argument("--steps", type=int, default=None, help="RK4 steps per timed run")
    ap.add_argument("--repeat", type=int, default=None, help="rounds (median reported)")
    args = ap.parse_args(argv)
    steps = args.steps or (200_000 if args.quick else 1_000_000)
    repeats = args.repeat or (3 if args.quick else 5)
    result = {"date": _dt.datetime.now().isoformat(timespec="seconds"),
              "machine": machine_info(), "steps": steps, "repeats": repeats, "cases": {}}
    for case in ("fig9", "dry"):
        rows = measure_case(case, steps, repeats, sweep=case == "fig9")
        result["cases"][case] = rows
        print("\n".join(report(case, rows)))
    if not args.quick:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(result, indent=2) + "\n")
        print(f"\nwritten {RESULTS.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
