"""The clock of a component: its functions of t alone, formed once per run.

An ILC trial repeats on [0, T], so a component's functions of t alone — a plant's g(t) and d(t)
of (2.56), the dead zone's slope m(t) of (2.3) — take the same values in every iteration. A
plant or actuator module may gather them in an optional ``clock(t, P) -> tuple of floats``
(``numba.njit``); the function of its that uses them (a plant's ``accel``, an actuator's
``actuate``) then receives, in place of t, ``c``: a float64 array holding those values at the
same time, ``c[i]`` the i-th. A module without ``clock`` receives t, as before.

The engine (:mod:`ailc_cli.engine.loop`) forms a loop's clock — the controller's own functions
of t (the layer's width η(t) (2.7)), the plant's delays τ1(t), τ2(t) and the components'
clocks — once per run at RK4's stage times, as it forms y_d, and hands it to the loop's ``rhs``
as ``C``; TR-BDF2 forms it at each stage time. Each component's values are a block of ``C``,
at the offset :func:`blocks` gives. Measured in chapter 2 (benchmarks/clock_study.py at
6dccb5f): the loop ran 1.14-1.22× the natural hand loop with every function of t tabulated,
1.97× with none.
"""

from __future__ import annotations

import inspect
from types import ModuleType
from typing import NamedTuple

import numpy as np


class Blocks(NamedTuple):
    """Where each component's values start in a loop's clock ``C`` (the controller's own
    values first, at 0, 1, ...), and ``size``: how many values ``C`` holds. A namedtuple of
    ints: numba compiles it in as constants."""

    plant: int
    actuator: int
    size: int


def blocks(own: int, plant: int, actuator: int = 0) -> Blocks:
    """The blocks of a clock of ``own`` values of the controller's, then ``plant`` values of
    the plant's, then ``actuator`` values of the actuator's."""
    return Blocks(own, own + plant, own + plant + actuator)


def plant_and_actuator(t, p, C):  # pragma: no cover - compiled per loop by engine.loop.loop_of
    """A loop's clock of the plant's block, then the actuator's, at the offsets ``AT`` (the
    classical laws' ``clock`` for ``loop_of``; the controllers of chapters 2-4 add η(t):
    :func:`ailc_cli.components.boundary_layer.layer_clock`)."""
    plant_clock(t, p.plant, C, AT.plant)  # noqa: F821
    actuator_clock(t, p.actuator, C, AT.actuator)  # noqa: F821


def plant_block(t, p, C):  # pragma: no cover - compiled per loop by engine.loop.loop_of
    """A loop's clock of the plant's block alone (chapter 5's controllers: their saturation has
    no clock, their η(t) is the observer-controller's own)."""
    plant_clock(t, p.plant, C, AT.plant)  # noqa: F821


def clock_size(module: ModuleType, params: tuple, contract: str, letter: str = "P") -> int:
    """How many values ``module.clock(t, P)`` gives (0 for a module without ``clock``), from
    its Python function at t = 0; ValueError, naming the file and ``clock(t, <letter>)``, where
    it raises there or does not return a non-empty tuple of floats (the loop reads it by
    position, unchecked)."""
    if not hasattr(module, "clock"):
        return 0
    where, what = inspect.getsourcefile(module), f"clock(t, {letter})"
    try:
        got = module.clock.py_func(0.0, params)
    except Exception as exc:  # noqa: BLE001 - the module's own code: any error is a bad input
        raise ValueError(f"{where}: {what} raised {type(exc).__name__} at t = 0 ({exc}) (see "
                         f"{contract})") from None  # fmt: skip
    floats = all(isinstance(v, float | np.floating) for v in got) if isinstance(got, tuple) else 0
    if not (floats and got):
        raise ValueError(f"{where}: {what} must return a non-empty tuple of floats, got "
                         f"{got!r} (see {contract})")  # fmt: skip
    return len(got)
