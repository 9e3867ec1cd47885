"""An actuator of one's own under the controllers that take any (chapters 3 and 4, the
classical laws): the book's dead zone written again as a module runs bit for bit as the
built-in (a file of its own, so that the parallel suite runs it beside tests/test_extending.py)."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from tests.test_extending import _ailc, _key, own_folder

# Dead zone (2.3) written again from the book's equation, of t, with the same arithmetic as
# ailc_cli.components.actuators.dead_zone (whose actuate takes its clock's m(t)): the two routes
# must agree bit for bit.
DEAD_ZONE = """
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.actuator import FORM_BLACK_BOX

FORM = FORM_BLACK_BOX


class DZ(NamedTuple):
    m0: float
    m_amp: float
    m_omega: float
    b_r: float
    b_l: float


def make(node):
    return DZ(float(node.m0), float(node.m_amp), float(node.m_omega), float(node.b_r),
              float(node.b_l))


@njit(cache=True)
def actuate(v, t, z, A):
    m = A.m0 + A.m_amp * math.sin(A.m_omega * t)
    if v >= A.b_r:
        return m * (v - A.b_r)
    if v <= A.b_l:
        return m * (v - A.b_l)
    return 0.0


@njit(cache=True)
def update(z, u, v, A):
    pass


def initial(A):
    return np.zeros(1)
"""


def _traces(path) -> dict[str, np.ndarray]:
    with h5py.File(path) as f:
        return {f"{k}/{name}": d[:] for k, g in f["iterations"].items() for name, d in g.items()}


@pytest.mark.parametrize("args", [["chapter3"], ["chapter2", "law=p_type"]])
def test_the_books_dead_zone_as_a_module_of_ones_own_runs_bit_for_bit(tmp_path, args):
    folder = own_folder(tmp_path, "actuator", "dead_zone", "my_dead_zone", DEAD_ZONE)
    common = ["user=.", "iterations=2", "dt=2e-3"]
    for actuator, run in (("dead_zone", "run_book"), ("mine", "run_mine")):
        r = _ailc(folder, ["run", *args, *common, f"actuator={actuator}",
                           f"hydra.run.dir={tmp_path / run}"])  # fmt: skip
        assert r.returncode == 0, r.stderr
    info = json.loads((tmp_path / "run_mine" / "run.json").read_text())["info"]
    assert info["actuator_module"] == _key(folder, "my_dead_zone")
    book, mine = (
        _traces(tmp_path / "run_book" / "traces.h5"),
        _traces(tmp_path / "run_mine" / "traces.h5"),
    )
    assert book.keys() == mine.keys() and any(k.endswith("/u") for k in book)
    for key in book:
        assert np.array_equal(book[key], mine[key]), key
