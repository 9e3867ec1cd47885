# Dead zone (2.3): u = m(t)(v − b_r) for v ≥ b_r, 0 inside, m(t)(v − b_l) for v ≤ b_l
module: ailc_cli.components.actuators.dead_zone   # the module of its equations
m0: 1.0                 # m(t) = m0 + m_amp sin(m_omega t) = 1 + 0.2 sin t (§2.5)
m_amp: 0.2
m_omega: 1.0
b_r: 0.25               # §2.5: b_r = 0.25
b_l: -0.25              # §2.5: b_l = −0.25
