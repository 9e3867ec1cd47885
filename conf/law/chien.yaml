# @package _global_
# Chien's mixed law (1.20), controller (1.15) (scalar plant only):
#   (1−γ) θ̂_k' = −γ θ̂_k + γ θ̂_{k−1}(t) + q ξ(x) e_k,  θ̂_k(0) = θ̂_{k−1}(T);  γ ∈ [0, 1]
#   (γ = 0: French's (1.8); γ = 1: Qu's (1.11), solved as the algebraic law).
law:
  name: chien
  module: ailc_cli.components.laws.chien  # θ̂_k(t) and its rate, form (1.8)
q: 1.0                  # not given in the book: learning gain q > 0
gamma: 0.5              # not given in the book: γ ∈ [0, 1]
