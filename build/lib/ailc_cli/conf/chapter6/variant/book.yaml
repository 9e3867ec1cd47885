# @package _global_
# Chapter 6 as printed, plus only the decisions that make it well defined (δ, δ1, the
# transpose form of the regularised inverse, the nets, Ŵ_g,0, ...: conf/chapter6.yaml).
variant_name: book
driver: book            # the printed driver ỹᵀCᵀ(CCᵀ + δI)^{−1}PB of (6.42), (6.43)
gamma1: 0.5             # §6.5: γ = 0.5
g_estimate: learned     # (6.43) with q2 = 1
