# @package _global_
# Adaptive iterative learning law (2.24): β̂_k(t) = β̂_{k−1}(t) + q s_k(t) Φ, β̂_0 = 0.
law:
  name: aillc_ch2
  module: ailc_cli.components.laws.difference  # the difference law, form (3.26)
q: 1.0                  # learning gain q > 0 (§2.5 exp 1)
