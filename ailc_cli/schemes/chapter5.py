"""Chapter 5, §5.3: state-observer AILC of a time-delay system with input saturation.

Observer (5.12), output-feedback controller (5.35), the mixed NN learning laws (5.36)-(5.37) (a
law module of the form (3.28): the book's :mod:`ailc_cli.components.laws.mixed` or one's own),
or the σ-modification adaptive baseline of §5.3.4.2 (exp 3; a law module of the form
σ-modification), closed around plant (5.81)
behind the input saturation (5.3).

Only the output y = x1 (and its delayed values, inside the plant) reaches the observer, the
controller and the laws: :func:`_controller` receives y, the observer state X̂, the driver
filter state and the weights, never x2. The true state is read only by the plant and by the
signals ``z2`` and ``y_err`` that the metrics and the book's figures need.

Every correction of the spec's "§5.3" finding is a switch of its own:

* ``driver``: ``book`` — the printed driver of (5.36), 2 q1 z1 Cᵀ(CCᵀ + δI)^{−1}PB φ(X̂), which
  for n = 2 is 2 q1 z1 P12/(1 + δ) φ(X̂); ``exact`` — 2 q1 ξ φ(X̂) with the driver the Lyapunov
  term 2 zᵀPB Ŵ̃ᵀφ of (5.24) really has, ξ = zᵀPB = P21 z1 + P22 z2, z2 estimated from the
  measured z1 as ẑ2 = [s/(τ_f s + 1) + k1] z1 (z2 = ż1 + k1 z1 by (5.13)).
* ``gamma1``: the book's 0.5, or the corrected 0.99.
* ``eta_min``: the floor of η(t) = max(ε e^{−Kt}, η_min) (both variants 1e-4; 0 = the print).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_5_3, saturation
from ailc_cli.components.boundary_layer import eta, s_error, tanh2_over_s
from ailc_cli.components.clock import blocks, plant_block
from ailc_cli.components.law import FORM_3_28, FORM_SIGMA, learning_law
from ailc_cli.components.plant import FORM_5_81, output_plant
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
    no_update,
)
from ailc_cli.ranges import (
    above_one,
    choice,
    non_negative,
    null_or_non_negative,
    null_or_positive,
    open_unit,
    positive,
)

# The ranges of this controller's keys (the book's symbols, top-level keys of its config).
RULES = {
    "lam": positive,
    "K": positive,
    "b": above_one,
    "epsilon_1": positive,
    "epsilon_2": positive,
    "gamma": open_unit,
    "q1": non_negative,
    "q2": non_negative,
    "nn.xi": rbf_net,
    "nn.phi": rbf_net,
    "u_M": positive,
    "eta_min": null_or_non_negative,
    "gamma1": open_unit,
    "gamma2": open_unit,
    "delta": positive,
    "tau_f": positive,
    "alpha_q": non_negative,
    "alpha_p": non_negative,
    "Gamma_W": positive,
    "delta_W": non_negative,
    "driver": choice("book", "exact"),
    "epsilon": null_or_positive,  # null: ε as the chapter defines it
}

DRIVER_BOOK, DRIVER_EXACT = 0, 1

# Candidate NN inputs, all measured or computed by the controller: φ(X̂) on [x̂1, x̂2] (5.23),
# φ_Ξ on y (5.34).
INPUTS = ["xh1", "xh2", "y"]

# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (
        ("aillc_ch5", "adaptive_ch5"),
        "its learning laws (5.36)-(5.37) or the σ-modification baseline of §5.3.4.2 (or a law "
        "of one's own of the form (3.28) or σ-modification)",
    ),
}

STATES = ["x1", "x2", "xh1", "xh2", "w_f"]  # + W_1..W_l, W2_1..W2_{lΞ+1}
_XH1, _WF = STATES.index("xh1"), STATES.index("w_f")  # X̂ = [x̂1, x̂2], the driver filter
_W0 = len(STATES)  # the weights Ŵ, then Ŵ2, appended by build()
SIGNALS = [
    "y_d", "y_d1", "y_d2", "e1", "e2", "e_s", "eta", "s", "z1", "zhat2", "xi", "Psi",
    "W2phi2", "z2", "v", "u", "saturated", "y_err", "y_tau1", "y_tau2", "alpha1",
    "W_norm", "W2_norm",
]  # fmt: skip
SIG = columns(SIGNALS)


class Gains(NamedTuple):
    lam: float
    K: float
    epsilon: float
    eta_min: float
    b: float
    k1: float  # observer gain K0 = [k1, k2]
    k2: float
    P12: float  # P of (5.9)/(5.11): the driver's entries
    P22: float
    delta: float
    driver: int  # DRIVER_BOOK or DRIVER_EXACT
    tau_f: float  # τ of ẑ2 = [s/(τs+1) + k1] z1
    q1: float
    q2: float
    gamma1: float
    gamma2: float
    Gamma_W: float  # baseline
    delta_W: float
    gamma: float
    u_M: float
    observer_u: int  # 0: observer driven by v (5.12, as printed); 1: by the saturated u
    n_w: int  # l: neurons of φ(X̂)
    n_w2: int  # lΞ + 1: φ2 = [φ_Ξ(y), 1]


class Params(NamedTuple):
    plant: tuple  # the plant's parameters (components.plant: Chapter5Plant, or a module's own)
    law: tuple  # the learning law's parameters (its module's make)
    gains: Gains
    phi: RBF  # φ(X̂) (5.20), (5.23)
    xi: RBF  # φ_Ξ(y) (5.34)
    cand: np.ndarray  # scratch: the candidate NN inputs (INPUTS)
    dt: float


PLANT_FORM = FORM_5_81  # what a plant module must offer (its FORM)
ACTUATOR_FORM = FORM_5_3  # the saturation (5.3), which its controller compensates
OBSERVER_FORM = observer.FORM_5_12  # the state observer (5.12), whose K0 and P it uses
# what a law module must offer (its FORM): (5.36)-(5.37) are of the form (3.28), §5.3.4.2's
# baseline of the form σ-modification
LAW_FORM = (FORM_3_28, FORM_SIGMA)


def _controller(t, Yd, y_out, xh1, xh2, w_f, W, W2, alpha1, p, prev_Y, dW, dW2, out):
    """Observer, controller and learning laws from the *measured* output only: a part of the
    loop (:func:`ailc_cli.engine.loop.loop_of`), compiled per combination as the rhs is.

    ``Yd`` the reference at t (:mod:`ailc_cli.engine.loop`), ``y_out`` is y = x1; ``W``, ``W2`` the
    current weights; ``prev_Y`` the previous iteration's states (for Ŵ_{k−1}(t)). Writes the
    weight derivatives into ``dW``, ``dW2``; returns (v, ẋ̂1, ẋ̂2, ẇ_f) and fills ``out`` with
    [y_d, y_d1, y_d2, e1, e2, e_s, η, s, z1, ẑ2, ξ, Ψ, Ŵ2ᵀφ2].
    """
    g = p.gains
    yd, yd1, yd2 = Yd[0, 0], Yd[0, 1], Yd[0, 2]  # y_d, ẏ_d, ÿ_d at t
    e1, e2 = xh1 - yd, xh2 - yd1  # e = X̂ − X_d (§5.3.2)
    e_s = g.lam * e1 + e2
    eta_t = eta(g.epsilon, g.K, t, g.eta_min)  # (2.7), floored (spec decision)
    s = s_error(e_s, eta_t)  # (2.6)
    z1 = y_out - xh1  # the measurable observer error
    c = p.cand
    c[0], c[1], c[2] = xh1, xh2, y_out
    phi = evaluate_inputs(p.phi, c)  # φ(X̂)
    phi_xi = evaluate_inputs(p.xi, c)  # φ_Ξ(y)
    Psi = 0.0
    for i in range(g.n_w):
        Psi += W[i] * phi[i]  # Ψ = Ŵᵀφ(X̂)  (5.23)
    W2phi2 = W2[g.n_w2 - 1]  # the bias entry of φ2 = [φ_Ξ(y), 1]
    for j in range(g.n_w2 - 1):
        W2phi2 += W2[j] * phi_xi[j]
    # (5.35), n = 2: v = −λ e2 − [λ 1] K0 z1 − K e_s + y_d'' − Ŵᵀφ(X̂) − b Ŵ2ᵀφ2 tanh²(s/η)/s
    v = (-g.lam * e2 - (g.lam * g.k1 + g.k2) * z1 - g.K * e_s + yd2 - Psi
         - g.b * W2phi2 * tanh2_over_s(s, eta_t))  # fmt: skip
    # observer (5.12): X̂' = A X̂ + K0 y + B(Ψ + v),  A = [[−k1, 1], [−k2, 0]]
    v_obs = saturate(v, g.u_M) if g.observer_u == 1 else v  # noqa: F821 - (5.3)
    dxh1 = -g.k1 * xh1 + xh2 + g.k1 * y_out
    dxh2 = -g.k2 * xh1 + g.k2 * y_out + Psi + v_obs
    # ẑ2 = [s/(τs + 1) + k1] z1: w_f = z1/(τs + 1), s/(τs+1) z1 = (z1 − w_f)/τ
    dwf = (z1 - w_f) / g.tau_f
    zhat2 = dwf + g.k1 * z1
    if g.driver == DRIVER_EXACT:
        xi = g.P12 * z1 + g.P22 * zhat2  # ξ = zᵀPB with z2 ≈ ẑ2 (P21 = P12)
    else:
        xi = z1 * g.P12 / (1.0 + g.delta)  # z1 Cᵀ(CCᵀ + δI)^{−1}PB, n = 2 (5.36)
    th = math.tanh(s / eta_t)
    th2 = th * th
    for i in range(g.n_w):
        drive = 2.0 * g.q1 * xi * phi[i]
        if ADAPTIVE:  # noqa: F821 - §5.3.4.2: Ŵ' = Γ_W(2q1 ξ φ(X̂) − δ_W Ŵ)
            dW[i] = adaptive_rate(W[i], g.Gamma_W, drive, g.delta_W, 1.0, p.law)  # noqa: F821
        else:  # (5.36): (1−γ1)Ŵ' = −γ1Ŵ − γ1α1Ŵ + γ1Ŵ_{k−1} + 2q1 ξ φ(X̂)
            prev = at_time(prev_Y, p.dt, t, _W0 + i)
            dW[i] = law_rate(W[i], prev, g.gamma1, drive - g.gamma1 * alpha1 * W[i], p.law)  # noqa: F821
    for j in range(g.n_w2):
        phi2 = phi_xi[j] if j < g.n_w2 - 1 else 1.0
        if ADAPTIVE:  # noqa: F821 - §5.3.4.2: Ŵ2' = q2 s φ2(y) − γ Ŵ2
            dW2[j] = adaptive_rate(W2[j], 1.0, g.q2 * s * phi2, g.gamma, 1.0, p.law)  # noqa: F821
        else:  # (5.37): (1−γ2)Ŵ2' = −γ2Ŵ2 + γ2Ŵ2_{k−1} + q2 b tanh²(s/η) φ2(y)
            prev = at_time(prev_Y, p.dt, t, _W0 + g.n_w + j)
            dW2[j] = law_rate(W2[j], prev, g.gamma2, g.q2 * g.b * th2 * phi2, p.law)  # noqa: F821
    out[SIG.y_d], out[SIG.y_d1], out[SIG.y_d2] = yd, yd1, yd2
    out[SIG.e1], out[SIG.e2], out[SIG.e_s], out[SIG.eta], out[SIG.s] = e1, e2, e_s, eta_t, s
    out[SIG.z1], out[SIG.zhat2], out[SIG.xi], out[SIG.Psi] = z1, zhat2, xi, Psi
    out[SIG.W2phi2] = W2phi2
    return v, dxh1, dxh2, dwf


@njit(cache=True)
def _norm(w) -> float:
    total = 0.0
    for x in w:
        total += x * x
    return math.sqrt(total)


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Compiled per combination by :func:`ailc_cli.engine.loop.loop_of`, with the plant's ``accel``
    for ``plant_accel`` (its delays from the loop's clock ``C``), the saturation's ``saturate`` and
    the law's ``rate`` for ``saturate`` and ``law_rate``, and :func:`_controller` (a part)."""
    g = p.gains
    x1, x2 = y[0], y[1]  # the plant's state; only y = x1 is passed on
    nw, nw2 = g.n_w, g.n_w2
    W = y[_W0 : _W0 + nw]
    W2 = y[_W0 + nw : _W0 + nw + nw2]
    dW = dy[_W0 : _W0 + nw]
    dW2 = dy[_W0 + nw : _W0 + nw + nw2]
    v, dxh1, dxh2, dwf = controller(t, Yd, x1, y[_XH1], y[_XH1 + 1], y[_WF], W, W2,  # noqa: F821
                                    z[0], p, prev_Y, dW, dW2, sig)  # fmt: skip
    dy[_XH1], dy[_XH1 + 1], dy[_WF] = dxh1, dxh2, dwf
    u = saturate(v, g.u_M)  # noqa: F821 - (5.3)
    tau1, tau2 = C[AT.plant], C[AT.plant + 1]  # noqa: F821 - the plant's delays
    y_tau1 = delayed(Y, n, p.dt, t, y, t - tau1, 0)  # y(t − τ1(t))
    y_tau2 = delayed(Y, n, p.dt, t, y, t - tau2, 0)  # y(t − τ2(t))
    dy[0] = x2  # (5.81)
    dy[1] = plant_accel(t, C, AT.plant, x1, x2, y_tau1, y_tau2, u, noise[0], p.plant)  # noqa: F821
    # y_d .. W2phi2 were written by the controller; what follows is for traces and metrics
    sig[SIG.z2] = x2 - y[_XH1 + 1]  # z2: true, unmeasured (traces only)
    sig[SIG.v], sig[SIG.u] = v, u
    sig[SIG.saturated] = 1.0 if math.fabs(v) >= g.u_M else 0.0
    sig[SIG.y_err] = x1 - sig[SIG.y_d]  # y − y_d: the true tracking error
    sig[SIG.y_tau1], sig[SIG.y_tau2], sig[SIG.alpha1] = y_tau1, y_tau2, z[0]
    if at_grid(t, n, p.dt):  # the weights' norms: recorded, never read by the loop
        sig[SIG.W_norm] = _norm(W)
        sig[SIG.W2_norm] = _norm(W2)


def epsilon_of(cfg) -> float:
    """ε of (2.7): the config's ``epsilon``, or λ ε1 + ε2 (§5.3.4: ε = λ ε1 + ε2 = 3)."""
    return float(
        cfg.epsilon if cfg.epsilon is not None else cfg.lam * cfg.epsilon_1 + cfg.epsilon_2
    )


def build(cfg) -> ClosedLoop:
    """The §5.3 closed loop for a validated config."""
    epsilon = epsilon_of(cfg)
    law = learning_law(cfg)
    adaptive = law.form.offers(FORM_SIGMA)
    phi, xi = from_config(cfg.nn.phi, INPUTS), from_config(cfg.nn.xi, INPUTS)
    n_w, n_w2 = phi.centres.shape[0], xi.centres.shape[0] + 1
    states = (STATES + [f"W_{j}" for j in range(1, n_w + 1)]
              + [f"W2_{j}" for j in range(1, n_w2 + 1)])  # fmt: skip
    K0, P, lmi_info = observer.observer_module(cfg).gains(cfg)  # (5.11) or printed
    gains = Gains(
        lam=float(cfg.lam), K=float(cfg.K), epsilon=epsilon, eta_min=float(cfg.eta_min),
        b=float(cfg.b), k1=float(K0[0]), k2=float(K0[1]), P12=float(P[0, 1]),
        P22=float(P[1, 1]), delta=float(cfg.delta),
        driver=DRIVER_EXACT if cfg.driver == "exact" else DRIVER_BOOK, tau_f=float(cfg.tau_f),
        q1=float(cfg.q1), q2=float(cfg.q2), gamma1=float(cfg.gamma1),
        gamma2=float(cfg.gamma2),
        Gamma_W=float(cfg.Gamma_W) if adaptive else 0.0,
        delta_W=float(cfg.delta_W) if adaptive else 0.0,
        gamma=float(cfg.gamma) if adaptive else 0.0,
        u_M=float(cfg.u_M), observer_u=1 if cfg.observer.input == "u" else 0,
        n_w=n_w, n_w2=n_w2,
    )  # fmt: skip
    plant, actuator = output_plant(cfg), saturation(cfg.actuator)
    params = Params(
        plant=plant.params, law=law.params,
        gains=gains, phi=phi, xi=xi, cand=np.zeros(len(INPUTS)), dt=float(cfg.dt),
    )  # fmt: skip
    alpha_q, alpha_p = float(cfg.alpha_q), float(cfg.alpha_p)

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(states))
        y0[:2] = x0
        y0[_XH1 : _XH1 + 2] = x0  # X̂_k(0) = X_k(0): Assumption 5.2, z_k(0) = 0 (spec decision)
        y0[_WF] = 0.0  # w_f(0) = z1(0) = 0
        if previous is not None:  # Ŵ_k(0) = Ŵ_{k−1}(T), Ŵ2_k(0) = Ŵ2_{k−1}(T); baseline: go on
            y0[_W0:] = previous.Y[previous.n_valid - 1, _W0:]
        k = 1 if previous is None else previous.k + 1
        return y0, np.array([alpha_q / k**alpha_p])  # α1 = Δ_k = q/k^p (§5.3.3)

    info = {
        "epsilon": epsilon, "b": float(cfg.b), "K": float(cfg.K), "u_M": float(cfg.u_M),
        "K0": [float(K0[0]), float(K0[1])], "P": P.tolist(), "driver": str(cfg.driver),
        "variant": str(cfg.get("variant_name", "")),
        "end_values": ["W_norm", "W2_norm"], "peak_values": ["W_norm", "W2_norm", "z1"],
        **lmi_info,
    }  # fmt: skip
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["actuator_module"] = actuator.key
    info["law_module"] = law.key
    # TR-BDF2's Jacobian block (fast): the plant and the observer (5.8), whose x̂ the boundary-layer
    # error is formed from
    at = blocks(0, plant.n_clock)  # the loop's clock: where each block starts
    return ClosedLoop(
        name="chapter5", states=states, signals=SIGNALS, params=params,
        integrate=loop_of("chapter5", f"{plant.key}_{law.key}_{actuator.key}", _rhs,
                          no_update.py_func, parts=(("controller", _controller),),
                          clock=plant_block, clock_size=at.size, AT=at, plant_clock=plant.clock,
                          plant_accel=plant.accel,
                          saturate=actuator.saturate, ADAPTIVE=adaptive,
                          **{"adaptive_rate" if adaptive else "law_rate": law.function}),
        initial=initial, n_plant=2,
        fast=("x1", "x2", "xh1", "xh2"), reference=ref.from_config(cfg.reference), n_noise=1,
        info=info,
    )  # fmt: skip
