"""The C anchor of the speed benchmarks (issue 12, item 1): the generated equations in plain C.

The numba kernels in ``generated/`` are printed by :mod:`pipsym.derive.emit` from the SymPy
first-order system of a variant, after common-subexpression elimination. This module prints the
*same* CSE'd expressions -- it calls the emitter's own ``_function_body`` (unpacking of ``y`` and
``p``, ``sympy.cse`` with the emitter's options, one assignment per temporary) with a C printer
instead of the numba printer -- and wraps them in the classical RK4 loop that
:func:`benchmarks.loops.rk4_loop` runs in numba, statement for statement:

``k1 = f(t, y); k2 = f(t + h/2, y + h/2 k1); k3 = f(t + h/2, y + h/2 k2); k4 = f(t + h, y + h k3);
y += h/6 (k1 + 2 (k2 + k3) + k4)``, with ``t = t0 + i h``.

Numerics. The C printer reuses the numba printer's number literals (``repr`` of the double) and
mirrors its special forms (``x**2`` as ``x*x``, ``x**-1`` as ``1.0/x``, small integer powers as
the same products, ``sqrt``, ``sign`` and ``Heaviside`` as branches), so every operation is the
same IEEE operation in the same order. The library is built with ``gcc -O3 -march=native
-ffp-contract=off -fno-math-errno``: no fast-math (no reassociation), no fused multiply-add
contraction (numba/LLVM does not contract either), and no ``errno`` for ``sqrt`` (numba's
``math.sqrt`` is LLVM's ``sqrt`` intrinsic, which sets no ``errno``; the value is the same,
correctly rounded). ``sin``/``cos``/``atan2`` are glibc's, as for numba; gcc fuses ``sin(a)``,
``cos(a)`` into one ``sincos`` call, and so does LLVM for the kernel, whose emitter puts the two
side by side (glibc's ``sincos`` returns the values of its ``sin`` and ``cos``). So the C and
numba RK4 agree bit for bit or to rounding (tests/test_c_anchor.py).

Caching. Deriving the SymPy system takes about 10 s per variant, compiling about 1 s. The C
source is cached under ``benchmarks/build/`` (git-ignored) by a key made of the generated
kernel's stamps (model, generator and body hashes: they identify the SymPy expressions, and
``pipsym derive --check`` keeps them fresh), the SymPy version and this file's own hash; the
shared library by the SHA-256 of the C source, the compiler flags and ``gcc --version``.

Usage::

    from benchmarks.c_anchor import load_anchor
    anchor = load_anchor("pip_viv")
    y = anchor.rk4(y0, p, t0=0.0, dt=2e-3, n=10**6)      # state after n steps
    dy = anchor.rhs(0.0, y0, p)
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
BUILD_DIR = Path(os.environ.get("PIPSYM_C_ANCHOR_DIR", HERE / "build" / "c_anchor"))
CFLAGS = ("-O3", "-march=native", "-ffp-contract=off", "-fno-math-errno", "-std=gnu11",
          "-shared", "-fPIC")

#: gcc flags that keep ``sin(a)`` and ``cos(a)`` two libm calls (no ``sincos`` fusion).
NO_SINCOS = ("-fno-builtin-sin", "-fno-builtin-cos")
_INLINE = "inline __attribute__((always_inline))"
_CALLED = "__attribute__((noinline))"


__all__ = ["BUILD_DIR", "CFLAGS", "NO_SINCOS", "CAnchor", "c_source", "gcc_available",
           "kernel_key", "load_anchor"]


def gcc_available() -> bool:
    """Whether ``gcc`` is on the PATH."""
    return shutil.which("gcc") is not None


def _c_printer():
    """A SymPy C99 printer whose output matches :class:`pipsym.derive.printer.KernelPrinter`."""
    import sympy as sp
    from pipsym.derive.printer import INTEGER_POWERS, KernelPrinter, integer_power
    from sympy.printing.c import C99CodePrinter

    class AnchorPrinter(C99CodePrinter):
        """C99 with the numba printer's literals and special forms (same IEEE operations)."""

        # The numba printer's loads of y[i] and p[k] and number literals, verbatim.
        load = KernelPrinter.load
        _print_Rational = KernelPrinter._print_Rational
        _print_Integer = KernelPrinter._print_Integer
        _print_Float = KernelPrinter._print_Float

        def _print_Pow(self, expr, rational=False):
            base, exp = expr.args
            b = self._print(base)
            if exp == 2:
                return f"(({b})*({b}))"
            if exp == -1:
                return f"(1.0/({b}))"
            if exp == sp.S.Half:
                return f"sqrt({b})"
            if exp == -sp.S.Half:
                return f"(1.0/sqrt({b}))"
            if exp in INTEGER_POWERS:
                return integer_power(b, int(exp))
            return f"pow({b}, {self._print(exp)})"

        def _print_sign(self, expr):
            x = self._print(expr.args[0])
            return f"(({x}) > 0 ? 1.0 : (({x}) < 0 ? -1.0 : 0.0))"

        def _print_Heaviside(self, expr):
            x = self._print(expr.args[0])
            h0 = expr.args[1] if len(expr.args) > 1 else sp.S.Half
            return f"(({x}) > 0 ? 1.0 : (({x}) == 0 ? {self._print(sp.Float(h0))} : 0.0))"

        def _print_Piecewise(self, expr):
            # One line (the statement rewriting below works line by line).
            text = self._print(expr.args[-1].expr)
            if expr.args[-1].cond != sp.true:
                text = "NAN"
            for e, c in reversed(expr.args[:-1]):
                text = f"(({self._print(c)}) ? ({self._print(e)}) : ({text}))"
            return text

        def _print_Exp1(self, expr):
            return "M_E"

        def _print_Pi(self, expr):
            return "M_PI"

    return AnchorPrinter()


def _c_statements(body: str) -> str:
    """Turn the emitter's ``name = expr`` lines into C declarations and stores."""
    lines = []
    for line in body.splitlines():
        target, expr = (s.strip() for s in line.split(" = ", 1))
        if target.startswith("out["):
            lines.append(f"    {target} = {expr};")
        else:
            lines.append(f"    const __auto_type {target} = {expr};")
    return "\n".join(lines)


_TEMPLATE = """\
/* C anchor for the pipsym kernel {variant!s}: the generated rhs, printed by SymPy's C printer
   from the same CSE'd expressions, in the RK4 loop of benchmarks/loops.py. GENERATED by
   benchmarks/c_anchor.py (model hash {model_hash}). */
#include <math.h>

#define N_STATES {n}

static {inline} void
rhs(const double t, const double *restrict y, const double *restrict p, double *restrict out)
{{
{body}
}}

void anchor_rhs(double t, const double *y, const double *p, double *out)
{{
    rhs(t, y, p, out);
}}

/* n classical RK4 steps from (t0, y); y is overwritten with the final state. */
void anchor_rk4(double t0, double *restrict y, const double *restrict p, double dt, long n)
{{
    double k1[N_STATES], k2[N_STATES], k3[N_STATES], k4[N_STATES], tmp[N_STATES];
    const double h2 = 0.5 * dt;
    const double h6 = dt / 6.0;
    for (long i = 0; i < n; ++i) {{
        const double t = t0 + (double)i * dt;
        rhs(t, y, p, k1);
        for (int j = 0; j < N_STATES; ++j) tmp[j] = y[j] + h2 * k1[j];
        rhs(t + h2, tmp, p, k2);
        for (int j = 0; j < N_STATES; ++j) tmp[j] = y[j] + h2 * k2[j];
        rhs(t + h2, tmp, p, k3);
        for (int j = 0; j < N_STATES; ++j) tmp[j] = y[j] + dt * k3[j];
        rhs(t + dt, tmp, p, k4);
        for (int j = 0; j < N_STATES; ++j) y[j] += h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
    }}
}}
"""


def _derive_c_source(variant: str, model_hash: str) -> str:
    """Derive ``variant`` with SymPy and print its rhs as C (about 10 s)."""
    from pipsym.derive import build_variant, first_order
    from pipsym.derive.bodies import _function_body

    fo = first_order(build_variant(variant))
    n = len(fo.states)
    body = _function_body(list(fo.f), [f"out[{i}]" for i in range(n)], fo.states, fo.params,
                          fo.tau, _c_printer())
    return _TEMPLATE.format(variant=variant, model_hash=model_hash, n=n, inline="{inline}",
                            body=_c_statements(body))


def kernel_key(variant: str) -> tuple[str, object]:
    """A key identifying the SymPy expressions behind a generated kernel, and the module."""
    import sympy as sp
    from pipsym.derive.emit import read_stamp

    module = importlib.import_module(f"pipsym.generated.{variant}")
    stamp = read_stamp(Path(module.__file__).read_text(encoding="utf-8"))
    h = hashlib.sha256(Path(__file__).read_bytes())
    for part in (variant, sp.__version__, stamp["model"], stamp["generator"], stamp["body"]):
        h.update(str(part).encode())
    return h.hexdigest()[:16], module


def c_source(variant: str, inline: bool = True) -> str:
    """The C translation unit of the anchor for a shipped variant (cached under BUILD_DIR);
    ``inline=False``: the rhs a called (``noinline``) function."""
    key, module = kernel_key(variant)
    path = BUILD_DIR / f"{variant}-{key}.c"
    if not path.is_file():
        BUILD_DIR.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(_derive_c_source(variant, module.MODEL_HASH[:16]), encoding="utf-8")
        tmp.replace(path)
    return path.read_text(encoding="utf-8").replace("{inline}", _INLINE if inline else _CALLED)


def _gcc_version() -> str:
    return subprocess.run(["gcc", "--version"], capture_output=True, text=True,
                          check=True).stdout.splitlines()[0]


def _compile(source: str, name: str, extra: tuple[str, ...] = ()) -> Path:
    """Compile ``source`` into a shared library cached by content hash; return its path."""
    if not gcc_available():
        raise RuntimeError("the C anchor needs gcc on the PATH (Debian: apt-get install gcc)")
    flags = (*CFLAGS, *extra)
    h = hashlib.sha256(source.encode())
    h.update(" ".join(flags).encode())
    h.update(_gcc_version().encode())
    lib = BUILD_DIR / f"{name}-{h.hexdigest()[:16]}.so"
    if lib.is_file():
        return lib
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    src = lib.with_suffix(".c")
    src.write_text(source, encoding="utf-8")
    tmp = lib.with_suffix(f".{os.getpid()}.tmp")
    proc = subprocess.run(["gcc", *flags, "-o", str(tmp), str(src), "-lm"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"gcc failed on {src}:\n{proc.stderr[-4000:]}")
    tmp.replace(lib)
    return lib


_DP = ctypes.POINTER(ctypes.c_double)


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_DP)


@dataclass
class CAnchor:
    """The compiled C anchor of one variant.

    Attributes
    ----------
    variant : str
        The shipped variant it was printed from.
    n_states, n_params : int
        Sizes of ``y`` and ``p``.
    library : pathlib.Path
        The shared library.
    """

    variant: str
    n_states: int
    n_params: int
    library: Path

    def __post_init__(self) -> None:
        self._lib = ctypes.CDLL(str(self.library))
        self._lib.anchor_rhs.argtypes = [ctypes.c_double, _DP, _DP, _DP]
        self._lib.anchor_rhs.restype = None
        self._lib.anchor_rk4.argtypes = [ctypes.c_double, _DP, _DP, ctypes.c_double,
                                         ctypes.c_long]
        self._lib.anchor_rk4.restype = None

    def _args(self, y: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        y = np.array(y, dtype=np.float64, copy=True).ravel()
        p = np.ascontiguousarray(p, dtype=np.float64).ravel()
        if y.size != self.n_states or p.size != self.n_params:
            raise ValueError(f"{self.variant}: y needs {self.n_states} entries and p "
                             f"{self.n_params}, got {y.size} and {p.size}")
        return y, p

    def rhs(self, t: float, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        """dy/dtau at one point (C)."""
        y, p = self._args(y, p)
        out = np.empty(self.n_states)
        self._lib.anchor_rhs(float(t), _ptr(y), _ptr(p), _ptr(out))
        return out

    def rk4(self, y0: np.ndarray, p: np.ndarray, t0: float, dt: float, n: int) -> np.ndarray:
        """The state after ``n`` classical RK4 steps of size ``dt`` from ``(t0, y0)`` (C)."""
        y, p = self._args(y0, p)
        self._lib.anchor_rk4(float(t0), _ptr(y), _ptr(p), float(dt), int(n))
        return y


def load_anchor(variant: str, inline: bool = True, sincos: bool = True) -> CAnchor:
    """Build (or load from the cache) the C anchor of a shipped variant.

    Parameters
    ----------
    variant : str
        A shipped variant (``pipsym.generated.<variant>``).
    inline : bool
        Inline the rhs into the RK4 loop (the anchor). ``False`` keeps it a called function
        (``noinline``), as the numba kernel is for the numba loop: gcc can then neither hoist
        the parameter-only work out of the loop nor keep the stages in registers.
    sincos : bool
        Let gcc fuse ``sin(a)``, ``cos(a)`` into one ``sincos`` call (the default).
    """
    source = c_source(variant, inline)
    module = importlib.import_module(f"pipsym.generated.{variant}")
    suffix = ("" if inline else "-called") + ("" if sincos else "-nosincos")
    lib = _compile(source, variant + suffix, () if sincos else NO_SINCOS)
    return CAnchor(variant, int(module.N_STATES), int(module.N_PARAMS), lib)
