# @package _global_
# The corrections derived in docs/chapter5.md (§5.4) from the book's own argument; each is a
# switch of its own (`zhat0=measured`, `qfilter.cutoff=4`, `r_form=needed`).
variant_name: corrected
zhat0: measured         # not given in the book: ẑ_k(0) = [z1,k(0), 0] (z1 is measured), hence e1(0) = 0 and w(0) = 0
r_form: needed          # book misprint: (5.101) needs r = β̂ tanh(e_a β̂/Δ_k); the printed e_a β̂ tanh(·) is never negative
qfilter:
  cutoff: 4.0           # not given in the book: zero-phase 2nd-order Butterworth Q-filter on the stored Ŵ_h,k trace, 4 rad/s
  order: 2
