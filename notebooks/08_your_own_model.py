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
# # 8. Your own model: a Jeffcott rotor with rotor-stator rub
#
# Notebooks 1-7 follow one model, the pipe-in-pipe system. The engine behind them knows no
# model: this notebook brings a new one, from its energies to a λ-map, in the same few steps a
# user would take.
#
# The model is the classic rubbing rotor: a Jeffcott disc (mass $m$, shaft stiffness $k$,
# viscous damping $c$, imbalance $e$, spin speed $\omega$) whirling in a stator with radial
# clearance $h$. The disc centre is at $(X, Y)$, $r = \sqrt{X^2 + Y^2}$. When $r > h$ the
# stator pushes back with a normal force $F_n = k_s (r - h)$ and rubs with a Coulomb friction
# $\mu F_n$ opposing the slip velocity of the contact point,
# $v = (X \dot Y - Y \dot X)/r + R\,\omega$ (whirl of the centre plus spin of the disc surface
# of radius $R$), regularized as in the PIP model: $\mu = \mu_0 v / V_{st}$ for
# $|v| \le V_{st}$, $\mu_0\,\mathrm{sign}\,v$ beyond. Two whirls are textbook results:
#
# - **forward synchronous whirl off contact**: the linear response to the imbalance, whirling
#   at the spin speed, of amplitude $e\,\Omega^2 / \sqrt{(1 - \Omega^2)^2 + (2\zeta\Omega)^2}$
#   (in units where $\Omega = \omega/\omega_n$, $\zeta = c / (2 m \omega_n)$);
# - **backward whirl in contact (dry whip)**: the disc rolls on the stator without slip,
#   $v = 0$, so the whirl speed is $\dot\chi = -R\,\omega / r$: backward, and $R/h$ times
#   faster than the spin.
#
# Steps: declare the model (§8.1), derive its kernel (§8.2), simulate both whirls (§8.3), sweep
# the spin speed (§8.4), map the largest Lyapunov exponent over two parameters (§8.5), and
# bring the same system in from `sympy.physics.mechanics` (§8.6).

# %%
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import Math, display
from pipsym.derive import Model, Param, derive_model

import pipsym
from pipsym import sweep
from pipsym.kernels import load

START = time.monotonic()
OUT = Path(tempfile.mkdtemp(prefix="pipsym_nb08_"))  # the kernels of this notebook go here

# %% [markdown]
# ## 8.1 The model in a few lines
#
# A `pipsym.derive.Model` takes the generalized coordinates, $T$, $U$ and the Rayleigh
# dissipation $D$, the generalized forces (here the imbalance and the contact, `Piecewise`
# allowed), the parameters with their defaults and allowed ranges, outputs and events.
# `scale` makes it dimensionless the way §2.4 of the paper does for the PIP: lengths in units
# of the clearance $h$, time $\tau = \omega_n t$, and every dimensional constant replaced by a
# dimensionless group; the reference mass, length and rate must cancel (a leftover symbol is
# an error naming it). This is `examples/jeffcott_rub.py`, the file the test suite derives.

# %%
m, k, c, k_s, e, h, R, w, V_st, w_n = sp.symbols("m k c k_s e h R w V_st omega_n", positive=True)
model = Model("jeffcott_rub", description="Jeffcott rotor with rotor-stator rub and regularized "
              "Coulomb friction, scaled by the clearance and omega_n (tau = omega_n t).")
(X, dX), (Y, dY) = model.coordinates("X Y", length=h)
Omega, zeta, kappa, e_star, R_star, mu0, v_st = model.parameters(
    Omega=Param(0.5, (0.0, None)), zeta=Param(0.05, (0.0, None)), kappa=Param(50.0, (0.0, None)),
    e_star=Param(0.1, (0.0, None)), R_star=Param(10.0, (0.0, None)),
    mu0=Param(0.2, (0.0, None)), v_st=Param(0.01, (1e-9, None)))
r = sp.sqrt(X**2 + Y**2)
v = (X * dY - Y * dX) / r + R * w  # slip velocity of the contact point
mu = sp.Piecewise((mu0 * v / V_st, sp.Abs(v) <= V_st), (mu0 * sp.sign(v), True))
F_n = sp.Piecewise((k_s * (r - h), r - h >= 0), (0, True))
model.T = m * (dX**2 + dY**2) / 2
model.U = k * (X**2 + Y**2) / 2
model.D = c * (dX**2 + dY**2) / 2
F_X = m * e * w**2 * sp.cos(w * model.t) - F_n * (X - mu * Y) / r  # imbalance, contact
F_Y = m * e * w**2 * sp.sin(w * model.t) - F_n * (Y + mu * X) / r
model.force(X, F_X)
model.force(Y, F_Y)
model.event("contact", r - h >= 0, scale=h)
model.event("slip", sp.Abs(v) - V_st >= 0, scale=h * w_n)
model.output("Gamma", r, scale=h)
model.output("dchi", (X * dY - Y * dX) / r**2, scale=w_n)
model.output("v_slip", v, scale=h * w_n)
model.output("f_n", F_n, scale=k * h)
model.drive(Omega)
model.default_state = {"X": 0.05}  # off the centre, where the whirl angle is undefined
model.scale(rate=w_n, references=(m, h, w_n), replace={
    k: m * w_n**2, c: 2 * zeta * m * w_n, k_s: kappa * m * w_n**2, e: e_star * h, R: R_star * h,
    w: Omega * w_n, V_st: v_st * h * w_n})

# %% [markdown]
# `build()` runs Lagrange's equations, $\frac{d}{dt}\frac{\partial T}{\partial \dot q} -
# \frac{\partial T}{\partial q} + \frac{\partial D}{\partial \dot q} + \frac{\partial U}{\partial
# q} = F$ (the paper's eq. (4)), into $M\ddot q + C\dot q + K q = Q$. For this model they must be
# $M = m I$, $C = c I$, $K = k I$ and $Q$ the declared forces:

# %%
definition = model.build()
system = definition.system
display(Math(r"M = " + sp.latex(system.M) + r",\; C = " + sp.latex(system.C)
             + r",\; K = " + sp.latex(system.K)))
display(Math(r"Q_X = " + sp.latex(system.Q[0])))
assert system.M == m * sp.eye(2) and system.C == c * sp.eye(2) and system.K == k * sp.eye(2)
assert sp.simplify(system.Q[0] - F_X) == 0 and sp.simplify(system.Q[1] - F_Y) == 0

# %% [markdown]
# ## 8.2 The kernel
#
# `derive_model` emits the stamped numba module (`pipsym derive --model my_model.py --out
# my_kernels/` is the same from the shell). Its header says what it is, with the hashes that
# `pipsym derive --check` compares, and the layout of `y` and `p`:

# %%
t0 = time.monotonic()
path = derive_model(model, OUT)
print(f"derived {path.name} in {time.monotonic() - t0:.1f} s\n")
src = path.read_text(encoding="utf-8")
print(src[: src.index('"""', 3) + 3])

# %% [markdown]
# The kernel is an ordinary module: `pipsym.kernels.load` reads its contract (names, `METADATA`
# with the declared defaults, ranges and drive). As a check independent of the derivation, its
# right-hand side must equal the dimensionless equations written out by hand,
#
# $$x'' + 2\zeta x' + x = e^*\Omega^2\cos\Omega\tau - f_n\,\frac{x - \mu y}{\Gamma},\qquad
#   y'' + 2\zeta y' + y = e^*\Omega^2\sin\Omega\tau - f_n\,\frac{y + \mu x}{\Gamma},$$
#
# $f_n = \kappa(\Gamma - 1)$ in contact ($\Gamma \ge 1$), $v = (x y' - y x')/\Gamma + R^*\Omega$,
# $\mu = \mu_0 v / v_{st}$ for $|v| \le v_{st}$, $\mu_0\,\mathrm{sign}\,v$ beyond, at random
# states in and out of contact, sticking and slipping:

# %%
kern = load(path)
print(kern.state_names, kern.param_names)
print("defaults:", kern.default_params)
print("drive:", kern.drive, " family:", kern.family)


def by_hand(tau, s, q):
    """The dimensionless Jeffcott rotor with rub, transcribed from the formulas above."""
    x, y, dx, dy = s
    W, z, kap, es, Rs, m0, vs = q
    gam = np.hypot(x, y)
    fn = kap * (gam - 1.0) if gam >= 1.0 else 0.0
    slip = (x * dy - y * dx) / gam + Rs * W
    mu_ = m0 * slip / vs if abs(slip) <= vs else m0 * np.sign(slip)
    ddx = es * W**2 * np.cos(W * tau) - fn * (x - mu_ * y) / gam - 2 * z * dx - x
    ddy = es * W**2 * np.sin(W * tau) - fn * (y + mu_ * x) / gam - 2 * z * dy - y
    return np.array([dx, dy, ddx, ddy])


rng = np.random.default_rng(8)
p_default = np.array([kern.default_params[n] for n in kern.param_names])
for i in range(400):
    s = rng.uniform(-1.5, 1.5, 4)
    if i % 2:  # near the stick band: slip velocity within v_st
        s[3] = (-p_default[4] * p_default[0] * np.hypot(s[0], s[1]) + s[1] * s[2]) / s[0]
    tau = rng.uniform(0, 20)
    np.testing.assert_allclose(kern.eval_rhs(tau, s, p_default), by_hand(tau, s, p_default),
                               rtol=1e-12, atol=1e-12)
print("kernel rhs == the hand-written equations at 400 states")

# %% [markdown]
# ## 8.3 Forward and backward whirl
#
# `pipsym.simulate` runs any kernel: parameters by name over the declared defaults (a name the
# kernel does not have, or a value outside its declared range, is an error naming it).
#
# **Forward whirl off contact.** At $\Omega = 0.5$ with the default imbalance $e^* = 0.1$ the
# linear amplitude is $0.033$ clearances: no contact, and the centre whirls forward at the spin
# speed, $\dot\chi = \Omega$.
#
# **Backward whirl in contact.** Without imbalance and with a stiff stator ($\kappa = 1000$),
# started on the stator with the rolling speed, the disc keeps rolling: the slip velocity
# stays inside the stick band, the whirl speed is $\dot\chi = -R^*\Omega/\Gamma \approx -5$ (ten
# times the spin, backward), and the contact force supplies the centripetal force,
# $f_n = \Gamma(\dot\chi^2 - 1)$ (in units of $k h$).

# %%
W = 0.5
amp_linear = 0.1 * W**2 / np.hypot(1 - W**2, 2 * 0.05 * W)
fwd = pipsym.simulate(kern, {"Omega": W}, y0=[0.0, 0.0, 0.0, 0.0], t_end=200.0,
                      t_transient=150.0, method="dopri5", rtol=1e-9, atol=1e-11)
bwd = pipsym.simulate(kern, {"Omega": W, "e_star": 0.0, "kappa": 1000.0},
                      y0=[1.0, 0.0, 0.0, -10.0 * W], t_end=60.0, t_transient=40.0,
                      method="dopri5", rtol=1e-9, atol=1e-11)
for label, res in (("forward", fwd), ("backward", bwd)):
    print(f"{label:8s}: mean Gamma {res.mean('Gamma'):.5f}, mean whirl speed / Omega "
          f"{res.mean('dchi') / W:+.4f}, max f_n {res.raw.out_max[3]:.3f}, "
          f"{res.raw.n_steps} steps")
assert abs(fwd.mean("Gamma") - amp_linear) < 1e-4 * amp_linear
assert abs(fwd.mean("dchi") - W) < 1e-4 and fwd.raw.out_max[3] == 0.0
gamma_b, dchi_b = bwd.mean("Gamma"), bwd.mean("dchi")
assert bwd.raw.out_min[3] > 0  # in contact all the time
assert abs(dchi_b + 10.0 * W / gamma_b) < 0.01 * 10.0 * W / gamma_b  # rolling: v = 0
assert abs(bwd.mean("f_n") - gamma_b * (dchi_b**2 - 1)) < 0.02 * bwd.mean("f_n")
print(f"linear amplitude {amp_linear:.5f}; rolling whirl speed -R* Omega / Gamma = "
      f"{-10.0 * W / gamma_b:.4f}")

# %%
fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), constrained_layout=True)
circle = np.linspace(0, 2 * np.pi, 200)
for ax, res, title in ((axes[0], fwd, "forward whirl (off contact)"),
                       (axes[1], bwd, "backward whirl (rolling on the stator)")):
    late = res.t >= res.t[-1] - 20.0
    ax.plot(res["X"][late], res["Y"][late], "k", lw=0.8)
    ax.plot(np.cos(circle), np.sin(circle), color="tab:red", lw=1, label="clearance")
    ax.set_aspect("equal")
    ax.set_xlabel("X / h")
    ax.set_ylabel("Y / h")
    ax.set_title(title)
axes[0].legend(loc="upper right", fontsize=8)
for res, label in ((fwd, "forward"), (bwd, "backward")):
    axes[2].plot(res.t - res.t[0], res["dchi"] / W, label=label)
axes[2].axhline(-10.0 / gamma_b, color="grey", ls=":", label=r"$-R^*/\Gamma$")
axes[2].set_xlim(0, 20)
axes[2].set_ylim(-12, 3)
axes[2].set_xlabel(r"$\tau$ in the observation window")
axes[2].set_ylabel(r"whirl speed $\dot\chi / \Omega$")
axes[2].legend(fontsize=8)
plt.show()

# %% [markdown]
# ## 8.4 A sweep of the spin speed: where contact starts
#
# `pipsym.sweep.continuation` steps $\Omega$ up and down, each point starting from the previous
# point's final state (for a driven model the generic family restarts at the same drive phase),
# and stores per point the extrema and means of every state and output. With a larger
# imbalance, $e^* = 0.2$, the linear amplitude reaches the clearance where
# $e^{*2}\Omega^4 = (1 - \Omega^2)^2 + (2\zeta\Omega)^2$, i.e. on $[\Omega_1, \Omega_2]$:

# %%
e_sw, z_sw = 0.2, 0.05
s_roots = np.roots([1 - e_sw**2, 4 * z_sw**2 - 2, 1.0])  # in Omega^2
om1, om2 = np.sqrt(np.sort(s_roots.real))
print(f"the linear whirl touches the stator for {om1:.4f} <= Omega <= {om2:.4f}")


def linear_amplitude(om):
    return e_sw * om**2 / np.hypot(1 - om**2, 2 * z_sw * om)


omegas = np.round(np.arange(0.6, 1.81, 0.05), 2)
run = sweep.RunConfig(transient=100, window=50, method="dopri5", max_poincare=0, spectra=(),
                      options={"rtol": 1e-8, "atol": 1e-10})
t0 = time.monotonic()
ds = sweep.run_sweep(sweep.continuation(kern, "Omega", omegas, fixed={"e_star": e_sw},
                                        start="default", run=run),
                     n_workers=1, progress=False)
print(f"{int(ds['done'].sum())} points in {time.monotonic() - t0:.1f} s")
gmax = ds["out_stats"].sel(output="Gamma", stat="max", seed=0)
contact = ds["out_stats"].sel(output="f_n", stat="max", seed=0) > 0
for d in ("up", "down"):
    on = omegas[contact.sel(direction=d).values]
    print(f"{d:4s}: in contact for Omega in [{on.min():.2f}, {on.max():.2f}]")

# %% [markdown]
# Off contact each point is the linear whirl (checked below to 0.5 %). Going **up**, contact
# starts at the first grid point past $\Omega_1$ as a forward rub; just past resonance the
# whirl reverses into a backward whirl with intermittent contacts (mean whirl speed near
# $-\Omega$), which stays on the stator far beyond $\Omega_2$; further up it jumps to a full
# annular backward rub, the dry whip of §8.3 (with this soft stator, $\kappa = 50$, deep in
# it), rolling: its whirl speed is $-R^*\Omega/\Gamma$. Going **down** from high speed the
# rotor stays on the linear whirl off contact until it meets $\Omega_2$. A hysteresis loop: a
# sweep one way only would miss half of it.

# %%
up, down = contact.sel(direction="up").values, contact.sel(direction="down").values
whirl_ratio = ds["out_stats"].sel(output="dchi", stat="mean", seed=0) / ds["Omega"]
assert omegas[up].min() == omegas[omegas >= om1].min()  # contact starts at Omega_1 going up
assert omegas[down].max() == omegas[omegas <= om2].max()  # ... and ends at Omega_2 going down
assert omegas[up].max() > om2 + 0.2  # the up branch rubs well beyond the linear band
assert (whirl_ratio.sel(direction="up").values[up] < 0).any()  # ... whirling backward
for d, in_contact in (("up", up), ("down", down)):
    off = ~in_contact
    got = gmax.sel(direction=d).values[off]
    np.testing.assert_allclose(got, linear_amplitude(omegas[off]), rtol=5e-3)
last = ds.sel(direction="up", seed=0, Omega=omegas[-1])
g_mean = float(last["out_stats"].sel(output="Gamma", stat="mean"))
dchi_mean = float(last["out_stats"].sel(output="dchi", stat="mean"))
assert float(last["out_stats"].sel(output="Gamma", stat="min")) > 1.0  # full annular rub
assert abs(dchi_mean + 10.0 * omegas[-1] / g_mean) < 0.02 * abs(dchi_mean)  # rolling
print(f"up, Omega = {omegas[-1]}: Gamma = {g_mean:.3f}, whirl speed {dchi_mean:.3f}, "
      f"rolling -R* Omega / Gamma = {-10.0 * omegas[-1] / g_mean:.3f}")

fig = pipsym.plots.sweep_lines(ds, "out_stats", state="Gamma", stat="max",
                               title="Jeffcott rotor with rub: continuation in Omega")
ax = fig.axes[0]
fine = np.linspace(omegas[0], omegas[-1], 400)
ax.plot(fine, linear_amplitude(fine), "k:", lw=1, label="linear whirl (no stator)")
ax.axhline(1.0, color="tab:red", lw=0.8, label="clearance")
ax.axvspan(om1, om2, color="tab:red", alpha=0.08)
ax.set_ylim(0, 3.3)
ax.set_ylabel(r"max $\Gamma = r / h$")
ax.legend(fontsize=7)
plt.show()
fig = pipsym.plots.sweep_lines(ds, "out_stats", state="dchi", stat="mean",
                               title="mean whirl speed (absolute)")
fig.axes[0].axhline(0.0, color="grey", lw=0.6)
fig.axes[0].set_ylabel(r"mean whirl speed $\dot\chi$")
plt.show()

# %% [markdown]
# ## 8.5 A λ-map: the largest Lyapunov exponent over spin speed and friction
#
# Past resonance the rubbing rotor does three things: it stays on the forward whirl with
# intermittent contacts, it falls into dry whip (backward whirl, quasi-periodic with the
# imbalance), or it bounces chaotically. The largest Lyapunov exponent tells them apart:
# $\lambda_1 < 0$ for a stable periodic whirl (off contact it is $-\zeta$, the damping rate of
# the linear rotor), $\lambda_1 \approx 0$ for a quasi-periodic one, $\lambda_1 > 0$ for chaos.
#
# `pipsym.lyapunov` computes it by variational integration: the tangent vector is carried by
# the exact derivative of each DOPRI5 step, jumps by the saltation matrix at every located
# contact or stick-slip switch (from the kernel's `events_jac` and `events_dt`), and is
# renormalized every `renorm_dt` (Benettin); the error bar comes from blocking the correlated
# per-interval rates. Each cell starts on the stator ($\Gamma = 1.05$, whirling forward at the
# spin speed) with $e^* = 0.2$; the mean whirl speed just after the transient labels the regime
# (F: forward, B: backward whirl). Two checks: the row $\Omega = 0.5$, where the rotor falls off
# the stator into the linear whirl, whose exponents are both $-\zeta$; and a second, independent
# estimator, `pipsym.dynamics.two_trajectory` (a reference and a perturbed trajectory, no
# Jacobian, no saltation), at the chaotic cells.

# %%
from pipsym.dynamics import two_trajectory  # noqa: E402

map_omegas = np.array([0.5, 1.5, 2.0, 2.5, 3.0, 3.5])
map_mus = np.array([0.02, 0.05, 0.1])
lam = np.empty((map_omegas.size, map_mus.size))
err = np.empty_like(lam)
whirl = np.empty_like(lam)
T_TR, T_END = 100.0, 500.0
t0 = time.monotonic()
for i, om in enumerate(map_omegas):
    for j, mu_ in enumerate(map_mus):
        cell, start = {"Omega": om, "e_star": 0.2, "mu0": mu_}, [1.05, 0.0, 0.0, 1.05 * om]
        est = pipsym.lyapunov(kern, cell, y0=start, t_end=T_END, t_transient=T_TR,
                              n_exponents=1, method="dopri5", rtol=1e-8, atol=1e-10,
                              renorm_dt=2.0)
        lam[i, j], err[i, j] = est.lambda1, est.stderr[0]
        head = pipsym.simulate(kern, cell, y0=start, t_end=T_TR + 30.0, t_transient=T_TR,
                               method="dopri5", rtol=1e-8, atol=1e-10)
        whirl[i, j] = head.mean("dchi") / om
print(f"{lam.size} exponents in {time.monotonic() - t0:.1f} s")
for i, om in enumerate(map_omegas):
    print(f"Omega = {om:3.1f}: " + "   ".join(
        f"{lam[i, j]:+.3f} +- {err[i, j]:.3f} ({'F' if whirl[i, j] > 0 else 'B'})"
        for j in range(map_mus.size)))
assert np.all(np.abs(lam[0] + 0.05) < 3 * err[0] + 1e-3)  # off contact: lambda1 = -zeta
chaotic = lam > 3 * err
assert chaotic.any(), "no cell with a significantly positive exponent"
for i, j in zip(*np.nonzero(chaotic), strict=True):
    om, mu_ = map_omegas[i], map_mus[j]
    check = two_trajectory(kern, {"Omega": om, "e_star": 0.2, "mu0": mu_},
                           y0=[1.05, 0.0, 0.0, 1.05 * om], t_end=T_END, t_transient=T_TR,
                           renorm_dt=2.0, rtol=1e-8, atol=1e-10)
    print(f"Omega = {om}, mu0 = {mu_}: variational {lam[i, j]:.3f} +- {err[i, j]:.3f}, "
          f"two-trajectory {check.lambda1:.3f} +- {check.stderr:.3f}")
    assert abs(check.lambda1 - lam[i, j]) < 3 * np.hypot(check.stderr, err[i, j])

fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
lim = np.abs(lam).max()
im = ax.pcolormesh(np.arange(map_mus.size + 1) - 0.5, np.arange(map_omegas.size + 1) - 0.5,
                   lam, cmap="RdBu_r", vmin=-lim, vmax=lim)
for i in range(map_omegas.size):
    for j in range(map_mus.size):
        ax.text(j, i, f"{lam[i, j]:+.3f}\n{'F' if whirl[i, j] > 0 else 'B'}"
                + (" chaos" if chaotic[i, j] else ""), ha="center", va="center", fontsize=8)
ax.set_xticks(range(map_mus.size), [f"{v:g}" for v in map_mus])
ax.set_yticks(range(map_omegas.size), [f"{v:g}" for v in map_omegas])
ax.set_xlabel(r"friction coefficient $\mu_0$")
ax.set_ylabel(r"spin speed $\Omega = \omega / \omega_n$")
fig.colorbar(im, label=r"$\lambda_1$ (per unit $\tau$)")
ax.set_title(r"$\lambda_1$ of the rubbing rotor, $e^* = 0.2$")
plt.show()

# %% [markdown]
# What the map shows: with little friction the rotor stays on a forward whirl, stable
# ($\lambda_1 < 0$, from $-\zeta$ off contact towards 0 as the speed grows); with more
# friction it falls into dry whip, a backward whirl that, modulated by the imbalance, is
# quasi-periodic ($\lambda_1 \approx 0$ within its error bar); at some cells in between, where
# forward rubbing and backward whirl compete, it is chaotic ($\lambda_1 > 0$ by several error
# bars, and the two estimators agree). The error bars are those of a 400-unit window: a finer
# map needs longer runs and more cells, which is what `pipsym.sweep` is for: with
# `RunConfig(chaos={"lyapunov": 1})` every point of a `sweep.grid` stores its $\lambda_1$ and
# error bar (variables `lyapunov`, `lyapunov_stderr`), on a process pool or a Dask cluster.

# %% [markdown]
# ## 8.6 The same rotor from `sympy.physics.mechanics`
#
# A PyDy user has the rotor as a particle in a frame, with loads. `Model.mechanics` takes a
# `LagrangesMethod` (or a `KanesMethod`) in place of $T$, $U$, $D$ and the forces. Here the
# system stays dimensional (kernel parameters $m, k, c, k_s, e, h, R, \omega, V_{st}, \mu_0$),
# so that the comparison also tests the engine's scaling: the trajectories must agree after
# $X = h\,x$, $t = \tau / \omega_n$.

# %%
from sympy.physics import mechanics as me  # noqa: E402

Xf, Yf = me.dynamicsymbols("X Y")
tm = me.dynamicsymbols._t
N = me.ReferenceFrame("N")
O = me.Point("O")
O.set_vel(N, 0)
P = O.locatenew("P", Xf * N.x + Yf * N.y)
P.set_vel(N, Xf.diff(tm) * N.x + Yf.diff(tm) * N.y)
disc = me.Particle("disc", P, m)
disc.potential_energy = k * (Xf**2 + Yf**2) / 2
mu0_d = sp.Symbol("mu0", nonnegative=True, real=True)
rf = sp.sqrt(Xf**2 + Yf**2)
vf = (Xf * Yf.diff(tm) - Yf * Xf.diff(tm)) / rf + R * w
muf = sp.Piecewise((mu0_d * vf / V_st, sp.Abs(vf) <= V_st), (mu0_d * sp.sign(vf), True))
Fnf = sp.Piecewise((k_s * (rf - h), rf - h >= 0), (0, True))
load_on_disc = (P, (m * e * w**2 * sp.cos(w * tm) - Fnf * (Xf - muf * Yf) / rf
                    - c * Xf.diff(tm)) * N.x
                + (m * e * w**2 * sp.sin(w * tm) - Fnf * (Yf + muf * Xf) / rf
                   - c * Yf.diff(tm)) * N.y)
lm = me.LagrangesMethod(me.Lagrangian(N, disc), [Xf, Yf], forcelist=[load_on_disc], frame=N)

mech = Model("jeffcott_rub_mechanics", description="The rubbing Jeffcott rotor from "
             "sympy.physics.mechanics, dimensional.")
mech.parameters(m, k, c, k_s, e, h, R, w, V_st, mu0_d)
mech.mechanics(lm)
Xs, Ys, dXs, dYs = sp.symbols("X Y dX dY", real=True)  # the model's state symbols
rs = sp.sqrt(Xs**2 + Ys**2)
mech.event("contact", rs - h >= 0)
mech.event("slip", sp.Abs((Xs * dYs - Ys * dXs) / rs + R * w) - V_st >= 0)
mech.output("Gamma", rs / h)
mech.drive(w)
mech_system = mech.build().system

# %% [markdown]
# **The same equations.** The engine's residual $M\ddot q + C\dot q + K q - Q$ (before scaling)
# and the mechanics one, $M_{me}\ddot q - f_{me}$, differ by zero, symbolically, in and out of
# contact (`piecewise_fold` then `simplify`):

# %%
diff = (system.residual() - mech_system.residual()).xreplace({mu0: mu0_d})
diff = diff.applyfunc(lambda ex: sp.simplify(sp.piecewise_fold(ex)))
print("engine - mechanics =", list(diff))
assert diff == sp.zeros(2, 1)
assert mech_system.M == system.M

# %% [markdown]
# **The same trajectory.** Pick dimensional values ($m = 2$, $k = 8$, so $\omega_n = 2$;
# $h = 0.5$; ...), convert them to the groups of §8.1, and run both kernels from the same
# state over the same physical time, through contact (a forward whirl at
# $\Omega = 1.3$, $e^* = 0.2$ that rubs). The mechanics kernel's $X$ divided by $h$ must
# follow the scaled kernel's $x$ at $\tau = \omega_n t$:

# %%
kmech = load(derive_model(mech, OUT))
phys = {"m": 2.0, "k": 8.0, "c": 0.4, "k_s": 400.0, "e": 0.1, "h": 0.5, "R": 5.0,
        "V_st": 0.01, "mu0": 0.2}
wn = np.sqrt(phys["k"] / phys["m"])
phys["w"] = 1.3 * wn
groups = {"Omega": phys["w"] / wn, "zeta": phys["c"] / (2 * phys["m"] * wn),
          "kappa": phys["k_s"] / phys["k"], "e_star": phys["e"] / phys["h"],
          "R_star": phys["R"] / phys["h"], "mu0": phys["mu0"],
          "v_st": phys["V_st"] / (phys["h"] * wn)}
print("groups:", {n: round(float(g), 4) for n, g in groups.items()})
x0 = np.array([0.9, 0.0, 0.0, 1.2])  # dimensionless; physical: X = h x, X' = h omega_n x'
tau_end = 40.0
scaled = pipsym.simulate(kern, groups, y0=x0, t_end=tau_end, dt_out=0.05, method="dopri5",
                         rtol=1e-10, atol=1e-12)
dimensional = pipsym.simulate(
    kmech, phys, y0=np.concatenate([phys["h"] * x0[:2], phys["h"] * wn * x0[2:]]),
    t_end=tau_end / wn, dt_out=0.05 / wn, method="dopri5", rtol=1e-10, atol=1e-12)
n = min(scaled.t.size, dimensional.t.size)
np.testing.assert_allclose(dimensional.t[:n] * wn, scaled.t[:n], rtol=1e-12, atol=1e-9)
err = np.max(np.abs(dimensional.y[:2, :n] / phys["h"] - scaled.y[:2, :n]))
print(f"max |X/h - x| over {n} samples: {err:.2e}; contact fraction "
      f"{np.mean(scaled['Gamma'] >= 1):.2f}, {scaled.raw.n_events} located switches")
assert scaled.raw.n_events > 0 and np.mean(scaled["Gamma"] >= 1) > 0.1
assert err < 1e-6

fig, ax = plt.subplots(figsize=(7, 3), constrained_layout=True)
ax.plot(scaled.t, scaled["X"], label="declared (scaled): x")
ax.plot(dimensional.t * wn, dimensional["X"] / phys["h"], "--", label="mechanics: X / h")
ax.set_xlabel(r"$\tau = \omega_n t$")
ax.legend(fontsize=8)
plt.show()
print(f"notebook ran in {time.monotonic() - START:.0f} s")
