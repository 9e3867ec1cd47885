# Plant (4.59): ẋ1 = x2, ẋ2 = f(X) + h(X_τ, t) + g(X, t) u + d(t), f, h, d as plant (3.59)
#   (book misprint: "as same as system (3.67)"; chapter 3's plant is (3.59)),
#   g = 0.7 + 0.3 |cos 0.5t|² sin²(x1 x2), times g_sign (top-level key, unknown to the controller)
module: ailc_cli.components.plants.chapter3   # (4.59) is (3.59) with other numbers
g0: 0.7                 # g = g0 + g_amp |cos(g_omega t)|² sin²(x1 x2)
g_amp: 0.3
g_omega: 0.5
h_amp: 0.2              # h = 0.2 sin t e^{−|cos 2t|} [...] as (3.59)
h_omega: 2.0
d_amp: 0.5              # d = 0.5 · rand · sin t as (3.59)
tau1: {c: 0.5, sin: 0.5, cos: 0.0, omega: 0.3}    # τ1 = 0.5 (1 + sin 0.3t)
tau2: {c: 0.8, sin: 0.8, cos: 0.0, omega: 0.5}    # τ2 = 0.8 (1 + sin 0.5t)
