"""A damped pendulum with a time-varying delay in its state feedback: a plant of the form
(3.59) for ``ailc run chapter3 user=. plant=pendulum`` (the contract:
``ailc_cli.components.plant``).

    ẋ1 = x2,
    ẋ2 = −(g/l) sin x1 − c x2 + a sin x1(t − τ(t)) + b u + d · rand · sin t,
    τ(t) = tau_c + tau_amp sin(tau_omega t),

x1 the angle (rad), x2 its rate, u the torque (per unit inertia) through chapter 3's actuator,
rand the seeded random number of the step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from ailc_cli.components.plant import FORM_3_59

FORM = FORM_3_59  # ẋ1 = x2, ẋ2 = F(t, x1, x2, x1(t − τ1), x2(t − τ2), u, rand)


class Pendulum(NamedTuple):
    g_over_l: float
    damping: float
    delay_gain: float
    b: float
    d_amp: float
    tau_c: float
    tau_amp: float
    tau_omega: float


def make(node, g_sign: float) -> Pendulum:
    """The parameters from ``plant/pendulum.yaml`` (``g_sign`` flips the input gain b)."""
    return Pendulum(float(node.g_over_l), float(node.damping), float(node.delay_gain),
                    g_sign * float(node.b), float(node.d_amp), float(node.tau.c),
                    float(node.tau.amp), float(node.tau.omega))  # fmt: skip


@njit(cache=True)
def taus(t: float, P: Pendulum) -> tuple[float, float]:
    """(τ1, τ2): the one delay τ(t) of the angle (τ2 is unused: F reads x1(t − τ) only)."""
    tau = P.tau_c + P.tau_amp * math.sin(P.tau_omega * t)
    return tau, tau


@njit(cache=True)
def accel(t, x1, x2, x1_tau, x2_tau, u, rand, P: Pendulum) -> float:
    """ẋ2 of the delayed pendulum."""
    gravity = -P.g_over_l * math.sin(x1)
    delayed_feedback = P.delay_gain * math.sin(x1_tau)
    return gravity - P.damping * x2 + delayed_feedback + P.b * u + P.d_amp * rand * math.sin(t)


# Optional: the delay, checked ≥ 0 for all t before a run (ailc_cli.components.plant.check_delays):
# its keys, τ(t) as computed above, and (offset, a, b, ω) of offset + a sin ωt + b cos ωt.
DELAYS = [(["plant.tau.c", "plant.tau.amp", "plant.tau.omega"],
           "τ(t) = c + amp sin(ωt)", lambda c, a, w: (c, a, 0.0, w))]  # fmt: skip
