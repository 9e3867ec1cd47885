"""Chapter 3: RBF-NN AILC (3.25)-(3.28) on plant (3.59), its adaptive-NN baseline (§3.5.2),
and an independent plain-numpy simulation of experiment 1.

Runtime: the book's experiments at the default dt = 1e-3 (5 or 15 iterations, ~0.1 s each);
the independent simulation runs 3 iterations at dt = 4e-3 (~2.5 s in Python).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ailc_cli.components import rbf
from ailc_cli.components.boundary_layer import sat
from ailc_cli.running.experiment import simulate
from ailc_cli.schemes import chapter3


def _int_s2(rows) -> np.ndarray:
    return np.array([r["int_s2"] for r in rows])


@pytest.fixture(scope="module")
def runs():
    """The book's four experiments with the default config (random x0 and rand, seed 0)."""
    return {e: simulate("chapter3", [f"exp={e}"]) for e in ("1", "2", "3", "4")}


@pytest.mark.parametrize("exp", ["1", "2", "3"])
def test_int_s2_falls_in_every_ailc_experiment(runs, exp):
    _, its, rows = runs[exp]
    s2 = _int_s2(rows)
    assert all(it.status == 0 for it in its) and len(s2) == (5 if exp == "1" else 15)
    # measured (seed 0): exp 1 0.173 → 1.6e-4, exp 2 0.366 → 1.6e-3, exp 3 0.122 → 8.8e-4
    assert s2[-1] < s2[0] / 30
    third = len(s2) // 3
    assert s2[-third:].mean() < s2[:third].mean() / 10
    assert s2[-1] <= 1.5 * s2.min()  # the curve ends at its low, not on a rebound


def test_int_s2_falls_monotonically_with_fixed_x0_and_no_noise():
    _, _, rows = simulate("chapter3", ["x0=[0.3,0.7]", "rand=0"])
    s2 = _int_s2(rows)
    assert np.all(np.diff(s2) < 0), s2  # measured: 0.134, 6.8e-3, 9.9e-4, 3.1e-4, 1.6e-4
    assert s2[-1] < 2e-3 * s2[0]


def test_exp3_converges_faster_than_exp2(runs):
    """Fig. 3.14 vs 3.13: the larger gains of exp 3 give a lower ∫s² at the same iteration
    (same seed: the same initial states and noise). Measured: lower at all 15 iterations,
    e.g. k = 1: 0.122 vs 0.366, k = 15: 8.8e-4 vs 1.6e-3."""
    s2_exp2, s2_exp3 = _int_s2(runs["2"][2]), _int_s2(runs["3"][2])
    assert np.all(s2_exp3 < s2_exp2)


def test_adaptive_baseline_ends_far_above_ailc(runs):
    """§3.5.2 (Fig. 3.15-3.16): the adaptive NN controller does much worse. Measured: its
    ∫s² stays at ≈ 0.49 over 15 iterations; at k = 15 it is 304× exp 2's (seeds 1, 2: 256×,
    116×)."""
    base, ailc = _int_s2(runs["4"][2]), _int_s2(runs["2"][2])
    assert base[-1] > 50 * ailc[-1]
    assert base[-1] > 0.5 * base[0]  # it does not learn along the iterations


def test_baseline_carries_its_estimates_across_iterations(runs):
    loop, its, _ = runs["4"]
    for prev, it in zip(its, its[1:], strict=False):
        for name in ("beta_hat", "W_xi_3", "W_psi_7"):
            assert it.signal(loop, name)[0] == prev.signal(loop, name)[-1]
    assert its[0].signal(loop, "W_xi_3")[0] == 0.0 and its[0].signal(loop, "beta_hat")[0] == 0.0


def test_learning_laws_3_26_to_3_28_on_the_grid(runs):
    loop, its, _ = runs["1"]
    k1, k2 = its[1], its[2]
    sig = lambda it, name: it.signal(loop, name)  # noqa: E731
    # (3.28): β̂_k(0) = β̂_{k−1}(T), β̂_1(0) = 0, β̂ ≥ 0
    assert sig(its[0], "beta_hat")[0] == 0.0
    assert sig(k2, "beta_hat")[0] == sig(k1, "beta_hat")[-1]
    assert np.all(sig(k2, "beta_hat") >= 0)
    xi, psi = rbf.make_rbf(30, [2, 3, 1, 1.5], 2.0), rbf.make_rbf(20, [2, 3], 2.0)
    w_xi = lambda it, n: np.array([sig(it, f"W_xi_{j}")[n] for j in range(1, 31)])  # noqa: E731
    w_psi = lambda it, n: np.array([sig(it, f"W_psi_{j}")[n] for j in range(1, 21)])  # noqa: E731
    for n in (0, 1234, 5000, 12000):
        z = [sig(k2, name)[n] for name in ("e1", "e2", "y_d", "y_d1")]
        x = [z[0] + z[2], z[1] + z[3]]  # x = e + x_d
        phi_xi, phi_psi = rbf.phi(xi, [*x, z[2], z[3]]), rbf.phi(psi, x)
        s, mu = sig(k2, "s")[n], sig(k2, "mu")[n]
        # (3.26), (3.27): Ŵ_k(t) = Ŵ_{k−1}(t) + q s Φ (q1 = q2 = 1)
        np.testing.assert_allclose(w_xi(k2, n), w_xi(k1, n) + s * phi_xi, atol=1e-9)
        np.testing.assert_allclose(w_psi(k2, n), w_psi(k1, n) + s * mu * phi_psi, atol=1e-9)
        # (3.25): v = −Ŵ_Ξᵀ Φ_Ξ − Ŵ_Ψᵀ Φ_Ψ μ − sat(e_s/η) β̂ (1 + |μ|)
        robust = sat(sig(k2, "e_s")[n] / sig(k2, "eta")[n]) * sig(k2, "beta_hat")[n]
        v = -w_xi(k2, n) @ phi_xi - (w_psi(k2, n) @ phi_psi) * mu - robust * (1 + abs(mu))
        assert sig(k2, "v")[n] == pytest.approx(v, abs=1e-9)


def test_outputs_and_metric_columns(runs):
    loop, its, rows = runs["1"]
    for name in ("y_d", "e1", "e2", "e_s", "eta", "s", "v", "u", "mu", "beta_hat",
                 "W_xi_norm", "W_psi_norm", "x1_tau1", "x2_tau2"):  # fmt: skip
        assert name in loop.signals
    assert loop.n_noise == 1
    for col in ("int_s2", "int_es2", "beta_hat_T", "W_xi_norm_T", "W_psi_norm_T",
                "max_abs_W_xi_norm", "es_bound_fraction"):  # fmt: skip
        assert col in rows[0]
    it = its[-1]
    norm = np.sqrt(sum(it.signal(loop, f"W_xi_{j}") ** 2 for j in range(1, 31)))
    np.testing.assert_allclose(it.signal(loop, "W_xi_norm"), norm, rtol=1e-12)
    assert rows[-1]["W_xi_norm_T"] == pytest.approx(norm[-1], rel=1e-12)


def test_components_mix_chapter3_law_behind_the_backlash():
    """`ailc run chapter3 actuator=backlash`: chapter 3's law behind chapter 4's hysteresis.
    Measured: ∫s² 0.104 → 2.3e-3 over 5 iterations."""
    loop, its, rows = simulate("chapter3", ["actuator=backlash"])
    s2 = _int_s2(rows)
    assert all(it.status == 0 for it in its) and s2[-1] < s2[0] / 10
    it = its[0]
    u, v = it.signal(loop, "u"), it.signal(loop, "v")
    assert u[0] == 0.0  # u_k(0) = 0
    assert not np.allclose(u, 1.1635 * v, atol=0.1)  # it is the hysteresis, not a line
    assert np.max(np.abs(u - 1.1635 * v)) <= max(1.1635 * abs(v[0]), (1.1635 - 0.345)) + 1e-9


# ------------------------------------------------------------ independent simulation


LAM, K, EPS, Q1, Q2, Q3, GAMMA = 2.0, 3.0, 3.0, 1.0, 1.0, 0.01, 0.5  # §3.5.1 exp 1
C_XI = np.outer((2.0 * np.arange(1, 31) - 30) / 30, [2.0, 3.0, 1.0, 1.5])  # l_Ξ = 30
C_PSI = np.outer((2.0 * np.arange(1, 21) - 20) / 20, [2.0, 3.0])  # l_Ψ = 20


def _reference_iteration(x0, tg, prev_xi, prev_psi, prev_beta, beta_start):
    """One iteration of chapter 3 exp 1 (rand = 0): RK4 on the grid ``tg``; returns the grid
    traces (s, Ŵ_Ξ, Ŵ_Ψ, β̂)."""
    N, dt = tg.size - 1, tg[1] - tg[0]
    X = np.zeros((N + 1, 2))
    X[0] = x0
    B = np.zeros(N + 1)
    B[0] = beta_start  # β̂_k(0) = β̂_{k−1}(T)
    Wxi, Wpsi, S = np.zeros((N + 1, 30)), np.zeros((N + 1, 20)), np.zeros(N + 1)

    def prev_at(arr, t):
        i = min(max(int(np.searchsorted(tg, t, side="right")) - 1, 0), N - 1)
        w = (t - tg[i]) / dt
        return (1 - w) * arr[i] + w * arr[i + 1]

    def past(td, j, n, t, x):  # x_j(td): x(0) before 0; the stage value inside the step
        if td <= 0:
            return X[0, j]
        if td >= tg[n]:
            if t <= tg[n]:
                return X[n, j]
            return X[n, j] + (td - tg[n]) / (t - tg[n]) * (x[j] - X[n, j])
        return np.interp(td, tg[: n + 1], X[: n + 1, j])

    def field(t, x, beta, n):
        yd, yd1, yd2 = math.sin(t), math.cos(t), -math.sin(t)
        e1, e2 = x[0] - yd, x[1] - yd1
        es = LAM * e1 + e2
        et = EPS * math.exp(-K * t)
        sat_ = min(max(es / et, -1.0), 1.0)
        s = es - et * sat_
        mu = LAM * e2 + K * es - yd2
        ph_xi = np.exp(-np.sum((np.array([x[0], x[1], yd, yd1]) - C_XI) ** 2, axis=1) / 4.0)
        ph_psi = np.exp(-np.sum((x - C_PSI) ** 2, axis=1) / 4.0)
        w_xi = prev_at(prev_xi, t) + Q1 * s * ph_xi
        w_psi = prev_at(prev_psi, t) + Q2 * s * mu * ph_psi
        rate = -GAMMA * beta + GAMMA * prev_at(prev_beta, t) + Q3 * abs(s) * (1 + abs(mu))
        v = -w_xi @ ph_xi - (w_psi @ ph_psi) * mu - sat_ * beta * (1 + abs(mu))
        m = 1 + 0.2 * math.sin(t)
        u = m * (v - 0.25) if v >= 0.25 else (m * (v + 0.25) if v <= -0.25 else 0.0)
        x1d = past(t - 0.5 * (1 + math.sin(t)), 0, n, t, x)
        x2d = past(t - (1 - 0.5 * math.cos(t)), 1, n, t, x)
        p = x[0] * x[1]
        g = 0.9 + 0.1 * math.cos(2 * t) ** 2 * math.sin(p) ** 2
        h = 0.2 * math.sin(t) * math.exp(-abs(math.cos(2 * t)))
        h *= x1d * math.sin(x1d) + x2d * math.sin(x2d)
        return np.array([x[1], -p * math.sin(p) + h + g * u]), rate / (1 - GAMMA), s, w_xi, w_psi

    for n in range(N):
        t = tg[n]
        fx1, fb1, S[n], Wxi[n], Wpsi[n] = field(t, X[n], B[n], n)
        fx2, fb2, *_ = field(t + dt / 2, X[n] + dt / 2 * fx1, B[n] + dt / 2 * fb1, n)
        fx3, fb3, *_ = field(t + dt / 2, X[n] + dt / 2 * fx2, B[n] + dt / 2 * fb2, n)
        fx4, fb4, *_ = field(t + dt, X[n] + dt * fx3, B[n] + dt * fb3, n)
        X[n + 1] = X[n] + dt / 6 * (fx1 + 2 * fx2 + 2 * fx3 + fx4)
        B[n + 1] = B[n] + dt / 6 * (fb1 + 2 * fb2 + 2 * fb3 + fb4)
    _, _, S[N], Wxi[N], Wpsi[N] = field(tg[N], X[N], B[N], N)
    return S, Wxi, Wpsi, B


def reference_chapter3(x0, iterations: int, dt: float, T: float) -> list[float]:
    """Chapter 3 exp 1 (rand = 0) written from the book's equations alone, in plain numpy with
    classical RK4 and the spec's decisions (x(t) = x(0) before t = 0, linear interpolation of
    grid values, and of the stage value inside the step being taken); ∫s² per iteration."""
    tg = dt * np.arange(int(round(T / dt)) + 1)
    prev = np.zeros((tg.size, 30)), np.zeros((tg.size, 20)), np.zeros(tg.size)  # Ŵ_0, β̂_0 ≡ 0
    beta_start, result = 0.0, []
    for _ in range(iterations):
        S, *prev = _reference_iteration(x0, tg, *prev, beta_start)
        beta_start = prev[2][-1]
        result.append(float(np.trapezoid(S**2, tg)))
    return result


def test_engine_matches_an_independent_simulation():
    """Chapter 3 exp 1, rand = 0, x0 = [0.3, 0.7], 3 iterations on [0, 12.564] at dt = 4e-3
    (coarse, to keep the Python reference fast). The two codes must agree better than the
    engine agrees with itself at dt/2. Measured: they agree to ~4e-15 relative; the step-size
    effect (dt vs dt/2) is 8e-7, 2e-5, 1.4e-4 relative in iterations 1-3."""
    common = ["x0=[0.3,0.7]", "rand=0", "T=12.564", "iterations=3"]
    coarse = _int_s2(simulate("chapter3", [*common, "dt=4e-3"])[2])
    fine = _int_s2(simulate("chapter3", [*common, "dt=2e-3"])[2])
    ref = np.array(reference_chapter3(np.array([0.3, 0.7]), 3, 4e-3, 12.564))
    step_effect = np.abs(coarse - fine)
    assert np.all(step_effect > 0)
    assert np.all(np.abs(ref - coarse) < step_effect), (ref, coarse, fine)
    assert ref[-1] < ref[0] / 50  # and the reference learns, too


def test_default_nets_follow_the_book():
    loop, _, _ = simulate("chapter3", ["iterations=1", "T=0.5"])
    xi, psi = loop.params.xi, loop.params.psi
    assert xi.centres.shape == (30, 4) and psi.centres.shape == (20, 2)
    np.testing.assert_allclose(xi.centres, rbf.book_centres(30, [2, 3, 1, 1.5]))
    assert list(xi.inputs) == [chapter3.INPUTS.index(n) for n in ("x1", "x2", "y_d", "y_d1")]
    assert np.all(xi.inv_width2 == 0.25) and np.all(psi.inv_width2 == 0.25)  # σ = 2
