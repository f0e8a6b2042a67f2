"""The Rossler system, first order: x' = -y - z, y' = x + a y, z' = b + z (x - c)
(standard parameters a = b = 0.2, c = 5.7)."""

from pipsym.derive import Model

model = Model("rossler", description="Rossler (1976) system x' = -y - z, y' = x + a y, "
              "z' = b + z (x - c).")
x, y, z = model.states("x y z")
a, b, c = model.parameters(a=0.2, b=0.2, c=5.7)
model.ode(x, -y - z)
model.ode(y, x + a * y)
model.ode(z, b + z * (x - c))
model.event("section", x > 0)  # Poincare half-plane x = 0 (use crossings with y < 0)
model.default_state = [1.0, 1.0, 0.0]
