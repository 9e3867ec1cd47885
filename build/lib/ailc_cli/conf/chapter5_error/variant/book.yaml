# @package _global_
# §5.4 as printed, plus only the decisions that make it well defined (τ_f, Δ_k, q3, ẑ(0), w(0)).
variant_name: book
zhat0: zero             # not given in the book: ẑ_k(0) = 0 (spec decision); e1(0) = z1(0)
r_form: printed         # r = e_a β̂ tanh(e_a β̂/Δ_k) in u_r = −(1/L(s)) r, as (5.97) prints
qfilter:
  cutoff: null          # no Q-filter on Ŵ_h (the book has none); a number (rad/s) turns it on
  order: 2              # Butterworth order of the Q-filter (when on)
