"""Chapter 6: observer-based AILC of a 2-DOF manipulator with output delays (§6.3-§6.5).

State observer (6.8)/(6.29), NN estimates in GL-matrix form (6.11)-(6.13), vector boundary-layer
errors (6.24)-(6.26), controller (6.36)-(6.40) with the regularised inverse and the robust term,
and the mixed learning laws (6.42)-(6.44), closed around the manipulator (6.1)
(:mod:`ailc_cli.components.manipulator`).

Only the joint positions q reach the observer, the controller and the laws: :func:`controller`
takes q, the observer state x̂, the driver-filter state and the weights, never q̇. The true
velocity is read only by the plant and by the signals ``z2_*`` that traces and metrics use.

The estimates (n = 2):

* f̂ = [{Ŵ_f}ᵀ·{φ_f(x̂)}] (6.11), (6.13): row i is Ŵ_fiᵀ φ_f(x̂) — one basis φ_f shared by the
  rows, a weight vector per row;
* Ĝ = [{Ŵ_g}ᵀ·{φ̄_g(q)}] (6.12), (6.13): entry (i, j) is Ŵ_gijᵀ [φ_g(q), 1];
* Ξ̂ = [{Ŵ_Ξ}ᵀ·{φ̄_Ξ(Z)}], Z = [x̂, x_d, y] (§6.4): row i is Ŵ_Ξiᵀ [φ_Ξ(Z), 1].

Controller: Υ = −Λ(K1 z1 + e2) − K2 z1 − K e_s − f̂ + ÿ_d − Ξ̂ (under (6.35));
u = Ĝᵀ(δ1 I + ĜĜᵀ)^{−1} Υ (``inverse=transpose``, spec decision: the form the identity under
(6.39) needs) or the printed Ĝ(δ1 I + ĜᵀĜ)^{−1} Υ (``inverse=printed``); robust term (6.40)
u_r = ν tanh(sᵀν/Δ_k), ν = δ1(δ1 I + ĜĜᵀ)^{−1} Υ (ĜᵀĜ with ``inverse=printed``).

Laws, mixed type, each starting from the previous end value (k = 1: Ŵ_f,0 = Ŵ_Ξ,0 = 0 and the
nonzero Ŵ_g,0(t) ≡ the nominal weights, RBF part 0 and bias M(0)^{−1}):

* (6.42) (1−γ1) Ŵ_fi' = −(γ1 + α1) Ŵ_fi + γ1 Ŵ_fi,k−1 + 2 q1 ξ_i φ_f(x̂),
* (6.43) (1−γ2) Ŵ_gij' = −(γ2 + α) Ŵ_gij + γ2 Ŵ_gij,k−1 + 2 q2 ξ_i u_j φ̄_g(q),
* (6.44) (1−γ3) Ŵ_Ξi' = −γ3 Ŵ_Ξi + γ3 Ŵ_Ξi,k−1 + q3 s_i φ̄_Ξ(Z).

The corrections of the spec's chapter 6 finding, each a switch of its own:

* ``driver``: ``book`` — ξᵀ = ỹᵀCᵀ(CCᵀ + δI)^{−1}PB = ỹᵀP12/(1 + δ) as (6.42)-(6.43) print;
  ``exact`` — ξ = BᵀPz = P21 ỹ + P22 ẑ2, with z2 = ż1 + K1 z1 estimated from the measured
  ỹ as ẑ2 = [s/(τs + 1)] ỹ + K1 ỹ.
* ``gamma1``: the book's 0.5, or 0.99.
* ``g_estimate``: ``learned`` — (6.43); ``nominal`` — Ĝ held at Ŵ_g,0, i.e. q2 = 0 without the
  α-leakage of (6.43) (the spec's "q2 = 0, keeping Ĝ at its nominal M(0)^{−1}").
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components import manipulator as mp
from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_NONE
from ailc_cli.components.boundary_layer import eta, eta_floor, s_error
from ailc_cli.components.law import FORM_3_28, learning_law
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
from ailc_cli.ranges import choice, non_negative, null_or_positive, open_unit, positive

# The ranges of this controller's keys (the book's symbols, top-level keys of its config).
RULES = {
    "lam": positive,
    "K": positive,
    "epsilon_1": positive,
    "epsilon_2": positive,
    "q1": non_negative,
    "q2": non_negative,
    "q3": non_negative,
    "nn.xi": rbf_net,
    "gamma1": open_unit,
    "gamma2": open_unit,
    "delta": positive,
    "tau_f": positive,
    "alpha_q": non_negative,
    "alpha_p": non_negative,
    "driver": choice("book", "exact"),
    "Delta_q": positive,
    "Delta_p": non_negative,
    "delta1": positive,
    "gamma3": open_unit,
    "inverse": choice("transpose", "printed"),
    "g_estimate": choice("learned", "nominal"),
    "estimates": choice("nn", "true_model"),
    "nn.f": rbf_net,
    "nn.g": rbf_net,
    "epsilon": null_or_positive,  # null: ε as the chapter defines it
}

DRIVER_BOOK, DRIVER_EXACT = 0, 1
INV_TRANSPOSE, INV_PRINTED = 0, 1

# Candidate NN inputs (all known to the controller): x̂ (4), x_d = [q_d, q̇_d] (4), y = q (2).
INPUTS = ["xh1", "xh2", "xh3", "xh4", "xd1", "xd2", "xd3", "xd4", "y1", "y2"]

# plant x = [q, q̇]; observer x̂; driver filters w = ỹ/(τs+1); then Ŵ_f, Ŵ_g, Ŵ_Ξ (flat)
# The component options this controller is written for (any other is refused before a run).
ACCEPTS = {
    "law": (
        ("aillc_ch6",),
        "its learning laws (6.42)-(6.44) (or a law of one's own of the form (3.28))",
    ),
}
PLANT_FORM = mp.FORM_6_1  # what a manipulator module must offer (its FORM)
ACTUATOR_FORM = FORM_NONE  # u = v: the controller's output is the plant's input
OBSERVER_FORM = observer.FORM_6_8  # the observer (6.8)/(6.29), per joint
LAW_FORM = FORM_3_28  # what a law module must offer (its FORM): (6.42)-(6.44) are of that form

STATES = ["q_1", "q_2", "dq_1", "dq_2", "qh_1", "qh_2", "dqh_1", "dqh_2", "wf_1", "wf_2"]
_XH, _WF = STATES.index("qh_1"), STATES.index("wf_1")  # x̂ (4), the driver filters (2)
_W0 = len(STATES)  # the weights Ŵ_f, Ŵ_g, Ŵ_Ξ, appended by build()
SIGNALS = [
    "yd_1", "yd_2", "dyd_1", "dyd_2", "e_q1", "e_q2", "z1_1", "z1_2", "zh2_1", "zh2_2",
    "xi_1", "xi_2", "e_s_1", "e_s_2", "eta_1", "eta_2", "s_1", "s_2", "F_1", "F_2",
    "G_11", "G_12", "G_21", "G_22", "Xi_1", "Xi_2", "Ups_1", "Ups_2", "u_1", "u_2",
    "ur_1", "ur_2", "sv_min_G", "det_G", "z2_1", "z2_2", "y_tau1", "y_tau2",
    "Wf_norm", "Wg_norm", "WXi_norm",
]  # fmt: skip
SIG = columns(SIGNALS)


class Gains(NamedTuple):
    lam: float  # Λ = λ I
    K: float
    epsilon: float  # ε_i of η_i = ε_i e^{−Kt} (6.25), the same for both joints
    eta_min: float  # the floor of η(t) (docs/decisions.md); 0: the book's η
    K1: np.ndarray  # observer gain K0 = [K1; K2] (2×2 blocks)
    K2: np.ndarray
    P: np.ndarray  # 4×4 P of (6.7)/(6.10)
    delta: float
    delta1: float
    driver: int
    tau_f: float
    q1: float
    q2: float
    q3: float
    gamma1: float
    gamma2: float
    gamma3: float
    g_fixed: int  # 1: Ĝ held at Ŵ_g,0 (g_estimate=nominal)
    inverse: int


class Params(NamedTuple):
    plant: tuple  # the manipulator's parameters (its ``make``: mp.Manipulator for the book's)
    law: tuple  # the learning law's parameters (its module's make)
    gains: Gains
    net_f: RBF
    net_g: RBF
    net_xi: RBF
    gl_f: mp.GL  # 2×1 blocks of l_f
    gl_g: mp.GL  # 2×2 blocks of l_g + 1
    gl_xi: mp.GL  # 2×1 blocks of l_Ξ + 1
    Wg0: np.ndarray  # Ŵ_g,0 (flat): RBF part 0, bias = scale · M(0)^{−1}
    cand: np.ndarray  # scratch: candidate NN inputs
    dt: float
    zero_history: int  # 1: y(t) = 0 before t = 0 as (6.4) prints; 0: y(t) = y(0) (plant.history)


@njit(cache=True)
def _sym_inv_apply(a11, a12, a22, b1, b2):
    det = a11 * a22 - a12 * a12
    return (a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det


def _controller(t, Yd, q, xh, wf, Wf, Wg, WXi, z, p, prev_Y, dxh, dwf, dWf, dWg, dWXi, out):
    """Observer, controller and laws from the measured q = ``q`` (2,) only: a part of the loop
    (:func:`ailc_cli.engine.loop.loop_of`), compiled per manipulator and per ``TRUE_MODEL``.

    ``Yd`` the reference at t (:mod:`ailc_cli.engine.loop`), ``xh`` = x̂ (4,), ``wf`` the driver
    filter (2,), the weights flat; ``z`` = [α1, α, Δ_k,
    first-iteration flag]; ``prev_Y`` the previous iteration's states. Writes the derivatives
    of x̂, w_f and the weights, returns (u1, u2) and fills ``out`` up to ``det_G``.
    """
    g = p.gains
    P = g.P
    alpha1, alpha, Delta, first = z[0], z[1], z[2], z[3]
    yd0, yd1 = Yd[0, 0], Yd[1, 0]  # q_d of each joint at t
    dyd0, dyd1 = Yd[0, 1], Yd[1, 1]
    ddyd0, ddyd1 = Yd[0, 2], Yd[1, 2]
    z11, z12 = q[0] - xh[0], q[1] - xh[1]  # ỹ = y − ŷ, measurable
    e11, e12 = xh[0] - yd0, xh[1] - yd1  # e1 = x̂1 − y_d (§6.4)
    e21, e22 = xh[2] - dyd0, xh[3] - dyd1  # e2 = x̂2 − ẏ_d
    es1, es2 = g.lam * e11 + e21, g.lam * e12 + e22  # e_s = [Λ I] e
    eta_t = eta(g.epsilon, g.K, t, g.eta_min)  # (6.25), floored at eta_min
    s1, s2 = s_error(es1, eta_t), s_error(es2, eta_t)  # (6.24), (6.26)
    c = p.cand
    c[0], c[1], c[2], c[3] = xh[0], xh[1], xh[2], xh[3]
    c[4], c[5], c[6], c[7] = yd0, yd1, dyd0, dyd1
    c[8], c[9] = q[0], q[1]
    phi_f = evaluate_inputs(p.net_f, c)
    phi_g = evaluate_inputs(p.net_g, c)
    phi_xi = evaluate_inputs(p.net_xi, c)
    if TRUE_MODEL:  # noqa: F821 - bound per loop: the true f(x̂), M^{−1}(q) (a wiring check)
        F1, F2 = plant_f_true(xh[0], xh[1], xh[2], xh[3], p.plant)  # noqa: F821
        G11, G12, G21, G22 = plant_g_true(q[0], q[1], p.plant)  # noqa: F821
    else:
        F1 = mp.gl_entry(p.gl_f, Wf, 0, 0, phi_f, 0)  # (6.13): [{Ŵ_f}ᵀ·{φ_f(x̂)}]
        F2 = mp.gl_entry(p.gl_f, Wf, 1, 0, phi_f, 0)
        G11 = mp.gl_entry(p.gl_g, Wg, 0, 0, phi_g, 1)  # [{Ŵ_g}ᵀ·{φ̄_g(q)}]
        G12 = mp.gl_entry(p.gl_g, Wg, 0, 1, phi_g, 1)
        G21 = mp.gl_entry(p.gl_g, Wg, 1, 0, phi_g, 1)
        G22 = mp.gl_entry(p.gl_g, Wg, 1, 1, phi_g, 1)
    X1 = mp.gl_entry(p.gl_xi, WXi, 0, 0, phi_xi, 1)  # [{Ŵ_Ξ}ᵀ·{φ̄_Ξ(Z)}]
    X2 = mp.gl_entry(p.gl_xi, WXi, 1, 0, phi_xi, 1)
    K1, K2 = g.K1, g.K2
    k1z1 = K1[0, 0] * z11 + K1[0, 1] * z12
    k1z2 = K1[1, 0] * z11 + K1[1, 1] * z12
    k2z1 = K2[0, 0] * z11 + K2[0, 1] * z12
    k2z2 = K2[1, 0] * z11 + K2[1, 1] * z12
    # Υ = −Λ(K1 z1 + e2) − K2 z1 − K e_s − f̂ + ÿ_d − Ξ̂  (under (6.35))
    U1 = -g.lam * (k1z1 + e21) - k2z1 - g.K * es1 - F1 + ddyd0 - X1
    U2 = -g.lam * (k1z2 + e22) - k2z2 - g.K * es2 - F2 + ddyd1 - X2
    if g.inverse == INV_TRANSPOSE:  # u = Ĝᵀ(δ1 I + ĜĜᵀ)^{−1} Υ (spec decision)
        a11 = g.delta1 + G11 * G11 + G12 * G12
        a12 = G11 * G21 + G12 * G22
        a22 = g.delta1 + G21 * G21 + G22 * G22
        w1, w2 = _sym_inv_apply(a11, a12, a22, U1, U2)
        u1, u2 = G11 * w1 + G21 * w2, G12 * w1 + G22 * w2
    else:  # (6.38) as printed: u = Ĝ(δ1 I + ĜᵀĜ)^{−1} Υ
        a11 = g.delta1 + G11 * G11 + G21 * G21
        a12 = G11 * G12 + G21 * G22
        a22 = g.delta1 + G12 * G12 + G22 * G22
        w1, w2 = _sym_inv_apply(a11, a12, a22, U1, U2)
        u1, u2 = G11 * w1 + G12 * w2, G21 * w1 + G22 * w2
    nu1, nu2 = g.delta1 * w1, g.delta1 * w2  # ν = δ1(δ1 I + ĜĜᵀ)^{−1} Υ
    th = math.tanh((s1 * nu1 + s2 * nu2) / Delta)  # (6.40)
    ur1, ur2 = nu1 * th, nu2 * th
    # observer (6.29): x̂1' = K1 z1 + x̂2,  x̂2' = K2 z1 + f̂ + Ĝu − u_r
    dxh[0], dxh[1] = k1z1 + xh[2], k1z2 + xh[3]
    dxh[2] = k2z1 + F1 + G11 * u1 + G12 * u2 - ur1
    dxh[3] = k2z2 + F2 + G21 * u1 + G22 * u2 - ur2
    # ẑ2 = [s/(τs+1)] ỹ + K1 ỹ,  w = ỹ/(τs+1)
    dwf[0], dwf[1] = (z11 - wf[0]) / g.tau_f, (z12 - wf[1]) / g.tau_f
    zh1, zh2 = dwf[0] + k1z1, dwf[1] + k1z2
    if g.driver == DRIVER_EXACT:  # ξ = BᵀPz = P21 ỹ + P22 ẑ2
        xi1 = P[2, 0] * z11 + P[2, 1] * z12 + P[2, 2] * zh1 + P[2, 3] * zh2
        xi2 = P[3, 0] * z11 + P[3, 1] * z12 + P[3, 2] * zh1 + P[3, 3] * zh2
    else:  # ξᵀ = ỹᵀCᵀ(CCᵀ + δI)^{−1}PB = ỹᵀ P12/(1 + δ)  (6.42), (6.43)
        xi1 = (z11 * P[0, 2] + z12 * P[1, 2]) / (1.0 + g.delta)
        xi2 = (z11 * P[0, 3] + z12 * P[1, 3]) / (1.0 + g.delta)
    dt = p.dt
    # (6.42): (1−γ1) Ŵ_fi' = −(γ1 + α1) Ŵ_fi + γ1 Ŵ_fi,k−1 + 2 q1 ξ_i φ_f(x̂)
    lf = phi_f.shape[0]
    for r in range(lf):
        for i in range(2):
            o = p.gl_f.offsets[i, 0] + r
            xi_i = xi1 if i == 0 else xi2
            prev = at_time(prev_Y, dt, t, _W0 + o)
            dWf[o] = law_rate(Wf[o], prev, g.gamma1, 2.0 * g.q1 * xi_i * phi_f[r]  # noqa: F821
                              - alpha1 * Wf[o], p.law)  # fmt: skip
    # (6.43): (1−γ2) Ŵ_gij' = −(γ2 + α) Ŵ_gij + γ2 Ŵ_gij,k−1 + 2 q2 ξ_i u_j φ̄_g(q)
    nf = p.gl_f.total
    lg = phi_g.shape[0]
    for i in range(2):
        for j in range(2):
            o0 = p.gl_g.offsets[i, j]
            drive = 2.0 * g.q2 * (xi1 if i == 0 else xi2) * (u1 if j == 0 else u2)
            for r in range(lg + 1):
                o = o0 + r
                if g.g_fixed == 1:
                    dWg[o] = 0.0
                    continue
                ph = phi_g[r] if r < lg else 1.0
                prev = p.Wg0[o] if first > 0.5 else at_time(prev_Y, dt, t, _W0 + nf + o)
                dWg[o] = law_rate(Wg[o], prev, g.gamma2, drive * ph - alpha * Wg[o], p.law)  # noqa: F821
    # (6.44): (1−γ3) Ŵ_Ξi' = −γ3 Ŵ_Ξi + γ3 Ŵ_Ξi,k−1 + q3 s_i φ̄_Ξ(Z)
    ng = p.gl_g.total
    lx = phi_xi.shape[0]
    for i in range(2):
        o0 = p.gl_xi.offsets[i, 0]
        si = s1 if i == 0 else s2
        for r in range(lx + 1):
            o = o0 + r
            ph = phi_xi[r] if r < lx else 1.0
            prev = at_time(prev_Y, dt, t, _W0 + nf + ng + o)
            dWXi[o] = law_rate(WXi[o], prev, g.gamma3, g.q3 * si * ph, p.law)  # noqa: F821
    # smallest singular value and determinant of Ĝ
    det = G11 * G22 - G12 * G21
    fro = G11 * G11 + G12 * G12 + G21 * G21 + G22 * G22
    smax2 = 0.5 * (fro + math.sqrt(max(fro * fro - 4.0 * det * det, 0.0)))
    svmin = math.fabs(det) / math.sqrt(smax2) if smax2 > 0.0 else 0.0
    out[SIG.yd_1], out[SIG.yd_2], out[SIG.dyd_1], out[SIG.dyd_2] = yd0, yd1, dyd0, dyd1
    out[SIG.e_q1], out[SIG.e_q2] = q[0] - yd0, q[1] - yd1  # the true tracking error (q measured)
    out[SIG.z1_1], out[SIG.z1_2], out[SIG.zh2_1], out[SIG.zh2_2] = z11, z12, zh1, zh2
    out[SIG.xi_1], out[SIG.xi_2], out[SIG.e_s_1], out[SIG.e_s_2] = xi1, xi2, es1, es2
    out[SIG.eta_1], out[SIG.eta_2], out[SIG.s_1], out[SIG.s_2] = eta_t, eta_t, s1, s2
    out[SIG.F_1], out[SIG.F_2], out[SIG.G_11], out[SIG.G_12] = F1, F2, G11, G12
    out[SIG.G_21], out[SIG.G_22], out[SIG.Xi_1], out[SIG.Xi_2] = G21, G22, X1, X2
    out[SIG.Ups_1], out[SIG.Ups_2], out[SIG.u_1], out[SIG.u_2] = U1, U2, u1, u2
    out[SIG.ur_1], out[SIG.ur_2], out[SIG.sv_min_G], out[SIG.det_G] = ur1, ur2, svmin, det
    return u1, u2


@njit(cache=True)
def _norm(w) -> float:
    total = 0.0
    for x in w:
        total += x * x
    return math.sqrt(total)


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):
    nf, ng = p.gl_f.total, p.gl_g.total
    nx = p.gl_xi.total
    a, b, c = _W0 + nf, _W0 + nf + ng, _W0 + nf + ng + nx
    Wf, Wg, WXi = y[_W0:a], y[a:b], y[b:c]
    # controller, plant_taus and plant_accel: bound per manipulator (loop_of, in build)
    u1, u2 = controller(t, Yd, y[0:2], y[_XH : _XH + 4], y[_WF : _WF + 2], Wf, Wg, WXi, z, p,  # noqa: F821
                        prev_Y, dy[_XH : _XH + 4], dy[_WF : _WF + 2], dy[_W0:a], dy[a:b],
                        dy[b:c], sig)  # fmt: skip
    P = p.plant
    tau1, tau2 = plant_taus(t, P)  # noqa: F821
    zero = p.zero_history == 1  # (6.4): y(t) = 0 on [−τ_max, 0) instead of y(0)
    y_tau1 = 0.0 if zero and t < tau1 else delayed(Y, n, p.dt, t, y, t - tau1, 0)  # q1(t − τ1)
    y_tau2 = 0.0 if zero and t < tau2 else delayed(Y, n, p.dt, t, y, t - tau2, 1)  # q2(t − τ2)
    dy[0], dy[1] = y[2], y[3]
    dy[2], dy[3] = plant_accel(t, y[0], y[1], y[2], y[3], y_tau1, y_tau2, u1, u2,  # noqa: F821
                               noise[0], noise[1], P)  # fmt: skip
    # what follows is for traces and metrics only
    sig[SIG.z2_1], sig[SIG.z2_2] = y[2] - y[_XH + 2], y[3] - y[_XH + 3]  # z2: unmeasured
    sig[SIG.y_tau1], sig[SIG.y_tau2] = y_tau1, y_tau2
    if at_grid(t, n, p.dt):  # the weights' norms: recorded, never read by the loop
        sig[SIG.Wf_norm], sig[SIG.Wg_norm], sig[SIG.WXi_norm] = _norm(Wf), _norm(Wg), _norm(WXi)


def _variant(key: str, true_model: bool) -> str:
    """The name of the compiled loop's variant: the manipulator's key and the branch kept."""
    return f"{key}_{'true' if true_model else 'nn'}"


def nominal_g_weights(gl_g: mp.GL, plant: mp.ManipulatorPlant, scale: float) -> np.ndarray:
    """Ŵ_g,0 of (6.43): RBF weights 0, bias weight of entry (i, j) = scale · [M(0)^{−1}]_ij, so
    that the initial g-estimate is the nominal inverse inertia (spec decision)."""
    W = np.zeros(gl_g.total)
    Minv = np.linalg.inv(plant.mass_matrix(np.zeros(2), plant.params))
    for i in range(2):
        for j in range(2):
            W[gl_g.offsets[i, j] + gl_g.sizes[i, j] - 1] = scale * Minv[i, j]
    return W


def build(cfg) -> ClosedLoop:
    """The chapter 6 closed loop for a validated config."""
    eps = float(cfg.epsilon if cfg.epsilon is not None
                else cfg.lam * cfg.epsilon_1 + cfg.epsilon_2)  # fmt: skip
    plant, law = mp.manipulator_plant(cfg), learning_law(cfg)
    net_f, net_g = from_config(cfg.nn.f, INPUTS), from_config(cfg.nn.g, INPUTS)
    net_xi = from_config(cfg.nn.xi, INPUTS)
    lf, lg, lx = (net.centres.shape[0] for net in (net_f, net_g, net_xi))
    gl_f = mp.gl_structure([[lf], [lf]])
    gl_g = mp.gl_structure([[lg + 1, lg + 1], [lg + 1, lg + 1]])
    gl_xi = mp.gl_structure([[lx + 1], [lx + 1]])
    states = (STATES + [f"Wf_{i}_{r}" for i in (1, 2) for r in range(1, lf + 1)]
              + [f"Wg_{i}{j}_{r}" for i in (1, 2) for j in (1, 2) for r in range(1, lg + 2)]
              + [f"WXi_{i}_{r}" for i in (1, 2) for r in range(1, lx + 2)])  # fmt: skip
    m1_bound, m2_bound = plant.inertia_bounds(plant.params)
    K0, P, lmi_info = observer.observer_module(cfg).gains(cfg, m1_bound)  # (6.10) or printed
    K0, P = np.ascontiguousarray(K0, dtype=np.float64), np.ascontiguousarray(P, np.float64)
    gains = Gains(
        lam=float(cfg.lam), K=float(cfg.K), epsilon=eps, eta_min=eta_floor(cfg),
        K1=K0[:2].copy(), K2=K0[2:].copy(),
        P=P, delta=float(cfg.delta), delta1=float(cfg.delta1),
        driver=DRIVER_EXACT if cfg.driver == "exact" else DRIVER_BOOK, tau_f=float(cfg.tau_f),
        q1=float(cfg.q1), q2=float(cfg.q2), q3=float(cfg.q3), gamma1=float(cfg.gamma1),
        gamma2=float(cfg.gamma2), gamma3=float(cfg.gamma3),
        g_fixed=1 if cfg.g_estimate == "nominal" else 0,
        inverse=INV_PRINTED if cfg.inverse == "printed" else INV_TRANSPOSE,
    )  # fmt: skip
    Wg0 = nominal_g_weights(gl_g, plant, float(cfg.nn.g.init_scale))
    params = Params(
        plant=plant.params, law=law.params,
        gains=gains, net_f=net_f, net_g=net_g, net_xi=net_xi, gl_f=gl_f, gl_g=gl_g,
        gl_xi=gl_xi, Wg0=Wg0, cand=np.zeros(len(INPUTS)), dt=float(cfg.dt),
        zero_history=1 if cfg.plant.get("history") == "zero" else 0,
    )  # fmt: skip
    aq, ap = float(cfg.alpha_q), float(cfg.alpha_p)
    dq, dp = float(cfg.Delta_q), float(cfg.Delta_p)
    nf, ng = gl_f.total, gl_g.total

    def initial(x0: np.ndarray, previous: Iteration | None) -> tuple[np.ndarray, np.ndarray]:
        y0 = np.zeros(len(states))
        y0[:4] = x0
        y0[_XH : _XH + 4] = x0  # x̂_k(0) = x_k(0): Assumption 6.7, z_k(0) = 0 (spec decision)
        if previous is None:  # Ŵ_f,0 = Ŵ_Ξ,0 = 0; Ŵ_g,1(0) = Ŵ_g,0(T) = the nominal weights
            y0[_W0 + nf : _W0 + nf + ng] = Wg0
        else:  # Ŵ_k(0) = Ŵ_{k−1}(T)  (6.42)-(6.44)
            y0[_W0:] = previous.Y[previous.n_valid - 1, _W0:]
        k = 1 if previous is None else previous.k + 1
        a_k = aq / k**ap  # α = α1 = 0.03/k² (spec decision)
        return y0, np.array([a_k, a_k, dq / k**dp, 1.0 if previous is None else 0.0])

    info = {
        "epsilon": eps, "K": float(cfg.K), "K0": K0.tolist(), "P": P.tolist(),
        "driver": str(cfg.driver), "g_estimate": str(cfg.g_estimate),
        "inverse": str(cfg.inverse), "variant": str(cfg.get("variant_name", "")),
        "m1": m1_bound, "m2": m2_bound, "Wg0_bias": Wg0[gl_g.offsets + gl_g.sizes - 1].tolist(),
        "end_values": ["Wf_norm", "Wg_norm", "WXi_norm"],
        "peak_values": ["Wf_norm", "Wg_norm", "WXi_norm"],
        **lmi_info,
    }  # fmt: skip
    info["plant_module"] = plant.key  # which source ran: its module's name and a sha256
    info["law_module"] = law.key
    # TR-BDF2's Jacobian block (fast): the arm and the observer, whose estimates the boundary-layer
    # errors are formed from
    true_model = cfg.estimates == "true_model"
    return ClosedLoop(
        name="chapter6", states=states, signals=SIGNALS, params=params,
        integrate=loop_of("chapter6", _variant(f"{plant.key}_{law.key}", true_model), _rhs,
                          no_update.py_func, parts=(("controller", _controller),),
                          TRUE_MODEL=true_model, law_rate=law.function,
                          plant_f_true=plant.f_true, plant_g_true=plant.g_true,
                          plant_taus=plant.taus, plant_accel=plant.accel),
        initial=initial, n_plant=4,
        fast=("q_1", "q_2", "dq_1", "dq_2", "qh_1", "qh_2", "dqh_1", "dqh_2"),
        reference=ref.from_config(cfg.reference), outputs=2,
        n_noise=2, info=info,
    )  # fmt: skip
