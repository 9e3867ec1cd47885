# @package _global_
# Adaptive NN baseline of §3.5.2 with the controller (3.25) (no iteration axis: each iteration
# starts from the previous iteration's final estimates, spec decision):
#   Ŵ_Ξ' = Γ[Φ_Ξ s − σ1 Ŵ_Ξ],  Ŵ_Ψ' = Γ[s μ Φ_Ψ − σ2 Ŵ_Ψ],  β̂' = −γ β̂ + q3 |s|(1 + |μ|),  all 0 at t = 0.
law:
  name: adaptive_ch3
  module: ailc_cli.components.laws.sigma_modification  # Ŵ' = Γ(drive − σ Ŵ) per weight, form σ-modification
Gamma: 2.0              # Γ_WΞ = Γ_WΨ = diag{2} (§3.5.2)
sigma_1: 0.5            # σ1 = σ2 = 0.5
sigma_2: 0.5
gamma: 0.5              # γ = 0.5
q3: 0.02                # q3 = 0.02
sign: derived           # book misprint: the print reads Ŵ' = −Γ[Φ s + σ Ŵ]; the Lyapunov argument
                        # for (3.25) needs Ŵ' = Γ[Φ s − σ Ŵ] (derived); `printed` keeps the print
