"""Plant (5.81) of §5.3.4, of the form (5.81) (:mod:`ailc_cli.components.plant`): only the
output y = x1 is delayed.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.plant import FORM_5_81

FORM = FORM_5_81


class Chapter5Plant(NamedTuple):
    """Coefficients of plant (5.81): h = h_amp sin t e^{−|cos 0.5t|}(y_τ1 sin y_τ1 + y_τ2 sin y_τ2),
    τ_i(t) = tau_i_amp (1 + sin(tau_i_omega t)) and d = d_amp · rand · sin t (as chapter 4)."""

    h_amp: float
    d_amp: float
    tau1_amp: float
    tau1_omega: float
    tau2_amp: float
    tau2_omega: float


@njit(cache=True)
def tau1(t: float, P: Chapter5Plant) -> float:
    """τ1(t) = 0.5 (1 + sin 0.3t)  (§4.4, used by §5.3.4)."""
    return P.tau1_amp * (1.0 + math.sin(P.tau1_omega * t))


@njit(cache=True)
def tau2(t: float, P: Chapter5Plant) -> float:
    """τ2(t) = 0.8 (1 + sin 0.5t)  (§4.4, used by §5.3.4)."""
    return P.tau2_amp * (1.0 + math.sin(P.tau2_omega * t))


@njit(cache=True)
def taus(t: float, P: Chapter5Plant) -> tuple[float, float]:
    """(τ1(t), τ2(t)) of plant (5.81)."""
    return tau1(t, P), tau2(t, P)


def make(node, g_sign: float = 1.0) -> Chapter5Plant:
    """A :class:`Chapter5Plant` from conf/plant/chapter5.yaml (u enters with gain 1: no
    ``g_sign``)."""
    keys = ("h_amp", "d_amp", "tau1_amp", "tau1_omega", "tau2_amp", "tau2_omega")
    return Chapter5Plant(*(float(node[k]) for k in keys))


@njit(cache=True)
def f(x1: float, x2: float) -> float:
    """f(X) = −x1 x2 sin(x1 x2)  (5.81)."""
    return -x1 * x2 * math.sin(x1 * x2)


@njit(cache=True)
def clock(t: float, P: Chapter5Plant) -> tuple[float, float]:
    """The functions of t alone in (5.81): the factor 0.5 sin t e^{−|cos 0.5t|} of h(y_τ, t),
    and sin t of d(t)."""
    return P.h_amp * math.sin(t) * math.exp(-math.fabs(math.cos(0.5 * t))), math.sin(t)


@njit(cache=True)
def accel(
    c: np.ndarray,
    x1: float,
    x2: float,
    y_tau1: float,
    y_tau2: float,
    u: float,
    rand: float,
    P: Chapter5Plant,
) -> float:
    """ẋ2 = f(X) + h(y_τ, t) + u + d(t)  (5.81), d = 0.5 · rand · sin t; ``c`` holds
    :func:`clock`'s values at the stage time, ``u`` is the saturated input (5.3) and ``rand``
    the random factor held over the step."""
    d = P.d_amp * rand * c[1]
    return f(x1, x2) + c[0] * (y_tau1 * math.sin(y_tau1) + y_tau2 * math.sin(y_tau2)) + u + d


# The delays τ1, τ2 ≥ 0 for all t (ailc_cli.components.plant.check_delays), as chapter2.DELAYS.
DELAYS = [([f"plant.tau{i}_amp", f"plant.tau{i}_omega"], f"τ{i}(t) = amp (1 + sin ωt)",
           lambda a, w: (a, a, 0.0, w)) for i in (1, 2)]  # fmt: skip
