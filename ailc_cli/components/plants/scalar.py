"""Plant (1.14) of §1.2.2, of the form (1.14) (:mod:`ailc_cli.components.plant`)."""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from ailc_cli.components.plant import FORM_1_14
from ailc_cli.ranges import choice

FORM = FORM_1_14


class Scalar(NamedTuple):
    """Plant (1.14) of §1.2.2: θ(t) = θ0 + θ1 sin(ω_θ t); ``xi``: ξ(x) = x² (0) or x sin x (1)."""

    theta0: float
    theta1: float
    omega_theta: float
    xi: int


XI = {"x2": 0, "x_sin_x": 1}  # the book's two examples of ξ


def make(node, g_sign: float = 1.0) -> Scalar:
    """A :class:`Scalar` from conf/plant/scalar.yaml (no control gain: ``g_sign`` unused)."""
    return Scalar(float(node.theta0), float(node.theta1), float(node.omega_theta), XI[node.xi])


@njit(cache=True)
def theta(t: float, P: Scalar) -> float:
    """θ(t) = θ0 + θ1 sin(ω_θ t): unknown to the controller."""
    return P.theta0 + P.theta1 * math.sin(P.omega_theta * t)


@njit(cache=True)
def xi(x: float, P: Scalar) -> float:
    """ξ(x) = x² or x sin x (§1.2.2): known to the controller."""
    if P.xi == 0:
        return x * x
    return x * math.sin(x)


# The ranges of its keys (``plant.<key>``): ξ is one of the book's two.
RULES = {"xi": choice(*XI)}
