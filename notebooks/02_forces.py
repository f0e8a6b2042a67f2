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
# # 2. The forces: contact, friction, fluid and the wake oscillator
#
# Notebook 1 left the generalized forces $\mathbf F = (F_{dx}, F_{dy}, T_d, F_{rx}, F_{ry})$
# abstract. Here they are: the contact between the pipes with regularized Coulomb friction
# (paper section 2.2, eqs. 13-19), the vortex-induced fluid forces on the riser and the van der
# Pol wake oscillator that drives them (section 2.3, eqs. 20-26). We read every expression from
# the project's model definition (`build_pip_model`) and evaluate it with the generated kernels
# (`pipsym.load`), the same code the simulations run. At the end we run a standalone riser
# through its lock-in range.

# %%
import time

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import Math, display
from pipsym.derive import build_pip_model
from pipsym.derive.models import pip as P
from scipy.integrate import solve_ivp

import pipsym
from pipsym.params import paper_groups, single_riser_groups

# Rates are plain symbols (dX_d, ddX_d; dimensionless dx_r, ddx_r); print them as derivatives.
DOTS = {P.G["eps"]: r"\varepsilon", P.dq: "q'", P.ddq: "q''"}
for _n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"):
    _b, _s = sp.latex(sp.Symbol(_n)), sp.latex(P.z[_n])
    DOTS[P.dZ[_n]], DOTS[P.ddZ[_n]] = rf"\dot{{{_b}}}", rf"\ddot{{{_b}}}"
    DOTS[P.dz[_n]], DOTS[P.ddz[_n]] = f"{_s}'", f"{_s}''"


def show(lhs, expr):
    """Display ``lhs = expr`` in LaTeX, with dots for time derivatives."""
    display(Math(f"{lhs} = {sp.latex(expr, symbol_names=DOTS)}"))


# %% [markdown]
# ## 2.1 Contact geometry (13)-(18)
#
# The drill string touches the riser when the distance $\gamma = |O_d - O_r|$ of the centres
# exceeds the gap $r_0 = r_{ir} - r_{od}$; the penetration is $\delta = \gamma - r_0$ (13). The
# normal $\mathbf n = (\cos\chi, \sin\chi)$ points from $O_r$ to $O_d$, $\chi$ being the whirl
# angle. The model declares these as *outputs* (quantities the kernels compute along a run):

# %%
dry = build_pip_model("pip_dry", flow=False)
out = {o.name: o for o in dry.outputs}
print("outputs of pip_dry:", ", ".join(out))
for name, lhs in (("Gamma", r"\gamma"), ("Delta", r"\delta"), ("v_n", "V_n"), ("v_r", "V_r")):
    show(lhs, out[name].expr)

# %% [markdown]
# **Erratum E6.** (16) prints $\sin\chi = (Y_d - Y_r)/r_0$, $\cos\chi = (X_d - X_r)/r_0$,
# dividing by the gap $r_0$ instead of the distance $\gamma$. That is a unit vector only when
# $\gamma = r_0$ exactly; in contact $\gamma = r_0 + \delta$, so the two agree to first order in
# $\delta/r_0$. The model uses the unit normal by default and keeps the literal form as the
# option `normal="literal"` (kernel `pip_viv_e6`, compared in notebook 4).
#
# The relative velocity of the contact point splits into the normal velocity $V_n$ (15) and the
# slip velocity $V_r$ (18): the tangential relative velocity of the centres plus the surface
# speed $\dot\Psi_d r_{od}$ of the turning drill string.
#
# ## 2.2 The normal force (14) and erratum E14
#
# The contact is a spring-damper acting only while $\delta \ge 0$:
# $F_n = H(\delta)(k_{rb}\delta + c_{rb}V_n)$ (14).

# %%
show("F_n", out["f_n"].expr)

# %% [markdown]
# The damper makes $F_n$ *tensile* when the pipes separate fast enough
# ($V_n < -k_{rb}\delta/c_{rb}$): the wall would pull the drill string back. (14) allows it and
# the default model keeps (14) as printed; **E14** is the option `clip_normal_force=True`, which
# clips $F_n \ge 0$. The two kernels side by side, in the dimensionless groups of the paper's
# Fig. 9 run (Ur = 6), at a fixed small penetration:

# %%
viv = pipsym.load("pip_viv")
viv14 = pipsym.load("pip_viv_e14")
g6 = paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=1.04)
p6 = g6.to_array()
i6 = {n: k for k, n in enumerate(viv.state_names)}


def contact_state(kernel, groups, delta, v_n=0.0, v_r=0.0):
    """Drill string at +x, penetrating by ``delta``; riser at rest at the origin."""
    y = np.zeros(kernel.n_states)
    idx = {n: k for k, n in enumerate(kernel.state_names)}
    y[idx["x_d"]] = groups.R_0 + delta
    y[idx["dx_d"]] = v_n
    y[idx["dpsi"]] = v_r / groups.R_od  # the surface speed is the slip
    return y


delta = 1e-3
vn = np.linspace(-4.0, 1.0, 201)
fn = [viv.eval_outputs(0, contact_state(viv, g6, delta, v), p6)["f_n"] for v in vn]
fn14 = [viv14.eval_outputs(0, contact_state(viv14, g6, delta, v), p6)["f_n"] for v in vn]
v_star = -g6.Omega_rb * delta / (2 * g6.zeta_rb)

fig, ax = plt.subplots(figsize=(6, 3.2))
ax.plot(vn, fn, label="(14) as printed (default)")
ax.plot(vn, fn14, "--", label="E14: clipped $f_n \\geq 0$")
ax.axvline(v_star, color="grey", lw=0.8)
ax.axhline(0, color="k", lw=0.5)
ax.set(xlabel="normal velocity $v_n$", ylabel="$f_n$",
       title=f"dimensionless normal force at $\\Delta$ = {delta:g} (Ur = 6)")
ax.legend()
plt.show()
assert min(fn) < 0 and min(fn14) == 0.0
print(f"tension below v_n = -Omega_rb Delta / (2 zeta_rb) = {v_star:.3f}")

# %% [markdown]
# ## 2.3 Regularized Coulomb friction (17), Fig. 3c
#
# The friction force is $F_\tau = \mu(V_r)F_n$ (17), with a friction coefficient that is linear
# in the slip velocity below a small stick velocity $V_{st}$ and Coulomb's $\mu_0\,\mathrm{sign}
# (V_r)$ above it. The model builds $\mu$ as a `Piecewise` of the slip velocity; replacing the
# slip expression by a plain symbol recovers the law of Fig. 3c:

# %%
V_r = sp.Symbol("V_r", real=True)
mu_law = out["mu"].expr.xreplace({out["v_r"].expr: V_r})
assert mu_law.free_symbols == {V_r, P.G["mu0"], P.V_st}
show(r"\mu(V_r)", mu_law)

# %% [markdown]
# We plot it with `lambdify` for $\mu_0 = 0.2$ and the paper's $V_{st} = 2$ mm/s, and overlay
# the compiled `pip_dry` kernel's own `mu` output at contact states with the same slip (at
# Ur = 0 the paper's time scale is 1 s and $d_{or} = 1$ m, so $v_r$ is in m/s).

# %%
mu_f = sp.lambdify((V_r, P.G["mu0"], P.V_st), mu_law, "numpy")
v = np.linspace(-0.01, 0.01, 801)
kdry = pipsym.load("pip_dry")
g0 = paper_groups("pip_dry", Ur=0.0, mu0=0.2, drive=1.0)
p0 = g0.to_array()
v_pts = np.linspace(-0.008, 0.008, 17)
mu_pts = [kdry.eval_outputs(0, contact_state(kdry, g0, 1e-4, 0.0, x), p0)["mu"] for x in v_pts]
vr_pts = [kdry.eval_outputs(0, contact_state(kdry, g0, 1e-4, 0.0, x), p0)["v_r"] for x in v_pts]

fig, ax = plt.subplots(figsize=(6, 3.2))
ax.plot(v * 1e3, mu_f(v, 0.2, 2e-3), label="model Piecewise (lambdify)")
ax.plot(np.array(vr_pts) * 1e3, mu_pts, "o", ms=4, label="pip_dry kernel output")
ax.axvspan(-2, 2, color="0.9")
ax.set(xlabel="slip velocity $V_r$ (mm/s)", ylabel="$\\mu$", title="Fig. 3c: friction law")
ax.legend()
plt.show()
assert np.allclose(mu_pts, mu_f(np.array(vr_pts), 0.2, 2e-3), atol=1e-12)

# %% [markdown]
# The shaded band $|V_r| \le V_{st}$ is the "stick" zone: there friction acts like a very stiff
# viscous damper (slope $\mu_0 F_n / V_{st}$), which is what makes the paper's choice of a small
# $V_{st}$ a stiffness problem for the integrator (`pipsym.params.rk4_step_limits` quantifies it).
#
# ## 2.4 Where the contact forces act (19), (24)
#
# The normal and friction forces are resolved in $X$, $Y$ (19): on the drill string
# $F_{dx} = -F_n\cos\chi + F_\tau\sin\chi$, $F_{dy} = -F_n\sin\chi - F_\tau\cos\chi$ and the torque
# $T_d = -r_{od}F_\tau$; the riser gets the reaction $-(F_{dx}, F_{dy})$ (24). Made dimensionless
# (notebook 3), the drill-string rows are divided by $m_d$ and the riser rows by $m_{rs}$, so
# the riser feels the reaction scaled by $\eta_m = m_d/m_{rs}$ (erratum E8). The kernel shows it
# directly: a drill string pressed into the wall at $+x$, no friction, no drive, no eccentricity:

# %%
gc = paper_groups("pip_dry", Ur=0.0, mu0=0.0, drive=0.0, eccentricity=0.0)
y = contact_state(kdry, gc, 1e-3)
dy = kdry.eval_rhs(0.0, y, gc.to_array())
f_n = kdry.eval_outputs(0.0, y, gc.to_array())["f_n"]
acc = dict(zip(kdry.state_names[:5], dy[5:], strict=True))
print(f"f_n = {f_n:.4f}")
print(f"x_d'' = {acc['x_d']:.4f}   (-Omega_ld^2 x_d - f_n = {-gc.Omega_ld**2 * y[0] - f_n:.4f})")
print(f"x_r'' = {acc['x_r']:.4f}   (eta_m f_n             = {gc.eta_m * f_n:.4f})")
assert np.isclose(acc["x_d"], -gc.Omega_ld**2 * y[0] - f_n)
assert np.isclose(acc["x_r"], gc.eta_m * f_n)

# %% [markdown]
# ## 2.5 Hydrodynamic forces (20)-(26)
#
# The riser sees the relative flow $U_x = V - \dot X_r$, $U_y = -\dot Y_r$. The lift and drag of a
# fixed cylinder, modulated by the wake variable $q$ through $C_{VL} = qC_{L0}/2$ and
# $C_{DM} = C_{D0} - \alpha C_{L0}^2/2$, give the coefficients $C_{VX}$, $C_{VY}$ of (25), (26)
# (E13: (22) carries a garbled duplicate line in our copy; (25), (26) are the ones to use). The
# single-riser model `riser_viv` declares them as outputs; dimensionless (velocities over
# $V$, with $\dot X_r/V = 2\pi St\, x_r'$):

# %%
riser = build_pip_model("riser_viv", drill_string=False)
rout = {o.name: o for o in riser.outputs}
sc = riser.scaling
for name, lhs in (("u", "U/V"), ("C_VX", "C_{VX}"), ("C_VY", "C_{VY}")):
    show(lhs, sc.apply(rout[name].expr, rout[name].scale))

# %% [markdown]
# Two checks with the compiled `riser_viv` kernel. A riser at rest with no wake ($q = 0$) sees
# only the mean drag $C_{VX} = C_{DM} = 1.101$ (Table 2). With the wake at its free amplitude
# $q = 2$ the lift is $C_{VY} = C_{L0} = 0.3$ and the drag grows by $\alpha C_{L0}^2$.

# %%
kr = pipsym.load("riser_viv")
gr = paper_groups("riser_viv", Ur=6.0)
pr = gr.to_array()
ir = {n: k for k, n in enumerate(kr.state_names)}
C_DM = gr.C_D0 - gr.alpha * gr.C_L0**2 / 2
for qv in (0.0, 2.0):
    yr = np.zeros(kr.n_states)
    yr[ir["q"]] = qv
    o = kr.eval_outputs(0.0, yr, pr)
    print(f"q = {qv}:  u = {o['u']:.4f}  C_VX = {o['C_VX']:.4f}  C_VY = {o['C_VY']:.4f}")
    assert np.isclose(o["u"], 1.0)
    assert np.isclose(o["C_VX"], C_DM + gr.alpha * (qv * gr.C_L0 / 2) ** 2)
    assert np.isclose(o["C_VY"], qv * gr.C_L0 / 2)
print(f"C_DM = C_D0 - alpha C_L0^2 / 2 = {C_DM:.4f}")

# %% [markdown]
# A moving riser changes the relative flow: with $q = 0$ a cross-flow velocity $y_r'$ gives
# $C_{VY} \approx -C_{DM}\,2\pi St\, y_r'$, a fluid *damping* of the cross-flow motion. The
# energy that sustains VIV must therefore come from the wake oscillator.

# %%
dyr = np.linspace(-0.5, 0.5, 101)
fig, ax = plt.subplots(figsize=(6, 3.2))
for qv in (0.0, 2.0):
    cvy = []
    for w in dyr:
        yr = np.zeros(kr.n_states)
        yr[ir["q"]], yr[ir["dy_r"]] = qv, w
        cvy.append(kr.eval_outputs(0.0, yr, pr)["C_VY"])
    ax.plot(dyr, cvy, label=f"q = {qv:g}")
ax.set(xlabel="cross-flow velocity $y_r'$", ylabel="$C_{VY}$",
       title="cross-flow coefficient of a moving riser")
ax.legend()
plt.show()

# %% [markdown]
# ## 2.6 The wake oscillator (23), (32)
#
# The wake variable $q$ obeys a van der Pol equation forced by the riser's accelerations, (23).
# Made dimensionless with $\tau = \omega_s t$ it becomes (32); the model's scaling gives it from
# the dimensional (23), including **E9**: (32) prints $x_r'^2$ in the $\kappa$ term's
# denominator, while the dimensional (23) gives $x_r''^2$. We follow (23) (option
# `wake_denominator="velocity"` keeps the printed form; kernel `riser_viv_e9`).

# %%
wake = riser.aux[0]
show(r"0", sc.apply(wake.residual, wake.scale))

# %% [markdown]
# ### The oscillator alone
#
# Without the structure ($A = \kappa = 0$) it is the classical van der Pol oscillator
# $q'' + \varepsilon(q^2 - 1)q' + q = 0$. For small $\varepsilon$ averaging predicts a limit
# cycle of amplitude 2 at frequency 1, i.e. at the Strouhal frequency $\omega_s$: the wake sheds
# vortices at $\omega_s$ whatever the structure does. A direct integration ($\varepsilon = 0.08$,
# Table 2) from a small perturbation:

# %%
eps = gr.eps


def van_der_pol(t, s):
    return [s[1], -eps * (s[0] ** 2 - 1.0) * s[1] - s[0]]


tau = np.linspace(0.0, 400.0, 8001)
sol = solve_ivp(van_der_pol, (0.0, 400.0), [0.1, 0.0], t_eval=tau, rtol=1e-10, atol=1e-12)
q_free = sol.y[0]
amp = np.abs(q_free[tau > 300]).max()
print(f"limit-cycle amplitude: {amp:.4f}  (averaging: 2)")
assert abs(amp - 2.0) < 0.01

fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
a1.plot(tau, q_free, lw=0.7)
a1.set(xlabel="$\\tau$", ylabel="$q$", title="growth to the limit cycle")
a2.plot(sol.y[0], sol.y[1], lw=0.5)
a2.set(xlabel="$q$", ylabel="$q'$", title="phase portrait", aspect="equal")
plt.tight_layout()
plt.show()

# %% [markdown]
# The generated kernel contains the same equation: the `riser_viv` kernel with the coupling
# switched off ($A = \kappa = 0$) integrates $q$ exactly like the bare oscillator, whatever the
# riser does. We run it with `pipsym.simulate` (the project's compiled integrator; notebook 5
# introduces it), with the adaptive Dormand-Prince method and tight tolerances:

# %%
g_free = gr.replace(A=0.0, kappa=0.0)
y0 = np.zeros(kr.n_states)
y0[ir["q"]] = 0.1
run = pipsym.simulate("riser_viv", g_free, y0=y0, t_end=400.0, method="dopri5", rtol=1e-10,
                      atol=1e-12, dt_out=0.05)
q_kernel = np.interp(tau, run.t, run["q"])
print(f"max |q_kernel - q_free| = {np.abs(q_kernel - q_free).max():.2e}")
assert np.abs(q_kernel - q_free).max() < 1e-5

# %% [markdown]
# ## 2.7 A standalone riser's lock-in
#
# Now the coupling is on: the riser (natural frequency $\Omega_{lr} = \omega_{lr}/\omega_s$) and
# the wake (frequency 1) exchange energy through $A\,y_r''$ and the lift. As the current grows,
# $\omega_s$ grows and passes the riser's frequency; near $\Omega_{lr} \approx 1$ the wake
# *locks in* to the structure and the cross-flow amplitude jumps. We take the single riser of
# the paper's Fig. 14, tuned to the PIP coupling frequency (`single_riser_groups`, notebook 3),
# on the PIP's reduced-velocity axis $U_r = 2\pi V/(\omega_{lr}d_{or})$, and run it at a grid of
# $U_r$ from rest with $q(0) = 2$, recording the steady amplitudes and the cross-flow frequency.

# %%
def riser_response(Ur, variant="riser_viv", t_end=800.0, t_obs=500.0):
    g = single_riser_groups(Ur)
    y0 = np.zeros(kr.n_states)
    y0[ir["q"]] = 2.0
    r = pipsym.simulate(variant, g, y0=y0, t_end=t_end, t_transient=t_obs, dt_out=0.1,
                        method="dopri5", rtol=1e-8)
    assert r.success, r.message
    return {"A_y": r.amplitude("y_r"), "A_x": r.amplitude("x_r"), "Omega_n": g.Omega_lr,
            "w_y": r.spectrum("y_r").peaks(1)[0], "w_q": r.spectrum("q").peaks(1)[0]}


Ur_grid = np.arange(1.0, 16.5, 1.0)
start = time.perf_counter()
res = {name: [riser_response(u, name) for u in Ur_grid]
       for name in ("riser_viv", "riser_viv_e9")}
print(f"{2 * len(Ur_grid)} runs in {time.perf_counter() - start:.1f} s")
print("  Ur    A_y    A_x  Omega_n   w_y    w_q   (frequencies in units of w_s)")
for u, r in zip(Ur_grid, res["riser_viv"], strict=True):
    print(f"{u:4.1f} {r['A_y']:6.3f} {r['A_x']:6.3f} {r['Omega_n']:7.3f} {r['w_y']:6.3f} "
          f"{r['w_q']:6.3f}")

# %%
fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4))
for name, style in (("riser_viv", "o-"), ("riser_viv_e9", "s--")):
    a1.plot(Ur_grid, [r["A_y"] for r in res[name]], style, ms=4, label=f"CF, {name}")
    a1.plot(Ur_grid, [r["A_x"] for r in res[name]], style, ms=3, alpha=0.5,
            label=f"IL, {name}")
a1.set(xlabel="$U_r$", ylabel="amplitude / $d_{or}$", title="single riser: amplitudes")
a1.legend(fontsize=7)
rr = res["riser_viv"]
a2.plot(Ur_grid, [r["w_y"] for r in rr], "o-", ms=4, label="riser CF response $y_r$")
a2.plot(Ur_grid, [r["w_q"] for r in rr], "^", ms=4, label="wake $q$")
a2.plot(Ur_grid, [r["Omega_n"] for r in rr], "k--", lw=1, label="natural $\\Omega_{lr}$")
a2.axhline(1.0, color="k", ls=":", lw=1, label="Strouhal (= 1)")
a2.set(xlabel="$U_r$", ylabel="frequency / $\\omega_s$", title="lock-in", ylim=(0, 2.5))
a2.legend(fontsize=7)
plt.tight_layout()
plt.show()

# %% [markdown]
# Inside the lock-in range the cross-flow response and the wake share one frequency that
# follows the riser's natural frequency $\Omega_{lr}$ (dashed) rather than the Strouhal
# frequency 1 (dotted), and the amplitude is of the order of a diameter. Below the range the
# riser hardly moves and the wake runs a little above the Strouhal frequency. Above it the
# riser again moves little and the wake runs at its own frequency, *below* the Strouhal
# frequency (about 0.7): the riser, driven above its resonance, moves like a mass,
# $y_r'' \propto$ lift $\propto q$, and the forcing $A y_r''$ softens the wake oscillator. Near
# $U_r \approx 2$ the in-line amplitude has its own small peak: the drag fluctuates at twice the
# shedding frequency and meets the natural frequency there (the in-line lock-in that Qu &
# Metrikine's single-oscillator model was built to capture).
#
# **A finding, not a failure.** The paper's single riser (Fig. 14, claim C7 of `MODEL.md`) locks
# in over about $U_r \in [4, 9]$ with a peak near 8. This model, from rest, locks in from about
# 3.5 to beyond 12 with cross-flow amplitudes near 2 diameters, in both wake-denominator forms
# (E9 barely matters here). `MODEL.md` notes the same for a first independent transcription and
# points at the wake model's coupling strength (A, $\varepsilon$, E9, E10) as the first suspect;
# the lock-in study belongs to the sweeps (notebook 6) and the claim reports, not to this
# course. What this notebook establishes is that the forces are the ones of section 2, wired the
# way the paper describes.
