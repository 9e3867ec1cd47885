"""Chapter 3 experiment 1 as a researcher would write it in numba: the engine's yardstick.

Plant (3.59), dead zone (2.3), boundary layer (2.6)-(2.8), the RBF nets (3.3), (3.20)-(3.21) with
§3.5.1's centres, controller (3.25) and laws (3.26)-(3.28) with exp 1's numbers, written straight
from the book and nothing from ``ailc_cli``: scalars, y_d = sin t in closed form (ẏ_d = cos t,
ÿ_d = −sin t), sin t and cos t computed once per stage time (cos 2t from them) and shared by the
reference, the NN inputs, the delays, the plant and the dead zone; Φ_Ξ and Φ_Ψ computed once per
stage into two small work arrays; the plant states and β̂ integrated by classical RK4; the
signals computed where RK4 needs them, and x, Ŵ_Ξ, Ŵ_Ψ, β̂ and s stored on the grid only. The
previous iteration's Ŵ_Ξ, Ŵ_Ψ and β̂ are read where the stages need them: on the grid at t_n and
t_n + dt, the mean of the two rows in the middle. Delayed states x(t − τ(t)) are interpolated
linearly on the grid (x(0) before t = 0) and, inside the step being taken, towards the stage
state. The random factor of d(t) is held over each step.

It solves the same discretised equations as the engine under ``solver=rk4``, with its own
arithmetic: ∫s² agrees over [0, 3.5] s to round-off (``AGREE_T`` in bench.py). In exp 1 it does
over all of [0, T] as well (to ~1e-14 relative in five iterations, x0 drawn or fixed): unlike
chapter 2's, this loop does not amplify one-ulp differences by its chattering.
"""

from __future__ import annotations

import math

import numpy as np
from natural_pieces import NaturalLoop, dead_zone, history, layer_s
from numba import njit

# §3.5.1 experiment 1
LAM, K, Q1, Q2, Q3, GAMMA = 2.0, 3.0, 1.0, 1.0, 0.01, 0.5
EPSILON = LAM * 1.0 + 1.0  # ε = λ ε1 + ε2 = 3  (2.7)
B_R, B_L = 0.25, -0.25
L_XI, L_PSI = 30, 20
SIGMA2 = 2.0 * 2.0  # σ² of every neuron, σ = 2
BOUND = 1.0e8

# centres c_j = (2j − l)/l · w, j = 1..l (§3.5.1): rows of C_XI for X^Ξ = [x1, x2, y_d, ẏ_d],
# of C_PSI for X^Ψ = [x1, x2]
_J_XI = np.arange(1, L_XI + 1, dtype=np.float64)
_J_PSI = np.arange(1, L_PSI + 1, dtype=np.float64)
C_XI = ((2.0 * _J_XI - L_XI) / L_XI)[:, None] * np.array([2.0, 3.0, 1.0, 1.5])[None, :]
C_PSI = ((2.0 * _J_PSI - L_PSI) / L_PSI)[:, None] * np.array([2.0, 3.0])[None, :]


@njit(inline="always")
def _f(t, x1, x2, beta, X, n, dt, pxi, ppsi, pbeta, rand, wxi, wpsi,
       ph_xi, ph_psi):  # fmt: skip  # pragma: no cover
    """ẋ1, ẋ2 of (3.59) under (3.25) and β̂' of (3.28), and s at t, from iteration k−1's
    Ŵ_Ξ(t) = ``pxi``, Ŵ_Ψ(t) = ``ppsi``, β̂(t) = ``pbeta``; writes Ŵ_Ξ,k(t), Ŵ_Ψ,k(t) into
    ``wxi``, ``wpsi`` (Φ_Ξ, Φ_Ψ into the work arrays ``ph_xi``, ``ph_psi``)."""
    st, ct = math.sin(t), math.cos(t)
    e1, e2 = x1 - st, x2 - ct
    es = LAM * e1 + e2
    eta = EPSILON * math.exp(-K * t)  # (2.7)
    s = layer_s(es, eta)  # (2.6), (2.8)
    mu = LAM * e2 + K * es + st  # μ (3.8), as (2.12); ÿ_d = −sin t
    for j in range(L_XI):  # Φ_Ξ([x1, x2, y_d, ẏ_d]) (3.3), (3.20)
        r0, r1 = x1 - C_XI[j, 0], x2 - C_XI[j, 1]
        r2, r3 = st - C_XI[j, 2], ct - C_XI[j, 3]
        ph_xi[j] = math.exp(-(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3) / SIGMA2)
    for j in range(L_PSI):  # Φ_Ψ([x1, x2]) (3.3), (3.21)
        r0, r1 = x1 - C_PSI[j, 0], x2 - C_PSI[j, 1]
        ph_psi[j] = math.exp(-(r0 * r0 + r1 * r1) / SIGMA2)
    xi = 0.0
    for j in range(L_XI):  # (3.26): Ŵ_Ξ,k = Ŵ_Ξ,k−1 + q1 s Φ_Ξ
        wxi[j] = pxi[j] + Q1 * s * ph_xi[j]
        xi += wxi[j] * ph_xi[j]
    psi = 0.0
    for j in range(L_PSI):  # (3.27): Ŵ_Ψ,k = Ŵ_Ψ,k−1 + q2 s μ Φ_Ψ
        wpsi[j] = ppsi[j] + Q2 * s * mu * ph_psi[j]
        psi += wpsi[j] * ph_psi[j]
    robust = 1.0 + math.fabs(mu)
    db = (GAMMA * (pbeta - beta) + Q3 * math.fabs(s) * robust) / (1.0 - GAMMA)  # (3.28)
    r = es / eta
    sat = 1.0 if r >= 1.0 else (-1.0 if r <= -1.0 else r)  # sat(e_s/η) (2.8)
    v = -xi - psi * mu - sat * beta * robust  # (3.25)
    u = dead_zone(v, 1.0 + 0.2 * st, B_R, B_L)  # (2.3)
    x1d = history(X, n, dt, t, x1, t - 0.5 * (1.0 + st), 0)  # τ1 = 0.5(1 + sin t)
    x2d = history(X, n, dt, t, x2, t - (1.0 - 0.5 * ct), 1)  # τ2 = 1 − 0.5 cos t
    cos2 = ct * ct - st * st  # cos 2t
    p = x1 * x2  # (3.59)
    sp = math.sin(p)
    f = -p * sp
    g = 0.9 + 0.1 * cos2 * cos2 * sp * sp
    h = 0.2 * st * math.exp(-math.fabs(cos2)) * (x1d * math.sin(x1d) + x2d * math.sin(x2d))
    d = 0.5 * rand * st
    return x2, f + h + g * u + d, db, s


@njit
def chapter3_exp1(x0, beta0, Pxi, Ppsi, Pbeta, noise, dt, n_steps, X, Wxi, Wpsi, beta,
                  s_out):  # fmt: skip  # pragma: no cover
    """One iteration on t_n = n dt, n = 0..n_steps, from x(0) = ``x0``, β̂(0) = ``beta0``, with
    iteration k−1's Ŵ_Ξ, Ŵ_Ψ, β̂ = ``Pxi``, ``Ppsi``, ``Pbeta`` on the grid (zeros for k = 1)
    and the random factor of d(t) ``noise[n, 0]`` over step n. Fills ``X``, ``Wxi``, ``Wpsi``,
    ``beta`` and ``s_out``; returns the number of valid grid rows (n_steps + 1 unless x or β̂
    left ``BOUND``)."""
    ph_xi, ph_psi = np.empty(L_XI), np.empty(L_PSI)  # Φ_Ξ, Φ_Ψ at the stage
    mxi, mpsi = np.empty(L_XI), np.empty(L_PSI)  # Ŵ_k−1 at t_n + dt/2
    wxi, wpsi = np.empty(L_XI), np.empty(L_PSI)  # Ŵ_k at the inner stages (not stored)
    X[0, 0], X[0, 1] = x0[0], x0[1]
    beta[0] = beta0
    h = 0.5 * dt
    for n in range(n_steps + 1):
        t = n * dt
        x1, x2, b = X[n, 0], X[n, 1], beta[n]
        rand = noise[n, 0]
        a1, a2, a3, s = _f(t, x1, x2, b, X, n, dt, Pxi[n], Ppsi[n], Pbeta[n], rand, Wxi[n],
                           Wpsi[n], ph_xi, ph_psi)  # fmt: skip
        s_out[n] = s
        if n == n_steps:
            break
        for j in range(L_XI):
            mxi[j] = 0.5 * (Pxi[n, j] + Pxi[n + 1, j])
        for j in range(L_PSI):
            mpsi[j] = 0.5 * (Ppsi[n, j] + Ppsi[n + 1, j])
        mb = 0.5 * (Pbeta[n] + Pbeta[n + 1])
        b1, b2, b3, _ = _f(t + h, x1 + h * a1, x2 + h * a2, b + h * a3, X, n, dt, mxi, mpsi, mb,
                           rand, wxi, wpsi, ph_xi, ph_psi)  # fmt: skip
        c1, c2, c3, _ = _f(t + h, x1 + h * b1, x2 + h * b2, b + h * b3, X, n, dt, mxi, mpsi, mb,
                           rand, wxi, wpsi, ph_xi, ph_psi)  # fmt: skip
        d1, d2, d3, _ = _f(t + dt, x1 + dt * c1, x2 + dt * c2, b + dt * c3, X, n, dt, Pxi[n + 1],
                           Ppsi[n + 1], Pbeta[n + 1], rand, wxi, wpsi, ph_xi, ph_psi)  # fmt: skip
        X[n + 1, 0] = x1 + dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        X[n + 1, 1] = x2 + dt / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
        beta[n + 1] = b + dt / 6.0 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        if not (math.fabs(X[n + 1, 0]) <= BOUND and math.fabs(X[n + 1, 1]) <= BOUND
                and math.fabs(beta[n + 1]) <= BOUND):  # fmt: skip
            return n + 1
    return n_steps + 1


class Chapter3Exp1(NaturalLoop):
    """The yardstick as bench.py uses it (:class:`natural_pieces.NaturalLoop`)."""

    kernel = staticmethod(chapter3_exp1)

    def _arrays(self):
        n = self.n_steps + 1
        return np.zeros((n, 2)), np.zeros((n, L_XI)), np.zeros((n, L_PSI)), np.zeros(n), np.zeros(n)

    def _args(self, x0, noise, previous, arrays):
        """Iteration k−1's Ŵ_Ξ, Ŵ_Ψ, β̂ and β̂_k(0) = β̂_k−1(T) (3.28); Ŵ_0 = 0, β̂_0 ≡ 0."""
        n = self.n_steps + 1
        if previous is None:
            Pxi, Ppsi, Pbeta, beta0 = np.zeros((n, L_XI)), np.zeros((n, L_PSI)), np.zeros(n), 0.0
        else:
            Pxi, Ppsi, Pbeta = previous["Wxi"], previous["Wpsi"], previous["beta"]
            beta0 = Pbeta[previous["n_valid"] - 1]
        return (x0, beta0, Pxi, Ppsi, Pbeta, noise, self.dt, self.n_steps, *arrays)

    def _result(self, arrays) -> dict:
        return dict(zip(("X", "Wxi", "Wpsi", "beta", "s"), arrays, strict=True))

    def previous_of(self, loop, it) -> dict:
        """What an iteration learns from, from the engine's iteration ``it``: its Ŵ_Ξ, Ŵ_Ψ and
        β̂ traces."""
        xi = [loop.signals.index(f"W_xi_{j}") for j in range(1, L_XI + 1)]
        psi = [loop.signals.index(f"W_psi_{j}") for j in range(1, L_PSI + 1)]
        beta = np.ascontiguousarray(it.Y[:, loop.states.index("beta_ode")])
        return {"Wxi": np.ascontiguousarray(it.S[:, xi]),
                "Wpsi": np.ascontiguousarray(it.S[:, psi]), "beta": beta,
                "n_valid": it.n_valid}  # fmt: skip
