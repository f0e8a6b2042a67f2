"""Before/after in one run: a base revision of pipsym against the working tree (issue 9).

Run from the repository root::

    python benchmarks/bench_compare.py                 # base 7332ae6 (before this round)
    python benchmarks/bench_compare.py --base HEAD~3 --rounds 5
    python benchmarks/bench_compare.py --quick         # fewer steps and rounds (smoke test)
    python benchmarks/bench_compare.py --base 50ec03e --rounds 3 --out benchmarks/results/x.json

How it works:

1. ``git worktree add --detach`` checks the base revision out under
   ``benchmarks/build/compare/<sha>`` (git-ignored; reused by later runs). Two symlinks inside
   it, ``pipsym/derive -> ../derive`` and ``pipsym/generated -> ../generated``, reproduce the
   installed package layout (setuptools' package-dir mapping), so ``PYTHONPATH=<worktree>``
   imports the base revision's ``pipsym`` ahead of the editable install of the working tree
   (setuptools' editable finder comes after the path finder). Every probe reports where it
   imported pipsym from, and the run stops if a side imported the wrong tree.
2. ``compare_probe.py`` (this folder: the same measurement code for both sides, written
   against the public API) runs in a fresh process per side and round, alternating
   base/work, so a busy period of the shared machine hits both alike. Numba caches live next to
   each tree's sources, so both sides run warm after the first (discarded) warm-up round.
3. Measured: CPU ns per RK4 step on the Fig. 9 case (bare kernel loop as a control,
   ``integrate(method="rk4")`` outputs off and with defaults, ``simulate()``), the throughput of a
   reduced Fig. 8 sweep in one process (points per CPU second), and the time to first result
   (a fresh process: import pipsym, a short default simulation; warm numba cache), as the CPU
   seconds of that process (user + system) and its wall time. On a loaded machine the wall time
   is mostly waiting for a core, so the verdict uses the CPU seconds for it.

The medians over the rounds are printed with the ratio work/base; "not slower" means a ratio
of at most 1.05 for times (at least 0.95 for throughput), the noise of this shared machine.
Results go to ``benchmarks/results/compare.json``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBE = HERE / "compare_probe.py"
WORKTREES = HERE / "build" / "compare"
RESULTS = HERE / "results" / "compare.json"
DEFAULT_BASE = "7332ae6"
NOISE = 0.05


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def base_worktree(rev: str) -> Path:
    """A detached worktree of ``rev`` with the installed package layout (symlinks)."""
    sha = _git("rev-parse", "--verify", f"{rev}^{{commit}}")
    path = WORKTREES / sha[:12]
    if not (path / "pipsym" / "__init__.py").is_file():
        WORKTREES.mkdir(parents=True, exist_ok=True)
        _git("worktree", "prune")
        _git("worktree", "add", "--detach", str(path), sha)
    for name in ("derive", "generated"):
        link = path / "pipsym" / name
        if not link.exists():
            link.symlink_to(Path("..") / name, target_is_directory=True)
    return path


def _env(tree: Path | None) -> dict:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    env.pop("PIPSYM_PROBE_ISOLATE", None)
    if tree is not None:
        env["PYTHONPATH"] = str(tree)
        env["PIPSYM_PROBE_ISOLATE"] = "1"  # see compare_probe.py
    return env


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_probe(tree: Path | None, *args: str) -> tuple[dict, dict]:
    """Run the probe for one side; its JSON, and the wall and CPU seconds of the process."""
    start, cpu0 = time.perf_counter(), _children_cpu()
    proc = subprocess.run([sys.executable, str(PROBE), *args], env=_env(tree),
                          capture_output=True, text=True, cwd=str(HERE))
    wall = {"wall_s": time.perf_counter() - start, "cpu_s": _children_cpu() - cpu0}
    if proc.returncode != 0:
        raise RuntimeError(f"probe failed ({'base' if tree else 'work'}):\n{proc.stderr[-3000:]}")
    line = next(x for x in proc.stdout.splitlines() if x.startswith("PROBE-JSON "))
    out = json.loads(line[len("PROBE-JSON "):])
    expected = (tree or ROOT).resolve()
    for key, folder in out["where"].items():
        if not Path(folder).resolve().is_relative_to(expected):
            raise RuntimeError(f"the {'base' if tree else 'work'} probe imported {key} from "
                               f"{folder}, not from {expected}")
    return out, wall


def _median_dict(samples: list[dict]) -> dict:
    return {k: statistics.median(s[k] for s in samples) for k in samples[0]}


def compare(base: Path, rounds: int, probe_args: list[str]) -> dict:
    sides = {"base": base, "work": None}
    for tree in sides.values():  # warm numba caches (compile once per tree), not recorded
        run_probe(tree, "--mode", "first")
    data = {s: {"steps": [], "sweep": [], "calls": [], "first": []} for s in sides}
    for r in range(rounds):
        order = list(sides.items()) if r % 2 == 0 else list(sides.items())[::-1]
        for side, tree in order:
            out, _ = run_probe(tree, *probe_args)
            data[side]["steps"].append(out["steps_ns"])
            data[side]["sweep"].append(out["sweep"])
            data[side]["calls"].append(out["calls_us"])
            _, first = run_probe(tree, "--mode", "first")
            data[side]["first"].append(first)
            print(f"  round {r + 1}/{rounds} {side}: simulate "
                  f"{out['steps_ns']['simulate']:.0f} ns/step, sweep "
                  f"{out['sweep']['points_per_cpu_s']:.2f} points/CPU s, first result "
                  f"{first['wall_s']:.2f} s ({first['cpu_s']:.2f} s CPU)", flush=True)
    return {s: {k: _median_dict(v) for k, v in d.items()} for s, d in data.items()}


METRICS = [  # (group, key, label, lower is better)
    ("steps", "bare", "bare kernel RK4 loop, ns/step (control)", True),
    ("steps", "integrate_off", 'integrate(method="rk4"), outputs off, ns/step', True),
    ("steps", "integrate", 'integrate(method="rk4") with defaults, ns/step', True),
    ("steps", "simulate", "simulate() with defaults, ns/step", True),
    ("sweep", "points_per_cpu_s", "reduced Fig. 8 sweep, points per CPU second", False),
    ("sweep", "ns_per_step_cpu", "reduced Fig. 8 sweep, CPU ns/step", True),
    ("calls", "integrate_dopri5", "a short integrate() call, DOPRI5+events, us", True),
    ("calls", "integrate_rk4", 'a short integrate(method="rk4") call, us', True),
    ("calls", "lyapunov", "a short pipsym.lyapunov call (Lorenz, 3 exponents), us", True),
    ("first", "cpu_s", "time to first result (fresh process, warm cache), CPU s", True),
    ("first", "wall_s", "time to first result, wall s (load-dependent)", True),
]


def table(med: dict) -> tuple[list[str], bool]:
    lines = [f"{'metric':<56} {'base':>10} {'work':>10} {'work/base':>10}"]
    ok_all = True
    for group, key, label, lower in METRICS:
        b, w = med["base"][group][key], med["work"][group][key]
        if b != b:  # NaN: the base revision has no such call
            lines.append(f"{label:<56} {'-':>10} {w:>10.3g} {'-':>10}  (not in the base)")
            continue
        ratio = w / b
        ok = ratio <= 1 + NOISE if lower else ratio >= 1 - NOISE
        if key != "wall_s":
            ok_all &= ok
        lines.append(f"{label:<56} {b:>10.3g} {w:>10.3g} {ratio:>10.3f}  "
                     f"{'not slower' if ok else 'SLOWER'}")
    return lines, ok_all


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default=DEFAULT_BASE, help=f"base revision (default {DEFAULT_BASE})")
    ap.add_argument("--rounds", type=int, default=None, help="alternating rounds (median)")
    ap.add_argument("--quick", action="store_true", help="1e5 steps, 2 rounds, small sweep")
    ap.add_argument("--out", type=Path, default=RESULTS, help=f"results file (default "
                    f"{RESULTS.relative_to(ROOT)})")
    args = ap.parse_args(argv)
    rounds = args.rounds or (2 if args.quick else 5)
    probe_args = (["--steps", "100000", "--repeat", "2", "--sweep-drives", "4",
                   "--sweep-periods", "4"] if args.quick else [])
    base = base_worktree(args.base)
    head = _git("rev-parse", "--short", "HEAD")
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
    print(f"base {args.base} ({base.name}) against the working tree (HEAD {head}"
          f"{', modified' if dirty else ''}), {rounds} rounds")
    load0 = os.getloadavg()[0]
    med = compare(base, rounds, probe_args)
    lines, ok = table(med)
    print("\n" + "\n".join(lines))
    print(f"\n{'PASS' if ok else 'FAIL'}: the working tree is "
          f"{'not slower' if ok else 'slower'} than {args.base} (noise margin {NOISE:.0%})")
    result = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "base": args.base,
              "base_sha": base.name, "head": head, "head_modified": dirty, "rounds": rounds,
              "quick": args.quick, "load_average_start": load0,
              "load_average_end": os.getloadavg()[0], "medians": med, "pass": ok}
    if not args.quick:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")
        print(f"written {args.out}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
