# @package _global_
# A saturated difference law for chapter 3's NN weights (saturated_law.py), not in the book:
#   Ŵ_k(t) = sat_w̄(Ŵ_{k−1}(t) + q s_k Φ), each weight clipped to [−w̄, w̄] (q1 for Ŵ_Ξ,
#   q2 with the drive s_k μ_k for Ŵ_Ψ); β̂ still learns by the mixed law (3.28).
law:
  name: saturated_difference
  module: saturated_law # the module that computes it, found through `user=DIR`
  mixed_module: ailc_cli.components.laws.mixed  # β̂'s law (3.28): the book's mixed law
  w_max: 0.1            # w̄: the bound of every weight (it binds: unclipped, some exceed 0.15)
q1: 1.0                 # as chapter 3's aillc_ch3
q2: 1.0
q3: 0.01
gamma: 0.5
