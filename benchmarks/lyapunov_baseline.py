"""pipsym's Lyapunov runs side by side with another checkout of pipsym (before / after).

``python benchmarks/bench_lyapunov.py --baseline DIR`` (or this module alone, ``python
benchmarks/lyapunov_baseline.py DIR``) starts one worker process per tree, this one and the
checkout in DIR (its own ``pipsym`` first on ``PYTHONPATH``; the kernels are loaded from each
tree's own files), and times the same ``pipsym.lyapunov`` runs in both: the systems and
settings of :data:`RUNS` (the rungs the equal-accuracy comparison of bench_lyapunov.py picks,
T = 1000 after the transient), alternating the two workers run by run, so that both see the
same load of the shared machine. Each run's time is the median over ``reps`` runs, as CPU
time of the worker (the machine is shared: a run that waits for the CPU does not count) and as
wall time. The exponents of the two trees are compared too (bit for bit, or the largest
difference).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: (system, method, rtol) of the timed runs (atol = rtol / 100, renormalization interval 1).
RUNS = (("lorenz", "dopri5", 3e-3), ("lorenz", "dopri5", 1e-2), ("lorenz", "dop853", 1e-2),
        ("riser_viv", "dop853", 1e-4), ("riser_viv", "dop853", 1e-6),
        ("riser_viv", "dop853", 1e-8), ("riser_viv", "dopri5", 1e-4))


def _label(name: str, method: str, rtol: float) -> str:
    return f"{name} {method} rtol {rtol:g}"


def _worker(tree: Path) -> None:
    """Set up every run of :data:`RUNS` with ``tree``'s pipsym, print the labels and
    exponents (one JSON line), then run the label read from each stdin line once and print
    its CPU and wall time."""
    import numpy as np

    sys.path.insert(0, str(HERE))
    import bench_lyapunov as B  # the cases (this tree's definitions: plain data)

    from pipsym.kernels import load
    from pipsym.plugins import family_of

    try:
        from pipsym import lyapunov
    except ImportError:
        from pipsym.dynamics.lyapunov import lyapunov
    runs, exps = {}, {}
    for name, method, rtol in RUNS:
        case = B.CASES[name]
        path = (tree / "examples" / "generated" / "lorenz.py" if name == "lorenz"
                else tree / "generated" / f"{case['kernel']}.py")
        kernel = load(str(path))
        if name == "riser_viv":
            from pipsym.pip import single_riser_groups

            p = np.asarray(single_riser_groups(Ur=6.0).to_array(), dtype=float)
        else:
            p = family_of(kernel).build_params(kernel, None)
        y0 = (family_of(kernel).default_state(kernel, p) if case["y0"] is None
              else np.asarray(case["y0"], dtype=float))
        kw = dict(t_end=case["transient"] + case["T"], t_transient=case["transient"],
                  n_exponents=case["k"], method=method, rtol=rtol, atol=rtol / 100,
                  renorm_dt=case["renorm"])
        label = _label(name, method, rtol)
        runs[label] = (lambda kernel=kernel, p=p, y0=y0, kw=kw: lyapunov(kernel, p, y0, **kw))
        r = runs[label]()  # compile or load the cache
        exps[label] = {"exponents": [float(v) for v in np.asarray(r.exponents)],
                       "n_steps": int(r.n_steps)}
    print(json.dumps(exps), flush=True)
    for line in sys.stdin:
        run = runs[line.strip()]
        wall, cpu = time.perf_counter(), time.process_time()
        run()
        print(json.dumps([time.process_time() - cpu, time.perf_counter() - wall]), flush=True)


def _start(tree: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tree)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))
    return subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker",
                             str(tree)], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True, cwd=str(tree))


def compare(baseline: str | Path, reps: int = 15) -> dict:
    """Median CPU and wall times [s] of every run of :data:`RUNS` in this tree ("after") and
    in ``baseline`` ("before"), the runs of the two alternated one by one; with each tree's
    exponents and steps."""
    trees = {"before": Path(baseline).resolve(), "after": HERE.parent}
    workers = {k: _start(t) for k, t in trees.items()}
    try:
        info = {}
        for k, w in workers.items():
            line = w.stdout.readline()
            if not line:
                raise RuntimeError(f"the worker for {trees[k]} failed (run it alone: python "
                                   f"{Path(__file__).name} --worker {trees[k]})")
            info[k] = json.loads(line)
        times: dict = {k: {lab: [] for lab in info["after"]} for k in workers}
        for i in range(reps):
            for lab in info["after"]:
                for k in (list(workers) if i % 2 == 0 else list(workers)[::-1]):
                    workers[k].stdin.write(lab + "\n")
                    workers[k].stdin.flush()
                    times[k][lab].append(json.loads(workers[k].stdout.readline()))
    finally:
        for w in workers.values():
            w.stdin.close()
            w.wait()
    out = {"baseline": str(trees["before"]), "reps": reps, "runs": {}}
    for lab in info["after"]:
        row = {}
        for k in workers:
            row[k] = {"cpu": statistics.median(c for c, _ in times[k][lab]),
                      "wall": statistics.median(w for _, w in times[k][lab]), **info[k][lab]}
        diff = [abs(a - b) for a, b in zip(row["before"]["exponents"],
                                           row["after"]["exponents"], strict=True)]
        row["max_exponent_difference"] = max(diff)
        out["runs"][lab] = row
    return out


def table(res: dict) -> str:
    """The before/after table of :func:`compare`'s result."""
    lines = ["| run (T = 1000) | steps before / after | before CPU [ms] | after CPU [ms] | "
             "speed-up (CPU) | before wall [ms] | after wall [ms] | speed-up (wall) | "
             "max exponent difference |", "|---|---|---|---|---|---|---|---|---|"]
    for lab, r in res["runs"].items():
        b, a = r["before"], r["after"]
        d = r["max_exponent_difference"]
        same = "0 (bit for bit)" if d == 0 else f"{d:.1e}"
        lines.append(f"| {lab} | {b['n_steps']} / {a['n_steps']} | {1e3 * b['cpu']:.2f} | "
                     f"{1e3 * a['cpu']:.2f} | {b['cpu'] / a['cpu']:.2f}x | "
                     f"{1e3 * b['wall']:.2f} | {1e3 * a['wall']:.2f} | "
                     f"{b['wall'] / a['wall']:.2f}x | {same} |")
    return "\n".join(lines)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--worker"]:
        _worker(Path(sys.argv[2]))
    else:
        result = compare(sys.argv[1])
        print(table(result))
