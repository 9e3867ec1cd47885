"""The dead zone (2.3) of chapter 2, of the form (2.3) (:mod:`ailc_cli.components.actuator`):
memoryless, u = D(v); conf/actuator/dead_zone.yaml."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import DictConfig

from ailc_cli.components.actuator import FORM_2_3, no_memory, no_memory_initial
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import non_negative, positive

FORM = FORM_2_3
update = no_memory  # memoryless
initial = no_memory_initial


class DeadZone(NamedTuple):
    """Dead zone (2.3): slope m(t) = m0 + m_amp sin(m_omega t), break points b_l ≤ 0 ≤ b_r."""

    m0: float
    m_amp: float
    m_omega: float
    b_r: float
    b_l: float


@njit(cache=True)
def clock(t: float, a: DeadZone) -> tuple[float]:
    """The slope m(t) = m0 + m_amp sin(m_omega t)  (2.3): the function of t alone that
    ``actuate`` takes."""
    return (a.m0 + a.m_amp * math.sin(a.m_omega * t),)


@njit(cache=True)
def dead_zone(v: float, t: float, a: DeadZone) -> float:
    """u = D(v)  (2.3) at time t."""
    return breaks(v, clock(t, a)[0], a)


@njit(cache=True)
def breaks(v: float, m: float, a: DeadZone) -> float:
    """u = D(v)  (2.3) of slope m: m (v − b_r) right of b_r, m (v − b_l) left of b_l, else 0."""
    if v >= a.b_r:
        return m * (v - a.b_r)
    if v <= a.b_l:
        return m * (v - a.b_l)
    return 0.0


def make(node) -> DeadZone:
    """A :class:`DeadZone` from conf/actuator/dead_zone.yaml."""
    return DeadZone(float(node.m0), float(node.m_amp), float(node.m_omega), float(node.b_r),
                    float(node.b_l))  # fmt: skip


@njit(cache=True)
def actuate(v: float, c: np.ndarray, z: np.ndarray, a: DeadZone) -> float:
    """u = D(v)  (2.3): memoryless; ``c`` holds :func:`clock`'s m(t) at the stage time."""
    return breaks(v, c[0], a)


# The ranges of its keys (``actuator.<key>``).
RULES = {"m0": positive, "b_r": non_negative}


def check(cfg: DictConfig, defaults: DictConfig) -> None:
    """The left break point: b_l ≤ 0 (2.3)."""
    b_l = cfg.actuator.get("b_l")
    if b_l is not None and b_l > 0:
        raise ConfigError(f"actuator.b_l: expected a number ≤ 0 (2.3), got {b_l!r}")
