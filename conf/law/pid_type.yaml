# @package _global_
# PID-type ILC (§1.2.1): u_k = u_{k−1} + kp e_{k−1} + kd ė_{k−1} + ki ∫_0^t e_{k−1}.
law:
  name: pid_type
  module: ailc_cli.components.laws.pid_type  # its coefficients of the filtered form (1.5)
scheme: classical       # the classical ILC closed loop (ailc_cli/schemes/classical.py) around the chapter's plant and actuator
error: output           # output: e = y_d − y (the book's sign in (1.2)); filtered: e = λ(y_d − y) + (ẏ_d − ẏ), needs the measured x2
tau_d: 0.005            # not given in the book: derivatives of e through s/(τ_d s + 1), τ_d in s
direction: 1.0          # known sign of the control gain (classical ILC needs it; refused if it differs from the plant's)
qfilter:                # not given in the book: zero-phase Butterworth low-pass on the learned feedforward, between iterations
  order: 2
  cutoff: null          # rad/s; null = no Q-filter
kp: 0.5                 # not given in the book
kd: 0.2                 # not given in the book
ki: 0.1                 # not given in the book
