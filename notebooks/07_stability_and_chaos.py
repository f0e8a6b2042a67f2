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
# # 7. Stability and chaos: Lyapunov exponents, periodic orbits, a fold
#
# Notebook 6 swept the drive speed and found the paper's three regions of Fig. 8 ($U_r = 6$,
# $\mu_0 = 0.2$): following whirling (I), a region just above the coupling frequency $\Omega_c$
# where the Poincaré samples scatter (II), and continuous backward whirling (III). Scattered
# samples suggest chaos but do not prove it. This notebook measures it, and then looks at the
# periodic orbits themselves:
#
# 1. the Lyapunov spectrum of the PIP in region II against region I (`pipsym.lyapunov`: tangent
#    vectors integrated with the method's own stages, saltation matrices at the located contact
#    and stick/slip switches, QR renormalization), with an independent check of $\lambda_1$;
# 2. the largest exponent $\lambda_1$ along the drive speed, under a small Fig. 8;
# 3. a periodic orbit found by shooting and its Floquet multipliers (`pipsym.dynamics`), and a
#    short continuation through two folds, drawn over the points of an up and a down sweep.

# %%
import tempfile
import time
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import pipsym
from pipsym import sweep as sw
from pipsym.dynamics import shoot, two_trajectory
from pipsym.dynamics.branches import branch_dataset, plot_branch
from pipsym.dynamics.continuation import continue_orbit
from pipsym.kernels import load
from pipsym.pip.params import coupling_frequency, paper_groups

warnings.filterwarnings("ignore", message="IProgress not found")
warnings.filterwarnings("ignore", message="First-class function type feature is experimental")
# The riser sweep of section 7.4 goes to Ur = 16, beyond the paper's Ur <= 14 (Table 2): the
# parameter builder says so with a PlausibilityWarning at every such point.
warnings.filterwarnings("ignore", message=".*outside the paper's explored range")
start_notebook = time.perf_counter()

# %% [markdown]
# ## 7.1 The Lyapunov spectrum in region I and in region II
#
# For an orbit $y(\tau)$ the exponents $\lambda_1 \ge \lambda_2 \ge \dots$ are the mean
# exponential growth rates of tangent vectors, $\delta y' = J(\tau, y)\,\delta y$ between
# switches. At a located switch $g = 0$ where the vector field jumps from $f^-$ to $f^+$ (the
# contact onset: the Kelvin-Voigt force starts at $c_{rb} V_n \ne 0$), the tangent vectors jump
# by the saltation matrix
# $S = I + (f^+ - f^-)\,\nabla g^{\mathsf T} / (\nabla g \cdot f^- + \partial_t g)$, built from the
# kernel's `events_jac` and `events_dt`. Every `renorm_dt` the vectors are re-orthonormalized
# (QR) and $\log R_{jj}$ accumulated; the error bars are block averages of the per-interval rates.
#
# Two drive speeds of Fig. 8: $1.04\,\Omega_{ld}$ (region I, notebook 5's following whirling)
# and $2.8\,\Omega_{ld}$ (region II). The first six exponents, DOPRI5 with event location (a fixed
# RK4 step that is fine for the amplitudes does not resolve the stick band for the tangent
# dynamics), 200 time units of transient and 400 of averaging:

# %%
DRIVES = {"I": 1.04, "II": 2.8}
spectra = {}
for region, drive in DRIVES.items():
    g = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=drive)
    t = time.perf_counter()
    spectra[region] = pipsym.lyapunov("pip_viv", g, t_end=600.0, t_transient=200.0,
                                      n_exponents=6, method="dopri5", rtol=1e-8, atol=1e-10,
                                      renorm_dt=0.5)
    r = spectra[region]
    print(f"region {region} (drive {drive} Omega_ld): {time.perf_counter() - t:.1f} s, "
          f"{r.n_events} switches ({r.n_saltations} saltations)")
    print("   lambda:", np.array2string(r.exponents, precision=3, suppress_small=True))
    print("   stderr:", np.array2string(r.stderr, precision=3, suppress_small=True))

# %% [markdown]
# In region I the largest exponent is zero within its error bar and the others are negative:
# the following whirl is a regular motion (the zero exponent belongs to the motion along the
# quasi-periodic attractor that the riser's VIV and the drive span). In region II $\lambda_1$ is
# clearly positive: nearby orbits separate, the motion is chaotic (claim C4's "chaos near
# $\Omega_c$", now with a number). The running estimates show both converging:

# %%
fig, ax = plt.subplots(figsize=(8, 3.5), constrained_layout=True)
for (region, r), color in zip(spectra.items(), ("tab:blue", "tab:red"), strict=True):
    ax.plot(r.t_running, r.running[:, 0], color=color,
            label=f"region {region}: $\\lambda_1$ = {r.exponents[0]:.3f} ± {r.stderr[0]:.3f}")
ax.axhline(0.0, color="0.5", lw=0.7)
ax.set(xlabel="$\\tau$", ylabel="running $\\lambda_1$", ylim=(-0.3, 1.0),
       title="convergence of the largest exponent")
ax.legend()
plt.show()

lam_I, lam_II = spectra["I"], spectra["II"]
assert abs(lam_I.exponents[0]) < 3 * lam_I.stderr[0] + 0.02, "region I should be regular"
assert lam_II.exponents[0] > 4 * lam_II.stderr[0] > 0, "region II should be chaotic"
assert np.all(np.diff(lam_II.exponents) <= 3 * (lam_II.stderr[:-1] + lam_II.stderr[1:]))

# %% [markdown]
# **An independent check.** The two-trajectory method (`two_trajectory`: a reference and a
# perturbed orbit, the separation renormalized to $d_0 = 10^{-7}$ every time unit) uses neither
# the Jacobian nor the saltation matrices, only the flow; across a located switch the difference
# of the two flows carries the jump of the vector field that the saltation matrix adds to the
# tangent map. It must give the same $\lambda_1$ within the error bars:

# %%
g2 = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=DRIVES["II"])
tt = two_trajectory("pip_viv", g2, t_end=600.0, t_transient=200.0, renorm_dt=1.0)
print(f"lambda_1, region II: variational {lam_II.exponents[0]:.3f} ± {lam_II.stderr[0]:.3f}, "
      f"two-trajectory {tt.lambda1:.3f} ± {tt.stderr:.3f}")
assert abs(tt.lambda1 - lam_II.exponents[0]) < 3 * np.hypot(tt.stderr, lam_II.stderr[0])

# %% [markdown]
# ## 7.2 $\lambda_1$ under the bifurcation diagram
#
# The same small continuation sweep as in notebook 6 (the drive speed swept up, 8 riser periods
# of transient per point, 20 observed) gives the bifurcation diagram; for each drive speed
# `pipsym.lyapunov` measures $\lambda_1$ from the default start, after a transient of 150 time
# units, over the next 150 (short runs: the error bars show it).

# %%
drives = np.round(np.linspace(0.5, 5.0, 13), 4)
fig8 = sw.continuation("pip_viv", "drive", drives, fixed={"Ur": 6.0, "mu0": 0.2},
                       directions=("up",),
                       run=sw.RunConfig(transient=8, window=20, first_transient=20),
                       name="fig8-lyapunov")
workdir = Path(tempfile.mkdtemp(prefix="pipsym_nb07_"))
t = time.perf_counter()
ds = sw.run_sweep(fig8, workdir / "fig8.zarr", progress=False)
print(f"sweep: {int(ds['done'].sum())} points in {time.perf_counter() - t:.1f} s")

t = time.perf_counter()
lam1, err1 = [], []
for drive in drives:
    g = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=float(drive))
    r = pipsym.lyapunov("pip_viv", g, t_end=300.0, t_transient=150.0, n_exponents=1,
                        method="dopri5", rtol=1e-8, atol=1e-10, renorm_dt=1.0)
    lam1.append(r.exponents[0])
    err1.append(r.stderr[0])
lam1, err1 = np.array(lam1), np.array(err1)
print(f"lambda_1 at {len(drives)} drive speeds: {time.perf_counter() - t:.1f} s")

# %%
gref = paper_groups("pip_viv", Ur=6.0, mu0=0.2)
wc = coupling_frequency(gref) / gref.Omega_ld
line = ds.sel(direction="up", seed=0)
ix_r = list(ds["state"].values).index("x_r")
pc = line["poincare"].values[:, :, ix_r]

fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, constrained_layout=True)
ax1.plot(np.repeat(drives[:, None], pc.shape[1], axis=1).ravel(), pc.ravel(), ".", ms=2,
         color="tab:red")
ax1.set(ylabel="$x_r$ at $y_r' = 0$", title="(a) bifurcation diagram (sweep up)")
ax2.errorbar(drives, lam1, yerr=err1, fmt="o-", ms=4, capsize=2, color="k")
ax2.axhline(0.0, color="0.5", lw=0.7)
ax2.set(xlabel="$\\Omega_0/\\Omega_{ld}$", ylabel="$\\lambda_1$",
        title="(b) largest Lyapunov exponent")
for ax in (ax1, ax2):
    ax.axvline(wc, color="k", lw=0.7, ls="--")
ax1.text(wc, ax1.get_ylim()[1], " $\\Omega_c$", va="top", fontsize=8)
plt.show()

# "Chaotic": lambda_1 above three standard errors and above a floor of 0.05 (the error bars of
# such short runs can come out too small; LyapunovResult.independent flags that).
chaotic = (lam1 > 3 * err1) & (lam1 > 0.05)
for d, l_, e, c in zip(drives, lam1, err1, chaotic, strict=True):
    print(f"{d:5.2f}  lambda_1 = {l_:7.3f} ± {e:.3f}" + ("   chaotic" if c else ""))

# %% [markdown]
# The exponent is zero within its error bar in region I, where the Poincaré samples collapse to
# a few points, and also in region III, where they spread along a band: that is a quasi-periodic
# backward whirl (the drive and the VIV frequencies), regular motion, so scattered samples alone
# are no proof of chaos. Between the coupling frequency and about $3.5\,\Omega_{ld}$ the
# exponent is positive: the paper's region II is chaotic (at these short run lengths not every
# point there clears three error bars; those that do not are positive with wider error bars).

# %%
assert chaotic.any() and np.all(drives[chaotic] > wc), "chaos only above Omega_c"
assert not chaotic[drives < 1.8].any() and not chaotic[drives > 4.0].any()

# %% [markdown]
# ## 7.3 Periodic orbits and their Floquet multipliers
#
# A periodic orbit is a zero of $F(y_0) = \varphi_T(y_0) - y_0 - s$: the flow over one period
# minus the start, less the shift $s$ of the drive's angle states. `shoot` solves it by Newton's
# method with the transition matrix $\Phi = \partial\varphi_T/\partial y_0$; the eigenvalues of
# $\Phi$ at the orbit (the monodromy matrix) are the **Floquet multipliers**: the orbit is
# stable when they all lie inside the unit circle.
#
# **The PIP without flow.** At $U_r = 0$ (`pip_dry`, no wake) the imbalance drives a synchronous
# forward whirl: periodic with the drive period $T = 2\pi/\Omega_0$, while $\psi$ advances by
# $2\pi$ (the kernel's `METADATA["drive"]` says so). Below the drill string's resonance it does
# not touch the riser. From a state on the attractor (the torsion angle $\psi$ brought back by
# whole turns, so that $\psi - \Omega_0\tau$ is the same at $\tau = 0$):

# %%
kd = load("pip_dry")
print("drive:", kd.drive)
gd = paper_groups("pip_dry", Ur=0.0, mu0=0.02, drive=0.8)
pd_ = np.array([gd[n] for n in kd.param_names])
T = 2 * np.pi / gd.Omega_0
y0 = np.zeros(kd.n_states)
y0[kd.state_names.index("x_d")] = 0.01
y0[kd.state_names.index("dpsi")] = gd.Omega_0
warm = pipsym.integrate.integrate(kd, y0, pd_, (0.0, 60 * T), method="dopri5", rtol=1e-9,
                                  atol=1e-11)
y_start = warm.y_final.copy()
y_start[kd.state_names.index("psi")] -= 60 * 2 * np.pi
orbit = shoot(kd, y_start, pd_, segments=2)
print(f"orbit after {orbit.iterations} Newton steps, period {orbit.period:.4f}")
print("|multipliers|:", np.array2string(np.abs(orbit.multipliers), precision=4))

# %% [markdown]
# Four pairs of complex multipliers: the damped lateral modes of the drill string and of the
# riser, each pair $|\mu| = e^{-\zeta\Omega T}$; the torsion, strongly damped
# ($\zeta_{td} = 0.5$), contracts to nothing in one period. The orbit is stable. Two checks: the
# orbit closes after one period, and a small perturbation decays like the largest multiplier
# per period:

# %%
ipsi = kd.state_names.index("psi")
shift = np.zeros(kd.n_states)
shift[ipsi] = 2 * np.pi
one = pipsym.integrate.integrate(kd, orbit.y0, pd_, (0.0, T), method="dopri5", rtol=1e-11,
                                 atol=1e-13)
print("closure |y(T) - y(0) - s|:", np.abs(one.y_final - orbit.y0 - shift).max())
assert np.abs(one.y_final - orbit.y0 - shift).max() < 1e-7

mu, vecs = np.linalg.eig(orbit.monodromy)
assert np.allclose(np.sort(np.abs(mu)), np.sort(np.abs(orbit.multipliers)))
mu_max = np.abs(mu).max()
dy = 1e-6 * vecs[:, np.argmax(np.abs(mu))].real  # in the plane of the least damped pair
n_per = 20
pert = pipsym.integrate.integrate(kd, orbit.y0 + dy, pd_, (0.0, n_per * T), method="dopri5",
                                  rtol=1e-11, atol=1e-13)
ratio = (np.abs(pert.y_final - orbit.y0 - n_per * shift).max() / np.abs(dy).max()) ** (1 / n_per)
print(f"decay per period: {ratio:.4f}, largest |multiplier| {mu_max:.4f}")
assert abs(ratio - mu_max) < 0.01

# %% [markdown]
# ## 7.4 A continuation through a fold: how the riser's lock-in ends
#
# The riser with its wake oscillator (`riser_viv`, the riser of the PIP alone) is autonomous:
# the vortex shedding sets its own period. Its orbit is found by shooting with the period as one
# more unknown (and a phase condition); an autonomous orbit has one **trivial multiplier 1**
# (a shift along the orbit), which `floquet` identifies and sets aside. At $U_r = 6$:

# %%
kr = load("riser_viv")
gr = paper_groups("riser_viv", Ur=6.0)
pr = np.array([gr[n] for n in kr.param_names])
y0r = np.zeros(kr.n_states)
y0r[kr.state_names.index("q")] = 2.0
y0r[kr.state_names.index("y_r")] = 0.1
warm = pipsym.integrate.integrate(kr, y0r, pr, (0.0, 400.0), method="dopri5", rtol=1e-9,
                                  atol=1e-11, dt_out=0.01)
iy = kr.state_names.index("y_r")
late = warm.t > 300
up = np.flatnonzero((warm.y[:-1, iy] < 0) & (warm.y[1:, iy] >= 0) & late[:-1])
T_guess = float(np.mean(np.diff(warm.t[up])))
vortex = shoot(kr, warm.y_final, pr, period=T_guess, segments=2)
print(f"period {vortex.period:.4f} (guess {T_guess:.4f}); |multipliers|:",
      np.array2string(np.abs(vortex.multipliers), precision=4))
assert np.isclose(np.abs(vortex.multipliers), 1.0, atol=1e-6).sum() >= 1

# %% [markdown]
# `continue_orbit` follows the orbit in a parameter by pseudo-arclength, so it turns around folds,
# and recomputes the multipliers at every point. The parameter is the riser's frequency
# $\Omega_{lr} = 1/(\mathrm{St}\,U_r)$, followed here from $U_r = 6$ towards higher currents:

# %%
St = gr.St
t = time.perf_counter()
branch = continue_orbit(vortex, "Omega_lr", bounds=(1 / (St * 17.0), 1 / (St * 5.0)), ds=0.05,
                        max_points=90, direction=-1)
bd = branch_dataset(branch)
print(f"{bd.sizes['point']} points in {time.perf_counter() - t:.1f} s: {branch.message}")
folds = [s for s in branch.special if s.kind == "fold"]
for s in branch.special:
    print(f"  {s.kind} at Ur = {1 / (St * s.value):.3f} ({s.detail})")
assert len(folds) == 2

# %% [markdown]
# The lock-in branch (large cross-flow amplitude) does not end by shrinking: it bends back at a
# fold near $U_r = 14.5$ and loses stability (a multiplier leaves the unit circle through +1),
# continues unstable to smaller $U_r$, and turns again at a second fold near $U_r = 13.6$ into
# the stable low-amplitude branch. Between the folds both orbits are stable: the response is
# hysteretic. A sweep that carries its state from point to point must jump at the folds, up at
# one and down at the other. Sweeping $U_r$ up and down over [12, 16] (DOPRI5, 40 riser periods
# of transient per point, 20 observed) and drawing the branch over its points:

# %%
urs = np.round(np.arange(12.0, 16.01, 0.25), 3)
riser_sweep = sw.continuation("riser_viv", "Ur", urs,
                              run=sw.RunConfig(transient=40, window=20, first_transient=80,
                                               method="dopri5"),
                              name="riser-fold")
t = time.perf_counter()
rs = sw.run_sweep(riser_sweep, workdir / "riser.zarr", progress=False, n_workers=1)
print(f"sweep: {int(rs['done'].sum())} points in {time.perf_counter() - t:.1f} s, "
      f"failed: {int((rs['status'] < 0).sum())}")

# The branch against Ur instead of its parameter Omega_lr = 1/(St Ur):
by_ur = bd.assign(Ur=("point", 1 / (St * bd["Omega_lr"].values)))
by_ur.attrs["param"] = "Ur"
fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
plot_branch(by_ur, "y_r_max", ax=ax, color="k", label="orbit branch, stable")
for d, marker, color in (("up", "^", "tab:red"), ("down", "v", "tab:blue")):
    amp = rs["cf_amplitude"].sel(direction=d, seed=0).values
    ax.plot(urs, amp, marker, color=color, ms=7, ls="none", label=f"sweep {d}")
ax.set(xlim=(11.8, 16.2), xlabel="$U_r$", ylabel="cross-flow amplitude $y_r$ / $d_{or}$",
       title="riser VIV: the lock-in branch folds (continuation) and the sweeps jump")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# The up-sweep stays on the lock-in branch up to the upper fold and drops to the low branch
# right after it; the down-sweep stays low down to the lower fold and jumps up there. The
# continuation says where, and why: the jumps are folds of the periodic orbit, not numerical
# accidents of the sweep. (This is the riser of Table 2 with $A = 20$; its lock-in ends near
# $U_r = 14$, far beyond the paper's $[4, 9]$: the finding of the reproduction report, C7.)

# %%
ur_up_fold, ur_low_fold = sorted(1 / (St * s.value) for s in folds)[::-1]
up_amp = rs["cf_amplitude"].sel(direction="up", seed=0).values
down_amp = rs["cf_amplitude"].sel(direction="down", seed=0).values
jump_up_sweep = urs[np.argmax(np.diff(up_amp) < -0.5) + 1]
jump_down_sweep = urs[np.argmax(np.diff(down_amp) < -0.5)]
print(f"folds at Ur = {ur_low_fold:.2f} and {ur_up_fold:.2f}; the up-sweep drops at "
      f"{jump_up_sweep}, the down-sweep jumps at {jump_down_sweep}")
assert ur_up_fold - 0.25 <= jump_up_sweep <= ur_up_fold + 0.5
assert ur_low_fold - 0.5 <= jump_down_sweep <= ur_low_fold + 0.25
print(f"notebook total: {time.perf_counter() - start_notebook:.0f} s")

# %% [markdown]
# **Summary.** `pipsym.lyapunov` gives the spectrum through the contact's switches (saltation
# matrices from the kernel's event gradients), checked against the two-trajectory method; it
# shows region II of Fig. 8 chaotic and regions I and III regular. `pipsym.dynamics.shoot` finds
# forced and autonomous periodic orbits with their Floquet multipliers, and `continue_orbit`
# follows them around folds, locating folds, period doublings, Neimark-Sacker points and
# grazings on the way. The documentation's "Stability and chaos" page explains the numerics.
