"""Plants (3.59) of §3.5 and (4.59) of §4.5, of the form (3.59) (:mod:`ailc_cli.components.plant`):
they share f, h and d and differ in their numbers (conf/plant/chapter3.yaml, chapter4.yaml).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.plant import FORM_3_59

FORM = FORM_3_59


class NNPlant(NamedTuple):
    """Coefficients of plants (3.59) and (4.59), which share f, h and d:
    f = −x1 x2 sin(x1 x2);  g = g_sign (g0 + g_amp |cos(g_omega t)|² sin²(x1 x2));
    h = h_amp sin t e^{−|cos(h_omega t)|} [x1(t−τ1) sin x1(t−τ1) + x2(t−τ2) sin x2(t−τ2)];
    d = d_amp · rand · sin t;  τ_i(t) = tau_i_c + tau_i_sin sin(tau_i_omega t)
    + tau_i_cos cos(tau_i_omega t). ``g_sign`` flips the (unknown) control direction."""

    g0: float
    g_amp: float
    g_omega: float
    h_amp: float
    h_omega: float
    d_amp: float
    tau1_c: float
    tau1_sin: float
    tau1_cos: float
    tau1_omega: float
    tau2_c: float
    tau2_sin: float
    tau2_cos: float
    tau2_omega: float
    g_sign: float


def make(cfg, g_sign: float = 1.0) -> NNPlant:
    """An :class:`NNPlant` from a ``plant`` config group (conf/plant/chapter3.yaml, ...4.yaml)."""
    t1, t2 = cfg.tau1, cfg.tau2
    return NNPlant(
        float(cfg.g0), float(cfg.g_amp), float(cfg.g_omega), float(cfg.h_amp),
        float(cfg.h_omega), float(cfg.d_amp),
        float(t1.c), float(t1.sin), float(t1.cos), float(t1.omega),
        float(t2.c), float(t2.sin), float(t2.cos), float(t2.omega), float(g_sign),
    )  # fmt: skip


@njit(cache=True)
def taus(t: float, P: NNPlant) -> tuple[float, float]:
    """(τ1(t), τ2(t)): (3.59) τ1 = 0.5(1 + sin t), τ2 = 1 − 0.5 cos t;
    (4.59) τ1 = 0.5(1 + sin 0.3t), τ2 = 0.8(1 + sin 0.5t)."""
    tau1 = (
        P.tau1_c + P.tau1_sin * math.sin(P.tau1_omega * t) + P.tau1_cos * math.cos(P.tau1_omega * t)
    )
    tau2 = (
        P.tau2_c + P.tau2_sin * math.sin(P.tau2_omega * t) + P.tau2_cos * math.cos(P.tau2_omega * t)
    )
    return tau1, tau2


@njit(cache=True)
def clock(t: float, P: NNPlant) -> tuple[float, float, float]:
    """The functions of t alone in (3.59), (4.59): cos(g_omega t) of g(X, t), the factor
    h_amp sin t e^{−|cos(h_omega t)|} of h(X_τ, t), and sin t of d(t)."""
    return (math.cos(P.g_omega * t), P.h_amp * math.sin(t) * math.exp(-math.fabs(math.cos(
        P.h_omega * t))), math.sin(t))  # fmt: skip


@njit(cache=True)
def accel(
    c: np.ndarray, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, rand: float,
    P: NNPlant,
) -> float:  # fmt: skip
    """ẋ2 = f(X) + h(X_τ, t) + g(X, t) u + d(t)  (3.59), (4.59); ``c`` holds :func:`clock`'s
    values at the stage time; ``rand`` is the random factor of d(t) = 0.5 · rand · sin t."""
    p = x1 * x2
    f = -p * math.sin(p)
    sp = math.sin(p)
    cg = c[0]
    g = P.g_sign * (P.g0 + P.g_amp * cg * cg * sp * sp)
    h = c[1] * (x1_tau * math.sin(x1_tau) + x2_tau * math.sin(x2_tau))
    d = P.d_amp * rand * c[2]
    return f + h + g * u + d


def _delay(i: int) -> tuple[list[str], str, object]:
    keys = [f"plant.tau{i}.{k}" for k in ("c", "sin", "cos", "omega")]
    return keys, f"τ{i}(t) = c + sin·sin(ωt) + cos·cos(ωt)", lambda c, s, k, w: (c, s, k, w)


# The delays τ1, τ2 ≥ 0 for all t (ailc_cli.components.plant.check_delays), as chapter2.DELAYS.
DELAYS = [_delay(1), _delay(2)]
