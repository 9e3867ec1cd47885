"""Components of one's own (examples/pendulum): a plant, a weight law and an actuator, each one
module and one YAML, joined with user=DIR."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from tests.conftest import run_ailc

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "pendulum"


def _example(tmp_path: Path) -> Path:
    folder = tmp_path / "pendulum"
    shutil.copytree(EXAMPLE, folder, ignore=shutil.ignore_patterns("__pycache__"))
    return folder


def _ailc(folder: Path, args: list[str]) -> subprocess.CompletedProcess:
    return run_ailc(args, folder, timeout=600)


def _metric(run: Path, name: str) -> list[float]:
    with open(run / "summary.csv") as f:
        return [float(row[name]) for row in csv.DictReader(f)]


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def _key(folder: Path, module: str) -> str:
    """The key of ``module`` of ``folder`` (:func:`ailc_cli.components.extension.source_key`) as a
    fresh
    process imports it: what a run's record must name."""
    code = (
        "import importlib, sys; sys.path.insert(0, sys.argv[1]); "
        "from ailc_cli.components.extension import source_key; "
        "print(source_key(importlib.import_module(sys.argv[2])))"
    )
    return subprocess.run([sys.executable, "-c", code, str(folder), module], check=True,
                          capture_output=True, text=True).stdout.strip()  # fmt: skip


def own_folder(tmp_path: Path, group: str, book: str, module: str, source: str) -> Path:
    """A folder of one's own holding ``module``.py (``source``) and the option ``mine`` of
    ``group``: the book's ``book`` YAML of that group, naming the module."""
    folder = tmp_path / "mine"
    (folder / group).mkdir(parents=True)
    (folder / f"{module}.py").write_text(source)
    text = (ROOT / "conf" / group / f"{book}.yaml").read_text()
    named = re.sub(r"^( *)module: .*$", rf"\1module: {module}", text, flags=re.MULTILINE)
    if named == text:  # a YAML that names no module yet
        named = text.replace(f"name: {book}", f"name: mine\nmodule: {module}")
    named = named.replace(f"name: {book}\n", "name: mine\n")  # a law's node names its option
    (folder / group / "mine.yaml").write_text(named)
    return folder


def test_the_readmes_runs_learn_from_inside_the_folder(tmp_path):
    folder = _example(tmp_path)
    lines = [ln for ln in (folder / "README.md").read_text().splitlines()
             if ln.startswith("ailc run ")]  # fmt: skip
    assert len(lines) >= 2 and all("plant=pendulum" in ln for ln in lines)
    for i, line in enumerate(lines):
        run = tmp_path / f"run{i}"
        r = _ailc(folder, [*shlex.split(line)[1:], f"hydra.run.dir={run}"])
        assert r.returncode == 0, (line, r.stderr)
        e1 = _metric(run, "int_e1_sq")
        assert e1[-1] <= e1[0] / 5, (line, e1)  # ∫e1² falls at least 5× over the run
        recorded = (run / "config.yaml").read_text()
        assert "module: pendulum" in recorded and "g_over_l: 2.0" in recorded
        info = json.loads((run / "run.json").read_text())["info"]
        assert info["plant_module"] == _key(folder, "pendulum")
        if "law=saturated_difference" in line:  # the law of one's own: its source recorded
            assert info["law_module"] == _key(folder, "saturated_law")
            assert "w_max: 0.1" in recorded
        if "actuator=deadband_hold" in line:  # the actuator of one's own, its memory rolled
            assert info["actuator_module"] == _key(folder, "deadband_hold")
            _assert_deadband_hold(run / "traces.h5", delta=0.05)
    assert any("law=saturated_difference" in ln for ln in lines)
    assert any("actuator=deadband_hold" in ln for ln in lines)


def _assert_deadband_hold(traces: Path, delta: float) -> None:
    """Every saved iteration's u is the hold law of deadband_hold.py applied to its v: u(0) =
    u0 = 0, then u_n = u_{n−1} where |v_n − u_{n−1}| < δ and u_n = v_n elsewhere; both cases
    occur."""
    with h5py.File(traces) as f:
        for group in f["iterations"].values():
            u, v = group["u"][:], group["v"][:]
            held = np.abs(v[1:] - u[:-1]) < delta
            assert u[0] == 0.0 and 0 < held.sum() < held.size
            assert np.array_equal(u[1:][held], u[:-1][held])
            assert np.array_equal(u[1:][~held], v[1:][~held])


def test_editing_the_module_compiles_the_loop_again(tmp_path):
    folder = _example(tmp_path)
    args = ["run", "chapter3", "user=.", "plant=pendulum", "iterations=1", "dt=2e-3"]
    assert _ailc(folder, [*args, f"hydra.run.dir={tmp_path / 'a'}"]).returncode == 0
    source = folder / "pendulum.py"
    text = source.read_text()
    assert "gravity = -P.g_over_l * math.sin(x1)" in text
    source.write_text(text.replace("gravity = -P.g_over_l * math.sin(x1)",
                                   "gravity = -3.0 * P.g_over_l * math.sin(x1)"))  # fmt: skip
    assert _ailc(folder, [*args, f"hydra.run.dir={tmp_path / 'b'}"]).returncode == 0
    assert _metric(tmp_path / "a", "int_s2") != _metric(tmp_path / "b", "int_s2")
    source.write_text(text)  # back: the first result again (the cache keeps both)
    assert _ailc(folder, [*args, f"hydra.run.dir={tmp_path / 'c'}"]).returncode == 0
    assert _metric(tmp_path / "a", "int_s2") == _metric(tmp_path / "c", "int_s2")


def test_a_module_edited_after_its_import_keeps_the_key_of_its_code(tmp_path, monkeypatch):
    """A long process (a sweep, a study) names the loop it compiles from a module by the source
    it imported, not by the file as edited since: a later process, importing the edited file,
    gets another key and compiles again, instead of loading the older code under the new key."""
    from ailc_cli.components.extension import load, source_key

    source = tmp_path / "edited_plant.py"
    source.write_text("GAIN = 1.0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    module = load("edited_plant")
    before = _digest(source)
    key = source_key(module)
    source.write_text("GAIN = 3.0\n")
    assert _digest(source) != before and module.GAIN == 1.0  # the process runs the old code
    assert source_key(module) == key  # and names it by the old source


OPTIONAL = "\n\n# Optional: the delay"  # an anchor in pendulum.py, near its end


@pytest.mark.parametrize(("args", "edit", "told"), [
    (["chapter3", "user=.", "plant=pendulum"],
     ("FORM = FORM_3_59", "from ailc_cli.components.plant import FORM_5_81 as FORM"),
     "plant.module=pendulum: the module offers a plant of the form (5.81); chapter3's "
     "controller needs (3.59)"),
    (["chapter3", "user=.", "plant=pendulum"], ("def accel(", "def acceleration("),
     "plant.module=pendulum: module 'pendulum' lacks accel"),
    (["chapter2", "user=.", "plant=pendulum"], ("FORM = FORM_3_59", 'FORM = "(3.59)"'),
     "plant.module=pendulum: module 'pendulum' has FORM = '(3.59)': a plant module's FORM must "
     "be one of the forms ailc_cli.components.plant"),
    (["chapter2", "user=.", "plant=pendulum"], ("def accel(t,", "def accel(t, extra,"),
     "plant.module=pendulum: module 'pendulum': accel takes 9 arguments, form (3.59) passes 8 "
     "(see ailc_cli.components.plant), in "),
    (["chapter3", "plant=pendulum"], None, "plant: no option 'pendulum' for chapter3"),
    (["chapter3", "user=.", "law=saturated_difference"],
     ("FORM = FORM_3_26", "from ailc_cli.components.plant import FORM_3_59 as FORM"),
     "law.module=saturated_law: module 'saturated_law' has the plant form (3.59): a law "
     "module's FORM must be one of the forms ailc_cli.components.law declares"),
    (["chapter5", "user=.", "law=saturated_difference"], None,
     "law.module=saturated_law: the module offers a law of the form (3.26); chapter5's "
     "controller needs (3.28)"),
    (["scalar", "user=.", "law=saturated_difference"], None,
     "law.module=saturated_law: the module offers a law of the form (3.26); scalar's controller "
     "needs (1.8)"),
    (["chapter6", "user=.", "law=saturated_difference"], None,
     "law.module=saturated_law: the module offers a law of the form (3.26); chapter6's "
     "controller needs (3.28)"),
    (["chapter2", "user=.", "law=saturated_difference"], None,
     "q: chapter2's controller reads it, and no YAML of this run sets it"),
    (["chapter3", "user=.", "law=saturated_difference"],
     ("    return Saturated(", "    raise RuntimeError('boom')\n    return Saturated("),
     "law.module=saturated_law: make(node) failed (RuntimeError: boom), in "),
    (["chapter3", "user=.", "law=saturated_difference", "law.mixed_module=saturated_law"], None,
     "law.mixed_module=saturated_law: the module offers a law of the form (3.26); chapter3's "
     "mixed laws need (3.28)"),
    (["chapter2", "law=aillc_ch3"], None, "law=aillc_ch3: chapter2's controller needs its "
     "learning law (2.24)"),
    (["chapter5", "user=.", "plant=pendulum"], None,
     "plant.module=pendulum: the module offers a plant of the form (3.59); chapter5's "
     "controller needs (5.81)"),
    (["chapter6", "user=.", "plant=pendulum"], None,
     "plant.module=pendulum: the module offers a plant of the form (3.59); chapter6's "
     "controller needs (6.1)"),
    (["chapter3", "user=no_such_folder", "plant=pendulum"], None,
     "user: expected a folder of one's own components, got 'no_such_folder'"),
    (["chapter3", "user=.", "actuator=deadband_hold"],
     ("FORM = FORM_BLACK_BOX", "from ailc_cli.components.law import FORM_3_26 as FORM"),
     "actuator.module=deadband_hold: module 'deadband_hold' has the law form (3.26): an "
     "actuator module's FORM must be one of the forms ailc_cli.components.actuator declares"),
    (["chapter4", "user=.", "actuator=deadband_hold"], ("def update(", "def roll("),
     "actuator.module=deadband_hold: module 'deadband_hold' lacks update"),
    (["chapter2", "user=.", "actuator=deadband_hold"], None,
     "actuator.module=deadband_hold: the module offers an actuator of the form u = A(v, t, z); "
     "chapter2's controller needs (2.3)"),
    (["chapter5", "user=.", "actuator=deadband_hold"], None,
     "actuator.module=deadband_hold: the module offers an actuator of the form u = A(v, t, z); "
     "chapter5's controller needs (5.3)"),
    (["chapter3", "user=.", "actuator=deadband_hold"],
     ("return np.array([A.u0])", "return np.array([], dtype=np.float64)"),
     "actuator.module=deadband_hold: initial() must return the memory z as a 1-D float64 array "
     "of at least one entry, got float64 of shape (0,)"),
    (["chapter3", "user=.", "plant=pendulum"], ("return gravity", "return nosuchname + gravity"),
     "plant.module=pendulum: numba cannot compile the closed loop with it (TypingError: "
     "NameError: name 'nosuchname' is not defined)"),
    (["chapter3", "user=.", "law=saturated_difference"], ("return out", "return out + nosuch"),
     "law.module=saturated_law: numba cannot compile the closed loop with it (TypingError: "
     "NameError: name 'nosuch' is not defined)"),
    (["chapter4", "user=.", "actuator=deadband_hold"], ("return v\n", "return v + nosuch\n"),
     "actuator.module=deadband_hold: numba cannot compile the closed loop with it (TypingError: "
     "NameError: name 'nosuch' is not defined)"),
    (["chapter3", "user=.", "actuator=deadband_hold"], ("return np.array([A.u0])", "return 0.0"),
     "actuator.module=deadband_hold: initial() must return the memory z as a 1-D float64 array "
     "of at least one entry, got float"),
    (["chapter4", "user=.", "actuator=deadband_hold",
      "actuator.module=ailc_cli.components.actuators.saturation"], None,
     "actuator.module=ailc_cli.components.actuators.saturation: the module offers an actuator "
     "of the form (5.3); chapter4's controller needs u = A(v, t, z)"),
    (["chapter3", "user=.", "plant=pendulum", "plant.name=chapter3"], None,
     "plant.name: unknown key for chapter3"),
    (["chapter3", "user=.", "plant=pendulum", "plant.tau.c=0.1"], None,
     "plant.tau.c: a delay must be ≥ 0 for all t, but τ(t) = c + amp sin(ωt) reaches -0.2"),
    # what a module's own declarations and hooks raise is refused naming it (the red team's)
    (["chapter3", "user=.", "plant=pendulum"], ("(c, a, 0.0, w))]", "(c, a, 0.0, w))]\nDELAYS = 5"),
     "plant.module=pendulum: its DELAYS failed (TypeError: 'int' object is not iterable), in "),
    (["chapter3", "user=.", "plant=pendulum"], ('"plant.tau.omega"]', '"plant.tau.nope"]'),
     "plant.module=pendulum: its DELAYS failed (ValueError: DELAYS names plant.tau.nope, which "
     "the plant's YAML does not set), in "),
    (["chapter3", "user=.", "plant=pendulum"], (OPTIONAL, "\nRULES = {'g_over_l': 3}" + OPTIONAL),
     "plant.module=pendulum: its RULES failed (ValueError: RULES must map each of its keys to a "
     "rule"),
    (["chapter3", "user=.", "plant=pendulum"],
     (OPTIONAL, "\ndef check(cfg, defaults):\n    raise ValueError('no')\n" + OPTIONAL),
     "plant.module=pendulum: check(cfg, defaults) failed (ValueError: no), in "),
    (["chapter3", "user=.", "plant=pendulum"],
     ('    """The parameters', '    raise RuntimeError("boom")\n    """The parameters'),
     "plant.module=pendulum: make(node, g_sign) failed (RuntimeError: boom), in "),
    (["chapter3", "user=.", "plant=pendulum"],
     ('    """The parameters', '    import sys\n    sys.exit(5)\n    """The parameters'),
     "plant.module=pendulum: make(node, g_sign) failed (it calls sys.exit(5)), in "),
    (["chapter3", "user=.", "plant=pendulum"],
     ("FORM = FORM_3_59", "from ailc_cli.components.law import FORM_3_26 as FORM"),
     "plant.module=pendulum: module 'pendulum' has the law form (3.26): a plant module's FORM "
     "must be one of the forms ailc_cli.components.plant"),
    (["chapter3", "user=.", "actuator=deadband_hold"],
     ("    return DeadbandHold(", "    raise RuntimeError('boom')\n    return DeadbandHold("),
     "actuator.module=deadband_hold: make(node) or initial(A) failed (RuntimeError: boom), in "),
    (["chapter4", "actuator=backlash", "actuator.c=0.1"], None,
     "actuator.c: expected c > B1 for backlash-like hysteresis (§4.2.2), got c = 0.1, B1 = 0.345"),
])  # fmt: skip
def test_a_component_the_controller_cannot_take_is_refused_before_anything_runs(
    tmp_path, args, edit, told
):
    folder = _example(tmp_path)
    if edit:
        chosen = " ".join(args)
        module = "saturated_law" if "law=" in chosen else "deadband_hold" if "actuator=" in chosen \
            else "pendulum"  # fmt: skip
        source = folder / f"{module}.py"
        assert edit[0] in source.read_text()
        source.write_text(source.read_text().replace(*edit))
    r = _ailc(folder, ["run", *args, f"hydra.run.dir={tmp_path / 'run'}"])
    assert r.returncode == 2 and r.stderr.startswith(f"ailc: error: {told}"), r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "run").exists()


def test_a_classical_law_closes_its_loop_around_the_plant_of_ones_own(tmp_path):
    """The classical laws of chapter 1 take any plant of the form (3.59), the module too."""
    folder = _example(tmp_path)
    run = tmp_path / "run"
    args = ["run", "chapter3", "user=.", "plant=pendulum", "law=p_type_closed", "q=2",
            "x0=[0.0,1.0]", "iterations=3", "dt=2e-3", f"hydra.run.dir={run}"]  # fmt: skip
    r = _ailc(folder, args)
    assert r.returncode == 0, r.stderr
    info = json.loads((run / "run.json").read_text())["info"]
    assert info["plant_module"] == _key(folder, "pendulum")
    recorded = (run / "config.yaml").read_text()
    assert info["law"] == "p_type_closed" and "module: pendulum" in recorded
    e1 = _metric(run, "int_e1_sq")
    assert len(e1) == 3 and all(0 < v < 10 for v in e1), e1


def test_nothing_in_the_package_or_its_configs_names_the_example():
    named = [
        p
        for d in ("ailc_cli", "conf")
        for p in (ROOT / d).rglob("*")
        if p.is_file()
        and p.suffix in (".py", ".yaml")
        and ("pendulum" in p.read_text() or "saturated_law" in p.read_text())
    ]
    assert named == []


def test_tune_and_the_api_take_the_folder_as_ailc_run_does(tmp_path, monkeypatch):
    """``ailc tune ... user=DIR`` searches a gain of chapter 3's controller on the plant of one's
    own; its best.yaml, given to ``ailc run``, reproduces the best trial's objective; and
    ``experiment.compose`` takes ``user=DIR`` too (the Python API)."""
    import yaml

    from ailc_cli.running.experiment import compose

    folder = _example(tmp_path)
    study = tmp_path / "study"
    args = ["tune", "chapter3", f"user={folder}", "plant=pendulum", "iterations=3",
            "q1=interval(1,4)", "objective=int_e1_sq", "trials=2", f"out={study}"]  # fmt: skip
    r = _ailc(tmp_path, args)
    assert r.returncode == 0, r.stderr
    best = yaml.safe_load((study / "best.yaml").read_text())
    assert f"user={folder}" in best["overrides"] and "plant=pendulum" in best["overrides"]
    run = tmp_path / "best"
    r = _ailc(tmp_path, ["run", "chapter3", *best["overrides"], f"hydra.run.dir={run}"])
    assert r.returncode == 0, r.stderr
    assert _metric(run, "int_e1_sq")[-1] == best["value"]
    monkeypatch.setattr(sys, "path", list(sys.path))  # compose puts the folder on both
    monkeypatch.setenv("PYTHONPATH", os.environ.get("PYTHONPATH", ""))
    cfg = compose("chapter3", [f"user={folder}", "plant=pendulum"])
    assert cfg.plant.module == "pendulum" and cfg.plant.g_over_l == 2.0


def test_compare_runs_the_law_of_ones_own_beside_the_books(tmp_path):
    """``ailc compare ... user=DIR`` takes the folder as ``ailc run`` does: the law of one's own
    and the book's law on the plant of one's own, in one table whose rows equal those of the
    same runs made alone."""
    folder = _example(tmp_path)
    common = ["user=.", "plant=pendulum", "x0=[0.0,1.0]", "epsilon_1=0.02", "epsilon_2=0.02",
              "iterations=3", "dt=2e-3"]  # fmt: skip
    out = tmp_path / "compare"
    r = _ailc(folder, ["compare", "chapter3", "laws=[book,saturated_difference]", *common,
                       f"out={out}"])  # fmt: skip
    assert r.returncode == 0, r.stderr
    with open(out / "compare.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["law"] for r in rows] == ["book"] * 3 + ["saturated_difference"] * 3
    for law, extra in (("book", []), ("saturated_difference", ["law=saturated_difference"])):
        run = tmp_path / law
        r = _ailc(folder, ["run", "chapter3", *common, *extra, f"hydra.run.dir={run}"])
        assert r.returncode == 0, r.stderr
        alone = _metric(run, "int_e1_sq")
        assert [float(r["int_e1_sq"]) for r in rows if r["law"] == law] == alone, law


def test_the_help_honours_user(tmp_path):
    """``ailc run chapter3 user=. plant=pendulum --help`` shows the module's option among the
    package's (it said "plant: no option 'pendulum'"), and the other groups' options as
    without it."""
    folder = _example(tmp_path)
    r = _ailc(folder, ["run", "chapter3", "user=.", "plant=pendulum", "--help"])
    assert r.returncode == 0, r.stderr
    plant = _group(r.stdout, "plant")
    assert plant.startswith("plant = pendulum")
    assert "pendulum (user=DIR)" in plant and "chapter3" in plant
    plain = _ailc(folder, ["run", "chapter3", "--help"]).stdout
    for group in ("law", "observer", "actuator"):
        assert _group(r.stdout, group) == _group(plain, group)


def _group(help_text: str, group: str) -> str:
    """The line of ``group`` in a help text, with the lines it is folded onto (at the width of
    a pipe, 80 columns) joined to it."""
    lines = help_text.splitlines()
    i = next(i for i, ln in enumerate(lines) if ln.strip().startswith(f"{group} ="))
    j = i + 1
    while j < len(lines) and lines[j].startswith(" " * 8):  # a group's line starts with two
        j += 1
    return " ".join(ln.strip() for ln in lines[i:j])


@pytest.mark.parametrize(("edit", "told"), [
    (("@njit(cache=True)\ndef taus", "def taus"),
     "pendulum.py: taus must be compiled: decorate it with @njit"),  # numba: untyped global
    (("    return tau, tau\n", "    return tau\n"),
     "pendulum.py: taus(t, P) must return the two delays (tau1, tau2), got "),  # unpack float64
    (("float(node.damping)", "float(node.c)"),
     "pendulum.py: make() reads plant.c, which the component's YAML does not set"),
])  # fmt: skip
def test_an_extension_error_names_the_file_the_function_and_the_contract(tmp_path, edit, told):
    """What numba or OmegaConf say about a module of one's own ("Untyped global name 'taus'",
    "failed to unpack float64", "Key 'c' is not in struct") names neither the file nor what
    the contract wants: ailc's check does, before anything runs."""
    folder = _example(tmp_path)
    source = folder / "pendulum.py"
    assert edit[0] in source.read_text()
    source.write_text(source.read_text().replace(*edit, 1))
    r = _ailc(folder, ["run", "chapter3", "user=.", "plant=pendulum", "iterations=1"])
    assert r.returncode == 2 and told in r.stderr and str(source) in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_an_option_outside_its_group_folder_is_pointed_at(tmp_path):
    """``DIR/vdp.yaml`` is no option of any group: the refusal says where ailc looked and where
    the file belongs (it said only "no option 'vdp'")."""
    folder = _example(tmp_path)
    (folder / "vdp.yaml").write_text((folder / "plant" / "pendulum.yaml").read_text())
    r = _ailc(folder, ["run", "chapter3", "user=.", "plant=vdp", "iterations=1"])
    assert r.returncode == 2 and "plant: no option 'vdp'" in r.stderr
    assert f"{folder / 'vdp.yaml'} is not in a group folder: move it to {folder / 'plant'}/" \
        in r.stderr  # fmt: skip


def test_a_controller_of_ones_own_learns_as_its_readme_says(tmp_path):
    """examples/pd_feedforward: a controller from outside the book, one module under the
    contract of a scheme module with an experiment YAML of its own (not in conf/) and its law's
    YAML, joined with user=DIR; each of its README's runs completes, learns (∫e1² of the last
    iteration at most a fifth of the first's, x0 fixed) and records the controller; the same
    law inside chapter 2's experiment gives the first run's numbers."""
    folder = tmp_path / "pd"
    shutil.copytree(ROOT / "examples" / "pd_feedforward", folder,
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    assert not (ROOT / "conf" / "pd_feedforward.yaml").exists()
    lines = [ln for ln in (folder / "README.md").read_text().splitlines()
             if ln.startswith("ailc run ")]  # fmt: skip
    assert len(lines) == 3 and all(ln.startswith("ailc run pd_feedforward user=.") for ln in lines)
    for i, line in enumerate(lines):
        run = tmp_path / f"run{i}"
        r = _ailc(folder, [*shlex.split(line)[1:], f"hydra.run.dir={run}"])
        assert r.returncode == 0, (line, r.stderr)
        e1 = _metric(run, "int_e1_sq")
        assert len(e1) == 10 and e1[-1] <= e1[0] / 5, (line, e1)
        recorded = (run / "config.yaml").read_text()
        assert "scheme: pd_feedforward" in recorded and "q_ff:" in recorded
    inside = tmp_path / "inside"
    r = _ailc(folder, ["run", "chapter2", "user=.", "law=pd_feedforward", "x0=[0.0,1.0]",
                       f"hydra.run.dir={inside}"])  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert _metric(inside, "int_e1_sq") == _metric(tmp_path / "run0", "int_e1_sq")


def test_an_experiment_of_ones_own_is_named_checked_and_swept(tmp_path):
    """``ailc run NAME user=DIR`` finds DIR/NAME.yaml: without user=DIR it is unknown (the
    refusal says where to put it), a key it lacks is refused by name, one with a package
    experiment's name is refused, and a sweep of it writes one row per job."""
    folder = tmp_path / "pd"
    shutil.copytree(ROOT / "examples" / "pd_feedforward", folder,
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    r = _ailc(folder, ["run", "pd_feedforward"])
    assert r.returncode == 2 and "unknown experiment 'pd_feedforward'" in r.stderr
    assert "one of one's own: its folder with user=DIR" in r.stderr
    sweep = tmp_path / "sweep"
    r = _ailc(folder, ["run", "-m", "pd_feedforward", "user=.", "q_ff=1,5", "iterations=2",
                       f"hydra.sweep.dir={sweep}"])  # fmt: skip
    assert r.returncode == 0, r.stderr
    with open(sweep / "sweep_summary.csv") as f:
        assert [row["q_ff"] for row in csv.DictReader(f)] == ["1", "5"]
    yaml_file = folder / "pd_feedforward.yaml"
    text = yaml_file.read_text()
    yaml_file.write_text(text.replace("experiment: {", "# experiment: {"))
    r = _ailc(folder, ["run", "pd_feedforward", "user=.", f"hydra.run.dir={tmp_path / 'x'}"])
    assert r.returncode == 2 and r.stderr.startswith(
        "ailc: error: experiment.number: every experiment's YAML sets it"
    ), r.stderr
    yaml_file.write_text(text)
    (folder / "chapter2.yaml").write_text(text)
    r = _ailc(folder, ["run", "pd_feedforward", "user=.", f"hydra.run.dir={tmp_path / 'y'}"])
    assert r.returncode == 2 and "has the name of the package's experiment chapter2" in r.stderr
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_a_controller_of_ones_own_without_the_contract_is_refused(tmp_path):
    """A controller module that lacks a name of the contract is refused before anything runs,
    naming the key, the module, what it lacks and where the contract is written."""
    folder = tmp_path / "pd"
    shutil.copytree(ROOT / "examples" / "pd_feedforward", folder,
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    source = folder / "pd_feedforward.py"
    source.write_text(source.read_text().replace("RULES = {", "_RULES = {"))
    r = _ailc(folder, ["run", "chapter2", "user=.", "law=pd_feedforward"])
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert (
        "scheme=pd_feedforward: module 'pd_feedforward' lacks RULES (see "
        "ailc_cli/schemes/__init__.py)"
    ) in r.stderr, r.stderr
    assert not (folder / "outputs").exists()
