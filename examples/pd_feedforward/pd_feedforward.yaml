# PD feedback plus a learning feedforward around chapter 2's plant and dead zone (not in the book).
# An experiment of one's own: `ailc run pd_feedforward user=.` from this folder.
# Every key at this level can be overridden on the command line: `ailc run pd_feedforward user=. q_ff=10`.
defaults:
  - run: default        # the run keys every experiment shares: the package's conf/run/default.yaml
  - _self_
  - plant: chapter2     # the book's plant (2.56): conf/plant/chapter2.yaml
  - actuator: dead_zone # the dead zone (2.3) of chapter 2
  - observer: none
  - law: pd_feedforward # its gains kp, kd, q_ff, and the controller: law/pd_feedforward.yaml
  - hydra: ailc

scheme: pd_feedforward  # the controller: the module pd_feedforward.py of this folder
experiment: {chapter: null, number: 1, figures: null}   # not in the book: its first experiment
iterations: 10          # not in the book: ten iterations, as chapter 2's
T: 10.0                 # t ∈ [0, 10], as chapter 2's
x0: [0.0, 1.0]          # not in the book: x0 = x_d(0) = [0, 1], the same every iteration
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # where x0=null draws from (chapter 2's)
rand: uniform           # the random factor of the disturbance (chapter 2's plant has none)
lam: 2.0                # λ of e_s = λ e1 + e2, as chapter 2's
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # y_d = sin t
