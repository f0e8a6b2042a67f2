"""Where the time of the user path goes, layer by layer, side by side in one run (issue 12, item 2).

Run from the repository root::

    python benchmarks/bench_userpath.py            # 1e6 steps, median of 5 (about 3 minutes)
    python benchmarks/bench_userpath.py --quick    # 2e5 steps, median of 3

Each row adds one layer of the user path on top of the previous one, on the same case (the
Fig. 9 case and Ur = 0 of ``bench_speed.py``), with the same RK4 step from the same initial
condition, timed round-robin (CPU time; a busy period of the shared machine hits every row
alike):

* ``c``: the C anchor (gcc -O3, benchmarks/c_anchor.py);
* ``bare``: the generated rhs in the bare numba RK4 loop (benchmarks/loops.py);
* ``driver``: ``integrate(method="rk4")`` with the observation window starting at t_end (no
  observer runs): the driver's step loop alone (the generic stage loop, step bookkeeping);
* ``state_stats``: + running extrema and means of the states (``outputs=False,
  max_samples=0``);
* ``outputs_separate``: + the outputs observed, evaluated by the kernel's ``outputs`` at every
  step end (a view of the kernel without ``rhs_outputs``);
* ``outputs_fused``: the same with the outputs from the fused ``rhs_outputs`` at the step's last
  stage (the default when the kernel has it);
* ``sweep_observers``: what a sweep point observes (outputs, a ``dt_out`` grid of at most 4096
  samples, section Poincare samples);
* ``every_step_samples``: ``integrate(method="rk4", outputs=False)`` with its default of a
  sample at every step (1e6 rows of 1 + n values, written to fresh memory).

Then the first-touch cost of fresh memory on this machine (CPU ns per 4 KiB page of a new
buffer of the size of the every-step samples, in this process and in a fresh one), which is
what the last row pays. Results: ``benchmarks/results/userpath.json``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib
import json
import os
import subprocess
import sys
import time
import types
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import case_inputs, machine_info, median_times  # noqa: E402
from runners import bare_numba, c_anchor  # noqa: E402

RESULTS = HERE / "results" / "userpath.json"

LABELS = {
    "c": "C, gcc -O3 (anchor)",
    "bare": "generated rhs, bare numba RK4 loop",
    "driver": "integrate: driver loop, no observer",
    "state_stats": "+ state extrema and means",
    "outputs_separate": "+ outputs observed, separate outputs() call",
    "outputs_fused": "+ outputs observed, fused rhs_outputs",
    "sweep_observers": "sweep-point observers (grid, section, outputs)",
    "every_step_samples": "integrate defaults, outputs off (a sample every step)",
}


def _without_fused(module: types.ModuleType) -> types.SimpleNamespace:
    """A view of a kernel module without its fused rhs_outputs."""
    attrs = {k: getattr(module, k) for k in dir(module) if not k.startswith("__")}
    attrs.pop("HAS_RHS_OUTPUTS", None)
    attrs.pop("rhs_outputs", None)
    return types.SimpleNamespace(**attrs)


def _job(kernel, p, y0, dt: float, steps: int, **kw):
    from pipsym.integrate import integrate

    t_end = steps * dt
    warm = dict(kw)
    if "t_transient" in warm:
        warm["t_transient"] = 9.5 * dt
    integrate(kernel, y0, p, (0.0, 10 * dt), method="rk4", dt=dt, **warm)
    return lambda: integrate(kernel, y0, p, (0.0, t_end), method="rk4", dt=dt, **kw)


def build_jobs(case: str, steps: int) -> dict:
    """The timed rows of one case (module docstring), warmed up."""
    variant, p, y0, dt = case_inputs(case)
    module = importlib.import_module(f"pipsym.generated.{variant}")
    section = ("section", module.STATE_NAMES.index("dy_r" if "dy_r" in module.STATE_NAMES
                                                   else "dy_d"), 1)
    return {
        "c": c_anchor(case, steps),
        "bare": bare_numba(case, steps),
        "driver": _job(module, p, y0, dt, steps, outputs=False, max_samples=0,
                       t_transient=(steps - 0.5) * dt),
        "state_stats": _job(module, p, y0, dt, steps, outputs=False, max_samples=0),
        "outputs_separate": _job(_without_fused(module), p, y0, dt, steps, max_samples=0),
        "outputs_fused": _job(module, p, y0, dt, steps, max_samples=0),
        "sweep_observers": _job(module, p, y0, dt, steps, dt_out=0.1, max_samples=4096,
                                poincare=section),
        "every_step_samples": _job(module, p, y0, dt, steps, outputs=False),
    }


_TOUCH = """
import time, numpy as np
c = time.process_time(); a = np.empty({words}); a[:] = 1.0; first = time.process_time() - c
del a
c = time.process_time(); a = np.empty({words}); a[:] = 1.0; again = time.process_time() - c
print(first, again)
"""


def first_touch(n_rows: int, width: int) -> dict:
    """CPU ns per 4 KiB page to allocate and fill a fresh buffer of n_rows x width doubles: the
    first such buffer of a fresh process, and a second one after freeing the first."""
    words = n_rows * width
    out = subprocess.run([sys.executable, "-c", _TOUCH.format(words=words)], check=True,
                         capture_output=True, text=True).stdout.split()
    pages = 8 * words / 4096
    first, again = (float(x) for x in out)
    return {"bytes": 8 * words, "first_ns_per_page": 1e9 * first / pages,
            "again_ns_per_page": 1e9 * again / pages,
            "first_ns_per_row": 1e9 * first / n_rows, "again_ns_per_row": 1e9 * again / n_rows}


def measure(case: str, steps: int, repeats: int) -> dict:
    times = median_times(build_jobs(case, steps), repeats)
    rows = {k: {"label": LABELS[k], "ns_median": 1e9 * t["cpu"][0] / steps,
                "ns_min": 1e9 * t["cpu"][1] / steps} for k, t in times.items()}
    c, bare = rows["c"]["ns_median"], rows["bare"]["ns_median"]
    for r in rows.values():
        r["ratio_to_c"] = r["ns_median"] / c
        r["over_bare_pct"] = 100.0 * (r["ns_median"] / bare - 1.0)
    return rows


#: The row each layer is measured against ("layer adds").
PARENT = {"driver": "bare", "state_stats": "driver", "outputs_separate": "state_stats",
          "outputs_fused": "state_stats", "sweep_observers": "outputs_fused",
          "every_step_samples": "state_stats"}


def report(case: str, rows: dict) -> list[str]:
    lines = [f"\n== {case}: CPU ns per RK4 step (median; min), ratio to C, over the bare loop, "
             "what the layer adds to the row it builds on",
             f"{'layer':<52} {'ns':>6} {'min':>6} {'x C':>6} {'vs bare':>8} {'adds':>6}"]
    for key, r in rows.items():
        add = f"{r['ns_median'] - rows[PARENT[key]]['ns_median']:+.0f}" if key in PARENT else ""
        lines.append(f"{r['label']:<52} {r['ns_median']:>6.0f} {r['ns_min']:>6.0f} "
                     f"{r['ratio_to_c']:>6.2f} {r['over_bare_pct']:>+7.0f}% {add:>6}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2e5 steps, median of 3")
    args = ap.parse_args(argv)
    steps = 200_000 if args.quick else 1_000_000
    repeats = 3 if args.quick else 5
    result = {"date": _dt.datetime.now().isoformat(timespec="seconds"),
              "machine": machine_info(), "steps": steps, "repeats": repeats, "cases": {}}
    for case in ("fig9", "dry"):
        t0 = time.perf_counter()
        rows = measure(case, steps, repeats)
        result["cases"][case] = rows
        print("\n".join(report(case, rows)), f"\n({time.perf_counter() - t0:.0f} s)")
    n = len(importlib.import_module("pipsym.generated.pip_viv").STATE_NAMES)
    result["first_touch"] = first_touch(steps, 1 + n)
    ft = result["first_touch"]
    print(f"\nfresh memory ({ft['bytes'] / 1e6:.0f} MB, the every-step samples): first buffer of "
          f"a process {ft['first_ns_per_page']:.0f} ns per 4 KiB page "
          f"({ft['first_ns_per_row']:.0f} ns per sample row), a second one "
          f"{ft['again_ns_per_page']:.0f} ns per page ({ft['again_ns_per_row']:.0f} ns per row)")
    result["machine"]["loadavg_at_end"] = [round(x, 2) for x in os.getloadavg()]
    if not args.quick:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(result, indent=2) + "\n")
        print(f"written {RESULTS.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
