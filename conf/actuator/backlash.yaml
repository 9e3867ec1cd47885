# Backlash-like hysteresis (4.3): du/dt = α |dv/dt| (c v − u) + B1 dv/dt, c > B1 (§4.2.2)
# Rate independent: advanced with the increment of v over each step, du/dv = α sgn(Δv)(c v − u) + B1
# (spec decision), solved exactly on each monotone piece.
module: ailc_cli.components.actuators.backlash   # the module of its equations
alpha: 1.0              # §4.5.1: α = 1 (book misprint: the text around Fig. 4.1 calls it β)
c: 1.1635               # c = 1.1635
B1: 0.345               # B1 = 0.345
u0: 0.0                 # u_k(0) = 0 (Fig. 4.1), every iteration
