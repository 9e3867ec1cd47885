"""The contract of a plant: the forms a plant module offers, and how a controller gets one.

**A second-order plant**, ẋ1 = x2, ẋ2 = F(t, x1, x2, x_τ1, x_τ2, u, rand), of one of two forms:

- (3.59) (:data:`FORM_3_59`): x_τ1 = x1(t − τ1(t)), x_τ2 = x2(t − τ2(t)) — the controllers of
  chapters 2, 3 and 4 and the classical laws close their loops around it
  (:func:`second_order_plant`). The book's (2.56), (3.59), (4.59) and the linear test plant are
  of this form (:mod:`ailc_cli.components.plants`);
- (5.81) (:data:`FORM_5_81`): x_τ1 = y(t − τ1(t)), x_τ2 = y(t − τ2(t)), y = x1 — only the
  output is delayed, as the observer-based controllers of chapter 5 (§5.3, §5.4) need
  (:func:`output_plant`); the book's (5.81).

**A scalar plant** (1.14) (:data:`FORM_1_14`), ẋ = θ(t) ξ(x) + u: ξ known to the controller,
θ(t) the unknown that §1.2.2's laws learn (:func:`scalar_plant`).

Every plant — the book's (:mod:`ailc_cli.components.plants`) and one's own alike — is a Python
module that the plant's YAML names by import path (``module: ailc_cli.components.plants.chapter3``,
or ``module: my_plant`` found through ``ailc run ... user=DIR``) and that defines

- ``FORM``: the form it offers, one of the :class:`~ailc_cli.components.form.Form` declarations
  here (a controller refuses any other, before a run); the manipulator of chapter 6 has a form
  and contract of its own, in :mod:`ailc_cli.components.manipulator`;
- ``make(node, g_sign) -> P``: its parameters, a NamedTuple of numbers, from its YAML node
  (``g_sign``: the experiment's sign of the control gain, for a controller that takes one);
- of the forms (3.59) and (5.81), ``taus(t, P) -> (τ1, τ2)`` and ``accel(t, x1, x2, x_tau1,
  x_tau2, u, rand, P) -> F``: two ``numba.njit`` functions; ``rand`` is the step's random
  number on [0, 1] (seeded), for a disturbance. The delays must stay in [0, t_max]: the history
  before t = 0 is x(0). Optionally ``clock(t, P) -> tuple of floats`` (``numba.njit``): the
  functions of t alone that ``accel`` uses (g(t), d(t), ...), formed once per run; ``accel``
  then receives ``c``, a float64 array of those values at the stage time, in place of t
  (:mod:`ailc_cli.components.clock`);
- of the form (1.14), ``theta(t, P) -> θ`` and ``xi(x, P) -> ξ``: two ``numba.njit`` functions;
- optionally ``DELAYS`` (each delay's keys, formula and coefficients: checked ≥ 0 for all t
  before a run, :func:`check_delays`), ``RULES`` (the ranges of its keys, ``plant.<key>``) and
  ``check(cfg, defaults)`` (its own physics, raising ConfigError), all run before a run; a
  ``check`` does not read ``seed`` or the keys of what a run records (``save*``: a sweep runs
  it once for jobs that differ only in these, :data:`ailc_cli.config.jobs.RECORDING`).

The controller's loop is compiled with its functions in it, cached under a key made from the
module's name and a hash of its source files: editing the module compiles again.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from types import ModuleType
from typing import NamedTuple

from omegaconf import DictConfig, OmegaConf

from ailc_cli.components.clock import clock_size
from ailc_cli.components.extension import apply_rules, guarded, load, made, run_hook, source_key
from ailc_cli.components.form import Form, checked_form
from ailc_cli.engine.loop import inlined, specialise
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import is_number

CONTRACT = "ailc_cli.components.plant"
FORMS_IN = "ailc_cli.components.plant (or ailc_cli.components.manipulator)"  # the plant forms
_SECOND_ORDER = (("make", 2), ("taus", 2), ("accel", 8))
_CLOCK = (("clock", 2),)  # optional: the functions of t alone that accel takes
FORM_3_59 = Form("(3.59)", "plant", _SECOND_ORDER, ("taus", "accel"), CONTRACT,
                 optional=_CLOCK)  # x(t − τ)  # fmt: skip
FORM_5_81 = Form("(5.81)", "plant", _SECOND_ORDER, ("taus", "accel"), CONTRACT,
                 optional=_CLOCK)  # y(t − τ)  # fmt: skip
FORM_1_14 = Form("(1.14)", "plant", (("make", 2), ("theta", 2), ("xi", 2)), ("theta", "xi"),
                 CONTRACT)  # fmt: skip


class SecondOrderPlant(NamedTuple):
    """A plant of the form (3.59) or (5.81) as a controller assembles it: its parameters, and
    its module's functions as the controller's loop calls them, whatever the module's clock
    (:mod:`ailc_cli.components.clock`):

    - ``clock(t, P, C, at)`` writes τ1(t), τ2(t) and the module's ``clock`` values into
      ``C[at:at + n_clock]``: the plant's block of the loop's clock;
    - ``accel(t, C, at, x1, x2, x_tau1, x_tau2, u, rand, P)`` is the module's ``accel``, handed
      its clock values ``C[at + 2:at + n_clock]`` in place of t where it has a ``clock``;

    ``n_clock`` (2 + the module's clock values) and ``key``: unique per source of those (the
    compiled loop's name)."""

    params: tuple
    clock: Callable
    accel: Callable
    n_clock: int
    key: str


class ScalarPlant(NamedTuple):
    """A plant of the form (1.14) as a controller assembles it (as :class:`SecondOrderPlant`)."""

    params: tuple
    theta: Callable
    xi: Callable
    key: str


def plant_module(name: str) -> ModuleType:
    """The plant module ``name`` (``plant.module``), checked against the contract of its form
    (a form no controller needs is refused by :func:`ailc_cli.config.checks.check_module`)."""
    module = load(name)
    checked_form(module, "plant", FORMS_IN)
    return module


def _taus(t, P, C, at):  # pragma: no cover - compiled per plant module
    """The block of a plant without ``clock``: its delays."""
    C[at], C[at + 1] = module_taus(t, P)  # noqa: F821


def _taus_and_clock(t, P, C, at):  # pragma: no cover - compiled per plant module
    """The block of a plant with ``clock``: its delays, then its clock's values."""
    C[at], C[at + 1] = module_taus(t, P)  # noqa: F821
    c = module_clock(t, P)  # noqa: F821
    for i in range(N):  # noqa: F821
        C[at + 2 + i] = c[i]


def _accel_of_t(t, C, at, x1, x2, x_tau1, x_tau2, u, rand, P):  # pragma: no cover
    return module_accel(t, x1, x2, x_tau1, x_tau2, u, rand, P)  # noqa: F821


def _accel_of_clock(t, C, at, x1, x2, x_tau1, x_tau2, u, rand, P):  # pragma: no cover
    return module_accel(C[at + 2 : at + 2 + N], x1, x2, x_tau1, x_tau2, u, rand, P)  # noqa: F821


@functools.cache
def _loop_functions(key: str, taus: Callable, accel: Callable, module_clock: Callable | None,
                    n: int) -> tuple[Callable, Callable]:  # fmt: skip
    """:attr:`SecondOrderPlant.clock` and ``accel`` from a module's ``taus``, ``accel`` and
    ``clock`` of ``n`` values (None: no ``clock``), ``key`` its source's: made once per
    module's functions, so that a loop built again is the same loop."""
    key = f"{key}_{n}"
    names = {"module_taus": inlined(taus), "module_accel": inlined(accel), "N": n}
    if module_clock is not None:
        names["module_clock"] = inlined(module_clock)
    clocked = module_clock is not None
    return (specialise(_taus_and_clock if clocked else _taus, f"plant_clock_{key}", **names),
            specialise(_accel_of_clock if clocked else _accel_of_t, f"plant_accel_{key}",
                       **names))  # fmt: skip


def second_order_plant(cfg) -> SecondOrderPlant:
    """The plant of the form (3.59) that ``cfg`` chooses (the module its node names,
    ``plant.module``). ``g_sign``: the experiment's top-level key where it has one (chapters 3
    and 4), else +1."""
    module = plant_module(str(cfg.plant.module))
    params = made_params(cfg, module)
    n, key = clock_size(module, params, CONTRACT), source_key(module)
    clock, accel = _loop_functions(key, module.taus, module.accel, getattr(module, "clock", None),
                                   n)  # fmt: skip
    return SecondOrderPlant(params, clock, accel, 2 + n, key)


def made_params(cfg, module: ModuleType) -> tuple:
    """The plant's parameters, ``module.make(node, g_sign)``, and its delays at t = 0 a pair
    (checked in Python: numba says only "failed to unpack float64"); ValueError naming the
    file otherwise."""
    params = made(module, cfg.plant, float(cfg.get("g_sign", 1.0)))
    if hasattr(module, "taus"):
        got = module.taus.py_func(0.0, params)
        if not (isinstance(got, tuple) and len(got) == 2):
            raise ValueError(f"{inspect.getsourcefile(module)}: taus(t, P) must return the two "
                             f"delays (tau1, tau2), got {got!r} (see {CONTRACT})")  # fmt: skip
    return params


def output_plant(cfg) -> SecondOrderPlant:
    """The plant of the form (5.81) that ``cfg`` chooses: assembled as one of (3.59) is (the
    two forms differ in what ``accel`` is handed, not in its functions)."""
    return second_order_plant(cfg)


def scalar_plant(cfg) -> ScalarPlant:
    """The plant of the form (1.14) that ``cfg`` chooses: its parameters, ``theta`` and ``xi``,
    its key."""
    module = plant_module(str(cfg.plant.module))
    return ScalarPlant(made_params(cfg, module), module.theta, module.xi, source_key(module))


def chosen_module(cfg: DictConfig) -> ModuleType | None:
    """The plant module that ``cfg`` names (``plant.module``), or None where it names none."""
    name = OmegaConf.select(cfg, "plant.module")
    return None if name is None else plant_module(str(name))


def check_delays(cfg: DictConfig, defaults: DictConfig, module: ModuleType) -> None:
    """Every delay τ(t) that the plant module declares (its ``DELAYS``: keys, formula, and the
    coefficients (offset, a, b, ω) of τ(t) = offset + a sin ωt + b cos ωt from the keys'
    values) is ≥ 0 for all t (a negative delay reads the future): the minimum is
    offset − √(a² + b²) (offset + b for ω = 0). The key named is the first of the delay's keys
    that differs from its default."""
    for keys, formula, coefficients in getattr(module, "DELAYS", ()):
        values = [OmegaConf.select(cfg, k) for k in keys]
        absent = [k for k, v in zip(keys, values, strict=True) if v is None]
        if absent:
            raise ValueError(f"DELAYS names {absent[0]}, which the plant's YAML does not set")
        if not all(is_number(v) for v in values):
            continue
        offset, a, b, omega = coefficients(*values)
        low = offset + b if omega == 0 else offset - math.hypot(a, b)
        if low < 0:
            changed = [k for k, v in zip(keys, values, strict=True)
                       if v != OmegaConf.select(defaults, k)]  # fmt: skip
            given = ", ".join(
                f"{k.rsplit('.', 1)[-1]} = {v:g}" for k, v in zip(keys, values, strict=True)
            )
            raise ConfigError(f"{(changed or keys)[0]}: a delay must be ≥ 0 for all t, but "
                              f"{formula} reaches {low:.4g} with {given}")  # fmt: skip


def check(cfg: DictConfig, defaults: DictConfig) -> None:
    """What the plant's module declares of itself, once a controller accepted it: the ranges
    of its keys (its ``RULES``, ``plant.<key>``), its ``make`` (what it raises is refused, naming
    the module), its clock's values a tuple of floats
    (:func:`ailc_cli.components.clock.clock_size`), every delay ≥ 0 for all t
    (:func:`check_delays`), then its ``check`` hook."""
    module = chosen_module(cfg)
    if module is None:
        return
    key = f"plant.module={module.__name__}"
    apply_rules(cfg, module, "plant")
    params = guarded(key, module, "make(node, g_sign)", lambda: made_params(cfg, module),
                     (ValueError,))  # fmt: skip
    guarded(key, module, "clock(t, P)", lambda: clock_size(module, params, CONTRACT),
            (ValueError,))  # fmt: skip
    guarded(key, module, "its DELAYS", lambda: check_delays(cfg, defaults, module))
    run_hook(cfg, defaults, module, "plant")
