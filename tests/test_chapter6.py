"""Chapter 6: the manipulator's physics, the GL product, the wiring of the closed loop, the
printed scheme's documented finding, and the corrected variant's learning.

Runs use the config's fixed x0 (q(0) = q_d(0) + [0.05, −0.05], q̇(0) = q̇_d(0) + [0.1, −0.1]) and
rand = 0 unless a test says otherwise. Numbers quoted are measured (docs/chapter6.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from ailc_cli.components import manipulator as mp
from ailc_cli.components.plants import manipulator as arm
from ailc_cli.engine import reference
from ailc_cli.engine.loop import COMPLETE
from ailc_cli.running.experiment import build_loop, compose, iterate, simulate

FIXED = ["rand=0"]


def series(rows, name) -> np.ndarray:
    return np.array([r[name] for r in rows])


def run_cfg(overrides, **set_):
    cfg = compose("chapter6", overrides)
    for key, value in set_.items():
        cfg[key] = value
    loop = build_loop(cfg)
    its, rows = [], []
    for it, m in iterate(cfg, loop):
        its.append(it)
        rows.append(m)
    return loop, its, rows


@pytest.fixture(scope="module")
def no_learning():
    """q1 = q3 = 0 and Ĝ fixed at the nominal M(0)^{−1}: every iteration is the same."""
    _, _, rows = run_cfg([*FIXED, "g_estimate=nominal", "iterations=2"], q1=0.0, q2=0.0, q3=0.0)
    return rows


@pytest.fixture(scope="module")
def book():
    return simulate("chapter6", FIXED)


# --- the manipulator (6.1) ---------------------------------------------------------------------


def test_inertia_symmetric_positive_definite_within_bounds():
    m1, m2 = arm.inertia_bounds()
    assert 0 < m1 < m2
    grid = np.linspace(-np.pi, np.pi, 61)
    lo, hi = np.inf, -np.inf
    for q1 in grid[::6]:
        for q2 in grid:
            M = arm.mass_matrix([q1, q2])
            assert np.array_equal(M, M.T)
            eig = np.linalg.eigvalsh(M)
            lo, hi = min(lo, eig[0]), max(hi, eig[1])
    assert m1 <= lo and hi <= m2  # (6.2): m1 I ≤ M(q) ≤ m2 I
    assert lo < 1.1 * m1 and hi > 0.9 * m2  # and close to tight (0.0551, 0.932)
    # M(0) of §6.5: m11 = 0.825, m12 = 0.2875, m22 = 0.1625
    assert arm.mass_matrix([0.0, 0.0]) == pytest.approx(
        np.array([[0.825, 0.2875], [0.2875, 0.1625]])
    )


def test_mdot_minus_2c_is_skew_symmetric():
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(50):
        q, dq = rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)
        Mdot = (arm.mass_matrix(q + h * dq) - arm.mass_matrix(q - h * dq)) / (
            2 * h
        )  # dM/dt along q̇
        N = Mdot - 2 * arm.C(q, dq)
        assert np.max(np.abs(N + N.T)) < 1e-8
        assert abs(N[0, 1]) > 0 or abs(np.sin(q[1])) < 1e-12 or abs(2 * dq[0] + dq[1]) < 1e-12


def _rk4_gravity_compensated(q0, dq0, T, dt):
    """Integrate (6.1) with u = G(q) + H(y_τ), d = 0 (so M q̈ + C q̇ = 0); y_τ = q(0) here,
    any value does: H cancels exactly."""
    P = arm.BOOK
    y_tau = np.asarray(q0, dtype=float)

    def f(t, x):
        G1, G2 = arm.gravity(x[0], x[1], P)
        H1, H2 = arm.delay_term(t, y_tau[0], y_tau[1], P)
        a1, a2 = arm.accel(t, x[0], x[1], x[2], x[3], y_tau[0], y_tau[1], G1 + H1, G2 + H2,
                          0.0, 0.0, P)  # fmt: skip
        return np.array([x[2], x[3], a1, a2])

    x = np.array([*q0, *dq0], dtype=float)
    out = [x.copy()]
    n = int(round(T / dt))
    for i in range(n):
        t = i * dt
        k1 = f(t, x)
        k2 = f(t + dt / 2, x + dt / 2 * k1)
        k3 = f(t + dt / 2, x + dt / 2 * k2)
        k4 = f(t + dt, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x.copy())
    return np.array(out)


def test_gravity_compensated_arm_at_rest_stays_at_rest():
    q0 = [0.7, -1.2]
    X = _rk4_gravity_compensated(q0, [0.0, 0.0], T=2.0, dt=1e-3)
    assert np.max(np.abs(X[:, :2] - q0)) < 1e-12
    assert np.max(np.abs(X[:, 2:])) < 1e-12


def test_gravity_compensated_arm_conserves_kinetic_energy():
    X = _rk4_gravity_compensated([0.3, 1.1], [2.0, -3.0], T=2.0, dt=5e-4)
    ke = np.array([0.5 * x[2:] @ arm.mass_matrix(x[:2]) @ x[2:] for x in X])
    assert np.ptp(X[:, 1]) > 1.0  # the arm really moves (M changes along the way)
    assert np.max(np.abs(ke - ke[0])) < 1e-9 * ke[0]


# --- GL matrices (§6.2.2) ------------------------------------------------------------------------


def test_gl_product_against_explicit_loop():
    rng = np.random.default_rng(0)
    sizes = np.array([[3, 1], [2, 4], [5, 2]])
    gl = mp.gl_structure(sizes)
    assert gl.total == sizes.sum()
    blocks_W = [[rng.normal(size=s) for s in row] for row in sizes]
    blocks_P = [[rng.normal(size=s) for s in row] for row in sizes]
    W = np.concatenate([b for row in blocks_W for b in row])
    Phi = np.concatenate([b for row in blocks_P for b in row])
    out = np.zeros(sizes.shape)
    mp.gl_product(gl, W, Phi, out)
    expect = np.zeros(sizes.shape)
    for i in range(sizes.shape[0]):
        for j in range(sizes.shape[1]):
            for r in range(sizes[i, j]):
                expect[i, j] += blocks_W[i][j][r] * blocks_P[i][j][r]
    assert np.allclose(out, expect, rtol=0, atol=1e-14)
    # a shared basis with a bias entry: W_ijᵀ [φ, 1] (6.12)
    phi = rng.normal(size=4)
    gl_b = mp.gl_structure([[5, 5], [5, 5]])
    Wb = rng.normal(size=gl_b.total)
    for i in range(2):
        for j in range(2):
            o = gl_b.offsets[i, j]
            want = Wb[o : o + 4] @ phi + Wb[o + 4]
            assert mp.gl_entry(gl_b, Wb, i, j, phi, 1) == pytest.approx(want, abs=1e-14)
    with pytest.raises(ValueError):
        mp.gl_structure([[2, 0]])


def test_nominal_g_weights_give_inverse_inertia_at_zero():
    loop = build_loop(compose("chapter6", FIXED))
    p = loop.params
    expect = np.linalg.inv(arm.mass_matrix([0.0, 0.0]))
    for i in range(2):
        for j in range(2):
            phi = np.zeros(p.gl_g.sizes[i, j] - 1)  # only the bias counts: RBF weights are 0
            got = mp.gl_entry(p.gl_g, p.Wg0, i, j, phi, 1)
            assert got == pytest.approx(expect[i, j])


# --- wiring -------------------------------------------------------------------------------------


def test_true_model_in_place_of_the_networks_tracks(no_learning):
    _, its, rows = simulate("chapter6", [*FIXED, "estimates=true_model", "iterations=1"])
    assert its[0].status == COMPLETE
    r = rows[0]
    # measured 0.0042 and 0.0146 (no learning, NN estimates: 4.08 and 1.56)
    assert r["int_e_q1_sq"] < 0.01 and r["int_e_q2_sq"] < 0.03
    assert r["int_e_q1_sq"] < 0.01 * no_learning[0]["int_e_q1_sq"]
    assert r["int_e_q2_sq"] < 0.02 * no_learning[0]["int_e_q2_sq"]


def test_no_learning_is_the_same_every_iteration(no_learning):
    e1 = series(no_learning, "int_e_q1_sq")
    assert e1[0] == pytest.approx(4.077, rel=1e-3)
    assert no_learning[0]["int_e_q2_sq"] == pytest.approx(1.564, rel=1e-3)
    assert np.ptp(e1) <= 1e-12 * e1[0]


def test_only_q_reaches_observer_controller_and_laws():
    """Change the unmeasured q̇ at equal q, observer state and weights: u, the observer's and
    the laws' derivatives must not move; the plant's derivative must."""
    cfg = compose("chapter6", [*FIXED, "variant=corrected", "g_estimate=learned"])
    loop = build_loop(cfg)
    rhs = loop.integrate.rhs  # the loop's compiled rhs, around the book's arm
    ny, ns = len(loop.states), len(loop.signals)
    rng = np.random.default_rng(1)
    Y = np.zeros((50, ny))
    Y[:, :2] = rng.uniform(-1, 1, (50, 2))
    prev_Y = rng.normal(size=(2001, ny))
    prev_S = np.zeros((2001, ns))
    noise = np.zeros(2)
    z = np.array([0.03, 0.03, 1.0, 0.0])
    Yd = reference.at(loop.reference, 0.035, outputs=2)
    base = rng.normal(size=ny) * 0.3
    out = []
    for dq in ([0.7, -0.2], [-3.0, 4.0]):
        y = base.copy()
        y[0], y[1] = 0.4, 0.9
        y[2], y[3] = dq
        dy, sig = np.zeros(ny), np.zeros(ns)
        C = loop.clock_at(0.035)
        rhs(0.035, y, z, loop.params, Y, 35, prev_Y, prev_S, noise, Yd, C, dy, sig)
        out.append((dy.copy(), sig.copy()))
    (dy_a, sig_a), (dy_b, sig_b) = out
    for name in ("u_1", "u_2", "ur_1", "ur_2"):
        assert sig_a[loop.signals.index(name)] == sig_b[loop.signals.index(name)]
    assert np.array_equal(dy_a[4:], dy_b[4:])  # x̂, filters, Ŵ_f, Ŵ_g, Ŵ_Ξ
    assert not np.array_equal(dy_a[:4], dy_b[:4])  # the plant does see q̇


# --- as printed: the documented finding ---------------------------------------------------------


def test_book_g_estimate_collapses_in_iteration_1_and_joints_do_not_learn(book, no_learning):
    loop, its, rows = book
    assert len(rows) == 10 and all(it.status == COMPLETE for it in its)
    it1 = its[0]
    sv = it1.signal(loop, "sv_min_G")
    det = it1.signal(loop, "det_G")
    assert sv[0] == pytest.approx(1.07, abs=0.01)  # σ_min of the nominal M(0)^{−1}
    t_collapse = it1.t[np.argmax(sv < 0.1)]
    assert (sv < 0.1).any() and t_collapse < 0.1  # measured: σ_min < 0.1 at t = 0.051 s
    assert rows[0]["min_sv_G"] < 1e-3  # measured 4.6e-5
    assert np.sum(np.diff(np.sign(det)) != 0) > 100  # measured 378 sign changes of det Ĝ
    e1, e2 = series(rows, "int_e_q1_sq"), series(rows, "int_e_q2_sq")
    n1, n2 = no_learning[0]["int_e_q1_sq"], no_learning[0]["int_e_q2_sq"]
    # joint 1: 9.64 → 137.7, 34× worse than no learning (4.08) at k = 10
    assert e1[-1] > e1[0] and e1[-1] > 10 * n1
    # joint 2: 125 → 1.32 after the collapse, never below 0.1× no learning (min 0.46 vs 1.56);
    # the corrected variant reaches 0.0052
    assert e2[0] > 10 * n2 and e2.min() > 0.1 * n2
    assert e1.min() > n1  # joint 1 is worse than no learning in every iteration


def test_book_iteration_1_depends_on_the_step_size():
    _, _, fine = simulate("chapter6", [*FIXED, "dt=5e-4", "iterations=1"])
    _, _, coarse = simulate("chapter6", [*FIXED, "iterations=1"])
    # measured ∫(q1 − q1d)²: 9.64 (dt = 1e-3), 30.6 (5e-4): the collapse makes it chaotic
    ratio = fine[0]["int_e_q1_sq"] / coarse[0]["int_e_q1_sq"]
    assert ratio > 1.5 or ratio < 1 / 1.5


def test_printed_inverse_diverges_as_printed():
    _, its, rows = simulate("chapter6", [*FIXED, "inverse=printed", "iterations=2"])
    assert its[-1].status != COMPLETE and len(rows) == 1  # measured: diverges in k = 1


# --- corrected ----------------------------------------------------------------------------------


def test_corrected_both_joints_fall_by_10_in_10_iterations():
    _, its, rows = simulate("chapter6", [*FIXED, "variant=corrected"])
    e1, e2 = series(rows, "int_e_q1_sq"), series(rows, "int_e_q2_sq")
    assert all(it.status == COMPLETE for it in its)
    # measured 0.680 → 0.00181 (× 377), 0.386 → 0.00521 (× 74)
    assert e1[-1] < 0.1 * e1[0] and e2[-1] < 0.1 * e2[0]
    assert e1[-1] < 0.01 * e1[0]
    assert series(rows, "min_sv_G").min() == pytest.approx(1.07, abs=0.01)
    assert series(rows, "int_z1_sq")[-1] < 0.05 * rows[0]["int_z1_sq"]  # 0.322 → 0.00483


@pytest.mark.parametrize(
    "sweep",
    ["nn.f.neurons=10", "nn.f.neurons=30", "nn.xi.neurons=10", "nn.xi.neurons=40",
     "nn.g.init_scale=0.5", "nn.g.init_scale=2", "rand=uniform", "rand=uniform x0=null"],
)  # fmt: skip
def test_corrected_learns_for_the_open_choices_and_the_random_disturbance(sweep):
    _, its, rows = simulate("chapter6", [*FIXED, "variant=corrected", *sweep.split()])
    e1, e2 = series(rows, "int_e_q1_sq"), series(rows, "int_e_q2_sq")
    assert len(rows) == 10 and all(it.status == COMPLETE for it in its)
    # measured factors (joint 1, joint 2): f 10: 235, 74; f 30: 236, 225; Ξ 10, 40: 377, 74;
    # Ŵ_g,0 × 0.5: 212, 95; × 2: 47, 22; rand: 380, 74; rand and x0 drawn: 1120, 82
    assert e1[-1] < 0.1 * e1[0] and e2[-1] < 0.1 * e2[0]


@pytest.mark.parametrize("missing", ["driver=book", "gamma1=0.5", "g_estimate=learned"])
def test_each_correction_is_needed(missing):
    _, _, rows = simulate("chapter6", [*FIXED, "variant=corrected", missing])
    e1, e2 = series(rows, "int_e_q1_sq"), series(rows, "int_e_q2_sq")
    # measured (joint 1, joint 2) k = 1 → 10: driver=book 14.6 → 2414, 110 → 0.95;
    # γ1 = 0.5: 0.97 → 1.74, 0.54 → 0.44; Ĝ learned: 97.5 → 39.1, 30.0 → 424
    assert not (e1[-1] < 0.1 * e1[0] and e2[-1] < 0.1 * e2[0])
    assert max(e1[-1], e2[-1]) > 0.3  # the corrected variant ends at 0.0018, 0.0052


def test_corrected_is_converged_in_the_step_size():
    _, _, a = simulate("chapter6", [*FIXED, "variant=corrected", "iterations=3"])
    _, _, b = simulate("chapter6", [*FIXED, "variant=corrected", "iterations=3", "dt=5e-4"])
    for name in ("int_e_q1_sq", "int_e_q2_sq"):
        assert series(a, name) == pytest.approx(series(b, name), rel=2e-3)


def test_lmi_observer_gain_runs_and_learns_with_the_driver_rescaled():
    """The LMI's P is ~36× smaller than the printed one (P22 0.184 vs 6.68), and the driver
    2 q1 ξ scales with P: with q1 = 0.5 the corrected run learns slowly (× 3.2, × 2.5 in 10
    iterations); q1 = 18 restores the printed P's learning gain."""
    loop, its, rows = simulate("chapter6", [*FIXED, "variant=corrected", "observer.gain=lmi",
                                            "q1=18"])  # fmt: skip
    assert loop.info["observer_gain"] == "lmi"
    assert np.allclose(loop.info["K0"], loop.info["lmi_K0"])
    assert loop.info["lmi_m1"] == pytest.approx(arm.inertia_bounds()[0])
    assert 30 < lmi_p_ratio(loop) < 40
    assert all(it.status == COMPLETE for it in its)
    e1, e2 = series(rows, "int_e_q1_sq"), series(rows, "int_e_q2_sq")
    assert e1[-1] < 0.1 * e1[0] and e2[-1] < 0.1 * e2[0]  # measured × 385, × 70


def lmi_p_ratio(loop) -> float:
    from ailc_cli.components.lmi import BOOK_P6

    return BOOK_P6[2, 2] / np.asarray(loop.info["P"])[2, 2]


def test_cli_sweep_over_network_sizes(ailc):
    res = ailc("run", "-m", "chapter6", "variant=corrected", "nn.f.neurons=10,20",
               "iterations=2")  # fmt: skip
    assert res.returncode == 0, res.stderr
    sweeps = list((ailc.cwd / "outputs" / "sweeps").iterdir())
    header = (sweeps[0] / "0" / "summary.csv").read_text().splitlines()[0].split(",")
    for col in ("int_e_q1_sq", "int_e_q2_sq", "int_z1_sq", "max_abs_u", "min_sv_G"):
        assert col in header
    assert (sweeps[0] / "sweep_summary.csv").exists()
