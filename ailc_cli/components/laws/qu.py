"""Qu's adaptive learning law (1.11) of §1.2.2 (and Xu's (1.16), the same with θ̂_0 ≡ 0 stated),
of the form (1.8) (:mod:`ailc_cli.components.law`): θ̂_k(t) = θ̂_{k−1}(t) + q ξ(x) e_k(t),
θ̂_0 ≡ 0 — difference."""

from __future__ import annotations

from numba import njit

from ailc_cli.components.law import FORM_1_8, NoParams, difference

FORM = FORM_1_8


def make(cfg) -> NoParams:  # no parameters of its own: q is the controller's key
    return NoParams()


@njit(cache=True)
def estimate(x, prev, q, xi, e, L):
    """(θ̂_k(t), 0) from θ̂_{k−1}(t) = ``prev``: the value is algebraic, the ODE state unused."""
    return difference(prev, q, e, xi), 0.0
