# @package _global_
# Closed-loop P-type ILC (1.2): u_k(t) = u_{k−1}(t) + q e_k(t) (q is feedback and learning gain).
law:
  name: p_type_closed
  module: ailc_cli.components.laws.p_type_closed  # its coefficients of the filtered form (1.5)
scheme: classical       # the classical ILC closed loop (ailc_cli/schemes/classical.py) around the chapter's plant and actuator
error: output           # output: e = y_d − y (the book's sign in (1.2)); filtered: e = λ(y_d − y) + (ẏ_d − ẏ), needs the measured x2
tau_d: 0.005            # not given in the book: derivatives of e through s/(τ_d s + 1), τ_d in s
direction: 1.0          # known sign of the control gain (classical ILC needs it; refused if it differs from the plant's)
qfilter:                # not given in the book: zero-phase Butterworth low-pass on the learned feedforward, between iterations
  order: 2
  cutoff: null          # rad/s; null = no Q-filter
q: 0.8                  # gain q > 0 (not given in the book)
