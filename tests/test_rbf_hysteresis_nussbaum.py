"""Components of chapters 3-4: RBF nets (3.3), backlash-like hysteresis (4.3)-(4.6), Nussbaum
functions (4.7)-(4.11), and the shared learning-law pieces."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, solve_ivp

from ailc_cli.components import law, rbf
from ailc_cli.components.actuator import no_memory
from ailc_cli.components.actuators import backlash, none
from ailc_cli.components.actuators.backlash import Backlash
from ailc_cli.components.actuators.backlash import advance as backlash_advance
from ailc_cli.components.actuators.dead_zone import DeadZone, dead_zone
from ailc_cli.components.actuators.dead_zone import actuate as dead_zone_actuate
from ailc_cli.components.actuators.dead_zone import clock as dead_zone_clock
from ailc_cli.components.nussbaum import EXP_ZETA2_COS, ZETA2_COS, ZETA2_SIN, nussbaum

BOOK = Backlash(alpha=1.0, c=1.1635, B1=0.345, u0=0.0)  # §4.5.1 / Fig. 4.1
A = (BOOK.c - BOOK.B1) / BOOK.alpha  # the limit of |u − c v| in (4.6)


# ---------------------------------------------------------------- RBF network (3.3)


def test_book_centres_rule():
    w = [2.0, 3.0, 1.0, 1.5]
    c = rbf.book_centres(30, w)
    assert c.shape == (30, 4)
    for j in (1, 7, 15, 30):  # c_j = (2j − l)/l · w, j = 1..l
        np.testing.assert_allclose(c[j - 1], (2 * j - 30) / 30 * np.array(w), rtol=0, atol=1e-15)
    assert c[-1] == pytest.approx(w) and c[14] == pytest.approx([0, 0, 0, 0])


@pytest.mark.parametrize(("l", "w", "sigma"), [(30, [2, 3, 1, 1.5], 2.0), (20, [2, 3], 2.0),
                                                (10, [2, 3, 2, 3, 2], 0.7)])  # fmt: skip
def test_rbf_values_match_a_direct_numpy_computation(l, w, sigma):
    net = rbf.make_rbf(l, w, sigma)
    rng = np.random.default_rng(1)
    j = np.arange(1, l + 1)
    centres = np.outer((2.0 * j - l) / l, w)
    for _ in range(20):
        Z = rng.normal(scale=2.0, size=len(w))
        direct = np.exp(-np.sum((Z[None, :] - centres) ** 2, axis=1) / sigma**2)
        got = rbf.phi(net, Z)
        assert got.shape == (l,)
        np.testing.assert_allclose(got, direct, rtol=1e-13, atol=1e-300)
    assert rbf.phi(net, centres[3])[3] == 1.0  # φ_j(c_j) = 1


def test_rbf_gathers_its_inputs_into_its_own_scratch():
    net = rbf.make_rbf(5, [1.0, 2.0], 1.5, inputs=[3, 0])
    cand = np.array([0.4, 9.0, 9.0, -0.7])
    out = rbf.evaluate_inputs(net, cand)
    assert out is net.phi  # written in place, nothing allocated
    np.testing.assert_array_equal(net.z, [-0.7, 0.4])
    np.testing.assert_allclose(out, rbf.phi(net, [-0.7, 0.4]), rtol=1e-15)
    with pytest.raises(ValueError):
        rbf.make_rbf(5, [1.0, 2.0], 1.5, inputs=[0])


# ------------------------------------------------- backlash-like hysteresis (4.3)-(4.6)


def _drive(v: np.ndarray, a: Backlash = BOOK, u0: float = 0.0) -> np.ndarray:
    """u along a sampled v, stepped as the engine does: u_{n+1} = advance(u_n, v_n, v_{n+1})."""
    u = np.empty_like(v)
    u[0] = u0
    for n in range(v.size - 1):
        u[n + 1] = backlash_advance(u[n], v[n], v[n + 1], a)
    return u


def _ode(t: np.ndarray, m: float, omega: float = 2.3) -> np.ndarray:
    """(4.3) integrated in time with dv/dt = m ω cos ωt (an independent check)."""

    def f(tt, u):
        vv, dv = m * math.sin(omega * tt), m * omega * math.cos(omega * tt)
        return [BOOK.alpha * abs(dv) * (BOOK.c * vv - u[0]) + BOOK.B1 * dv]

    sol = solve_ivp(f, (t[0], t[-1]), [0.0], t_eval=t, rtol=1e-10, atol=1e-12, max_step=1e-2)
    return sol.y[0]


@pytest.mark.parametrize("m", [2.5, 3.5, 4.5, 5.5, 6.5])  # Fig. 4.1
def test_hysteresis_loops_of_fig_4_1(m):
    omega, per = 2.3, 2732  # samples per period (dt ≈ 1e-3), a multiple of 4
    period = 2 * math.pi / omega
    t = np.linspace(0.0, 3 * period, 3 * per + 1)
    v = m * np.sin(omega * t)
    u = _drive(v)
    # the exact incremental solution agrees with the time-domain ODE (4.3)
    assert np.max(np.abs(u - _ode(t, m))) < 1e-4
    # u − c v stays bounded by (c − B1)/α from u(0) = 0, v(0) = 0
    assert np.max(np.abs(u - BOOK.c * v)) <= A + 1e-12
    # the loop closes: the start-up offset (< 2A) contracts by e^{−α|Δv|} along the path of v,
    # and v travels 4m per period, so periods 2 and 3 differ by less than 2A e^{−4αm}
    second, third = u[per : 2 * per], u[2 * per : 3 * per]
    assert np.max(np.abs(second - third)) < 2 * A * math.exp(-4 * BOOK.alpha * m) + 1e-12
    # the closed loop has the analytic corners u − c v = ∓ A tanh(α m) at v = ±m
    top, bottom = per + per // 4, per + 3 * per // 4  # v = +m, then v = −m on period 2
    assert u[top] - BOOK.c * v[top] == pytest.approx(-A * math.tanh(BOOK.alpha * m), abs=1e-3)
    assert u[bottom] - BOOK.c * v[bottom] == pytest.approx(A * math.tanh(BOOK.alpha * m), abs=1e-3)
    # it is a loop, not a curve: at v = 0 the falling branch lies above the rising one
    rising = u[per]  # v = 0, v increasing
    falling = u[per + per // 2]  # v ≈ 0, v decreasing
    width = A * (1 - 2 * math.exp(-BOOK.alpha * m) / (1 + math.exp(-2 * BOOK.alpha * m)))
    assert falling - rising == pytest.approx(2 * width, rel=1e-2)


def test_hysteresis_limits_4_6():
    up = np.linspace(0.0, 40.0, 4001)  # v → +∞ from u(0) = 0
    u = _drive(up)
    assert u[-1] - BOOK.c * up[-1] == pytest.approx(-A, abs=1e-12)  # −(c − B1)/α
    down = np.linspace(up[-1], -40.0, 8001)  # then v → −∞
    u2 = _drive(down, u0=u[-1])
    assert u2[-1] - BOOK.c * down[-1] == pytest.approx(A, abs=1e-12)  # +(c − B1)/α
    # and the approach is exponential in the travelled distance of v: e^{−α |Δv|}
    i = np.searchsorted(up, 3.0)
    assert (u[i] - BOOK.c * up[i] + A) == pytest.approx(A * math.exp(-3.0), rel=1e-9)


def test_hysteresis_is_rate_independent_and_step_independent():
    m = 4.5
    fast = _drive(m * np.sin(np.linspace(0, 4 * math.pi, 2001)))
    fine = _drive(m * np.sin(np.linspace(0, 4 * math.pi, 20001)))[::10]
    # same samples of v: identical u; other sampling: the same curve up to the missed peaks
    slow = _drive(m * np.sin(0.1 * np.linspace(0, 40 * math.pi, 2001)))
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12)
    assert np.max(np.abs(fast - fine)) < 1e-3


def test_the_backlash_memory_starts_at_u0_and_rolls():
    """The contract's functions of (4.3): u_k(0) = u0 whatever v_k(0) is; after the memory
    rolls to (u_n, v_n), u advances from there by backlash_advance."""
    a = Backlash(1.0, 1.1635, 0.345, 0.3)
    z = backlash.initial(a)
    assert backlash.actuate(7.0, 0.0, z, a) == 0.3
    backlash.update(z, 0.3, 7.0, a)
    assert list(z) == [0.3, 7.0, 1.0]
    assert backlash.actuate(7.5, 0.0, z, a) == backlash_advance(0.3, 7.0, 7.5, a)
    assert backlash.actuate(6.0, 0.0, z, a) == backlash_advance(0.3, 7.0, 6.0, a)


@pytest.mark.parametrize("v", [-1.0, -0.25, -0.1, 0.0, 0.2, 0.25, 3.0])
def test_the_memoryless_actuators_leave_their_memory_alone(v):
    """Dead zone (2.3) and none through the contract: u = D(v) and u = v, memory untouched; the
    dead zone's ``actuate`` takes its clock's m(t) in place of t."""
    dz = DeadZone(1.0, 0.2, 1.0, 0.25, -0.25)
    z = np.zeros(1)
    c = np.array(dead_zone_clock(0.7, dz))
    assert c[0] == 1.0 + 0.2 * math.sin(0.7)
    assert dead_zone_actuate(v, c, z, dz) == dead_zone(v, 0.7, dz)
    assert none.actuate(v, 0.7, z, none.make(None)) == v
    no_memory(z, 1.0, v, dz)
    assert list(z) == [0.0]


# ------------------------------------------------------------ Nussbaum functions (4.7)-(4.11)


@pytest.mark.parametrize(("kind", "s_max", "step"), [(ZETA2_COS, 200.0, 1e-3),
                                                      (ZETA2_SIN, 200.0, 1e-3),
                                                      (EXP_ZETA2_COS, 20.0, 2e-5)])  # fmt: skip
def test_nussbaum_property_over_growing_intervals(kind, s_max, step):
    """sup and inf of (1/s)∫_0^s N over [0, S] grow without bound as S grows (4.7)-(4.8)."""
    zeta = np.arange(0.0, s_max + step / 2, step)
    n = np.array([nussbaum(kind, z) for z in zeta])
    mean = cumulative_trapezoid(n, zeta, initial=0.0)[1:] / zeta[1:]
    ends = np.linspace(s_max / 5, s_max, 5)
    sups = [mean[: int(e / step)].max() for e in ends]
    infs = [mean[: int(e / step)].min() for e in ends]
    assert all(b > 1.1 * a > 0 for a, b in zip(sups, sups[1:], strict=False))
    assert all(b < 1.1 * a < 0 for a, b in zip(infs, infs[1:], strict=False))
    assert sups[-1] > 0.5 * s_max and infs[-1] < -0.5 * s_max


def test_zeta2_cos_integral_and_parity():
    for s in (1.0, 7.3, 31.0):  # ∫_0^s ζ² cos ζ = s² sin s + 2 s cos s − 2 sin s
        z = np.linspace(0.0, s, 200001)
        num = np.trapezoid([nussbaum(ZETA2_COS, x) for x in z], z)
        assert num == pytest.approx(s * s * math.sin(s) + 2 * s * math.cos(s) - 2 * math.sin(s),
                                    rel=1e-6, abs=1e-6)  # fmt: skip
    for x in (0.3, 2.0, 5.5):  # Lemma 4.1 needs an even N: ζ² cos ζ and exp(ζ²)cos(πζ/2) are
        assert nussbaum(ZETA2_COS, -x) == nussbaum(ZETA2_COS, x)
        assert nussbaum(EXP_ZETA2_COS, -x) == nussbaum(EXP_ZETA2_COS, x)
        assert nussbaum(ZETA2_SIN, -x) == -nussbaum(ZETA2_SIN, x)  # ζ² sin ζ is odd
    assert nussbaum(ZETA2_COS, 1.5 * math.pi) == pytest.approx(0.0, abs=1e-13)


# ------------------------------------------------------------------- learning-law pieces


def test_law_pieces():
    assert law.difference(0.5, 2.0, 0.25, 3.0) == 0.5 + 2.0 * 0.25 * 3.0  # (3.26)
    # (3.28): (1−γ) x' = −γ x + γ x_prev + drive
    assert law.mixed_rate(1.0, 3.0, 0.5, 0.2) == pytest.approx((-0.5 + 1.5 + 0.2) / 0.5)
    assert law.sigma_modification_rate(2.0, 3.0, 1.0, 0.5, 1.0) == 3.0 * (1.0 - 0.5 * 2.0)
    assert law.sigma_modification_rate(2.0, 3.0, 1.0, 0.5, -1.0) == -3.0 * (1.0 + 0.5 * 2.0)
    prev = np.arange(12.0).reshape(4, 3)  # previous trace: 4 grid points, weights in cols 1, 2
    sig = np.zeros(3)
    phi = np.array([0.5, 2.0])
    out = law.difference_weights(prev, 0.1, 0.15, 1, 2.0, 0.5, phi, sig)
    w = np.array([5.5, 6.5]) + 2.0 * 0.5 * phi  # Ŵ_{k−1}(0.15) interpolated, plus q s φ
    np.testing.assert_allclose(sig[1:], w)
    assert out == pytest.approx(w @ phi)
