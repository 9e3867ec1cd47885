"""Chapter 4 experiment 1 as a researcher would write it in numba: the engine's yardstick.

Plant (4.59) behind the backlash-like hysteresis (4.3), boundary layer (2.6)-(2.8), the RBF net
(3.3) on Z = [X, X_d, ÿ_d] (4.28) with §4.5.1's centres, the Nussbaum controller (4.30) with
N(ζ) = ζ² cos ζ and laws (4.31)-(4.32) with exp 1's numbers, written straight from the book and
nothing from ``ailc_cli``: scalars, y_d = sin t in closed form (ẏ_d = cos t, ÿ_d = −sin t), sin t
and cos t computed once per stage time and shared by the reference, the net's input, the plant's
h and d (the other trig of t, of the delays and of g and h, once each); the basis φ_j(Z) computed
once per stage, one neuron at a time, into Ŵ_k (4.31) and Ŵ_kᵀφ; the four states x1, x2, ε̂, ζ
integrated by classical RK4; the signals computed where RK4 needs them, and the states, Ŵ_k and s
stored on the grid only. The previous iteration's Ŵ and ε̂ are read where the stages need them:
on the grid at t_n and t_n + dt, the mean of the two in the middle. Delayed states x(t − τ(t)) are
interpolated linearly on the grid (x(0) before t = 0) and, inside the step being taken, towards
the stage state. (4.3) is rate independent: over a step u follows v from the grid point t_n,
du/dv = α sgn(Δv)(c v − u) + B1 solved exactly from (u(t_n), v(t_n)) (u_k(0) = 0). The random
factor of d(t) is held over each step.

It solves the same discretised equations as the engine under ``solver=rk4``, with its own
arithmetic: ∫s² agrees over [0, 3.5] s to round-off (``AGREE_T`` in bench.py). After that the
closed loop chatters, and fixed-step RK4 amplifies one-ulp differences in the trajectory.
"""

from __future__ import annotations

import math

import numpy as np
from natural_pieces import NaturalLoop, history, layer_s
from numba import njit

# §4.5.1 experiment 1
LAM, K, K1, Q1, Q2, GAMMA = 2.0, 2.0, 1.0, 0.8, 0.1, 0.5
EPSILON = LAM * 1.0 + 1.0  # ε = λ ε1 + ε2 = 3  (2.7)
ALPHA, C, B1 = 1.0, 1.1635, 0.345  # hysteresis (4.3)
L, SIGMA = 30, 2.0  # l neurons of width σ (3.3)
BOUND = 1.0e8
# centres μ_j = (1/l)(2j − l)[2, 3, 2, 3, 3], j = 1..l  (§4.5.1)
CENTRES = ((2.0 * np.arange(1, L + 1) - L) / L)[:, None] * np.array([2.0, 3.0, 2.0, 3.0, 3.0])


@njit(inline="always")
def _backlash(u_n, v_n, v):  # pragma: no cover
    """u of (4.3) once v has moved (monotonically) from v_n to v, from u = u_n: with w = u − c v,
    dw/dv = −α sgn(Δv) w + B1 − c, so w = w_n e^{−x} + (B1 − c) Δv (1 − e^{−x})/x, x = α|Δv|."""
    dv = v - v_n
    x = ALPHA * math.fabs(dv)
    phi1 = 1.0 - 0.5 * x if x < 1e-12 else -math.expm1(-x) / x
    return C * v + (u_n - C * v_n) * math.exp(-x) + (B1 - C) * dv * phi1


@njit(inline="always")
def _f(t, x1, x2, eps, zeta, X, n, dt, pw, peps, rand, u_n, v_n, started, centres,
       w):  # fmt: skip  # pragma: no cover
    """ẋ1, ẋ2 of (4.59) behind (4.3) under (4.30), ε̂' (4.32) and ζ' at t, from Ŵ_{k−1}(t) = ``pw``
    and ε̂_{k−1}(t) = ``peps``; writes Ŵ_k(t) (4.31) into ``w``; also s, u and v."""
    st, ct = math.sin(t), math.cos(t)
    e1, e2 = x1 - st, x2 - ct
    es = LAM * e1 + e2
    eta = EPSILON * math.exp(-K * t)  # (2.7)
    s = layer_s(es, eta)  # (2.6), (2.8)
    w_out = 0.0
    for j in range(L):  # φ_j(Z) (3.3), Z = [x1, x2, y_d, ẏ_d, ÿ_d] (4.28)
        r0, r1 = x1 - centres[j, 0], x2 - centres[j, 1]
        r2, r3, r4 = st - centres[j, 2], ct - centres[j, 3], -st - centres[j, 4]
        phi = math.exp(-(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3 + r4 * r4) / (SIGMA * SIGMA))
        wj = pw[j] + Q1 * s * phi  # (4.31)
        w[j] = wj
        w_out += wj * phi
    alpha = K1 * s + w_out + min(max(es / eta, -1.0), 1.0) * eps  # (4.30)
    v = zeta * zeta * math.cos(zeta) * alpha  # v = N(ζ) α, N(ζ) = ζ² cos ζ
    u = _backlash(u_n, v_n, v) if started else u_n  # (4.3); u_k(0) = 0
    deps = (GAMMA * (peps - eps) + Q2 * math.fabs(s)) / (1.0 - GAMMA)  # (4.32)
    tau1 = 0.5 * (1.0 + math.sin(0.3 * t))  # τ1 = 0.5(1 + sin 0.3t), τ2 = 0.8(1 + sin 0.5t)
    tau2 = 0.8 * (1.0 + math.sin(0.5 * t))
    x1d = history(X, n, dt, t, x1, t - tau1, 0)
    x2d = history(X, n, dt, t, x2, t - tau2, 1)
    p = x1 * x2  # (4.59)
    sp = math.sin(p)
    cg = math.cos(0.5 * t)
    g = 0.7 + 0.3 * cg * cg * sp * sp
    xs = x1d * math.sin(x1d) + x2d * math.sin(x2d)
    hx = 0.2 * st * math.exp(-math.fabs(math.cos(2.0 * t))) * xs
    return x2, -p * sp + hx + g * u + 0.5 * rand * st, deps, s * alpha, s, u, v


@njit
def chapter4_exp1(x0, eps0, zeta0, PW, PX, noise, dt, n_steps, centres, X, W,
                  s_out):  # fmt: skip  # pragma: no cover
    """One iteration on t_n = n dt, n = 0..n_steps, from x(0) = ``x0``, ε̂(0) = ``eps0``,
    ζ(0) = ``zeta0``; Ŵ_{k−1} = ``PW`` and ε̂_{k−1} = ``PX[:, 2]`` on the grid (zeros for k = 1).
    Fills ``X`` (x1, x2, ε̂, ζ), ``W`` (Ŵ_k) and ``s_out``; returns the number of valid grid rows
    (n_steps + 1 unless a state left ``BOUND``)."""
    X[0, 0], X[0, 1], X[0, 2], X[0, 3] = x0[0], x0[1], eps0, zeta0
    h = 0.5 * dt
    pm = np.empty(L)  # Ŵ_{k−1} at the midpoint of the step
    w = np.empty(L)  # Ŵ_k at the stages off the grid
    u_n, v_n = 0.0, 0.0  # (4.3)'s memory: u and v at the last grid point
    for n in range(n_steps + 1):
        t = n * dt
        x1, x2, ep, ze = X[n, 0], X[n, 1], X[n, 2], X[n, 3]
        rand = noise[n, 0]
        a1, a2, a3, a4, s, u, v = _f(t, x1, x2, ep, ze, X, n, dt, PW[n], PX[n, 2], rand, u_n, v_n,
                                     n > 0, centres, W[n])  # fmt: skip
        s_out[n] = s
        u_n, v_n = u, v
        if n == n_steps:
            break
        for j in range(L):
            pm[j] = 0.5 * (PW[n, j] + PW[n + 1, j])
        em = 0.5 * (PX[n, 2] + PX[n + 1, 2])
        b1, b2, b3, b4, _, _, _ = _f(t + h, x1 + h * a1, x2 + h * a2, ep + h * a3, ze + h * a4, X,
                                     n, dt, pm, em, rand, u_n, v_n, True, centres, w)  # fmt: skip
        c1, c2, c3, c4, _, _, _ = _f(t + h, x1 + h * b1, x2 + h * b2, ep + h * b3, ze + h * b4, X,
                                     n, dt, pm, em, rand, u_n, v_n, True, centres, w)  # fmt: skip
        d1, d2, d3, d4, _, _, _ = _f(t + dt, x1 + dt * c1, x2 + dt * c2, ep + dt * c3,
                                     ze + dt * c4, X, n, dt, PW[n + 1], PX[n + 1, 2], rand, u_n,
                                     v_n, True, centres, w)  # fmt: skip
        X[n + 1, 0] = x1 + dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        X[n + 1, 1] = x2 + dt / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
        X[n + 1, 2] = ep + dt / 6.0 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        X[n + 1, 3] = ze + dt / 6.0 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
        for i in range(4):
            if not math.fabs(X[n + 1, i]) <= BOUND:
                return n + 1
    return n_steps + 1


class Chapter4Exp1(NaturalLoop):
    """The yardstick as bench.py uses it (:class:`natural_pieces.NaturalLoop`)."""

    kernel = staticmethod(chapter4_exp1)

    def __init__(self, cfg):
        super().__init__(cfg)
        self.zeta0 = float(cfg.zeta0)

    def _arrays(self):
        n = self.n_steps + 1
        return np.zeros((n, 4)), np.zeros((n, L)), np.zeros(n)

    def _args(self, x0, noise, previous, arrays):
        n = self.n_steps + 1
        if previous is None:  # Ŵ_0 = 0, ε̂_0 ≡ 0; ε̂_1(0) = 0, ζ_1(0) = zeta0
            PW, PX, eps0, zeta0 = np.zeros((n, L)), np.zeros((n, 4)), 0.0, self.zeta0
        else:  # ε̂_k(0) = ε̂_{k−1}(T) (4.32), ζ_k(0) = ζ_{k−1}(T) (4.30)
            PW, PX = previous["W"], previous["X"]
            eps0, zeta0 = PX[previous["n_valid"] - 1, 2], PX[previous["n_valid"] - 1, 3]
        return (x0, eps0, zeta0, PW, PX, noise, self.dt, self.n_steps, CENTRES, *arrays)

    def _result(self, arrays) -> dict:
        return dict(zip(("X", "W", "s"), arrays, strict=True))

    def previous_of(self, loop, it) -> dict:
        """What an iteration learns from, from the engine's iteration ``it``: its states (ε̂ and
        ζ among them) and Ŵ traces."""
        w = [loop.signals.index(f"W_{j}") for j in range(1, L + 1)]
        return {"X": np.ascontiguousarray(it.Y[:, :4]), "W": np.ascontiguousarray(it.S[:, w]),
                "n_valid": it.n_valid}  # fmt: skip
