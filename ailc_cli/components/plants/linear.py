"""The linear test plant (not in the book; conf/plant/linear.yaml), of the form (3.59)
(:mod:`ailc_cli.components.plant`), on which the classical laws' contraction rate is exact.
"""

from __future__ import annotations

from typing import NamedTuple

from numba import njit

from ailc_cli.components.plant import FORM_3_59

FORM = FORM_3_59


class Linear(NamedTuple):
    """The linear test plant ẋ1 = x2, ẋ2 = −a1 x2 + g u (not in the book; conf/plant/linear.yaml),
    on which the classical laws' contraction rate is exact."""

    a1: float
    g: float


def make(node, g_sign: float = 1.0) -> Linear:
    """A :class:`Linear` from conf/plant/linear.yaml; g times the experiment's ``g_sign``."""
    return Linear(float(node.a1), float(node.g) * g_sign)


@njit(cache=True)
def taus(t: float, P: Linear) -> tuple[float, float]:
    """No delay: τ1 = τ2 = 0."""
    return 0.0, 0.0


@njit(cache=True)
def accel(
    t: float, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, rand: float,
    P: Linear,
) -> float:  # fmt: skip
    """ẋ2 = −a1 x2 + g u (the linear test plant: no delay, no disturbance)."""
    return -P.a1 * x2 + P.g * u
