"""Where the bare numba RK4 loop loses against the C anchor (issue 12: "show where the time goes").

Run from the repository root::

    python benchmarks/bench_limit.py            # 5e5 steps, median of 7, both cases
    python benchmarks/bench_limit.py --quick    # 1e5 steps, median of 3, no results file

The same RK4 loop over the same equations, compiled seven ways and timed round-robin (CPU time;
a busy period of the shared machine hits all rows alike), every row bit-identical to the anchor
after 2e4 steps (checked, printed):

``c``               the C anchor: gcc -O3, the rhs inlined into the loop (benchmarks/c_anchor.py);
``c_called``        the same C with the rhs a called (``noinline``) function;
``c_called_split``  that, with ``sin`` and ``cos`` two libm calls (``-fno-builtin-sin/cos``);
``numba``           the generated rhs in the bare numba loop (benchmarks/loops.py), as shipped;
``numba_split``     the same rhs with ``cos(psi)`` back at its first use, as the previous emitter
                    printed it: the Piecewise branches between ``sin`` and ``cos`` put the two
                    calls in different basic blocks, so LLVM cannot fuse them into ``sincos``;
``numba_inlined``   the rhs inlined into a loop compiled for it (``inline="always"``), p an array;
``numba_tuple``     that loop with ``p`` passed as a tuple: the parameters are values, not loads.

Static counts from the machine code of each build go with the times: divisions (``divsd``)
and libm calls (``sin``/``cos``/``sincos``) in the loop function and the rhs it calls, and for
a called rhs its size (instructions, and those with a stack operand: spills and reloads).
Hardware counters would say more, but ``perf stat`` has none in this VM (``cycles <not
supported>``). Results: ``benchmarks/results/limit.json`` (run_all.py puts the
table into speed_of_light.md). The rewritten kernels live in a temporary folder; ``generated/``
is not touched.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib
import json
import re
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import c_anchor as ca  # noqa: E402
from common import case_inputs, machine_info, median_times  # noqa: E402
from loops import rk4_loop  # noqa: E402

RESULTS = HERE / "results" / "limit.json"
LABELS = {
    "c": "C anchor: rhs inlined into the loop (gcc -O3)",
    "c_called": "C: rhs a called function (noinline)",
    "c_called_split": "C: called rhs, sin and cos two calls",
    "numba": "numba: generated rhs, bare loop (as shipped)",
    "numba_split": "numba: previous emitter (sin, cos in two blocks)",
    "numba_inlined": "numba: rhs inlined into the loop, p an array",
    "numba_tuple": "numba: rhs inlined, p a tuple (values)",
}
_LIBM = ("sincos", "sin", "cos")


def _rhs_source(module) -> str:
    """The text of a generated kernel's ``def rhs`` (decorator excluded)."""
    src = Path(module.__file__).read_text()
    a = src.index("\ndef rhs(")
    return src[a + 1:src.index("\n@numba.njit", a)]


def _split_sincos(rhs: str) -> str:
    """The rhs with every ``cK = math.cos(a)`` moved down to just before its first use (the
    previous emitter's order), the values unchanged."""
    lines = rhs.splitlines()
    for line in [ln for ln in lines if "= math.cos(" in ln]:
        name = line.split("=")[0].strip()
        lines.remove(line)
        use = next(i for i, ln in enumerate(lines) if re.search(rf"\b{name}\b", ln))
        lines.insert(use, line)
    return "\n".join(lines) + "\n"


def numba_variants(module) -> dict:
    """The rhs as shipped, in the previous order, and the two inlined loops (compiled from
    text in this process, without the on-disk cache, so their machine code can be read)."""
    loops = (HERE / "loops.py").read_text()
    loop = loops[loops.index("@numba.njit\ndef rk4_loop"):loops.index("@numba.njit\ndef rk4_traj")]
    rhs = _rhs_source(module)
    head = "import math\nimport numba\nimport numpy as np\n\n"
    ns_split: dict = {}
    exec(compile(head + "@numba.njit(error_model='numpy')\n" + _split_sincos(rhs), "split",
                 "exec"), ns_split)
    ns_inl: dict = {}
    exec(compile(head + "@numba.njit(error_model='numpy', inline='always')\n" + rhs + "\n"
                 + loop.replace("def rk4_loop(rhs, t0", "def rk4_inlined(t0"), "inlined", "exec"),
         ns_inl)
    return {"shipped": numba.njit(error_model="numpy")(module.rhs.py_func),
            "split": ns_split["rhs"], "inlined": ns_inl["rk4_inlined"]}


def _body_counts(instructions: list[str]) -> dict:
    """Size of a function's machine code: instructions, and those with a stack operand (spills
    and reloads of a function that runs out of registers)."""
    return {"instructions": len(instructions),
            "stack_operands": sum(bool(re.search(r"\(%r[sb]p\)", i)) for i in instructions)}


def _numba_counts(dispatcher, sig=None, rhs: bool = True) -> dict:
    """divsd and libm calls in a compiled dispatcher's machine code; for an rhs also the size
    of its compiled body (:func:`_body_counts`)."""
    asm = dispatcher.inspect_asm(sig or dispatcher.signatures[0])
    calls = re.findall(r"movabsq\t\$(\w+), %r", asm)
    out = {"divsd": asm.count("vdivsd") + asm.count("\tdivsd"),
           **{f: calls.count(f) for f in _LIBM}}
    if rhs:  # the first function of the module is the rhs itself (the wrappers follow)
        body = asm[asm.index(":\n", asm.index(".type")) + 2:asm.index(".Lfunc_end0")]
        out.update(_body_counts([ln for ln in body.splitlines()
                                 if re.match(r"\s+[a-z]", ln) and not ln.strip().startswith(".")]))
    return out


def _c_counts(lib: Path) -> dict:
    """divsd and libm call sites in ``anchor_rk4`` and the rhs it calls (objdump)."""
    asm = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(lib)], capture_output=True,
                         text=True, check=True).stdout
    funcs = re.split(r"\n(?=[0-9a-f]+ <)", asm)
    body = "\n".join(f for f in funcs if re.match(r"[0-9a-f]+ <(anchor_rk4|rhs[.\w]*)>:", f))
    out = {"divsd": len(re.findall(r"\bv?divsd\b", body)),
           **{f: len(re.findall(rf"call.*<{f}@plt>", body)) for f in _LIBM}}
    rhs = [f for f in funcs if re.match(r"[0-9a-f]+ <rhs[.\w]*>:", f)]
    if rhs:  # a called rhs
        out.update(_body_counts([ln for ln in rhs[0].splitlines()[1:] if ln.strip()]))
    return out


def _runners(case: str) -> tuple[dict, dict]:
    """``key -> run(n)`` (the state after ``n`` steps) for every row, and the compiled builds."""
    variant, p, y0, dt = case_inputs(case)
    module = importlib.import_module(f"pipsym.generated.{variant}")
    anchors = {"c": ca.load_anchor(variant),
               "c_called": ca.load_anchor(variant, inline=False),
               "c_called_split": ca.load_anchor(variant, inline=False, sincos=False)}
    nb = numba_variants(module)
    pt = tuple(float(x) for x in p)
    run = {k: (lambda n, a=a: a.rk4(y0, p, 0.0, dt, n)) for k, a in anchors.items()}
    run["numba"] = lambda n: rk4_loop(module.rhs, 0.0, y0, p, dt, n)
    run["numba_split"] = lambda n: rk4_loop(nb["split"], 0.0, y0, p, dt, n)
    run["numba_inlined"] = lambda n: nb["inlined"](0.0, y0, p, dt, n)
    run["numba_tuple"] = lambda n: nb["inlined"](0.0, y0, pt, dt, n)
    for f in run.values():  # compile every build (the counts read their machine code)
        f(2)
    nb["shipped"](0.0, y0, p, np.empty(y0.size))
    return run, {**anchors, **nb}


def _counts(builds: dict) -> dict:
    """The static counts of every row's machine code."""
    counts = {k: _c_counts(builds[k].library) for k in ("c", "c_called", "c_called_split")}
    counts["numba"] = _numba_counts(builds["shipped"])
    counts["numba_split"] = _numba_counts(builds["split"])
    inlined = builds["inlined"]
    for sig in inlined.signatures:
        key = "numba_inlined" if isinstance(sig[2], numba.types.Array) else "numba_tuple"
        counts[key] = _numba_counts(inlined, sig, rhs=False)
    return counts


def measure(case: str, steps: int, repeats: int) -> dict:
    """Time every row of one case (round-robin) and read its machine code."""
    run, builds = _runners(case)
    ref = run["c"](20_000)
    same = {k: bool(np.array_equal(ref, f(20_000))) for k, f in run.items()}
    times = median_times({k: (lambda f=f: f(steps)) for k, f in run.items()}, repeats)
    counts = _counts(builds)
    c = times["c"]["cpu"][0]
    return {k: {"label": LABELS[k], "ns_median": 1e9 * t["cpu"][0] / steps,
                "ns_min": 1e9 * t["cpu"][1] / steps, "ratio_to_c": t["cpu"][0] / c,
                "bit_identical": same[k], **counts[k]} for k, t in times.items()}


def report(case: str, rows: dict) -> list[str]:
    lines = [f"\n== {case}: CPU ns per RK4 step (median), x C anchor, static counts",
             f"{'':<52} {'ns':>6} {'x C':>6} {'divsd':>6} {'sincos':>6} {'sin':>4} {'cos':>4}"
             f" {'instr':>6} {'stack':>6} {'bits':>5}"]
    for r in rows.values():
        lines.append(f"{r['label']:<52} {r['ns_median']:6.0f} {r['ratio_to_c']:6.2f} "
                     f"{r['divsd']:6d} {r['sincos']:6d} {r['sin']:4d} {r['cos']:4d} "
                     f"{r.get('instructions', '-'):>6} {r.get('stack_operands', '-'):>6} "
                     f"{'same' if r['bit_identical'] else 'DIFF':>5}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1e5 steps, median of 3, not saved")
    args = ap.parse_args(argv)
    steps, repeats = (100_000, 3) if args.quick else (500_000, 7)
    result = {"date": _dt.datetime.now().isoformat(timespec="seconds"),
              "machine": machine_info(), "steps": steps, "repeats": repeats, "cases": {}}
    for case in ("fig9", "dry"):
        result["cases"][case] = measure(case, steps, repeats)
        print("\n".join(report(case, result["cases"][case])))
    if not args.quick:
        RESULTS.write_text(json.dumps(result, indent=2) + "\n")
        print(f"\nwritten {RESULTS.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
