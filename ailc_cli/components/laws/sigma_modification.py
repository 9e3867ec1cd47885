"""The σ-modification adaptive law of the book's time-domain baselines, of the form
σ-modification (:mod:`ailc_cli.components.law`), one weight at a time:

    Ŵ'(t) = Γ [drive(t) − σ Ŵ(t)]       (sign +1: derived),
    Ŵ'(t) = −Γ [drive(t) + σ Ŵ(t)]      (sign −1: as printed)

— §2.5.2's β̂ (drive Φ s), §3.5.2's Ŵ_Ξ and Ŵ_Ψ (Φ_Ξ s, s μ Φ_Ψ), §4.5.2's Ŵ (φ s),
§5.3.4.2's Ŵ (Γ_W, δ_W; 2 q1 ξ φ(X̂)) and Ŵ2 (Γ = 1, σ = γ; q2 s φ2(y)). No iteration axis:
each iteration goes on from the last one's final estimates (spec decision).
"""

from __future__ import annotations

from numba import njit

from ailc_cli.components.law import FORM_SIGMA, NoParams, sigma_modification_rate

FORM = FORM_SIGMA


def make(node) -> NoParams:  # no parameters of its own: the gains are the controller's keys
    return NoParams()


@njit(cache=True)
def rate(w, Gamma, drive, sigma, sign, L) -> float:
    """Ŵ'(t) of one weight from Ŵ(t), Γ, the drive, σ and the print's sign (``L`` unused)."""
    return sigma_modification_rate(w, Gamma, drive, sigma, sign)
