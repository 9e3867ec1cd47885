# @package _global_
# Forgetting-factor ILC (1.6): u_k = p u_{k−1} + q1 e_{k−1} + q2 e_k, 0 < p ≤ 1.
law:
  name: forgetting
  module: ailc_cli.components.laws.forgetting  # its coefficients of the filtered form (1.5)
scheme: classical       # the classical ILC closed loop (ailc_cli/schemes/classical.py) around the chapter's plant and actuator
error: output           # output: e = y_d − y (the book's sign in (1.2)); filtered: e = λ(y_d − y) + (ẏ_d − ẏ), needs the measured x2
tau_d: 0.005            # not given in the book: derivatives of e through s/(τ_d s + 1), τ_d in s
direction: 1.0          # known sign of the control gain (classical ILC needs it; refused if it differs from the plant's)
qfilter:                # not given in the book: zero-phase Butterworth low-pass on the learned feedforward, between iterations
  order: 2
  cutoff: null          # rad/s; null = no Q-filter
p: 0.95                 # forgetting factor (not given in the book)
q1: 0.5                 # not given in the book
q2: 0.2                 # not given in the book
