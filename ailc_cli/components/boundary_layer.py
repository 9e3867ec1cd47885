"""The boundary-layer tracking error of chapter 2, reused by every later chapter.

e_s = [Λᵀ 1] e;  s = e_s − η sat(e_s/η) (2.6);  η(t) = ε e^{−Kt} (2.7);  sat (2.8).
"""

from __future__ import annotations

import math

from numba import njit

from ailc_cli.engine.loop import RK4


@njit(cache=True)
def sgn(x: float) -> float:
    """The sign function of (2.8): 1, 0 or −1."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True)
def sat(x: float) -> float:
    """sat(x) = sgn(x) min(|x|, 1)  (2.8)."""
    return sgn(x) * min(math.fabs(x), 1.0)


@njit(cache=True)
def eta(epsilon: float, K: float, t: float, eta_min: float = 0.0) -> float:
    """η(t) = ε e^{−Kt}  (2.7), optionally floored at ``eta_min`` (a decision of chapter 5)."""
    return max(epsilon * math.exp(-K * t), eta_min)


# The floor of η(t) under TR-BDF2 (docs/decisions.md): the thinnest layer it resolved in every
# iteration of chapter 2 exp 1 at rtol 1e-9 and 1e-10 (3e-7 did not); it acts from t = 5.007 s
# there (η(5) = 9.2e-7), the earliest the book's equations allow.
ETA_MIN = 9e-7


# η(t)'s place in the clock of a loop around the layer (ailc_cli.components.clock): the first
ETA = 0


def layer_clock(t, p, C):  # pragma: no cover - compiled per loop by engine.loop.loop_of
    """The clock of a controller of chapters 2-4 (its ``clock`` for ``loop_of``): η(t) (2.7),
    floored at ``eta_min``, at ``C[ETA]``, then the plant's block and the actuator's at the
    offsets ``AT`` (:func:`ailc_cli.components.clock.blocks`)."""
    g = p.gains
    C[ETA] = eta(g.epsilon, g.K, t, g.eta_min)
    plant_clock(t, p.plant, C, AT.plant)  # noqa: F821
    actuator_clock(t, p.actuator, C, AT.actuator)  # noqa: F821


def eta_floor(cfg) -> float:
    """The floor of η(t) that ``cfg`` asks for: its ``eta_min``, or where that is null the
    solver's default — :data:`ETA_MIN` under TR-BDF2, none (the book's η) under ``rk4``."""
    value = cfg.get("eta_min")
    if value is not None:
        return float(value)
    return 0.0 if cfg.get("solver", RK4) == RK4 else ETA_MIN


@njit(cache=True)
def s_error(e_s: float, eta_t: float) -> float:
    """s = e_s − η sat(e_s/η)  (2.6): exactly zero inside the layer |e_s| ≤ η."""
    if math.fabs(e_s) <= eta_t:
        return 0.0
    return e_s - eta_t * sgn(e_s)


@njit(cache=True)
def tanh2_over_s(s: float, eta_t: float) -> float:
    """tanh²(s/η)/s, continued by its limit 0 at s = 0 (Lemma 2.1), without dividing by zero."""
    x = s / eta_t
    if math.fabs(x) < 1e-6:
        return x / eta_t  # tanh²(x)/(xη) = x/η + O(x³)
    th = math.tanh(x)
    return th * th / s


def m_of_b(b: float) -> float:
    """m = ln(√(b/(b−1)) + √(1/(b−1)))  (Lemma 2.2), the width factor of Theorem 2.1's bound."""
    return math.log(math.sqrt(b / (b - 1.0)) + math.sqrt(1.0 / (b - 1.0)))
