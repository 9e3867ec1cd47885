# Linear test plant (not in the book): ẋ1 = x2, ẋ2 = −a1 x2 + g u, no delay, no disturbance.
# For the classical laws only (ailc_cli/schemes/classical.py): with error=filtered and λ = a1 the
# filtered error obeys ė_s,k = (1 − g kd) ė_s,k−1 under D-type ILC, so the contraction rate is known.
module: ailc_cli.components.plants.linear   # the module of its equations
a1: 2.0                 # not given in the book
g: 1.0                  # ∂ẋ2/∂u (not given in the book)
