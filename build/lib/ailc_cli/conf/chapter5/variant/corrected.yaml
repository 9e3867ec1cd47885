# @package _global_
# The corrections derived in docs/chapter5.md from the book's own Lyapunov argument; each is a
# switch of its own (`driver=exact`, `gamma1=0.99`).
variant_name: corrected
driver: exact           # ξ = P21 z1 + P22 ẑ2, ẑ2 = [s/(τ_f s + 1) + k1] z1: the driver (5.27) drops
gamma1: 0.99            # not given in the book: the mixed law's leftover error scales with 1 − γ1
