"""The book's plants: the right-hand sides of their last state equation."""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit


class Chapter2Plant(NamedTuple):
    """Coefficients of plant (2.56): g(t) = g0 + g_amp sin t, d(t) = d_amp sin t,
    τ(t) = tau_amp (1 + sin t), θ(t) = |cos t|; ``g_sign`` flips the control direction."""

    g0: float
    g_amp: float
    d_amp: float
    tau_amp: float
    g_sign: float


@njit(cache=True)
def chapter2_tau(t: float, P: Chapter2Plant) -> float:
    """τ(t) = 0.5 (1 + sin t)  (§2.5)."""
    return P.tau_amp * (1.0 + math.sin(t))


@njit(cache=True)
def chapter2_accel(
    t: float, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, P: Chapter2Plant
) -> float:
    """ẋ2 = f(X, X_τ, θ) + g(t) u + d(t)  (2.56),
    f = −(x1 + x2) θ + exp(−θ (x1τ² + x2τ²)), θ = |cos t|."""
    theta = math.fabs(math.cos(t))
    f = -(x1 + x2) * theta + math.exp(-theta * (x1_tau * x1_tau + x2_tau * x2_tau))
    g = P.g_sign * (P.g0 + P.g_amp * math.sin(t))
    d = P.d_amp * math.sin(t)
    return f + g * u + d
