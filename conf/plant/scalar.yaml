# Plant (1.14) of §1.2.2: ẋ = θ(t) ξ(x) + u — θ(t) unknown and time varying, ξ(x) known.
# The book gives no numbers for this example: every value below is ours.
module: ailc_cli.components.plants.scalar   # the module of its equations
theta0: 1.0             # not given in the book: θ(t) = θ0 + θ1 sin(ω_θ t)
theta1: 0.5             # not given in the book
omega_theta: 2.0        # not given in the book
xi: x2                  # the book's example ξ(x) = x² ; x_sin_x: ξ(x) = x sin x
