"""Runtime overheads (issue 3): simulate() over the bare compiled loop, and time to first result.

Run: ``python benchmarks/bench_runtime.py``. Prints a table and writes
``benchmarks/results/runtime.json``.

* **Overhead**: a 10^6-step RK4 run of ``pip_viv`` through :func:`pipsym.simulate`, against the
  time spent inside the compiled driver call alone (measured by wrapping the driver), for both
  a decimated trajectory (``dt_out``) and observers only (``max_samples=0``). Target <= 5 %.
* **Time to first result**: a fresh process running a short ``simulate`` with an empty numba
  cache (first call after a fresh install; target <= 10 s) and again with the cache filled
  (later processes; target <= 2 s).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pipsym
import pipsym.integrate as integ
from pipsym.integrate.driver import _DRIVERS
from pipsym.pip import paper_groups

HERE = Path(__file__).resolve().parent


def _overhead(**kw) -> dict:
    g = paper_groups("pip_viv", Ur=6, mu0=0.2, drive=1.04)
    dt = 2e-3
    steps = 1_000_000
    inside = []
    real = integ.driver(False)  # RK4 without event location runs the lite driver

    def timed(*args):
        t0 = time.perf_counter()
        real(*args)
        inside.append(time.perf_counter() - t0)

    pipsym.simulate("pip_viv", g, t_end=10 * dt, dt=dt, **kw)  # warm up (compile / cache)
    _DRIVERS[False] = timed
    try:
        best = None
        for _ in range(3):
            inside.clear()
            t0 = time.perf_counter()
            pipsym.simulate("pip_viv", g, t_end=steps * dt, dt=dt, **kw)
            total = time.perf_counter() - t0
            if best is None or total < best[0]:
                best = (total, inside[0])
    finally:
        _DRIVERS[False] = real
    total, loop = best
    return {"steps": steps, "total_s": total, "compiled_loop_s": loop,
            "overhead_pct": 100 * (total - loop) / loop,
            "ns_per_step": 1e9 * loop / steps, "pass": (total - loop) / loop <= 0.05}


_FIRST = ("import time; t0 = time.perf_counter(); import pipsym;"
          "from pipsym.pip import paper_groups;"
          "r = pipsym.simulate('pip_viv', paper_groups('pip_viv'), t_end=1.0);"
          "print(time.perf_counter() - t0)")


def _first_result() -> dict:
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        times = []
        for _ in range(2):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", _FIRST], env=env, check=True,
                           capture_output=True, text=True)
            times.append(time.perf_counter() - t0)
    return {"fresh_cache_s": times[0], "warm_cache_s": times[1],
            "pass_fresh": times[0] <= 10.0, "pass_warm": times[1] <= 2.0}


def main() -> None:
    results = {
        "machine": {"nproc": os.cpu_count(), "python": sys.version.split()[0]},
        "overhead_dt_out": _overhead(dt_out=0.05),
        "overhead_observers_only": _overhead(dt_out=None, max_samples=0),
        "first_result": _first_result(),
    }
    for key in ("overhead_dt_out", "overhead_observers_only"):
        r = results[key]
        print(f"{key:26s} 10^6 RK4 steps: simulate {r['total_s']:.3f} s, compiled loop "
              f"{r['compiled_loop_s']:.3f} s ({r['ns_per_step']:.0f} ns/step), overhead "
              f"{r['overhead_pct']:.2f} %  {'PASS' if r['pass'] else 'FAIL'} (<= 5 %)")
    f = results["first_result"]
    print(f"time to first result: fresh numba cache {f['fresh_cache_s']:.2f} s "
          f"({'PASS' if f['pass_fresh'] else 'FAIL'} <= 10 s), warm cache "
          f"{f['warm_cache_s']:.2f} s ({'PASS' if f['pass_warm'] else 'FAIL'} <= 2 s)")
    out = HERE / "results" / "runtime.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(results, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
