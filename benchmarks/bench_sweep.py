"""Speed and scale of the sweep engine (issue 4, "Speed and scale").

Run from the repository root::

    python benchmarks/bench_sweep.py            # full run (about 4 minutes on 2 cores)
    python benchmarks/bench_sweep.py --quick    # smaller sweeps, a smoke test

It prints a table and writes ``benchmarks/results/sweep.json``:

1. **The full Fig. 8 sweep** (Ur = 6, mu0 = 0.2): 201 drive speeds Omega_0 / Omega_ld in
   [0.05, 10], continuation up and down (402 points), each point 30 riser periods of transient
   and 30 observed (60 + 30 for the first point of a line), i.e. 452 tau = 60 riser periods per
   point, fixed-step RK4 at the default step (30 % of the contact stability limit, 0.0020 tau):
   about 230 000 steps per point. Local processes, all cores, written to a Zarr store; wall time
   including the worker start-up, and points per second. Target: <= 120 s on 2 cores.
2. **Parallel efficiency** on the same Fig. 8 sweep, in memory: wall time in-process (1 core)
   against 2 local worker processes, both warm; efficiency = t_1 / (2 t_2). Target >= 90 %.
3. **Dask**: the same sweep on a 2-worker ``LocalCluster`` (processes, one thread each,
   loopback) against the 2 local processes of (2), warm. Target: within 10 %.

   (2) and (3) run round-robin 3 times; the minimum of each is reported (the least disturbed
   by other load on a shared machine), with the medians alongside.
4. **Memory per point**: tracemalloc peak of :func:`pipsym.sweep.run_point` (NumPy buffers
   included) for observation windows of 20, 100 and 400 riser periods: the decimated samples
   stop at ``max_samples`` (4096), every other observer is O(1), so the peak is the same for
   100 and 400 periods (it grows only until the sample buffer is full, at 64 periods).

The machine may be shared: the load average at the start and the end is recorded.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from pipsym import pip
from pipsym import sweep as S
from pipsym.kernels import load

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "sweep.json"


def fig8_sweep(n_drive: int, periods: float = 30.0, name: str = "bench-fig8") -> S.Sweep:
    drives = np.round(np.linspace(0.05, 10.0, n_drive), 6)
    return S.continuation("pip_viv", "drive", drives, fixed={"Ur": 6.0, "mu0": 0.2},
                          run=S.RunConfig(transient=periods, window=periods), name=name)


def _load() -> float:
    return os.getloadavg()[0]


def _timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def bench_full(n_drive: int, tmp: Path) -> dict:
    s = fig8_sweep(n_drive)
    wall, ds = _timed(lambda: S.run_sweep(s, tmp / "full.zarr", progress=True))
    n = int(ds["done"].sum())
    steps = float(ds["clock"].sel(clock_field="n_steps").sum())
    return {"points": n, "drive_speeds": n_drive, "wall_s": wall, "points_per_s": n / wall,
            "steps_per_point": steps / n, "run_length_riser_periods": 60.0,
            "run_length_tau": float(pip.PIP.time_unit(load("pip_viv"), {"Ur": 6.0}, None)
                                     * 60.0),
            "cpu_s_per_point_in_workers": float(ds["elapsed"].sum()) / n}


def bench_parallel(n_drive: int, rounds: int) -> dict:
    """Serial, 2 local processes and a 2-worker Dask LocalCluster on the same sweep, run
    round-robin ``rounds`` times (the machine may be shared: the minimum of each is the least
    disturbed measurement; the medians are reported too)."""
    import distributed

    s = fig8_sweep(n_drive, name="bench-par")
    S.warmup(["pip_viv"])
    times: dict[str, list[float]] = {"serial": [], "local2": [], "dask2": []}
    point_s: dict[str, list[float]] = {"serial": [], "local2": [], "dask2": []}
    results = {}
    with S.local_pool(2) as pool, distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        client.run(S.warmup, ["pip_viv"])
        list(pool.map(S.warmup, [["pip_viv"]] * 4))
        runs = {"serial": dict(n_workers=1), "local2": dict(executor=pool),
                "dask2": dict(client=client)}
        for _ in range(rounds):
            for name, kw in runs.items():
                t, ds = _timed(lambda kw=kw: S.run_sweep(s, progress=False, **kw))
                times[name].append(t)
                point_s[name].append(float(ds["elapsed"].mean()))
                results[name] = ds
    ref = results["serial"]
    same = all(np.array_equal(ref[v].values, results[o][v].values, equal_nan=True)
               for o in ("local2", "dask2") for v in ref.data_vars if v != "elapsed")
    best = {k: min(v) for k, v in times.items()}
    med = {k: float(np.median(v)) for k, v in times.items()}
    best_round = {k: int(np.argmin(v)) for k, v in times.items()}
    per_point = {k: point_s[k][best_round[k]] for k in times}
    return {"points": int(ref["done"].sum()), "rounds": rounds, "times_s": times,
            "worker_s_per_point": per_point,
            # t_1 / (2 t_2) corrected for the per-point slowdown when both cores are busy
            "overhead_free_efficiency_2": (best["serial"] / (2.0 * best["local2"]))
            * per_point["local2"] / per_point["serial"],
            "serial_s": best["serial"], "local2_s": best["local2"], "dask2_s": best["dask2"],
            "efficiency_2": best["serial"] / (2.0 * best["local2"]),
            "dask_over_local": best["dask2"] / best["local2"],
            "efficiency_2_median": med["serial"] / (2.0 * med["local2"]),
            "dask_over_local_median": med["dask2"] / med["local2"],
            "identical_results": bool(same)}


def bench_store(tmp: Path, n_points: int = 100, rounds: int = 3) -> dict:
    """Writing and reading a point of the Fig. 8 sweep's store, side by side in one run: as
    the store does it (chunk files, ``pipsym.sweep.chunks``) and through zarr-python's
    ``array[index] = value`` (the store's previous writer; the same uncompressed chunks).
    Median over ``rounds`` of ``n_points`` points each, ms per point."""
    import zarr

    from pipsym.sweep.store import ZarrStore

    s = fig8_sweep(201, name="bench-store")
    plan = S.SweepPlan(s)
    _, spec = plan.spec(plan.lines[0], 0)
    task = S.start_task(None, {**spec, "window": 1.0})
    res = S.run_point(task)  # one short point's result: the values written per point
    st = ZarrStore(plan, tmp / "store.zarr", overwrite=True)
    try:
        vals = {**st.values(res), "done": np.asarray(1, dtype="u1")}
        arrays = {name: zarr.open_group(str(st.path), mode="r+", zarr_format=2)[name]
                  for name in vals}
        index = [tuple(i) for i in np.ndindex(*plan.shape)][:n_points]
        ms: dict[str, list[float]] = {"chunk files": [], "zarr": [], "read, chunk files": [],
                                      "read, zarr": []}
        for _ in range(rounds):
            t = time.perf_counter()
            for i in index:
                st.write(i, res)
            ms["chunk files"].append((time.perf_counter() - t) / n_points * 1e3)
            t = time.perf_counter()
            for i in index:
                for name, v in vals.items():
                    arrays[name][i] = v
            ms["zarr"].append((time.perf_counter() - t) / n_points * 1e3)
            t = time.perf_counter()
            for name in vals:
                st._read_points(name, index)
            ms["read, chunk files"].append((time.perf_counter() - t) / n_points * 1e3)
            t = time.perf_counter()
            for name in vals:
                np.asarray(arrays[name][...])
            ms["read, zarr"].append((time.perf_counter() - t) / len(index) * 1e3)
    finally:
        st.close()
    return {"n_points": n_points, "variables": len(vals), "rounds": rounds,
            "ms_per_point": {k: float(np.median(v)) for k, v in ms.items()}}


def bench_memory() -> dict:
    g = pip.paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=3.64)
    out = {}
    for periods in (20.0, 100.0, 400.0):
        s = S.continuation("pip_viv", "drive", [3.64], fixed={"Ur": 6.0, "mu0": 0.2},
                           directions=("up",), start="state",
                           y0=tuple(pip.whirl_state("pip_viv", g)),
                           run=S.RunConfig(transient=1.0, window=periods, first_transient=1.0))
        plan = S.SweepPlan(s)
        _, spec = plan.spec(plan.lines[0], 0)
        task = S.start_task(None, spec)
        S.run_point(task)  # warm
        tracemalloc.start()
        t, res = _timed(lambda task=task: S.run_point(task))
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        out[f"{periods:g}"] = {"window_riser_periods": periods, "peak_bytes": peak,
                               "wall_s": t, "n_steps": int(res["clock"][2])}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sweeps (smoke test)")
    ap.add_argument("--store", action="store_true",
                    help="only the store's write/read cost per point (about 20 s)")
    args = ap.parse_args(argv)
    if args.store:
        with tempfile.TemporaryDirectory() as d:
            out = bench_store(Path(d))
        print(json.dumps(out, indent=2))
        return 0
    n_full, n_par = (21, 8) if args.quick else (201, 201)
    load0 = _load()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        S.warmup(["pip_viv"])
        full = bench_full(n_full, tmp)
        par = bench_parallel(n_par, 2 if args.quick else 3)
        mem = bench_memory()
    load1 = _load()
    rows = [
        ("Fig. 8 sweep: points (drive speeds x up/down)", f"{full['points']}"),
        ("  run length per point", f"{full['run_length_riser_periods']:.0f} riser periods = "
                                   f"{full['run_length_tau']:.0f} tau, "
                                   f"{full['steps_per_point']:.0f} RK4 steps"),
        ("  wall time, 2 local processes (incl. start-up)", f"{full['wall_s']:.1f} s"
         + ("  (target <= 120 s)" if not args.quick else "")),
        ("  points per second", f"{full['points_per_s']:.2f}"),
        ("  worker seconds per point", f"{full['cpu_s_per_point_in_workers']:.3f} s"),
        (f"same sweep in memory ({par['points']} points), best of {par['rounds']}: 1 process",
         f"{par['serial_s']:.1f} s"),
        ("  2 local processes (warm)", f"{par['local2_s']:.1f} s"),
        ("  parallel efficiency on 2 cores",
         f"{100 * par['efficiency_2']:.1f} %  (median {100 * par['efficiency_2_median']:.0f} %;"
         " target >= 90 %)"),
        ("  worker seconds per point: 1 process / 2 processes",
         f"{par['worker_s_per_point']['serial']:.4f} / {par['worker_s_per_point']['local2']:.4f}"
         " s (the same points; a rise means the two cores slow each other down)"),
        ("  efficiency with that per-point slowdown removed",
         f"{100 * par['overhead_free_efficiency_2']:.1f} %  (the engine's own overhead)"),
        ("  Dask LocalCluster, 2 workers (warm)", f"{par['dask2_s']:.1f} s"),
        ("  Dask / local processes", f"{par['dask_over_local']:.3f}  (median "
         f"{par['dask_over_local_median']:.3f}; target <= 1.10)"),
        ("  results identical (serial, local, Dask)", str(par["identical_results"])),
    ]
    for k, m in mem.items():
        rows.append((f"memory per point, window {k} riser periods",
                     f"{m['peak_bytes'] / 1e6:.2f} MB peak (tracemalloc), {m['n_steps']} steps"))
    rows.append(("load average (1 min) start / end", f"{load0:.2f} / {load1:.2f}"))
    w = max(len(r[0]) for r in rows)
    print()
    for k, v in rows:
        print(f"{k:<{w}}  {v}")
    result = {
        "date": _dt.datetime.now().isoformat(timespec="seconds"),
        "quick": args.quick,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                    "python": sys.version.split()[0]},
        "load_average_start": load0, "load_average_end": load1,
        "fig8_full": full, "parallel": par, "memory_per_point": mem,
    }
    if not args.quick:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(result, indent=2) + "\n")
        print(f"\nwritten {RESULTS.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
