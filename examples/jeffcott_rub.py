"""Jeffcott rotor with rotor-stator rub and Coulomb friction (forward and backward whirl).

A disc of mass m on a shaft of stiffness k (damping c), spin speed w, imbalance e, inside a
stator with radial clearance h and contact stiffness k_s. In contact (r = |X, Y| >= h) the stator
pushes with F_n = k_s (r - h) and rubs with mu(v) F_n against the slip velocity
v = r chi' + R w of the contact point (regularized Coulomb: linear for |v| <= V_st). Scaled by
h and omega_n = sqrt(k/m) (tau = omega_n t). Forward synchronous whirl off contact has
chi' = Omega; backward rolling whirl (dry whip) has v = 0, i.e. chi' = -R* Omega / Gamma.
"""

import sympy as sp
from pipsym.derive import Model, Param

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
model.force(X, m * e * w**2 * sp.cos(w * model.t) - F_n * (X - mu * Y) / r)
model.force(Y, m * e * w**2 * sp.sin(w * model.t) - F_n * (Y + mu * X) / r)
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
