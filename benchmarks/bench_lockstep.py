"""Ensembles in lockstep (issue 12, item 5): RK4 on L trajectories at once, SIMD across lanes.

Run from the repository root::

    python benchmarks/bench_lockstep.py            # 32 trajectories x 20 000 steps, median of 5
    python benchmarks/bench_lockstep.py --quick    # 5 000 steps, median of 3

The workload is the Fig. 8 sweep's: pip_viv at Ur = 6, mu0 = 0.2, the sweep's default RK4 step
(30 % of the contact stability limit, the same for every drive speed), 32 drive speeds spread
over the sweep's grid of 201 in [0.05, 10] Omega_ld, each from the sweep's own start state
(:class:`pipsym.sweep.SweepPlan`) after the first point's transient (452 tau, run once with the
scalar loop), so the timed steps see the settled regimes the sweep spends its time in.

Rows, timed round-robin (CPU time of this process, median of the repeats; every row integrates
the same 32 trajectories over the same steps):

* C, gcc -O3: the anchor of benchmarks/c_anchor.py, one trajectory after the other;
* scalar: the generated rhs in the bare numba RK4 loop of benchmarks/loops.py, one after the
  other (the scalar path without observers);
* lockstep L = 16, 32 (``lanes``): the lane module ``pipsym derive`` emits next to the kernel
  (``generated/lanes/pip_viv.py``, :mod:`pipsym.derive.emit_lanes`), its ``rk4_<L>`` driver
  with ``rhs_<L>``, as numba compiles and caches it (:func:`pipsym.lanes.run_lanes` runs the
  same functions).

For each lockstep row: lane-steps per CPU second, the ratio to the scalar row (the issue's
keep rule: >= 1.5), the ratio to C, the number of packed (ymm/zmm) and scalar double instructions
in the rhs' assembly, the vector selects (``select <4 x i1>``) and libm calls in its LLVM IR, and
whether every lane's final state equals the scalar run's bit for bit.
Results go to ``benchmarks/results/lockstep.json``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import re
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from c_anchor import gcc_available, load_anchor  # noqa: E402
from common import machine_info, median_times  # noqa: E402
from loops import rk4_loop  # noqa: E402

from pipsym.lanes import LANE_COUNTS, lane_block, lane_module  # noqa: E402

RESULTS = HERE / "results" / "lockstep.json"
BEFORE = HERE / "results" / "lockstep_before.json"
"""The run before the lane kernel was emitted (2026-12-16 14:31: rewritten at run time)."""
FIGURE = HERE / "results" / "lockstep.png"
LANES = LANE_COUNTS
N_TRAJ = 32


def fig8_lanes(n_traj: int) -> tuple[np.ndarray, np.ndarray, float, float, np.ndarray]:
    """``(P, Y0, dt, t0, drives)``: parameters (n_traj, n_params) and start states of
    ``n_traj`` points of the Fig. 8 sweep (up line), after the first transient."""
    from pipsym.generated import pip_viv

    from pipsym import sweep as S

    grid = np.round(np.linspace(0.05, 10.0, 201), 6)
    s = S.continuation("pip_viv", "drive", grid, fixed={"Ur": 6.0, "mu0": 0.2},
                       run=S.RunConfig(transient=30.0, window=30.0), name="lockstep")
    plan = S.SweepPlan(s)
    picks = np.round(np.linspace(0, grid.size - 1, n_traj)).astype(int)
    specs = [plan.spec(plan.lines[0], int(k))[1] for k in picks]
    dt = specs[0]["dt"]
    if any(sp["dt"] != dt for sp in specs):
        raise RuntimeError("the sweep's default step differs between drive speeds")
    n_first = int(round(specs[0]["first"] / dt))
    P = np.array([sp["p"] for sp in specs])
    Y0 = np.array([rk4_loop(pip_viv.rhs, 0.0, np.asarray(sp["y_init"], float), sp["p"], dt,
                            n_first) for sp in specs])
    return P, Y0, dt, n_first * dt, grid[picks]


def vector_counts(module, lanes: int) -> dict[str, dict[str, int]]:
    """Packed (ymm/zmm) and scalar double-precision instructions in a lane module's compiled
    rhs and RK4 driver (the rhs may be inlined into the driver), and in the rhs' LLVM IR the
    vector selects (the Piecewise switches) and the calls left (libm)."""
    counts = {}
    for name in (f"rhs_{lanes}", f"rk4_{lanes}"):
        fn = getattr(module, name)
        if not fn.signatures:  # called only from the driver: compile it on its own
            fn.compile("void(float64, float64[::1], float64[::1], float64[::1])")
        asm = fn.inspect_asm(fn.signatures[0])
        ir = fn.inspect_llvm(fn.signatures[0])
        counts[name.rsplit("_", 1)[0]] = {
            "packed": len(re.findall(r"\bv\w+pd\s+[^\n]*%[yz]mm", asm)),
            "scalar": len(re.findall(r"\bv\w+sd\s", asm)),
            "vector_selects": len(re.findall(r"select <\d+ x i1>", ir)),
            "calls": sorted(set(re.findall(r"call[^@\n]*@(sin|cos|sincos|llvm\.\w+\.v\d+f64)\b",
                                           ir)))}
    return counts


def recompiled(module):
    """The same lane module compiled again, uncached (numba
    cannot show the assembly of cached code)."""
    source = Path(module.__file__).read_text(encoding="utf-8").replace("cache=True", "cache=False")
    namespace: dict = {}
    exec(compile(source, f"{module.__file__} (probe)", "exec"), namespace)  # noqa: S102
    return SimpleNamespace(**namespace)


def build_jobs(P, Y0, dt, t0, steps: int) -> tuple[dict, dict]:
    """Warm lockstep jobs (one per L) and their assembly counts and final states."""
    jobs, info = {}, {}
    m = Y0.shape[1]
    module = lane_module("pip_viv")
    probe = recompiled(module)
    for L in LANES:
        groups = [(lane_block(Y0[g:g + L], L), lane_block(P[g:g + L], L))
                  for g in range(0, len(P), L)]
        rk4 = getattr(module, f"rk4_{L}")
        rk4(t0, groups[0][0], groups[0][1], dt, 2)

        def job(rk4=rk4, groups=groups, L=L):
            return np.concatenate([rk4(t0, y, p, dt, steps).reshape(m, L).T for y, p in groups])
        jobs[f"lanes L={L}"] = job
        getattr(probe, f"rk4_{L}")(t0, groups[0][0], groups[0][1], dt, 2)
        info[f"lanes L={L}"] = {"lanes": L, "asm": vector_counts(probe, L), "final": job()}
    return jobs, info


def bench_sweep(n_points: int, periods: float, repeats: int) -> dict:
    """The Fig. 8 sweep's points as a grid (each point its own line, from the default state):
    ``run_sweep`` in this process, default executor against ``lanes=16``, round-robin; CPU
    seconds per point and per step (the points' own ``clock`` step counts)."""
    from pipsym import sweep as S

    drives = np.round(np.linspace(0.05, 10.0, n_points), 6)
    sweep = S.grid("pip_viv", {"drive": drives.tolist()}, fixed={"Ur": 6.0, "mu0": 0.2},
                   start="default", run=S.RunConfig(transient=periods, window=periods))
    out: dict = {}

    def run(lanes):
        ds = S.run_sweep(sweep, progress=False, n_workers=1, lanes=lanes)
        out[lanes] = float(ds["clock"].sel(clock_field="n_steps").sum())
        return ds

    run(None), run(16)  # warm (compile or load the caches)
    times = median_times({"scalar": lambda: run(None), "lanes": lambda: run(16)}, repeats)
    rows = {k: {"cpu_s": t["cpu"][0], "cpu_s_min": t["cpu"][1], "wall_s": t["wall"][0],
                "cpu_s_per_point": t["cpu"][0] / n_points,
                "ns_per_step": 1e9 * t["cpu"][0] / out[None if k == "scalar" else 16]}
            for k, t in times.items()}
    return {"points": n_points, "periods": periods, "steps": out[None], "rows": rows,
            "speedup": rows["scalar"]["cpu_s"] / rows["lanes"]["cpu_s"]}


def plot(result: dict, before: dict, path: Path) -> None:
    """Before/after bars: ns per lane-step of each row (C, scalar, L = 16, 32) and CPU seconds
    of the grid sweep (default executor, lanes=16), with the ratios to the scalar path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = ["C, gcc -O3", "scalar", "lanes L=16", "lanes L=32"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [2, 1]})
    x = np.arange(len(rows))
    for k, (tag, res) in enumerate((("before (14:31)", before), (f"after ({result['date'][11:16]})",
                                                                 result))):
        ns = [res["rows"][r]["ns_per_lane_step"] for r in rows]
        bars = ax.bar(x + (k - 0.5) * 0.38, ns, 0.38, label=tag)
        for b, r in zip(bars, rows, strict=True):
            ax.annotate(f"{res['rows'][r]['throughput_over_scalar']:.2f}x",
                        (b.get_x() + b.get_width() / 2, b.get_height()), ha="center",
                        va="bottom", fontsize=7)
        cpu = [res["sweep"]["rows"][r]["cpu_s"] for r in ("scalar", "lanes")]
        bars = bx.bar(np.arange(2) + (k - 0.5) * 0.38, cpu, 0.38, label=tag)
        bx.annotate(f"{res['sweep']['speedup']:.2f}x", (bars[1].get_x() + 0.19,
                                                         bars[1].get_height()),
                    ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x, ["C anchor", "scalar loop", "lockstep L=16", "lockstep L=32"])
    ax.set_ylabel("CPU ns per trajectory step")
    ax.set_title("pip_viv, Fig. 8 workload, 32 trajectories (x scalar)", fontsize=9)
    ax.legend(fontsize=8)
    bx.set_xticks(np.arange(2), ["run_sweep", "lanes=16"])
    bx.set_ylabel("CPU s")
    bx.set_title(f"grid of {result['sweep']['points']} Fig. 8 points", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="5 000 steps, median of 3")
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=None)
    ap.add_argument("--plot", action="store_true",
                    help="only redraw results/lockstep.png from the stored results")
    args = ap.parse_args(argv)
    if args.plot:
        plot(json.loads(RESULTS.read_text()), json.loads(BEFORE.read_text()), FIGURE)
        print(f"written {FIGURE.relative_to(HERE.parent)}")
        return 0
    steps = args.steps or (5_000 if args.quick else 20_000)
    repeats = args.repeat or (3 if args.quick else 5)
    from pipsym.generated import pip_viv

    machine = machine_info()
    P, Y0, dt, t0, drives = fig8_lanes(N_TRAJ)
    jobs = {}
    if gcc_available():
        anchor = load_anchor("pip_viv")
        jobs["C, gcc -O3"] = lambda: np.array([anchor.rk4(y, p, t0, dt, steps)
                                               for y, p in zip(Y0, P, strict=True)])
    jobs["scalar"] = lambda: np.array([rk4_loop(pip_viv.rhs, t0, y, p, dt, steps)
                                       for y, p in zip(Y0, P, strict=True)])
    reference = jobs["scalar"]()
    sweep = bench_sweep(16 if args.quick else 32, 5.0 if args.quick else 30.0, repeats)
    lane_jobs, info = build_jobs(P, Y0, dt, t0, steps)
    jobs.update(lane_jobs)
    times = median_times(jobs, repeats)
    lane_steps = N_TRAJ * steps
    rows = {}
    for key, t in times.items():
        rows[key] = {"cpu_s_median": t["cpu"][0], "cpu_s_min": t["cpu"][1],
                     "wall_s_median": t["wall"][0],
                     "lane_steps_per_cpu_s": lane_steps / t["cpu"][0],
                     "ns_per_lane_step": 1e9 * t["cpu"][0] / lane_steps}
    scalar = rows["scalar"]["lane_steps_per_cpu_s"]
    c = rows.get("C, gcc -O3", {}).get("lane_steps_per_cpu_s")
    for key, r in rows.items():
        r["throughput_over_scalar"] = r["lane_steps_per_cpu_s"] / scalar
        r["throughput_over_c"] = r["lane_steps_per_cpu_s"] / c if c else None
        if key in info:
            final = info[key].pop("final")
            r.update(info[key])
            r["bitwise_equal_lanes"] = int(np.sum(np.all(final == reference, axis=1)))
            r["max_abs_diff"] = float(np.max(np.abs(final - reference)))
    best = max((k for k in rows if k in info), key=lambda k: rows[k]["throughput_over_scalar"])
    keep = rows[best]["throughput_over_scalar"] >= 1.5
    print(f"\npip_viv, Fig. 8 sweep workload: {N_TRAJ} drive speeds in [{drives[0]}, "
          f"{drives[-1]}], dt = {dt:.6g}, {steps} steps from t0 = {t0:.1f}, "
          f"median of {repeats} (CPU time)")
    print(f"{'row':<18} {'Msteps/s':>9} {'ns/step':>8} {'x scalar':>9} {'x C':>6} "
          f"{'packed (rhs/rk4)':>17} {'bitwise':>8}")
    for key, r in rows.items():
        asm = r.get("asm")
        packed = f"{asm['rhs']['packed']}/{asm['rk4']['packed']}" if asm else ""
        print(f"{key:<18} {r['lane_steps_per_cpu_s'] / 1e6:>9.2f} {r['ns_per_lane_step']:>8.0f} "
              f"{r['throughput_over_scalar']:>9.2f} "
              f"{(r['throughput_over_c'] or float('nan')):>6.2f} "
              f"{packed:>17} "
              f"{(str(r['bitwise_equal_lanes']) + '/' + str(N_TRAJ)) if 'asm' in r else '':>8}")
    print(f"\nFig. 8 sweep points as a grid ({sweep['points']} drive speeds, {sweep['periods']:g}"
          f" riser periods of transient and window, 2x transient first), in-process:")
    for key, r in sweep["rows"].items():
        print(f"  run_sweep({'lanes=16' if key == 'lanes' else 'default'}): {r['cpu_s']:.2f} s"
              f" CPU ({r['cpu_s_per_point']:.3f} s per point, {r['ns_per_step']:.0f} ns/step)")
    print(f"  lanes=16 speed-up: {sweep['speedup']:.2f}x")
    print(f"best lockstep row: {best}, {rows[best]['throughput_over_scalar']:.2f}x scalar "
          f"(keep rule >= 1.5x): {'KEEP' if keep else 'REMOVE'}")
    result = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "machine": machine,
              "steps": steps, "repeats": repeats, "trajectories": N_TRAJ, "dt": dt, "t0": t0,
              "drives": drives.tolist(),
              "rows": rows, "best": best, "keep": keep, "sweep": sweep}
    if not args.quick:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(json.dumps(result, indent=2) + "\n")
        plot(result, json.loads(BEFORE.read_text()), FIGURE)
        print(f"\nwritten {RESULTS.relative_to(HERE.parent)}, {FIGURE.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
