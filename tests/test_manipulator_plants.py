"""A manipulator of one's own of the form (6.1) under chapter 6's controller (6.36)-(6.44)."""

from __future__ import annotations

import json

import h5py
import pytest

from tests.test_extending import _ailc, _key, _metric, own_folder

# The two-link arm of §6.5 written again as a module of one's own, from (6.1) and §6.5's M, C,
# G, H, d: the same arithmetic as ailc_cli.components.manipulator, so the two routes agree bit for
# bit. It
# has no f_true and g_true: the controller's true-model branch is not compiled without them.
ARM = """
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.manipulator import FORM_6_1
from ailc_cli.components.plant import FORM_3_59

FORM = FORM_6_1  # M(q) q'' + C(q, q') q' + G(q) + H(y_tau) = u + d


class Arm(NamedTuple):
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
    a1: float
    s1: float
    w1: float
    a2: float
    s2: float
    w2: float


def make(node, g_sign):
    return Arm(node.m1, node.m2, node.l1, node.lc1, node.lc2, node.I1, node.I2, node.g,
               node.h_amp, node.d_amp, node.tau1.amp, node.tau1.sign, node.tau1.omega,
               node.tau2.amp, node.tau2.sign, node.tau2.omega)


@njit(cache=True)
def _m(q2, P):
    c2 = math.cos(q2)
    m11 = (P.m1 * P.lc1 * P.lc1 + P.m2 * (P.l1 * P.l1 + P.lc2 * P.lc2 + 2.0 * P.l1 * P.lc2 * c2)
           + P.I1 + P.I2)
    return m11, P.m2 * (P.lc2 * P.lc2 + P.l1 * P.lc2 * c2) + P.I2, P.m2 * P.lc2 * P.lc2 + P.I2


@njit(cache=True)
def taus(t, P):
    return P.a1 * (1.0 + P.s1 * math.sin(P.w1 * t)), P.a2 * (1.0 + P.s2 * math.sin(P.w2 * t))


@njit(cache=True)
def accel(t, q1, q2, dq1, dq2, y_tau1, y_tau2, u1, u2, rand1, rand2, P):
    a = P.h_amp * math.exp(-math.fabs(math.cos(0.5 * t)))
    H1 = a * math.sin(t) * y_tau1 * math.sin(y_tau1)
    H2 = a * math.cos(t) * y_tau2 * math.cos(y_tau2)
    s = P.d_amp * math.sin(t)
    F1, F2 = u1 + s * rand1 - H1, u2 + s * rand2 - H2
    m11, m12, m22 = _m(q2, P)
    h = -P.m2 * P.l1 * P.lc2 * math.sin(q2)
    c11, c12, c21, c22 = h * dq2, h * dq1 + h * dq2, -h * dq1, 0.0
    c = math.cos(q1 + q2)
    G2 = P.m2 * P.lc2 * P.g * c
    G1 = (P.m1 * P.lc1 + P.m2 * P.l1) * P.g * math.cos(q1) + G2
    r1 = F1 - c11 * dq1 - c12 * dq2 - G1
    r2 = F2 - c21 * dq1 - c22 * dq2 - G2
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


def mass_matrix(q, P):
    m11, m12, m22 = _m(float(q[1]), P)
    return np.array([[m11, m12], [m12, m22]])


def inertia_bounds(P):
    a = P.m2 * P.lc2**2 + P.I2
    b = P.m2 * P.l1 * P.lc2
    e = P.m1 * P.lc1**2 + P.m2 * P.l1**2 + P.I1
    upper = e + 2 * a + 2 * b
    return (e * a - b * b) / upper, upper
"""


def _arm(tmp_path, source: str = ARM):
    return own_folder(tmp_path, "plant", "manipulator", "arm_61", source)


def test_chapter6_takes_a_manipulator_of_ones_own(tmp_path):
    """The book's arm written as a module runs bit for bit as the built-in (Ŵ_g,0 from its
    M(0)) and learns; the observer's LMI (6.10) takes the module's m1 and gives the built-in's
    gains; the run records which source ran."""
    folder = _arm(tmp_path)
    runs = {}
    for plant in ("manipulator", "mine"):
        for name, args in (("learn", ["variant=corrected", "iterations=5"]),
                           ("lmi", ["observer.gain=lmi", "iterations=1"])):  # fmt: skip
            runs[plant, name] = run = tmp_path / f"{plant}_{name}"
            r = _ailc(folder, ["run", "chapter6", "user=.", f"plant={plant}", *args,
                               f"hydra.run.dir={run}"])  # fmt: skip
            assert r.returncode == 0, r.stderr
    info = {k: json.loads((run / "run.json").read_text())["info"] for k, run in runs.items()}
    assert info["mine", "learn"]["plant_module"] == _key(folder, "arm_61")
    for key in ("m1", "Wg0_bias"):
        assert info["mine", "learn"][key] == info["manipulator", "learn"][key]
    assert info["mine", "lmi"]["K0"] == info["manipulator", "lmi"]["K0"]
    assert _traces(runs["mine", "learn"]) == _traces(runs["manipulator", "learn"])
    for metric in ("int_e_q1_sq", "int_e_q2_sq"):
        e = _metric(runs["mine", "learn"], metric)
        assert e[-1] < e[0] / 5  # the estimates learn over the iterations


def _traces(run) -> dict[str, bytes]:
    """Every state and signal of every iteration of a run's traces.h5, as bytes."""
    with h5py.File(run / "traces.h5", "r") as f:
        its = f["iterations"]
        out = {f"{k}/{n}": its[k][n][()].tobytes() for k in its for n in its[k]}
    assert len(out) > 5 * 40  # 5 iterations of t, 4 + 6 states, 41 signals and the weights
    return out


@pytest.mark.parametrize(
    ("args", "edit", "message"),
    [
        (["chapter6", "plant=mine", "estimates=true_model"], ("", ""),
         "estimates=true_model: plant.module=arm_61 defines no f_true or g_true (the true f "
         "and M^{-1} of (6.4) that it uses)"),
        (["chapter6", "plant=mine"], ("FORM = FORM_6_1", "FORM = FORM_3_59"),
         "plant.module=arm_61: the module offers a plant of the form (3.59); chapter6's "
         "controller needs (6.1)"),
        (["chapter6", "plant=mine"], ("def inertia_bounds(", "def bounds("),
         "plant.module=arm_61: module 'arm_61' lacks inertia_bounds (form (6.1): see "
         "ailc_cli.components.manipulator), in "),
        (["chapter3", "plant=mine"], ("", ""),
         "plant.module=arm_61: the module offers a plant of the form (6.1); chapter3's "
         "controller needs (3.59)"),
        (["chapter6", "plant=chapter2"], ("", ""),
         "plant=chapter2: the module offers a plant of the form (3.59); chapter6's controller "
         "needs (6.1)"),
        (["chapter5", "plant=manipulator"], ("", ""),
         "plant=manipulator: the module offers a plant of the form (6.1); chapter5's controller "
         "needs (5.81)"),
        (["chapter6", "plant=chapter2", "observer.gain=lmi"], ("", ""),
         "plant=chapter2: the module offers a plant of the form (3.59); chapter6's controller "
         "needs (6.1)"),
        (["chapter5", "observer=manipulator", "observer.gain=lmi"], ("", ""),
         "observer=manipulator: the module offers an observer of the form (6.8); chapter5's "
         "controller needs (5.12)"),
        (["chapter6", "plant.m1=-5"], ("", ""),
         "plant.m1: M(q) of (6.1) is not positive definite for these parameters (m1 of (6.2) "
         "= -0.01556)"),
        (["chapter6", "plant=mine", "plant.m1=-5", "observer.gain=lmi"], ("", ""),
         "plant.m1: M(q) of (6.1) is not positive definite for these parameters (m1 of (6.2) "
         "= -0.01556)"),
        (["chapter6", "plant=mine"],
         ("    return Arm(", "    raise RuntimeError('boom')\n    return Arm("),
         "plant.module=arm_61: make(node, g_sign) failed (RuntimeError: boom), in "),
    ],
)  # fmt: skip
def test_a_manipulator_that_does_not_fit_is_refused(tmp_path, args, edit, message):
    """Before a run, exit 2, one line: a module without the true model under
    estimates=true_model, of another form, incomplete, or whose make fails; an arm whose M(q)
    is not positive definite; the arm under another controller, another plant under chapter
    6's (also where the LMI (6.10) would have asked it for m1)."""
    folder = _arm(tmp_path, ARM.replace(*edit))
    run = tmp_path / "run"
    r = _ailc(folder, ["run", args[0], "user=.", *args[1:], f"hydra.run.dir={run}"])
    assert r.returncode == 2, r.stderr
    if message.endswith(", in "):  # the module's file ends the line
        message += str(folder / "arm_61.py")
    assert r.stderr.strip() == f"ailc: error: {message}"
    assert not run.exists()
