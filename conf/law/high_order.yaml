# @package _global_
# High-order ILC (1.4): u_k = Σ_i a_i u_{k−i}(t) + Σ_i b_i e_{k−i}(t), i = 1..n.
# `b` is the list b_1..b_n here; in chapter 2 the same top-level key is the b > 1 of (2.21), which
# only chapter 2's own AILC uses: under law=high_order the list replaces it (config.py checks it as
# the coefficient list, docs/classical_ilc.md).
law:
  name: high_order
  module: ailc_cli.components.laws.high_order  # its coefficients of the filtered form (1.5)
scheme: classical       # the classical ILC closed loop (ailc_cli/schemes/classical.py) around the chapter's plant and actuator
error: output           # output: e = y_d − y (the book's sign in (1.2)); filtered: e = λ(y_d − y) + (ẏ_d − ẏ), needs the measured x2
tau_d: 0.005            # not given in the book: derivatives of e through s/(τ_d s + 1), τ_d in s
direction: 1.0          # known sign of the control gain (classical ILC needs it; refused if it differs from the plant's)
qfilter:                # not given in the book: zero-phase Butterworth low-pass on the learned feedforward, between iterations
  order: 2
  cutoff: null          # rad/s; null = no Q-filter
a: [0.6, 0.4]           # a_1..a_n (not given in the book); Σ a_i = 1 keeps the feedforward
b: [0.5, 0.3]           # b_1..b_n (not given in the book)
