"""Chapter 5, §5.4: error-observer AILC of a time-delay system (known delays, no saturation).

Error observer (5.87), filtered error (5.90), regressor filters L(s), control (5.94)-(5.97)
and the learning laws (5.98)-(5.100), closed around plant (5.81) (u enters directly).

n = 2 throughout (the plant (5.81) is second order), so L(s) = α0/(s + λ)^{n−1} = α0/(s + λ).

Realisations (none differentiates a measured signal):

* observer (5.87): ẑ' = A_c ẑ + K_o(z1 − ẑ1), A_c = A − B K_cᵀ, z1 = y − y_d measured;
* e_a of (5.90)-(5.91), e_a = α0(s + λ)/(s + K_a) e1, as e_a = α0 e1 + w,
  w' = −K_a w + α0(λ − K_a) e1; w(0) = −α0 e1(0) gives e_a(0) = 0 as (5.90) prints (``w0=ea0``),
  ``w0=zero`` starts the filter at rest instead (then e_a(0) = α0 e1(0));
* ξ_f = L(s) φ_f(X̂), ξ_h = L(s) φ_h(y_τ): ξ' = −λ ξ + α0 φ, ξ(0) = 0 every iteration;
* u_r = −(1/L(s)) r of (5.97) with the improper 1/L(s) = (s + λ)/α0 replaced by
  (s + λ)/(α0(τ_f s + 1)): r_f' = (r − r_f)/τ_f, u_r = −[(r − r_f)/τ_f + λ r_f]/α0, r_f(0) = 0.

r of (5.97): ``r_form=printed`` is r = e_a β̂ tanh(e_a β̂/Δ_k), as printed (never negative for
β̂ ≥ 0); ``r_form=needed`` is r = β̂ tanh(e_a β̂/Δ_k), the term the Lyapunov step (5.101) uses.
Δ_k = q/k^p (Property 5.1) is the loop's discrete state, set per iteration by ``initial``.

Laws: Ŵ_f mixed (5.98) and β̂ mixed (5.100) are ODE states starting from the previous end
values; Ŵ_h of (5.99) is of difference type, Ŵ_h,k(t) = Ŵ_h,k−1(t) + q2 e_a ξ_h, kept in the
signal columns ``Wh_j`` so that the next iteration reads it from this one's trace.

The Q-filter (``qfilter.cutoff``, rad/s; null = off) acts between iterations: ``initial`` of
iteration k+1 replaces the Ŵ_h columns of iteration k's in-memory signal trace (``previous.S``)
by their zero-phase low-pass filtered copy (scipy.signal.filtfilt of a Butterworth of order
``qfilter.order``), so the difference law reads Q[Ŵ_h,k](t). The traces.h5 file keeps the
unfiltered Ŵ_h (it is written before the next iteration starts); in memory (``simulate``) the
iteration's ``Wh_j`` columns hold the filtered trace once the next iteration has started.

Only the output y (and its delayed values y(t − τ1(t)), y(t − τ2(t))) reaches observer,
controller and laws: :func:`_controller` receives y, y_τ1, y_τ2 and the controller's own states,
never x2. The true x2 is read only by the plant and by the trace signal ``z2``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_NONE
from ailc_cli.components.clock import blocks, plant_block
from ailc_cli.components.law import FORM_3_26, check_cutoff, learning_law, q_filter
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
    choice,
    count,
    gain_pair,
    non_negative,
    null_or_positive,
    open_unit,
    positive,
)

# The ranges of this controller's keys (the book's symbols, top-level keys of its config).
RULES = {
    "lam": positive,
    "q1": non_negative,
    "q2": non_negative,
    "q3": non_negative,
    "gamma1": open_unit,
    "gamma2": open_unit,
    "tau_f": positive,
    "K_c": gain_pair,
    "K_a": positive,
    "alpha0": positive,
    "Delta_q": positive,
    "Delta_p": non_negative,
    "w0": choice("ea0", "zero"),
    "zhat0": choice("zero", "measured"),
    "r_form": choice("printed", "needed"),
    "qfilter.cutoff": null_or_positive,
    "qfilter.order": count,
    "nn.phi_f": rbf_net,
    "nn.phi_h": rbf_net,
}


def check(cfg) -> None:
    """The corrected variant's Q-filter: its cutoff below the Nyquist frequency."""
    check_cutoff(cfg)


R_PRINTED, R_NEEDED = 0, 1

# Candidate NN inputs, all computed from y by the controller: X̂ = ẑ + X_d, and y_τ.
INPUTS = ["xh1", "xh2", "y_tau1", "y_tau2"]

# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (
        ("aillc_ch5_error",),
        "its learning laws (5.98)-(5.100) (or a law of Ŵ_h of one's own of the form (3.26))",
    ),
}

STATES = ["x1", "x2", "zh1", "zh2", "w", "r_f", "beta"]  # + xi_f_j, xi_h_j, Wf_j
_ZH1, _W, _RF, _BETA = (STATES.index(s) for s in ("zh1", "w", "r_f", "beta"))
_XI0 = len(STATES)  # ξ_f, ξ_h and Ŵ_f, appended by build()
SIGNALS = [
    "y_d", "y_d1", "y_d2", "z1", "e1", "e_a", "xh1", "xh2", "r", "u_c", "u_r", "u",
    "Wf_phi", "Wh_phi", "Delta", "z2", "e2", "y_tau1", "y_tau2", "Wf_norm", "Wh_norm", "beta_hat",
]  # fmt: skip
# + Wh_1..Wh_lh: the difference-type Ŵ_h,k(t) of (5.99), appended by build()
_N_SIG = len(SIGNALS)
SIG = columns(SIGNALS)


class Gains(NamedTuple):
    kc1: float  # K_c = [k_c1, k_c2]: A_c = A − B K_cᵀ
    kc2: float
    ko1: float  # K_o = [k_o1, k_o2]
    ko2: float
    lam: float  # λ of H(s) = 1/(s + λ)², L(s) = α0/(s + λ)
    K_a: float
    alpha0: float
    tau_f: float  # 1/L(s) ≈ (s + λ)/(α0(τ_f s + 1))
    q1: float
    q2: float
    q3: float
    gamma1: float
    gamma2: float
    r_form: int  # R_PRINTED or R_NEEDED
    n_f: int  # l_f
    n_h: int  # l_h


class Params(NamedTuple):
    plant: tuple  # the plant's parameters (components.plant: Chapter5Plant, or a module's own)
    law: tuple  # the law of Ŵ_h: its parameters (its module's make)
    mixed: tuple  # the laws of Ŵ_f (5.98) and β̂ (5.100): law.mixed_module's parameters
    gains: Gains
    phi_f: RBF  # φ_f(X̂) (5.84)
    phi_h: RBF  # φ_h(y_τ) (5.85)
    cand: np.ndarray  # scratch: the candidate NN inputs (INPUTS)
    dt: float


PLANT_FORM = FORM_5_81  # what a plant module must offer (its FORM)
ACTUATOR_FORM = FORM_NONE  # u = v: the controller's output is the plant's input
OBSERVER_FORM = observer.FORM_5_87  # the error observer (5.87), whose ẑ it feeds back
LAW_FORM = FORM_3_26  # what a law module of Ŵ_h must offer (its FORM): (5.99) is of that form


def _controller(t, Yd, y_out, y_tau1, y_tau2, zh1, zh2, w, r_f, beta, xi_f, xi_h, Wf, Delta, p,
                prev_Y, prev_S, dxi_f, dxi_h, dWf, out):  # fmt: skip
    """Observer (5.87), e_a (5.90), filters L(s), control (5.94)-(5.97), laws (5.98)-(5.100),
    from the *measured* output only: a part of the loop (:func:`ailc_cli.engine.loop.loop_of`),
    compiled per combination as the rhs is.

    ``Yd`` the reference at t (:mod:`ailc_cli.engine.loop`), ``y_out`` = y, ``y_tau1``/``y_tau2``
    its delayed values; the rest are the controller's own states. Writes the derivatives of ξ_f,
    ξ_h, Ŵ_f into ``dxi_f``, ``dxi_h``, ``dWf``, Ŵ_h,k(t) into ``out[_N_SIG:]``; returns (u,
    ẑ1', ẑ2', w', r_f', β̂').
    """
    g = p.gains
    yd, yd1, yd2 = Yd[0, 0], Yd[0, 1], Yd[0, 2]  # y_d, ẏ_d, ÿ_d at t
    z1 = y_out - yd  # measured tracking error
    e1 = z1 - zh1  # measured estimation error
    e_a = g.alpha0 * e1 + w  # (5.91): e_a = α0(s + λ)/(s + K_a) e1
    xh1, xh2 = zh1 + yd, zh2 + yd1  # X̂ = ẑ + X_d
    c = p.cand
    c[0], c[1], c[2], c[3] = xh1, xh2, y_tau1, y_tau2
    phi_f = evaluate_inputs(p.phi_f, c)
    phi_h = evaluate_inputs(p.phi_h, c)
    Wf_phi = 0.0
    for i in range(g.n_f):
        Wf_phi += Wf[i] * phi_f[i]
    # (5.99): Ŵ_h,k(t) = Ŵ_h,k−1(t) + q2 e_a ξ_h, into out[_N_SIG + j] (or the law's own)
    weight_law(prev_S, p.dt, t, _N_SIG, g.q2, e_a, xi_h, out, p.law)  # noqa: F821
    Wh_phi = 0.0
    for j in range(g.n_h):
        Wh_phi += out[_N_SIG + j] * phi_h[j]
    # (5.95): u_c = −Ŵ_fᵀφ_f(X̂) − Ŵ_hᵀφ_h(y_τ) + y_d'' − K_cᵀ ẑ
    u_c = -Wf_phi - Wh_phi + yd2 - (g.kc1 * zh1 + g.kc2 * zh2)
    # (5.97): u_r = −(1/L(s)) r, 1/L(s) ≈ (s + λ)/(α0(τ_f s + 1))
    th = math.tanh(e_a * beta / Delta)
    r = beta * th if g.r_form == R_NEEDED else e_a * beta * th
    drf = (r - r_f) / g.tau_f
    u_r = -(drf + g.lam * r_f) / g.alpha0
    u = u_c + u_r  # (5.94)
    # observer (5.87), n = 2: ẑ1' = ẑ2 + k_o1 e1, ẑ2' = −k_c1 ẑ1 − k_c2 ẑ2 + k_o2 e1
    dzh1 = zh2 + g.ko1 * e1
    dzh2 = -g.kc1 * zh1 - g.kc2 * zh2 + g.ko2 * e1
    dw = -g.K_a * w + g.alpha0 * (g.lam - g.K_a) * e1
    for i in range(g.n_f):  # ξ_f = L(s) φ_f: ξ' = −λ ξ + α0 φ
        dxi_f[i] = -g.lam * xi_f[i] + g.alpha0 * phi_f[i]
        prev = at_time(prev_Y, p.dt, t, _XI0 + g.n_f + g.n_h + i)
        dWf[i] = mixed_law(Wf[i], prev, g.gamma1, g.q1 * e_a * xi_f[i], p.mixed)  # noqa: F821 - (5.98)
    for j in range(g.n_h):
        dxi_h[j] = -g.lam * xi_h[j] + g.alpha0 * phi_h[j]
    prev_b = at_time(prev_Y, p.dt, t, _BETA)
    dbeta = mixed_law(beta, prev_b, g.gamma2, g.q3 * math.fabs(e_a), p.mixed)  # noqa: F821 - (5.100)
    out[SIG.y_d], out[SIG.y_d1], out[SIG.y_d2] = yd, yd1, yd2
    out[SIG.z1], out[SIG.e1], out[SIG.e_a], out[SIG.xh1], out[SIG.xh2] = z1, e1, e_a, xh1, xh2
    out[SIG.r], out[SIG.u_c], out[SIG.u_r], out[SIG.u] = r, u_c, u_r, u
    out[SIG.Wf_phi], out[SIG.Wh_phi], out[SIG.Delta] = Wf_phi, Wh_phi, Delta
    return u, dzh1, dzh2, dw, drf, dbeta


@njit(cache=True)
def _norm(w) -> float:
    total = 0.0
    for x in w:
        total += x * x
    return math.sqrt(total)


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Compiled per combination by :func:`ailc_cli.engine.loop.loop_of`, with the plant's ``accel``
    for ``plant_accel`` (its delays from the loop's clock ``C``), the law's ``weights`` for
    ``weight_law``, and :func:`_controller` (a part)."""
    g = p.gains
    x1, x2 = y[0], y[1]  # the plant's state; only y = x1 is passed on
    nf, nh = g.n_f, g.n_h
    a, b, c = _XI0, _XI0 + nf, _XI0 + nf + nh
    tau1, tau2 = C[AT.plant], C[AT.plant + 1]  # noqa: F821 - the plant's delays
    y_tau1 = delayed(Y, n, p.dt, t, y, t - tau1, 0)  # y(t − τ1(t))
    y_tau2 = delayed(Y, n, p.dt, t, y, t - tau2, 0)  # y(t − τ2(t))
    u, dzh1, dzh2, dw, drf, dbeta = controller(  # noqa: F821
        t, Yd, x1, y_tau1, y_tau2, y[_ZH1], y[_ZH1 + 1], y[_W], y[_RF], y[_BETA], y[a:b], y[b:c],
        y[c : c + nf], z[0], p, prev_Y, prev_S, dy[a:b], dy[b:c], dy[c : c + nf], sig,
    )  # fmt: skip
    dy[_ZH1], dy[_ZH1 + 1], dy[_W], dy[_RF], dy[_BETA] = dzh1, dzh2, dw, drf, dbeta
    dy[0] = x2  # (5.81), no saturation in §5.4
    dy[1] = plant_accel(t, C, AT.plant, x1, x2, y_tau1, y_tau2, u, noise[0], p.plant)  # noqa: F821
    # y_d .. Delta and the Ŵ_h columns were written by the controller; the rest: traces, metrics
    sig[SIG.z2] = x2 - sig[SIG.y_d1]  # z2: true, unmeasured (traces only)
    sig[SIG.e2] = sig[SIG.z2] - y[_ZH1 + 1]  # e2 = z2 − ẑ2: unmeasured (traces only)
    sig[SIG.y_tau1], sig[SIG.y_tau2] = y_tau1, y_tau2
    if at_grid(t, n, p.dt):  # the weights' norms: recorded, never read by the loop
        sig[SIG.Wf_norm] = _norm(y[c : c + nf])
        sig[SIG.Wh_norm] = _norm(sig[_N_SIG : _N_SIG + nh])
    sig[SIG.beta_hat] = y[_BETA]


def build(cfg) -> ClosedLoop:
    """The §5.4 closed loop for a validated config."""
    phi_f, phi_h = from_config(cfg.nn.phi_f, INPUTS), from_config(cfg.nn.phi_h, INPUTS)
    n_f, n_h = phi_f.centres.shape[0], phi_h.centres.shape[0]
    states = (STATES + [f"xi_f_{j}" for j in range(1, n_f + 1)]
              + [f"xi_h_{j}" for j in range(1, n_h + 1)]
              + [f"Wf_{j}" for j in range(1, n_f + 1)])  # fmt: skip
    signals = SIGNALS + [f"Wh_{j}" for j in range(1, n_h + 1)]
    ko1, ko2 = observer.observer_module(cfg).gains(cfg)  # K_o of (5.87)
    gains = Gains(
        kc1=float(cfg.K_c[0]), kc2=float(cfg.K_c[1]), ko1=ko1, ko2=ko2, lam=float(cfg.lam),
        K_a=float(cfg.K_a),
        alpha0=float(cfg.alpha0), tau_f=float(cfg.tau_f), q1=float(cfg.q1), q2=float(cfg.q2),
        q3=float(cfg.q3), gamma1=float(cfg.gamma1), gamma2=float(cfg.gamma2),
        r_form=R_NEEDED if cfg.r_form == "needed" else R_PRINTED, n_f=n_f, n_h=n_h,
    )  # fmt: skip
    reference = ref.from_config(cfg.reference)
    dt = float(cfg.dt)
    plant, law = output_plant(cfg), learning_law(cfg)
    mixed = learning_law(cfg, "mixed_module")  # Ŵ_f (5.98), β̂ (5.100)
    params = Params(
        plant=plant.params, law=law.params, mixed=mixed.params,
        gains=gains, phi_f=phi_f, phi_h=phi_h,
        cand=np.zeros(len(INPUTS)), dt=dt,
    )  # fmt: skip
    Delta_q, Delta_p = float(cfg.Delta_q), float(cfg.Delta_p)
    measured = cfg.zhat0 == "measured"
    w_ea0 = cfg.w0 == "ea0"
    cutoff = None if cfg.qfilter.cutoff is None else float(cfg.qfilter.cutoff)
    order = int(cfg.qfilter.order)
    a, c = _XI0, _XI0 + n_f + n_h
    wh = slice(_N_SIG, _N_SIG + n_h)
    yd0 = ref.derivative(reference, 0.0, 0)

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(states))
        y0[:2] = x0
        z1_0 = float(x0[0]) - yd0  # measured: y(0) − y_d(0)
        zh1_0 = z1_0 if measured else 0.0  # ẑ_k(0) = [z1,k(0), 0] or 0 (spec decision)
        y0[_ZH1], y0[_ZH1 + 1] = zh1_0, 0.0
        e1_0 = z1_0 - zh1_0
        y0[_W] = -gains.alpha0 * e1_0 if w_ea0 else 0.0  # e_a(0) = α0 e1(0) + w(0)
        y0[_RF] = 0.0  # the 1/L(s) filter at rest
        y0[a:c] = 0.0  # ξ_f, ξ_h: L(s) at rest every iteration
        if previous is not None:  # Ŵ_f,k(0) = Ŵ_f,k−1(T), β̂_k(0) = β̂_k−1(T)
            last = previous.Y[previous.n_valid - 1]
            y0[c:] = last[c:]
            y0[_BETA] = last[_BETA]
        k = 1 if previous is None else previous.k + 1
        return y0, np.array([Delta_q / k**Delta_p])  # Δ_k = q/k^p (Property 5.1)

    def between(ended: Iteration, learned: Iteration | None) -> Iteration:
        """§5.4's Q-filter: the next iteration learns from Ŵ_h,k filtered (a copy)."""
        if cutoff is None:
            return ended
        n, S = ended.n_valid, ended.S.copy()
        S[:n, wh] = q_filter(ended.S[:n, wh], cutoff, order, dt)
        return dataclasses.replace(ended, S=S)

    info = {
        "variant": str(cfg.get("variant_name", "")), "r_form": str(cfg.r_form),
        "zhat0": str(cfg.zhat0), "w0": str(cfg.w0), "qfilter_cutoff": cutoff,
        "tau_f": float(cfg.tau_f), "end_values": ["Wf_norm", "Wh_norm", "beta_hat"],
        "peak_values": ["Wf_norm", "Wh_norm", "z1"],
    }  # fmt: skip
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["law_module"], info["mixed_law_module"] = law.key, mixed.key
    # TR-BDF2's Jacobian block (fast): the plant and the error observer, whose ẑ the boundary-layer
    # error is formed from
    at = blocks(0, plant.n_clock)  # the loop's clock: where each block starts
    return ClosedLoop(
        name="chapter5_error", states=states, signals=signals, params=params,
        integrate=loop_of("chapter5_error", f"{plant.key}_{law.key}_{mixed.key}", _rhs,
                          no_update.py_func, parts=(("controller", _controller),),
                          clock=plant_block, clock_size=at.size, AT=at, plant_clock=plant.clock,
                          plant_accel=plant.accel,
                          weight_law=law.function, mixed_law=mixed.function),
        initial=initial,
        n_plant=2,
        fast=("x1", "x2", "zh1", "zh2"), reference=reference, n_noise=1,
        info=info, between=between,
    )  # fmt: skip
