# @package _global_
# NN adaptive iterative learning laws (3.26)-(3.28):
#   Ŵ_Ξ,k(t) = Ŵ_Ξ,k−1(t) + q1 s_k Φ_Ξ,  Ŵ_Ψ,k(t) = Ŵ_Ψ,k−1(t) + q2 s_k μ_k Φ_Ψ  (Ŵ_0 = 0);
#   (1−γ) β̂_k' = −γ β̂_k + γ β̂_{k−1}(t) + q3 |s_k|(1 + |μ_k|),  β̂_k(0) = β̂_{k−1}(T), β̂_0 ≡ 0.
law:
  name: aillc_ch3
  module: ailc_cli.components.laws.difference  # the difference law, form (3.26)
  mixed_module: ailc_cli.components.laws.mixed  # β̂ (3.28): the mixed law, form (3.28)
q1: 1.0                 # §3.5.1 exp 1: q1 = q2 = 1
q2: 1.0
q3: 0.01                # q3 = 0.01
gamma: 0.5              # γ = 0.5
