# @package _global_
# Nussbaum adaptive NN baseline of §4.5.2 with the controller (4.30) (no iteration axis: each
# iteration starts from the previous iteration's final estimates and ζ, spec decision):
#   Ŵ' = Γ[φ s − σ_W Ŵ], Ŵ(0) = 0;  (1−γ) ε̂' = −γ ε̂ + q2 |s|.
law:
  name: adaptive_ch4
  module: ailc_cli.components.laws.sigma_modification  # Ŵ' = Γ(drive − σ Ŵ) per weight, form σ-modification
  mixed_module: ailc_cli.components.laws.mixed  # ε̂ (the mixed law with no previous iteration): the mixed law, form (3.28)
Gamma: 2.0              # Γ = diag{2} (§4.5.2)
sigma_W: 0.5            # σ_W = 0.5
q2: 0.02                # q2 = 0.02
gamma: 0.5              # not given for exp 4: γ = 0.5 of exp 2 ("other parameters the same as Experiment 2")
sign: derived           # book misprint: the print reads Ŵ' = −Γ[φ s + σ_W Ŵ]; the Lyapunov argument
                        # of (4.33) needs Ŵ' = Γ[φ s − σ_W Ŵ] (derived); `printed` keeps the print
