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
# # 6. Sweeps: a bifurcation diagram and a waterfall
#
# The paper's results are mostly sweeps: the drive speed $\Omega_0$ swept up and down at a fixed
# current, from random initial conditions (Figs. 5, 6, 8, 12). This notebook runs a small version
# of Figs. 8 and 12 ($U_r = 6$, $\mu_0 = 0.2$, the two runs of notebook 5 are two of its points)
# with `pipsym.sweep`: a continuation sweep, its bifurcation diagram, and the waterfall of the
# drill string's spectra.

# %%
import shutil
import tempfile
import time
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from pipsym import sweep as sw
from pipsym.pip.params import coupling_frequency, paper_groups

# run_sweep imports tqdm.auto even with progress=False; without ipywidgets it warns.
warnings.filterwarnings("ignore", message="IProgress not found")

# %% [markdown]
# ## 6.1 A continuation sweep
#
# `continuation(variant, along, values, fixed=...)` defines lines of points along one axis, here
# the drive speed in units of $\Omega_{ld}$ (`drive`), run upwards and downwards. Along a line each
# point starts from the final state of the previous one (the paper's "sweeping up and down"),
# with the physical state carried over continuously (`carry_state`: the torsional deformation,
# not the angle, is what is continuous when $\Omega_0$ changes); the first point of each line
# starts from a seeded random state. Run lengths (`RunConfig`) are counted in riser periods
# $2\pi/\omega_{lr}$: here 8 periods of transient per point (20 for the first) and 20 observed.
# The points of the two lines run in parallel worker processes.

# %%
drives = np.round(np.linspace(0.4, 5.0, 40), 4)
fig8 = sw.continuation(
    "pip_viv", "drive", drives, fixed={"Ur": 6.0, "mu0": 0.2},
    run=sw.RunConfig(transient=8, window=20, first_transient=20), name="fig8-small",
)
store = Path(tempfile.mkdtemp(prefix="pipsym_sweep_")) / "fig8.zarr"
start = time.perf_counter()
ds = sw.run_sweep(fig8, store, progress=False)
print(f"{int(ds['done'].sum())} points in {time.perf_counter() - start:.1f} s")
print("failed points:", int((ds["status"] < 0).sum()))
print(ds)

# %% [markdown]
# Every finished point went into the Zarr store as soon as it arrived. Running the same sweep
# again finds all points done and only reads them back (an interrupted sweep resumes the same
# way, from the last finished point of each line):

# %%
start = time.perf_counter()
again = sw.run_sweep(fig8, store, progress=False)
print(f"second call: {time.perf_counter() - start:.2f} s;",
      "identical:", bool((again["mean_whirl"] == ds["mean_whirl"]).all()))

# %% [markdown]
# ## 6.2 The bifurcation diagram (Fig. 8)
#
# Three views of the same sweep: the mean whirl speed over the drive speed (Fig. 8a; forward
# whirl would be 1, rolling backward whirl $-R_{od}/R_0 = -5$, erratum E7), a bifurcation diagram
# (Fig. 8b: the riser's in-line position $x_r$ at every upward crossing of the cross-flow velocity
# $y_r' = 0$, the sweep's Poincaré section), and the riser's amplitudes (Fig. 8c). Red: sweep up,
# blue: sweep down.

# %%
g = paper_groups("pip_viv", Ur=6.0, mu0=0.2)
wc = coupling_frequency(g) / g.Omega_ld  # in units of Omega_ld
colors = {"up": "tab:red", "down": "tab:blue"}
ix_r = list(ds["state"].values).index("x_r")

fig, axs = plt.subplots(3, 1, figsize=(8, 9), sharex=True, constrained_layout=True)
for d in ("up", "down"):
    line = ds.sel(direction=d, seed=0)
    axs[0].plot(drives, line["whirl_ratio"], "o-", ms=3, color=colors[d], label=f"sweep {d}")
    pc = line["poincare"].values[:, :, ix_r]  # (drive, sample)
    xx = np.repeat(drives[:, None], pc.shape[1], axis=1)
    axs[1].plot(xx.ravel(), pc.ravel(), ".", ms=1.5, color=colors[d])
    axs[2].plot(drives, line["cf_amplitude"], "o-", ms=3, color=colors[d], label=f"CF, {d}")
    axs[2].plot(drives, line["il_amplitude"], "s--", ms=3, color=colors[d], alpha=0.6,
                label=f"IL, {d}")
for v, txt in ((1.0, "forward"), (0.0, ""), (-g.R_od / g.R_0, "rolling backward (E7)")):
    axs[0].axhline(v, color="0.5", lw=0.7, ls=":")
    axs[0].text(drives[0], v + 0.15, txt, fontsize=7, color="0.4")
for ax in axs:
    ax.axvline(wc, color="k", lw=0.7, ls="--")
axs[0].text(wc, 1.3, " $\\Omega_c$", fontsize=8)
axs[0].set(ylabel="mean $\\chi'/\\Omega_0$", title="(a) mean whirl speed")
axs[1].set(ylabel="$x_r$ at $y_r' = 0$", title="(b) bifurcation diagram")
axs[2].set(ylabel="amplitude / $d_{or}$", xlabel="$\\Omega_0/\\Omega_{ld}$",
           title="(c) riser amplitudes")
axs[0].legend(fontsize=8)
axs[2].legend(fontsize=7, ncol=2)
plt.show()

# %% [markdown]
# The three regions of the paper's Fig. 8 (claim C4) are there. At low drive speeds the drill
# string stays in contact and follows the riser (mean whirl speed near zero: notebook 5's
# following whirling at 1.04). Past the coupling frequency $\Omega_c$ (from about
# $2.3\,\Omega_{ld}$ in this run) the periodic motion breaks up: the drill string leaves the wall
# for part of the time, the Poincaré samples spread out, the mean whirl speed wanders and the up
# and down sweeps differ in detail. At high drive speeds the drill string settles into continuous
# backward whirl close to the rolling speed $-5\,\Omega_0$, and the cross-flow amplitude of the
# riser drops as the drive grows.
#
# Where exactly the regions begin depends on this short run (20 observed riser periods, one seed
# per direction); the paper's diagram sweeps "multiple times" from random initial conditions,
# which `continuation(..., seeds=range(n))` does at n times the cost.

# %%
table = ds.sel(seed=0)
print(" drive   whirl (up)  whirl (down)   CF (up)  contact (up)")
for k in range(0, len(drives), 4):
    u, dn = table.sel(direction="up").isel(drive=k), table.sel(direction="down").isel(drive=k)
    print(f"{drives[k]:6.2f}  {float(u['whirl_ratio']):10.3f}  {float(dn['whirl_ratio']):12.3f}"
          f"  {float(u['cf_amplitude']):8.3f}  {float(u['contact_fraction']):12.3f}")

# %% [markdown]
# ## 6.3 The waterfall (Fig. 12)
#
# Each point also stores amplitude spectra of $x_d$, $y_d$ and the torsional deformation
# $\psi - \Omega_0\tau$ on a fixed grid of $\omega/\Omega_{ld}$ (the same physical frequency at
# every point). Stacked over the drive speed they give the waterfall of Fig. 12; seen from above
# (colour: $\log_{10}$ amplitude), with the coupling frequency $\Omega_c$, its double, and the
# rolling backward-whirl frequency $5\,\Omega_0$ drawn in:

# %%
up = ds.sel(direction="up", seed=0)
omega = ds["omega"].values
keep = omega <= 25.0
spectra = {v: up["spectrum"].sel(var=v).values[:, keep] for v in ("x_d", "y_d", "psi")}
vmax = max(np.log10(a.max()) for a in spectra.values())
fig, axs = plt.subplots(1, 3, figsize=(12, 4), sharey=True, constrained_layout=True)
titles = ("(a) $x_d$", "(b) $y_d$", "(c) torsion $\\psi - \\Omega_0\\tau$")
for ax, amp, title in zip(axs, spectra.values(), titles, strict=True):
    mesh = ax.pcolormesh(omega[keep], drives, np.log10(amp + 1e-12), shading="nearest",
                         cmap="viridis", vmin=vmax - 6, vmax=vmax)
    for w, style in ((wc, "--"), (2 * wc, ":")):
        ax.axvline(w, color="w", lw=0.8, ls=style)
    ax.plot(5 * drives, drives, color="r", lw=0.8, ls="-.")
    ax.set(xlim=(0, 25), title=title, xlabel="$\\omega/\\Omega_{ld}$")
fig.colorbar(mesh, ax=axs, label="log$_{10}$ amplitude")
axs[0].set_ylabel("$\\Omega_0/\\Omega_{ld}$ (sweep up)")
plt.show()

# %% [markdown]
# The lateral motion of the drill string is dominated by the riser's VIV response: the
# cross-flow $y_d$ at the response frequency near $\Omega_c$ (white dashed), the in-line $x_d$ at
# twice it (dotted), whatever the drive speed, because the VIV amplitude is far larger than the
# gap. The backward-whirl frequency (red dash-dotted) shows up once the drill string whirls
# backwards, most clearly in the torsion, together with combinations with the VIV frequency
# (notebook 5, Fig. 13). The same data as a classic waterfall of the torsion spectra, one
# line per second point of the sweep:

# %%
fig, ax = plt.subplots(figsize=(8, 6))
amp = spectra["psi"]
decades = 3.5  # shown below the largest torsion peak
top = np.log10(amp.max())
height = 6 * (drives[1] - drives[0])  # a spectrum spans this much of the drive axis
for k in range(len(drives) - 1, -1, -2):  # back to front, so nearer lines hide farther ones
    z = np.clip(np.log10(amp[k] + 1e-12) - (top - decades), 0, None)
    z = drives[k] + height * z / decades
    ax.fill_between(omega[keep], drives[k], z, color="white", zorder=len(drives) - k)
    ax.plot(omega[keep], z, lw=0.7, color=plt.cm.viridis(k / len(drives)),
            zorder=len(drives) - k)
ax.plot(5 * drives, drives, color="r", lw=0.8, ls="-.", zorder=100, label="$5\\,\\Omega_0$")
ax.axvline(wc, color="k", lw=0.7, ls="--", zorder=100, label="$\\Omega_c$")
ax.set(xlim=(0, 25), xlabel="$\\omega/\\Omega_{ld}$", ylabel="$\\Omega_0/\\Omega_{ld}$",
       title="waterfall of the torsion spectra (log amplitude, sweep up)")
ax.legend(loc="upper left", fontsize=8)
plt.show()

# %% [markdown]
# Below the break-up the torsion spectrum is a comb of harmonics of the riser's response
# frequency (the following whirl repeats with every riser cycle, Fig. 9); in the chaotic region
# it fills in; in the backward whirl, peaks return at combinations of the whirl and VIV
# frequencies (the checkerboard at the top of panel c).
#
# **Summary.** `pipsym.sweep` turns the single runs of notebook 5 into the paper's diagrams:
# continuation lines up and down (or independent multi-start points, `multistart`, or grids over
# several axes, `grid`), run in parallel (local processes or a Dask cluster), stored point by
# point in a resumable Zarr store, and read back as an `xarray.Dataset` with the derived
# quantities (`whirl_ratio`, `cf_amplitude`, `contact_fraction`, Poincaré samples, spectra). A
# full Fig. 8 is the same call with a finer grid, longer windows and several seeds.

# %%
shutil.rmtree(store.parent, ignore_errors=True)  # the temporary sweep store
