# Chapter 5, §5.3: state-observer AILC of time-delay systems with input saturation (§5.3.4).
# Every key at this level can be overridden on the command line: `ailc run chapter5 q1=1 u_M=2`.
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
  - _self_
  - plant: chapter5
  - actuator: saturation
  - observer: state      # (5.12) and the LMI (5.11): conf/observer/state.yaml
  - law: aillc_ch5
  - variant: book        # book (as printed + decisions) or corrected: conf/chapter5/variant/
  - exp: "1"             # the book's experiment number: conf/chapter5/exp/N.yaml
  - hydra: ailc

hydra:
  searchpath:
    - file://${oc.env:AILC_CONF_DIR}/chapter5   # the `exp` and `variant` groups of this chapter

scheme: chapter5
iterations: 10          # book misprint: §5.3.4 exp 1 says "five times" but shows k = 10; ten iterations
T: 12.566               # §5.3.4 exp 1: t ∈ [0, 4π]; 4π rounded down to 12.566 so that dt = 1e-3 divides T
rtol: 1.0e-6            # not given in the book: trbdf2's relative local error tolerance (docs/convergence.md: η ≥ 1e-4 here, a layer 100x wider than chapter 2's floor, which needs 1e-9)
atol: 1.0e-9            # not given in the book: trbdf2's absolute local error tolerance
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # §5.3.4 exp 1: x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [0.5, 1.5]
rand: uniform           # random factor of d(t) = 0.5 · rand · sin t: uniform on [0, 1] per step (spec decision)

# Controller (5.35) and boundary layer (2.6)-(2.8), §5.3.4 exp 1
lam: 2.0                # λ (Hurwitz polynomial s + λ, n = 2)
K: 2.0                  # K of η(t) = ε e^{−Kt} (2.7)
epsilon_1: 1.0          # ε1
epsilon_2: 1.0          # ε2
epsilon: null           # null: ε = λ ε1 + ε2 (= 3 in §5.3.4), as (2.7) defines it
eta_min: 1.0e-4         # not given in the book: η(t) = max(ε e^{−Kt}, η_min) (spec decision); 0 = the print,
                        # whose shrinking layer makes the 1/s term of (5.35) blow the integration up
b: 5.0                  # not given in the book: b > 1 of (5.33) (as chapter 2)
u_M: 1.3                # §5.3.4 exp 1: saturation bound u_M = 1.3 (5.3)

delta: 0.01             # not given in the book: δ of Cᵀ(CCᵀ + δI)^{−1} in (5.27), (5.36) (spec decision)

# Learning laws (5.36)-(5.37)
alpha_q: 0.03           # §5.3.4: α1 = Δ_k = 0.03/k² (q = 0.03 of Δ_k = q/k^p)
alpha_p: 2.0            # p = 2
driver: book            # set by the variant: book = z1 Cᵀ(CCᵀ+δI)^{−1}PB (5.36); exact = P21 z1 + P22 ẑ2
tau_f: 0.002            # not given in the book: τ of ẑ2 = [s/(τs+1) + k1] z1 in the exact driver (2 ms, spec)

# RBF networks (3.3), centres c_j = (2j − l)/l · centres, width σ
nn:
  phi:                  # φ(X̂) of (5.20)/(5.23), on the observer state
    neurons: 30         # §5.3.4: l = 30
    centres: [2.0, 3.0] # book misprint: the printed [2, 3, 2, 3, 3] has 5 entries (chapter 4's); X̂ has 2 (spec decision)
    width: 1.5          # §5.3.4: σ_j = 1.5
    inputs: [xh1, xh2]
  xi:                   # φ_Ξ(y) of (5.34); φ2 = [φ_Ξ(y), 1]
    neurons: 15         # §5.3.4: l_Ξ = 15
    centres: [2.0]      # not given in the book (the print is garbled): c_j = (2j − 15)/15 · 2 on y (spec decision)
    width: 1.0          # §5.3.4: σ_Ξj = 1
    inputs: [y]
