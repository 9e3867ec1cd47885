# Chapter 2: parametric AILC of nonlinear time-delay systems with dead-zone input (§2.5).
# Every key at this level can be overridden on the command line: `ailc run chapter2 q=2 K1=3`.
defaults:
  - _self_
  - plant: chapter2
  - actuator: dead_zone
  - observer: none
  - law: aillc_ch2
  - exp: "1"             # the book's experiment number: conf/chapter2/exp/N.yaml
  - hydra: ailc

hydra:
  searchpath:
    - file://${oc.env:AILC_CONF_DIR}/chapter2   # the `exp` group of this chapter

scheme: chapter2
seed: 0                 # not given in the book: seed of the initial-state and noise generators
iterations: 10          # §2.5 exp 1: ten iterations
T: 10.0                 # §2.5: t ∈ [0, 10]
dt: 1.0e-3              # not given in the book: the grid that traces and metrics are written on (and the rk4 step; docs/convergence.md)
solver: rk4             # not given in the book: rk4 (classical RK4, fixed step dt) or trbdf2 (L-stable TR-BDF2, error-controlled, steps end on the grid; docs/decisions.md)
rtol: 1.0e-10           # not given in the book: trbdf2's relative local error tolerance (docs/convergence.md: 1e-10 completes the book; 1e-9 lets chapter 2's slide along the floored layer break at some random initial states)
atol: 1.0e-13           # not given in the book: trbdf2's absolute local error tolerance
x0: null                # null: drawn per iteration from x0_interval (seeded); [x1, x2]: fixed
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # §2.5 exp 1: x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [0.5, 1.5]
rand: uniform           # random factor of the disturbance; chapter 2's d(t) = 0.1 sin t has none
diverge_bound: 1.0e8    # not given in the book: |state| or |signal| above this stops the run
save: full              # not given in the book: what a run stores: full (traces.h5 with the traces below) or metrics (summary tables only, no traces.h5)
save_every: 1           # not given in the book: keep every Nth grid point of a saved iteration (and always its last)
save_signals: null      # not given in the book: null = every state and signal; else a list of names to keep (t is always kept)
save_iterations: null   # not given in the book: null = every iteration; else a list of k (-1: the last iteration run)

# Controller (2.23) and boundary layer (2.6)-(2.8), §2.5 exp 1
lam: 2.0                # λ (Hurwitz polynomial s + λ, n = 2)
K: 3.0                  # K of η(t) = ε e^{−Kt} (2.7)
K1: 2.0                 # K1 of (2.23)
b: 5.0                  # b > 1 of (2.21)
epsilon_1: 1.0          # ε1 ≥ |e1(0)|
epsilon_2: 1.0          # ε2 ≥ |e2(0)|
epsilon: null           # null: ε = λ ε1 + ε2 (= 3 in §2.5), as (2.7) defines it
eta_min: null           # not given in the book: η(t) = max(ε e^{−Kt}, eta_min); null = 9e-7 under solver=trbdf2 (acts from t = 5.007 s here), 0 (the book's η) under solver=rk4 (docs/decisions.md)
h1: 1.0                 # h1 of Assumption 2.2 (§2.5: h1 = 1)
h2: 1.0                 # h2 of Assumption 2.2 (§2.5: h2 = 1)
