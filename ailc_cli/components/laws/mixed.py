"""The mixed (differential-difference) law of the book, of the form (3.28)
(:mod:`ailc_cli.components.law`):

    (1−γ) Ŵ_k'(t) = −γ Ŵ_k(t) + γ Ŵ_{k−1}(t) + drive(t),   Ŵ_k(0) = Ŵ_{k−1}(T), Ŵ_0 ≡ 0

— (5.36) for chapter 5's Ŵ (γ1, drive 2 q1 ξ φ(X̂) − γ1 α1 Ŵ) and (5.37) for its Ŵ2 (γ2,
drive q2 b tanh²(s/η) φ2(y)).
"""

from __future__ import annotations

from numba import njit

from ailc_cli.components.law import FORM_3_28, NoParams, mixed_rate

FORM = FORM_3_28


def make(node) -> NoParams:  # no parameters of its own: the gains are the controller's keys
    return NoParams()


@njit(cache=True)
def rate(w, prev, gamma, drive, L) -> float:
    """Ŵ_k'(t) of one weight from Ŵ_k(t), Ŵ_{k−1}(t), γ and the drive (``L`` unused)."""
    return mixed_rate(w, prev, gamma, drive)
