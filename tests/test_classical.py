"""Chapter 1 (issue 7): classical ILC laws on the book's plants, the scalar plant (1.14), and
``ailc compare``. Every number checked here could fail."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ailc_cli.running.experiment import simulate
from ailc_cli.studies import compare
from tests.conftest import run_folders

# The linear test plant ẋ1 = x2, ẋ2 = −a1 x2 + g u with λ = a1: under D-type ILC on the filtered
# error e_s = λ e1 + e2 (relative degree one, ∂ė_s/∂u = −g) the book's contraction condition reads
# |1 − kd g| ≤ γ, and e_s,k = (1 − kd g) e_s,k−1 exactly (up to the derivative filter τ_d), so
# every error norm shrinks by |1 − kd g| per iteration and ∫e1² by (1 − kd g)².
LINEAR = ["law=d_type", "error=filtered", "plant=linear", "plant.a1=2", "lam=2", "plant.g=1",
          "actuator=none", "x0=[0,1]", "rand=0", "T=4", "iterations=5"]  # fmt: skip


def test_contraction_holds_error_falls_geometrically_at_the_predicted_rate():
    kd, g = 0.8, 1.0
    gamma = abs(1 - kd * g)  # 0.2
    _, its, rows = simulate("chapter3", [*LINEAR, f"kd={kd}"])
    assert all(it.status == 0 for it in its)
    e1 = [r["max_abs_e1"] for r in rows]
    ie = [r["int_e1_sq"] for r in rows]
    for k in range(1, len(rows)):
        assert e1[k] / e1[k - 1] == pytest.approx(gamma, rel=0.02)
        assert ie[k] / ie[k - 1] == pytest.approx(gamma**2, rel=0.03)
    assert ie[-1] < 1e-4 * ie[0]


def test_contraction_fails_error_grows_and_divergence_is_caught(ailc):
    kd = 3.0  # |1 − kd g| = 2 > 1
    _, its, rows = simulate("chapter3", [*LINEAR, f"kd={kd}"])
    ie = [r["int_e1_sq"] for r in rows]
    for k in range(1, len(rows)):
        assert ie[k] / ie[k - 1] == pytest.approx(4.0, rel=0.05)  # (1 − kd g)² = 4
    r = ailc("run", "chapter3", *LINEAR, f"kd={kd}", "iterations=40", "diverge_bound=1e3")
    assert r.returncode == 3, r.stderr
    (folder,) = run_folders(ailc.cwd)
    assert json.loads((folder / "run.json").read_text())["status"] == "diverged"


def _theta_hat(law: str, *extra: str):
    loop, its, rows = simulate("scalar", [f"law={law}", "iterations=6", *extra])
    return np.array([it.signal(loop, "theta_hat") for it in its]), rows


def test_chien_at_gamma_0_and_1_is_french_and_qu():
    french, _ = _theta_hat("french")
    qu, _ = _theta_hat("qu")
    chien0, _ = _theta_hat("chien", "gamma=0")
    chien1, _ = _theta_hat("chien", "gamma=1")
    half, _ = _theta_hat("chien", "gamma=0.5")
    assert np.max(np.abs(chien0 - french)) <= 1e-12 * np.max(np.abs(french))
    assert np.max(np.abs(chien1 - qu)) <= 1e-12 * np.max(np.abs(qu))
    assert np.max(np.abs(half - qu)) > 1e-2 and np.max(np.abs(half - french)) > 1e-2


def test_xu_integral_error_falls_monotonically_as_1_18_states():
    _, rows = _theta_hat("xu", "iterations=10")
    ie = [r["int_e1_sq"] for r in rows]
    assert all(b < a for a, b in zip(ie, ie[1:], strict=False))
    assert ie[-1] < 0.1 * ie[0]
    # the differential law (1.8) cannot follow the time-varying θ(t): it stalls above Xu's
    _, french = _theta_hat("french", "iterations=10")
    assert french[-1]["int_e1_sq"] > french[-2]["int_e1_sq"] * 0.99


def test_compare_chapter3_table_figure_and_ailc_below_p_type(tmp_path):
    assert compare.main(["chapter3", "laws=[book,p_type]", f"out={tmp_path}"]) == 0
    for name in ("compare.md", "compare.csv", "compare.tex", "compare_int_e1_sq.png"):
        assert (tmp_path / name).stat().st_size > 0
    text = (tmp_path / "compare.csv").read_text()
    assert "aillc_ch3" in text and "p_type" in text
    rows = compare.compare("chapter3", ["book", "p_type"], [], tmp_path / "again")
    last = compare.last_values(rows)
    assert last["book"] * 1e4 < last["p_type"]  # measured: 0.0187 vs 2092, a factor ≈ 1.1e5


@pytest.mark.parametrize(
    ("args", "named", "also"),
    [(("chapter2", "law=french"), "law=french: chapter2's controller needs", None),
     (("scalar", "law=p_type"), "law=p_type: its controller (classical)", "not plant=scalar"),
     (("chapter5", "law=pd_type"), "law=pd_type: its controller (classical)", "plant=chapter5"),
     (("chapter4", "law=p_type", "g_sign=-1"), "direction: law p_type needs", "direction=-1"),
     (("chapter3", "law=p_type", "actuator=saturation"), "law=p_type: its controller (classical)",
      "not actuator=saturation")],
)  # fmt: skip
def test_a_law_the_plant_cannot_serve_is_refused_with_exit_2(ailc, args, named, also):
    r = ailc("run", *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ailc: error: {named}"), r.stderr
    assert also is None or also in lines[0], r.stderr
    assert not (ailc.cwd / "outputs").exists()


def test_a_laws_memory_is_carried_by_the_step_between_iterations_not_by_the_loop():
    """A high-order law (n = 2) learns from its last two iterations. Its memory travels with
    the iterations (``between``): starting the loop again in between (as a warm-up does)
    changes nothing, where a memory kept inside the loop was reset by it."""
    from ailc_cli.engine.loop import warm_up
    from ailc_cli.running.experiment import build_loop, compose, iterate, solver_of

    cfg = compose("chapter2", ["law=high_order", "iterations=4", "dt=2e-3"])
    plain = [it.S.copy() for it, _ in iterate(cfg, build_loop(cfg))]
    loop = build_loop(cfg)
    restarted = []
    for it, _ in iterate(cfg, loop):
        restarted.append(it.S.copy())
        warm_up(loop, solver_of(cfg))
    assert len(plain) == 4
    assert all(np.array_equal(a, b) for a, b in zip(plain, restarted, strict=True))
    assert not np.array_equal(plain[2], plain[3])  # it learns: the iterations differ
