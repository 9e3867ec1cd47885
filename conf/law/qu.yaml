# @package _global_
# Qu's difference law (1.11), controller (1.15) (scalar plant only):
#   θ̂_k(t) = θ̂_{k−1}(t) + q ξ(x) e_k(t),  θ̂_0 ≡ 0.
law:
  name: qu
  module: ailc_cli.components.laws.qu  # θ̂_k(t) and its rate, form (1.8)
q: 1.0                  # not given in the book: learning gain q > 0
