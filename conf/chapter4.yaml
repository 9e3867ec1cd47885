# Chapter 4: Nussbaum-gain NN AILC with unknown control direction and backlash-like hysteresis (§4.5).
# Every key at this level can be overridden on the command line: `ailc run chapter4 g_sign=-1 k1=2`.
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
  - _self_
  - plant: chapter4
  - actuator: backlash
  - observer: none
  - law: aillc_ch4
  - exp: "1"             # the book's experiment number: conf/chapter4/exp/N.yaml
  - hydra: ailc

hydra:
  searchpath:
    - file://${oc.env:AILC_CONF_DIR}/chapter4   # the `exp` group of this chapter

scheme: chapter4
iterations: 5           # §4.5.1 exp 1: five iterations
T: 12.566               # §4.5.1: t ∈ [0, 4π]; 4π = 12.56637 rounded down to 12.566 so that dt = 1e-3 divides T
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # §4.5.1 exp 1: x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [0.5, 1.5]
rand: uniform           # random factor of d(t) = 0.5 · rand · sin t: uniform on [0, 1] per step (spec decision)
g_sign: 1.0             # not in the book: sign of the plant's control gain g, unknown to the controller (Assumption 4.1)

# Controller (4.30) and boundary layer (2.6)-(2.8), §4.5.1 exp 1
lam: 2.0                # λ (Hurwitz polynomial s + λ, n = 2)
K: 2.0                  # K of η(t) = ε e^{−Kt} (2.7)
k1: 1.0                 # k1 of α_k = k1 s + Ŵᵀφ + sat(e_s/η) ε̂ (4.30)
epsilon_1: 1.0          # ε1 ≥ |e1(0)|
epsilon_2: 1.0          # ε2 ≥ |e2(0)|
epsilon: null           # null: ε = λ ε1 + ε2 (= 3 in §4.5.1), as (2.7) defines it
eta_min: null           # not given in the book: η(t) = max(ε e^{−Kt}, eta_min); null = 9e-7 under solver=trbdf2 (acts from t = 7.51 s in §4.5), 0 (the book's η) under rk4 (docs/decisions.md)
b: 5.0                  # not given in the book: b > 1 of (4.27)/Lemma 2.2; enters only Theorem 4.1's bound (1+m)η, not the controller
nussbaum: zeta2_cos     # N(ζ) = ζ² cos ζ (spec decision: even and smooth, as Lemma 4.1 needs; listed first in §4.2.3); zeta2_sin | exp_zeta2_cos
zeta0: 0.0              # ζ_1(0) = 0 (the book); 4.712389 (3π/2) avoids the long-run loss of docs/chapter4_long_run.md

# RBF network φ(Z) (4.28): centres c_j = (2j − l)/l · centres, width σ
nn:
  phi:
    neurons: 30         # §4.5.1 exp 1: l = 30
    centres: [2.0, 3.0, 2.0, 3.0, 3.0]   # μ_j = (1/l)(2j − l)[2, 3, 2, 3, 3]
    width: 2.0          # §4.5.1: "η_j = 2" (the width σ_j; η is the boundary layer elsewhere)
    inputs: [x1, x2, y_d, y_d1, y_d2]    # Z = [X, X_d, y_d^(n)] (4.28)
