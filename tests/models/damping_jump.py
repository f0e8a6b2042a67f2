"""Test model: a forced oscillator whose damping jumps at x = 0,

    x'' + c(x) x' + k x = F cos(Omega t),   c = c_neg for x < 0, c_pos for x >= 0,

so the vector field (not only its Jacobian) jumps across the switching surface x = 0 whenever
x' != 0: the case where the saltation matrix differs from the identity."""

import sympy as sp
from pipsym.derive import Model, Param

model = Model("damping_jump", description="Forced oscillator whose damping coefficient jumps "
              "at x = 0 (the vector field jumps there).")
x, dx = model.coordinate("x")
c_neg, c_pos, k, F, Omega = model.parameters(
    c_neg=Param(0.05, (0.0, None)), c_pos=Param(0.8, (0.0, None)), k=Param(1.0, (0.0, None)),
    F=0.5, Omega=Param(1.0, (0.0, None)))
model.T = dx**2 / 2
model.U = k * x**2 / 2
model.force(x, -sp.Piecewise((c_neg, x < 0), (c_pos, True)) * dx + F * sp.cos(Omega * model.t))
model.event("x_zero", x > 0)
model.drive(Omega)
