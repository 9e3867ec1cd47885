"""A plant of one's own of the form (5.81) under chapter 5's two observer-based controllers
(a file of its own, so that the parallel suite runs it beside tests/test_extending.py)."""

from __future__ import annotations

import json

import pytest

from tests.test_extending import _ailc, _key, _metric, own_folder

# Plant (5.81) written again as a module of one's own, from the book's equation: the same
# arithmetic as ailc_cli.components.plant.chapter5_accel, so the two routes must agree bit for bit.
OUTPUT_PLANT = """
import math
from typing import NamedTuple
from numba import njit

from ailc_cli.components.plant import FORM_5_81

FORM = FORM_5_81  # only the output y = x1 is delayed


class P581(NamedTuple):
    h_amp: float
    d_amp: float
    a1: float
    w1: float
    a2: float
    w2: float


def make(node, g_sign):
    return P581(node.h_amp, node.d_amp, node.tau1_amp, node.tau1_omega, node.tau2_amp,
                node.tau2_omega)


@njit(cache=True)
def taus(t, P):
    return P.a1 * (1.0 + math.sin(P.w1 * t)), P.a2 * (1.0 + math.sin(P.w2 * t))


@njit(cache=True)
def accel(t, x1, x2, y1, y2, u, rand, P):
    f = -x1 * x2 * math.sin(x1 * x2)
    h = P.h_amp * math.sin(t) * math.exp(-math.fabs(math.cos(0.5 * t))) * (
        y1 * math.sin(y1) + y2 * math.sin(y2))
    return f + h + u + P.d_amp * rand * math.sin(t)
"""


@pytest.mark.parametrize("name", ["chapter5", "chapter5_error"])
def test_chapter5s_controllers_take_a_plant_of_the_form_5_81_of_ones_own(tmp_path, name):
    """The observer-based controllers of §5.3 and §5.4 close their loops around a module of
    the form (5.81): the book's plant written as a module runs bit for bit as the built-in."""
    folder = own_folder(tmp_path, "plant", "chapter5", "plant_581", OUTPUT_PLANT)
    common = ["exp=1", "variant=corrected", "iterations=2", "dt=2e-3"]
    for plant, run in (("chapter5", "run_book"), ("mine", "run_mine")):
        r = _ailc(folder, ["run", name, "user=.", f"plant={plant}", *common,
                           f"hydra.run.dir={tmp_path / run}"])  # fmt: skip
        assert r.returncode == 0, r.stderr
    info = json.loads((tmp_path / "run_mine" / "run.json").read_text())["info"]
    assert info["plant_module"] == _key(folder, "plant_581")
    for metric in ("int_z1_sq", "int_s2" if name == "chapter5" else "int_e1_sq"):
        assert _metric(tmp_path / "run_book", metric) == _metric(tmp_path / "run_mine", metric)
