"""The van der Pol oscillator x'' - mu (1 - x^2) x' + x = 0 (autonomous limit cycle, amplitude
close to 2 for small mu), declared by T, U and a nonlinear damping force."""

from pipsym.derive import Model, Param

model = Model("van_der_pol", description="Van der Pol oscillator x'' - mu (1 - x^2) x' + x = 0.")
x, dx = model.coordinate("x")
(mu,) = model.parameters(mu=Param(1.0, (0.0, None)))
model.T = dx**2 / 2
model.U = x**2 / 2
model.force(x, mu * (1 - x**2) * dx)
model.event("section", x > 0)  # Poincare section x = 0
model.default_state = [2.0, 0.0]
