"""The difference law of the book, of the form (3.26) (:mod:`ailc_cli.components.law`):

    Ŵ_k(t) = Ŵ_{k−1}(t) + q · drive(t) · φ(t),   Ŵ_0 ≡ 0

— (2.24) for chapter 2's β̂ (φ = Φ, drive s), (3.26)/(3.27) for chapter 3's Ŵ_Ξ, Ŵ_Ψ (drive
s and s μ), (4.31) for chapter 4's Ŵ, (5.99) for §5.4's Ŵ_h (drive e_a, φ = ξ_h).
"""

from __future__ import annotations

from numba import njit

from ailc_cli.components.law import FORM_3_26, NoParams, difference_weights

FORM = FORM_3_26


def make(node) -> NoParams:  # no parameters of its own: the gains are the controller's keys
    return NoParams()


@njit(cache=True)
def weights(prev_S, dt, t, col, q, drive, phi, sig, L) -> float:
    """Writes Ŵ_k(t) into ``sig[col + j]``; returns Ŵ_k(t)ᵀφ (``L`` unused)."""
    return difference_weights(prev_S, dt, t, col, q, drive, phi, sig)
