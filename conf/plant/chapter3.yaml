# Plant (3.59): ẋ1 = x2, ẋ2 = f(X) + h(X_τ, t) + g(X, t) u + d(t)
#   f = −x1 x2 sin(x1 x2),  g = 0.9 + 0.1 |cos 2t|² sin²(x1 x2),
#   h = 0.2 sin t e^{−|cos 2t|} [x1(t−τ1) sin x1(t−τ1) + x2(t−τ2) sin x2(t−τ2)],  d = 0.5 rand sin t
module: ailc_cli.components.plants.chapter3   # the module of its equations
g0: 0.9                 # g = g0 + g_amp |cos(g_omega t)|² sin²(x1 x2)
g_amp: 0.1
g_omega: 2.0
h_amp: 0.2              # h = h_amp sin t e^{−|cos(h_omega t)|} [...]
h_omega: 2.0
d_amp: 0.5              # d = d_amp · rand · sin t
tau1: {c: 0.5, sin: 0.5, cos: 0.0, omega: 1.0}    # τ1 = 0.5 (1 + sin t), τ1,max = 1
tau2: {c: 1.0, sin: 0.0, cos: -0.5, omega: 1.0}   # τ2 = 1 − 0.5 cos t, τ2,max = 1.5
