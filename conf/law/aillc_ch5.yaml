# @package _global_
# NN adaptive iterative learning laws (5.36)-(5.37), both mixed, starting from the previous end value:
#   (1−γ1) Ŵ' = −γ1 Ŵ − γ1 α1 Ŵ + γ1 Ŵ_{k−1}(t) + 2 q1 ξ φ(X̂),   ξ: see `driver`
#   (1−γ2) Ŵ2' = −γ2 Ŵ2 + γ2 Ŵ2_{k−1}(t) + q2 b tanh²(s/η) φ2(y)
law:
  name: aillc_ch5
  module: ailc_cli.components.laws.mixed  # the mixed law, form (3.28)
q1: 0.5                 # §5.3.4 exp 1: q1 = 0.5
q2: 1.0                 # q2 = 1
gamma1: 0.5             # γ1 = 0.5 (variant=corrected sets 0.99)
gamma2: 0.5             # γ2 = 0.5
