"""A controller of one's own, not in the book: PD feedback plus a learning feedforward,

    v_k(t) = u_ff,k(t) − kp e1,k(t) − kd e2,k(t),   u_ff,k(t) = u_ff,k−1(t) − q_ff e_s,k−1(t),

with e1 = x1 − y_d, e2 = x2 − ẏ_d, e_s = λ e1 + e2 (the chapters' filtered error) and
u_ff,0 ≡ 0, around any plant of the form (3.59) and any actuator of the chapters (chapter 2's
plant (2.56) behind its dead zone (2.3) in its experiment, ``pd_feedforward.yaml``: ``ailc run
pd_feedforward user=.``). It follows the contract of a scheme module
(``ailc_cli/schemes/__init__.py``), rule by rule below; its law's YAML
(``law/pd_feedforward.yaml``) names it with ``scheme: pd_feedforward``.
"""

from __future__ import annotations

import sys
from typing import NamedTuple

import numpy as np

from ailc_cli.components import observer
from ailc_cli.components.actuator import FORM_BLACK_BOX, black_box_actuator
from ailc_cli.components.clock import blocks, plant_and_actuator
from ailc_cli.components.extension import source_key
from ailc_cli.components.plant import FORM_3_59, second_order_plant
from ailc_cli.engine import reference as ref
from ailc_cli.engine.loop import ClosedLoop, at_time, columns, delayed, loop_of
from ailc_cli.ranges import non_negative, positive

# Rule 2: the columns, by name.
STATES = ["x1", "x2"]
SIGNALS = ["y_d", "y_d1", "e1", "e2", "e_s", "u_ff", "v", "u", "x1_tau1", "x2_tau2"]
SIG = columns(SIGNALS)

# Rule 4: the options of the group chosen by name (law) its loop is written for.
ACCEPTS = {"law": (("pd_feedforward",), "its own law (law=pd_feedforward)")}
# Rule 5: the forms of the plant, actuator and observer modules it takes (any black-box actuator,
# no observer: it measures the state).
PLANT_FORM = FORM_3_59
ACTUATOR_FORM = FORM_BLACK_BOX
OBSERVER_FORM = observer.FORM_NONE
# Rule 6: the ranges of its keys (kp and kd as chapter 1's laws range theirs).
RULES = {"kp": non_negative, "kd": non_negative, "q_ff": non_negative, "lam": positive}
# Rule 8: its law's YAML brings it.
CHOSEN_BY_LAW = True


class Gains(NamedTuple):
    kp: float
    kd: float
    q_ff: float
    lam: float


class Params(NamedTuple):
    plant: tuple
    actuator: tuple
    gains: Gains
    dt: float


def _rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, C, dy, sig):  # pragma: no cover
    """Rule 3: the delayed states through ``delayed``, the previous iteration through
    ``at_time``, y_d through ``Yd``, the functions of t alone through the loop's clock ``C``
    (``plant_and_actuator``); the components by the names loop_of binds."""
    g = p.gains
    x1, x2 = y[0], y[1]
    yd, yd1 = Yd[0, 0], Yd[0, 1]
    e1, e2 = x1 - yd, x2 - yd1
    e_s = g.lam * e1 + e2
    u_ff = at_time(prev_S, p.dt, t, SIG.u_ff) - g.q_ff * at_time(prev_S, p.dt, t, SIG.e_s)
    v = u_ff - g.kp * e1 - g.kd * e2
    u = actuate(v, t, C, AT.actuator, z, p.actuator)  # noqa: F821
    tau1, tau2 = C[AT.plant], C[AT.plant + 1]  # noqa: F821 - the plant's delays
    x1_tau = delayed(Y, n, p.dt, t, y, t - tau1, 0)
    x2_tau = delayed(Y, n, p.dt, t, y, t - tau2, 1)
    dy[0] = x2
    dy[1] = plant_accel(t, C, AT.plant, x1, x2, x1_tau, x2_tau, u, noise[0], p.plant)  # noqa: F821
    sig[SIG.y_d], sig[SIG.y_d1], sig[SIG.e1], sig[SIG.e2], sig[SIG.e_s] = yd, yd1, e1, e2, e_s
    sig[SIG.u_ff], sig[SIG.v], sig[SIG.u] = u_ff, v, u
    sig[SIG.x1_tau1], sig[SIG.x2_tau2] = x1_tau, x2_tau


def _update(z, sig, p):  # pragma: no cover - rule 3: the actuator's memory, at grid points
    actuator_update(z, sig[SIG.u], sig[SIG.v], p.actuator)  # noqa: F821


def build(cfg) -> ClosedLoop:
    """Rule 1: the closed loop of a checked config."""
    plant = second_order_plant(cfg)
    actuator = black_box_actuator(cfg.actuator)
    gains = Gains(float(cfg.kp), float(cfg.kd), float(cfg.q_ff), float(cfg.lam))
    params = Params(plant.params, actuator.params, gains, float(cfg.dt))

    def initial(x0, previous):
        return np.array(x0, dtype=float), actuator.initial(actuator.params)

    key = f"{plant.key}_{actuator.key}_{source_key(sys.modules[__name__])}"
    at = blocks(0, plant.n_clock, actuator.n_clock)  # where each block of the clock starts
    return ClosedLoop(
        name="pd_feedforward", states=STATES, signals=SIGNALS, params=params,
        integrate=loop_of("pd_feedforward", key, _rhs, _update, clock=plant_and_actuator,
                          clock_size=at.size, AT=at,
                          plant_clock=plant.clock, plant_accel=plant.accel,
                          actuate=actuator.actuate, actuator_clock=actuator.clock,
                          actuator_update=actuator.update),
        initial=initial, n_plant=2, reference=ref.from_config(cfg.reference), n_noise=1,
        info={"law": "pd_feedforward", "end_values": [], "peak_values": ["u_ff"]},
    )  # fmt: skip
