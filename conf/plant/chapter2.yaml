# Plant (2.56): ẋ1 = x2, ẋ2 = f(X, X_τ, θ) + g(t) u + d(t)
module: ailc_cli.components.plants.chapter2   # the module of its equations
g0: 2.0                 # g(t) = g0 + g_amp sin t = 2 + 0.5 sin t
g_amp: 0.5
d_amp: 0.1              # d(t) = 0.1 sin t
tau_amp: 0.5            # τ(t) = 0.5 (1 + sin t), τ_max = 1
g_sign: 1.0             # not in the book: −1 flips the control direction (Assumption 2.3 needs +1)
