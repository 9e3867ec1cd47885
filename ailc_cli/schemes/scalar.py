"""Chapter 1: the adaptive-learning examples of §1.2.2 on the scalar plant (1.14).

Plant (1.14): ẋ_k = θ(t) ξ(x_k) + u_k, any plant of that form
(:func:`ailc_cli.components.plant.scalar_plant`):
the book's, θ(t) = θ0 + θ1 sin(ω_θ t) and ξ(x) = x² or x sin x (the book names both ξ examples;
θ, x_r, T and x0 are not given: conf/plant/scalar.yaml, conf/scalar.yaml), or a module of one's
own; the loop is compiled once per plant's functions.
Controller (1.15) for every law: u_k = −K e_k + ẋ_r − θ̂_k ξ(x_k), e_k = x_k − x_r. The book gives
no other controller for French's or Qu's law, so the laws differ only in how θ̂_k is learned:

* ``french`` (1.8)+(1.10): θ̂_k' = q ξ(x) e_k, θ̂_k(0) = θ̂_{k−1}(T), θ̂_1(0) = 0 — differential;
* ``qu`` (1.11): θ̂_k(t) = θ̂_{k−1}(t) + q ξ(x) e_k(t), θ̂_0 ≡ 0 — difference;
* ``xu`` (1.15)-(1.16): Xu's controller with the difference law (1.16) — the same loop as ``qu``
  here, since (1.16) is (1.11) with θ̂_0 ≡ 0 stated;
* ``chien`` (1.20): (1−γ) θ̂_k' = −γ θ̂_k + γ θ̂_{k−1}(t) + q ξ(x) e_k, θ̂_k(0) = θ̂_{k−1}(T), for
  0 ≤ γ < 1 (an ODE state); at γ = 1 the left side vanishes and (1.20) is the algebraic
  θ̂_k = θ̂_{k−1}(t) + q ξ e_k, solved as such. γ = 0 is (1.8), γ = 1 is (1.11).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_NONE
from ailc_cli.components.extension import made, source_key
from ailc_cli.components.law import FORM_1_8, law_module
from ailc_cli.components.plant import FORM_1_14, scalar_plant
from ailc_cli.engine import reference as ref
from ailc_cli.engine.loop import ClosedLoop, Iteration, at_time, columns, loop_of, no_update
from ailc_cli.ranges import is_number, non_negative, positive

# The ranges of this controller's keys (the book's symbols, top-level keys of its config).
RULES = {
    "K": positive,
    "q": non_negative,
}


def _closed_unit(v) -> str | None:
    return None if is_number(v) and 0 <= v <= 1 else "a number in [0, 1] (1.20)"


# The keys a law ranges its own way, by law: Chien's γ ∈ [0, 1] (1.20) (the mixed laws need
# 0 < γ < 1).
LAW_RULES = {"chien": {"gamma": _closed_unit}}

# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (("french", "qu", "xu", "chien"), "a law of §1.2.2 (1.8)-(1.20)"),
}

STATES = ["x1", "theta_ode"]
SIGNALS = ["y_d", "y_d1", "e1", "theta", "theta_hat", "xi", "v", "u"]
SIG = columns(SIGNALS)


PLANT_FORM = FORM_1_14  # what a plant module must offer (its FORM)
ACTUATOR_FORM = FORM_NONE  # u = v: the controller's output is the plant's input
OBSERVER_FORM = observer.FORM_NONE  # no observer: it measures the state it feeds back
LAW_FORM = FORM_1_8  # what a law module must offer (its FORM): θ̂_k(t) and its rate


class Params(NamedTuple):
    plant: tuple  # the plant's parameters (ailc_cli.components.plant: Scalar, or a module's own)
    K: float
    q: float
    law: tuple  # the law's parameters (its module's make: Chien's γ)
    dt: float


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Compiled per plant and law by :func:`ailc_cli.engine.loop.loop_of`, with the plant's
    ``theta`` and ``xi`` for ``plant_theta`` and ``plant_xi`` and the law's ``estimate`` for
    ``law_estimate``."""
    x, th_ode = y[0], y[1]
    xr, xr1 = Yd[0, 0], Yd[0, 1]  # x_r, ẋ_r at t
    e = x - xr  # e_k = x_k − x_r (§1.2.2)
    xi = plant_xi(x, p.plant)  # noqa: F821 - ξ(x): known to the controller
    theta = plant_theta(t, p.plant)  # noqa: F821 - θ(t): the plant's only
    prev = at_time(prev_S, p.dt, t, SIG.theta_hat)  # θ̂_{k−1}(t), θ̂_0 ≡ 0
    # θ̂_k(t) by the law's module: (1.8), (1.11)/(1.16) or (1.20), or one's own
    th, dy[1] = law_estimate(th_ode, prev, p.q, xi, e, p.law)  # noqa: F821
    u = -p.K * e + xr1 - th * xi  # (1.15)
    dy[0] = theta * xi + u  # (1.14)
    sig[SIG.y_d], sig[SIG.y_d1], sig[SIG.e1], sig[SIG.theta] = xr, xr1, e, theta
    sig[SIG.theta_hat], sig[SIG.xi], sig[SIG.v], sig[SIG.u] = th, xi, u, u


def build(cfg) -> ClosedLoop:
    """The (1.14) closed loop for a validated config."""
    law = law_module(str(cfg.law.module))
    plant = scalar_plant(cfg)
    params = Params(
        plant=plant.params, K=float(cfg.K), q=float(cfg.q), law=made(law, cfg),
        dt=float(cfg.dt),
    )  # fmt: skip

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(STATES))
        y0[0] = x0[0]
        if previous is not None:  # (1.10): θ̂_k(0) = θ̂_{k−1}(T); θ̂_1(0) = 0
            y0[1] = previous.S[previous.n_valid - 1, SIG.theta_hat]
        return y0, np.zeros(1)

    info = {"law": str(cfg.law.name), "end_values": ["theta_hat"], "peak_values": ["theta_hat"]}
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["law_module"] = source_key(law)
    return ClosedLoop(
        name="scalar", states=STATES, signals=SIGNALS, params=params,
        integrate=loop_of("scalar", f"{plant.key}_{info['law_module']}", _rhs, no_update.py_func,
                          plant_theta=plant.theta, plant_xi=plant.xi, law_estimate=law.estimate),
        initial=initial, n_plant=1, reference=ref.from_config(cfg.reference), info=info,
    )  # fmt: skip
