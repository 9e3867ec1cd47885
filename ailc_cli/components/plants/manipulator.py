"""The 2-DOF rigid manipulator of chapter 6, plant (6.1)-(6.4) of §6.5, of the form (6.1)
(:mod:`ailc_cli.components.manipulator`):
M(q) q̈ + C(q, q̇) q̇ + G(q) + H(q_τ) = u + d, with (§6.5)

    m11 = m1 lc1² + m2(l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2,
    m12 = m21 = m2(lc2² + l1 lc2 cos q2) + I2,   m22 = m2 lc2² + I2,
    c11 = h q̇2, c12 = h q̇1 + h q̇2, c21 = −h q̇1, c22 = 0,   h = −m2 l1 lc2 sin q2,
    G1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),  G2 = m2 lc2 g cos(q1 + q2),
    H = [H_amp sin t e^{−|cos 0.5t|} y_τ1 sin y_τ1,  H_amp cos t e^{−|cos 0.5t|} y_τ2 cos y_τ2],
    τ1 = 0.5(1 + sin 0.3t), τ2 = 0.8(1 − sin 0.5t),  d = [0.1 rand sin t, 0.1 rand sin t],

m1 = m2 = 1, l1 = l2 = 0.5, lc1 = lc2 = 0.25, I1 = I2 = 0.1, g = 9.81. In state form (6.4)
x1 = q, x2 = q̇: ẋ2 = f(x) − g(x1) H + g(x1) u + g(x1) d with f = −M^{−1}(C q̇ + G) and
g = M^{−1}. The compiled functions take scalars (no allocation in the RK4 loop); the numpy
wrappers are for tests and for the nominal g-estimate M(0)^{−1}.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.manipulator import FORM_6_1
from ailc_cli.ranges import choice

FORM = FORM_6_1


class Manipulator(NamedTuple):
    """Parameters of (6.1) as §6.5 gives them, the delays τ_i(t) = amp_i(1 + sign_i sin ω_i t),
    and the amplitudes of H and d."""

    m1: float
    m2: float
    l1: float
    lc1: float
    lc2: float
    I1: float
    I2: float
    g: float
    h_amp: float
    d_amp: float
    tau1_amp: float
    tau1_sign: float
    tau1_omega: float
    tau2_amp: float
    tau2_sign: float
    tau2_omega: float


BOOK = Manipulator(1.0, 1.0, 0.5, 0.25, 0.25, 0.1, 0.1, 9.81, 0.5, 0.1,
                   0.5, 1.0, 0.3, 0.8, -1.0, 0.5)  # fmt: skip


def make(pl, g_sign: float = 1.0) -> Manipulator:
    """A :class:`Manipulator` from conf/plant/manipulator.yaml (no sign: ``g_sign`` unused)."""
    return Manipulator(
        float(pl.m1), float(pl.m2), float(pl.l1), float(pl.lc1), float(pl.lc2), float(pl.I1),
        float(pl.I2), float(pl.g), float(pl.h_amp), float(pl.d_amp),
        float(pl.tau1.amp), float(pl.tau1.sign), float(pl.tau1.omega),
        float(pl.tau2.amp), float(pl.tau2.sign), float(pl.tau2.omega),
    )  # fmt: skip


@njit(cache=True)
def inertia(q2: float, P: Manipulator) -> tuple[float, float, float]:
    """(m11, m12, m22) of M(q) (§6.5); M depends on q2 only, m21 = m12."""
    c2 = math.cos(q2)
    m11 = (P.m1 * P.lc1 * P.lc1 + P.m2 * (P.l1 * P.l1 + P.lc2 * P.lc2 + 2.0 * P.l1 * P.lc2 * c2)
           + P.I1 + P.I2)  # fmt: skip
    m12 = P.m2 * (P.lc2 * P.lc2 + P.l1 * P.lc2 * c2) + P.I2
    m22 = P.m2 * P.lc2 * P.lc2 + P.I2
    return m11, m12, m22


@njit(cache=True)
def coriolis(q2: float, dq1: float, dq2: float, P: Manipulator):
    """(c11, c12, c21, c22) of C(q, q̇) (§6.5), h = −m2 l1 lc2 sin q2."""
    h = -P.m2 * P.l1 * P.lc2 * math.sin(q2)
    return h * dq2, h * dq1 + h * dq2, -h * dq1, 0.0


@njit(cache=True)
def gravity(q1: float, q2: float, P: Manipulator) -> tuple[float, float]:
    """(G1, G2) of G(q) (§6.5)."""
    c12 = math.cos(q1 + q2)
    G2 = P.m2 * P.lc2 * P.g * c12
    return (P.m1 * P.lc1 + P.m2 * P.l1) * P.g * math.cos(q1) + G2, G2


@njit(cache=True)
def taus(t: float, P: Manipulator) -> tuple[float, float]:
    """(τ1(t), τ2(t)) = (0.5(1 + sin 0.3t), 0.8(1 − sin 0.5t))  (§6.5)."""
    return (P.tau1_amp * (1.0 + P.tau1_sign * math.sin(P.tau1_omega * t)),
            P.tau2_amp * (1.0 + P.tau2_sign * math.sin(P.tau2_omega * t)))  # fmt: skip


@njit(cache=True)
def delay_term(t: float, y_tau1: float, y_tau2: float, P: Manipulator) -> tuple[float, float]:
    """H(y_τ) = [0.5 sin t e^{−|cos 0.5t|} y_τ1 sin y_τ1,
    0.5 cos t e^{−|cos 0.5t|} y_τ2 cos y_τ2]  (§6.5)."""
    a = P.h_amp * math.exp(-math.fabs(math.cos(0.5 * t)))
    return (a * math.sin(t) * y_tau1 * math.sin(y_tau1),
            a * math.cos(t) * y_tau2 * math.cos(y_tau2))  # fmt: skip


@njit(cache=True)
def disturbance(t: float, rand1: float, rand2: float, P: Manipulator) -> tuple[float, float]:
    """d = [0.1 rand sin t, 0.1 rand sin t]  (§6.5); one random factor per joint."""
    s = P.d_amp * math.sin(t)
    return s * rand1, s * rand2


@njit(cache=True)
def solve2(a11, a12, a21, a22, b1, b2) -> tuple[float, float]:
    """x = A^{−1} b for a 2×2 matrix A (Cramer's rule)."""
    det = a11 * a22 - a12 * a21
    return (a22 * b1 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det


@njit(cache=True)
def accel_from_force(q1, q2, dq1, dq2, F1, F2, P: Manipulator) -> tuple[float, float]:
    """q̈ = M^{−1}(F − C q̇ − G) for the generalised force F = u + d − H  (6.3)."""
    m11, m12, m22 = inertia(q2, P)
    c11, c12, c21, c22 = coriolis(q2, dq1, dq2, P)
    G1, G2 = gravity(q1, q2, P)
    r1 = F1 - c11 * dq1 - c12 * dq2 - G1
    r2 = F2 - c21 * dq1 - c22 * dq2 - G2
    return solve2(m11, m12, m12, m22, r1, r2)


@njit(cache=True)
def accel(t, q1, q2, dq1, dq2, y_tau1, y_tau2, u1, u2, rand1, rand2, P: Manipulator):
    """q̈ of (6.1)/(6.3): M^{−1}(u + d − C q̇ − G − H(y_τ))."""
    H1, H2 = delay_term(t, y_tau1, y_tau2, P)
    d1, d2 = disturbance(t, rand1, rand2, P)
    return accel_from_force(q1, q2, dq1, dq2, u1 + d1 - H1, u2 + d2 - H2, P)


@njit(cache=True)
def f_true(q1, q2, dq1, dq2, P: Manipulator) -> tuple[float, float]:
    """f(x) = −M^{−1}(C q̇ + G)  (6.4)."""
    return accel_from_force(q1, q2, dq1, dq2, 0.0, 0.0, P)


@njit(cache=True)
def g_true(q1: float, q2: float, P: Manipulator) -> tuple[float, float, float, float]:
    """g(x1) = M^{−1}(q)  (6.4), as (g11, g12, g21, g22); M depends on q2 only."""
    m11, m12, m22 = inertia(q2, P)
    det = m11 * m22 - m12 * m12
    return m22 / det, -m12 / det, -m12 / det, m11 / det


# numpy views, for tests and set-up


def mass_matrix(q, P: Manipulator = BOOK) -> np.ndarray:
    m11, m12, m22 = inertia(float(q[1]), P)
    return np.array([[m11, m12], [m12, m22]])


def C(q, dq, P: Manipulator = BOOK) -> np.ndarray:
    c11, c12, c21, c22 = coriolis(float(q[1]), float(dq[0]), float(dq[1]), P)
    return np.array([[c11, c12], [c21, c22]])


def G(q, P: Manipulator = BOOK) -> np.ndarray:
    return np.array(gravity(float(q[0]), float(q[1]), P))


def H(t, y_tau, P: Manipulator = BOOK) -> np.ndarray:
    return np.array(delay_term(float(t), float(y_tau[0]), float(y_tau[1]), P))


def inertia_bounds(P: Manipulator = BOOK) -> tuple[float, float]:
    """(m1, m2) of (6.2), 0 < m1 I ≤ M(q) ≤ m2 I for all q, from the structure of M:
    with a = m2 lc2² + I2, b = m2 l1 lc2, e = m1 lc1² + m2 l1² + I1, M = [[e + a + 2bc, a + bc],
    [a + bc, a]] (c = cos q2), so tr M ≤ e + 2a + 2b =: m2 and det M = ea − b²c² ≥ ea − b²;
    λ_min ≥ det/λ_max ≥ (ea − b²)/m2 =: m1."""
    a = P.m2 * P.lc2**2 + P.I2
    b = P.m2 * P.l1 * P.lc2
    e = P.m1 * P.lc1**2 + P.m2 * P.l1**2 + P.I1
    upper = e + 2 * a + 2 * b
    return (e * a - b * b) / upper, upper


# The delays τ1, τ2 ≥ 0 for all t (ailc_cli.components.plant.check_delays): their keys, τ(t)
# as computed above, and the coefficients (offset, a, b, ω) of offset + a sin ωt + b cos ωt.
DELAYS = [([f"plant.tau{i}.amp", f"plant.tau{i}.sign", f"plant.tau{i}.omega"],
           f"τ{i}(t) = amp (1 + sign sin ωt)", lambda a, s, w: (a, a * s, 0.0, w))
          for i in (1, 2)]  # fmt: skip

# The ranges of this plant's keys (``plant.<key>``).
RULES = {"history": choice("initial", "zero")}
