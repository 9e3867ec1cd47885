"""Plant (2.56) of §2.5, of the form (3.59) (:mod:`ailc_cli.components.plant`): one delay
τ(t) for x1 and x2, no random factor.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.plant import FORM_3_59
from ailc_cli.ranges import unit_sign

FORM = FORM_3_59


class Chapter2Plant(NamedTuple):
    """Coefficients of plant (2.56): g(t) = g0 + g_amp sin t, d(t) = d_amp sin t,
    τ(t) = tau_amp (1 + sin t), θ(t) = |cos t|; ``g_sign`` flips the control direction."""

    g0: float
    g_amp: float
    d_amp: float
    tau_amp: float
    g_sign: float


@njit(cache=True)
def tau(t: float, P: Chapter2Plant) -> float:
    """τ(t) = 0.5 (1 + sin t)  (§2.5)."""
    return P.tau_amp * (1.0 + math.sin(t))


@njit(cache=True)
def taus(t: float, P: Chapter2Plant) -> tuple[float, float]:
    """(τ, τ): plant (2.56) delays x1 and x2 by the same τ(t)."""
    both = tau(t, P)
    return both, both


@njit(cache=True)
def clock(t: float, P: Chapter2Plant) -> tuple[float, float, float]:
    """The functions of t alone in (2.56): θ = |cos t|, g(t) = g0 + g_amp sin t (times
    ``g_sign``), d(t) = d_amp sin t."""
    return (math.fabs(math.cos(t)), P.g_sign * (P.g0 + P.g_amp * math.sin(t)),
            P.d_amp * math.sin(t))  # fmt: skip


@njit(cache=True)
def accel(
    c: np.ndarray, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, rand: float,
    P: Chapter2Plant,
) -> float:  # fmt: skip
    """ẋ2 = f(X, X_τ, θ) + g(t) u + d(t)  (2.56),
    f = −(x1 + x2) θ + exp(−θ (x1τ² + x2τ²)); ``c`` holds :func:`clock`'s θ, g, d at the stage
    time; d has no random factor (``rand`` unused)."""
    theta, g, d = c[0], c[1], c[2]
    f = -(x1 + x2) * theta + math.exp(-theta * (x1_tau * x1_tau + x2_tau * x2_tau))
    return f + g * u + d


def make(node, g_sign: float = 1.0) -> Chapter2Plant:
    """A :class:`Chapter2Plant` from conf/plant/chapter2.yaml; its own ``g_sign`` times the
    experiment's (chapters 3 and 4 have one at the top level)."""
    return Chapter2Plant(float(node.g0), float(node.g_amp), float(node.d_amp),
                         float(node.tau_amp), float(node.g_sign) * g_sign)  # fmt: skip


# The delay τ(t) ≥ 0 for all t (ailc_cli.components.plant.check_delays): its keys, τ(t) as
# computed above, and its coefficients (offset, a, b, ω) of offset + a sin ωt + b cos ωt.
DELAYS = [(["plant.tau_amp"], "τ(t) = tau_amp (1 + sin t)", lambda a: (a, a, 0.0, 1.0))]

# The ranges of this plant's keys (``plant.<key>``).
RULES = {"g_sign": unit_sign}
