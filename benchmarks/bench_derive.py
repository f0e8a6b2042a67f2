"""Wall time of ``pipsym derive`` for all variants (issue 2 target: at most 30 s on this machine).

Run from the repository root::

    python benchmarks/bench_derive.py               # one run, default worker count
    python benchmarks/bench_derive.py --repeat 3    # median of three runs
    python benchmarks/bench_derive.py --jobs 1      # serial, for comparison
    python benchmarks/bench_derive.py --per-variant # and each variant alone

Each run is a fresh subprocess ``pipsym derive --out TMP`` into a new temporary folder (so the
time includes interpreter start, the SymPy import and the worker pool: what a user waits for),
timed with ``time.perf_counter``. ``pipsym derive`` emits the variants in a process pool, by
default one worker per core (``os.cpu_count()``). The emitted files are also compared byte for
byte with the committed ``generated/`` (for information; the freshness test is in ``tests/``).
Prints PASS if the median wall time is at most 30 s, FAIL otherwise (exit code 1).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
TARGET_S = 30.0


def derive_command() -> list[str]:
    """The ``pipsym`` console script of this interpreter's environment (or an equivalent).

    Returns
    -------
    list of str
        The command prefix to which ``derive --out DIR`` is appended.
    """
    exe = Path(sys.executable).with_name("pipsym")
    if exe.is_file():
        return [str(exe)]
    found = shutil.which("pipsym")
    if found:
        return [found]
    return [sys.executable, "-c", "import sys; from pipsym.cli import main; sys.exit(main())"]


def cpu_model() -> str:
    """The CPU model name from ``/proc/cpuinfo`` (or ``"unknown"``)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def compare_with_generated(folder: Path) -> tuple[list[str], list[str]]:
    """Names of the emitted modules that equal / differ from ``generated/`` byte for byte.

    Parameters
    ----------
    folder : pathlib.Path
        Output folder of ``pipsym derive --out``.

    Returns
    -------
    same, different : list of str
    """
    same, different = [], []
    for path in sorted(folder.glob("*.py")):
        if path.name == "__init__.py":
            continue
        ref = GENERATED / path.name
        if ref.is_file() and ref.read_bytes() == path.read_bytes():
            same.append(path.stem)
        else:
            different.append(path.stem)
    return same, different


def run_once(jobs: int | None, variant: str | None = None) -> dict:
    """One ``pipsym derive --out TMP`` subprocess; wall time, output and comparison.

    Parameters
    ----------
    jobs : int or None
        ``--jobs`` for ``pipsym derive`` (None: its default, one worker per core).
    variant : str or None
        Only this variant (``--variant``); None: all.

    Returns
    -------
    dict
        ``wall_s``, ``cpu_s`` (user + system time of the subprocess and its workers),
        ``returncode``, ``stdout``, ``stderr``, ``same``, ``different``.
    """
    with tempfile.TemporaryDirectory(prefix="pipsym-derive-bench-") as tmp:
        cmd = [*derive_command(), "derive", "--out", tmp]
        if jobs is not None:
            cmd += ["--jobs", str(jobs)]
        if variant is not None:
            cmd += ["--variant", variant]
        ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - start
        ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        same, different = compare_with_generated(Path(tmp))
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "returncode": proc.returncode, "stdout": proc.stdout,
            "stderr": proc.stderr, "same": same, "different": different,
            "command": " ".join(cmd)}


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="runs (the median is checked)")
    ap.add_argument("--jobs", type=int, default=None,
                    help="worker processes for pipsym derive (default: its own, all cores)")
    ap.add_argument("--per-variant", action="store_true",
                    help="also derive each variant alone (serially) and report its time")
    ap.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = ap.parse_args(argv)

    load0 = os.getloadavg()
    print("pipsym derive benchmark, " + _dt.datetime.now().isoformat(timespec="seconds"))
    print(f"machine: {cpu_model()}, nproc {os.cpu_count()}, load average at start "
          f"{[round(x, 2) for x in load0]}")
    jobs_text = args.jobs if args.jobs is not None else f"default ({os.cpu_count()})"
    print(f"workers (--jobs): {jobs_text}")
    runs = []
    for i in range(args.repeat):
        r = run_once(args.jobs)
        runs.append(r)
        last = [ln for ln in r["stdout"].splitlines() if ln.startswith("derived")]
        print(f"run {i + 1}: {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU "
              f"(exit {r['returncode']}); "
              f"{last[-1] if last else 'no summary line'}")
        if r["returncode"] != 0:
            print(r["stderr"], file=sys.stderr)
    print(f"command: {runs[0]['command']}")
    wall = statistics.median(r["wall_s"] for r in runs)
    ok_runs = all(r["returncode"] == 0 for r in runs)
    same, different = runs[-1]["same"], runs[-1]["different"]
    print(f"emitted {len(same) + len(different)} modules; identical to generated/: "
          f"{len(same)}" + (f"; differing: {', '.join(different)}" if different else ""))
    cpu = statistics.median(r["cpu_s"] for r in runs)
    workers = min(args.jobs or os.cpu_count() or 1, os.cpu_count() or 1)
    print(f"CPU time {cpu:.1f} s over {workers} worker(s): on an otherwise idle machine the wall "
          f"time would be about {cpu / workers:.1f} s or more (the load average above says how "
          f"busy this one was)")
    status = "PASS" if ok_runs and wall <= TARGET_S else "FAIL"
    why = "" if ok_runs else " (pipsym derive failed)"
    print(f"{status}: pipsym derive of all variants took {wall:.1f} s (median of {len(runs)}; "
          f"target <= {TARGET_S:g} s){why}; load average at end "
          f"{[round(x, 2) for x in os.getloadavg()]}")
    per_variant = {}
    if args.per_variant:
        names = sorted(same + different)
        print("per variant (one subprocess each, --jobs 1; includes ~interpreter start-up):")
        for name in names:
            r = run_once(1, name)
            per_variant[name] = {"wall_s": r["wall_s"], "cpu_s": r["cpu_s"]}
            print(f"  {name:14s} {r['wall_s']:6.1f} s wall {r['cpu_s']:6.1f} s CPU")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        payload = {"date": _dt.datetime.now().isoformat(timespec="seconds"),
                   "cpu": cpu_model(), "nproc": os.cpu_count(), "jobs": args.jobs,
                   "wall_s": [r["wall_s"] for r in runs],
                   "cpu_s": [r["cpu_s"] for r in runs], "median_s": wall,
                   "idle_estimate_s": cpu / workers,
                   "status": status, "identical": same, "different": different,
                   "per_variant": per_variant}
        args.json.write_text(json.dumps(payload, indent=2) + "\n", encoding="utf-8")
    return 0 if status == "PASS" else 1


if __name__ == "__main__":
    raise SystemExit(main())
