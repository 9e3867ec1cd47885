"""Chapter 5, §5.3: saturation, the printed scheme's documented behaviour, the corrected variant,
the σ-modification baseline, and that only y reaches the observer, controller and laws.

Runs use a fixed x0 = [0.2, 1.0] and rand = 0 unless a test says otherwise (docs/chapter5.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ailc_cli.components.actuators.saturation import residual as saturation_residual
from ailc_cli.components.actuators.saturation import residual_bound as saturation_residual_bound
from ailc_cli.components.actuators.saturation import saturate as saturation
from ailc_cli.components.actuators.saturation import smooth as saturation_smooth
from ailc_cli.engine import reference
from ailc_cli.engine.loop import COMPLETE
from ailc_cli.running.experiment import build_loop, compose, simulate

FIXED = ["x0=[0.2,1.0]", "rand=0"]


def z1_series(rows) -> np.ndarray:
    return np.array([r["int_z1_sq"] for r in rows])


@pytest.fixture(scope="module")
def book_exp1():
    return simulate("chapter5", FIXED)


def test_saturation_bounds_and_smooth_part():
    u_M = 1.3
    v = np.linspace(-50.0, 50.0, 200001)
    u = np.array([saturation(x, u_M) for x in v])
    assert np.max(np.abs(u)) <= u_M
    inside = np.abs(v) < u_M
    assert np.array_equal(u[inside], v[inside])  # (5.3): u = v below the bound
    assert np.all(u[~inside] == u_M * np.sign(v[~inside]))
    beta = np.array([saturation_smooth(x, u_M) for x in v])
    assert np.allclose(beta, u_M * np.tanh(v / u_M))  # (5.4)
    d1 = np.array([saturation_residual(x, u_M) for x in v])
    assert np.allclose(u, beta + d1)  # u = β(v) + d1(v)  (5.4)
    D2 = saturation_residual_bound(u_M)
    assert D2 == pytest.approx(u_M * (1.0 - math.tanh(1.0)))
    assert np.max(np.abs(d1)) <= D2 + 1e-12  # (5.5)
    assert np.max(np.abs(d1)) == pytest.approx(D2, rel=1e-6)  # attained at |v| = u_M


def test_book_variant_s_is_zero_and_int_z1_sq_grows(book_exp1):
    _, its, rows = book_exp1
    assert len(rows) == 10 and all(it.status == COMPLETE for it in its)
    assert all(r["int_s2"] == 0.0 for r in rows)  # with the η floor, s ≡ 0: Fig. 5.10 can't be had
    z = z1_series(rows)
    assert z[0] == pytest.approx(1.9686, rel=1e-3)
    assert z[-1] / z[0] > 15.0  # measured 42.69 / 1.969 = 21.7: the printed law (5.36) unlearns


def test_book_variant_without_learning_is_constant():
    _, _, rows = simulate("chapter5", [*FIXED, "q1=0"])  # validated like the command line
    z = z1_series(rows)
    assert len(z) == 10
    assert np.ptp(z) <= 1e-12 * z[0]  # Ŵ ≡ 0 and Ŵ2 ≡ 0: every iteration is the same
    assert z[0] == pytest.approx(0.15726, rel=1e-3)  # the printed law: 1.97 already at k = 1


def test_literal_print_without_eta_floor_throws_v_away():
    _, _, rows = simulate("chapter5", [*FIXED, "eta_min=0", "iterations=2"])
    assert rows[0]["int_s2"] > 100.0  # measured 2.07e3: s leaves the band once η ≪ round-off
    assert rows[0]["max_abs_v"] > 1e4  # measured 2.2e5 (the floored run: 6.9)


def test_corrected_variant_learns_in_exp1():
    _, _, rows = simulate("chapter5", [*FIXED, "variant=corrected"])
    z = z1_series(rows)
    assert z[-1] < 0.05 * z[0]  # measured 0.0249 → 0.00039 (× 0.016)
    assert np.all(np.diff(z[:5]) < 0)


def test_corrected_variant_learns_in_exp2():
    _, _, rows = simulate("chapter5", [*FIXED, "variant=corrected", "exp=2"])
    z = z1_series(rows)
    assert z[-1] < 0.05 * z[0]  # measured 1.577 → 0.0272 (× 0.017)
    assert np.all(np.diff(z) < 0)


@pytest.mark.parametrize("exp, factor", [("1", 0.1), ("2", 0.1)])
def test_corrected_variant_learns_with_random_disturbance_and_x0(exp, factor):
    _, _, rows = simulate("chapter5", ["variant=corrected", f"exp={exp}", "seed=0"])
    z = z1_series(rows)
    # measured (seed 0): exp 1 1.694 → 0.0626 (× 0.037), exp 2 1.475 → 0.0403 (× 0.027)
    assert z[-1] < factor * z[0]
    assert z[-3:].max() < factor * z[:2].min()


def test_baseline_of_exp3_does_not_learn():
    _, _, rows = simulate("chapter5", [*FIXED, "exp=3"])
    z = z1_series(rows)
    assert z[-1] > 0.9 * z[0]  # measured 1.587 → 1.727: it settles, it does not fall
    assert abs(z[-1] - z[-2]) < 1e-3 * z[-1]
    _, _, rows_c = simulate("chapter5", [*FIXED, "exp=3", "variant=corrected"])
    zc = z1_series(rows_c)
    assert zc[-1] > 0.9 * zc[0]  # with the exact driver too: 1.463 → 1.457


def test_only_y_reaches_observer_controller_and_laws():
    """Change the unmeasured x2 at equal y, observer state and weights: v, the observer's and
    the laws' derivatives must not move; the plant's derivative must."""
    cfg = compose("chapter5", [*FIXED, "variant=corrected"])
    loop = build_loop(cfg)
    rhs = loop.integrate.rhs  # the loop's compiled rhs, around the book's (5.81)
    ny, ns = len(loop.states), len(loop.signals)
    rng = np.random.default_rng(1)
    Y = np.zeros((50, ny))
    Y[:, 0] = rng.uniform(-1, 1, 50)
    prev_Y = rng.normal(size=(20000, ny))
    prev_S = np.zeros((20000, ns))
    noise = np.zeros(1)
    z = np.array([0.03])
    Yd = reference.at(loop.reference, 2.5)
    out = []
    for x2 in (0.7, -3.0):
        y = rng.normal(size=ny) * 0.3
        y[0], y[1] = 0.4, x2
        y[2:] = np.linspace(-0.5, 0.5, ny - 2)  # observer, filter, weights: the same both times
        dy, sig = np.zeros(ny), np.zeros(ns)
        rhs(2.5, y, z, loop.params, Y, 40, prev_Y, prev_S, noise, Yd, loop.clock_at(2.5), dy, sig)
        out.append((dy.copy(), sig.copy()))
    (dy_a, sig_a), (dy_b, sig_b) = out
    v = loop.signals.index("v")
    assert sig_a[v] == sig_b[v]
    assert np.array_equal(dy_a[2:], dy_b[2:])  # x̂, w_f, Ŵ, Ŵ2
    assert dy_a[0] != dy_b[0] and dy_a[1] != dy_b[1]  # the plant does see x2


def test_lmi_observer_gain_runs_and_is_recorded():
    loop, its, rows = simulate("chapter5", [*FIXED, "observer.gain=lmi", "iterations=2"])
    assert loop.info["observer_gain"] == "lmi"
    assert loop.info["K0"] == pytest.approx(loop.info["lmi_K0"])
    assert loop.info["K0"][0] == pytest.approx(3.8257, abs=1e-3)
    assert all(it.status == COMPLETE for it in its)
