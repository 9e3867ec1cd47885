"""Chapter 4: Nussbaum-gain NN AILC with unknown control direction and backlash-like hysteresis.

Controller (4.30) — v = N(ζ) α, ζ' = s α, ζ_k(0) = ζ_{k−1}(T), α = k1 s + Ŵᵀφ(Z) + sat(e_s/η) ε̂
— with the difference law (4.31) for the time-varying NN weight (a weight-law module of the form
(3.26): the book's :mod:`ailc_cli.components.laws.difference` or one's own) and the mixed law
(4.32) for ε̂, or the Nussbaum adaptive-NN baseline of §4.5.2 (exp 4; its weights' law a module
of the form σ-modification), closed around plant (4.59) behind the
backlash-like hysteresis (4.3) (or any actuator:
:func:`ailc_cli.components.actuator.black_box_actuator`,
the dead zone (2.3) or a module of one's own). ``g_sign``
multiplies the plant's control gain; the controller never sees it. The plant is any plant of the
form (3.59) (:func:`ailc_cli.components.plant.second_order_plant`): the book's (2.56), (3.59),
(4.59), the linear test plant (plant=linear), or a module of one's own; the loop is compiled
once per plant and actuator.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_BLACK_BOX, black_box_actuator
from ailc_cli.components.boundary_layer import ETA, eta_floor, layer_clock, s_error, sat
from ailc_cli.components.clock import blocks
from ailc_cli.components.law import FORM_3_26, FORM_SIGMA, learning_law
from ailc_cli.components.nussbaum import kind_of, nussbaum, nussbaum_kind
from ailc_cli.components.plant import FORM_3_59, second_order_plant
from ailc_cli.components.rbf import RBF, evaluate_inputs, from_config, rbf_net
from ailc_cli.engine import reference as ref
from ailc_cli.engine.loop import (
    ClosedLoop,
    Iteration,
    at_grid,
    at_time,
    columns,
    delayed,
    loop_of,
)
from ailc_cli.ranges import (
    above_one,
    choice,
    non_negative,
    null_or_positive,
    open_unit,
    positive,
    unit_sign,
)
from ailc_cli.schemes.chapter3 import epsilon_of

# The ranges of this controller's keys (the book's symbols, top-level keys of its config).
RULES = {
    "lam": positive,
    "K": positive,
    "b": above_one,
    "epsilon_1": positive,
    "epsilon_2": positive,
    "Gamma": positive,
    "gamma": open_unit,
    "sign": choice("derived", "printed"),
    "q1": non_negative,
    "q2": non_negative,
    "k1": positive,
    "sigma_W": non_negative,
    "g_sign": unit_sign,
    "nussbaum": nussbaum_kind,
    "nn.phi": rbf_net,
    "epsilon": null_or_positive,  # null: ε as the chapter defines it
}

# Candidate NN inputs, in the order rhs fills them: Z = [X, X_d, y_d^(n)] (4.28) by default.
INPUTS = ["x1", "x2", "y_d", "y_d1", "y_d2", "e1", "e2"]

# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (
        ("aillc_ch4", "adaptive_ch4"),
        "its learning laws (4.31)-(4.32) or the adaptive-NN baseline of §4.5.2 (or a law of "
        "one's own of the form (3.26) or σ-modification)",
    ),
}

STATES = ["x1", "x2", "eps_ode", "zeta_ode"]  # + W_ode_j for the adaptive baseline
SIGNALS = [
    "y_d", "y_d1", "y_d2", "e1", "e2", "e_s", "eta", "s", "alpha", "zeta", "N_zeta", "v", "u",
    "eps_hat", "W_out", "W_norm", "x1_tau1", "x2_tau2",
]  # fmt: skip  # + W_1..l (the weights on the grid, for the next iteration)
SIG = columns(SIGNALS)
_EPS_Y, _ZETA_Y = STATES.index("eps_ode"), STATES.index("zeta_ode")  # ε̂, ζ: ODE states


class Gains(NamedTuple):
    lam: float
    K: float
    epsilon: float
    eta_min: float  # the floor of η(t) (docs/decisions.md); 0: the book's η
    k1: float
    q1: float
    q2: float
    gamma: float
    Gamma: float
    sigma_W: float
    sign: float  # +1: Ŵ' = Γ[φ s − σ_W Ŵ] (derived); −1: Ŵ' = −Γ[φ s + σ_W Ŵ] (printed)
    nussbaum: int  # which N(ζ) (ailc_cli.components.nussbaum)
    col_w: int  # first signal column of Ŵ
    y_w: int  # first state of Ŵ (adaptive baseline only)


PLANT_FORM = FORM_3_59  # what a plant module must offer (its FORM)
ACTUATOR_FORM = FORM_BLACK_BOX  # what an actuator module must offer (its FORM)
OBSERVER_FORM = observer.FORM_NONE  # no observer: it measures the state it feeds back
# what a weight-law module must offer (its FORM): (4.31) is of the form (3.26), §4.5.2's baseline
# of the form σ-modification
LAW_FORM = (FORM_3_26, FORM_SIGMA)


class Params(NamedTuple):
    plant: tuple  # the plant's parameters (components.plant: NNPlant, Chapter2Plant, a module's)
    actuator: tuple  # the actuator's parameters (components.actuator: DeadZone, Backlash, ...)
    law: tuple  # the weight law's parameters (its module's make)
    mixed: tuple  # the parameters of ε̂'s law (4.32) (law.mixed_module's make)
    gains: Gains
    net: RBF  # φ(Z) (4.28)
    cand: np.ndarray  # scratch: the candidate NN inputs (INPUTS)
    dt: float


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Compiled per combination by :func:`ailc_cli.engine.loop.loop_of`, with the plant's ``accel``
    for ``plant_accel`` (its delays from the loop's clock ``C``), the law's ``weights`` for
    ``weight_law`` (or, where ``ADAPTIVE``, its ``rate`` for ``adaptive_rate``: numba drops the
    branch not taken), ``law.mixed_module``'s ``rate`` for ``mixed_law``, and the actuator's
    ``actuate`` and ``update`` for ``actuate`` and ``actuator_update``."""
    g = p.gains
    x1, x2, eps_hat, zeta = y[0], y[1], y[_EPS_Y], y[_ZETA_Y]
    yd, yd1, yd2 = Yd[0, 0], Yd[0, 1], Yd[0, 2]  # y_d, ẏ_d, ÿ_d at t
    e1, e2 = x1 - yd, x2 - yd1
    e_s = g.lam * e1 + e2  # e_s = [Λᵀ 1] e
    eta_t = C[ETA]  # η(t) (2.7), floored at eta_min: from the loop's clock
    s = s_error(e_s, eta_t)  # (2.6)
    c = p.cand
    c[0], c[1], c[2], c[3], c[4], c[5], c[6] = x1, x2, yd, yd1, yd2, e1, e2
    phi = evaluate_inputs(p.net, c)  # φ(Z) (4.28), Z = [X, X_d, y_d^(n)]
    l = phi.shape[0]
    if ADAPTIVE:  # noqa: F821
        # §4.5.2: Ŵ' = Γ[φ s − σ_W Ŵ]  (sign: spec decision), Ŵ(0) = 0
        w_out = 0.0
        for j in range(l):
            w = y[g.y_w + j]
            dy[g.y_w + j] = adaptive_rate(w, g.Gamma, phi[j] * s, g.sigma_W, g.sign,  # noqa: F821
                                          p.law)  # fmt: skip
            sig[g.col_w + j] = w
            w_out += w * phi[j]
        # §4.5.2: (1−γ) ε̂' = −γ ε̂ + q2 |s|  (the mixed law with no previous iteration)
        dy[_EPS_Y] = mixed_law(eps_hat, 0.0, g.gamma, g.q2 * math.fabs(s), p.mixed)  # noqa: F821
    else:
        # (4.31): Ŵ_k(t) = Ŵ_{k−1}(t) + q1 s_k φ(Z_k),  Ŵ_0 = 0 (or the weight law's own)
        w_out = weight_law(prev_S, p.dt, t, g.col_w, g.q1, s, phi, sig, p.law)  # noqa: F821
        # (4.32): (1−γ) ε̂_k' = −γ ε̂_k + γ ε̂_{k−1}(t) + q2 |s_k|,  ε̂_k(0) = ε̂_{k−1}(T), ε̂_0 ≡ 0
        eps_prev = at_time(prev_Y, p.dt, t, _EPS_Y)
        dy[_EPS_Y] = mixed_law(eps_hat, eps_prev, g.gamma, g.q2 * math.fabs(s), p.mixed)  # noqa: F821
    # (4.30): α_k = k1 s_k + Ŵ_kᵀ φ(Z_k) + sat(e_s/η) ε̂_k,  v_k = N(ζ_k) α_k,  ζ_k' = s_k α_k
    alpha = g.k1 * s + w_out + sat(e_s / eta_t) * eps_hat
    n_zeta = nussbaum(g.nussbaum, zeta)
    v = n_zeta * alpha
    dy[_ZETA_Y] = s * alpha
    u = actuate(v, t, C, AT.actuator, z, p.actuator)  # noqa: F821 - the hysteresis (4.3), the dead zone (2.3), ...
    tau1, tau2 = C[AT.plant], C[AT.plant + 1]  # noqa: F821 - the plant's delays
    x1_tau = delayed(Y, n, p.dt, t, y, t - tau1, 0)
    x2_tau = delayed(Y, n, p.dt, t, y, t - tau2, 1)
    dy[0] = x2  # (4.59)
    dy[1] = plant_accel(t, C, AT.plant, x1, x2, x1_tau, x2_tau, u, noise[0], p.plant)  # noqa: F821
    if at_grid(t, n, p.dt):  # Ŵ's norm: recorded, never read by the loop
        norm = 0.0
        for j in range(l):
            norm += sig[g.col_w + j] * sig[g.col_w + j]
        sig[SIG.W_norm] = math.sqrt(norm)
    sig[SIG.y_d], sig[SIG.y_d1], sig[SIG.y_d2] = yd, yd1, yd2
    sig[SIG.e1], sig[SIG.e2], sig[SIG.e_s], sig[SIG.eta], sig[SIG.s] = e1, e2, e_s, eta_t, s
    sig[SIG.alpha], sig[SIG.zeta], sig[SIG.N_zeta], sig[SIG.v], sig[SIG.u] = (
        alpha, zeta, n_zeta, v, u)  # fmt: skip
    sig[SIG.eps_hat], sig[SIG.W_out] = eps_hat, w_out
    sig[SIG.x1_tau1], sig[SIG.x2_tau2] = x1_tau, x2_tau


def _update(z, sig, p):  # pragma: no cover - compiled per actuator by loop_of
    actuator_update(z, sig[SIG.u], sig[SIG.v], p.actuator)  # noqa: F821 - e.g. (u_n, v_n) of (4.3)


def build(cfg) -> ClosedLoop:
    """The chapter 4 closed loop for a validated config."""
    epsilon = epsilon_of(cfg)
    law, mixed = learning_law(cfg), learning_law(cfg, "mixed_module")  # Ŵ (4.31); ε̂ (4.32)
    adaptive = law.form.offers(FORM_SIGMA)
    net = from_config(cfg.nn.phi, INPUTS)
    l = net.centres.shape[0]
    w_names = [f"W_{j}" for j in range(1, l + 1)]
    ode = [f"W_ode_{j}" for j in range(1, l + 1)]  # the baseline's weights as states
    states = STATES + (ode if adaptive else [])
    signals = SIGNALS + w_names
    gains = Gains(
        lam=float(cfg.lam), K=float(cfg.K), epsilon=epsilon, eta_min=eta_floor(cfg),
        k1=float(cfg.k1),
        q1=0.0 if adaptive else float(cfg.q1), q2=float(cfg.q2), gamma=float(cfg.gamma),
        Gamma=float(cfg.Gamma) if adaptive else 0.0,
        sigma_W=float(cfg.sigma_W) if adaptive else 0.0,
        sign=(1.0 if cfg.sign == "derived" else -1.0) if adaptive else 1.0,
        nussbaum=kind_of(cfg.nussbaum), col_w=len(SIGNALS), y_w=len(STATES),
    )  # fmt: skip
    plant, actuator = second_order_plant(cfg), black_box_actuator(cfg.actuator)
    params = Params(
        plant=plant.params, actuator=actuator.params, law=law.params, mixed=mixed.params,
        gains=gains, net=net, cand=np.zeros(len(INPUTS)), dt=float(cfg.dt),
    )  # fmt: skip
    zeta0 = float(cfg.zeta0)

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(states))
        y0[:2] = x0
        if previous is None:
            y0[_ZETA_Y] = zeta0  # ζ_1(0) (the book: 0)
        else:
            last = previous.Y[previous.n_valid - 1]
            y0[_ZETA_Y] = last[_ZETA_Y]  # (4.30): ζ_k(0) = ζ_{k−1}(T)
            y0[_EPS_Y] = last[_EPS_Y]  # (4.32): ε̂_k(0) = ε̂_{k−1}(T); ε̂_1(0) = 0
            if adaptive:  # no iteration axis: continue from the last estimates (spec decision)
                y0[len(STATES) :] = last[len(STATES) :]
        return y0, actuator.initial(actuator.params)

    info = {
        "epsilon": epsilon, "b": float(cfg.b), "K": float(cfg.K),
        "end_values": ["zeta", "N_zeta", "eps_hat", "W_norm"],
        "change_values": ["zeta"],
        "peak_values": ["W_norm", "zeta"],
    }  # fmt: skip
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["actuator_module"] = actuator.key  # which source ran
    info["law_module"], info["mixed_law_module"] = law.key, mixed.key
    at = blocks(1, plant.n_clock, actuator.n_clock)  # the loop's clock: where each block starts
    return ClosedLoop(
        name="chapter4", states=states, signals=signals, params=params,
        integrate=loop_of("chapter4", f"{plant.key}_{law.key}_{mixed.key}_{actuator.key}", _rhs,
                          _update, mixed_law=mixed.function,
                          plant_clock=plant.clock, plant_accel=plant.accel, ADAPTIVE=adaptive,
                          **{"adaptive_rate" if adaptive else "weight_law": law.function},
                          actuate=actuator.actuate, actuator_update=actuator.update,
                          actuator_clock=actuator.clock, clock=layer_clock,
                          clock_size=at.size, AT=at),
        initial=initial, n_plant=2, reference=ref.from_config(cfg.reference), n_noise=1,
        info=info,
    )  # fmt: skip
