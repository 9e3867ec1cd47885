"""The input saturation (5.3) of chapter 5 and its smooth model (5.4), of the form (5.3)
(:mod:`ailc_cli.components.actuator`): chapter 5's controller compensates it with its bound
u_M (the top-level key ``u_M``); conf/actuator/saturation.yaml."""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from ailc_cli.components.actuator import FORM_5_3

FORM = FORM_5_3


class NoParams(NamedTuple):
    """The saturation's bound is the experiment's ``u_M``: no parameters of its own."""


def make(node) -> NoParams:
    return NoParams()


@njit(cache=True)
def saturate(v: float, u_M: float) -> float:
    """u = v for |v| < u_M, u_M sgn(v) otherwise  (5.3)."""
    if math.fabs(v) < u_M:
        return v
    return u_M if v > 0.0 else -u_M


@njit(cache=True)
def smooth(v: float, u_M: float) -> float:
    """β(v) = u_M tanh(v/u_M), the smooth part of the saturation  (5.4)."""
    return u_M * math.tanh(v / u_M)


@njit(cache=True)
def residual(v: float, u_M: float) -> float:
    """d1(v) = u − β(v)  (5.4); |d1| ≤ u_M (1 − tanh 1) = D2  (5.5)."""
    return saturate(v, u_M) - smooth(v, u_M)


def residual_bound(u_M: float) -> float:
    """D2 = u_M (1 − tanh 1)  (5.5)."""
    return u_M * (1.0 - math.tanh(1.0))
