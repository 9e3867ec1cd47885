"""A saturated difference law for chapter 3's NN weights, not in the book (the contract:
``ailc_cli.components.law``). Each weight learns as in (3.26)/(3.27) and is then clipped to [−w̄, w̄]:

    Ŵ_k(t) = sat_w̄(Ŵ_{k−1}(t) + q · drive(t) · φ(t)),   Ŵ_0 = 0,

with q = q1 and drive s_k for Ŵ_Ξ, q = q2 and drive s_k μ_k for Ŵ_Ψ. The clip keeps every
learned weight bounded whatever the iteration count: a projection often added to AILC laws
when the bound of the ideal weights is known.
"""

from __future__ import annotations

from typing import NamedTuple

from numba import njit

from ailc_cli.components.law import FORM_3_26
from ailc_cli.engine.loop import at_time

FORM = FORM_3_26  # a law of Ŵ_k(t) from Ŵ_{k−1}(t), the drive and φ


class Saturated(NamedTuple):
    w_max: float


def make(node) -> Saturated:  # from the law's node (law.w_max)
    return Saturated(float(node.w_max))


@njit(cache=True)
def weights(prev_S, dt, t, col, q, drive, phi, sig, L: Saturated) -> float:
    """Writes Ŵ_k(t) into ``sig[col + j]``; returns Ŵ_k(t)ᵀφ."""
    out = 0.0
    for j in range(phi.shape[0]):
        w = at_time(prev_S, dt, t, col + j) + q * drive * phi[j]
        w = min(max(w, -L.w_max), L.w_max)
        sig[col + j] = w
        out += w * phi[j]
    return out
