# @package _global_
# σ-modification adaptive baseline of §2.5.2 (no iteration axis: each iteration starts from
# the previous iteration's final estimate, spec decision).
law:
  name: adaptive_ch2
  module: ailc_cli.components.laws.sigma_modification  # Ŵ' = Γ(drive − σ Ŵ) per weight, form σ-modification
Gamma: 0.01             # Γ = diag{0.01} (§2.5.2)
sigma: 0.5              # σ = 0.5 (§2.5.2)
sign: derived           # book misprint: the print reads β̂' = −Γ[Φ s + σ β̂]; the Lyapunov argument
                        # for v = −β̂ᵀΦ − K1 s needs β̂' = Γ[Φ s − σ β̂] (derived); `printed` keeps the print
