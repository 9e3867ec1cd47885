"""The book's plants: the right-hand sides of their last state equation.

**The contract of a second-order plant**, ẋ1 = x2, ẋ2 = F(t, x1, x2, x_τ1, x_τ2, u, rand), of
one of two forms:

- (3.59): x_τ1 = x1(t − τ1(t)), x_τ2 = x2(t − τ2(t)) — the controllers of chapters 2, 3 and 4
  and the classical laws close their loops around it (:func:`second_order_plant`). The book's
  (2.56) (plant=chapter2, one delay: τ1 = τ2 = τ, no random factor), (3.59) and (4.59)
  (plant=chapter3, chapter4: :class:`NNPlant`) are of this form, and so is the linear test
  plant (plant=linear): :data:`BOOK_PLANTS`;
- (5.81): x_τ1 = y(t − τ1(t)), x_τ2 = y(t − τ2(t)), y = x1 — only the output is delayed, as
  the observer-based controllers of chapter 5 (§5.3, §5.4) need (:func:`output_plant`); the
  book's (5.81) (plant=chapter5): :data:`OUTPUT_PLANTS`.

**The contract of a scalar plant** (1.14), ẋ = θ(t) ξ(x) + u: ξ known to the controller, θ(t)
the unknown that §1.2.2's laws learn (:func:`scalar_plant`; the book's, plant=scalar:
:data:`SCALAR_PLANTS`).

A plant of one's own is a Python module that the plant's YAML names by import path
(``module: my_plant``, the module found through ``ailc run ... user=DIR``) and that defines

- ``FORM = "(3.59)"``, ``"(5.81)"`` or ``"(1.14)"``: the form it offers (a controller refuses
  any other, before a run); the manipulator of chapter 6, ``"(6.1)"``, has a contract of its
  own, in :mod:`ailc_cli.components.manipulator`;
- ``make(node, g_sign) -> P``: its parameters, a NamedTuple of numbers, from its YAML node
  (``g_sign``: the experiment's sign of the control gain, for a controller that takes one);
- of the forms (3.59) and (5.81), ``taus(t, P) -> (τ1, τ2)`` and ``accel(t, x1, x2, x_tau1,
  x_tau2, u, rand, P) -> F``: two ``numba.njit`` functions; ``rand`` is the step's random
  number on [0, 1] (seeded), for a disturbance. The delays must stay in [0, t_max]: the history
  before t = 0 is x(0);
- of the form (1.14), ``theta(t, P) -> θ`` and ``xi(x, P) -> ξ``: two ``numba.njit`` functions.

The controller's loop is compiled with these two functions in it, cached under a key made
from the module's name and a hash of its source file: editing the module compiles again.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from typing import NamedTuple

from numba import njit
from omegaconf import DictConfig, OmegaConf

from ailc_cli.components.extension import load, made, source_key
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import choice, is_number, unit_sign

FORM_3_59 = "(3.59)"
FORM_5_81 = "(5.81)"
FORM_1_14 = "(1.14)"
FORM_6_1 = (
    "(6.1)"  # the manipulator of chapter 6: its contract is in ailc_cli.components.manipulator
)
# the functions a plant module of each form defines
FUNCTIONS = {FORM_3_59: ("taus", "accel"), FORM_5_81: ("taus", "accel"), FORM_1_14: ("theta", "xi"),
             FORM_6_1: ("taus", "accel", "mass_matrix", "inertia_bounds")}  # fmt: skip


class Chapter2Plant(NamedTuple):
    """Coefficients of plant (2.56): g(t) = g0 + g_amp sin t, d(t) = d_amp sin t,
    τ(t) = tau_amp (1 + sin t), θ(t) = |cos t|; ``g_sign`` flips the control direction."""

    g0: float
    g_amp: float
    d_amp: float
    tau_amp: float
    g_sign: float


@njit(cache=True)
def chapter2_tau(t: float, P: Chapter2Plant) -> float:
    """τ(t) = 0.5 (1 + sin t)  (§2.5)."""
    return P.tau_amp * (1.0 + math.sin(t))


@njit(cache=True)
def chapter2_taus(t: float, P: Chapter2Plant) -> tuple[float, float]:
    """(τ, τ): plant (2.56) delays x1 and x2 by the same τ(t)."""
    tau = chapter2_tau(t, P)
    return tau, tau


@njit(cache=True)
def chapter2_accel(
    t: float, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, rand: float,
    P: Chapter2Plant,
) -> float:  # fmt: skip
    """ẋ2 = f(X, X_τ, θ) + g(t) u + d(t)  (2.56),
    f = −(x1 + x2) θ + exp(−θ (x1τ² + x2τ²)), θ = |cos t|; d has no random factor
    (``rand`` unused)."""
    theta = math.fabs(math.cos(t))
    f = -(x1 + x2) * theta + math.exp(-theta * (x1_tau * x1_tau + x2_tau * x2_tau))
    g = P.g_sign * (P.g0 + P.g_amp * math.sin(t))
    d = P.d_amp * math.sin(t)
    return f + g * u + d


class NNPlant(NamedTuple):
    """Coefficients of plants (3.59) and (4.59), which share f, h and d:
    f = −x1 x2 sin(x1 x2);  g = g_sign (g0 + g_amp |cos(g_omega t)|² sin²(x1 x2));
    h = h_amp sin t e^{−|cos(h_omega t)|} [x1(t−τ1) sin x1(t−τ1) + x2(t−τ2) sin x2(t−τ2)];
    d = d_amp · rand · sin t;  τ_i(t) = tau_i_c + tau_i_sin sin(tau_i_omega t)
    + tau_i_cos cos(tau_i_omega t). ``g_sign`` flips the (unknown) control direction."""

    g0: float
    g_amp: float
    g_omega: float
    h_amp: float
    h_omega: float
    d_amp: float
    tau1_c: float
    tau1_sin: float
    tau1_cos: float
    tau1_omega: float
    tau2_c: float
    tau2_sin: float
    tau2_cos: float
    tau2_omega: float
    g_sign: float


def make_nn_plant(cfg, g_sign: float = 1.0) -> NNPlant:
    """An :class:`NNPlant` from a ``plant`` config group (conf/plant/chapter3.yaml, ...4.yaml)."""
    t1, t2 = cfg.tau1, cfg.tau2
    return NNPlant(
        float(cfg.g0), float(cfg.g_amp), float(cfg.g_omega), float(cfg.h_amp),
        float(cfg.h_omega), float(cfg.d_amp),
        float(t1.c), float(t1.sin), float(t1.cos), float(t1.omega),
        float(t2.c), float(t2.sin), float(t2.cos), float(t2.omega), float(g_sign),
    )  # fmt: skip


@njit(cache=True)
def nn_plant_taus(t: float, P: NNPlant) -> tuple[float, float]:
    """(τ1(t), τ2(t)): (3.59) τ1 = 0.5(1 + sin t), τ2 = 1 − 0.5 cos t;
    (4.59) τ1 = 0.5(1 + sin 0.3t), τ2 = 0.8(1 + sin 0.5t)."""
    tau1 = (
        P.tau1_c + P.tau1_sin * math.sin(P.tau1_omega * t) + P.tau1_cos * math.cos(P.tau1_omega * t)
    )
    tau2 = (
        P.tau2_c + P.tau2_sin * math.sin(P.tau2_omega * t) + P.tau2_cos * math.cos(P.tau2_omega * t)
    )
    return tau1, tau2


@njit(cache=True)
def nn_plant_accel(
    t: float, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, rand: float,
    P: NNPlant,
) -> float:  # fmt: skip
    """ẋ2 = f(X) + h(X_τ, t) + g(X, t) u + d(t)  (3.59), (4.59); ``rand`` is the random factor
    of d(t) = 0.5 · rand · sin t."""
    p = x1 * x2
    f = -p * math.sin(p)
    sp = math.sin(p)
    cg = math.cos(P.g_omega * t)
    g = P.g_sign * (P.g0 + P.g_amp * cg * cg * sp * sp)
    h = (
        P.h_amp
        * math.sin(t)
        * math.exp(-math.fabs(math.cos(P.h_omega * t)))
        * (x1_tau * math.sin(x1_tau) + x2_tau * math.sin(x2_tau))
    )
    d = P.d_amp * rand * math.sin(t)
    return f + h + g * u + d


def make_chapter2_plant(node, g_sign: float = 1.0) -> Chapter2Plant:
    """A :class:`Chapter2Plant` from conf/plant/chapter2.yaml; its own ``g_sign`` times the
    experiment's (chapters 3 and 4 have one at the top level)."""
    return Chapter2Plant(float(node.g0), float(node.g_amp), float(node.d_amp),
                         float(node.tau_amp), float(node.g_sign) * g_sign)  # fmt: skip


class SecondOrderPlant(NamedTuple):
    """A plant of the form (3.59) as a controller assembles it: its parameters, its two
    compiled functions, and ``key``: unique per source of those (the compiled loop's name)."""

    params: tuple
    taus: Callable
    accel: Callable
    key: str


def plant_module(name: str):
    """The module of a plant of one's own (``plant.module``), checked against the contract of
    its form (a form no controller needs is refused by
    :func:`ailc_cli.config.checks.check_module`)."""
    module = load(name, ("FORM", "make"), "ailc_cli.components.plant")
    contract = (
        "ailc_cli.components.manipulator"
        if module.FORM == FORM_6_1
        else "ailc_cli.components.plant"
    )
    needs = FUNCTIONS.get(module.FORM, ())
    # the first two run inside the closed loop (taus, accel; theta, xi): compiled; (6.1)'s
    # mass_matrix and inertia_bounds are read once, in Python
    return load(name, needs, contract, compiled=needs[:2])


class Linear(NamedTuple):
    """The linear test plant ẋ1 = x2, ẋ2 = −a1 x2 + g u (not in the book; conf/plant/linear.yaml),
    on which the classical laws' contraction rate is exact."""

    a1: float
    g: float


def make_linear_plant(node, g_sign: float = 1.0) -> Linear:
    """A :class:`Linear` from conf/plant/linear.yaml; g times the experiment's ``g_sign``."""
    return Linear(float(node.a1), float(node.g) * g_sign)


@njit(cache=True)
def linear_taus(t: float, P: Linear) -> tuple[float, float]:
    """No delay: τ1 = τ2 = 0."""
    return 0.0, 0.0


@njit(cache=True)
def linear_accel(
    t: float, x1: float, x2: float, x1_tau: float, x2_tau: float, u: float, rand: float,
    P: Linear,
) -> float:  # fmt: skip
    """ẋ2 = −a1 x2 + g u (the linear test plant: no delay, no disturbance)."""
    return -P.a1 * x2 + P.g * u


# The plants of the form (3.59) that ship with ailc, by name: (make, taus, accel, key). The key
# names the compiled loop: plants that share their functions share it.
BOOK_PLANTS = {
    "chapter2": (make_chapter2_plant, chapter2_taus, chapter2_accel, "p2_56"),
    "chapter3": (make_nn_plant, nn_plant_taus, nn_plant_accel, "nn"),
    "chapter4": (make_nn_plant, nn_plant_taus, nn_plant_accel, "nn"),
    "linear": (make_linear_plant, linear_taus, linear_accel, "linear"),
}


# ``ACCEPTS["plant"]`` of a controller that takes any plant of the form (3.59).
ANY_3_59 = (
    tuple(BOOK_PLANTS),
    "a plant of the form (3.59) (plant=chapter2, chapter3, chapter4 or linear, "
    "or a module of one's own: ailc_cli.components.plant)",
)


def _chosen(cfg, book: dict, form: str, shape: type) -> tuple:
    """The plant of ``form`` that ``cfg`` chooses, as a ``shape`` (parameters, the form's
    compiled functions, key): one of ``book`` (by the node's ``name``), or the module that its
    node names (``plant.module``). ``g_sign``: the experiment's top-level key where it has one
    (chapters 3 and 4), else +1."""
    node, g_sign = cfg.plant, float(cfg.get("g_sign", 1.0))
    if node.get("module") is None:
        make, *functions, key = book[str(node.name)]
        return shape(make(node, g_sign), *functions, key)
    module = plant_module(str(node.module))
    functions = (getattr(module, name) for name in FUNCTIONS[form])
    params = made(module, node, g_sign)
    if "taus" in FUNCTIONS[form]:  # checked in Python: numba says "failed to unpack float64"
        got = module.taus.py_func(0.0, params)
        if not (isinstance(got, tuple) and len(got) == 2):
            raise ValueError(f"{inspect.getsourcefile(module)}: taus(t, P) must return the two "
                             f"delays (tau1, tau2), got {got!r} "
                             "(see ailc_cli.components.plant)")  # fmt: skip
    return shape(params, *functions, source_key(module))


def second_order_plant(cfg) -> SecondOrderPlant:
    """The plant of the form (3.59) that ``cfg`` chooses (:data:`BOOK_PLANTS` or a module)."""
    return _chosen(cfg, BOOK_PLANTS, FORM_3_59, SecondOrderPlant)


def output_plant(cfg) -> SecondOrderPlant:
    """The plant of the form (5.81) that ``cfg`` chooses (:data:`OUTPUT_PLANTS` or a module)."""
    return _chosen(cfg, OUTPUT_PLANTS, FORM_5_81, SecondOrderPlant)


class Chapter5Plant(NamedTuple):
    """Coefficients of plant (5.81): h = h_amp sin t e^{−|cos 0.5t|}(y_τ1 sin y_τ1 + y_τ2 sin y_τ2),
    τ_i(t) = tau_i_amp (1 + sin(tau_i_omega t)) and d = d_amp · rand · sin t (as chapter 4)."""

    h_amp: float
    d_amp: float
    tau1_amp: float
    tau1_omega: float
    tau2_amp: float
    tau2_omega: float


@njit(cache=True)
def chapter5_tau1(t: float, P: Chapter5Plant) -> float:
    """τ1(t) = 0.5 (1 + sin 0.3t)  (§4.4, used by §5.3.4)."""
    return P.tau1_amp * (1.0 + math.sin(P.tau1_omega * t))


@njit(cache=True)
def chapter5_tau2(t: float, P: Chapter5Plant) -> float:
    """τ2(t) = 0.8 (1 + sin 0.5t)  (§4.4, used by §5.3.4)."""
    return P.tau2_amp * (1.0 + math.sin(P.tau2_omega * t))


@njit(cache=True)
def chapter5_taus(t: float, P: Chapter5Plant) -> tuple[float, float]:
    """(τ1(t), τ2(t)) of plant (5.81)."""
    return chapter5_tau1(t, P), chapter5_tau2(t, P)


def make_chapter5_plant(node, g_sign: float = 1.0) -> Chapter5Plant:
    """A :class:`Chapter5Plant` from conf/plant/chapter5.yaml (u enters with gain 1: no
    ``g_sign``)."""
    keys = ("h_amp", "d_amp", "tau1_amp", "tau1_omega", "tau2_amp", "tau2_omega")
    return Chapter5Plant(*(float(node[k]) for k in keys))


@njit(cache=True)
def chapter5_f(x1: float, x2: float) -> float:
    """f(X) = −x1 x2 sin(x1 x2)  (5.81)."""
    return -x1 * x2 * math.sin(x1 * x2)


@njit(cache=True)
def chapter5_h(t: float, y_tau1: float, y_tau2: float, P: Chapter5Plant) -> float:
    """h(y_τ, t) = 0.5 sin t e^{−|cos 0.5t|} (y_τ1 sin y_τ1 + y_τ2 sin y_τ2)  (5.81)."""
    return (
        P.h_amp
        * math.sin(t)
        * math.exp(-math.fabs(math.cos(0.5 * t)))
        * (y_tau1 * math.sin(y_tau1) + y_tau2 * math.sin(y_tau2))
    )


@njit(cache=True)
def chapter5_accel(
    t: float,
    x1: float,
    x2: float,
    y_tau1: float,
    y_tau2: float,
    u: float,
    rand: float,
    P: Chapter5Plant,
) -> float:
    """ẋ2 = f(X) + h(y_τ, t) + u + d(t)  (5.81), d = 0.5 · rand · sin t; ``u`` is the
    saturated input (5.3) and ``rand`` the random factor held over the step."""
    d = P.d_amp * rand * math.sin(t)
    return chapter5_f(x1, x2) + chapter5_h(t, y_tau1, y_tau2, P) + u + d


# The plants of the form (5.81) that ship with ailc, by name (as BOOK_PLANTS).
OUTPUT_PLANTS = {"chapter5": (make_chapter5_plant, chapter5_taus, chapter5_accel, "p5_81")}

# ``ACCEPTS["plant"]`` of a controller that takes any plant of the form (5.81).
ANY_5_81 = (
    tuple(OUTPUT_PLANTS),
    "a plant of the form (5.81) (plant=chapter5, or a module of one's own: "
    "ailc_cli.components.plant)",
)


class Scalar(NamedTuple):
    """Plant (1.14) of §1.2.2: θ(t) = θ0 + θ1 sin(ω_θ t); ``xi``: ξ(x) = x² (0) or x sin x (1)."""

    theta0: float
    theta1: float
    omega_theta: float
    xi: int


XI = {"x2": 0, "x_sin_x": 1}  # the book's two examples of ξ


def make_scalar_plant(node, g_sign: float = 1.0) -> Scalar:
    """A :class:`Scalar` from conf/plant/scalar.yaml (no control gain: ``g_sign`` unused)."""
    return Scalar(float(node.theta0), float(node.theta1), float(node.omega_theta), XI[node.xi])


@njit(cache=True)
def scalar_theta(t: float, P: Scalar) -> float:
    """θ(t) = θ0 + θ1 sin(ω_θ t): unknown to the controller."""
    return P.theta0 + P.theta1 * math.sin(P.omega_theta * t)


@njit(cache=True)
def scalar_xi(x: float, P: Scalar) -> float:
    """ξ(x) = x² or x sin x (§1.2.2): known to the controller."""
    if P.xi == 0:
        return x * x
    return x * math.sin(x)


class ScalarPlant(NamedTuple):
    """A plant of the form (1.14) as a controller assembles it (as :class:`SecondOrderPlant`)."""

    params: tuple
    theta: Callable
    xi: Callable
    key: str


# The plants of the form (1.14) that ship with ailc, by name (as BOOK_PLANTS).
SCALAR_PLANTS = {"scalar": (make_scalar_plant, scalar_theta, scalar_xi, "p1_14")}

# ``ACCEPTS["plant"]`` of a controller that takes any plant of the form (1.14).
ANY_1_14 = (
    tuple(SCALAR_PLANTS),
    "a plant of the form (1.14) (plant=scalar, or a module of one's own: "
    "ailc_cli.components.plant)",
)


def scalar_plant(cfg) -> ScalarPlant:
    """The plant of the form (1.14) that ``cfg`` chooses (:data:`SCALAR_PLANTS` or a module)."""
    return _chosen(cfg, SCALAR_PLANTS, FORM_1_14, ScalarPlant)


def _nn_delay(i: int) -> tuple[list[str], str, Callable]:
    keys = [f"plant.tau{i}.{k}" for k in ("c", "sin", "cos", "omega")]
    return keys, f"τ{i}(t) = c + sin·sin(ωt) + cos·cos(ωt)", lambda c, s, k, w: (c, s, k, w)


# The time delays of each plant: (their keys, τ(t) as plant.py computes it, and the coefficients
# (offset, a, b, ω) of τ(t) = offset + a sin ωt + b cos ωt from the keys' values).
DELAYS: dict[str, list[tuple[list[str], str, Callable]]] = {
    "chapter2": [(["plant.tau_amp"], "τ(t) = tau_amp (1 + sin t)",
                  lambda a: (a, a, 0.0, 1.0))],
    "chapter3": [_nn_delay(1), _nn_delay(2)],
    "chapter4": [_nn_delay(1), _nn_delay(2)],
    "chapter5": [([f"plant.tau{i}_amp", f"plant.tau{i}_omega"], f"τ{i}(t) = amp (1 + sin ωt)",
                  lambda a, w: (a, a, 0.0, w)) for i in (1, 2)],
    "manipulator": [([f"plant.tau{i}.amp", f"plant.tau{i}.sign", f"plant.tau{i}.omega"],
                  f"τ{i}(t) = amp (1 + sign sin ωt)", lambda a, s, w: (a, a * s, 0.0, w))
                 for i in (1, 2)],
}  # fmt: skip


def check_delays(cfg: DictConfig, defaults: DictConfig) -> None:
    """Every delay τ(t) ≥ 0 for all t (a negative delay reads the future): the minimum of
    offset + a sin ωt + b cos ωt is offset − √(a² + b²) (offset + b for ω = 0). The key named
    is the first of the delay's keys that differs from its default."""
    plant = OmegaConf.select(cfg, "plant.name") or cfg.get("scheme")
    for keys, formula, form in DELAYS.get(plant, []):
        values = [OmegaConf.select(cfg, k) for k in keys]
        if not all(is_number(v) for v in values):
            continue
        offset, a, b, omega = form(*values)
        low = offset + b if omega == 0 else offset - math.hypot(a, b)
        if low < 0:
            changed = [k for k, v in zip(keys, values, strict=True)
                       if v != OmegaConf.select(defaults, k)]  # fmt: skip
            given = ", ".join(
                f"{k.rsplit('.', 1)[-1]} = {v:g}" for k, v in zip(keys, values, strict=True)
            )
            raise ConfigError(f"{(changed or keys)[0]}: a delay must be ≥ 0 for all t, but "
                              f"{formula} reaches {low:.4g} with {given}")  # fmt: skip


# The ranges of the plant's keys (``plant.<key>``).
RULES = {"g_sign": unit_sign, "history": choice("initial", "zero")}


def check(cfg: DictConfig, defaults: DictConfig) -> None:
    """The plant's physics: every delay τ(t) ≥ 0 (:func:`check_delays`); the book's scalar
    plant (1.14) has one of its nonlinearities ξ (a module's own ``xi`` means its own)."""
    check_delays(cfg, defaults)
    plant = cfg.get("plant")
    if isinstance(plant, DictConfig) and plant.get("name") == "scalar" and "module" not in plant:
        problem = choice(*XI)(plant.xi)
        if problem:
            raise ConfigError(f"plant.xi: expected {problem}, got {plant.xi!r}")
