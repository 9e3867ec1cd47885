"""Chapter 2: parametric AILC with dead-zone input and unknown time-varying delays.

Controller (2.23), learning law (2.24) (a law module of the form (3.26): the book's
:mod:`ailc_cli.components.laws.difference` or one's own), or the σ-modification adaptive
baseline of §2.5.2 (a law module of the form σ-modification:
:mod:`ailc_cli.components.laws.sigma_modification` or one's own), closed around plant (2.56)
behind the dead zone (2.3). The plant is any plant of the form (3.59)
(:func:`ailc_cli.components.plant.second_order_plant`): the book's (2.56), (3.59), (4.59), the
linear test plant (plant=linear), or a module of one's own; the loop is compiled once per
plant's functions.
The gains h1, h2, b of (2.22) are the bounds of Assumption 2.2 for (2.56): on another plant
they are the user's to set.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_2_3, black_box_actuator
from ailc_cli.components.boundary_layer import (
    ETA,
    eta_floor,
    layer_clock,
    s_error,
    tanh2_over_s,
)
from ailc_cli.components.clock import blocks
from ailc_cli.components.law import FORM_3_26, FORM_SIGMA, learning_law
from ailc_cli.components.plant import FORM_3_59, second_order_plant
from ailc_cli.engine import reference as ref
from ailc_cli.engine.loop import (
    ClosedLoop,
    Iteration,
    columns,
    delayed,
    loop_of,
)
from ailc_cli.ranges import above_one, choice, non_negative, null_or_positive, positive

# The ranges of this controller's keys (the book's symbols, top-level keys of its config).
RULES = {
    "lam": positive,
    "K": positive,
    "K1": positive,
    "b": above_one,
    "q": non_negative,
    "epsilon_1": positive,
    "epsilon_2": positive,
    "h1": non_negative,
    "h2": non_negative,
    "Gamma": positive,
    "sigma": non_negative,
    "sign": choice("derived", "printed"),
    "epsilon": null_or_positive,  # null: ε as the chapter defines it
}

# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (
        ("aillc_ch2", "adaptive_ch2"),
        "its learning law (2.24) or the σ-modification baseline of §2.5.2 (or a law of one's own "
        "of the form (3.26) or σ-modification)",
    ),
}

STATES = ["x1", "x2", "beta_ode1", "beta_ode2", "beta_ode3", "beta_ode4"]
SIGNALS = [
    "y_d", "y_d1", "y_d2", "e1", "e2", "e_s", "eta", "s", "mu",
    "Phi1", "Phi2", "Phi3", "Phi4", "beta_hat1", "beta_hat2", "beta_hat3", "beta_hat4",
    "v", "u", "x1_tau", "x2_tau",
]  # fmt: skip
SIG = columns(SIGNALS)
_PHI, _BETA = SIG.Phi1, SIG.beta_hat1  # the first of four
_BETA_Y = STATES.index("beta_ode1")  # the baseline's β̂ (four ODE states)


class Gains(NamedTuple):
    lam: float
    K: float
    K1: float
    b: float
    epsilon: float
    eta_min: float  # the floor of η(t) (docs/decisions.md); 0: the book's η
    h1: float
    h2: float
    q: float
    Gamma: float
    sigma: float
    sign: float  # +1: β̂' = Γ[Φs − σβ̂] (derived); −1: β̂' = −Γ[Φs + σβ̂] (printed)


PLANT_FORM = FORM_3_59  # what a plant module must offer (its FORM)
ACTUATOR_FORM = FORM_2_3  # the dead zone (2.3), which its controller (2.23) compensates
OBSERVER_FORM = observer.FORM_NONE  # no observer: it measures the state it feeds back
# what a law module of β̂ must offer (its FORM): (2.24) is of the form (3.26), §2.5.2's baseline
# of the form σ-modification
LAW_FORM = (FORM_3_26, FORM_SIGMA)


class Params(NamedTuple):
    plant: tuple  # the plant's parameters (components.plant: Chapter2Plant, NNPlant, a module's)
    actuator: tuple  # the dead zone's parameters (its module's make)
    law: tuple  # the learning law's parameters (its module's make)
    gains: Gains
    dt: float


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Compiled per combination by :func:`ailc_cli.engine.loop.loop_of`, with the plant's ``accel``
    for ``plant_accel`` (its delays from the loop's clock ``C``), the law's ``weights`` for
    ``weight_law`` (or, where ``ADAPTIVE``, its ``rate`` for ``adaptive_rate``: numba drops the
    branch not taken) and the actuator's ``actuate`` for ``actuate``."""
    g = p.gains
    x1, x2 = y[0], y[1]
    yd, yd1, yd2 = Yd[0, 0], Yd[0, 1], Yd[0, 2]  # y_d, ẏ_d, ÿ_d at t
    e1, e2 = x1 - yd, x2 - yd1
    e_s = g.lam * e1 + e2  # e_s = [Λᵀ 1] e
    eta_t = C[ETA]  # η(t) (2.7), floored at eta_min: from the loop's clock
    s = s_error(e_s, eta_t)  # (2.6)
    mu = g.lam * e2 + g.K * e_s - yd2  # μ (2.12)
    w = 0.5 * g.b * tanh2_over_s(s, eta_t) * (e1 * e1 + e2 * e2)  # (b/2s) tanh²(s/η) ‖e‖²
    sig[_PHI] = 1.0  # Φ (2.22)
    sig[_PHI + 1] = mu + w * g.h1 * g.h1
    sig[_PHI + 2] = s
    sig[_PHI + 3] = w * g.h2 * g.h2
    if ADAPTIVE:  # noqa: F821 - §2.5.2: β̂' = Γ[Φ s − σ β̂] (or the law module's own)
        for i in range(4):
            beta = y[_BETA_Y + i]
            drive = sig[_PHI + i] * s
            dy[_BETA_Y + i] = adaptive_rate(beta, g.Gamma, drive, g.sigma, g.sign, p.law)  # noqa: F821
            sig[_BETA + i] = beta
    else:  # (2.24): β̂_k(t) = β̂_{k−1}(t) + q s Φ (or the law module's own)
        weight_law(prev_S, p.dt, t, _BETA, g.q, s, sig[_PHI : _PHI + 4], sig, p.law)  # noqa: F821
        for i in range(4):
            dy[_BETA_Y + i] = 0.0
    v = -g.K1 * s  # (2.23): v = −β̂ᵀΦ − K1 s
    for i in range(4):
        v -= sig[_BETA + i] * sig[_PHI + i]
    u = actuate(v, t, C, AT.actuator, z, p.actuator)  # noqa: F821 - u = D(v) (2.3)
    tau1, tau2 = C[AT.plant], C[AT.plant + 1]  # noqa: F821 - the plant's delays - (2.56): τ1 = τ2 = τ(t)
    x1_tau = delayed(Y, n, p.dt, t, y, t - tau1, 0)
    x2_tau = delayed(Y, n, p.dt, t, y, t - tau2, 1)
    dy[0] = x2  # (2.56)
    dy[1] = plant_accel(t, C, AT.plant, x1, x2, x1_tau, x2_tau, u, noise[0], p.plant)  # noqa: F821
    sig[SIG.y_d], sig[SIG.y_d1], sig[SIG.y_d2] = yd, yd1, yd2
    sig[SIG.e1], sig[SIG.e2], sig[SIG.e_s], sig[SIG.eta], sig[SIG.s] = e1, e2, e_s, eta_t, s
    sig[SIG.mu], sig[SIG.v], sig[SIG.u], sig[SIG.x1_tau], sig[SIG.x2_tau] = mu, v, u, x1_tau, x2_tau


def _update(z, sig, p):  # pragma: no cover - compiled per actuator by loop_of
    actuator_update(z, sig[SIG.u], sig[SIG.v], p.actuator)  # noqa: F821 - the dead zone: none


def build(cfg) -> ClosedLoop:
    """The chapter 2 closed loop for a validated config."""
    epsilon = cfg.epsilon if cfg.epsilon is not None else cfg.lam * cfg.epsilon_1 + cfg.epsilon_2
    law = learning_law(cfg)
    adaptive = law.form.offers(FORM_SIGMA)
    gains = Gains(
        lam=float(cfg.lam), K=float(cfg.K), K1=float(cfg.K1), b=float(cfg.b),
        epsilon=float(epsilon), eta_min=eta_floor(cfg), h1=float(cfg.h1), h2=float(cfg.h2),
        q=0.0 if adaptive else float(cfg.q),
        Gamma=float(cfg.Gamma) if adaptive else 0.0,
        sigma=float(cfg.sigma) if adaptive else 0.0,
        sign=(1.0 if cfg.sign == "derived" else -1.0) if adaptive else 1.0,
    )  # fmt: skip
    plant, actuator = second_order_plant(cfg), black_box_actuator(cfg.actuator)
    params = Params(
        plant=plant.params,
        actuator=actuator.params,
        law=law.params,
        gains=gains,
        dt=float(cfg.dt),
    )  # fmt: skip

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(STATES))
        y0[:2] = x0
        if adaptive and previous is not None:  # no iteration axis: continue from the last estimate
            y0[_BETA_Y:] = previous.Y[previous.n_valid - 1, _BETA_Y:]
        return y0, actuator.initial(actuator.params)

    info = {"epsilon": epsilon, "b": float(cfg.b), "K": float(cfg.K)}
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["actuator_module"] = actuator.key
    info["law_module"] = law.key
    at = blocks(1, plant.n_clock, actuator.n_clock)  # the loop's clock: where each block starts
    return ClosedLoop(
        name="chapter2", states=STATES, signals=SIGNALS, params=params,
        integrate=loop_of("chapter2", f"{plant.key}_{law.key}_{actuator.key}", _rhs, _update,
                          plant_clock=plant.clock, plant_accel=plant.accel, ADAPTIVE=adaptive,
                          **{"adaptive_rate" if adaptive else "weight_law": law.function},
                          actuate=actuator.actuate, actuator_update=actuator.update,
                          actuator_clock=actuator.clock, clock=layer_clock,
                          clock_size=at.size, AT=at),
        initial=initial, n_plant=2, reference=ref.from_config(cfg.reference), n_noise=1,
        info=info,
    )  # fmt: skip
