# Chapter 3: RBF-NN AILC of nonparameterized time-delay systems with dead-zone input (§3.5).
# Every key at this level can be overridden on the command line: `ailc run chapter3 q1=2 lam=3`.
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
  - _self_
  - plant: chapter3
  - actuator: dead_zone
  - observer: none
  - law: aillc_ch3
  - exp: "1"             # the book's experiment number: conf/chapter3/exp/N.yaml
  - hydra: ailc

hydra:
  searchpath:
    - file://${oc.env:AILC_CONF_DIR}/chapter3   # the `exp` group of this chapter

scheme: chapter3
iterations: 5           # §3.5.1 exp 1: five iterations
T: 12.566               # §3.5.1: t ∈ [0, 4π]; 4π = 12.56637 rounded down to 12.566 so that dt = 1e-3 divides T
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # §3.5.1 exp 1: x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [0.5, 1.5]
rand: uniform           # random factor of d(t) = 0.5 · rand · sin t: uniform on [0, 1] per step (spec decision)
g_sign: 1.0             # not in the book: −1 flips the control direction (Assumption 3.3 needs g > 0)

# Controller (3.25) and boundary layer (2.6)-(2.8), §3.5.1 exp 1
lam: 2.0                # λ (Hurwitz polynomial s + λ, n = 2)
K: 3.0                  # K of η(t) = ε e^{−Kt} (2.7)
epsilon_1: 1.0          # ε1 ≥ |e1(0)|
epsilon_2: 1.0          # ε2 ≥ |e2(0)|
epsilon: null           # null: ε = λ ε1 + ε2 (= 3 in §3.5.1), as (2.7) defines it
eta_min: null           # not given in the book: η(t) = max(ε e^{−Kt}, eta_min); null = 9e-7 under solver=trbdf2 (acts from t = 5.007 s in §3.5.1), 0 (the book's η) under rk4 (docs/decisions.md)
b: 5.0                  # not given in the book: b > 1 of (3.16)/Lemma 2.2; enters only Theorem 3.1's bound (1+m)η, not the controller

# RBF networks (3.3), (3.20)-(3.21): centres c_j = (2j − l)/l · centres, width σ
nn:
  xi:                   # Φ_Ξ on X^Ξ = [X, X_d] (3.18)
    neurons: 30         # §3.5.1: l_Ξ = 30
    centres: [2.0, 3.0, 1.0, 1.5]   # §3.5.1: μ_Ξj = (1/l_Ξ)(2j − l_Ξ)[2, 3, 1, 1.5]
    width: 2.0          # §3.5.1: σ_Ξj = 2
    inputs: [x1, x2, y_d, y_d1]     # X^Ξ = [x1, x2, y_d, y_d'] (3.18)
  psi:                  # Φ_Ψ on X^Ψ = X (3.19)
    neurons: 20         # §3.5.1: l_Ψ = 20
    centres: [2.0, 3.0] # §3.5.1: μ_Ψj = (1/l_Ψ)(2j − l_Ψ)[2, 3]
    width: 2.0          # §3.5.1: σ_Ψj = 2
    inputs: [x1, x2]
