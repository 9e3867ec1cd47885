# @package _global_
# NN adaptive iterative learning laws (6.42)-(6.44) of §6.4, each of the mixed form (3.28):
#   (1−γ1) Ŵ_fi' = −(γ1 + α1) Ŵ_fi + γ1 Ŵ_fi,k−1(t) + 2 q1 ξ_i φ_f(x̂)
#   (1−γ2) Ŵ_gij' = −(γ2 + α) Ŵ_gij + γ2 Ŵ_gij,k−1(t) + 2 q2 ξ_i u_j φ̄_g(q)
#   (1−γ3) Ŵ_Ξi' = −γ3 Ŵ_Ξi + γ3 Ŵ_Ξi,k−1(t) + q3 s_i φ̄_Ξ(Z),   Ŵ_k(0) = Ŵ_k−1(T)
# Their gains q1, q2, q3, γ1, γ2, γ3 are the experiment's (conf/chapter6.yaml; variant=corrected sets γ1).
law:
  name: aillc_ch6
  module: ailc_cli.components.laws.mixed  # the mixed law, form (3.28)
