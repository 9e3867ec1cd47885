"""Chapter 3: RBF-NN AILC of nonparameterized time-delay systems with dead-zone input.

Controller (3.25) with the difference laws (3.26)-(3.27) for the time-varying NN weights and
the mixed law (3.28) for the robust gain β̂ (the weights' law a module of the form (3.26): the
book's :mod:`ailc_cli.components.laws.difference` or one's own), or the adaptive-NN baseline of
§3.5.2 (exp 4; its weights' law a module of the form σ-modification), closed around plant
(3.59) behind the dead zone (2.3) — or behind any actuator
(:func:`ailc_cli.components.actuator.black_box_actuator`: ``actuator=backlash`` puts chapter 4's
hysteresis in front, or a module of one's own). The plant is any plant of the form (3.59)
(:func:`ailc_cli.components.plant.second_order_plant`): the book's, or a module of one's own; the
loop is compiled once per plant, weight law and actuator.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_BLACK_BOX, black_box_actuator
from ailc_cli.components.boundary_layer import ETA, eta_floor, layer_clock, s_error, sat
from ailc_cli.components.clock import blocks
from ailc_cli.components.law import FORM_3_26, FORM_SIGMA, NoParams, learning_law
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
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import (
    above_one,
    choice,
    non_negative,
    null_or_positive,
    open_unit,
    positive,
    unit_sign,
)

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
    "q3": non_negative,
    "sigma_1": non_negative,
    "sigma_2": non_negative,
    "g_sign": unit_sign,
    "nn.xi": rbf_net,
    "nn.psi": rbf_net,
    "epsilon": null_or_positive,  # null: ε as the chapter defines it
}

# Candidate NN inputs, in the order rhs fills them: Z_Ξ = [X, X_d] = [x1, x2, y_d, y_d'] and
# X_Ψ = X = [x1, x2] by default (3.18)-(3.21); a config may pick others (nn.*.inputs).
INPUTS = ["x1", "x2", "y_d", "y_d1", "y_d2", "e1", "e2"]

# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (
        ("aillc_ch3", "adaptive_ch3"),
        "its learning laws (3.26)-(3.28) or the adaptive-NN baseline of §3.5.2 (or a law of "
        "one's own of the form (3.26) or σ-modification)",
    ),
}

STATES = ["x1", "x2", "beta_ode"]  # + W_xi_ode_j, W_psi_ode_j for the adaptive baseline
SIGNALS = [
    "y_d", "y_d1", "y_d2", "e1", "e2", "e_s", "eta", "s", "mu", "v", "u",
    "beta_hat", "xi_out", "psi_out", "W_xi_norm", "W_psi_norm", "x1_tau1", "x2_tau2",
]  # fmt: skip  # + W_xi_1..l_Ξ, W_psi_1..l_Ψ (the weights on the grid, for the next iteration)
SIG = columns(SIGNALS)
_BETA_Y = STATES.index("beta_ode")  # β̂, an ODE state in both laws


class Gains(NamedTuple):
    lam: float
    K: float
    epsilon: float
    eta_min: float  # the floor of η(t) (docs/decisions.md); 0: the book's η
    q1: float
    q2: float
    q3: float
    gamma: float
    Gamma: float
    sigma_1: float
    sigma_2: float
    sign: float  # +1: Ŵ' = Γ[Φ s − σ Ŵ] (derived); −1: Ŵ' = −Γ[Φ s + σ Ŵ] (printed)
    col_xi: int  # first signal column of Ŵ_Ξ, then Ŵ_Ψ
    col_psi: int
    y_xi: int  # first state of Ŵ_Ξ, Ŵ_Ψ (adaptive baseline only)
    y_psi: int


PLANT_FORM = FORM_3_59  # what a plant module must offer (its FORM)
# what a weight-law module must offer (its FORM): (3.26) for (3.26)-(3.27), σ-modification for
# §3.5.2's baseline
LAW_FORM = (FORM_3_26, FORM_SIGMA)
ACTUATOR_FORM = FORM_BLACK_BOX  # what an actuator module must offer (its FORM)
OBSERVER_FORM = observer.FORM_NONE  # no observer: it measures the state it feeds back


class Params(NamedTuple):
    plant: tuple  # the plant's parameters (ailc_cli.components.plant: NNPlant, or a module's own)
    law: tuple  # the weight law's parameters (ailc_cli.components.law)
    mixed: tuple  # the parameters of β̂'s law (3.28) (law.mixed_module's make)
    actuator: (
        tuple  # the actuator's parameters (ailc_cli.components.actuator: DeadZone, Backlash, ...)
    )
    gains: Gains
    xi: RBF  # Φ_Ξ (3.20)
    psi: RBF  # Φ_Ψ (3.21)
    cand: np.ndarray  # scratch: the candidate NN inputs (INPUTS)
    dt: float


def _adaptive_weights(y, dy, sig, y0, col, phi, drive, Gamma, sigma, sign, L) -> float:
    """§3.5.2: Ŵ' = Γ[Φ drive − σ Ŵ] (sign +1) for weights in states y0..; returns ŴᵀΦ. A part
    of the loop (:func:`ailc_cli.engine.loop.loop_of`), with the law's ``rate`` for
    ``adaptive_rate``."""
    out = 0.0
    for j in range(phi.shape[0]):
        w = y[y0 + j]
        dy[y0 + j] = adaptive_rate(w, Gamma, phi[j] * drive, sigma, sign, L)  # noqa: F821
        sig[col + j] = w
        out += w * phi[j]
    return out


@njit(cache=True)
def _norm(sig, col, l) -> float:
    total = 0.0
    for j in range(l):
        total += sig[col + j] * sig[col + j]
    return math.sqrt(total)


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Compiled per combination by :func:`ailc_cli.engine.loop.loop_of`, with the plant's ``accel``
    for ``plant_accel`` (its delays from the loop's clock ``C``), the law's ``weights`` for
    ``weight_law`` and ``law.mixed_module``'s ``rate`` for ``mixed_law`` (or, where ``ADAPTIVE``,
    :func:`_adaptive_weights` with the law's ``rate``: numba drops the branch not taken) and the
    actuator's ``actuate`` for ``actuate``."""
    g = p.gains
    x1, x2, beta = y[0], y[1], y[_BETA_Y]
    yd, yd1, yd2 = Yd[0, 0], Yd[0, 1], Yd[0, 2]  # y_d, ẏ_d, ÿ_d at t
    e1, e2 = x1 - yd, x2 - yd1
    e_s = g.lam * e1 + e2  # e_s = [Λᵀ 1] e
    eta_t = C[ETA]  # η(t) (2.7), floored at eta_min: from the loop's clock
    s = s_error(e_s, eta_t)  # (2.6)
    mu = g.lam * e2 + g.K * e_s - yd2  # μ_k (3.8), as (2.12)
    c = p.cand
    c[0], c[1], c[2], c[3], c[4], c[5], c[6] = x1, x2, yd, yd1, yd2, e1, e2
    phi_xi = evaluate_inputs(p.xi, c)  # Φ_Ξ(X^Ξ) (3.20), X^Ξ = [X, X_d]
    phi_psi = evaluate_inputs(p.psi, c)  # Φ_Ψ(X^Ψ) (3.21), X^Ψ = X
    robust = 1.0 + math.fabs(mu)
    if ADAPTIVE:  # noqa: F821
        # §3.5.2: Ŵ_Ξ' = Γ[Φ_Ξ s − σ1 Ŵ_Ξ],  Ŵ_Ψ' = Γ[s μ Φ_Ψ − σ2 Ŵ_Ψ]  (sign: spec decision)
        xi_out = adaptive_weights(y, dy, sig, g.y_xi, g.col_xi, phi_xi, s, g.Gamma,  # noqa: F821
                                  g.sigma_1, g.sign, p.law)  # fmt: skip
        psi_out = adaptive_weights(y, dy, sig, g.y_psi, g.col_psi, phi_psi, s * mu,  # noqa: F821
                                   g.Gamma, g.sigma_2, g.sign, p.law)  # fmt: skip
        # §3.5.2: β̂' = −γ β̂ + q3 |s|(1 + |μ|)  (as printed: no (1−γ) factor)
        dy[_BETA_Y] = -g.gamma * beta + g.q3 * math.fabs(s) * robust
    else:
        # (3.26): Ŵ_Ξ,k(t) = Ŵ_Ξ,k−1(t) + q1 s_k Φ_Ξ,  Ŵ_Ξ,0 = 0 (or the weight law's own)
        xi_out = weight_law(prev_S, p.dt, t, g.col_xi, g.q1, s, phi_xi, sig, p.law)  # noqa: F821
        # (3.27): Ŵ_Ψ,k(t) = Ŵ_Ψ,k−1(t) + q2 s_k μ_k Φ_Ψ,  Ŵ_Ψ,0 = 0 (or the weight law's own)
        psi_out = weight_law(prev_S, p.dt, t, g.col_psi, g.q2, s * mu, phi_psi, sig,  # noqa: F821
                             p.law)  # fmt: skip
        # (3.28): (1−γ) β̂_k' = −γ β̂_k + γ β̂_{k−1}(t) + q3 |s_k|(1 + |μ_k|),  β̂_0 ≡ 0
        beta_prev = at_time(prev_Y, p.dt, t, _BETA_Y)
        dy[_BETA_Y] = mixed_law(beta, beta_prev, g.gamma, g.q3 * math.fabs(s) * robust,  # noqa: F821
                                p.mixed)  # fmt: skip
    # (3.25): v = −Ŵ_Ξᵀ Φ_Ξ − Ŵ_Ψᵀ Φ_Ψ μ − sat(e_s/η) β̂ (1 + |μ|)
    v = -xi_out - psi_out * mu - sat(e_s / eta_t) * beta * robust
    u = actuate(v, t, C, AT.actuator, z, p.actuator)  # noqa: F821 - u = D(v) (2.3), the hysteresis (4.3), ...
    tau1, tau2 = C[AT.plant], C[AT.plant + 1]  # noqa: F821 - the plant's delays
    x1_tau = delayed(Y, n, p.dt, t, y, t - tau1, 0)
    x2_tau = delayed(Y, n, p.dt, t, y, t - tau2, 1)
    dy[0] = x2  # (3.59)
    dy[1] = plant_accel(t, C, AT.plant, x1, x2, x1_tau, x2_tau, u, noise[0], p.plant)  # noqa: F821
    sig[SIG.y_d], sig[SIG.y_d1], sig[SIG.y_d2] = yd, yd1, yd2
    sig[SIG.e1], sig[SIG.e2], sig[SIG.e_s], sig[SIG.eta], sig[SIG.s] = e1, e2, e_s, eta_t, s
    sig[SIG.mu], sig[SIG.v], sig[SIG.u], sig[SIG.beta_hat] = mu, v, u, beta
    sig[SIG.xi_out], sig[SIG.psi_out] = xi_out, psi_out
    if at_grid(t, n, p.dt):  # the weights' norms: recorded, never read by the loop
        sig[SIG.W_xi_norm] = _norm(sig, g.col_xi, phi_xi.shape[0])
        sig[SIG.W_psi_norm] = _norm(sig, g.col_psi, phi_psi.shape[0])
    sig[SIG.x1_tau1], sig[SIG.x2_tau2] = x1_tau, x2_tau


def _update(z, sig, p):  # pragma: no cover - compiled per actuator by loop_of
    actuator_update(z, sig[SIG.u], sig[SIG.v], p.actuator)  # noqa: F821 - e.g. (u_n, v_n) of (4.3)


def epsilon_of(cfg) -> float:
    """ε of (2.7): the config's ``epsilon``, or λ ε1 + ε2 (§3.5: ε = λ ε1 + ε2)."""
    return float(
        cfg.epsilon if cfg.epsilon is not None else cfg.lam * cfg.epsilon_1 + cfg.epsilon_2
    )


def build(cfg) -> ClosedLoop:
    """The chapter 3 closed loop for a validated config."""
    epsilon = epsilon_of(cfg)
    law = learning_law(cfg)
    adaptive = law.form.offers(FORM_SIGMA)
    if adaptive and "mixed_module" in cfg.law:  # a YAML of one's own: what it names never runs
        raise ConfigError("law.mixed_module: §3.5.2's baseline runs no mixed law (its β̂' = −γβ̂ "
                          "+ q3|s|(1+|μ|) is chapter 3's own); remove the key")  # fmt: skip
    mixed = None if adaptive else learning_law(cfg, "mixed_module")  # β̂ (3.28)
    xi, psi = from_config(cfg.nn.xi, INPUTS), from_config(cfg.nn.psi, INPUTS)
    l_xi, l_psi = xi.centres.shape[0], psi.centres.shape[0]
    w_xi = [f"W_xi_{j}" for j in range(1, l_xi + 1)]
    w_psi = [f"W_psi_{j}" for j in range(1, l_psi + 1)]
    ode = [f"W_xi_ode_{j}" for j in range(1, l_xi + 1)] + [
        f"W_psi_ode_{j}" for j in range(1, l_psi + 1)
    ]  # the baseline's weights as states (their values are also the W_* signals)
    states = STATES + (ode if adaptive else [])
    signals = SIGNALS + w_xi + w_psi
    gains = Gains(
        lam=float(cfg.lam), K=float(cfg.K), epsilon=epsilon, eta_min=eta_floor(cfg),
        q1=0.0 if adaptive else float(cfg.q1), q2=0.0 if adaptive else float(cfg.q2),
        q3=float(cfg.q3), gamma=float(cfg.gamma),
        Gamma=float(cfg.Gamma) if adaptive else 0.0,
        sigma_1=float(cfg.sigma_1) if adaptive else 0.0,
        sigma_2=float(cfg.sigma_2) if adaptive else 0.0,
        sign=(1.0 if cfg.sign == "derived" else -1.0) if adaptive else 1.0,
        col_xi=len(SIGNALS), col_psi=len(SIGNALS) + l_xi,
        y_xi=len(STATES), y_psi=len(STATES) + l_xi,
    )  # fmt: skip
    plant = second_order_plant(cfg)
    actuator = black_box_actuator(cfg.actuator)
    params = Params(
        plant=plant.params, law=law.params, mixed=NoParams() if adaptive else mixed.params,
        actuator=actuator.params,
        gains=gains, xi=xi, psi=psi, cand=np.zeros(len(INPUTS)), dt=float(cfg.dt),
    )  # fmt: skip

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(states))
        y0[:2] = x0
        if previous is not None:
            last = previous.Y[previous.n_valid - 1]
            y0[_BETA_Y] = last[_BETA_Y]  # (3.28): β̂_k(0) = β̂_{k−1}(T); β̂_1(0) = 0
            if adaptive:  # no iteration axis: continue from the last estimates (spec decision)
                y0[len(STATES) :] = last[len(STATES) :]
        return y0, actuator.initial(actuator.params)

    if adaptive:  # the baseline's weights law, in the part that runs it
        laws, injected = law.key, {"adaptive_rate": law.function}
    else:
        laws, injected = f"{law.key}_{mixed.key}", {"weight_law": law.function,
                                                    "mixed_law": mixed.function}  # fmt: skip
    info = {
        "epsilon": epsilon, "b": float(cfg.b), "K": float(cfg.K),
        "end_values": ["beta_hat", "W_xi_norm", "W_psi_norm"],
        "peak_values": ["W_xi_norm", "W_psi_norm", "beta_hat"],
    }  # fmt: skip
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["law_module"] = law.key  # which source ran
    if not adaptive:
        info["mixed_law_module"] = mixed.key
    info["actuator_module"] = actuator.key  # which source ran
    at = blocks(1, plant.n_clock, actuator.n_clock)  # the loop's clock: where each block starts
    return ClosedLoop(
        name="chapter3", states=states, signals=signals, params=params,
        integrate=loop_of("chapter3", f"{plant.key}_{laws}_{actuator.key}", _rhs, _update,
                          parts=(("adaptive_weights", _adaptive_weights),) if adaptive else (),
                          plant_clock=plant.clock, plant_accel=plant.accel, ADAPTIVE=adaptive,
                          **injected,
                          actuate=actuator.actuate, actuator_update=actuator.update,
                          actuator_clock=actuator.clock, clock=layer_clock,
                          clock_size=at.size, AT=at),
        initial=initial, n_plant=2, reference=ref.from_config(cfg.reference), n_noise=1,
        info=info,
    )  # fmt: skip
