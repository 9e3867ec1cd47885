"""The well-posed part of the step-size study (docs/convergence.md), and RK4's order.

Chapter 2's closed loop contains (b/2s)·tanh²(s/η)·‖e‖², which acts like b/(2s) once
η(t) = 3e^{−3t} ≪ |s|: at every zero crossing of s after t ≈ 3.5 s a perturbation of 1e-12
in x0 (or a different step, or a last-bit change in one expression) grows to ~1e-2 in x within
~0.01 s. What is computed before the first such crossing converges with dt like any smooth
problem; what is integrated across them has a round-off floor that no dt removes. The
tolerances below come from that study (benchmarks/convergence.py, docs/convergence.md).
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import math

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

from ailc_cli.engine.loop import RK4, ClosedLoop, Solver, bind, delayed, run_iteration
from ailc_cli.engine.reference import make_reference
from ailc_cli.running.experiment import simulate

X0 = "x0=[0.2,1.3]"
T_WINDOW = 3.5  # before the first crossing with η ≪ |s|: η(3.5) = 8e-5; runs part at t ≥ 3.8

# Relative tolerances between dt = 1e-3 (the default) and dt = 2.5e-4. Where the round-off
# floor dominates they come from it: 25 runs per dt (x0 and x0 moved by 1e-12 in 24
# directions), all 625 cross-dt pairs compared; the distributions have heavy tails (one kick
# more or less at a crossing), so the worst pair counts, not the standard deviation.
TOL = {
    # measured 9.9e-4; pairs: median 5.6e-3, worst 2.6e-2 -> 5e-2. Reproducible to ~1%, no better.
    "s2_k1": 5e-2,
    # measured 3.6e-3; pairs: median 4.3e-3, worst 7.5e-2 (iterations 2-10 add their own
    # kicks) -> 1.5e-1. Stable at the few-percent level, with rare 5-8% outliers.
    "s2_sum": 1.5e-1,
    # measured 4.1e-5; pairs: median 5.8e-5, worst 2.5e-3 -> 5e-3: 10x tighter than ∫s² k=1
    # (100x at the median). e1 is what the learning drives down; the kicks barely move it.
    "e1_k10": 5e-3,
    # ∫_0^3.5 s² of iterations 1 and 10: no crossing inside, floor 1e-12; measured 5.4e-8
    # and 2.7e-6 (k = 10 reads nine earlier traces, linearly interpolated in t: O(dt²)).
    "s2w_k1": 1e-6,
    "s2w_k10": 2e-5,
    # max|e1| of iteration 10: the open-loop transient at t = 0.262 (s ≡ 0 there), floor 3e-12;
    # measured 9e-15 (both grids contain the same sample); 1e-6 allows for a shifted sample.
    "maxe1_k10": 1e-6,
}


def _metrics(dt: float) -> dict[str, float]:
    loop, its, rows = simulate("chapter2", [f"dt={dt!r}", X0, "iterations=10"])
    assert len(rows) == 10 and all(it.status == 0 for it in its)

    def window(it):
        n = int(round(T_WINDOW / dt))
        return float(np.trapezoid(it.signal(loop, "s")[: n + 1] ** 2, it.t[: n + 1]))

    return {
        "s2_k1": rows[0]["int_s2"],
        "s2_sum": sum(r["int_s2"] for r in rows),
        "e1_k10": rows[-1]["int_e1_sq"],
        "maxe1_k10": rows[-1]["max_abs_e1"],
        "s2w_k1": window(its[0]),
        "s2w_k10": window(its[-1]),
    }


@pytest.fixture(scope="module")
def study():
    return _metrics(1e-3), _metrics(2.5e-4)


@pytest.mark.parametrize("key", list(TOL))
def test_chapter2_well_posed_quantities_agree_across_dt(study, key):
    coarse, fine = study
    rel = abs(coarse[key] - fine[key]) / abs(fine[key])
    assert rel <= TOL[key], (
        f"{key}: dt=1e-3 {coarse[key]!r}, dt=2.5e-4 {fine[key]!r}, rel {rel:.2e}"
    )


# --- RK4's order on smooth delayed models bound through engine.bind -------------------------
#
# The engine reads a delayed state by linear interpolation on the grid (and between the last
# grid point and the current stage value inside the step), an O(dt²) error: the global order
# is 2, not 4. Models: x' = −x(t − τ(t)) + f(t), x(t) = x(0) for t ≤ 0 (the spec's decision).


@njit
def _rhs_const_delay(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):
    """x' = −x(t − 0.5) + sin t."""
    xd = delayed(Y, n, p[0], t, y, t - 0.5, 0)
    dy[0] = -xd + math.sin(t)
    sig[0] = xd


@njit
def _history_cos(s):
    return math.cos(s) if s > 0.0 else 1.0


@njit
def _rhs_vanishing_delay(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):
    """x' = −x(t − τ(t)) + f(t), τ(t) = 0.5(1 + sin t) as in chapter 2 (zero at t = 3π/2),
    f manufactured so that x(t) = cos t for t ≥ 0 (and 1 before)."""
    td = t - 0.5 * (1.0 + math.sin(t))
    xd = delayed(Y, n, p[0], t, y, td, 0)
    dy[0] = -xd + (-math.sin(t) + _history_cos(td))
    sig[0] = xd


@functools.cache
def _bound(rhs):
    # the name carries a hash of the model's source: numba's on-disk cache of the bound loop
    # is keyed on engine.py only and would not see an edit of the model here
    # (and of the module name it was imported as, which the cached code refers to)
    f = rhs.py_func
    digest = hashlib.sha1((f.__module__ + inspect.getsource(f)).encode()).hexdigest()[:10]
    return bind(f"test_order_{f.__name__}_{digest}", rhs)


def _engine(rhs, x0: float, T: float, dt: float):
    loop = ClosedLoop(
        name="order", states=["x"], signals=["x_tau"], params=(dt,), integrate=_bound(rhs),
        initial=lambda x0, prev: (np.array(x0, dtype=np.float64), np.zeros(1)), n_plant=1,
        reference=make_reference([0.0], [0.0], [0.0]),  # unread
    )  # fmt: skip
    n_steps = int(round(T / dt))
    it = run_iteration(loop, 1, np.array([x0]), np.zeros((n_steps + 1, 1)), None, T, dt, 1e8,
                       Solver(RK4))  # fmt: skip
    assert it.status == 0
    return it.t, it.Y[:, 0]


def _method_of_steps(x0: float, tau: float, T: float):
    """x' = −x(t − τ) + sin t by the method of steps, each interval [jτ, (j+1)τ] an ODE in t
    driven by the previous interval's dense solution (DOP853, rtol 1e-13)."""
    pieces = []

    def history(s):
        if s <= 0.0:
            return x0
        return pieces[min(int(s / tau), len(pieces) - 1)](s)[0]

    x_start = x0
    for j in range(int(round(T / tau))):
        span = (j * tau, (j + 1) * tau)
        sol = solve_ivp(
            lambda t, x: [-history(t - tau) + math.sin(t)], span, [x_start],
            method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True,
        )  # fmt: skip
        pieces.append(sol.sol)
        x_start = sol.y[0, -1]
    return lambda t: np.array([history(s) for s in np.atleast_1d(t)])


def _orders(errors):
    return [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]


DTS = (0.05, 0.025, 0.0125, 0.00625)  # 0.5 / dt and T / dt integers


def test_engine_rk4_order_constant_delay_against_method_of_steps():
    x0, tau, T = 0.7, 0.5, 5.0
    exact = _method_of_steps(x0, tau, T)
    check = np.arange(1, 11) * 0.5  # grid points of every dt
    errors = []
    for dt in DTS:
        t, x = _engine(_rhs_const_delay, x0, T, dt)
        idx = np.rint(check / dt).astype(int)
        errors.append(float(np.max(np.abs(x[idx] - exact(check)))))
    orders = _orders(errors)
    assert errors[-1] < 1e-5, errors
    assert min(orders) >= 1.8, (errors, orders)


def test_engine_rk4_order_vanishing_delay_manufactured_solution():
    # τ(t) = 0.5(1 + sin t) vanishes at 3π/2 ≈ 4.71: there t − τ(t) falls inside the step being
    # taken and the engine interpolates between the last grid point and the stage value
    T = 10.0
    errors = []
    for dt in DTS:
        t, x = _engine(_rhs_vanishing_delay, 1.0, T, dt)
        errors.append(float(np.max(np.abs(x - np.cos(t)))))
    orders = _orders(errors)
    assert errors[-1] < 1e-5, errors
    assert min(orders) >= 1.8, (errors, orders)
