# @package _global_
# §5.3 as printed, plus only the decisions that make it well defined (η floor eta_min, δ, ...).
variant_name: book
driver: book            # the printed driver z1 Cᵀ(CCᵀ + δI)^{−1}PB of (5.36)
gamma1: 0.5             # §5.3.4: γ1 = 0.5
