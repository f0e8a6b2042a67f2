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
# # 3. Making the equations dimensionless
#
# Section 2.4 of the paper scales lengths by the riser's outer diameter $s = d_{or}$ and time by
# the Strouhal frequency, $\tau = \omega_s t$, eqs. (27)-(32). The kernels integrate these
# dimensionless equations, and every parameter they take is a dimensionless *group*
# (`PARAM_NAMES`). This notebook does the scaling symbolically with the project's `Scaling`
# (`pipsym.derive.scaling`), shows $\tilde M$, $\tilde C$, $\tilde K$, $\tilde{\mathbf Q}$ of (31),
# computes the groups of Table 2 with `pipsym.params`, and derives the coupling frequency (33)
# together with erratum E8.

# %%
import dataclasses

import numpy as np
import sympy as sp
from IPython.display import Math, display
from pipsym.derive import build_pip_model, first_order
from pipsym.derive.models import pip as P
from pipsym.derive.scaling import ScalingError, scale_system

import pipsym
from pipsym import params

G = P.G  # the dimensionless groups, as SymPy symbols
# Rates are plain symbols (dx_d, ddx_d); print them as tau-derivatives.
PRIMES = {P.G["eps"]: r"\varepsilon", P.dq: "q'", P.ddq: "q''", G["e_star"]: "e^*",
          P.q_w: "q", P.dq_w: r"\dot q", P.ddq_w: r"\ddot q"}
for _n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"):
    _b, _s = sp.latex(sp.Symbol(_n)), sp.latex(P.z[_n])
    PRIMES[P.dZ[_n]], PRIMES[P.ddZ[_n]] = rf"\dot{{{_b}}}", rf"\ddot{{{_b}}}"
    PRIMES[P.dz[_n]], PRIMES[P.ddz[_n]] = f"{_s}'", f"{_s}''"


def show(lhs, expr):
    display(Math(f"{lhs} = {sp.latex(expr, symbol_names=PRIMES)}"))


# %% [markdown]
# ## 3.1 The scaling (28), (29)
#
# With $\mathbf Z = S\mathbf z$, $S = \mathrm{diag}(s, s, 1, s, s)$ (the angle is not scaled),
# and $\tau = \omega_s t$, the rates and accelerations become $\dot{\mathbf Z} = \omega_s S
# \mathbf z'$ and $\ddot{\mathbf Z} = \omega_s^2 S\mathbf z''$ (28). The model definition of the
# dry PIP (no flow) carries these replacements in its `Scaling`:

# %%
dry = build_pip_model("pip_dry", flow=False)
sc = dry.scaling
for k in (P.t, P.Z["X_d"], P.dZ["X_d"], P.ddZ["X_d"], P.Z["Psi_d"], P.dZ["Psi_d"]):
    show(sp.latex(k, symbol_names=PRIMES), sc.state[k])
print("reference scales that must cancel:", sc.references)

# %% [markdown]
# Every dimensional parameter is written in the groups and the reference scales (mass $m_d$,
# length $d_{or}$, rate $\omega_s$): the frequency ratios $\Omega_x = \omega_x/\omega_s$ (29),
# the damping ratios (12), the radii $R_x = r_x/d_{or}$, and the mass ratio
# $\eta_m = m_d/m_{rs}$ (E8, below):

# %%
for k, v in sc.params.items():
    show(sp.latex(k), v)

# %% [markdown]
# **Erratum E11.** One physical fluid damper $c_{lf}$ appears in (12) twice: as
# $\zeta_{lf1} = c_{lf}/(2m_d\omega_{ld})$ in the drill-string rows and as
# $\zeta_{lf2} = c_{lf}/(2m_{rs}\omega_{lr})$ in the riser rows. The scaling therefore replaces
# $c_{lf}$ row by row (`row_params`). Table 1 gives both ratios independently, $\zeta_{lf1} =
# 1.2\times10^{-4}$ and $\zeta_{lf2} = 10^{-7}$; one $c_{lf}$ would need
# $\zeta_{lf2} = \zeta_{lf1}\eta_m\Omega_{ld}/\Omega_{lr}$:

# %%
c_lf_rows = {i: m[P.c_lf] for i, m in sc.row_params.items()}
zeta_lf2_one_damper = sp.solve(sp.Eq(c_lf_rows[0], c_lf_rows[3]), G["zeta_lf2"])[0]
show(r"\zeta_{lf2}\big|_{\text{one } c_{lf}}", zeta_lf2_one_damper)
t1, t2 = params.table1(), params.table2()
value = float(zeta_lf2_one_damper.subs({G["zeta_lf1"]: t1.zeta_lf1, G["eta_m"]: t2.eta_m,
                                        G["Omega_ld"]: 1, G["Omega_lr"]: t2.eta_w}))
print(f"Table 1: zeta_lf2 = {t1.zeta_lf2:g};  from one c_lf: {value:.3g}")

# %% [markdown]
# The kernels take both ratios as given (Table 1 as printed); `params.from_physical` derives them
# consistently from one $c_{lf}$. Either way they are tiny and hardly matter.
#
# ## 3.2 The dimensionless matrices (30), (31)
#
# Multiplying $M\ddot{\mathbf Z} + C\dot{\mathbf Z} + K\mathbf Z = \mathbf Q$ by
# $S^{-1}\bar M^{-1}/\omega_s^2$ gives (30), $\tilde M\mathbf z'' + \tilde C\mathbf z' +
# \tilde K\mathbf z = \tilde{\mathbf Q}$, with
#
# $$\tilde C = \frac{S^{-1}\bar M^{-1}CS}{\omega_s},\quad
#   \tilde K = \frac{S^{-1}\bar M^{-1}KS}{\omega_s^2},\quad
#   \tilde{\mathbf Q} = \frac{S^{-1}\bar M^{-1}\mathbf Q}{\omega_s^2},\quad
#   \tilde M = E + S^{-1}\bar M^{-1}\Delta M S \qquad (31)$$
#
# (the paper writes (30) premultiplied by $\tilde M^{-1}$). `first_order` applies (31) with the
# scaling above and checks that only groups and dimensionless states are left:

# %%
fo = first_order(dry)
show(r"\tilde M", fo.Mt)
show(r"\tilde C", fo.Ct)
show(r"\tilde K", fo.Kt)

# %% [markdown]
# Compare with the equations of section 2.4 written out (`MODEL.md` section 4): the drill-string
# rows, divided by $m_d s\omega_s^2$, carry $e^* = e/d_{or}$; the torsion row, divided by
# $J_d\omega_s^2$, carries $j = (R_{id}^2 + R_{od}^2)/2$; the stiffness is
# $\mathrm{diag}(\Omega_{ld}^2, \Omega_{ld}^2, \Omega_{td}^2, \Omega_{lr}^2, \Omega_{lr}^2)$.

# %%
e_s, psi = G["e_star"], P.z["Psi_d"]
j = (G["R_id"] ** 2 + G["R_od"] ** 2) / 2
Mt_expected = sp.Matrix([
    [1, 0, -e_s * sp.sin(psi), 0, 0],
    [0, 1, e_s * sp.cos(psi), 0, 0],
    [-e_s / j * sp.sin(psi), e_s / j * sp.cos(psi), 1 + e_s**2 / j, 0, 0],
    [0, 0, 0, 1, 0],
    [0, 0, 0, 0, 1],
])
Kt_expected = sp.diag(G["Omega_ld"] ** 2, G["Omega_ld"] ** 2, G["Omega_td"] ** 2,
                      G["Omega_lr"] ** 2, G["Omega_lr"] ** 2)
d1 = 2 * G["Omega_ld"]
d2 = 2 * G["Omega_lr"]
Ct_expected = sp.Matrix([
    [d1 * (G["zeta_ld"] + G["zeta_lf1"]), 0, 0, -d1 * G["zeta_lf1"], 0],
    [0, d1 * (G["zeta_ld"] + G["zeta_lf1"]), 0, 0, -d1 * G["zeta_lf1"]],
    [0, 0, 2 * G["zeta_td"] * G["Omega_td"], 0, 0],
    [-d2 * G["zeta_lf2"], 0, 0, d2 * (G["zeta_lr"] + G["zeta_lf2"]), 0],
    [0, -d2 * G["zeta_lf2"], 0, 0, d2 * (G["zeta_lr"] + G["zeta_lf2"])],
])
for name, got, want in (("Mt", fo.Mt, Mt_expected), ("Ct", fo.Ct, Ct_expected),
                        ("Kt", fo.Kt, Kt_expected)):
    assert sp.simplify(got - want) == sp.zeros(5, 5), name
print("Mt, Ct, Kt agree with section 2.4 written out.")

# %% [markdown]
# The drill-string block of $\tilde M$ has determinant exactly 1 (the $\Psi$ dependence cancels),
# so `first_order` solves for $\mathbf z''$ with the adjugate and the kernels do no linear solve:

# %%
det = sp.simplify(fo.Mt[:3, :3].det())
show(r"\det \tilde M_{1:3,1:3}", det)
assert det == 1

# %% [markdown]
# $\tilde{\mathbf Q}$ carries the contact forces of notebook 2 (long `Piecewise` expressions).
# With the contact switched off ($\Omega_{rb} = 0$) what is left are the centrifugal terms of the
# eccentric mass and the drive terms of the torsion row,
# $2\zeta_{td}\Omega_{td}\Omega_0 + \Omega_{td}^2\Omega_0\tau$:

# %%
Qt_free = fo.Qt.subs(G["Omega_rb"], 0)
show(r"\tilde{\mathbf Q}\big|_{\Omega_{rb}=0}", Qt_free)
assert sp.simplify(Qt_free[2] - (2 * G["zeta_td"] * G["Omega_td"] * G["Omega_0"]
                                 + G["Omega_td"] ** 2 * G["Omega_0"] * P.tau)) == 0

# %% [markdown]
# ### The machinery proves the result dimensionless
#
# `Scaling.apply` checks the free symbols of every entry: a reference scale that does not cancel,
# or a dimensional parameter without a replacement, is an error naming the symbol. Here we forget
# to say what $k_{ld}$ is:

# %%
broken = dataclasses.replace(sc, params={k: v for k, v in sc.params.items() if k != P.k_ld})
try:
    scale_system(dry.system, broken, dry.lengths, dry.row_masses, dry.z, dry.dz)
except ScalingError as err:
    print("ScalingError:", err)
else:
    raise AssertionError("the broken scaling should have failed")

# %% [markdown]
# ### The wake equation (32) and erratum E9
#
# The flow variants add the wake oscillator. Its dimensional form (23), divided by
# $\omega_s^2$ with $\ddot X_r = \omega_s^2 d_{or} x_r''$, becomes

# %%
viv = build_pip_model("pip_viv")
wake = viv.aux[0]
show("(23)", wake.residual)
wake_scaled = viv.scaling.apply(wake.residual, wake.scale)
show(r"(23)/\omega_s^2", wake_scaled)
q, dq, ddq = wake.dimensionless
xr2, yr2 = P.ddz["X_r"], P.ddz["Y_r"]
eq32_E9 = ddq + G["eps"] * (q**2 - 1) * dq + q - G["kappa"] * xr2 * q / (1 + xr2**2) - G["A"] * yr2
assert sp.simplify(wake_scaled - eq32_E9) == 0

# %% [markdown]
# (32) as printed has $1 + x_r'^2$ (a velocity) in the denominator of the $\kappa$ term; the
# scaling of (23) gives $1 + x_r''^2$ (an acceleration). We follow (23); the printed form is the
# model option `wake_denominator="velocity"` (kernels `*_e9`):

# %%
viv_e9 = build_pip_model("pip_viv_e9", options=P.ModelOptions(wake_denominator="velocity"))
w9 = viv_e9.aux[0]
show(r"(32)\ \text{as printed}", viv_e9.scaling.apply(w9.residual, w9.scale))

# %% [markdown]
# ## 3.3 The groups of Table 2
#
# Tables 1 and 2 of the paper, as `pipsym.params` holds them:

# %%
for tab in (t1, t2):
    print(type(tab).__name__)
    for f in dataclasses.fields(tab):
        print(f"  {f.name:10s} {getattr(tab, f.name)}")
print(f"  C_D0 = C_DM + alpha C_L0^2/2 = {t2.C_D0:.4f},  R_ir = {t2.R_ir},  "
      f"gap ratio R_od/R_0 = {t2.gap_ratio:g}")

# %% [markdown]
# For $U_r > 0$ the time scale is $\omega_s = 2\pi St V/d_{or} = St\,\omega_{lr}U_r$, so
# $\Omega_{lr} = 1/(St\,U_r)$ and every $\Omega_x = \omega_x/(St\,\omega_{lr}U_r)$. For $U_r = 0$
# the paper sets $s = 1$ and $\omega_s = 1$ rad/s (time in seconds). `paper_groups` builds the
# kernel's parameter vector from the quantities the paper varies: here Fig. 9's run
# ($U_r = 6$, $\mu_0 = 0.2$, drive $\Omega_0 = 1.04\,\Omega_{ld}$):

# %%
g = params.paper_groups("pip_viv", Ur=6.0, mu0=0.2, drive=1.04)
w_s = t2.St * t1.w_lr * 6.0
print(f"omega_s = St w_lr Ur = {w_s:.4f} rad/s")
for name, val in g.as_dict().items():
    print(f"  {name:9s} = {val:.6g}")
assert np.isclose(g.Omega_lr, 1 / (0.2 * 6.0))
assert np.isclose(g.Omega_ld, t1.w_ld / w_s)
assert np.isclose(g.Omega_0, 1.04 * g.Omega_ld)
assert list(g.names) == list(pipsym.load("pip_viv").param_names)  # exactly the kernel's order

# %% [markdown]
# Two parameters deserve a remark. The eccentricity $e$ is never stated in the paper:
# `e_star` defaults to $0.1R_0$, an assumption (results that depend on it must say so). And
# $\eta_\omega$: Table 2 gives $\eta_\omega = 2$, which is $\omega_{lr}/\omega_{ld}$ (Table 1:
# $2.5133/1.2566$); eq. (27) prints the inverse, $\omega_{ld}/\omega_{lr}$.
#
# ## 3.4 The coupling frequency (33) and erratum E8
#
# When the drill string stays in contact with the riser wall the two move as one body, with
# frequency $\omega_c^2 = (k_{ld} + k_{lr})/(m_d + m_{rs})$ (33). In the groups (the model's own
# replacements for $k_{ld}$, $k_{lr}$, $m_{rs}$, divided by $\omega_s^2$):

# %%
Oc2 = sp.simplify(sc.apply((P.k_ld + P.k_lr) / (P.m_ref + P.m_rs), P.w_s**2))
show(r"\Omega_c^2", Oc2)
ratio = sp.sqrt(Oc2.subs({G["Omega_ld"]: 1, G["Omega_lr"]: 2, G["eta_m"]: t2.eta_m}))
print(f"Omega_c / Omega_ld = {float(ratio):.4f}   (paper: 1.8425)")
print(f"params.coupling_frequency: {params.coupling_frequency(g) / g.Omega_ld:.4f}")
assert abs(float(ratio) - 1.8425) < 1e-4

# %% [markdown]
# **Erratum E8.** The paper's 1.8425 needs $\eta_m = m_d/m_{rs}$, the drill string's mass over
# the riser's mass *including* the added mass, which is how $m_{rs}$ enters (33). Eq. (27) defines
# $\eta_m = m_d/m_r$ (structural mass only); with Table 2's 0.2528 read that way,
# $m_d/m_{rs} = \eta_m m^*/(1 + m^*)$ and the frequency is 1.8807 instead. And (34), the
# "rearranged" (33), gives neither, with either reading of $\eta_\omega$:

# %%
eta_m_as_27 = t2.eta_m * t2.m_star / (1 + t2.m_star)
for label, em in (("eta_m = m_d/m_rs = 0.2528:         ", t2.eta_m),
                  (f"eta_m = m_d/m_r (27), m_d/m_rs = {eta_m_as_27:.4f}:", eta_m_as_27)):
    Oc = params.coupling_frequency(Omega_ld=t1.w_ld, Omega_lr=t1.w_lr, eta_m=em) / t1.w_ld
    print(f"{label} Omega_c/Omega_ld = {Oc:.4f}")
for eta_w in (2.0, 0.5):
    print(f"(34) as printed, eta_w = {eta_w}:    Omega_c/Omega_ld = "
          f"{params.eq34_as_printed(t2.eta_m, eta_w, t2.m_star):.4f}")

# %% [markdown]
# ### A check with the kernel: the stuck system's frequency
#
# The coupling frequency is a property of the linearized dynamics in contact, so the generated
# kernel must know it. Take the dry PIP ($U_r = 0$, no friction, no drive, no eccentricity),
# press the drill string against the wall at $+x$ by a tiny $\Delta$ and compute the eigenvalues
# of the kernel's Jacobian `jac`. The normal (here $x$) direction has the stiff contact mode and
# the stuck mode; the tangential ($y$) direction keeps the two free frequencies (1 and 2 in units
# of $\Omega_{ld}$; the contact adds only a geometric stiffness $f_n/\Gamma$, negligible for a
# tiny $\Delta$), and the torsion its own.

# %%
kd = pipsym.load("pip_dry")
gd = params.paper_groups("pip_dry", Ur=0.0, mu0=0.0, drive=0.0, eccentricity=0.0)
y = np.zeros(kd.n_states)
y[kd.state_names.index("x_d")] = gd.R_0 + 1e-10
J = kd.eval_jac(0.0, y, gd.to_array())
freqs = np.unique(np.round(np.abs(np.linalg.eigvals(J).imag) / gd.Omega_ld, 4))
print("damped frequencies / Omega_ld:", freqs)
Oc = params.coupling_frequency(gd) / gd.Omega_ld
print(f"coupling frequency (33)/Omega_ld: {Oc:.4f}")
assert np.min(np.abs(freqs - Oc)) < 1e-3

# %% [markdown]
# One of the frequencies is $\Omega_c = 1.8425\,\Omega_{ld}$: the kernel, derived from the
# energies, the contact law and the scaling, agrees with (33) and with the paper's number, and
# only with $\eta_m = m_d/m_{rs}$ (E8). (The others: 1 and 2 from the tangential direction, the
# torsion at $\Omega_{td}\sqrt{1-\zeta_{td}^2}$, and the contact mode.) Notebook 4 looks at how
# these kernels are generated.
