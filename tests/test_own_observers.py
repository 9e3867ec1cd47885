"""An observer of one's own and a classical law of one's own: modules under their family's
contract, named by their YAML, run bit for bit as the book's with the same numbers (a file of
its own, so that the parallel suite runs it beside the others)."""

from __future__ import annotations

import json

import h5py
import numpy as np

from tests.test_extending import _ailc, _key, own_folder

# The error observer (5.87) with its gain from a pole λ of H(s) = 1/(s + λ)²: K_o = [2λ, λ²].
POLE_OBSERVER = """
from ailc_cli.components.observer import FORM_5_87

FORM = FORM_5_87


def gains(cfg):
    lam = float(cfg.observer.pole)
    return 2.0 * lam, lam * lam
"""

# The P-type law (1.3) with its gain doubled: b = [2 q].
DOUBLE_P = """
from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg):
    return Coefficients.repeating()._replace(b=[2.0 * float(cfg.q)])
"""


def _traces(path) -> dict[str, np.ndarray]:
    with h5py.File(path) as f:
        return {f"{k}/{name}": d[:] for k, g in f["iterations"].items() for name, d in g.items()}


def _same_runs(folder, tmp_path, experiment: str, book: list[str], mine: list[str]) -> None:
    """The two runs complete and their traces are equal, array for array."""
    common = ["user=.", "iterations=2", "T=2", "dt=2e-3"]
    for run, args in (("book", book), ("mine", mine)):
        out = f"hydra.run.dir={tmp_path / f'run_{run}'}"
        r = _ailc(folder, ["run", experiment, *common, *args, out])
        assert r.returncode == 0, r.stderr
    a, b = (_traces(tmp_path / f"run_{run}" / "traces.h5") for run in ("book", "mine"))
    assert a.keys() == b.keys() and a
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_an_observer_of_ones_own_gives_the_gains_its_controller_runs_with(tmp_path):
    folder = own_folder(tmp_path, "observer", "error", "my_observer", POLE_OBSERVER)
    own = folder / "observer" / "mine.yaml"
    text = own.read_text()
    assert "K_o: [6.0, 9.0]" in text
    own.write_text(text.replace("K_o: [6.0, 9.0]", "pole: 2.5"))
    _same_runs(folder, tmp_path, "chapter5_error", ["observer.K_o=[5.0,6.25]"], ["observer=mine"])
    config = (tmp_path / "run_mine" / "config.yaml").read_text()
    assert "module: my_observer" in config and "pole: 2.5" in config
    r = _ailc(folder, ["run", "chapter5", "user=.", "observer=mine"])
    assert r.returncode == 2 and r.stderr.startswith(
        "ailc: error: observer.module=my_observer: the module offers an observer of the form "
        "(5.87); chapter5's controller needs (5.12)"), r.stderr  # fmt: skip


def test_a_classical_law_of_ones_own_gives_the_coefficients_its_controller_learns_with(tmp_path):
    folder = own_folder(tmp_path, "law", "p_type", "my_law", DOUBLE_P)
    _same_runs(folder, tmp_path, "chapter3", ["law=p_type", "q=0.8"], ["law=mine", "q=0.4"])
    info = json.loads((tmp_path / "run_mine" / "run.json").read_text())["info"]
    assert info["law"] == "mine"
    assert "module: my_law" in (tmp_path / "run_mine" / "config.yaml").read_text()
    assert _key(folder, "my_law")  # importable from the folder as the run imported it
