# @package _global_
# NN adaptive iterative learning laws (5.98)-(5.100) of §5.4:
#   (1−γ1) Ŵ_f' = −γ1 Ŵ_f + γ1 Ŵ_f,k−1(t) + q1 e_a ξ_f,   Ŵ_f,k(0) = Ŵ_f,k−1(T), Ŵ_f,0 ≡ 0
#   Ŵ_h,k(t) = Ŵ_h,k−1(t) + q2 e_a ξ_h,                  Ŵ_h,0 ≡ 0
#   (1−γ2) β̂' = −γ2 β̂ + γ2 β̂_k−1(t) + q3 |e_a|,          β̂_k(0) = β̂_k−1(T), β̂_0 ≡ 0
law:
  name: aillc_ch5_error
  module: ailc_cli.components.laws.difference  # the difference law, form (3.26)
  mixed_module: ailc_cli.components.laws.mixed  # Ŵ_f (5.98), β̂ (5.100): the mixed law, form (3.28)
q1: 1.0                 # §5.4.3 exp 1: q1 = 1
q2: 1.0                 # q2 = 1
q3: 0.1                 # not given in the book: q3 = 0.1 (spec decision)
gamma1: 0.5             # γ1 = γ2 = 0.5
gamma2: 0.5
