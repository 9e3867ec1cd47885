"""Chapter 4: Nussbaum-gain NN AILC (4.30)-(4.32) on plant (4.59) behind the backlash-like
hysteresis (4.3), for both control directions, and the Nussbaum adaptive-NN baseline (§4.5.2).

Runtime: the book's experiments at the default dt = 1e-3 (5 or 10 iterations, ~0.07-0.1 s each),
six runs plus a few short ones.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ailc_cli.components import rbf
from ailc_cli.components.actuators.backlash import advance as backlash_advance
from ailc_cli.components.boundary_layer import sat
from ailc_cli.components.nussbaum import ZETA2_COS, nussbaum
from ailc_cli.running.experiment import simulate


def _int_s2(rows) -> np.ndarray:
    return np.array([r["int_s2"] for r in rows])


@pytest.fixture(scope="module")
def runs():
    """(exp, g_sign) → simulate(...), default config otherwise (random x0 and rand, seed 0)."""
    cases = [("1", 1), ("1", -1), ("2", 1), ("2", -1), ("3", 1), ("4", 1)]
    return {(e, g): simulate("chapter4", [f"exp={e}", f"g_sign={g}"]) for e, g in cases}


@pytest.mark.parametrize(("exp", "g"), [("1", 1), ("1", -1), ("2", 1), ("2", -1), ("3", 1)])
def test_int_s2_falls_for_both_control_directions(runs, exp, g):
    """Measured (seed 0): exp 1 1.67 → 2.0e-3 (g > 0), 4.77 → 2.4e-3 (g < 0); exp 2 0.93 →
    8.5e-3, 2.0 → 8.0e-4; exp 3 0.61 → 2.9e-4."""
    _, its, rows = runs[(exp, g)]
    s2 = _int_s2(rows)
    assert all(it.status == 0 for it in its) and len(s2) == (5 if exp == "1" else 10)
    assert s2[-1] < s2[0] / 50
    assert s2[-1] <= 1.5 * s2[1:].min()  # ends at its low
    assert np.all(s2[1:] < s2[0])


@pytest.mark.parametrize(("exp", "g"), [("1", 1), ("1", -1), ("2", 1), ("2", -1)])
def test_zeta_settles_and_finds_the_control_direction(runs, exp, g):
    """ζ carries over, ζ_k(0) = ζ_{k−1}(T); its change in the last iteration is small against
    its change in the first (measured: at most 1.4 % — exp 2 with g > 0, where ζ creeps); and it
    settles where g N(ζ) < 0, i.e. where the Nussbaum gain has found the unknown direction."""
    loop, its, rows = runs[(exp, g)]
    zeta = [it.signal(loop, "zeta") for it in its]
    assert zeta[0][0] == 0.0  # ζ_1(0) = 0 (zeta0, as the book)
    for prev, cur in zip(zeta, zeta[1:], strict=False):
        assert cur[0] == prev[-1]
    first, last = rows[0]["change_zeta"], rows[-1]["change_zeta"]
    assert first == pytest.approx(zeta[0][-1] - zeta[0][0])
    assert abs(last) < 0.05 * abs(first)
    n_end = its[-1].signal(loop, "N_zeta")[-1]
    assert n_end == pytest.approx(nussbaum(ZETA2_COS, zeta[-1][-1]))
    assert g * n_end < 0


def test_adaptive_baseline_ends_far_above_ailc(runs):
    """§4.5.2 (Fig. 4.16-4.17): the baseline's error persists. Measured (seeds 0, 1, 2): its
    ∫s² at k = 10 is 5.0× exp 2's (0.042 vs 0.0085); its ∫s² stops falling after k ≈ 7 and rises
    again (ζ creeps towards the zero of N at 3π/2), while exp 2's keeps falling."""
    base, ailc = _int_s2(runs[("4", 1)][2]), _int_s2(runs[("2", 1)][2])
    assert base[-1] > 3 * ailc[-1]
    assert base[-1] > base[2:].min()  # no longer learning at the end
    assert np.all(np.diff(ailc[2:]) < 0)  # AILC still is


def test_baseline_carries_its_estimates_and_zeta(runs):
    loop, its, _ = runs[("4", 1)]
    assert "W_ode_1" in loop.states
    for prev, it in zip(its, its[1:], strict=False):
        for name in ("W_3", "eps_hat", "zeta"):
            assert it.signal(loop, name)[0] == prev.signal(loop, name)[-1]


def test_hysteresis_in_the_loop_is_advanced_with_the_increment_of_v(runs):
    """The engine's discrete state rolls (u_n, v_n): the u trace equals the exact incremental
    solution of (4.3) driven by the v trace, from u_k(0) = 0."""
    loop, its, _ = runs[("1", 1)]
    act = loop.params.actuator  # the Backlash (4.3) the loop was compiled behind
    for it in (its[0], its[-1]):
        u, v = it.signal(loop, "u"), it.signal(loop, "v")
        assert u[0] == 0.0
        rebuilt = np.empty_like(u)
        rebuilt[0] = 0.0
        for n in range(u.size - 1):
            rebuilt[n + 1] = backlash_advance(rebuilt[n], v[n], v[n + 1], act)
        np.testing.assert_allclose(u, rebuilt, rtol=0, atol=1e-12)
        w = u - act.c * v  # bounded as (4.4)-(4.6) say
        assert np.max(np.abs(w)) <= max(abs(w[0]), (act.c - act.B1) / act.alpha) + 1e-9


def test_controller_4_30_and_laws_4_31_4_32_on_the_grid(runs):
    loop, its, _ = runs[("1", 1)]
    k1, k2 = its[1], its[2]
    sig = lambda it, name: it.signal(loop, name)  # noqa: E731
    assert sig(its[0], "eps_hat")[0] == 0.0 and sig(k2, "eps_hat")[0] == sig(k1, "eps_hat")[-1]
    net = rbf.make_rbf(30, [2, 3, 2, 3, 3], 2.0)
    weights = lambda it, n: np.array([sig(it, f"W_{j}")[n] for j in range(1, 31)])  # noqa: E731
    for n in (0, 2000, 7000, 12500):
        e1, e2, yd, yd1, yd2 = (sig(k2, name)[n] for name in ("e1", "e2", "y_d", "y_d1", "y_d2"))
        phi = rbf.phi(net, [e1 + yd, e2 + yd1, yd, yd1, yd2])  # Z = [X, X_d, y_d'']
        s = sig(k2, "s")[n]
        w = weights(k2, n)
        np.testing.assert_allclose(w, weights(k1, n) + 0.8 * s * phi, atol=1e-9)  # (4.31)
        alpha = (
            1.0 * s + w @ phi + sat(sig(k2, "e_s")[n] / sig(k2, "eta")[n]) * sig(k2, "eps_hat")[n]
        )
        assert sig(k2, "alpha")[n] == pytest.approx(alpha, abs=1e-9)
        zeta = sig(k2, "zeta")[n]
        assert sig(k2, "v")[n] == pytest.approx(zeta**2 * math.cos(zeta) * alpha, abs=1e-9)
    # ζ' = s α: the trapezoid of s α over the iteration matches ζ's change
    t, s, alpha = k2.t, sig(k2, "s"), sig(k2, "alpha")
    change = sig(k2, "zeta")[-1] - sig(k2, "zeta")[0]
    assert np.trapezoid(s * alpha, t) == pytest.approx(change, rel=1e-3, abs=1e-6)


def test_zeta0_and_other_nussbaum_functions():
    """zeta0 sets ζ_1(0); the other Nussbaum functions of §4.2.3 are selectable and learn too.
    Measured over 3 iterations of exp 1: exp(ζ²)cos(πζ/2) 0.96 → 0.024, ζ² sin ζ 3.2 → 0.036."""
    loop, its, _ = simulate("chapter4", ["zeta0=4.712389", "iterations=1", "T=1"])
    assert its[0].signal(loop, "zeta")[0] == 4.712389
    for name in ("exp_zeta2_cos", "zeta2_sin"):
        loop, its, rows = simulate("chapter4", [f"nussbaum={name}", "iterations=3"])
        s2 = _int_s2(rows)
        assert s2[-1] < s2[0] / 10, (name, s2)


def test_outputs_and_metric_columns(runs):
    loop, _, rows = runs[("1", 1)]
    for name in ("y_d", "e1", "e2", "e_s", "eta", "s", "v", "u", "zeta", "N_zeta", "alpha",
                 "eps_hat", "W_norm", "x1_tau1", "x2_tau2"):  # fmt: skip
        assert name in loop.signals
    for col in ("int_s2", "zeta_T", "N_zeta_T", "eps_hat_T", "W_norm_T", "change_zeta",
                "max_abs_W_norm", "es_bound_fraction"):  # fmt: skip
        assert col in rows[0]
