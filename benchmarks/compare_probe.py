"""One measurement of one revision of pipsym, for ``bench_compare.py`` (prints JSON).

``bench_compare.py`` runs this script in a fresh process once per revision and round, with
``PYTHONPATH`` selecting the revision. It uses only pipsym's public API (through
``runners.py``), so the same probe measures the base revision and the working tree:

* ``--mode steps``: CPU ns per RK4 step on the Fig. 9 case (pip_viv, dt = 2e-3) of the bare
  kernel loop (a control: the kernel is the same in both revisions), ``integrate(method="rk4")``
  with outputs off and with defaults, and ``simulate()`` with defaults; then the throughput of
  a reduced Fig. 8 sweep run in this process (points per CPU second and per wall second);
  then the wall time of a call too short to matter (``integrate`` DOPRI5 and RK4 over 1e-3 of
  the Fig. 9 case, ``pipsym.lyapunov`` of Lorenz over 2 time units);
* ``--mode first``: import pipsym and run a short default simulation (time to first result;
  the caller times the whole process).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
if os.environ.get("PIPSYM_PROBE_ISOLATE"):
    # The base revision is imported through PYTHONPATH. setuptools' editable finder (the working
    # tree's install) would still resolve subpackages the base lacks (pipsym.pip, ...) into the
    # working tree: drop it, so a missing module is missing.
    sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in repr(f).lower()]

from common import CASES, case_inputs, median_times, paper_groups  # noqa: E402

STEP_ROWS = ("bare", "integrate_off", "integrate", "simulate")


def where() -> dict:
    """Where pipsym, its kernels and its derive package were imported from."""
    import pipsym.generated

    import pipsym

    return {"pipsym": str(Path(pipsym.__file__).resolve().parent),
            "generated": str(Path(pipsym.generated.__file__).resolve().parent)}


def measure_steps(steps: int, repeats: int) -> dict:
    from runners import build_row

    jobs = {key: build_row(key, "fig9", steps) for key in STEP_ROWS}
    return {k: 1e9 * v["cpu"][0] / steps for k, v in median_times(jobs, repeats).items()}


def measure_sweep(n_drive: int, periods: float) -> dict:
    import numpy as np
    from runners import _continuation, run_sweep_in_memory

    drives = np.round(np.linspace(0.05, 10.0, n_drive), 6)
    sweep = _continuation("pip_viv", drives, {"Ur": 6.0, "mu0": 0.2}, periods)
    run_sweep_in_memory(_continuation("pip_viv", drives[:2], {"Ur": 6.0, "mu0": 0.2}, 1.0))
    w0, c0 = time.perf_counter(), time.process_time()
    ds = run_sweep_in_memory(sweep)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    points = int(ds["done"].sum())
    steps = int(ds["clock"].sel(clock_field="n_steps").sum())
    return {"points": points, "points_per_cpu_s": points / cpu, "points_per_wall_s": points / wall,
            "ns_per_step_cpu": 1e9 * cpu / steps}


def measure_calls(repeats: int = 300) -> dict:
    """Wall us per call of a run too short to matter (the per-call cost that shooting,
    continuation and small sweeps pay): ``integrate`` of the Fig. 9 case over 1e-3 with
    DOPRI5+events and with RK4, and ``pipsym.lyapunov`` of Lorenz over 2 time units (all three
    exponents); median of ``repeats`` after a warm-up call."""
    import statistics
    import warnings

    import pipsym
    from pipsym.integrate import integrate

    variant, p, y0, _ = case_inputs("fig9")
    kernel = pipsym.load(variant)
    lorenz = Path(__file__).resolve().parents[1] / "examples" / "generated" / "lorenz.py"
    calls = {
        "integrate_dopri5": lambda: integrate(kernel, y0, p, (0.0, 1e-3), method="dopri5"),
        "integrate_rk4": lambda: integrate(kernel, y0, p, (0.0, 1e-3), method="rk4", dt=1e-4),
        "lyapunov": lambda: pipsym.lyapunov(str(lorenz), None, [1.0, 1.0, 20.0], t_end=2.0,
                                            n_exponents=3, renorm_dt=1.0, rtol=1e-6),
    }
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, call in calls.items():
            try:
                call()
            except AttributeError:  # a base revision without this function
                out[name] = float("nan")
                continue
            ts = []
            for _ in range(repeats):
                t = time.perf_counter()
                call()
                ts.append(time.perf_counter() - t)
            out[name] = 1e6 * statistics.median(ts)
    return out


def first_result() -> float:
    import pipsym

    spec = CASES["fig9"]
    res = pipsym.simulate(spec["variant"], paper_groups(spec["variant"], **spec["groups"]),
                          t_end=1.0)
    return float(res.t[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", choices=("steps", "first"), default="steps")
    ap.add_argument("--steps", type=int, default=500_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sweep-drives", type=int, default=11)
    ap.add_argument("--sweep-periods", type=float, default=10.0)
    args = ap.parse_args(argv)
    if args.mode == "first":
        out = {"t_end": first_result()}
    else:
        out = {"steps_ns": measure_steps(args.steps, args.repeat),
               "sweep": measure_sweep(args.sweep_drives, args.sweep_periods),
               "calls_us": measure_calls()}
    out["where"] = where()
    print("PROBE-JSON " + json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
