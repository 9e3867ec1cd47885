# @package _global_
# The corrections derived in docs/chapter6.md from the book's own Lyapunov argument; each is a
# switch of its own (`driver=exact`, `gamma1=0.99`, `g_estimate=nominal`).
variant_name: corrected
driver: exact           # ξ = P21 ỹ + P22 ẑ2, ẑ2 = [s/(τ_f s + 1)]ỹ + K1 ỹ: the driver (6.19), (6.20) drop
gamma1: 0.99            # not given in the book: the mixed law's leftover error scales with 1 − γ1
g_estimate: nominal     # not given in the book: Ĝ held at Ŵ_g,0 = M(0)^{−1} (q2 = 0): (6.43) makes Ĝ singular
