# @package _global_
# Xu's AILC (1.15)-(1.16) (scalar plant only): u_k = −K e_k + ẋ_r − θ̂_k ξ(x_k),
#   θ̂_k(t) = θ̂_{k−1}(t) + q ξ(x_k) e_k(t),  θ̂_0 ≡ 0  — the same loop as law=qu.
law:
  name: xu
  module: ailc_cli.components.laws.qu  # θ̂_k(t) and its rate, form (1.8)
q: 1.0                  # not given in the book: learning gain q > 0
