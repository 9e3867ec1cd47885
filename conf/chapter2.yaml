# Chapter 2: parametric AILC of nonlinear time-delay systems with dead-zone input (§2.5).
# Every key at this level can be overridden on the command line: `ailc run chapter2 q=2 K1=3`.
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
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
iterations: 10          # §2.5 exp 1: ten iterations
T: 10.0                 # §2.5: t ∈ [0, 10]
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # §2.5 exp 1: x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [0.5, 1.5]
rand: uniform           # random factor of the disturbance; chapter 2's d(t) = 0.1 sin t has none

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
