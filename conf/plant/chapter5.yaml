# Plant (5.81): ẋ1 = x2, ẋ2 = f(X) + h(y_τ, t) + u + d(t), f = −x1 x2 sin(x1 x2),
# h = 0.5 sin t e^{−|cos 0.5t|} (y_τ1 sin y_τ1 + y_τ2 sin y_τ2); delays and d as chapter 4.
module: ailc_cli.components.plants.chapter5   # the module of its equations
h_amp: 0.5              # h's amplitude 0.5 (5.81)
d_amp: 0.5              # d(t) = 0.5 · rand · sin t (as chapters 3-4)
tau1_amp: 0.5           # τ1(t) = 0.5 (1 + sin 0.3t) (§4.4)
tau1_omega: 0.3
tau2_amp: 0.8           # τ2(t) = 0.8 (1 + sin 0.5t) (§4.4)
tau2_omega: 0.5
