"""Chapter 2 end to end in memory: learning, Theorem 2.1, the adaptive baseline, reproducibility."""

from __future__ import annotations

import numpy as np
import pytest

from ailc_cli.components.boundary_layer import m_of_b
from ailc_cli.running.experiment import simulate

FIXED = ["x0=[0.2,1.3]"]


@pytest.fixture(scope="module")
def exp1():
    return simulate("chapter2")


@pytest.fixture(scope="module")
def exp1_fixed():
    return simulate("chapter2", FIXED)


def _int_s2(rows):
    return np.array([r["int_s2"] for r in rows])


def test_int_s2_falls_monotonically_with_fixed_x0(exp1_fixed):
    """Fig. 2.8: ∫s² decreases along the iteration axis (measured: 0.243 → 1.14e-3)."""
    s2 = _int_s2(exp1_fixed[2])
    assert len(s2) == 10
    assert np.all(np.diff(s2) < 0)
    assert s2[-1] < s2[0] / 100


def test_int_s2_falls_with_random_x0(exp1):
    """With the book's random initial states the fall is not monotone (x0 changes each
    iteration), but the trend is: measured 0.241 → 1.5e-3 over 10 iterations."""
    s2 = _int_s2(exp1[2])
    assert s2[-1] < s2[0] / 50
    assert s2[-3:].max() < s2[:3].min() / 5


def test_random_initial_states_lie_in_the_books_intervals(exp1):
    x0 = np.array([it.x0 for it in exp1[1]])
    assert np.all((x0[:, 0] >= -0.5) & (x0[:, 0] <= 0.5))
    assert np.all((x0[:, 1] >= 0.5) & (x0[:, 1] <= 1.5))
    assert len({tuple(x) for x in x0}) == 10  # a new draw every iteration


def test_s_starts_at_zero_every_iteration(exp1):
    loop, its, _ = exp1
    assert all(it.signal(loop, "s")[0] == 0.0 for it in its)


def test_theorem_2_1(exp1_fixed):
    """Theorem 2.1: the L2 bound ∫e_s² ≤ (1+m)²ε²(1 − e^{−2KT})/(2K) holds at the last iteration,
    and the pointwise bound |e_s| ≤ (1+m)η holds on a start interval that grows with k
    (measured: until t = 1.12 at k = 1, 2.00 at k = 10)."""
    loop, _, rows = exp1_fixed
    m, eps, K = m_of_b(5.0), 3.0, 3.0
    bound = (1 + m) ** 2 * eps**2 * (1 - np.exp(-2 * K * 10.0)) / (2 * K)
    assert rows[-1]["int_es2"] < bound
    until = [r["es_bound_holds_until"] for r in rows]
    assert until[-1] > until[0] + 0.5


def test_aillc_beats_the_adaptive_baseline(exp1):
    """Fig. 2.14-2.16: the σ-modification controller keeps its error. Measured at k = 10:
    ∫s² = 1.5e-3 (AILC) against 0.35 (baseline), a factor of about 230."""
    _, _, base = simulate("chapter2", ["exp=3"])
    ratio = base[-1]["int_s2"] / exp1[2][-1]["int_s2"]
    assert ratio > 50
    assert min(r["int_s2"] for r in base) > 0.3


def test_printed_sigma_modification_sign_diverges():
    """The printed sign β̂' = −Γ[Φs + σβ̂] is not the Lyapunov one: it blows up (k = 4 here)."""
    _, its, rows = simulate("chapter2", ["exp=3", "sign=printed", "iterations=6"])
    assert its[-1].status == 1 and len(its) < 6


def test_difference_law_2_24_holds_on_the_grid(exp1_fixed):
    """β̂_k(t) = β̂_{k−1}(t) + q s_k(t) Φ_k(t) at every grid point, β̂_0 = 0."""
    loop, its, _ = exp1_fixed
    beta = [f"beta_hat{i}" for i in range(1, 5)]
    phi = [f"Phi{i}" for i in range(1, 5)]
    prev = np.zeros((its[0].n_valid, 4))
    for it in its[:3]:
        b = np.stack([it.signal(loop, n) for n in beta], axis=1)
        p = np.stack([it.signal(loop, n) for n in phi], axis=1)
        np.testing.assert_allclose(b, prev + it.signal(loop, "s")[:, None] * p, rtol=0, atol=1e-12)
        prev = b


def test_controller_2_23(exp1_fixed):
    loop, its, _ = exp1_fixed
    it = its[2]
    b = np.stack([it.signal(loop, f"beta_hat{i}") for i in range(1, 5)], axis=1)
    p = np.stack([it.signal(loop, f"Phi{i}") for i in range(1, 5)], axis=1)
    v = -(b * p).sum(axis=1) - 2.0 * it.signal(loop, "s")
    np.testing.assert_allclose(it.signal(loop, "v"), v, rtol=1e-12, atol=1e-12)


def test_same_seed_same_traces_other_seed_other_x0(exp1):
    _, its_a, _ = simulate("chapter2", ["iterations=2"])
    _, its_b, _ = simulate("chapter2", ["iterations=2", "seed=7"])
    for a, ref in zip(its_a, exp1[1][:2], strict=True):
        assert np.array_equal(a.Y, ref.Y) and np.array_equal(a.S, ref.S)
    assert not np.allclose(its_a[0].x0, its_b[0].x0)
