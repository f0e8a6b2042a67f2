"""Where the bare numba RK4 loop loses against the C anchor (issue 12: "show where the time goes").

Run from the repository root::

    python benchmarks/bench_limit.py

Five versions of the same RK4 loop over the same equations (Fig. 9 case, pip_viv,
dt = 2e-3), timed round-robin (CPU time, median of 7), all bit-identical to each other:

1. the C anchor (gcc -O3, benchmarks/c_anchor.py);
2. the same C without gcc's ``sin``/``cos`` builtins (``-fno-builtin-sin -fno-builtin-cos``):
   gcc otherwise fuses the kernel's ``sin(psi)`` and ``cos(psi)`` into one ``sincos`` call;
3. the generated numba rhs in the bare numba loop (benchmarks/loops.py);
4. the same rhs with ``sin(psi), cos(psi)`` computed by one call of libm's ``sincos`` (a
   numba intrinsic, see :func:`sincos_source`), still called through the loop's argument;
5. that rhs inlined into a loop compiled for it (``inline="always"``).

It also counts the ``sincos``/``sin``/``cos`` call sites in the C library's machine code
(objdump). The rewritten kernels are written to a temporary folder; ``generated/`` is not
touched.
"""

from __future__ import annotations

import importlib
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import c_anchor as ca  # noqa: E402
from common import case_inputs, median_times  # noqa: E402
from loops import rk4_loop  # noqa: E402

_SINCOS = '''
import ctypes
import ctypes.util

import llvmlite.binding as llb
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

llb.load_library_permanently(ctypes.util.find_library("m"))


@intrinsic
def sincos(typingctx, x):
    """(sin x, cos x) by one call of libm's sincos (what gcc emits for the C anchor)."""
    sig = types.UniTuple(types.float64, 2)(types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fnty = ir.FunctionType(ir.VoidType(), [d, d.as_pointer(), d.as_pointer()])
        fn = builder.module.globals.get("sincos") or ir.Function(builder.module, fnty, "sincos")
        s = cgutils.alloca_once(builder, d)
        c = cgutils.alloca_once(builder, d)
        builder.call(fn, [args[0], s, c])
        return context.make_tuple(builder, signature.return_type,
                                  [builder.load(s), builder.load(c)])

    return sig, codegen
'''


def sincos_source(inline: bool) -> str:
    """The generated pip_viv rhs with ``sin(psi)``, ``cos(psi)`` from one ``sincos`` call, and
    (with ``inline``) an RK4 loop compiled around it."""
    module = importlib.import_module("pipsym.generated.pip_viv")
    src = Path(module.__file__).read_text()
    a = src.index("\ndef rhs(")
    body = src[a:src.index("\n@numba.njit", a)]
    lines = [ln for ln in body.splitlines() if "math.cos(psi)" not in ln]
    sin_line = next(ln for ln in lines if "math.sin(psi)" in ln)
    cos_name = next(ln for ln in body.splitlines() if "math.cos(psi)" in ln).split("=")[0].strip()
    sin_name = sin_line.split("=")[0].strip()
    lines[lines.index(sin_line)] = f"    {sin_name}, {cos_name} = sincos(psi)"
    opts = "error_model='numpy'" + (", inline='always'" if inline else "")
    out = f"import math\n\nimport numba\nimport numpy as np\n\nfrom _sincos import sincos\n\n\n" \
          f"@numba.njit({opts})" + "\n".join(lines) + "\n"
    if inline:
        loop = Path(HERE / "loops.py").read_text()
        i = loop.index("@numba.njit\ndef rk4_loop")
        j = loop.index("@numba.njit\ndef rk4_trajectory")
        out += "\n\n" + loop[i:j].replace("def rk4_loop(rhs, t0", "def rk4_inlined(t0")
    return out


def _c_variant(source: str, extra: list[str], folder: Path) -> ca.CAnchor:
    src = folder / "anchor.c"
    src.write_text(source)
    lib = folder / f"anchor{len(extra)}.so"
    subprocess.run(["gcc", *ca.CFLAGS, *extra, "-o", str(lib), str(src), "-lm"], check=True)
    return ca.CAnchor("pip_viv", 12, 27, lib)


def _calls(lib: Path) -> dict:
    asm = subprocess.run(["objdump", "-d", str(lib)], capture_output=True, text=True).stdout
    return {f: sum(f"<{f}@plt>" in ln for ln in asm.splitlines() if "call" in ln)
            for f in ("sincos", "sin", "cos")}


def main() -> int:
    variant, p, y0, dt = case_inputs("fig9")
    module = importlib.import_module(f"pipsym.generated.{variant}")
    n = 500_000
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "_sincos.py").write_text(_SINCOS)
        (folder / "rhs_sincos.py").write_text(sincos_source(False))
        (folder / "rk4_inlined.py").write_text(sincos_source(True))
        sys.path.insert(0, tmp)
        rhs_sc = importlib.import_module("rhs_sincos").rhs
        rk4_inl = importlib.import_module("rk4_inlined").rk4_inlined
        source = ca.c_source(variant)
        c_fused = ca.load_anchor(variant)
        c_plain = _c_variant(source, ["-fno-builtin-sin", "-fno-builtin-cos"], folder)
        ref = rk4_loop(module.rhs, 0.0, y0, p, dt, 20_000)
        same = all(np.array_equal(ref, y) for y in (
            c_fused.rk4(y0, p, 0.0, dt, 20_000), c_plain.rk4(y0, p, 0.0, dt, 20_000),
            rk4_loop(rhs_sc, 0.0, y0, p, dt, 20_000), rk4_inl(0.0, y0, p, dt, 20_000)))
        jobs = {
            "C anchor (gcc fuses sin, cos into sincos)": lambda: c_fused.rk4(y0, p, 0.0, dt, n),
            "C, -fno-builtin-sin/cos (no fusion)": lambda: c_plain.rk4(y0, p, 0.0, dt, n),
            "numba: generated rhs, bare loop": lambda: rk4_loop(module.rhs, 0.0, y0, p, dt, n),
            "numba: rhs with one sincos call": lambda: rk4_loop(rhs_sc, 0.0, y0, p, dt, n),
            "numba: sincos + rhs inlined in the loop": lambda: rk4_inl(0.0, y0, p, dt, n),
        }
        times = median_times(jobs, 7)
        calls = {"C anchor": _calls(c_fused.library), "C no builtins": _calls(c_plain.library)}
    c = times[next(iter(times))]["cpu"][0]
    print(f"bit-identical states after 2e4 steps: {same}")
    print(f"{'per RK4 step (CPU, median of 7)':<44} {'ns':>7} {'x C':>6}")
    for k, v in times.items():
        print(f"{k:<44} {1e9 * v['cpu'][0] / n:7.0f} {v['cpu'][0] / c:6.2f}")
    print(f"libm call sites in the C library (the RK4 loop with 4 inlined rhs, and anchor_rhs):"
          f" {calls}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
