"""Chapter 2 experiment 1 as a researcher would write it in numba: the engine's yardstick.

Plant (2.56), dead zone (2.3), boundary layer (2.6)-(2.8), controller (2.23) and law (2.24) with
§2.5's numbers, written straight from the book and nothing from ``ailc_cli``: scalars, y_d = sin t
in closed form (ẏ_d = cos t, ÿ_d = −sin t), sin t and cos t computed once per stage time and
shared by the reference, the delay, the plant and the dead zone; the two plant states integrated
by classical RK4; the signals computed where RK4 needs them, and x, β̂ and s stored on the grid
only. The previous iteration's β̂ is read where the stages need it: on the grid at t_n and
t_n + dt, the mean of the two in the middle. Delayed states x(t − τ(t)) are interpolated
linearly on the grid (x(0) before t = 0) and, inside the step being taken, towards the stage
state.

It solves the same discretised equations as the engine under ``solver=rk4``, with its own
arithmetic: ∫s² agrees over [0, 3.5] s to round-off (``AGREE_T`` in bench.py). After that the
closed loop chatters, and fixed-step RK4 amplifies one-ulp differences in the trajectory.
"""

from __future__ import annotations

import math

import numpy as np
from natural_pieces import NaturalLoop, dead_zone, history, layer_s
from numba import njit

# §2.5 experiment 1 (the learning gain q of (2.24) is an argument: bench.py reads it from cfg)
LAM, K, K1, B = 2.0, 3.0, 2.0, 5.0
EPSILON = LAM * 1.0 + 1.0  # ε = λ ε1 + ε2 = 3  (2.7)
B_R, B_L = 0.25, -0.25
BOUND = 1.0e8


@njit(inline="always")
def _control(t, x1, x2, p0, p1, p2, p3, q):  # pragma: no cover
    """u, s and β̂_k at (t, x) from β̂_{k−1}(t) = (p0, p1, p2, p3); also sin t and cos t."""
    st, ct = math.sin(t), math.cos(t)
    e1, e2 = x1 - st, x2 - ct
    es = LAM * e1 + e2
    eta = EPSILON * math.exp(-K * t)  # (2.7)
    s = layer_s(es, eta)  # (2.6), (2.8)
    mu = LAM * e2 + K * es + st  # (2.12), ÿ_d = −sin t
    r = s / eta  # tanh²(s/η)/s, 0 at s = 0 (Lemma 2.1)
    if math.fabs(r) < 1e-6:
        t2s = r / eta
    else:
        th = math.tanh(r)
        t2s = th * th / s
    w = 0.5 * B * t2s * (e1 * e1 + e2 * e2)
    phi1 = mu + w  # Φ = [1, μ + w, s, w] (2.22), h1 = h2 = 1
    b0 = p0 + q * s  # (2.24)
    b1 = p1 + q * s * phi1
    b2 = p2 + q * s * s
    b3 = p3 + q * s * w
    v = -K1 * s - b0 - b1 * phi1 - b2 * s - b3 * w  # (2.23)
    u = dead_zone(v, 1.0 + 0.2 * st, B_R, B_L)  # (2.3)
    return u, s, b0, b1, b2, b3, st, ct


@njit(inline="always")
def _f(t, x1, x2, X, n, dt, p0, p1, p2, p3, q):  # pragma: no cover
    """ẋ of (2.56) under (2.23), and s and β̂_k at t."""
    u, s, b0, b1, b2, b3, st, ct = _control(t, x1, x2, p0, p1, p2, p3, q)
    td = t - 0.5 * (1.0 + st)  # τ(t) = 0.5(1 + sin t)
    x1d = history(X, n, dt, t, x1, td, 0)
    x2d = history(X, n, dt, t, x2, td, 1)
    theta = math.fabs(ct)
    f = -(x1 + x2) * theta + math.exp(-theta * (x1d * x1d + x2d * x2d))
    return x2, f + (2.0 + 0.5 * st) * u + 0.1 * st, s, b0, b1, b2, b3


@njit
def chapter2_exp1(x0, q, P, dt, n_steps, X, beta, s_out):  # pragma: no cover
    """One iteration on t_n = n dt, n = 0..n_steps, from x(0) = ``x0``, learning gain ``q``,
    β̂_{k−1} = ``P`` on the grid (zeros for k = 1). Fills ``X``, ``beta`` (β̂_k) and ``s_out``;
    returns the number of valid grid rows (n_steps + 1 unless x left ``BOUND``)."""
    X[0, 0], X[0, 1] = x0[0], x0[1]
    h = 0.5 * dt
    for n in range(n_steps + 1):
        t = n * dt
        x1, x2 = X[n, 0], X[n, 1]
        a1, a2, s, b0, b1, b2, b3 = _f(t, x1, x2, X, n, dt, P[n, 0], P[n, 1], P[n, 2], P[n, 3], q)
        s_out[n] = s
        beta[n, 0], beta[n, 1], beta[n, 2], beta[n, 3] = b0, b1, b2, b3
        if n == n_steps:
            break
        m0, m1 = 0.5 * (P[n, 0] + P[n + 1, 0]), 0.5 * (P[n, 1] + P[n + 1, 1])
        m2, m3 = 0.5 * (P[n, 2] + P[n + 1, 2]), 0.5 * (P[n, 3] + P[n + 1, 3])
        b1_, b2_, _, _, _, _, _ = _f(t + h, x1 + h * a1, x2 + h * a2, X, n, dt, m0, m1, m2, m3, q)
        c1, c2, _, _, _, _, _ = _f(t + h, x1 + h * b1_, x2 + h * b2_, X, n, dt, m0, m1, m2, m3, q)
        d1, d2, _, _, _, _, _ = _f(t + dt, x1 + dt * c1, x2 + dt * c2, X, n, dt, P[n + 1, 0],
                                   P[n + 1, 1], P[n + 1, 2], P[n + 1, 3], q)  # fmt: skip
        X[n + 1, 0] = x1 + dt / 6.0 * (a1 + 2.0 * b1_ + 2.0 * c1 + d1)
        X[n + 1, 1] = x2 + dt / 6.0 * (a2 + 2.0 * b2_ + 2.0 * c2 + d2)
        if not (math.fabs(X[n + 1, 0]) <= BOUND and math.fabs(X[n + 1, 1]) <= BOUND):
            return n + 1
    return n_steps + 1


class Chapter2Exp1(NaturalLoop):
    """The yardstick as bench.py uses it (:class:`natural_pieces.NaturalLoop`)."""

    kernel = staticmethod(chapter2_exp1)

    def __init__(self, cfg):
        super().__init__(cfg)
        self.q = float(cfg.q)

    def _arrays(self):
        n = self.n_steps + 1
        return np.zeros((n, 2)), np.zeros((n, 4)), np.zeros(n)

    def _args(self, x0, noise, previous, arrays):
        prev = np.zeros((self.n_steps + 1, 4)) if previous is None else previous["beta"]
        return (x0, self.q, prev, self.dt, self.n_steps, *arrays)

    def _result(self, arrays) -> dict:
        return dict(zip(("X", "beta", "s"), arrays, strict=True))

    def previous_of(self, loop, it) -> dict:
        """What an iteration learns from, from the engine's iteration ``it``: its β̂ trace."""
        col = loop.signals.index("beta_hat1")
        return {"beta": np.ascontiguousarray(it.S[:, col : col + 4])}
