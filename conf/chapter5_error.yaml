# Chapter 5, §5.4: error-observer AILC of time-delay systems (known delays, no saturation, §5.4.3).
# Every key at this level can be overridden on the command line: `ailc run chapter5_error q2=0.5`.
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
  - _self_
  - plant: chapter5
  - actuator: none
  - observer: error      # (5.87), its gain K_o: conf/observer/error.yaml
  - law: aillc_ch5_error
  - variant: book        # book (as printed + decisions) or corrected: conf/chapter5_error/variant/
  - exp: "1"             # the book's experiment number: conf/chapter5_error/exp/N.yaml
  - hydra: ailc

hydra:
  searchpath:
    - file://${oc.env:AILC_CONF_DIR}/chapter5_error   # the `exp` and `variant` groups of this chapter

scheme: chapter5_error
iterations: 5           # §5.4.3 exp 1: "runs on [0, 4π] for five iterations"
T: 12.566               # §5.4.3 exp 1: t ∈ [0, 4π]; 4π rounded down to 12.566 so that dt = 1e-3 divides T
rtol: 1.0e-6            # not given in the book: trbdf2's relative local error tolerance (docs/convergence.md: no boundary layer in §5.4; chapters 2-4 and 6 need 1e-9)
atol: 1.0e-9            # not given in the book: trbdf2's absolute local error tolerance
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # not given in the book: §5.3's intervals shifted by X_d(0) (spec decision), set per exp
rand: uniform           # random factor of d(t) = 0.5 · rand · sin t: uniform on [0, 1] per step (spec decision)

# Filtered error (5.90), filters L(s), control (5.94)-(5.97), §5.4.3 exp 1
K_c: [1.0, 2.0]         # K_c = [1, 2]: A_c = A − B K_cᵀ, characteristic polynomial s² + 2s + 1
lam: 3.0                # λ = 3 of H(s) = 1/(s + λ)², (5.90) and L(s) = α0/(s + λ)
K_a: 2.0                # K_a = 2 (5.90)
alpha0: 2.0             # α0 = 2 (5.90)
tau_f: 0.01             # not given in the book: 1/L(s) = (s + λ)/α0 is improper; realised as (s + λ)/(α0(τ_f s + 1)) (spec decision)
Delta_q: 1.0            # not given in the book: Δ_k = q/k^p of (5.97), Property 5.1; q = 1, p = 3 (as chapter 6, spec decision)
Delta_p: 3.0
w0: ea0                 # ea0: w(0) = −α0 e1(0), so e_a(0) = 0 as (5.90) prints; zero: w(0) = 0 (e_a(0) = α0 e1(0))

# RBF networks (3.3), centres c_j = (2j − l)/l · centres, width σ (§5.4.3)
nn:
  phi_f:                # φ_f(X̂) of (5.84), on X̂ = ẑ + X_d
    neurons: 30         # l_f = 30
    centres: [2.0, 3.0] # μ_f,j = (2j − l_f)/l_f [2, 3]
    width: 2.0          # σ_f,j = 2
    inputs: [xh1, xh2]
  phi_h:                # φ_h(y_τ) of (5.85), on [y(t − τ1), y(t − τ2)]
    neurons: 20         # l_h = 20
    centres: [2.0, 2.0] # μ_h,j = (2j − l_h)/l_h [2, 2]
    width: 2.0          # σ_h,j = 2
    inputs: [y_tau1, y_tau2]
