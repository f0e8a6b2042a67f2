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
* ``bare_fc``: the same loop compiled with the rhs as a first-class function value (how the
  driver calls the kernel: one compiled driver for every kernel, an indirect call);
* ``trial_loop``: a loop of ``methods.trial`` steps (the generic stage loop over the packed
  tableau, rhs first-class) and the two copies of a step (y, FSAL k1): the stage arithmetic of
  the driver without its bookkeeping;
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
  sample at every step (1e6 rows of 1 + n values, written to fresh memory);
* ``sweep_point`` (Fig. 9 only): a one-point sweep with the Fig. 8 run length, CPU time of the
  whole in-memory sweep call per step (runners.sweep_point_ns: parameters, the run, the
  reductions and spectra, the dataset).

Then the first-touch cost of fresh memory on this machine (CPU ns per 4 KiB page of a new
buffer of the size of the every-step samples, in this process and in a fresh one), which is
what the last row pays. Results: ``benchmarks/results/userpath.json`` and ``userpath.md``.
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
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from types import ModuleType, SimpleNamespace  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402
from common import case_inputs, machine_info, median_times  # noqa: E402
from loops import rk4_loop  # noqa: E402
from numba import types  # noqa: E402
from runners import bare_numba, c_anchor, sweep_point_ns  # noqa: E402

from pipsym.integrate.methods import METHODS, trial  # noqa: E402
from pipsym.integrate.signatures import JAC_FN, KERNEL_FN  # noqa: E402

RESULTS = HERE / "results" / "userpath.json"

LABELS = {
    "c": "C, gcc -O3 (anchor)",
    "bare": "generated rhs, bare numba RK4 loop",
    "bare_fc": "same loop, rhs as a first-class function",
    "trial_loop": "loop of methods.trial steps (generic stages)",
    "driver": "integrate: driver loop, no observer",
    "state_stats": "+ state extrema and means",
    "outputs_separate": "+ outputs observed, separate outputs() call",
    "outputs_fused": "+ outputs observed, fused rhs_outputs",
    "sweep_observers": "sweep-point observers (grid, section, outputs)",
    "every_step_samples": "integrate defaults, outputs off (a sample every step)",
    "sweep_point": "a sweep point (Fig. 8 run length, reductions)",
}

_F8, _A1, _A2 = types.float64, types.float64[::1], types.float64[:, ::1]


#: loops.rk4_loop compiled with ``rhs`` a first-class function value (as the driver calls it).
_rk4_first_class = numba.njit(_A1(KERNEL_FN, _F8, _A1, _A1, _F8, types.int64),
                              error_model="numpy")(rk4_loop.py_func)


@numba.njit(types.void(KERNEL_FN, JAC_FN, _A2, _F8, _A1, _A1, _F8, types.int64, _A1),
            error_model="numpy")
def _trial_steps(rhs, jac, T, t0, y0, p, dt, n, out):  # pragma: no cover - compiled
    """``n`` steps of methods.trial with the FSAL and state copies of the driver."""
    m = y0.size
    s = T.shape[1] - 1
    K = np.zeros((s + 1, m))
    y = np.empty(m)
    y[:] = y0
    ynew, yerr, Wk = np.empty(m), np.empty(m), np.zeros((2 * m + 6, m))
    Y = np.zeros((s, m))  # the stage states
    rhs(t0, y, p, K[0])
    for i in range(n):
        trial(rhs, jac, T, t0 + i * dt, y, dt, p, K, Y, ynew, yerr, Wk)
        for j in range(m):
            y[j] = ynew[j]
            K[0, j] = K[s, j]
    out[:] = y


def _without_fused(module: ModuleType) -> SimpleNamespace:
    """A view of a kernel module without its fused rhs_outputs."""
    attrs = {k: getattr(module, k) for k in dir(module) if not k.startswith("__")}
    attrs.pop("HAS_RHS_OUTPUTS", None)
    attrs.pop("rhs_outputs", None)
    return SimpleNamespace(**attrs)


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
    from pipsym.integrate.validate import no_jac

    out = np.empty_like(y0)
    T = METHODS["rk4"].packed()
    jac = getattr(module, "jac", no_jac)
    _rk4_first_class(module.rhs, 0.0, y0, p, dt, 10)
    _trial_steps(module.rhs, jac, T, 0.0, y0, p, dt, 10, out)
    return {
        "c": c_anchor(case, steps),
        "bare": bare_numba(case, steps),
        "bare_fc": lambda: _rk4_first_class(module.rhs, 0.0, y0, p, dt, steps),
        "trial_loop": lambda: _trial_steps(module.rhs, jac, T, 0.0, y0, p, dt, steps, out),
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
    if case == "fig9":
        sweep_point_ns(case, periods=2.0)  # warm
        cpu = sorted(sweep_point_ns(case)["ns_cpu"] for _ in range(max(3, repeats // 2)))
        rows["sweep_point"] = {"label": LABELS["sweep_point"], "ns_median": cpu[len(cpu) // 2],
                               "ns_min": cpu[0]}
    c, bare = rows["c"]["ns_median"], rows["bare"]["ns_median"]
    for r in rows.values():
        r["ratio_to_c"] = r["ns_median"] / c
        r["over_bare_pct"] = 100.0 * (r["ns_median"] / bare - 1.0)
    return rows


#: The row each layer is measured against ("layer adds").
PARENT = {"bare_fc": "bare", "trial_loop": "bare_fc", "driver": "trial_loop",
          "state_stats": "driver", "outputs_separate": "state_stats",
          "outputs_fused": "state_stats", "sweep_observers": "outputs_fused",
          "every_step_samples": "state_stats", "sweep_point": "sweep_observers"}


def report(case: str, rows: dict) -> list[str]:
    lines = [f"\n== {case}: CPU ns per RK4 step (median; min), ratio to C, over the bare loop, "
             "what the layer adds to the row it builds on",
             f"{'layer':<52} {'ns':>6} {'min':>6} {'x C':>6} {'vs bare':>8} {'adds':>6}"]
    for key, r in rows.items():
        add = f"{r['ns_median'] - rows[PARENT[key]]['ns_median']:+.0f}" if key in PARENT else ""
        lines.append(f"{r['label']:<52} {r['ns_median']:>6.0f} {r['ns_min']:>6.0f} "
                     f"{r['ratio_to_c']:>6.2f} {r['over_bare_pct']:>+7.0f}% {add:>6}")
    return lines


def markdown(result: dict) -> str:
    """The tables of a run (benchmarks/results/userpath.md)."""
    cases = list(result["cases"])
    m = result["machine"]
    out = ["# The user path, layer by layer (benchmarks/bench_userpath.py)", "",
           f"CPU ns per RK4 step, median of {result['repeats']} rounds of {result['steps']:.0e} "
           f"steps, rows timed round-robin; {result['date']}, load average "
           f"{m['loadavg_at_start'][0]} at the start, {m['loadavg_at_end'][0]} at the end "
           f"({m['nproc']} cores shared). In brackets: ratio to the C anchor of the same run; "
           "then what the layer adds to the row it builds on.", "",
           "| layer | " + " | ".join(cases) + " |", "|---|" + "---|" * len(cases)]
    first = result["cases"][cases[0]]
    for key, row in first.items():
        cells = []
        for case in cases:
            r = result["cases"][case].get(key)
            if r is None:
                cells.append("-")
                continue
            add = (f", {r['ns_median'] - result['cases'][case][PARENT[key]]['ns_median']:+.0f}"
                   if key in PARENT else "")
            cells.append(f"{r['ns_median']:.0f} ({r['ratio_to_c']:.2f}{add})")
        out.append(f"| {row['label']} | " + " | ".join(cells) + " |")
    ft = result["first_touch"]
    out += ["", f"Fresh memory ({ft['bytes'] / 1e6:.0f} MB, the size of the every-step samples): "
            f"{ft['first_ns_per_page']:.0f} ns per 4 KiB page for the first buffer of a "
            f"process ({ft['first_ns_per_row']:.0f} ns per sample row), "
            f"{ft['again_ns_per_page']:.0f} ns per page for a second one "
            f"({ft['again_ns_per_row']:.0f} ns per row).", ""]
    return "\n".join(out)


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
        RESULTS.with_suffix(".md").write_text(markdown(result))
        print(f"written {RESULTS.relative_to(HERE.parent)} and userpath.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
