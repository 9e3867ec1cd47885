"""What tabulating the time functions would buy: chapter 2 exp 1 with its functions of t alone read
from a per-run table, as the reference already is (issue 24, item 4; docs/performance.md).

An ILC trial repeats, so a component's functions of t alone (the delay τ(t), θ(t) = |cos t|,
g(t), d(t) of plant (2.56), the dead zone's slope m(t) (2.3), the layer's η(t) (2.7)) are the
same in every iteration: evaluated once per run at the RK4 stage times, they cost a table read
per stage instead of a call of sin, cos or exp. Two scratch loops, built from the engine's own
pieces (its RK4 loop, the book's law and components) with a copy of chapter 2's ``rhs`` that
reads them from extra rows of the reference table:

- *clocked*: every function of t alone from the table;
- *partly clocked*: τ and η from the table (what needs no change of the plant and actuator
  contracts: ``taus`` is a function of t alone, η the controller's own), the plant's ``accel``
  and the dead zone's ``actuate`` as they are.

Both must reproduce the engine's traces bit for bit (same expressions at the same stage times);
then each, the engine and the natural loop (natural_chapter2.py) are timed interleaved.

    .venv/bin/python benchmarks/clock_study.py
"""

from __future__ import annotations

import math
import sys
import time
import types
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]

from natural_chapter2 import chapter2_exp1  # noqa: E402

from ailc_cli.components.boundary_layer import s_error, tanh2_over_s  # noqa: E402
from ailc_cli.engine import loop as L  # noqa: E402
from ailc_cli.running.experiment import build_loop, compose  # noqa: E402
from ailc_cli.schemes import chapter2 as C  # noqa: E402

# The scratch rhs read what the loop's table rows give them: Yd[0] the reference, Yd[1] = (τ, θ,
# m), Yd[2] = (g, d, η) at the stage time; the names below come from the engine's scope.
# ruff: noqa: F821


def _rhs_study(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, dy, sig):  # pragma: no cover
    """Chapter 2's rhs with τ and η from the table; with ``ALL`` (a constant of the compiled
    copy) θ, g, d and the dead zone's m too, else the plant's ``accel`` and the actuator's
    ``actuate`` as they are."""
    g = p.gains
    x1, x2 = y[0], y[1]
    yd, yd1, yd2 = Yd[0, 0], Yd[0, 1], Yd[0, 2]
    tau, eta_t = Yd[1, 0], Yd[2, 2]
    e1, e2 = x1 - yd, x2 - yd1
    e_s = g.lam * e1 + e2
    s = s_error(e_s, eta_t)
    mu = g.lam * e2 + g.K * e_s - yd2
    w = 0.5 * g.b * tanh2_over_s(s, eta_t) * (e1 * e1 + e2 * e2)
    sig[_PHI] = 1.0
    sig[_PHI + 1] = mu + w * g.h1 * g.h1
    sig[_PHI + 2] = s
    sig[_PHI + 3] = w * g.h2 * g.h2
    weight_law(prev_S, p.dt, t, _BETA, g.q, s, sig[_PHI : _PHI + 4], sig, p.law)
    for i in range(4):
        dy[_BETA_Y + i] = 0.0
    v = -g.K1 * s
    for i in range(4):
        v -= sig[_BETA + i] * sig[_PHI + i]
    if ALL:
        a, m = p.actuator, Yd[1, 2]
        if v >= a.b_r:
            u = m * (v - a.b_r)
        elif v <= a.b_l:
            u = m * (v - a.b_l)
        else:
            u = 0.0
    else:
        u = actuate(v, t, z, p.actuator)
    x1_tau = delayed(Y, n, p.dt, t, y, t - tau, 0)
    x2_tau = delayed(Y, n, p.dt, t, y, t - tau, 1)
    dy[0] = x2
    if ALL:
        theta = Yd[1, 1]
        f = -(x1 + x2) * theta + math.exp(-theta * (x1_tau * x1_tau + x2_tau * x2_tau))
        dy[1] = f + Yd[2, 0] * u + Yd[2, 1]
    else:
        dy[1] = plant_accel(t, x1, x2, x1_tau, x2_tau, u, noise[0], p.plant)
    sig[SIG.y_d], sig[SIG.y_d1], sig[SIG.y_d2] = yd, yd1, yd2
    sig[SIG.e1], sig[SIG.e2], sig[SIG.e_s], sig[SIG.eta], sig[SIG.s] = e1, e2, e_s, eta_t, s
    sig[SIG.mu], sig[SIG.v], sig[SIG.u], sig[SIG.x1_tau], sig[SIG.x2_tau] = mu, v, u, x1_tau, x2_tau


def _table(loop, dt: float, n_steps: int) -> np.ndarray:
    """The reference table with the time functions as two more rows, at the stage times as the
    RK4 loop forms them (t_n, t_n + dt/2, t_n + dt)."""
    R = loop.reference_table(dt, n_steps)
    P, A, G = loop.params.plant, loop.params.actuator, loop.params.gains
    out = np.zeros((3 * n_steps + 1, 3, 3))
    out[:, 0, :] = R[:, 0, :]
    h = 0.5 * dt
    for n in range(n_steps + 1):
        t = n * dt
        for j, ts in enumerate((t, t + h, t + dt) if n < n_steps else (t,)):
            out[3 * n + j, 1] = (P.tau_amp * (1.0 + math.sin(ts)), math.fabs(math.cos(ts)),
                                 A.m0 + A.m_amp * math.sin(A.m_omega * ts))  # fmt: skip
            out[3 * n + j, 2] = (P.g_sign * (P.g0 + P.g_amp * math.sin(ts)),
                                 P.d_amp * math.sin(ts),
                                 max(G.epsilon * math.exp(-G.K * ts), G.eta_min))  # fmt: skip
    return out


def _compiled(loop, every: bool, name: str):
    """The RK4 loop around :func:`_rhs_study` (``ALL`` = ``every``)."""
    scope = dict(loop.integrate._rhs.__globals__, s_error=L.inlined(s_error),
                 tanh2_over_s=L.inlined(tanh2_over_s), _PHI=C._PHI, _BETA=C._BETA,
                 _BETA_Y=C._BETA_Y, SIG=C.SIG, math=math, ALL=every)  # fmt: skip
    copy = njit(types.FunctionType(_rhs_study.__code__, scope, f"rhs_{name}"))
    shape = L.Shape(len(loop.states), len(loop.signals), loop.n_noise, 3)
    return L.Loop(f"integrate_{name}", copy, loop.integrate._update).compiled(L.RK4, shape)


def main(reps: int = 300) -> None:
    dt = 1e-3
    cfg = compose("chapter2", ["exp=1", f"dt={dt}", "solver=rk4", "x0=[0.2,1.3]"])
    loop = build_loop(cfg)
    n_steps = L.steps(cfg.T, dt)
    x0, noise, rk4 = np.array([0.2, 1.3]), np.zeros((n_steps + 1, 1)), L.Solver(L.RK4)
    table = _table(loop, dt, n_steps)
    it1 = L.run_iteration(loop, 1, x0, noise, None, cfg.T, dt, 1e8, rk4)
    it2 = L.run_iteration(loop, 2, x0, noise, it1, cfg.T, dt, 1e8, rk4)
    it3 = L.run_iteration(loop, 3, x0, noise, it2, cfg.T, dt, 1e8, rk4)
    loops = {
        "clocked": _compiled(loop, True, "clock_study"),
        "partly clocked": _compiled(loop, False, "clock_study_partly"),
    }

    def scratch(f):
        Y, S = np.zeros_like(it2.Y), np.zeros_like(it2.S)
        y0, z0 = loop.initial(x0, it2)
        start = time.perf_counter()
        f(y0, z0, loop.params, it2.Y, it2.S, noise, table, dt, n_steps, 1e8, Y, S)
        return time.perf_counter() - start, S

    for label, f in loops.items():
        if not np.array_equal(scratch(f)[1], it3.S):
            raise SystemExit(f"the {label} loop does not reproduce the engine's traces")
    X, B, s = np.zeros((n_steps + 1, 2)), np.zeros((n_steps + 1, 4)), np.zeros(n_steps + 1)
    prev = np.ascontiguousarray(it2.S[:, C.SIG.beta_hat1 : C.SIG.beta_hat1 + 4])
    times: dict[str, list[float]] = {"engine": [], "natural": [], **{k: [] for k in loops}}
    for _ in range(reps):
        start = time.perf_counter()
        chapter2_exp1(x0, float(cfg.q), prev, dt, n_steps, X, B, s)
        times["natural"].append(time.perf_counter() - start)
        times["engine"].append(L.run_iteration(loop, 3, x0, noise, it2, cfg.T, dt, 1e8, rk4).wall_s)
        for label, f in loops.items():
            times[label].append(scratch(f)[0])
    natural = float(np.median(times["natural"]))
    print(f"chapter 2 exp 1, dt = {dt:g}, medians of {reps} interleaved iterations "
          "(the scratch loops bit-identical to the engine):")  # fmt: skip
    for label, ts in times.items():
        m = float(np.median(ts))
        print(f"  {label:15s} {m * 1e3:7.3f} ms  {m / natural:5.2f}x the natural loop")


if __name__ == "__main__":
    main()
