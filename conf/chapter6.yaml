# Chapter 6: observer-based AILC of a 2-DOF manipulator with output delays (§6.5).
# Every key can be overridden: `ailc run chapter6 variant=corrected q1=1 iterations=20`.
defaults:
  - run: default        # the run keys every experiment shares: conf/run/default.yaml
  - _self_
  - plant: manipulator   # (6.1), §6.5: conf/plant/manipulator.yaml
  - actuator: none       # chapter 6 has no actuator nonlinearity: the torque enters (6.1)
  - observer: manipulator   # (6.8)/(6.29) and the LMI (6.10): conf/observer/manipulator.yaml
  - law: aillc_ch6        # the mixed laws (6.42)-(6.44): conf/law/aillc_ch6.yaml
  - variant: book        # book (as printed + decisions) or corrected: conf/chapter6/variant/
  - exp: "1"             # §6.5: conf/chapter6/exp/1.yaml
  - hydra: ailc

hydra:
  searchpath:
    - file://${oc.env:AILC_CONF_DIR}/chapter6   # the `exp` and `variant` groups of this chapter

scheme: chapter6
iterations: 10          # §6.5: Fig. 6.2 shows k = 10
T: 2.0                  # §6.5: "The system runs on [0, 2] repeatedly"
x0: [0.05, 0.95, 6.383185307179586, -0.1]   # not given in the book: q(0) = q_d(0) + [0.05, −0.05], q̇(0) = q̇_d(0) + [0.1, −0.1] (spec); null: drawn from x0_interval
x0_interval: [[0.0, 0.1], [0.9, 1.0], [6.183185307179586, 6.583185307179586], [-0.2, 0.2]]   # not given in the book: used only with x0=null; |e_s,i(0)| ≤ ε_i (6.27) on it
rand: uniform           # random factor of d = [0.1 rand sin t, 0.1 rand sin t]: uniform on [0, 1] per step, one per joint (spec decision)

# Boundary layer (6.24)-(6.26) and controller (6.36)-(6.40), §6.5
lam: 2.0                # Λ = diag(2, 2)
K: 2.0                  # K of η_i = ε_i e^{−Kt} (6.25)
epsilon_1: 1.0          # ε_11 = ε_12 = 1
epsilon_2: 1.0          # ε_21 = ε_22 = 1
epsilon: null           # null: ε_i = λ_i ε_1i + ε_2i (= 3 in §6.5)
eta_min: null           # not given in the book: η(t) = max(ε e^{−Kt}, eta_min); null = 9e-7 under solver=trbdf2 (from t = 7.51 s: after §6.5's T = 2, so it does not act there), 0 (the book's η) under rk4 (docs/decisions.md)
delta1: 0.01            # not given in the book: δ1 of the regularised inverse (6.38) (spec decision)
inverse: transpose      # spec decision: u = Ĝᵀ(δ1 I + ĜĜᵀ)^{−1}Υ, the form the identity under (6.39) needs; printed = Ĝ(δ1 I + ĜᵀĜ)^{−1}Υ (6.38)
Delta_q: 1.0            # §6.5: Δ_k = 1/k³ of the robust term (6.40) (Δ_k = Delta_q / k^Delta_p)
Delta_p: 3.0
estimates: nn           # nn: the RBF estimates (6.13); true_model: the true f(x̂) and M^{−1}(q) (a wiring check, not the book)

delta: 0.01             # not given in the book: δ of Cᵀ(CCᵀ + δI)^{−1} (6.19), (6.42), (6.43) (spec decision)

# Learning laws (6.42)-(6.44)
q1: 0.5                 # §6.5: q1 = 0.5 (the printed (6.42) has no q1: it multiplies the driver, spec decision)
q2: 1.0                 # §6.5: q2 = 1 (multiplies the driver of (6.43), spec decision)
q3: 0.5                 # §6.5: q3 = 0.5
gamma1: 0.5             # §6.5: γ = 0.5 (variant=corrected sets γ1 = 0.99)
gamma2: 0.5
gamma3: 0.5
alpha_q: 0.03           # not given in the book: α = α1 = 0.03/k² (as §5.3, spec decision)
alpha_p: 2.0
driver: book            # set by the variant: book = ỹᵀCᵀ(CCᵀ+δI)^{−1}PB (6.42); exact = P21 ỹ + P22 ẑ2
tau_f: 0.002            # not given in the book: τ of ẑ2 = [s/(τs+1)]ỹ + K1 ỹ in the exact driver (2 ms, spec)
g_estimate: learned     # set by the variant: learned = (6.43); nominal = Ĝ held at Ŵ_g,0 (q2 = 0, no leakage)

# RBF networks (3.3), centres c_j = (2j − l)/l · centres, width σ; none given in the book
nn:
  f:                    # φ_f(x̂) of (6.11)/(6.13), one basis shared by the n rows of {Ŵ_f}
    neurons: 20         # not given in the book: l_f = 20 per row (spec decision)
    centres: [1.5, 1.5, 7.5, 7.5]   # not given in the book: spans q ∈ [−1.5, 1.5], q̇ ∈ [−7.5, 7.5] (spec decision)
    width: 6.0          # not given in the book: σ = 6 (spec decision)
    inputs: [xh1, xh2, xh3, xh4]
  g:                    # φ̄_g(q) = [φ_g(q), 1] of (6.12), one basis shared by the n² entries
    neurons: 10         # not given in the book: l_g = 10 per entry, plus the bias (spec decision)
    centres: [1.5, 1.5] # not given in the book (spec decision)
    width: 1.5          # not given in the book (spec decision)
    inputs: [y1, y2]
    init_scale: 1.0     # not given in the book ("Ŵ_g,0 ≠ 0"): bias weights = init_scale · M(0)^{−1}, RBF weights 0 (spec decision)
  xi:                   # φ̄_Ξ(Z) = [φ_Ξ(Z), 1], Z = [x̂, x_d, y] (§6.4)
    neurons: 20         # not given in the book: l_Ξ = 20 per row, plus the bias (spec decision)
    centres: [1.5, 1.5, 7.5, 7.5, 1.5, 1.5, 7.5, 7.5, 1.5, 1.5]   # not given in the book: [w_f, w_f, w_g] (spec decision)
    width: 9.0          # not given in the book: σ = 9 (spec decision)
    inputs: [xh1, xh2, xh3, xh4, xd1, xd2, xd3, xd4, y1, y2]
