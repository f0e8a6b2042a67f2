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
# # 1. From energies to equations of motion
#
# This is the first notebook of the `pipsym` course. We follow section 2.1 of Hou, Long, Meng &
# Liu, *Nonlinear coupled motions of a pipe-in-pipe system experiencing vortex-induced
# vibrations* (Nonlinear Dynamics, 2024; "the paper" below, equation numbers are its own), and
# derive the equations of motion (4)-(10) of the pipe-in-pipe (PIP) system, a drill string
# rotating inside a riser, from its kinetic energy T, potential energy U and Rayleigh
# dissipation function D, eqs. (1)-(3).
#
# Everything is done with the project's own tools: the symbols of the model (`pipsym.derive.models.pip`),
# the generic Lagrange engine `pipsym.derive.lagrange` and the model definition
# `build_pip_model`. At the end we check that our derivation *is* the one the generated kernels
# are built from.
#
# The printed equations (4)-(10) have been damaged by the OCR of the paper we work from (and, in
# two places, by the paper itself). Where the printed form is wrong we show it, say why, and
# check our resolution; these are errata E1-E5 of `MODEL.md`.

# %%
import sympy as sp
from IPython.display import Math, display
from pipsym.derive import build_pip_model, lagrange
from pipsym.derive.models import pip as P  # the model's symbols: coordinates, parameters, groups
from pipsym.derive.lagrange import time_derivative

# Rates and accelerations are plain symbols (dX_d, ddX_d); print them with dots.
DOTS = {}
for _n in ("X_d", "Y_d", "Psi_d", "X_r", "Y_r"):
    _base = sp.latex(sp.Symbol(_n))
    DOTS[P.dZ[_n]] = rf"\dot{{{_base}}}"
    DOTS[P.ddZ[_n]] = rf"\ddot{{{_base}}}"


def show(lhs, expr):
    """Display ``lhs = expr`` in LaTeX, with dots for time derivatives."""
    display(Math(f"{lhs} = {sp.latex(expr, symbol_names=DOTS)}"))


# %% [markdown]
# ## 1.1 Coordinates and kinematics (Figs. 2, 3)
#
# The generalized coordinates are $\mathbf Z = (X_d, Y_d, \Psi_d, X_r, Y_r)$: the centre $O_d$
# of the drill string, its rotation angle $\Psi_d$ and the centre $O_r$ of the riser, all
# measured from the static configuration (Fig. 3a). The flow $V$ is along $+X$ (in-line, IL),
# $Y$ is cross-flow (CF). The rotation angle is the rigid rotation of the top drive plus the
# torsional deformation, $\Psi_d = \Theta_d + \omega_0 t$.
#
# The model keeps coordinates, rates and accelerations as plain symbols (`X_d`, `dX_d`,
# `ddX_d`), so that the expressions stay easy to print and substitute; time derivatives along a
# motion are taken with the chain rule (`time_derivative`).

# %%
names = ("X_d", "Y_d", "Psi_d", "X_r", "Y_r")
q = [P.Z[n] for n in names]
qd = [P.dZ[n] for n in names]
qdd = [P.ddZ[n] for n in names]
t = P.t
Xd, Yd, Psi, Xr, Yr = q
dXd, dYd, dPsi, dXr, dYr = qd
m_d, m_rs, J_d, e, w0 = P.m_ref, P.m_rs, P.J_d, P.e, P.w0
show(r"\mathbf Z", sp.Matrix(q).T)
show(r"\dot{\mathbf Z}", sp.Matrix(qd).T)

# %% [markdown]
# The drill string's mass centre $G$ sits at the eccentricity $e$ from its geometric centre, along
# $+X$ in the static configuration (Fig. 3a), and turns with the drill string:
# $\mathbf r_G = (X_d + e\cos\Psi_d,\; Y_d + e\sin\Psi_d)$. Its velocity is the time derivative:

# %%
r_G = sp.Matrix([Xd + e * sp.cos(Psi), Yd + e * sp.sin(Psi)])
v_G = r_G.applyfunc(lambda c: time_derivative(c, q, qd, qdd, t))
show(r"\mathbf v_G", v_G)

# %% [markdown]
# ## 1.2 The energies (1)-(3)
#
# By König's theorem the kinetic energy of the drill string is that of its mass at $G$ plus the
# rotation about $G$; the riser moves with its structural mass plus the added mass of the
# water, $m_{rs} = m_r + m_{ar}$:

# %%
T = (sp.Rational(1, 2) * m_d * (v_G.T * v_G)[0] + sp.Rational(1, 2) * J_d * dPsi**2
     + sp.Rational(1, 2) * m_rs * (dXr**2 + dYr**2))
show("T", T)

# %% [markdown]
# **Erratum E1.** Eq. (1) as printed reads
# $T = \tfrac12 m_d(\dot X_d - e\dot\Psi_d\sin\Psi_d)^2
# + \tfrac12 m_d(\dot Y_d + e\dot\Psi_d\cos\dot\Psi_d)^2 + \dots$, with $\cos\dot\Psi_d$: a
# cosine of an angular *rate*. The kinematics above says it must be $\cos\Psi_d$. A teaching
# check: the printed form is not the kinetic energy of Fig. 3's kinematics, the corrected one is.

# %%
T_rest = sp.Rational(1, 2) * J_d * dPsi**2 + sp.Rational(1, 2) * m_rs * (dXr**2 + dYr**2)
T_eq1_printed = (sp.Rational(1, 2) * m_d * (dXd - e * dPsi * sp.sin(Psi)) ** 2
                 + sp.Rational(1, 2) * m_d * (dYd + e * dPsi * sp.cos(dPsi)) ** 2 + T_rest)
T_eq1_E1 = T_eq1_printed.subs(sp.cos(dPsi), sp.cos(Psi))

print("T - T(1) as printed == 0:", sp.simplify(T - T_eq1_printed) == 0)
assert sp.simplify(T - T_eq1_printed) != 0
assert sp.simplify(T - T_eq1_E1) == 0
print("T - T(1) with E1     == 0:", sp.simplify(T - T_eq1_E1) == 0)

# %% [markdown]
# The potential energy (2) has the lateral springs of both pipes and the torsional spring of the
# drill string. The torsional spring acts on the *deformation* $\Theta_d = \Psi_d - \omega_0 t$,
# not on $\Psi_d$ (the top drive turns the spring's upper end). The dissipation function (3)
# has the structural dampers, the torsional damping of the drill string and of the drilling fluid
# ($c_{td} + c_{tf}$, on $\dot\Theta_d = \dot\Psi_d - \omega_0$) and the lateral damping of the
# drilling fluid $c_{lf}$, which acts on the *relative* velocity of the two pipes.

# %%
theta, dtheta = Psi - w0 * t, dPsi - w0
half = sp.Rational(1, 2)
U = (half * P.k_ld * (Xd**2 + Yd**2) + half * P.k_td * theta**2
     + half * P.k_lr * (Xr**2 + Yr**2))
D = (half * P.c_ld * (dXd**2 + dYd**2) + half * (P.c_td + P.c_tf) * dtheta**2
     + half * P.c_lr * (dXr**2 + dYr**2) + half * P.c_lf * ((dXd - dXr) ** 2 + (dYd - dYr) ** 2))
show("U", U)
show("D", D)

# %% [markdown]
# ## 1.3 Lagrange's equations
#
# With generalized forces $\mathbf F = (F_{dx}, F_{dy}, T_d, F_{rx}, F_{ry})$ (the contact and
# fluid forces of notebook 2; here they stay abstract symbols), Lagrange's equations
#
# $$\frac{d}{dt}\frac{\partial T}{\partial \dot Z_i} - \frac{\partial T}{\partial Z_i}
#   + \frac{\partial D}{\partial \dot Z_i} + \frac{\partial U}{\partial Z_i} = F_i$$
#
# are what `lagrange(q, qd, qdd, t, T, U, D, forces)` evaluates. It returns them in the paper's
# form (4), $M\ddot{\mathbf Z} + C\dot{\mathbf Z} + K\mathbf Z = \mathbf Q$: $M$ is the Hessian in
# the accelerations, $C$ and $K$ the Hessians of $D$ and $U$ at rest, and $\mathbf Q$ collects
# the applied forces plus everything that is not of the linear form (centrifugal terms, the
# drive terms of the torsional spring and damper).

# %%
F = sp.symbols("F_dx F_dy T_d F_rx F_ry", real=True)
sys_nb = lagrange(q, qd, qdd, t, T, U, D, F)
M, C, K, Q = sys_nb.M, sys_nb.C, sys_nb.K, sys_nb.Q
show("M", M)
show("C", C)
show("K", K)
show(r"\mathbf Q", Q)

# %% [markdown]
# A check of the engine that does not use it: the $X_d$ row must be Newton's second law for the
# mass centre $G$ in $X$, $m_d \ddot X_G = F_{dx} - c_{ld}\dot X_d - c_{lf}(\dot X_d - \dot X_r)
# - k_{ld} X_d$, and the residual $M\ddot{\mathbf Z} + C\dot{\mathbf Z} + K\mathbf Z - \mathbf Q$
# vanishes along every motion.

# %%
a_G = v_G.applyfunc(lambda c: time_derivative(c, q, qd, qdd, t))
newton_x = (m_d * a_G[0] + P.c_ld * dXd + P.c_lf * (dXd - dXr) + P.k_ld * Xd - F[0])
assert sp.simplify(sys_nb.residual()[0] - newton_x) == 0
print("row X_d of M Z'' + C Z' + K Z - Q is Newton's law for G: True")

# %% [markdown]
# ## 1.4 Comparison with the printed (4)-(10)
#
# ### The mass matrix (5)-(7) and erratum E3
#
# The paper splits $M = \bar M + \Delta M$ (5) with the constant diagonal $\bar M$ (6; the OCR lost
# the bar: "$M = \mathrm{diag}[\dots]$") and the eccentricity coupling $\Delta M$ (7). As our OCR
# prints it, (7) has only four rows, the last of six zeros: the rows of the riser were dropped
# and merged. Transcribed literally it is not even a matrix:

# %%
s, c = sp.sin(Psi), sp.cos(Psi)
dM_printed_rows = [
    [0, 0, -m_d * e * s, 0, 0],
    [0, 0, m_d * e * c, 0, 0],
    [-m_d * e * s, m_d * e * c, m_d * e**2, 0, 0],
    [0, 0, 0, 0, 0, 0],
]
try:
    sp.Matrix(dM_printed_rows)
except ValueError as err:
    print("sp.Matrix(eq. 7 as printed) ->", type(err).__name__, ":", err)

# %% [markdown]
# **E3**: $\Delta M$ is $5\times 5$ with zero riser rows and columns. Our $M$ minus
# $\bar M = \mathrm{diag}(m_d, m_d, J_d, m_{rs}, m_{rs})$ is exactly that:

# %%
Mbar = sp.diag(m_d, m_d, J_d, m_rs, m_rs)
dM_E3 = sp.Matrix(5, 5, lambda i, j: dM_printed_rows[i][j] if i < 3 else 0)
show(r"\Delta M_{E3}", dM_E3)
assert sp.simplify(M - Mbar - dM_E3) == sp.zeros(5, 5)
print("M == Mbar + dM (E3): True")

# %% [markdown]
# The drill-string block of $M$ depends on $\Psi_d$, but its determinant does not: it is
# $m_d^2 J_d$. So $M$ can be inverted symbolically once and for all, and the generated kernels
# need no linear solve at run time (`solve_linear_blocks`).

# %%
det = sp.simplify(M[:3, :3].det())
show(r"\det M_{1:3,1:3}", det)
assert sp.simplify(det - m_d**2 * J_d) == 0

# %% [markdown]
# ### The stiffness matrix (8) and erratum E2
#
# (8) is printed (twice) as $K = \mathrm{diag}[k_{ld}, k_{ld}, k_{ld}, k_{lr}, k_{lr}]$. The third
# entry multiplies $\Psi_d$, the torsion, whose spring is $k_{td}$: **E2**, the third entry is
# $k_{td}$.

# %%
K_printed = sp.diag(P.k_ld, P.k_ld, P.k_ld, P.k_lr, P.k_lr)
K_E2 = sp.diag(P.k_ld, P.k_ld, P.k_td, P.k_lr, P.k_lr)
show(r"K - K_{(8)}", K - K_printed)
assert K - K_printed != sp.zeros(5, 5)
assert K - K_E2 == sp.zeros(5, 5)

# %% [markdown]
# ### The damping matrix (9) and erratum E4
#
# (9) is garbled beyond repair in our copy: four rows of two or three entries,
#
# $$C_{(9)} = \begin{bmatrix} c_{ld}+c_{lf} & -c_{lf} & -c_{lf}\\ c_{ld}+c_{lf} & -c_{lf} &
# -c_{lf}\\ -c_{lf} & c_{lr}+c_{lf} & \\ -c_{lf} & c_{lr}+c_{lf} & \end{bmatrix},$$
#
# with no torsional entry at all. **E4**: build $C$ from $D$, $C_{ij} = \partial^2 D/\partial\dot
# Z_i\partial\dot Z_j$, which is what `lagrange` did. The printed entries are all there: the
# fluid damper $c_{lf}$ couples $X_d$ with $X_r$ and $Y_d$ with $Y_r$, and the torsion row carries
# $c_{td} + c_{tf}$.

# %%
assert C == C.T
assert (C[0, 0], C[0, 3], C[3, 3]) == (P.c_ld + P.c_lf, -P.c_lf, P.c_lr + P.c_lf)
assert C[2, 2] == P.c_td + P.c_tf
# D is quadratic in the rates except for the drive: what C does not hold goes to Q.
leftover = sp.expand(D - (sp.Matrix(qd).T * C * sp.Matrix(qd))[0] / 2)
show(r"D - \tfrac12 \dot{\mathbf Z}^T C \dot{\mathbf Z}", sp.factor(leftover))

# %% [markdown]
# The leftover is linear in $\dot\Psi_d$: its derivative, $-(c_{td}+c_{tf})\omega_0$, moves to the
# right-hand side and is the drive term of $Q_3$. Likewise $\tfrac12 k_{td}(\Psi_d - \omega_0
# t)^2$ gives $k_{td}\Psi_d$ in $K$ and $k_{td}\omega_0 t$ in $Q_3$.
#
# ### The generalized forces (10) and erratum E5
#
# (10) prints $\mathbf Q = [\mathbf F_d; \mathbf F_r] + [e m_d\dot\Psi_d^2\cos\Psi_d,\;
# e m_d\dot\Psi_d^2\sin\Psi_d,\; (c_{td}+c_{tf})\omega_0 + k_{td}\omega_0 t,\; 0]^T$: the second
# vector has four rows against the five of $\mathbf F$. **E5**: it has five, the riser rows both
# zero. The centrifugal terms and the drive terms agree with the derivation:

# %%
Q_inertial_printed = [e * m_d * dPsi**2 * c, e * m_d * dPsi**2 * s,
                      (P.c_td + P.c_tf) * w0 + P.k_td * w0 * t, 0]
Q_E5 = sp.Matrix(F) + sp.Matrix(Q_inertial_printed + [0])
print("rows of F:", len(F), " rows of the printed second vector:", len(Q_inertial_printed))
show(r"\mathbf Q - \mathbf Q_{E5}", sp.simplify(Q - Q_E5))
assert sp.simplify(Q - Q_E5) == sp.zeros(5, 1)

# %% [markdown]
# ## 1.5 The project's model is this derivation
#
# `build_pip_model` (in `derive/models/pip.py`) writes the same energies once, with the contact and
# fluid forces of the next notebook in place of our abstract $\mathbf F$, and feeds them to the
# same engine. Its $M$, $C$ and $K$ must equal ours. Its $\mathbf Q$ equals ours once the applied
# forces are switched off (no flow, and no contact: $k_{rb} = c_{rb} = 0$, so $F_n = 0$).

# %%
model = build_pip_model("pip_dry", flow=False)
sm = model.system
assert tuple(sm.q) == tuple(q) and tuple(sm.qd) == tuple(qd)
assert sm.M == M and sm.C == C and sm.K == K
Q_model_free = sm.Q.subs({P.k_rb: 0, P.c_rb: 0})
assert sp.simplify(Q_model_free - Q.subs(dict.fromkeys(F, 0))) == sp.zeros(5, 1)
print(model.description)
print("M, C, K and the force-free Q of the project's model equal the derivation above.")

# %% [markdown]
# With the contact on, the rows of $\mathbf Q$ carry the contact law: the drill string gets
# $(F_{dx}, F_{dy}, T_d)$ of (19) and the riser the reaction $-(F_{dx}, F_{dy})$ of (24), so the
# lateral contact forces cancel pairwise (action and reaction), while the centrifugal term stays:

# %%
for i, j in ((0, 3), (1, 4)):
    pair = sp.expand(sm.Q[i] + sm.Q[j] - Q_model_free[i] - Q_model_free[j])
    assert pair == 0
print("Q[X_d] + Q[X_r] and Q[Y_d] + Q[Y_r]: the contact forces cancel pairwise.")

# %% [markdown]
# **Summary.** From the kinematics of Fig. 3 we derived T, U and D (1)-(3), fed them to Lagrange's
# equations and recovered (4)-(10) with five corrections: E1 ($\cos\Psi_d$ in T), E2 ($k_{td}$ in
# K), E3 and E5 (5-row $\Delta M$ and $\mathbf Q$), E4 ($C$ from $D$). The next notebook writes
# the forces $\mathbf F$; notebook 3 makes everything dimensionless.
