"""The Lorenz system, a plain first-order model: x' = sigma (y - x), y' = x (rho - z) - y,
z' = x y - beta z (classic parameters sigma = 10, rho = 28, beta = 8/3)."""

from pipsym.derive import Model, Param

model = Model("lorenz", description="Lorenz (1963) system x' = sigma (y - x), "
              "y' = x (rho - z) - y, z' = x y - beta z.")
x, y, z = model.states("x y z")
sigma, rho, beta = model.parameters(sigma=Param(10.0, (0.0, None)), rho=28.0,
                                    beta=Param(8.0 / 3.0, (0.0, None)))
model.ode(x, sigma * (y - x))
model.ode(y, x * (rho - z) - y)
model.ode(z, x * y - beta * z)
model.event("section", z - (rho - 1) > 0)  # the Poincare plane z = rho - 1
model.default_state = [1.0, 1.0, 1.0]
