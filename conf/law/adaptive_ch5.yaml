# @package _global_
# σ-modification adaptive NN baseline of §5.3.4.2 (exp 3), same controller (5.35):
#   Ŵ' = Γ_W(2 q1 ξ φ(X̂) − δ_W Ŵ),   Ŵ2' = q2 s φ2(y) − γ Ŵ2
# No iteration axis: each iteration starts from the previous iteration's final estimates (spec decision).
law:
  name: adaptive_ch5
  module: ailc_cli.components.laws.sigma_modification  # Ŵ' = Γ(drive − σ Ŵ) per weight, form σ-modification
q1: 0.5                 # "other design parameters keep the same as Experiment 1": q1 = 0.5
q2: 1.0                 # q2 = 1
Gamma_W: 0.2            # Γ_W = diag{0.2}
delta_W: 0.5            # δ_W = 0.5
gamma: 0.5              # γ = 0.5
gamma1: 0.5             # unused by the baseline (kept so that a variant may set it)
gamma2: 0.5             # unused by the baseline
