"""The backlash-like hysteresis (4.3) of §4.2.2, of the form u = A(v, t, z)
(:mod:`ailc_cli.components.actuator`), with discrete memory: ``z = [u_n, v_n, started]``, that
of the last grid point (u_k(0) = ``u0``); conf/actuator/backlash.yaml."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import DictConfig, OmegaConf

from ailc_cli.components.actuator import FORM_BLACK_BOX
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import is_number, non_negative, positive

FORM = FORM_BLACK_BOX


class Backlash(NamedTuple):
    """Backlash-like hysteresis (4.3): du/dt = α |dv/dt| (c v − u) + B1 dv/dt, c > B1;
    ``u0`` = u_k(0) (0 in Fig. 4.1)."""

    alpha: float
    c: float
    B1: float
    u0: float


@njit(cache=True)
def advance(u_n: float, v_n: float, v: float, a: Backlash) -> float:
    """u after v moves linearly (monotonically) from ``v_n`` to ``v``, from u = ``u_n``.

    (4.3) is rate independent: du/dv = α sgn(Δv)(c v − u) + B1. With w = u − c v it reads
    dw/dv = −α σ w + (B1 − c), σ = sgn(Δv), Δv = v − v_n, whose exact solution is
    w = w_n e^{−x} + (B1 − c) Δv φ1(x), x = α |Δv|, φ1(x) = (1 − e^{−x})/x (φ1(0) = 1).
    That is (4.4)-(4.5) on one monotone piece; it needs the increment of v, not dv/dt.
    """
    dv = v - v_n
    x = a.alpha * math.fabs(dv)
    w_n = u_n - a.c * v_n
    if x < 1e-12:
        phi1 = 1.0 - 0.5 * x
    else:
        phi1 = -math.expm1(-x) / x
    return a.c * v + w_n * math.exp(-x) + (a.B1 - a.c) * dv * phi1


def make(node) -> Backlash:
    """A :class:`Backlash` from conf/actuator/backlash.yaml."""
    return Backlash(float(node.alpha), float(node.c), float(node.B1), float(node.u0))


@njit(cache=True)
def actuate(v: float, t: float, z: np.ndarray, a: Backlash) -> float:
    """u from v by the hysteresis (4.3), advanced from the memory ``z = [u_n, v_n, started]``
    of the last grid point (u = u0 at the very first grid point)."""
    if z[2] == 0.0:  # t = 0: u_k(0) = u0 whatever v_k(0) is (Fig. 4.1: u_k(0) = 0)
        return z[0]
    return advance(z[0], z[1], v, a)


@njit(cache=True)
def update(z: np.ndarray, u: float, v: float, a: Backlash) -> None:
    """Roll the hysteresis memory to the grid point just computed."""
    z[0] = u
    z[1] = v
    z[2] = 1.0


def initial(a: Backlash) -> np.ndarray:
    """z at the start of an iteration: [u_k(0) = u0, v placeholder, not started]."""
    return np.array([a.u0, 0.0, 0.0])


def check(cfg: DictConfig, defaults: DictConfig) -> None:
    """(4.3) needs c > B1 (§4.2.2); the key named is the one that differs from its default."""
    c, b1 = cfg.actuator.get("c"), cfg.actuator.get("B1")
    if is_number(c) and is_number(b1) and not c > b1:
        key = "B1" if b1 != OmegaConf.select(defaults, "actuator.B1") else "c"
        raise ConfigError(f"actuator.{key}: expected c > B1 for backlash-like hysteresis "
                          f"(§4.2.2), got c = {c:g}, B1 = {b1:g}")  # fmt: skip


# The ranges of its keys (``actuator.<key>``).
RULES = {"alpha": non_negative, "c": positive}
