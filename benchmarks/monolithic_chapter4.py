"""Chapter 4 experiment 1 as one hand-written numba loop: the yardstick for the engine.

Nothing here goes through ``ailc_cli``'s compiled code: plant (4.59), backlash-like hysteresis
(4.3) advanced exactly with the increment of v (its memory (u_n, v_n) rolled after each grid
point, u_k(0) = 0), boundary layer (2.6)-(2.8), the RBF net (3.3) with §4.5.1's centres, the
Nussbaum controller (4.30) with N(ζ) = ζ² cos ζ and laws (4.31)-(4.32) are hard-coded with exp
1's numbers and the same arithmetic as the engine (see monolithic_chapter3.py), so that it
reproduces the engine's ∫s² to round-off.
"""

from __future__ import annotations

import math
import time

import numpy as np
from monolithic_chapter3 import _centres, _delayed, _prev
from numba import njit

# §4.5.1 experiment 1
LAM, K, K1, GAMMA, Q1, Q2 = 2.0, 2.0, 1.0, 0.5, 0.8, 0.1
EPSILON = LAM * 1.0 + 1.0  # ε = λ ε1 + ε2 = 3
ALPHA, C, B1 = 1.0, 1.1635, 0.345  # hysteresis (4.3)
L = 30
BOUND = 1.0e8
CENTRES = _centres(L, [2.0, 3.0, 2.0, 3.0, 3.0])
INV_W2 = 1.0 / (2.0**2)  # σ = 2


@njit(cache=True)
def _backlash(u_n, v_n, v):  # pragma: no cover
    dv = v - v_n
    x = ALPHA * math.fabs(dv)
    w_n = u_n - C * v_n
    if x < 1e-12:
        phi1 = 1.0 - 0.5 * x
    else:
        phi1 = -math.expm1(-x) / x
    return C * v + w_n * math.exp(-x) + (B1 - C) * dv * phi1


@njit(cache=True)
def chapter4_exp1(x0, eps0, zeta0, prev_w, prev_eps, noise, dt, n_steps, centres, inv_w2, X,
                  W, s_out):  # fmt: skip  # pragma: no cover
    """One iteration from x(0) = ``x0``, ε̂(0) = ``eps0``, ζ(0) = ``zeta0``; ``prev_*`` are
    iteration k−1's grid traces (zeros for k = 1). Fills ``X`` (x1, x2, ε̂, ζ), ``W`` and
    ``s_out``; returns the number of valid grid rows."""
    h = 0.5 * dt
    last = prev_w.shape[0] - 1
    k = np.empty((4, 4))
    x = np.empty(4)
    ph = np.empty(L)
    wk = np.empty(L)
    z = np.empty(5)
    X[0, 0], X[0, 1], X[0, 2], X[0, 3] = x0[0], x0[1], eps0, zeta0
    u_n, v_n, started = 0.0, 0.0, False  # hysteresis memory; u_k(0) = 0
    for n in range(n_steps + 1):
        tn = n * dt
        rand = noise[n, 0]
        for stage in range(4):
            if stage == 0:
                t = tn
                for i in range(4):
                    x[i] = X[n, i]
            elif stage == 3:
                t = tn + dt
                for i in range(4):
                    x[i] = X[n, i] + dt * k[2, i]
            else:
                t = tn + h
                for i in range(4):
                    x[i] = X[n, i] + h * k[stage - 1, i]
            x1, x2, eps_hat, zeta = x[0], x[1], x[2], x[3]
            sin_t = math.sin(t)
            yd = math.sin(t)
            yd1 = math.sin(t + 0.5 * math.pi)
            yd2 = math.sin(t + math.pi)
            e1 = x1 - yd
            e2 = x2 - yd1
            e_s = LAM * e1 + e2
            eta = EPSILON * math.exp(-K * t)
            if math.fabs(e_s) <= eta:
                s = 0.0
            elif e_s > 0.0:
                s = e_s - eta
            else:
                s = e_s + eta
            z[0], z[1], z[2], z[3], z[4] = x1, x2, yd, yd1, yd2  # Z = [X, X_d, y_d'']
            for j in range(L):
                d2 = 0.0
                for i in range(5):
                    r = z[i] - centres[j, i]
                    d2 += r * r
                ph[j] = math.exp(-d2 * inv_w2)
            pos = t / dt
            w_out = 0.0
            for j in range(L):  # (4.31)
                wk[j] = _prev(prev_w, last, pos, j) + Q1 * s * ph[j]
                w_out += wk[j] * ph[j]
            eps_prev = _prev(prev_eps, last, pos, 0)
            deps = (-GAMMA * eps_hat + GAMMA * eps_prev + Q2 * math.fabs(s)) / (1.0 - GAMMA)
            r = e_s / eta
            sat = (1.0 if r > 0.0 else (-1.0 if r < 0.0 else 0.0)) * min(math.fabs(r), 1.0)
            alpha = K1 * s + w_out + sat * eps_hat  # (4.30)
            n_zeta = zeta * zeta * math.cos(zeta)
            v = n_zeta * alpha
            u = _backlash(u_n, v_n, v) if started else u_n
            tau1 = 0.5 + 0.5 * math.sin(0.3 * t) + 0.0 * math.cos(0.3 * t)
            tau2 = 0.8 + 0.8 * math.sin(0.5 * t) + 0.0 * math.cos(0.5 * t)
            x1d = _delayed(X, n, dt, t, x, t - tau1, 0)
            x2d = _delayed(X, n, dt, t, x, t - tau2, 1)
            p = x1 * x2  # plant (4.59)
            f = -p * math.sin(p)
            sp = math.sin(p)
            cg = math.cos(0.5 * t)
            g = 1.0 * (0.7 + 0.3 * cg * cg * sp * sp)
            hh = (
                0.2
                * sin_t
                * math.exp(-math.fabs(math.cos(2.0 * t)))
                * (x1d * math.sin(x1d) + x2d * math.sin(x2d))
            )
            d = 0.5 * rand * sin_t
            k[stage, 0] = x2
            k[stage, 1] = f + hh + g * u + d
            k[stage, 2] = deps
            k[stage, 3] = s * alpha
            if stage == 0:
                for j in range(L):
                    W[n, j] = wk[j]
                s_out[n] = s
                u_n, v_n, started = u, v, True  # roll the hysteresis memory to t_n
                if n == n_steps:
                    return n_steps + 1
        for j in range(4):
            X[n + 1, j] = X[n, j] + dt / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
            if not (math.fabs(X[n + 1, j]) <= BOUND):
                return n + 1
    return n_steps + 1


class Chapter4Exp1:
    """The yardstick as bench.py uses it: run an iteration, time one, and its ∫s²."""

    def __init__(self, cfg):
        self.dt = float(cfg.dt)
        self.n_steps = int(round(float(cfg.T) / self.dt))
        self.t = np.arange(self.n_steps + 1) * self.dt
        self.zeta0 = float(cfg.zeta0)

    def _arrays(self):
        n = self.n_steps + 1
        return np.zeros((n, 4)), np.zeros((n, L)), np.zeros(n)

    def _call(self, x0, noise, previous, arrays):
        n = self.n_steps + 1
        if previous is None:  # Ŵ_0 = 0, ε̂_0 ≡ 0, ε̂_1(0) = 0, ζ_1(0) = zeta0
            pw, peps, eps0, zeta0 = np.zeros((n, L)), np.zeros((n, 1)), 0.0, self.zeta0
        else:
            Xp = previous["X"]
            pw, peps, eps0, zeta0 = previous["W"], Xp[:, 2:3].copy(), Xp[-1, 2], Xp[-1, 3]
        X, W, s = arrays
        return (np.asarray(x0, dtype=np.float64), eps0, zeta0, pw, peps, noise, self.dt,
                self.n_steps, CENTRES, INV_W2, X, W, s)  # fmt: skip

    def run(self, x0, noise, previous):
        """Iteration from ``x0`` learning from ``previous`` (a result of this method, or None)."""
        arrays = self._arrays()
        n_valid = chapter4_exp1(*self._call(x0, noise, previous, arrays))
        X, W, s = arrays
        return {"X": X, "W": W, "s": s, "n_valid": n_valid}

    def time(self, x0, noise, previous) -> float:
        """Wall time of the compiled call alone (arrays allocated before the clock starts)."""
        args = self._call(x0, noise, previous, self._arrays())
        start = time.perf_counter()
        chapter4_exp1(*args)
        return time.perf_counter() - start

    def int_s2(self, result) -> float:
        return float(np.trapezoid(result["s"] ** 2, self.t))
