"""Actuator nonlinearities between the controller output v and the plant input u.

**The contract of an actuator.** A controller computes v; the actuator gives the plant its
input u = A(v, t, memory). An actuator is

- *memoryless* (u from v and t alone): the dead zone (2.3) (:func:`dead_zone`), the
  saturation (5.3) (:func:`saturation`, with its smooth model (5.4) :func:`saturation_smooth`
  that chapter 5's controller compensates), or none (u = v);
- or *with discrete memory*: the backlash-like hysteresis (4.3) (:func:`backlash_advance`),
  whose state ``z = [u_n, v_n, started]`` is that of the last grid point.

A loop reads it through three functions: ``actuate(a, v, t, z) -> u`` at every RK4 stage (it
never writes ``z``), ``actuator_update(a, z, u, v)`` once per grid point after the first stage
(the engine's ``update``: the memory rolls to the point just computed), and
``actuator_state(a) -> z`` at the start of each iteration (u_k(0) = ``u0``). Its parameters
come from the ``actuator`` config group (``conf/actuator/*.yaml``, ``name`` choosing the kind)
through :func:`make_actuator`. Which kinds a controller accepts is its ``ACCEPTS["actuator"]``
(any other is refused before a run): chapters 3 and 4 and the classical laws take the
dead zone or the backlash (the classical laws also none), chapter 2 the dead zone its
controller (2.23) compensates, chapter 5 the saturation, §5.4, chapter 6 and the scalar laws
of §1.2.2 none.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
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


class Backlash(NamedTuple):
    """Backlash-like hysteresis (4.3): du/dt = α |dv/dt| (c v − u) + B1 dv/dt, c > B1;
    ``u0`` = u_k(0) (0 in Fig. 4.1)."""

    alpha: float
    c: float
    B1: float
    u0: float


@njit(cache=True)
def backlash_advance(u_n: float, v_n: float, v: float, a: Backlash) -> float:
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


DEAD_ZONE, BACKLASH = 0, 1

ACTUATORS = {"dead_zone": DEAD_ZONE, "backlash": BACKLASH}


class Actuator(NamedTuple):
    """A selectable actuator for closed loops that accept either (chapters 3 and 4):
    ``kind`` is ``DEAD_ZONE`` or ``BACKLASH``; the other component holds unused values."""

    kind: int
    dead_zone: DeadZone
    backlash: Backlash


@njit(cache=True)
def actuate(a: Actuator, v: float, t: float, z) -> float:
    """u from v: the dead zone (2.3), or the hysteresis (4.3) advanced from the actuator state
    ``z = [u_n, v_n, started]`` of the last grid point (u = u0 at the very first grid point)."""
    if a.kind == DEAD_ZONE:
        return dead_zone(v, t, a.dead_zone)
    if z[2] == 0.0:  # t = 0: u_k(0) = u0 whatever v_k(0) is (Fig. 4.1: u_k(0) = 0)
        return z[0]
    return backlash_advance(z[0], z[1], v, a.backlash)


@njit(cache=True)
def actuator_update(a: Actuator, z, u: float, v: float) -> None:
    """Roll the actuator state to the grid point just computed (the engine's ``update``)."""
    if a.kind == BACKLASH:
        z[0] = u
        z[1] = v
        z[2] = 1.0


def actuator_state(a: Actuator) -> np.ndarray:
    """z at the start of an iteration: [u_k(0), v placeholder, not started]."""
    return np.array([a.backlash.u0, 0.0, 0.0])


def make_actuator(cfg) -> Actuator:
    """An :class:`Actuator` from an ``actuator`` config group (``name: dead_zone | backlash``)."""
    kind = ACTUATORS[cfg.name]
    dz, bl = DeadZone(1.0, 0.0, 0.0, 0.0, 0.0), Backlash(0.0, 1.0, 0.0, 0.0)
    if kind == DEAD_ZONE:
        dz = DeadZone(float(cfg.m0), float(cfg.m_amp), float(cfg.m_omega), float(cfg.b_r),
                      float(cfg.b_l))  # fmt: skip
    else:
        bl = Backlash(float(cfg.alpha), float(cfg.c), float(cfg.B1), float(cfg.u0))
    return Actuator(kind, dz, bl)


@njit(cache=True)
def saturation(v: float, u_M: float) -> float:
    """u = v for |v| < u_M, u_M sgn(v) otherwise  (5.3)."""
    if math.fabs(v) < u_M:
        return v
    return u_M if v > 0.0 else -u_M


@njit(cache=True)
def saturation_smooth(v: float, u_M: float) -> float:
    """β(v) = u_M tanh(v/u_M), the smooth part of the saturation  (5.4)."""
    return u_M * math.tanh(v / u_M)


@njit(cache=True)
def saturation_residual(v: float, u_M: float) -> float:
    """d1(v) = u − β(v)  (5.4); |d1| ≤ u_M (1 − tanh 1) = D2  (5.5)."""
    return saturation(v, u_M) - saturation_smooth(v, u_M)


def saturation_residual_bound(u_M: float) -> float:
    """D2 = u_M (1 − tanh 1)  (5.5)."""
    return u_M * (1.0 - math.tanh(1.0))
