"""Actuator nonlinearities between the controller output v and the plant input u.

**The contract of an actuator.** A controller computes v; the actuator gives the plant its
input u = A(v, t, z), ``z`` its memory. An actuator is a NamedTuple of parameters and four
functions:

- ``make(node) -> A``: its parameters, a NamedTuple of numbers, from its YAML node (the
  ``actuator`` group: ``conf/actuator/*.yaml``);
- ``actuate(v, t, z, A) -> u``: ``numba.njit``; called at every RK4 stage; it never writes
  ``z``;
- ``update(z, u, v, A)``: ``numba.njit``; called once per grid point, after the signals of
  that point (the engine's ``update``): the memory rolls to the point just computed; a
  memoryless actuator leaves ``z`` alone (:func:`no_memory`);
- ``initial(A) -> z``: the memory at the start of each iteration, a float64 array.

The book's actuators are *memoryless* — the dead zone (2.3) (:func:`dead_zone`), none (u = v)
— or *with discrete memory*: the backlash-like hysteresis (4.3) (:func:`backlash_advance`),
whose memory ``z = [u_n, v_n, started]`` is that of the last grid point (u_k(0) = ``u0``):
:data:`BOOK_ACTUATORS`. The saturation (5.3) and its smooth model (5.4)
(:func:`saturation`, :func:`saturation_smooth`) are written into chapter 5's controller, which
compensates them, as the dead zone is into chapter 2's (2.23).

Which actuators a controller takes is its ``ACCEPTS["actuator"]`` (any other is refused before
a run). The controllers that treat the actuator as a black box — chapters 3 and 4 and the
classical laws (``ACTUATOR_FORM = FORM_BLACK_BOX``) — close their loops around the one the
config chooses (:func:`black_box_actuator`), compiled in: the book's dead zone or backlash
(the classical laws also none), or a module of one's own. Its YAML names it by import path
(``module: my_actuator``, the module found through ``ailc run ... user=DIR``) and the module
defines ``FORM = "u = A(v, t, z)"`` (:data:`FORM_BLACK_BOX`), ``make``, ``actuate``, ``update``
and ``initial``; the loop is cached under the module's name and a hash of its source file, as
a plant's (:mod:`ailc_cli.components.plant`). Chapter 2 takes the dead zone its controller (2.23)
compensates, chapter 5 the saturation, §5.4, chapter 6 and the scalar laws of §1.2.2 none.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import ModuleType
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import DictConfig

from ailc_cli.components.extension import load, made, source_key
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import is_number, non_negative, positive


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


def make_dead_zone(node) -> DeadZone:
    """A :class:`DeadZone` from conf/actuator/dead_zone.yaml."""
    return DeadZone(float(node.m0), float(node.m_amp), float(node.m_omega), float(node.b_r),
                    float(node.b_l))  # fmt: skip


@njit(cache=True)
def dead_zone_actuate(v: float, t: float, z: np.ndarray, a: DeadZone) -> float:
    """u = D(v)  (2.3): memoryless."""
    return dead_zone(v, t, a)


def make_backlash(node) -> Backlash:
    """A :class:`Backlash` from conf/actuator/backlash.yaml."""
    return Backlash(float(node.alpha), float(node.c), float(node.B1), float(node.u0))


@njit(cache=True)
def backlash_actuate(v: float, t: float, z: np.ndarray, a: Backlash) -> float:
    """u from v by the hysteresis (4.3), advanced from the memory ``z = [u_n, v_n, started]``
    of the last grid point (u = u0 at the very first grid point)."""
    if z[2] == 0.0:  # t = 0: u_k(0) = u0 whatever v_k(0) is (Fig. 4.1: u_k(0) = 0)
        return z[0]
    return backlash_advance(z[0], z[1], v, a)


@njit(cache=True)
def backlash_update(z: np.ndarray, u: float, v: float, a: Backlash) -> None:
    """Roll the hysteresis memory to the grid point just computed."""
    z[0] = u
    z[1] = v
    z[2] = 1.0


def backlash_initial(a: Backlash) -> np.ndarray:
    """z at the start of an iteration: [u_k(0) = u0, v placeholder, not started]."""
    return np.array([a.u0, 0.0, 0.0])


class NoActuator(NamedTuple):
    """u = v: no parameters."""


def make_none(node) -> NoActuator:
    return NoActuator()


@njit(cache=True)
def identity(v: float, t: float, z: np.ndarray, a: NoActuator) -> float:
    """u = v."""
    return v


@njit(cache=True)
def no_memory(z: np.ndarray, u: float, v: float, a) -> None:
    """The ``update`` of a memoryless actuator."""


def no_memory_initial(a) -> np.ndarray:
    """The memory of a memoryless actuator: one unused entry."""
    return np.zeros(1)


FORM_BLACK_BOX = "u = A(v, t, z)"  # what a controller that takes any actuator needs


class BlackBoxActuator(NamedTuple):
    """An actuator as a black-box controller closes its loop around it: its parameters, its
    ``actuate``, ``update`` and ``initial`` (the contract above), and ``key``, which names the
    compiled loop (unique per source)."""

    params: tuple
    actuate: Callable
    update: Callable
    initial: Callable
    key: str


# The actuators that ship with ailc, by name: (make, actuate, update, initial, key).
BOOK_ACTUATORS = {
    "dead_zone": (make_dead_zone, dead_zone_actuate, no_memory, no_memory_initial, "dz"),
    "backlash": (make_backlash, backlash_actuate, backlash_update, backlash_initial, "bl"),
    "none": (make_none, identity, no_memory, no_memory_initial, "id"),
}
MODULE_NEEDS = ("FORM", "make", "actuate", "update", "initial")


def actuator_module(name: str) -> ModuleType:
    """The module of an actuator of one's own, checked against the contract above."""
    return load(
        name, MODULE_NEEDS, "ailc_cli/components/actuator.py", compiled=("actuate", "update")
    )


def black_box_actuator(node) -> BlackBoxActuator:
    """The actuator that an ``actuator`` node chooses: one of :data:`BOOK_ACTUATORS` (by its
    ``name``), or the module that it names (``actuator.module``)."""
    if node.get("module") is None:
        make, actuate, update, initial, key = BOOK_ACTUATORS[str(node.name)]
        return BlackBoxActuator(make(node), actuate, update, initial, key)
    module = actuator_module(str(node.module))
    params = made(module, node)
    z = module.initial(params)  # the compiled loop indexes it unchecked: refuse a wrong one here
    if not (isinstance(z, np.ndarray) and z.dtype == np.float64 and z.ndim == 1 and z.size):
        got = f"{z.dtype} of shape {z.shape}" if isinstance(z, np.ndarray) else type(z).__name__
        raise ValueError(f"initial() must return the memory z as a 1-D float64 array of at "
                         f"least one entry, got {got}")  # fmt: skip
    return BlackBoxActuator(params, module.actuate, module.update, module.initial,
                            source_key(module))  # fmt: skip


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


def _backlash(actuator) -> str | None:
    """Backlash-like hysteresis (4.3) needs c > B1 (§4.2.2)."""
    if not isinstance(actuator, DictConfig) or actuator.get("name") != "backlash":
        return None
    c, b1 = actuator.get("c"), actuator.get("B1")
    if is_number(c) and is_number(b1) and not c > b1:
        return "c > B1 for backlash-like hysteresis (§4.2.2)"
    return None


# The ranges of the actuator's keys (``actuator.<key>``; "" is the node itself).
RULES = {"m0": positive, "b_r": non_negative, "alpha": non_negative, "c": positive, "": _backlash}


def check(cfg) -> None:
    """The dead zone's left slope side: b_l ≤ 0 (2.3)."""
    b_l = cfg.actuator.get("b_l")
    if b_l is not None and b_l > 0:
        raise ConfigError(f"actuator.b_l: expected a number ≤ 0 (2.3), got {b_l!r}")
