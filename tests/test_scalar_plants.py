"""A plant of one's own of the form (1.14) under §1.2.2's controller (1.15) and its laws."""

from __future__ import annotations

import json

import pytest

from tests.test_extending import _ailc, _key, _metric, own_folder

# Plant (1.14) written again as a module of one's own, from the book's equation: the same
# arithmetic as ailc_cli.components.plant.scalar_theta and scalar_xi, so the two routes agree bit
# for bit.
SCALAR_PLANT = """
import math
from typing import NamedTuple
from numba import njit

from ailc_cli.components.plant import FORM_1_14, FORM_3_59

FORM = FORM_1_14  # x' = theta(t) xi(x) + u


class P114(NamedTuple):
    theta0: float
    theta1: float
    omega: float
    sin_form: int


def make(node, g_sign):
    return P114(node.theta0, node.theta1, node.omega_theta, 1 if node.xi == "x_sin_x" else 0)


@njit(cache=True)
def theta(t, P):
    return P.theta0 + P.theta1 * math.sin(P.omega * t)


@njit(cache=True)
def xi(x, P):
    return x * math.sin(x) if P.sin_form == 1 else x * x
"""


@pytest.mark.parametrize("law", ["french", "qu", "chien"])
def test_the_scalar_laws_take_a_plant_of_the_form_1_14_of_ones_own(tmp_path, law):
    """The book's plant written as a module runs bit for bit as the built-in, and learns."""
    folder = own_folder(tmp_path, "plant", "scalar", "plant_114", SCALAR_PLANT)
    common = [f"law={law}", "plant.xi=x_sin_x", "iterations=4"]
    for plant, run in (("scalar", "run_book"), ("mine", "run_mine")):
        r = _ailc(folder, ["run", "scalar", "user=.", f"plant={plant}", *common,
                           f"hydra.run.dir={tmp_path / run}"])  # fmt: skip
        assert r.returncode == 0, r.stderr
    info = json.loads((tmp_path / "run_mine" / "run.json").read_text())["info"]
    assert info["plant_module"] == _key(folder, "plant_114")
    e1 = _metric(tmp_path / "run_mine", "int_e1_sq")
    assert e1 == _metric(tmp_path / "run_book", "int_e1_sq")
    assert e1[-1] < e1[0]  # the estimate of θ(t) learns over the iterations


@pytest.mark.parametrize(
    ("args", "edit", "message"),
    [
        (["scalar", "plant=mine"], ("FORM = FORM_1_14", "FORM = FORM_3_59"),
         "plant.module=plant_114: the module offers a plant of the form (3.59); scalar's "
         "controller needs (1.14)"),
        (["chapter3", "plant=mine"], ("", ""),
         "plant.module=plant_114: the module offers a plant of the form (1.14); chapter3's "
         "controller needs (3.59)"),
        (["scalar", "plant=mine"], ("FORM = FORM_1_14", 'FORM = "(1.14)"'),
         "plant.module=plant_114: module 'plant_114' has FORM = '(1.14)': a plant module's FORM "
         "must be one of the forms ailc_cli.components.plant (or ailc_cli.components."
         "manipulator) declares (see docs/extending.md), in "),
        (["scalar", "plant=mine"], ("def xi(", "def regressor("),
         "plant.module=plant_114: module 'plant_114' lacks xi (form (1.14): see "
         "ailc_cli.components.plant), in "),
    ],
)  # fmt: skip
def test_a_scalar_plant_of_another_form_or_incomplete_is_refused(tmp_path, args, edit, message):
    source = SCALAR_PLANT.replace(*edit)
    folder = own_folder(tmp_path, "plant", "scalar", "plant_114", source)
    run = tmp_path / "run"
    r = _ailc(folder, ["run", args[0], "user=.", *args[1:], f"hydra.run.dir={run}"])
    assert r.returncode == 2, r.stderr
    if message.endswith(", in "):  # the module's file ends the line
        message += str(folder / "plant_114.py")
    assert r.stderr.strip() == f"ailc: error: {message}"
    assert not run.exists()


def test_a_plant_of_ones_own_keeps_its_own_meaning_of_xi(tmp_path):
    """``plant.xi`` is checked as the book's ξ only for plant=scalar: a module's node may give
    the key a meaning of its own (here any value but x_sin_x is its x²)."""
    folder = own_folder(tmp_path, "plant", "scalar", "plant_114", SCALAR_PLANT)
    r = _ailc(folder, ["run", "scalar", "user=.", "plant=mine", "plant.xi=cubic", "iterations=2",
                       f"hydra.run.dir={tmp_path / 'run'}"])  # fmt: skip
    assert r.returncode == 0, r.stderr
