"""French's adaptive learning law (1.8)+(1.10) of §1.2.2, of the form (1.8)
(:mod:`ailc_cli.components.law`): θ̂_k' = q ξ(x) e_k, θ̂_k(0) = θ̂_{k−1}(T), θ̂_1(0) = 0 —
differential."""

from __future__ import annotations

from numba import njit

from ailc_cli.components.law import FORM_1_8, NoParams

FORM = FORM_1_8


def make(cfg) -> NoParams:  # no parameters of its own: q is the controller's key
    return NoParams()


@njit(cache=True)
def estimate(x, prev, q, xi, e, L):
    """(θ̂_k(t), θ̂_k'(t)) from the ODE state x = θ̂_k(t): (x, q ξ e)."""
    return x, q * xi * e
