"""Chapter 2 experiment 1 as one hand-written numba loop: the yardstick for the engine.

Nothing here goes through ``ailc_cli``: plant (2.56), dead zone (2.3), boundary layer
(2.6)-(2.8), controller (2.23) and law (2.24) are hard-coded with §2.5's numbers, with the same
arithmetic as the engine (classical RK4 with the same stage order, delayed states by the same
linear interpolation — x(0) before t = 0, the current stage value inside the step —, the
previous iteration's β̂ trace read by linear interpolation at the stage times, the same
expressions in the same order), so that it reproduces the engine's traces to round-off.

What it does not do, on purpose, is what a generic engine adds: it integrates only the two
plant states (the AILC law (2.24) is algebraic), stores only the traces the experiment needs
(x, β̂ and s on the grid), checks only the plant state for divergence, and passes scalars
instead of named tuples.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

# §2.5 experiment 1 (its learning gain q = 1 is an argument of the kernel, so that a sweep over
# q can run the same code: the class below reads it from the config)
LAM, K, K1, B = 2.0, 3.0, 2.0, 5.0
EPSILON = LAM * 1.0 + 1.0  # ε = λ ε1 + ε2 = 3
B_R, B_L = 0.25, -0.25
BOUND = 1.0e8


@njit(cache=True)
def chapter2_exp1(x0, q, prev_beta, dt, n_steps, X, beta, s_out):  # pragma: no cover
    """One iteration on the grid t_n = n dt, n = 0..n_steps, from x(0) = ``x0``, learning gain
    ``q`` of (2.24).

    ``prev_beta`` is β̂_{k−1} on the grid (zeros for k = 1); fills ``X`` (states), ``beta``
    (β̂_k) and ``s_out`` (s_k). Returns the number of valid grid rows (n_steps + 1 unless the
    state left ``BOUND``).
    """
    h = 0.5 * dt
    last = prev_beta.shape[0] - 1
    k = np.empty((4, 2))  # RK4 slopes k1..k4 of (x1, x2)
    X[0, 0] = x0[0]
    X[0, 1] = x0[1]
    for n in range(n_steps + 1):
        tn = n * dt
        for stage in range(4):
            if stage == 0:
                t = tn
                x1 = X[n, 0]
                x2 = X[n, 1]
            elif stage == 3:
                t = tn + dt
                x1 = X[n, 0] + dt * k[2, 0]
                x2 = X[n, 1] + dt * k[2, 1]
            else:
                t = tn + h
                x1 = X[n, 0] + h * k[stage - 1, 0]
                x2 = X[n, 1] + h * k[stage - 1, 1]
            sin_t = math.sin(t)
            # X_d = [sin t, cos t], y_d'' = −sin t, written as the engine's sum of sinusoids
            # writes them (sin(t + rπ/2)) so that the arithmetic is the same to the last bit
            yd = math.sin(t)
            yd1 = math.sin(t + 0.5 * math.pi)
            yd2 = math.sin(t + math.pi)
            e1 = x1 - yd
            e2 = x2 - yd1
            e_s = LAM * e1 + e2
            eta = EPSILON * math.exp(-K * t)  # (2.7)
            if math.fabs(e_s) <= eta:  # s = e_s − η sat(e_s/η)  (2.6), (2.8): 0 inside
                s = 0.0
            elif e_s > 0.0:
                s = e_s - eta
            else:
                s = e_s + eta
            mu = LAM * e2 + K * e_s - yd2  # (2.12)
            r = s / eta  # tanh²(s/η)/s, 0 at s = 0
            if math.fabs(r) < 1e-6:
                t2s = r / eta
            else:
                th = math.tanh(r)
                t2s = th * th / s
            w = 0.5 * B * t2s * (e1 * e1 + e2 * e2)
            # Φ = [1, μ + w h1², s, w h2²] (2.22), h1 = h2 = 1; v = −β̂ᵀΦ − K1 s (2.23);
            # β̂_k(t) = β̂_{k−1}(t) + q s Φ (2.24), β̂_{k−1} interpolated on its grid
            pos = t / dt
            i = int(pos)
            if i >= last:
                p0, p1 = prev_beta[last, 0], prev_beta[last, 1]
                p2, p3 = prev_beta[last, 2], prev_beta[last, 3]
            else:
                a = pos - i
                p0 = (1.0 - a) * prev_beta[i, 0] + a * prev_beta[i + 1, 0]
                p1 = (1.0 - a) * prev_beta[i, 1] + a * prev_beta[i + 1, 1]
                p2 = (1.0 - a) * prev_beta[i, 2] + a * prev_beta[i + 1, 2]
                p3 = (1.0 - a) * prev_beta[i, 3] + a * prev_beta[i + 1, 3]
            phi1 = mu + w
            b0 = p0 + q * s * 1.0
            b1 = p1 + q * s * phi1
            b2 = p2 + q * s * s
            b3 = p3 + q * s * w
            v = -K1 * s
            v -= b0 * 1.0
            v -= b1 * phi1
            v -= b2 * s
            v -= b3 * w
            m = 1.0 + 0.2 * math.sin(t)  # dead zone (2.3)
            if v >= B_R:
                u = m * (v - B_R)
            elif v <= B_L:
                u = m * (v - B_L)
            else:
                u = 0.0
            # x_τ = x(t − τ(t)), τ = 0.5(1 + sin t): x(0) before 0, interpolated on the grid,
            # and between X[n] and the stage value inside the current step
            td = t - 0.5 * (1.0 + sin_t)
            if td <= 0.0:
                x1d, x2d = X[0, 0], X[0, 1]
            elif td >= tn:
                if t <= tn:
                    x1d, x2d = X[n, 0], X[n, 1]
                else:
                    a = (td - tn) / (t - tn)
                    x1d = (1.0 - a) * X[n, 0] + a * x1
                    x2d = (1.0 - a) * X[n, 1] + a * x2
            else:
                pos = td / dt
                j = int(pos)
                if j >= n:
                    j = n - 1
                a = pos - j
                x1d = (1.0 - a) * X[j, 0] + a * X[j + 1, 0]
                x2d = (1.0 - a) * X[j, 1] + a * X[j + 1, 1]
            theta = math.fabs(math.cos(t))  # plant (2.56)
            f = -(x1 + x2) * theta + math.exp(-theta * (x1d * x1d + x2d * x2d))
            g = 1.0 * (2.0 + 0.5 * sin_t)
            k[stage, 0] = x2
            k[stage, 1] = f + g * u + 0.1 * sin_t
            if stage == 0:
                beta[n, 0], beta[n, 1], beta[n, 2], beta[n, 3] = b0, b1, b2, b3
                s_out[n] = s
                if n == n_steps:
                    return n_steps + 1
        for j in range(2):
            X[n + 1, j] = X[n, j] + dt / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
            if not (math.fabs(X[n + 1, j]) <= BOUND):
                return n + 1
    return n_steps + 1


class Chapter2Exp1:
    """The yardstick as bench.py uses it: run an iteration, time one, and its ∫s²."""

    def __init__(self, cfg):
        self.dt = float(cfg.dt)
        self.q = float(cfg.q)
        self.n_steps = int(round(float(cfg.T) / self.dt))
        self.t = np.arange(self.n_steps + 1) * self.dt

    def _arrays(self):
        n = self.n_steps + 1
        return np.zeros((n, 2)), np.zeros((n, 4)), np.zeros(n)

    def _prev(self, previous):
        return np.zeros((self.n_steps + 1, 4)) if previous is None else previous["beta"]

    def run(self, x0, noise, previous):
        """Iteration from ``x0`` learning from ``previous`` (a result of this method, or None)."""
        X, beta, s = self._arrays()
        x0 = np.asarray(x0, dtype=np.float64)
        n_valid = chapter2_exp1(x0, self.q, self._prev(previous), self.dt, self.n_steps, X, beta, s)
        return {"X": X, "beta": beta, "s": s, "n_valid": n_valid}

    def time(self, x0, noise, previous) -> float:
        """Wall time of the compiled call alone (arrays allocated before the clock starts)."""
        X, beta, s = self._arrays()
        x0 = np.asarray(x0, dtype=np.float64)
        prev = self._prev(previous)
        start = time.perf_counter()
        chapter2_exp1(x0, self.q, prev, self.dt, self.n_steps, X, beta, s)
        return time.perf_counter() - start

    def int_s2(self, result) -> float:
        return float(np.trapezoid(result["s"] ** 2, self.t))
