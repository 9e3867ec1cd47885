# @package _global_
# Filtered ILC (1.5): u_k = A u_{k−1} + B e_{k−1} + C e_k with A the zero-phase low-pass qfilter
# (the book: "choose A(t) as a low pass filter"), B = q1, C = q2.
law:
  name: filtered
  module: ailc_cli.components.laws.filtered  # its coefficients of the filtered form (1.5)
scheme: classical       # the classical ILC closed loop (ailc_cli/schemes/classical.py) around the chapter's plant and actuator
error: output           # output: e = y_d − y (the book's sign in (1.2)); filtered: e = λ(y_d − y) + (ẏ_d − ẏ), needs the measured x2
tau_d: 0.005            # not given in the book: derivatives of e through s/(τ_d s + 1), τ_d in s
direction: 1.0          # known sign of the control gain (classical ILC needs it; refused if it differs from the plant's)
qfilter:                # not given in the book: zero-phase Butterworth low-pass on the learned feedforward, between iterations
  order: 2
  cutoff: 5.0           # A = Q: rad/s (not given in the book)
q1: 0.5                 # B (not given in the book)
q2: 0.2                 # C (not given in the book)
