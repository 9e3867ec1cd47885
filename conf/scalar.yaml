# Chapter 1, §1.2.2: the adaptive-learning examples on the scalar plant (1.14) ẋ = θ(t)ξ(x) + u
# with controller (1.15). The book gives no numbers for this example: every value below is ours.
# `ailc run scalar law=french|qu|xu|chien gamma=0.5`
defaults:
  - _self_
  - plant: scalar
  - actuator: none
  - observer: none
  - law: xu
  - hydra: ailc

scheme: scalar
experiment: {chapter: 1, number: 1, figures: "none (§1.2.2 has no simulation)"}
seed: 0                 # not given in the book: seed (the example is deterministic)
iterations: 10          # not given in the book
T: 5.0                  # not given in the book: t ∈ [0, 5]
dt: 1.0e-3              # not given in the book: RK4 step
solver: rk4             # not given in the book: rk4 (classical RK4, fixed step dt) or trbdf2 (L-stable TR-BDF2, error-controlled, steps end on the grid; docs/decisions.md)
rtol: 1.0e-10           # not given in the book: trbdf2's relative local error tolerance (docs/convergence.md: 1e-10 completes the book; 1e-9 lets chapter 2's slide along the floored layer break at some random initial states)
atol: 1.0e-13           # not given in the book: trbdf2's absolute local error tolerance
x0: [0.0]               # not given in the book: x_k(0) = x_r(0) = 0 (identical initial condition of the CEF analysis)
x0_interval: [[0.0, 0.0]]   # used only with x0: null
rand: 0.0               # the plant has no random disturbance
diverge_bound: 1.0e8    # not given in the book: |state| or |signal| above this stops the run
save: full              # not given in the book: what a run stores: full (traces.h5 with the traces below) or metrics (summary tables only, no traces.h5)
save_every: 1           # not given in the book: keep every Nth grid point of a saved iteration (and always its last)
save_signals: null      # not given in the book: null = every state and signal; else a list of names to keep (t is always kept)
save_iterations: null   # not given in the book: null = every iteration; else a list of k (-1: the last iteration run)
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # not given in the book: x_r(t) = sin t
K: 2.0                  # not given in the book: K > 0 of (1.15)
