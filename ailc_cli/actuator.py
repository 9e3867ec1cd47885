"""Actuator nonlinearities between the controller output v and the plant input u."""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit


class DeadZone(NamedTuple):
    """Dead zone (2.3): slope m(t) = m0 + m_amp sin(m_omega t), break points b_l ≤ 0 ≤ b_r."""

    m0: float
    m_amp: float
    m_omega: float
    b_r: float
    b_l: float


@njit(cache=True)
def dead_zone(v: float, t: float, a: DeadZone) -> float:
    """u = D(v)  (2.3)."""
    m = a.m0 + a.m_amp * math.sin(a.m_omega * t)
    if v >= a.b_r:
        return m * (v - a.b_r)
    if v <= a.b_l:
        return m * (v - a.b_l)
    return 0.0
