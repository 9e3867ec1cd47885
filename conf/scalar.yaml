# Chapter 1, §1.2.2: the adaptive-learning examples on the scalar plant (1.14) ẋ = θ(t)ξ(x) + u
# with controller (1.15). The book gives no numbers for this example: every value below is ours.
# `ailc run scalar law=french|qu|xu|chien gamma=0.5`
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
  - _self_
  - plant: scalar
  - actuator: none
  - observer: none
  - law: xu
  - hydra: ailc

scheme: scalar
experiment: {chapter: 1, number: 1, figures: "none (§1.2.2 has no simulation)"}
iterations: 10          # not given in the book
T: 5.0                  # not given in the book: t ∈ [0, 5]
x0: [0.0]               # not given in the book: x_k(0) = x_r(0) = 0 (identical initial condition of the CEF analysis)
x0_interval: [[0.0, 0.0]]   # used only with x0: null
rand: 0.0               # the plant has no random disturbance
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # not given in the book: x_r(t) = sin t
K: 2.0                  # not given in the book: K > 0 of (1.15)
