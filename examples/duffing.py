"""Forced Duffing oscillator x'' + delta x' + alpha x + beta x^3 = gamma cos(Omega t).

Declared by its energies: T = x'^2/2, U = alpha x^2/2 + beta x^4/4, D = delta x'^2/2 and the
harmonic force gamma cos(Omega t). The drive metadata tells the runtime that the system is
periodic in t with period 2 pi / Omega (stroboscopic Poincare sections, harmonic balance).
Derive it with ``pipsym derive --model examples/duffing.py --out examples/generated``.
"""

import sympy as sp
from pipsym.derive import Model, Param

model = Model("duffing", description="Forced Duffing oscillator x'' + delta x' + alpha x "
              "+ beta x^3 = gamma cos(Omega t) (dimensional time t).")
x, dx = model.coordinate("x")
delta, alpha, beta, gamma, Omega = model.parameters(
    delta=Param(0.3, (0.0, None)), alpha=-1.0, beta=1.0, gamma=Param(0.5, (0.0, None)),
    Omega=Param(1.2, (0.0, None)))
model.T = dx**2 / 2
model.U = alpha * x**2 / 2 + beta * x**4 / 4
model.D = delta * dx**2 / 2
model.force(x, gamma * sp.cos(Omega * model.t))
model.output("energy", dx**2 / 2 + alpha * x**2 / 2 + beta * x**4 / 4)
model.drive(Omega)
model.default_state = {"x": 1.0}
