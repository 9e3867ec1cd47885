# Manipulator (6.1), §6.5: M(q) q̈ + C(q, q̇) q̇ + G(q) + H(y_τ) = u + d, n = 2 joints, output
# delays y_τi = q_i(t − τ_i(t)); M, C, G of the two-link arm (ailc_cli/components/manipulator.py)
module: ailc_cli.components.plants.manipulator   # the module of its equations
m1: 1.0               # §6.5: m1 = m2 = 1 kg
m2: 1.0
l1: 0.5               # l1 = l2 = 0.5 m (l2 enters no equation of (6.1))
lc1: 0.25             # lc1 = lc2 = 0.25 m
lc2: 0.25
I1: 0.1               # I1 = I2 = 0.1 kg m²
I2: 0.1
g: 9.81
h_amp: 0.5            # H = [0.5 sin t e^{−|cos 0.5t|} y_τ1 sin y_τ1, 0.5 cos t e^{−|cos 0.5t|} y_τ2 cos y_τ2]
d_amp: 0.1            # d = [0.1 rand sin t, 0.1 rand sin t]
tau1: {amp: 0.5, sign: 1.0, omega: 0.3}    # τ1 = 0.5(1 + sin 0.3t)
tau2: {amp: 0.8, sign: -1.0, omega: 0.5}   # τ2 = 0.8(1 − sin 0.5t)
history: initial      # not given in the book consistently: initial = y(t) = y(0) before t = 0 (spec convention); zero = y(t) = 0 as (6.4) prints
