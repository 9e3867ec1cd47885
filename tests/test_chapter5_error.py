"""Chapter 5, §5.4: the filters against scipy.signal, the printed scheme's documented behaviour,
the corrected variant, and that only y reaches the observer, controller and laws.

Runs use x0 with z(0) = [0.2, 0] (exp 1: [0.2, 1.0], exp 2: [1.2, 1.0]) and rand = 0 unless a
test says otherwise (docs/chapter5.md, §5.4).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from ailc_cli.components.rbf import phi as rbf_phi
from ailc_cli.engine import reference
from ailc_cli.engine.loop import COMPLETE
from ailc_cli.running.experiment import build_loop, compose, simulate
from ailc_cli.schemes import chapter5_error as ch

FIXED = ["x0=[0.2,1.0]", "rand=0"]
FIXED2 = ["exp=2", "x0=[1.2,1.0]", "rand=0"]


def series(rows, key="int_z1_sq") -> np.ndarray:
    return np.array([r[key] for r in rows])


@pytest.fixture(scope="module")
def book_long():
    return simulate("chapter5_error", [*FIXED, "iterations=30"])


def test_filters_agree_with_lsim():
    """e_a = α0(s+λ)/(s+K_a) e1 with w(0) = −α0 e1(0), ξ_f = α0/(s+λ) φ_f(X̂) from rest, and
    u_r = −(s+λ)/(α0(τ_f s+1)) r from rest, against scipy.signal.lsim of the same transfer
    functions on the simulated input traces (iteration 2, so that Ŵ, β̂ and r are non-zero)."""
    loop, its, _ = simulate(
        "chapter5_error", [*FIXED, "iterations=2", "r_form=needed", "Delta_q=0.2"]
    )
    it = its[-1]
    t = it.t
    g = loop.params.gains
    lam, Ka, a0, tau = g.lam, g.K_a, g.alpha0, g.tau_f
    e1 = it.signal(loop, "e1")
    assert e1[0] == pytest.approx(0.2)  # ẑ(0) = 0 (book): e1(0) = z1(0)
    w0 = -a0 * e1[0]  # w(0) = −α0 e1(0): e_a(0) = 0 as (5.90)
    assert it.state(loop, "w")[0] == pytest.approx(w0)
    _, ea_ref, _ = signal.lsim(([a0, a0 * lam], [1.0, Ka]), e1, t)
    ea_ref = ea_ref + w0 * np.exp(-Ka * t)  # the free response of w from w(0)
    ea = it.signal(loop, "e_a")
    assert ea[0] == pytest.approx(0.0, abs=1e-15)
    assert np.max(np.abs(ea - ea_ref)) < 1e-5 * np.max(np.abs(ea))
    X = np.column_stack([it.signal(loop, "xh1"), it.signal(loop, "xh2")])
    phi = np.array([rbf_phi(loop.params.phi_f, x) for x in X])
    for j in (0, 7, 14, 29):
        _, xi_ref, _ = signal.lsim(([a0], [1.0, lam]), phi[:, j], t)
        xi = it.state(loop, f"xi_f_{j + 1}")
        assert np.max(np.abs(xi - xi_ref)) < 1e-5 * np.max(np.abs(xi))
    r = it.signal(loop, "r")
    assert np.max(np.abs(r)) > 1e-4  # measured 8.0e-4 (β̂ is small with q3 = 0.1)
    _, ur_ref, _ = signal.lsim(([-1.0, -lam], [a0 * tau, a0]), r, t)
    ur = it.signal(loop, "u_r")
    assert np.max(np.abs(ur - ur_ref)) < 1e-3 * np.max(np.abs(ur))


def test_q_filter_is_zero_phase_low_pass():
    dt = 1e-3
    t = np.arange(0, 4 * np.pi, dt)
    low, high = np.sin(0.5 * t), np.sin(20.0 * t)
    out = ch.q_filter(np.column_stack([low, high]), 4.0, 2, dt)
    mid = slice(2000, -2000)
    assert np.max(np.abs(out[mid, 0] - low[mid])) < 2e-3  # 0.5 rad/s: passed, no phase lag
    assert np.max(np.abs(out[mid, 1])) < 2e-3  # 20 rad/s: (4/20)^4 after two passes
    mid_f = ch.q_filter(np.sin(4.0 * t)[:, None], 4.0, 2, dt)[mid, 0]
    assert np.max(np.abs(mid_f)) == pytest.approx(0.5, abs=0.02)  # −3 dB per pass at the cutoff


def test_book_variant_learning_drives_e_a_not_z1(book_long):
    """§5.4 exp 1 as printed: ∫e_a² falls first, ∫z1² rises towards the transient that e_a ≡ 0
    leaves (0.521 for ẑ(0) = 0, z1(0) = 0.2); (5.99) then makes the run blow up."""
    _, its, rows = book_long
    assert all(it.status == COMPLETE for it in its)
    z, ea = series(rows), series(rows, "int_e_a_sq")
    assert z[0] == pytest.approx(0.2765, rel=1e-3)
    assert z[4] > 1.3 * z[0]  # measured 0.2765 → 0.4046 over the book's five iterations
    assert ea[2] < 0.6 * ea[0]  # measured 0.0207 → 0.0114 (k = 3)
    assert z.min() > 0.9 * z[0]  # ∫z1² never falls below iteration 1's
    # e_a ≡ 0 with e_a(0) = 0 means e1 = e1(0) e^{−λt}; ẑ is then driven by K_o e1 from 0
    t = its[0].t
    A_c_out = signal.lti([6.0, 6.0 * 2.0 + 9.0], [1.0, 2.0, 1.0])  # ẑ1/e1 of (5.87), K_c=[1,2]
    e1 = 0.2 * np.exp(-3.0 * t)
    _, zh1, _ = signal.lsim(A_c_out, e1, t)
    target = np.trapezoid((zh1 + e1) ** 2, t)
    assert target == pytest.approx(0.521, abs=0.002)  # the spec: "≈ 0.5"
    assert abs(z[4] - target) < abs(z[0] - target)  # the run heads there


def test_book_variant_high_frequency_grows_and_run_blows_up(book_long):
    """(5.99) with the current e_a: e_a above ~3.4 rad/s grows ~1.2× per iteration."""
    loop, its, rows = book_long
    t = its[0].t
    w = 2 * np.pi * np.fft.rfftfreq(t.size, t[1] - t[0])
    band = (w >= 3.4) & (w < 6.0)
    amp = np.array([np.linalg.norm(np.fft.rfft(it.signal(loop, "e_a"))[band]) for it in its[:12]])
    ratio = amp[3:] / amp[2:-1]
    assert np.all(ratio > 1.1)  # measured 1.12 … 1.21 (k = 3 … 12)
    assert np.all(ratio < 1.3)
    z, ea = series(rows), series(rows, "int_e_a_sq")
    assert np.all(np.diff(ea[5:20]) > 0)  # ∫e_a² grows ≈ 1.4× (amplitude ≈ 1.2×) per iteration
    assert z[-1] > 50 * z[0]  # measured 0.277 → 40.4 at k = 30 (1402 at k = 28)
    assert series(rows, "max_abs_u")[-1] > 30  # measured 1.67 → 81


def test_each_correction_alone_is_not_enough():
    _, _, rows = simulate("chapter5_error", [*FIXED, "zhat0=measured", "iterations=10"])
    z = series(rows)
    assert z[-1] > 1.2 * z.min()  # measured min 0.0574 (k = 8) → 0.0750 (k = 10): turns up
    assert series(rows, "int_e_a_sq")[-1] > 2 * series(rows, "int_e_a_sq")[1]
    _, _, rows = simulate("chapter5_error", [*FIXED, "qfilter.cutoff=4", "iterations=10"])
    z = series(rows)
    assert z.min() >= 0.99 * z[0]  # measured 0.2765 → 0.387 → 0.343: never below k = 1


def test_w0_changes_the_result():
    _, _, rows = simulate("chapter5_error", [*FIXED, "w0=zero", "iterations=2"])
    z = series(rows)
    assert z[0] == pytest.approx(0.1100, rel=1e-3)  # against 0.2765 with w(0) = −α0 e1(0)


def test_corrected_variant_learns_in_exp1():
    _, _, rows = simulate("chapter5_error", [*FIXED, "variant=corrected", "iterations=10"])
    z = series(rows)
    # measured 0.1305 → 0.0415 (× 0.32); the floor is the A_c transient of ẑ(0) = [0.2, 0]:
    # ẑ1 = 0.2(1 + t)e^{−t}, ∫ẑ1² = 1.25 · 0.2² = 0.05
    assert z[-1] < 0.4 * z[0]
    assert np.all(np.diff(z) < 0)
    _, _, rows = simulate(
        "chapter5_error", ["x0=[0.0,1.0]", "rand=0", "variant=corrected", "iterations=10"]
    )
    z = series(rows)
    assert z[-1] < 0.05 * z[0]  # z(0) = 0: measured 0.0900 → 0.00206 (× 0.023)
    assert np.all(np.diff(z) < 0)


def test_corrected_variant_learns_in_exp2():
    _, _, rows = simulate("chapter5_error", [*FIXED2, "variant=corrected"])
    z = series(rows)
    assert z[-1] < 0.01 * z[0]  # measured 13.81 → 0.0748 (× 0.0054)
    assert np.all(np.diff(z) < 0)


@pytest.mark.parametrize("exp, factor", [("1", 0.2), ("2", 0.02)])
def test_corrected_variant_learns_with_random_disturbance_and_x0(exp, factor):
    _, _, rows = simulate(
        "chapter5_error", ["variant=corrected", f"exp={exp}", "seed=0", "iterations=10"]
    )
    z = series(rows)
    # measured (seed 0): see docs/chapter5.md §5.4
    assert z[-1] < factor * z[0]
    assert np.median(z[-3:]) < factor * z[0]


def test_only_y_reaches_observer_controller_and_laws():
    """Change the unmeasured x2 at equal y (and equal history of y), observer and controller
    states: u and every controller derivative must not move; the plant's derivative must."""
    cfg = compose("chapter5_error", [*FIXED, "variant=corrected"])
    loop = build_loop(cfg)
    rhs = loop.integrate.rhs  # the loop's compiled rhs, around the book's (5.81)
    ny, ns = len(loop.states), len(loop.signals)
    rng = np.random.default_rng(1)
    Y = np.zeros((50, ny))
    Y[:, 0] = rng.uniform(-1, 1, 50)
    prev_Y = rng.normal(size=(20000, ny))
    prev_S = rng.normal(size=(20000, ns))
    noise = np.zeros(1)
    z = np.array([0.125])
    Yd = reference.at(loop.reference, 2.5)
    out = []
    for x2 in (0.7, -3.0):
        y = np.linspace(-0.5, 0.5, ny)  # observer, filters, weights: the same both times
        y[0], y[1] = 0.4, x2
        Y[:, 1] = x2  # the unmeasured history differs too
        dy, sig = np.zeros(ny), np.zeros(ns)
        rhs(2.5, y, z, loop.params, Y, 40, prev_Y, prev_S, noise, Yd, loop.clock_at(2.5), dy, sig)
        out.append((dy.copy(), sig.copy()))
    (dy_a, sig_a), (dy_b, sig_b) = out
    u = loop.signals.index("u")
    assert sig_a[u] == sig_b[u]
    assert np.array_equal(dy_a[2:], dy_b[2:])  # ẑ, w, r_f, β̂, ξ_f, ξ_h, Ŵ_f
    wh = slice(loop.signals.index("Wh_1"), ns)
    assert np.array_equal(sig_a[wh], sig_b[wh])  # Ŵ_h of (5.99)
    assert dy_a[0] != dy_b[0] and dy_a[1] != dy_b[1]  # the plant does see x2


def test_the_q_filter_is_a_step_between_iterations_that_never_edits_what_was_recorded():
    """Iteration k+1 learns from a filtered copy of Ŵ_h,k; iteration k itself (what ailc
    records) keeps the Ŵ_h that it simulated."""
    import re

    from ailc_cli.running.experiment import iterate

    cfg = compose("chapter5_error", ["variant=corrected", "iterations=3", "dt=2e-3"])
    loop = build_loop(cfg)
    wh = [i for i, n in enumerate(loop.signals) if re.fullmatch(r"Wh_\d+", n)]
    its, recorded, learned = [], [], None
    for it, _ in iterate(cfg, loop):
        its.append(it)
        recorded.append(it.S.copy())
    for it, S in zip(its, recorded, strict=True):
        assert np.array_equal(it.S, S)  # untouched after the next iteration ran
        learned = loop.between(it, learned)
        filtered = ch.q_filter(S[:, wh], cfg.qfilter.cutoff, cfg.qfilter.order, cfg.dt)
        assert np.array_equal(learned.S[:, wh], filtered)
        assert not np.array_equal(filtered, S[:, wh])  # the filter does act
        assert np.array_equal(np.delete(learned.S, wh, axis=1), np.delete(S, wh, axis=1))


def test_the_error_observer_runs_with_the_gain_its_group_sets():
    """``observer.K_o`` (conf/observer/error.yaml) is the K_o the loop integrates: ẑ1 of the
    run equals lsim of (5.87)'s ẑ1/e1 = (k_o1 s + k_o1 k_c2 + k_o2)/(s² + k_c2 s + k_c1) on the
    run's own e1, for a K_o other than the book's, and the recorded config has it."""
    loop, its, _ = simulate("chapter5_error", [*FIXED, "iterations=1", "observer.K_o=[4.0,4.0]"])
    it = its[0]
    e1 = it.S[:, loop.signals.index("e1")]
    zh1 = it.Y[:, loop.states.index("zh1")]
    kc1, kc2, ko1, ko2 = 1.0, 2.0, 4.0, 4.0
    _, out, _ = signal.lsim(signal.lti([ko1, ko1 * kc2 + ko2], [1.0, kc2, kc1]), e1, it.t)
    assert zh1[0] == 0.0  # ẑ(0) = 0 (the book variant), as lsim starts
    assert np.max(np.abs(out - zh1)) < 1e-3 * np.max(np.abs(zh1))
    book = simulate("chapter5_error", [*FIXED, "iterations=1"])[1][0]
    assert np.max(np.abs(book.Y[:, loop.states.index("zh1")] - zh1)) > 1e-2  # K_o matters
