"""A learning law of one's own under every controller whose law is a parameter update along
the iterations (chapters 2, 4, §5.3, §5.4 and 6; chapter 3's is tests/test_extending.py), and a
time-domain baseline's σ-modification of one's own (chapters 2 and 3): the book's law written
again as a module runs bit for bit as the book's, and a law that differs is the one that runs
(a file of its own, so that the parallel suite runs it beside the others)."""

from __future__ import annotations

import csv
import json
import re

import h5py
import numpy as np
import pytest

from tests.conftest import run_ailc
from tests.test_extending import _ailc, _key, own_folder

# The difference law (2.24)/(3.26)/(4.31)/(5.99) written again, with the arithmetic of
# ailc_cli.components.law.difference_weights; ``clip`` bounds every weight (0: no bound).
DIFFERENCE = """
from typing import NamedTuple

from numba import njit

from ailc_cli.components.law import FORM_3_26
from ailc_cli.engine.loop import at_time

FORM = FORM_3_26


class Clip(NamedTuple):
    w_max: float


def make(node):
    return Clip(float(node.w_max))


@njit(cache=True)
def weights(prev_S, dt, t, col, q, drive, phi, sig, L):
    out = 0.0
    for j in range(phi.shape[0]):
        w = at_time(prev_S, dt, t, col + j) + q * drive * phi[j]
        if L.w_max > 0.0:
            w = min(max(w, -L.w_max), L.w_max)
        sig[col + j] = w
        out += w * phi[j]
    return out
"""

# The mixed law (5.36)-(5.37) written again; ``scale`` multiplies the rate (1: the book's).
MIXED = """
from typing import NamedTuple

from numba import njit

from ailc_cli.components.law import FORM_3_28

FORM = FORM_3_28


class Scale(NamedTuple):
    scale: float


def make(node):
    return Scale(float(node.scale))


@njit(cache=True)
def rate(w, prev, gamma, drive, L):
    return L.scale * ((-gamma * w + gamma * prev + drive) / (1.0 - gamma))
"""

# The σ-modification of the baselines (§2.5.2, §3.5.2, ...) written again; ``scale`` multiplies
# the rate (1: the book's).
SIGMA = """
from typing import NamedTuple

from numba import njit

from ailc_cli.components.law import FORM_SIGMA

FORM = FORM_SIGMA


class Scale(NamedTuple):
    scale: float


def make(node):
    return Scale(float(node.scale))


@njit(cache=True)
def rate(w, Gamma, drive, sigma, sign, L):
    return L.scale * (sign * Gamma * (drive - sign * sigma * w))
"""

# (experiment, its book law, the module's source, the names of the learned columns, the
# override that changes the law, and what it must give: weights bounded by 0.05, or none learned)
CASES = [
    ("chapter2", "aillc_ch2", DIFFERENCE, r"beta_hat\d", "law.w_max=0.05", "bounded"),
    ("chapter4", "aillc_ch4", DIFFERENCE, r"W_\d+", "law.w_max=0.05", "bounded"),
    ("chapter5_error", "aillc_ch5_error", DIFFERENCE, r"Wh_\d+", "law.w_max=0.05", "bounded"),
    ("chapter5", "aillc_ch5", MIXED, r"W2?_\d+", "law.scale=0.0", "zero"),
    ("chapter6", "aillc_ch6", MIXED, r"(Wf|WXi)_\d+_\d+", "law.scale=0.0", "zero"),
    ("chapter2", "adaptive_ch2", SIGMA, r"beta_hat\d", "law.scale=0.0", "zero"),
    ("chapter3", "adaptive_ch3", SIGMA, r"W_(xi|psi)_\d+", "law.scale=0.0", "zero"),
]


def _traces(path) -> dict[str, np.ndarray]:
    with h5py.File(path) as f:
        return {f"{k}/{name}": d[:] for k, g in f["iterations"].items() for name, d in g.items()}


def _columns(path, pattern: str) -> np.ndarray:
    """Every saved state or signal whose whole name matches ``pattern``, of every iteration."""
    with h5py.File(path) as f:
        return np.concatenate([d[:] for g in f["iterations"].values()
                               for n, d in g.items() if re.fullmatch(pattern, n)])  # fmt: skip


@pytest.mark.parametrize(("experiment", "book", "source", "learned", "change", "expect"), CASES,
                         ids=[f"{c[0]}-{c[1]}" for c in CASES])  # fmt: skip
def test_the_books_law_as_a_module_of_ones_own_runs_bit_for_bit(
    tmp_path, experiment, book, source, learned, change, expect
):
    folder = own_folder(tmp_path, "law", book, "my_law", source)
    own = folder / "law" / "mine.yaml"  # the module's own key, in the law's node: the book's law
    key = "w_max: 0.0" if "w_max" in change else "scale: 1.0"
    own.write_text(own.read_text().replace("  module: my_law", f"  module: my_law\n  {key}"))
    common = ["user=.", "iterations=2", "T=2", "dt=2e-3"]
    runs = {"book": [f"law={book}"], "mine": ["law=mine"], "changed": ["law=mine", change]}
    for run, args in runs.items():
        out = f"hydra.run.dir={tmp_path / f'run_{run}'}"
        r = _ailc(folder, ["run", experiment, *common, *args, out])
        assert r.returncode == 0, r.stderr
    info = json.loads((tmp_path / "run_mine" / "run.json").read_text())["info"]
    assert info["law_module"] == _key(folder, "my_law")
    book_tr, mine_tr = (_traces(tmp_path / f"run_{run}" / "traces.h5") for run in ("book", "mine"))
    assert book_tr.keys() == mine_tr.keys()
    for key in book_tr:
        assert np.array_equal(book_tr[key], mine_tr[key]), key
    learned_book = _columns(tmp_path / "run_book" / "traces.h5", learned)
    learned_changed = _columns(tmp_path / "run_changed" / "traces.h5", learned)
    if expect == "bounded":  # the bound binds: the book's law learns weights beyond it
        assert np.abs(learned_book).max() > 0.05 >= np.abs(learned_changed).max()
    else:
        assert np.abs(learned_book).max() > 0.0 == np.abs(learned_changed).max()


def test_a_mixed_law_of_ones_own_beside_the_difference_law(tmp_path):
    """Chapter 3's β̂ (3.28) learns by the module ``law.mixed_module`` names: the book's mixed
    law written again runs bit for bit, scaled by 0 it leaves β̂ at 0; a law's YAML that names
    none is refused by the key (by ``ailc compare`` too), and so is a module that raises."""
    folder = own_folder(tmp_path, "law", "aillc_ch3", "my_law", MIXED)
    own = folder / "law" / "mine.yaml"
    text = own.read_text().replace("  module: my_law", "  module: ailc_cli.components.laws."
                                   "difference\n  scale: 1.0")  # fmt: skip
    own.write_text(text.replace("  mixed_module: ailc_cli.components.laws.mixed",
                                "  mixed_module: my_law"))  # fmt: skip
    common = ["user=.", "iterations=2", "T=2", "dt=2e-3"]
    runs = {"book": ["law=aillc_ch3"], "mine": ["law=mine"], "changed": ["law=mine", "law.scale=0"]}
    for run, args in runs.items():
        out = f"hydra.run.dir={tmp_path / f'run_{run}'}"
        r = _ailc(folder, ["run", "chapter3", *common, *args, out])
        assert r.returncode == 0, r.stderr
    info = json.loads((tmp_path / "run_mine" / "run.json").read_text())["info"]
    assert info["mixed_law_module"] == _key(folder, "my_law")
    book_tr, mine_tr = (_traces(tmp_path / f"run_{run}" / "traces.h5") for run in ("book", "mine"))
    assert book_tr.keys() == mine_tr.keys()
    for key in book_tr:
        assert np.array_equal(book_tr[key], mine_tr[key]), key
    beta_book = _columns(tmp_path / "run_book" / "traces.h5", "beta_hat")
    beta_changed = _columns(tmp_path / "run_changed" / "traces.h5", "beta_hat")
    assert np.abs(beta_book).max() > 0.0 == np.abs(beta_changed).max()
    # a law's YAML of one's own that names no mixed module is refused, naming the key
    lacking = "".join(ln for ln in text.splitlines(keepends=True) if "mixed_module" not in ln)
    (folder / "law" / "lacking.yaml").write_text(lacking.replace("name: mine", "name: lacking"))
    r = _ailc(folder, ["run", "chapter3", *common, "law=lacking"])
    assert r.returncode == 2 and r.stderr.strip().splitlines()[-1] == (
        "ailc: error: law.mixed_module: chapter3's controller reads it, and no YAML of this run "
        "sets it (a law of one's own names its controller's law modules: docs/extending.md)"
    ), r.stderr
    # so does ailc compare, before it simulates the book's law
    out = tmp_path / "compare"
    r = _ailc(folder, ["compare", "chapter3", "laws=[book,lacking]", *common, f"out={out}"])
    assert r.returncode == 2 and "law.mixed_module: chapter3's controller reads it" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not out.exists(), r.stderr
    # a mixed module whose code raises in the first step is refused before the run, by its key
    (folder / "bad_mixed.py").write_text(
        MIXED.replace(
            "    return L.scale",
            "    if gamma > 0.0:\n        raise ValueError('no')\n    return L.scale",
        )
    )
    run = tmp_path / "run_bad"
    r = _ailc(folder, ["run", "chapter3", *common, "law=mine", "law.mixed_module=bad_mixed",
                       f"hydra.run.dir={run}"])  # fmt: skip
    assert r.returncode == 2 and not run.exists(), r.stderr
    assert (
        r.stderr.strip()
        .splitlines()[-1]
        .startswith("ailc: error: law.mixed_module=bad_mixed: its code raises in the first step")
    ), r.stderr


# DIFFERENCE with its bound in a compiled helper of another file of the folder
HELPER = """from numba import njit


@njit(cache=True)
def clip(w, w_max):
    return min(max(w, -w_max), w_max)
"""
HELPED = DIFFERENCE.replace(
    "from numba import njit\n", "from myhelp import clip\nfrom numba import njit\n"
).replace("w = min(max(w, -L.w_max), L.w_max)", "w = clip(w, L.w_max)")


def test_an_edit_to_a_compiled_helper_in_another_file_of_ones_own_is_not_run_stale(tmp_path):
    """numba keys a cached function by its own file alone: a law of one's own whose compiled
    helper lives in another file of its folder loaded the helper's old code from the cache
    after an edit to the helper (a red-team finding). The functions of one's own are cached
    in a folder keyed by every file of their folder: after the edit a run gives what a run on
    an empty cache gives."""
    assert HELPED.count("clip(") == 1 and "from myhelp import clip" in HELPED
    folder = own_folder(tmp_path, "law", "aillc_ch3", "my_law", HELPED)
    (folder / "myhelp.py").write_text(HELPER)
    own = folder / "law" / "mine.yaml"
    own.write_text(own.read_text().replace("  module: my_law", "  module: my_law\n  w_max: 0.05"))

    def rows(name: str, cache) -> list[dict]:
        r = run_ailc(["run", "chapter3", "user=.", "law=mine", "T=3", "iterations=2",
                      f"hydra.run.dir={tmp_path / name}"], folder,
                     env={"NUMBA_CACHE_DIR": str(cache)}, timeout=600)  # fmt: skip
        assert r.returncode == 0, r.stderr
        with open(tmp_path / name / "summary.csv") as f:
            return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(f)]

    before = rows("before", tmp_path / "cache")
    (folder / "myhelp.py").write_text(
        HELPER.replace("w_max), w_max)", "0.5 * w_max), 0.5 * w_max)")
    )
    after = rows("after", tmp_path / "cache")
    assert after == rows("fresh", tmp_path / "empty_cache")
    assert after != before  # the helper's bound binds
