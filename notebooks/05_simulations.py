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
# # 5. Simulations: following and backward whirling
#
# With the kernels of notebook 4 we can run the paper's section 3.3: the PIP in a current at
# reduced velocity $U_r = 6$ with friction $\mu_0 = 0.2$. At a slow drive,
# $\Omega_0 = 1.04\,\Omega_{ld}$, the drill string is dragged along by the riser's vortex-induced
# motion ("following whirling", Fig. 9); at a fast drive, $3.64\,\Omega_{ld}$, it rolls backwards
# around the riser wall ("backward whirling", Fig. 10). We run both with `pipsym.simulate`, look at
# them with `pipsym.plots`, measure the paper's claims C5 and C6 with `pipsym.cases`, and then ask
# how much the answers depend on the step size and on the model options.

# %%
import time

import matplotlib.pyplot as plt
import numpy as np
from IPython import get_ipython

import pipsym
from pipsym import pip, plots
from pipsym.pip import plots as pip_plots
from pipsym.pip.paper.figures import FIGURES
from pipsym.pip.params import coupling_frequency, paper_groups, rk4_step_limits

# pipsym.plots selects the non-interactive Agg backend on import (it is meant for scripts);
# switch this notebook back to inline figures.
get_ipython().run_line_magic("matplotlib", "inline")


def last_periods(res, n=3.0):
    """The time window of the last ``n`` cross-flow periods of the riser."""
    period = 2 * np.pi / res.spectrum("y_r").peaks(1)[0]
    return res.t[-1] - n * period, res.t[-1]


# %% [markdown]
# ## 5.1 Running a simulation
#
# `simulate(variant, groups, t_end=..., t_transient=..., dt_out=...)` integrates a kernel from a
# reproducible initial state (`default_state`: the drill string off-centre by half the gap and
# spinning at the drive speed, the wake at $q = 2$) and returns a `SimulationResult` in the style
# of `scipy.integrate.solve_ivp`: `t`, `y`, `status`, `message`, and the kernel's outputs by name
# (`res["f_n"]`, `res["dchi"]`, ...); the PIP layer reads its quantities from them
# (`pip.whirl_speed(res)`, `pip.contact_fraction(res)`, ...). Observers (extrema, means, the
# unwrapped whirl angle) run inside the compiled loop after `t_transient`.
#
# The default method is the paper's fixed-step RK4. Its default step is 30 % of the stability
# limit of the stiffest linear mode, which is the contact spring
# (`pipsym.params.rk4_step_limits`):

# %%
g9 = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=1.04)
for mode, dt_max in sorted(rk4_step_limits(g9).items(), key=lambda kv: kv[1]):
    print(f"  {mode:14s} dt_max = {dt_max:.3g}")
print("eccentricity e* =", g9.e_star, "= 0.1 R_0 (the paper never states e: our assumption)")

# %% [markdown]
# ## 5.2 Following whirling (Fig. 9, claim C5)
#
# $U_r = 6$, $\mu_0 = 0.2$, $\Omega_0 = 1.04\,\Omega_{ld}$; 1000 time units of transient, 500
# observed (about 65 riser periods).

# %%
start = time.perf_counter()
fw = pipsym.simulate("pip_viv", g9, t_end=1500.0, t_transient=1000.0, dt_out=0.02)
print(fw, f"\n{fw.nfev} rhs evaluations in {time.perf_counter() - start:.1f} s")
a, b = last_periods(fw)
pip_plots.whirl_speed(fw, a, b)
plots.time_histories(fw, ("y_d", "y_r"), a, b, title="cross-flow displacements (Fig. 9b)")
pip_plots.slip_velocity(fw, a, b)
pip_plots.axis_trajectories(fw, fw.t[0], b, title="Fig. 9e-g: axis trajectories")
plt.show()

# %% [markdown]
# The drill string never leaves the wall and is carried around by the riser: the whirl speed
# $\chi'$ swings between forward (green) and backward (blue) several times per riser cycle, with
# instantaneous values of several $\Omega_0$, while its mean (red) stays near zero; $y_d$ and
# $y_r$ move nearly in step. The figure registry's entry `FIGURES["fig9"]`
# (`pipsym.pip.paper.figures`) measures the numbers behind claim C5
# (`MODEL.md`: continuous contact, mean $\chi'$ near 0 while the instantaneous $\chi'$ reaches
# about $5\Omega_0$, several FW/BW switches per cycle, $y_d$ and $y_r$ nearly in step):

# %%
c5 = FIGURES["fig9"].claims([fw], False)["C5"]
for k, v in c5.items():
    print(f"  {k:24s} {v if isinstance(v, str) else round(float(v), 4)}")

# %% [markdown]
# Everything is as the paper describes except the size of the peaks: the instantaneous whirl
# speed reaches about $7.6\,\Omega_0$ against the paper's "five times the driving speed".
# `case_claims` accepts a peak between 3 and 8 $\Omega_0$ and calls C5 reproduced; the
# difference in the peak is worth keeping in mind. It is not the eccentricity $e$, which the
# paper does not give and we had to assume: the peak hardly moves with it.

# %%
for ecc in (0.0, 0.3, 0.6):
    r = pipsym.simulate("pip_viv", paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=1.04,
                                                eccentricity=ecc),
                        t_end=1500.0, t_transient=1000.0, dt_out=0.02)
    c = FIGURES["fig9"].claims([r], False)["C5"]
    print(f"e = {ecc:.1f} R_0:  peak chi'/Omega_0 = {c['peak_whirl_over_drive']:.3f}   "
          f"mean = {c['mean_whirl_over_drive']:+.4f}")

# %% [markdown]
# A cross-check with the other integrator: adaptive Dormand-Prince 5(4) with location of every
# contact and stick/slip switch gives the same motion:

# %%
start = time.perf_counter()
fw5 = pipsym.simulate("pip_viv", g9, t_end=1500.0, t_transient=1000.0, dt_out=0.02,
                      method="dopri5", rtol=1e-7)
c5b = FIGURES["fig9"].claims([fw5], False)["C5"]
print(f"DOPRI5 in {time.perf_counter() - start:.1f} s, {fw5.raw.n_located} switches located")
for k in ("contact_fraction", "mean_whirl_over_drive", "peak_whirl_over_drive",
          "switches_per_cf_cycle"):
    print(f"  {k:24s} RK4 {float(c5[k]):8.4f}   DOPRI5 {float(c5b[k]):8.4f}")
assert abs(c5b["peak_whirl_over_drive"] - c5["peak_whirl_over_drive"]) < 0.1

# %% [markdown]
# ## 5.3 Backward whirling (Fig. 10, claim C6)
#
# The same current and friction, with the drive at $3.64\,\Omega_{ld}$:

# %%
g10 = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=3.64)
bw = pipsym.simulate("pip_viv", g10, t_end=1500.0, t_transient=1000.0, dt_out=0.02)
print(bw)
a, b = last_periods(bw, 2)
pip_plots.whirl_speed(bw, a, b)
plots.time_histories(bw, ("x_d", "x_r"), a, b, title="in-line displacements (Fig. 10a)")
pip_plots.axis_trajectories(bw, a, b, title="Fig. 10d-f: axis trajectories")
plt.show()

# %% [markdown]
# Now the drill string rolls along the riser wall *against* its own rotation. If it rolled
# without slipping, the contact point would be at rest on both surfaces, and the whirl speed
# would be $\chi' = -\Omega_0 R_{od}/R_0 = -5\,\Omega_0$ (**erratum E7**: the text writes
# $-\Omega_0 R_{or}/R_0$, which would be $-6.67\,\Omega_0$ here and is not a rolling condition).
# The measured mean is a little slower than pure rolling, because the drill string slips part of
# the time:

# %%
w0 = g10.Omega_0
print(f"mean whirl speed / Omega_0:   {pip.mean_whirl_speed(bw) / w0:7.3f}")
print(f"rolling, -R_od/R_0 (E7):      {-g10.R_od / g10.R_0:7.3f}")
print(f"as printed, -R_or/R_0:        {-0.5 / g10.R_0:7.3f}")
print("regime:", pip.regime(bw))
c6 = FIGURES["fig10"].claims([bw], False)["C6"]
for k, v in c6.items():
    print(f"  {k:34s} {v if isinstance(v, str) else round(float(v), 4)}")

# %% [markdown]
# The backward whirl excites the torsion: its spectrum (Fig. 13b) carries the backward-whirl
# frequency $|\Omega_{bw}|$ and its combinations with the coupling frequency $\Omega_c$ of
# notebook 3, marked in red:

# %%
wc = coupling_frequency(g10)
wbw = abs(pip.mean_whirl_speed(bw))
plots.spectra(bw, ("psi", "x_r"), marks={"Ωc": wc, "|Ωbw|": wbw, "|Ωbw|-Ωc": wbw - wc,
                                        "|Ωbw|+Ωc": wbw + wc},
              omega_max=30 * g10.Omega_ld, unit="Omega_ld")
plt.show()

# %% [markdown]
# ### A caution: the stick zone and the step size
#
# Claim C6 also speaks of stick-slip in the slip velocity $v_r$ (Fig. 10c). In the stick band
# $|v_r| \le v_{st}$ the regularized friction of notebook 2 is a very stiff damper, of rate
# $\mu_0 f_n / v_{st}$. `rk4_step_limits` knows this mode, but only when told the normal force,
# and the default step does not include it. With a typical normal force of this run (the 90th
# percentile in contact) the friction limit is well below the default step:

# %%
fn_typical = float(np.percentile(bw["f_n"][pip.contact(bw) > 0.5], 90))
lim = rk4_step_limits(g10, normal_force=fn_typical)
dt_default = bw.attrs["dt"]
print(f"default RK4 step {dt_default:.2e};  friction limit at f_n = {fn_typical:.1f}: "
      f"{lim['friction']:.2e}")

# %% [markdown]
# With the default step RK4 crosses the stick band instead of staying in it; the whirl, which is
# decided by the rolling, does not care, but the time spent sticking does. Three short runs of
# the same case (300 units of transient, 120 observed): RK4 at the default step, RK4 below the
# friction limit, and DOPRI5 with event location:

# %%
def stick_fraction(res):
    in_contact = pip.contact(res) > 0.5
    stick = np.abs(pip.slip_velocity(res)) <= res.params["v_st"]
    return np.count_nonzero(stick & in_contact) / max(1, np.count_nonzero(in_contact))


runs = {
    "RK4, default dt": dict(),
    "RK4, dt = 1.5e-4": dict(dt=1.5e-4),
    "DOPRI5, rtol 1e-7": dict(method="dopri5", rtol=1e-7),
}
short = {}
for label, kw in runs.items():
    start = time.perf_counter()
    short[label] = r = pipsym.simulate("pip_viv", g10, t_end=420.0, t_transient=300.0,
                                       dt_out=0.02, **kw)
    print(f"{label:18s} mean chi'/Omega_0 = {pip.mean_whirl_speed(r) / w0:7.3f}   stick fraction "
          f"in contact = {stick_fraction(r):5.3f}   ({time.perf_counter() - start:.1f} s)")

fig, ax = plt.subplots(figsize=(8, 3.2))
a, b = 414.0, 418.0
for label, r in short.items():
    sel = (r.t >= a) & (r.t <= b)
    v = np.where(pip.contact(r)[sel] > 0.5, pip.slip_velocity(r)[sel], np.nan)
    ax.plot(r.t[sel], v, lw=0.8, label=label)
ax.axhspan(-g10.v_st, g10.v_st, color="orange", alpha=0.3, label="stick band")
ax.set(xlabel="$\\tau$", ylabel="$v_r$", ylim=(-0.006, 0.012),
       title="slip velocity near the stick band (Fig. 10c, zoomed)")
ax.legend(fontsize=7, loc="upper right")
plt.show()

# %% [markdown]
# (By this time the three runs have drifted apart in phase, so compare the character of the
# stick intervals, not their timing: at the default step RK4 chatters across the band.) The mean
# whirl speed agrees to three digits in all three runs; the stick fraction does not:
# about 0.15 at the default step against about 0.7 when the step resolves the stick zone (RK4 at
# a small step and DOPRI5 agree). Any statement about stick-slip must come from a run whose step
# resolves the friction mode, or from the adaptive method.
#
# ## 5.4 How much do the model options matter?
#
# The errata of `MODEL.md` that we could not settle from the text alone are model options, each
# a shipped kernel (`pip_viv_e6`, `_e9`, `_e10`, `_e14`). `simulate` takes the variant name; the
# groups stay those of `pip_viv`. Shorter runs (500 units of transient, 300 observed):

# %%
variants = ("pip_viv", "pip_viv_e6", "pip_viv_e9", "pip_viv_e10", "pip_viv_e14")
print(f"{'':12s} {'drive':>6s} {'chi_mean/W0':>11s} {'contact':>8s} {'A_CF':>6s} {'A_IL':>6s}"
      "  regime")
table = {}
for drive, g in ((1.04, g9), (3.64, g10)):
    for v in variants:
        r = pipsym.simulate(v, g, t_end=800.0, t_transient=500.0, dt_out=0.05)
        table[v, drive] = r
        print(f"{v:12s} {drive:6.2f} {pip.mean_whirl_speed(r) / g.Omega_0:11.3f} "
              f"{pip.contact_fraction(r):8.3f} {pip.cf_amplitude(r):6.3f} "
              f"{pip.il_amplitude(r):6.3f}  "
              f"{pip.regime(r)}")

# %% [markdown]
# E6 (literal normal) and E14 (clipped normal force) change nothing visible: the penetrations
# are small and the pipes rarely separate fast. E9 (the wake equation's denominator as (32)
# prints it) changes the amplitudes a little and makes the backward whirl less regular (less
# contact, a slower mean whirl). E10 is different: without the $\pi$ in the added
# mass ($m_{ar} = C_a\rho d^2L/4$ as the text writes it) the same $m^*$ means a fluid $\pi$
# times denser relative to the riser, hence fluid forces per unit mass $\pi$ times larger, and
# at $3.64\,\Omega_{ld}$ the drill string no longer whirls backwards. The paper's
# Fig. 10 is a backward whirl, so this is one piece of evidence for the potential-flow added mass
# (our default).
#
# **Summary.** Both of the paper's section-3.3 regimes come out of the derived model:
# following whirling at $1.04\,\Omega_{ld}$ (C5: continuous contact, mean whirl near zero, several
# FW/BW switches per cycle, $y_d$ in step with $y_r$; the peak whirl speed is higher than the
# paper's) and backward whirling at $3.64\,\Omega_{ld}$ at close to the rolling speed
# $-\Omega_0R_{od}/R_0$ (C6, E7). Statements about stick-slip need a step that resolves the
# friction mode. The sweeps over the drive speed and the current are the subject of notebook 6.
