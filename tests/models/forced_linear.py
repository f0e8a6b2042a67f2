"""Test model: the forced linear oscillator m x'' + c x' + k x = F cos(Omega t) (drive metadata;
its steady state and Floquet multipliers are known in closed form)."""

import sympy as sp
from pipsym.derive import Model, Param

model = Model("forced_linear", description="Forced linear oscillator m x'' + c x' + k x "
              "= F cos(Omega t).")
x, dx = model.coordinate("x")
m, c, k, F, Omega = model.parameters(m=Param(1.0, (1e-12, None)), c=Param(0.1, (0.0, None)),
                                     k=Param(1.0, (0.0, None)), F=1.0,
                                     Omega=Param(1.5, (0.0, None)))
model.T = m * dx**2 / 2
model.U = k * x**2 / 2
model.D = c * dx**2 / 2
model.force(x, F * sp.cos(Omega * model.t))
model.drive(Omega)
