"""Chien's adaptive learning law (1.20) of §1.2.2, of the form (1.8)
(:mod:`ailc_cli.components.law`): (1−γ) θ̂_k' = −γ θ̂_k + γ θ̂_{k−1}(t) + q ξ(x) e_k,
θ̂_k(0) = θ̂_{k−1}(T), for 0 ≤ γ < 1 (an ODE state); at γ = 1 the left side vanishes and (1.20)
is the algebraic θ̂_k = θ̂_{k−1}(t) + q ξ e_k, solved as such. γ = 0 is (1.8), γ = 1 is (1.11).
"""

from __future__ import annotations

from typing import NamedTuple

from numba import njit

from ailc_cli.components.law import FORM_1_8, mixed_rate

FORM = FORM_1_8


class Chien(NamedTuple):
    gamma: float  # γ of (1.20), the experiment's top-level key (the book's symbol)


def make(cfg) -> Chien:
    return Chien(float(cfg.gamma))


@njit(cache=True)
def estimate(x, prev, q, xi, e, L):
    """(θ̂_k(t), θ̂_k'(t)) from the ODE state x and θ̂_{k−1}(t) = ``prev``."""
    drive = q * xi * e
    if L.gamma >= 1.0:  # (1.20) at γ = 1: 0 = −θ̂_k + θ̂_{k−1} + q ξ e_k
        return prev + drive, 0.0
    return x, mixed_rate(x, prev, L.gamma, drive)  # (1.20): (1−γ) θ̂' = −γ θ̂ + γ θ̂_{k−1} + q ξ e
