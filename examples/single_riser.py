"""A rigid riser section on a spring in cross flow with the Facchinetti wake oscillator
(Facchinetti, de Langre & Biolley 2004), dimensionless time t = Omega_f T, y = Y / D:

    y'' + (2 xi delta + gamma / mu) y' + delta^2 y = M q
    q'' + eps (q^2 - 1) q' + q = A y''

delta = omega_s / Omega_f, mu = mass ratio, M = C_L0 / (16 pi^2 St^2 mu), gamma = C_D / (4 pi St).
Far from lock-in the wake settles on its van der Pol limit cycle of amplitude about 2.
"""

import sympy as sp
from pipsym.derive import Model, Param

model = Model("single_riser", description="Riser cross-flow oscillator coupled to the "
              "Facchinetti wake oscillator (acceleration coupling A y'').")
y, dy = model.coordinate("y")
q, dq, ddq = model.state("q", order=2)
delta, xi, mu, St, C_L0, C_D, eps, A = model.parameters(
    delta=Param(1.0, (0.0, None)), xi=Param(0.0031, (0.0, None)), mu=Param(2.79, (0.0, None)),
    St=Param(0.2, (0.0, None)), C_L0=0.3, C_D=Param(2.0, (0.0, None)),
    eps=Param(0.3, (0.0, None)), A=12.0)
gamma = C_D / (4 * sp.pi * St)
model.T = dy**2 / 2
model.U = delta**2 * y**2 / 2
model.D = (2 * xi * delta + gamma / mu) * dy**2 / 2
model.force(y, C_L0 / (16 * sp.pi**2 * St**2 * mu) * q)
model.ode(q, residual=ddq + eps * (q**2 - 1) * dq + q - A * model.dd(y))
model.output("lift", C_L0 * q / 2)  # the lift coefficient C_L = C_L0 q / 2
model.default_state = {"q": 0.1}
