# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 4. From SymPy to compiled kernels
#
# The dimensionless first-order system $\mathbf y' = \mathbf f(\tau, \mathbf y, \mathbf p)$ of
# notebook 3 is printed as a Python module of four `numba`-compiled functions, `rhs`, `jac`,
# `events` and `outputs`, plus name tuples and metadata (the kernel contract of
# `docs/ARCHITECTURE.md`). The runtime (`pipsym`) never imports SymPy: it loads these modules.
# This notebook emits a kernel, reads it, times it against `sympy.lambdify`, switches a model
# option, regenerates, and looks at the difference.
#
# The emitter is `pipsym.derive.emit`: `kernel_source(model)` returns the module's text,
# `write_kernel(model, folder)` writes it and `load_kernel(path)` imports it from anywhere.

# %%
import difflib
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import sympy as sp
from pipsym.derive import (
    ModelOptions,
    build_pip_model,
    build_variant,
    first_order,
    kernel_source,
    load_kernel,
    write_kernel,
)
from pipsym.derive.emit import KernelPrinter, read_stamp
from sympy.printing.numpy import NumPyPrinter

import pipsym
from pipsym.integrate import integrate
from pipsym.params import paper_groups

# %% [markdown]
# ## 4.1 Emit a kernel and read it
#
# The smallest variant is the single riser, `riser_viv` (6 states). Its source starts with a
# header: what generated it, the model options, the content hashes of the model definition
# and of the generator (so `pipsym derive --check` can tell a stale or hand-edited file), and
# the layout of `y` and `p`:

# %%
riser = build_variant("riser_viv")
src = kernel_source(riser)
header_end = src.index('"""', 3) + 3
print(src[:header_end])

# %% [markdown]
# Then the constants of the contract and the compiled right-hand side. The body unpacks `y` and
# `p` into named locals, computes the common subexpressions once (`sp.cse`, the `c0, c1, ...`
# temporaries) and writes `out` in place, so a call allocates nothing:

# %%
body = src[header_end:]
rhs_start = body.index("@numba.njit")
print(body[:rhs_start].strip())
print()
print("\n".join(body[rhs_start:].splitlines()[:45]))
print("    ...")

# %% [markdown]
# The emitter is deterministic, and the module shipped in `pipsym.generated` is exactly this
# text (that is what `pipsym derive --check` verifies, through the hashes in the header):

# %%
shipped = Path(pipsym.load("riser_viv").module.__file__).read_text(encoding="utf-8")
assert kernel_source(riser) == src, "kernel_source must be deterministic"
stamp = read_stamp(shipped)
print("model hash in the shipped header:", stamp["model"][:16], "...")
print("fresh model hash:                ", riser.fingerprint()[:16], "...")
assert shipped == src, "generated/riser_viv.py is stale: run `pipsym derive`"
print("generated/riser_viv.py == kernel_source(build_variant('riser_viv'))")

# %% [markdown]
# ### Branches, not `np.select`
#
# The contact and friction laws are `Piecewise`. `lambdify`'s NumPy printer turns them into
# `numpy.select` over arrays, which numba cannot compile inside a scalar kernel. The project's
# `KernelPrinter` prints them as conditional expressions, which numba compiles to real branches;
# the friction law of notebook 2, both ways:

# %%
v, mu0, V_st = sp.symbols("v mu0 V_st", real=True)
mu = sp.Piecewise((mu0 * v / V_st, sp.Abs(v) <= V_st), (mu0 * sp.sign(v), True))
print("KernelPrinter:  ", KernelPrinter().doprint(mu))
print("lambdify/numpy: ", NumPyPrinter().doprint(mu))

# %% [markdown]
# ## 4.2 Timing: the compiled kernel against `lambdify`
#
# Take the dry PIP (`pip_dry`, 10 states, contact and friction). We lambdify its right-hand
# side `first_order(model).f` twice: with the default NumPy printer, and with the scalar `math`
# module and `cse=True` (the same common-subexpression elimination the emitter uses), the
# fastest `lambdify` target for one point at a time. Then we time one evaluation at a contact
# state against the kernel's `rhs`.

# %%
dry = build_variant("pip_dry")
fo = first_order(dry)
args = (fo.tau, fo.states, fo.params)
f_numpy = sp.lambdify(args, list(fo.f))
f_math = sp.lambdify(args, list(fo.f), modules="math", cse=True)

kd = pipsym.load("pip_dry")
g = paper_groups("pip_dry", Ur=0.0, mu0=0.2, drive=1.04)
p = g.to_array()
y = np.zeros(kd.n_states)
y[kd.state_names.index("x_d")] = g.R_0 + 1e-4  # in contact
y[kd.state_names.index("dpsi")] = g.Omega_0  # turning: slipping
out = np.empty(kd.n_states)
kd.rhs(0.0, y, p, out)  # compiled (or loaded from numba's cache) on first call
y_list, p_list = y.tolist(), p.tolist()
assert np.allclose(out, f_math(0.0, y_list, p_list), rtol=1e-12, atol=1e-12)
assert np.allclose(out, np.array(f_numpy(0.0, y, p), dtype=float), rtol=1e-12, atol=1e-12)


def per_call(fn, n):
    start = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - start) / n


t_kernel = per_call(lambda: kd.rhs(0.0, y, p, out), 20_000)
t_math = per_call(lambda: f_math(0.0, y_list, p_list), 2_000)
t_numpy = per_call(lambda: f_numpy(0.0, y, p), 200)
print(f"kernel rhs, called from Python:  {t_kernel * 1e6:8.2f} us")
print(f"lambdify (math, cse=True):       {t_math * 1e6:8.2f} us   ({t_math / t_kernel:.0f}x)")
print(f"lambdify (numpy, default):       {t_numpy * 1e6:8.2f} us   ({t_numpy / t_kernel:.0f}x)")

# %% [markdown]
# Called from Python, most of the kernel's time is the call itself (argument checking and
# unboxing). Inside the compiled integrator the call is a plain function call; a short run of
# `pipsym.integrate.integrate` shows the real cost per right-hand-side evaluation (the run also
# evaluates the events and outputs at every step):

# %%
run = integrate(kd, y, p, (0.0, 50.0), method="rk4", dt=1e-3, every=100)
start = time.perf_counter()
run = integrate(kd, y, p, (0.0, 50.0), method="rk4", dt=1e-3, every=100)
elapsed = time.perf_counter() - start
per_eval = elapsed / run.n_rhs
print(f"{run.n_steps} RK4 steps, {run.n_rhs} rhs evaluations in {elapsed * 1e3:.1f} ms: "
      f"{per_eval * 1e9:.0f} ns per evaluation, integrator and observers included")
print(f"that is {t_math / per_eval:.0f}x faster than the best lambdify called from a Python loop")

# %% [markdown]
# ## 4.3 Switch a model option, regenerate, compare
#
# The model options of `MODEL.md` section 6 are build-time switches of `build_pip_model`. Take
# **E6**: the contact normal $(\cos\chi, \sin\chi)$ is $(O_d - O_r)/\Gamma$ (a unit vector, our
# default) or $(O_d - O_r)/R_0$ as (16) prints. We build a dry PIP with the literal form, write
# its kernel into a temporary folder and load it from there:

# %%
model_e6 = build_pip_model("pip_dry_e6", flow=False, options=ModelOptions(normal="literal"))
folder = Path(tempfile.mkdtemp(prefix="pipsym_kernels_"))
start = time.perf_counter()
path = write_kernel(model_e6, folder)
print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
k_e6 = pipsym.load(load_kernel(path))  # wrap the module in the runtime's Kernel interface
print(k_e6.name, k_e6.options)

# %% [markdown]
# What changed? In the model, the normal velocity (and with it the normal force, the slip
# velocity and the force components) now divides by the gap $R_0$ instead of the distance
# $\Gamma$ (dimensionless, from each model's own scaling):

# %%
def scaled_output(model, name):
    q = next(o for o in model.outputs if o.name == name)
    return model.scaling.apply(q.expr, q.scale)


for model in (dry, model_e6):
    print(f"{model.name:11s} v_n =", scaled_output(model, "v_n"))

# %% [markdown]
# In the generated source, the common subexpressions are renumbered, so a line diff of the two
# `rhs` bodies is long; the lines that mention the gap show the change (in the default the gap
# enters only the penetration $\Delta = \Gamma - R_0$; in the literal form also as a divisor):

# %%
def rhs_lines(text):
    start = text.index("def rhs(")
    return text[start:text.index("@numba.njit", start)].splitlines()


default_src = Path(kd.module.__file__).read_text(encoding="utf-8")
diff = list(difflib.unified_diff(rhs_lines(default_src), rhs_lines(path.read_text()),
                                 "pip_dry (unit normal)", "pip_dry_e6 (literal)", n=0,
                                 lineterm=""))
print(f"{len(diff)} diff lines; those that mention R_0:")
changed = [line for line in diff if "R_0" in line and not line.startswith(("+++", "---"))]
print("\n".join(line[:140] for line in changed))

# %% [markdown]
# At a contact state the two kernels disagree in proportion to the penetration: the literal
# "unit" vector has length $\Gamma/R_0 = 1 + \Delta/R_0$, so the normal force's components,
# and the normal and slip velocities built from it, are off by that factor. Out of contact
# ($\Delta < 0$) the contact force is zero either way:

# %%
acc = slice(5, 10)
print(" Delta/R_0   |rhs_e6 - rhs| / |rhs| (accelerations)")
for rel in (-0.1, 1e-4, 1e-3, 1e-2, 5e-2):
    yc = y.copy()
    yc[kd.state_names.index("x_d")] = g.R_0 * (1 + rel)
    a, b = kd.eval_rhs(0.0, yc, p)[acc], k_e6.eval_rhs(0.0, yc, p)[acc]
    print(f"{rel:10.0e}   {np.linalg.norm(b - a) / np.linalg.norm(a):.3e}")

# %% [markdown]
# The difference grows like $\Delta/R_0$ and vanishes out of contact: to first order in the
# penetration the two forms agree, which is why E6 is an option, not a bug fix. Whether it
# matters for the paper's results is a question for the simulations (notebook 5).
#
# ### E14 with the shipped kernels
#
# The other contact option, **E14** (clip a tensile normal force), ships as `pip_viv_e14`. At a
# state where the pipes separate fast while still overlapping, (14) gives a tensile force that
# pulls the drill string back towards the wall; the clipped kernel gives none:

# %%
kv, kv14 = pipsym.load("pip_viv"), pipsym.load("pip_viv_e14")
gv = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=1.04)
ys = np.zeros(kv.n_states)
ys[kv.state_names.index("x_d")] = gv.R_0 + 1e-3
ys[kv.state_names.index("dx_d")] = -5.0  # separating
ys[kv.state_names.index("q")] = 2.0
for k in (kv, kv14):
    o = k.eval_outputs(0.0, ys, gv.to_array())
    r = k.eval_rhs(0.0, ys, gv.to_array())
    print(f"{k.name:12s} f_n = {o['f_n']:8.3f}   x_d'' = {r[kv.state_names.index('dx_d')]:8.3f}"
          f"   x_r'' = {r[kv.state_names.index('dx_r')]:8.3f}")

# %% [markdown]
# **Summary.** A kernel is plain, readable Python generated from the model; its header ties it to
# the model definition and the generator. Called from Python it is already faster than the best
# `lambdify` (and far faster than the default NumPy one), and inside the compiled integrator,
# where the runs happen, an evaluation costs a fraction of a microsecond. A model option is one
# keyword of `build_pip_model` plus `write_kernel`/`load_kernel` away. The registered variants
# live in `derive/models/variants.py`; `pipsym derive` regenerates them all.

# %% [markdown]
# ## 4.6 Any model: declared in a few lines
#
# The PIP model is itself *declared* (`derive/models/pip.py`) with the builder
# `pipsym.derive.Model`, and so can any other system: coordinates, $T$, $U$, $D$, generalized
# forces (Piecewise contact and friction allowed), auxiliary equations, parameters with
# defaults and ranges, outputs, events and the drive. The forced Duffing oscillator of
# `examples/duffing.py` goes through the same Lagrange engine, emitter and runtime; its kernel
# carries `events_jac`/`events_dt` (switching-function gradients, for saltation matrices) and
# `METADATA` like every kernel.

# %%
from pipsym.derive import derive_model

examples = Path(pipsym.__file__).resolve().parent.parent / "examples"  # in a source checkout
duffing = pipsym.load(derive_model(examples / "duffing.py", folder))
print(duffing.param_names, duffing.default_params)
print("drive:", duffing.drive)
r = pipsym.simulate(duffing, {"Omega": 1.2}, t_end=200.0, t_transient=150.0, method="dopri5")
print(f"steady amplitude of x at Omega = 1.2: {r.amplitude('x'):.4f}")

# %%
shutil.rmtree(folder, ignore_errors=True)  # the temporary kernel folder of 4.3
