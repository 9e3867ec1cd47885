# @package _global_
# French's differential law (1.8) with the alignment (1.10), controller (1.15) (scalar plant only):
#   θ̂_k' = q ξ(x) e_k,  θ̂_k(0) = θ̂_{k−1}(T),  θ̂_1(0) = 0.
law:
  name: french
  module: ailc_cli.components.laws.french  # θ̂_k(t) and its rate, form (1.8)
q: 1.0                  # not given in the book: learning gain q > 0
