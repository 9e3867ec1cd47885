# @package _global_
# Adaptive iterative learning laws (4.31)-(4.32):
#   Ŵ_k(t) = Ŵ_{k−1}(t) + q1 s_k φ(Z_k),  Ŵ_0 = 0;
#   (1−γ) ε̂_k' = −γ ε̂_k + γ ε̂_{k−1}(t) + q2 |s_k|,  ε̂_k(0) = ε̂_{k−1}(T), ε̂_0 ≡ 0.
law:
  name: aillc_ch4
  module: ailc_cli.components.laws.difference  # the difference law, form (3.26)
  mixed_module: ailc_cli.components.laws.mixed  # ε̂ (4.32): the mixed law, form (3.28)
q1: 0.8                 # §4.5.1 exp 1: q1 = 0.8
q2: 0.1                 # q2 = 0.1
gamma: 0.5              # γ = 0.5
