"""The contract of an actuator: the nonlinearity between the controller output v and the plant
input u, and how a controller gets one.

**The contract.** A controller computes v; the actuator gives the plant its input
u = A(v, t, z), ``z`` its memory. Every actuator — the book's
(:mod:`ailc_cli.components.actuators`) and one's own alike — is a Python module that the
actuator's YAML names by import path (``module: ailc_cli.components.actuators.backlash``, or
``module: my_actuator`` found through ``ailc run ... user=DIR``) and that defines

- ``FORM``: the form it offers, one of the :class:`~ailc_cli.components.form.Form`
  declarations here (a controller refuses any other, before a run);
- ``make(node) -> A``: its parameters, a NamedTuple of numbers, from its YAML node;
- of the form u = A(v, t, z) (:data:`FORM_BLACK_BOX`) and the forms that extend it, (2.3)
  (:data:`FORM_2_3`) and u = v (:data:`FORM_NONE`):

  - ``actuate(v, t, z, A) -> u``: ``numba.njit``; called at every stage of the integrator; it
    never writes ``z``;
  - ``update(z, u, v, A)``: ``numba.njit``; called once per grid point, after the signals of
    that point (the engine's ``update``): the memory rolls to the point just computed; a
    memoryless actuator leaves ``z`` alone (:func:`no_memory`);
  - ``initial(A) -> z``: the memory at the start of each iteration, a float64 array;
  - optionally ``clock(t, A) -> tuple of floats``: ``numba.njit``; the functions of t alone
    that ``actuate`` uses (the dead zone's slope m(t)), formed once per run; ``actuate`` then
    receives ``c``, a float64 array of those values at the stage time, in place of t
    (:mod:`ailc_cli.components.clock`);

- of the form (5.3) (:data:`FORM_5_3`), ``saturate(v, u_M) -> u``: ``numba.njit``;
- optionally ``RULES`` (the ranges of its keys, ``actuator.<key>``) and
  ``check(cfg, defaults)`` (its own physics, raising ConfigError), run before a run (not
  reading ``seed`` or ``save*``: :data:`ailc_cli.config.jobs.RECORDING`).

Which form a controller takes is its ``ACTUATOR_FORM``. Those that treat the actuator as a black
box — chapters 3 and 4 and the classical laws (:data:`FORM_BLACK_BOX`) — close their loops
around the module's functions, compiled in (:func:`black_box_actuator`): the book's dead zone,
backlash or none, or one's own. Chapter 2's controller (2.23) compensates the dead zone
(:data:`FORM_2_3`), chapter 5's (§5.3) the saturation (:data:`FORM_5_3`), with its bound;
§5.4, chapter 6 and the scalar laws of §1.2.2 take u = v (:data:`FORM_NONE`). The loop is cached
under the module's name and a hash of its source files, as a plant's
(:mod:`ailc_cli.components.plant`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from types import ModuleType
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import DictConfig, OmegaConf

from ailc_cli.components.clock import clock_size
from ailc_cli.components.extension import apply_rules, load, made, run_hook, source_key
from ailc_cli.components.form import Form, checked_form
from ailc_cli.engine.loop import inlined, specialise

CONTRACT = "ailc_cli.components.actuator"
FORMS_IN = CONTRACT  # where the actuator forms are declared
_BLACK_BOX = (("make", 1), ("actuate", 4), ("update", 4), ("initial", 1))
_CLOCK = (("clock", 2),)  # optional: the functions of t alone that actuate takes
# what a controller that takes any actuator needs
FORM_BLACK_BOX = Form("u = A(v, t, z)", "actuator", _BLACK_BOX, ("actuate", "update"), CONTRACT,
                      optional=_CLOCK)  # fmt: skip
# the dead zone (2.3): its parameters m0, m_amp, m_omega, b_r, b_l, which (2.23) compensates
FORM_2_3 = Form("(2.3)", "actuator", _BLACK_BOX, ("actuate", "update"), CONTRACT,
                (FORM_BLACK_BOX,), _CLOCK)  # fmt: skip
# no nonlinearity: the plant's input is the controller's output
FORM_NONE = Form("u = v", "actuator", _BLACK_BOX, ("actuate", "update"), CONTRACT,
                 (FORM_BLACK_BOX,), _CLOCK)  # fmt: skip
# the saturation (5.3) at the experiment's bound u_M, which chapter 5's controller compensates
FORM_5_3 = Form("(5.3)", "actuator", (("make", 1), ("saturate", 2)), ("saturate",), CONTRACT)


@njit(cache=True)
def no_memory(z: np.ndarray, u: float, v: float, a) -> None:
    """The ``update`` of a memoryless actuator."""


def no_memory_initial(a) -> np.ndarray:
    """The memory of a memoryless actuator: one unused entry."""
    return np.zeros(1)


class BlackBoxActuator(NamedTuple):
    """An actuator as a black-box controller closes its loop around it: its parameters, its
    module's functions as the loop calls them whatever its clock
    (:mod:`ailc_cli.components.clock`) —

    - ``clock(t, A, C, at)`` writes the module's ``clock`` values into ``C[at:at + n_clock]``
      (none without one): the actuator's block of the loop's clock;
    - ``actuate(v, t, C, at, z, A)`` is the module's ``actuate``, handed its clock values in
      place of t where it has a ``clock``;

    its ``update`` and ``initial`` (the contract above), ``n_clock``, and ``key``, which names
    the compiled loop (unique per source)."""

    params: tuple
    clock: Callable
    actuate: Callable
    update: Callable
    initial: Callable
    n_clock: int
    key: str


class Saturation(NamedTuple):
    """An actuator of the form (5.3) as chapter 5's controller assembles it: its ``saturate``
    and ``key`` (unique per source)."""

    saturate: Callable
    key: str


def actuator_module(name: str) -> ModuleType:
    """The actuator module ``name``, checked against the contract of its form."""
    module = load(name)
    checked_form(module, "actuator", FORMS_IN)
    return module


def black_box_actuator(node) -> BlackBoxActuator:
    """The actuator that an ``actuator`` node chooses (the module that it names,
    ``actuator.module``), of the form u = A(v, t, z) or one that extends it."""
    module = actuator_module(str(node.module))
    params = made(module, node)
    z = module.initial(params)  # the compiled loop indexes it unchecked: refuse a wrong one here
    if not (isinstance(z, np.ndarray) and z.dtype == np.float64 and z.ndim == 1 and z.size):
        got = f"{z.dtype} of shape {z.shape}" if isinstance(z, np.ndarray) else type(z).__name__
        raise ValueError(f"initial() must return the memory z as a 1-D float64 array of at "
                         f"least one entry, got {got}")  # fmt: skip
    n, key = clock_size(module, params, CONTRACT, "A"), source_key(module)
    clock, actuate = _loop_functions(key, module.actuate, getattr(module, "clock", None), n)
    return BlackBoxActuator(params, clock, actuate, module.update, module.initial, n, key)


def _no_clock(t, A, C, at):  # pragma: no cover - compiled per actuator module
    """The block of an actuator without ``clock``: none."""


def _clock(t, A, C, at):  # pragma: no cover - compiled per actuator module
    """The block of an actuator with ``clock``: its values."""
    c = module_clock(t, A)  # noqa: F821
    for i in range(N):  # noqa: F821
        C[at + i] = c[i]


def _actuate_of_t(v, t, C, at, z, A):  # pragma: no cover - compiled per actuator module
    return module_actuate(v, t, z, A)  # noqa: F821


def _actuate_of_clock(v, t, C, at, z, A):  # pragma: no cover - compiled per actuator module
    return module_actuate(v, C[at : at + N], z, A)  # noqa: F821


@functools.cache
def _loop_functions(key: str, actuate: Callable, module_clock: Callable | None,
                    n: int) -> tuple[Callable, Callable]:  # fmt: skip
    """:attr:`BlackBoxActuator.clock` and ``actuate`` from a module's ``actuate`` and ``clock``
    of ``n`` values (None: no ``clock``), ``key`` its source's: made once per module's
    functions, so that a loop built again is the same loop."""
    key = f"{key}_{n}"
    names = {"module_actuate": inlined(actuate), "N": n}
    if module_clock is not None:
        names["module_clock"] = inlined(module_clock)
    clocked = module_clock is not None
    return (specialise(_clock if clocked else _no_clock, f"actuator_clock_{key}", **names),
            specialise(_actuate_of_clock if clocked else _actuate_of_t,
                       f"actuator_actuate_{key}", **names))  # fmt: skip


def saturation(node) -> Saturation:
    """The actuator of the form (5.3) that an ``actuator`` node chooses (``actuator.module``)."""
    module = actuator_module(str(node.module))
    return Saturation(module.saturate, source_key(module))


def check(cfg: DictConfig, defaults: DictConfig) -> None:
    """What the actuator's module declares of itself, once a controller accepted it: the
    ranges of its keys (its ``RULES``), then its ``check`` hook (the dead zone's b_l ≤ 0)."""
    name = OmegaConf.select(cfg, "actuator.module")
    if name is None:
        return
    module = actuator_module(str(name))
    apply_rules(cfg, module, "actuator")
    run_hook(cfg, defaults, module, "actuator")
