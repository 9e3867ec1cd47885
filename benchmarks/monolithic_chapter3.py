"""Chapter 3 experiment 1 as one hand-written numba loop: the yardstick for the engine.

Nothing here goes through ``ailc_cli``'s compiled code: plant (3.59), dead zone (2.3), boundary
layer (2.6)-(2.8), the RBF nets (3.3) with §3.5.1's centres, controller (3.25) and laws
(3.26)-(3.28) are hard-coded with exp 1's numbers and the same arithmetic as the engine
(classical RK4 with the same stage order; delayed states x(0) before t = 0, linear interpolation
on the grid and towards the stage value inside the step; the previous iteration's Ŵ_Ξ, Ŵ_Ψ and
β̂ traces read by linear interpolation at the stage times; the same expressions in the same
order), so that it reproduces the engine's ∫s² to round-off.

What it leaves out is what a generic engine adds: named tuples, a signal vector of 68 entries
written on every grid point, the health check of every signal, the actuator and law switches.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

# §3.5.1 experiment 1
LAM, K, GAMMA, Q1, Q2, Q3 = 2.0, 3.0, 0.5, 1.0, 1.0, 0.01
EPSILON = LAM * 1.0 + 1.0  # ε = λ ε1 + ε2 = 3
B_R, B_L = 0.25, -0.25
L_XI, L_PSI = 30, 20
BOUND = 1.0e8


def _centres(l: int, w) -> np.ndarray:
    j = np.arange(1, l + 1, dtype=np.float64)
    return ((2.0 * j - l) / l)[:, None] * np.asarray(w, dtype=np.float64)[None, :]


C_XI = _centres(L_XI, [2.0, 3.0, 1.0, 1.5])
C_PSI = _centres(L_PSI, [2.0, 3.0])
INV_W2 = 1.0 / (2.0**2)  # σ = 2


@njit(cache=True)
def _prev(trace, last, pos_t, j):  # pragma: no cover
    i = int(pos_t)
    if i >= last:
        return trace[last, j]
    a = pos_t - i
    return (1.0 - a) * trace[i, j] + a * trace[i + 1, j]


@njit(cache=True)
def _delayed(X, n, dt, t, x, td, j):  # pragma: no cover
    if td <= 0.0:
        return X[0, j]
    tn = n * dt
    if td >= tn:
        if t <= tn:
            return X[n, j]
        a = (td - tn) / (t - tn)
        return (1.0 - a) * X[n, j] + a * x[j]
    pos = td / dt
    i = int(pos)
    if i >= n:
        i = n - 1
    a = pos - i
    return (1.0 - a) * X[i, j] + a * X[i + 1, j]


@njit(cache=True)
def chapter3_exp1(x0, beta0, prev_xi, prev_psi, prev_beta, noise, dt, n_steps, c_xi, c_psi,
                  inv_w2, X, Wxi, Wpsi, s_out):  # fmt: skip  # pragma: no cover
    """One iteration from x(0) = ``x0``, β̂(0) = ``beta0``; ``prev_*`` are iteration k−1's
    grid traces (zeros for k = 1). Fills ``X`` (x1, x2, β̂), ``Wxi``, ``Wpsi`` and ``s_out``;
    returns the number of valid grid rows."""
    h = 0.5 * dt
    last = prev_xi.shape[0] - 1
    k = np.empty((4, 3))
    x = np.empty(3)
    ph_xi = np.empty(L_XI)
    ph_psi = np.empty(L_PSI)
    wx = np.empty(L_XI)
    wp = np.empty(L_PSI)
    X[0, 0], X[0, 1], X[0, 2] = x0[0], x0[1], beta0
    for n in range(n_steps + 1):
        tn = n * dt
        rand = noise[n, 0]
        for stage in range(4):
            if stage == 0:
                t = tn
                for i in range(3):
                    x[i] = X[n, i]
            elif stage == 3:
                t = tn + dt
                for i in range(3):
                    x[i] = X[n, i] + dt * k[2, i]
            else:
                t = tn + h
                for i in range(3):
                    x[i] = X[n, i] + h * k[stage - 1, i]
            x1, x2, beta = x[0], x[1], x[2]
            sin_t = math.sin(t)
            yd = math.sin(t)
            yd1 = math.sin(t + 0.5 * math.pi)
            yd2 = math.sin(t + math.pi)
            e1 = x1 - yd
            e2 = x2 - yd1
            e_s = LAM * e1 + e2
            eta = EPSILON * math.exp(-K * t)  # (2.7)
            if math.fabs(e_s) <= eta:  # (2.6): 0 inside the layer
                s = 0.0
            elif e_s > 0.0:
                s = e_s - eta
            else:
                s = e_s + eta
            mu = LAM * e2 + K * e_s - yd2
            z0, z1, z2, z3 = x1, x2, yd, yd1
            for j in range(L_XI):  # Φ_Ξ([X, X_d]) (3.20)
                r0 = z0 - c_xi[j, 0]
                d2 = 0.0 + r0 * r0
                r1 = z1 - c_xi[j, 1]
                d2 += r1 * r1
                r2 = z2 - c_xi[j, 2]
                d2 += r2 * r2
                r3 = z3 - c_xi[j, 3]
                d2 += r3 * r3
                ph_xi[j] = math.exp(-d2 * inv_w2)
            for j in range(L_PSI):  # Φ_Ψ(X) (3.21)
                r0 = z0 - c_psi[j, 0]
                d2 = 0.0 + r0 * r0
                r1 = z1 - c_psi[j, 1]
                d2 += r1 * r1
                ph_psi[j] = math.exp(-d2 * inv_w2)
            robust = 1.0 + math.fabs(mu)
            pos = t / dt
            xi_out = 0.0
            for j in range(L_XI):  # (3.26)
                wx[j] = _prev(prev_xi, last, pos, j) + Q1 * s * ph_xi[j]
                xi_out += wx[j] * ph_xi[j]
            smu = s * mu
            psi_out = 0.0
            for j in range(L_PSI):  # (3.27)
                wp[j] = _prev(prev_psi, last, pos, j) + Q2 * smu * ph_psi[j]
                psi_out += wp[j] * ph_psi[j]
            beta_prev = _prev(prev_beta, last, pos, 0)
            dbeta = (-GAMMA * beta + GAMMA * beta_prev + Q3 * math.fabs(s) * robust) / (1.0 - GAMMA)
            r = e_s / eta
            sat = (1.0 if r > 0.0 else (-1.0 if r < 0.0 else 0.0)) * min(math.fabs(r), 1.0)
            v = -xi_out - psi_out * mu - sat * beta * robust  # (3.25)
            m = 1.0 + 0.2 * math.sin(1.0 * t)  # dead zone (2.3)
            if v >= B_R:
                u = m * (v - B_R)
            elif v <= B_L:
                u = m * (v - B_L)
            else:
                u = 0.0
            tau1 = 0.5 + 0.5 * math.sin(1.0 * t) + 0.0 * math.cos(1.0 * t)
            tau2 = 1.0 + 0.0 * math.sin(1.0 * t) + -0.5 * math.cos(1.0 * t)
            x1d = _delayed(X, n, dt, t, x, t - tau1, 0)
            x2d = _delayed(X, n, dt, t, x, t - tau2, 1)
            p = x1 * x2  # plant (3.59)
            f = -p * math.sin(p)
            sp = math.sin(p)
            cg = math.cos(2.0 * t)
            g = 1.0 * (0.9 + 0.1 * cg * cg * sp * sp)
            hh = (
                0.2
                * sin_t
                * math.exp(-math.fabs(math.cos(2.0 * t)))
                * (x1d * math.sin(x1d) + x2d * math.sin(x2d))
            )
            d = 0.5 * rand * sin_t
            k[stage, 0] = x2
            k[stage, 1] = f + hh + g * u + d
            k[stage, 2] = dbeta
            if stage == 0:
                for j in range(L_XI):
                    Wxi[n, j] = wx[j]
                for j in range(L_PSI):
                    Wpsi[n, j] = wp[j]
                s_out[n] = s
                if n == n_steps:
                    return n_steps + 1
        for j in range(3):
            X[n + 1, j] = X[n, j] + dt / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
            if not (math.fabs(X[n + 1, j]) <= BOUND):
                return n + 1
    return n_steps + 1


class Chapter3Exp1:
    """The yardstick as bench.py uses it: run an iteration, time one, and its ∫s²."""

    def __init__(self, cfg):
        self.dt = float(cfg.dt)
        self.n_steps = int(round(float(cfg.T) / self.dt))
        self.t = np.arange(self.n_steps + 1) * self.dt

    def _arrays(self):
        n = self.n_steps + 1
        return np.zeros((n, 3)), np.zeros((n, L_XI)), np.zeros((n, L_PSI)), np.zeros(n)

    def _prev(self, previous):
        n = self.n_steps + 1
        if previous is None:  # Ŵ_0 = 0, β̂_0 ≡ 0, β̂_1(0) = 0
            return np.zeros((n, L_XI)), np.zeros((n, L_PSI)), np.zeros((n, 1)), 0.0
        X = previous["X"]
        return previous["Wxi"], previous["Wpsi"], X[:, 2:3].copy(), X[-1, 2]

    def _call(self, x0, noise, previous, arrays):
        X, Wxi, Wpsi, s = arrays
        pxi, ppsi, pbeta, beta0 = self._prev(previous)
        args = (np.asarray(x0, dtype=np.float64), beta0, pxi, ppsi, pbeta, noise, self.dt,
                self.n_steps, C_XI, C_PSI, INV_W2, X, Wxi, Wpsi, s)  # fmt: skip
        return args

    def run(self, x0, noise, previous):
        """Iteration from ``x0`` learning from ``previous`` (a result of this method, or None)."""
        arrays = self._arrays()
        n_valid = chapter3_exp1(*self._call(x0, noise, previous, arrays))
        X, Wxi, Wpsi, s = arrays
        return {"X": X, "Wxi": Wxi, "Wpsi": Wpsi, "s": s, "n_valid": n_valid}

    def time(self, x0, noise, previous) -> float:
        """Wall time of the compiled call alone (arrays allocated before the clock starts)."""
        args = self._call(x0, noise, previous, self._arrays())
        start = time.perf_counter()
        chapter3_exp1(*args)
        return time.perf_counter() - start

    def int_s2(self, result) -> float:
        return float(np.trapezoid(result["s"] ** 2, self.t))
