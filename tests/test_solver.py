"""The error-controlled solver (``solver=trbdf2``) against a stored independent reference, its
self-convergence in the tolerances, the floor of η(t), and the choice of solver.

The reference (``tests/data/chapter2_exp1_k1_reference.npz``) is chapter 2 exp 1, iteration
k = 1 from x0 = [0.2, 1.3], computed by jitcdde (adaptive Bogacki-Shampine with Hermite
history, atol = rtol = 1e-10; it agrees with its own 1e-9 solution to 3e-8 on [0, 6]) by
``benchmarks/reference_chapter2.py``. From t ≈ 4.84 the loop slides along the edge of the
boundary layer, where fixed-step RK4 chatters (docs/convergence.md).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ailc_cli.engine.loop import COMPLETE
from ailc_cli.errors import ConfigError
from ailc_cli.running.experiment import compose, simulate

REFERENCE = Path(__file__).parent / "data" / "chapter2_exp1_k1_reference.npz"
FLOORED = Path(__file__).parent / "data" / "chapter2_exp1_k1_reference_floor1e-7.npz"
FIXED = ["x0=[0.2,1.3]"]


def _states(solver: str, T: float, *more: str):
    loop, its, rows = simulate("chapter2", [*FIXED, "iterations=1", f"T={T}", f"solver={solver}",
                                            *more])  # fmt: skip
    it = its[0]
    assert it.status == COMPLETE
    return it.t, it.Y[:, :2], rows[0]


def _worst(t, Y, lo: float, hi: float) -> float:
    ref = np.load(REFERENCE)
    assert np.array_equal(ref["t"][: t.size], t)
    inside = (t >= lo) & (t <= hi)
    d = np.maximum(np.abs(Y[:, 0] - ref["x1"][: t.size]), np.abs(Y[:, 1] - ref["x2"][: t.size]))
    return float(d[inside].max())


def test_trbdf2_follows_the_reference_through_the_layer():
    """The default tolerances of trbdf2 give the reference's solution where the loop slides
    along the layer (t ∈ [4.8, 5.0], within 1e-5; measured 3e-8) and before it (within 1e-6);
    RK4 at dt = 1e-3, the same equations, is off by more than 1e-2 there: its chattering."""
    t, Y, _ = _states("trbdf2", 5.0)
    assert _worst(t, Y, 4.8, 5.0) < 1e-5
    assert _worst(t, Y, 0.0, 4.8) < 1e-6
    t, Y, _ = _states("rk4", 5.0)
    assert _worst(t, Y, 0.0, 4.6) < 1e-6  # the same loop until the layer
    assert _worst(t, Y, 4.8, 5.0) > 1e-2


def test_trbdf2_follows_the_floored_reference_over_the_whole_iteration():
    """With η floored at 1e-7 (jitcdde at 1e-11, good to 1.1e-7 on [5, 10]), trbdf2 at its
    default rtol 1e-10 follows the reference over [0, 10] within 1e-4 (measured 3.6e-5): the
    slide along the layer's edge, the departure from it and the return. At rtol 1e-9 it does
    not (measured 4.7e2 on [6, 8])."""
    ref = np.load(FLOORED)
    _, its, _ = simulate("chapter2", [*FIXED, "iterations=1", "solver=trbdf2", "eta_min=1e-7"])
    it = its[0]
    assert it.status == COMPLETE and np.array_equal(ref["t"], it.t)
    d = np.maximum(np.abs(it.Y[:, 0] - ref["x1"]), np.abs(it.Y[:, 1] - ref["x2"]))
    assert d.max() < 1e-4


def test_metrics_unchanged_when_the_tolerances_tighten():
    """Each metric of two iterations of chapter 2 exp 1 (t ∈ [0, 10], the floor of η acting
    from t = 5.007 s) at the default tolerances and at 100× tighter ones: within 1 %, the
    fractions within 0.01."""
    runs = [simulate("chapter2", [*FIXED, "iterations=2", "solver=trbdf2", *tol])[2]
            for tol in ([], ["rtol=1e-12", "atol=1e-15"])]  # fmt: skip
    for loose, tight in zip(*runs, strict=True):
        for key in ("int_s2", "int_es2", "int_e1_sq", "max_abs_e1", "max_abs_v", "max_abs_u"):
            assert loose[key] == pytest.approx(tight[key], rel=1e-2), key
        assert abs(loose["es_bound_fraction"] - tight["es_bound_fraction"]) <= 0.01


def test_the_floor_of_eta_acts_from_where_it_says():
    """Under trbdf2 η(t) = max(3 e^{−3t}, 9e-7): ``regularised_from`` is the first grid time
    with η at the floor (ln(3/9e-7)/3 = 5.0065 s); under rk4 the book's η, no floor, no column."""
    loop, its, rows = simulate("chapter2", [*FIXED, "iterations=1", "T=6", "solver=trbdf2"])
    t_floor = math.log(3.0 / 9e-7) / 3.0
    assert rows[0]["regularised_from"] == pytest.approx(math.ceil(t_floor / 1e-3) * 1e-3)
    eta = its[0].signal(loop, "eta")
    assert eta.min() == 9e-7 and loop.info["eta_min"] == 9e-7
    assert rows[0]["solver_steps"] >= 6000 and rows[0]["solver_h_min"] <= 1e-3
    loop, its, rows = simulate("chapter2", [*FIXED, "iterations=1", "T=6", "solver=rk4"])
    assert "regularised_from" not in rows[0] and loop.info["eta_min"] == 0.0
    assert its[0].signal(loop, "eta")[-1] == pytest.approx(3.0 * math.exp(-18.0), rel=1e-12)
    _, _, row = _states("rk4", 6.0, "eta_min=1e-5")  # a floor given is a floor under rk4 too
    assert row["regularised_from"] == pytest.approx(math.ceil(math.log(3e5) / 3 / 1e-3) * 1e-3)


def test_the_main_job_completes_under_trbdf2():
    """``ailc run chapter2`` (the book's random initial state, seed 0, ten iterations) under
    trbdf2 at its defaults completes, with each ∫s² within 1 % of rtol 1e-11's: at rtol 1e-9
    the slide along the floored layer broke (max|v| = 1.2e5 at k = 7, "diverged")."""
    runs = [simulate("chapter2", ["solver=trbdf2", *tol]) for tol in
            ([], ["rtol=1e-11", "atol=1e-14"])]  # fmt: skip
    for _, its, _ in runs:
        assert [it.status for it in its] == [COMPLETE] * 10
    for loose, tight in zip(runs[0][2], runs[1][2], strict=True):
        assert loose["int_s2"] == pytest.approx(tight["int_s2"], rel=1e-2)
        assert loose["max_abs_v"] < 10.0


@pytest.mark.parametrize("overrides", [["q=4", "seed=19"], ["q=0.5", "seed=51"]])
def test_the_sweeps_numerical_divergences_complete(overrides):
    """The two jobs of ``ailc run -m chapter2 q=0.5,1,2,4 seed='range(64)' iterations=2`` that
    "diverged" under rk4 at dt = 1e-3 (a step too coarse for the layer) complete under trbdf2."""
    _, its, rows = simulate("chapter2", [*overrides, "iterations=2", "solver=trbdf2"])
    assert [it.status for it in its] == [COMPLETE, COMPLETE]
    assert all(r["max_abs_v"] < 1e3 for r in rows)


@pytest.mark.parametrize("override, key", [("solver=rk5", "solver"), ("rtol=0", "rtol"),
                                           ("rtol=1", "rtol"), ("atol=-1e-9", "atol"),
                                           ("eta_min=-1", "eta_min"), ("eta_min=abc", "eta_min"),
                                           ("solver=null", "solver")])  # fmt: skip
def test_solver_keys_are_checked(override, key):
    with pytest.raises(ConfigError, match=key):
        compose("chapter2", [override])


def test_a_rk4_divergence_says_whether_the_step_or_the_loop(ailc):
    """Under rk4 a diverged run is rerun in memory at dt/4 up to the iteration that diverged:
    ``q=4 seed=19`` (docs/analysis.md's sweep) completes there, so the step was too coarse; with
    ``diverge_bound=1`` the loop crosses the bound at any dt. run.json, the summary line and
    the sweep summary say which, and name the signal."""
    res = ailc("run", "-m", "chapter2", "q=4", "seed=19", "iterations=1,2", "diverge_bound=1e8,1",
               "hydra.sweep.dir=S")  # fmt: skip
    assert res.returncode == 3, res.stderr
    records = [json.loads((ailc.cwd / "S" / str(j) / "run.json").read_text()) for j in range(4)]
    coarse = [r for r in records if r["overrides"][-1] != "diverge_bound=1"]
    assert len(coarse) == 2
    for r in coarse:
        assert r["status"] == "diverged" and r["diverged_k"] == 1 and r["diverged_t"] == 7.099
        assert r["diverged_signal"] == "beta_hat2"
        assert r["note"] == ("diverged at dt = 0.001 only: completes at dt = 0.00025; the step "
                             "is too coarse")  # fmt: skip
    for r in records:
        if r not in coarse:
            assert r["status"] == "diverged" and r["note"].startswith(
                "diverges at dt = 0.00025 too"
            )
    assert "the step is too coarse" in res.stdout and "crossed diverge_bound" in res.stdout
    summary = (ailc.cwd / "S" / "sweep_summary.csv").read_text()
    assert summary.count("the step is too coarse") == 2 and summary.count("too (k = 1") == 2
    status = ailc("status", "S")
    assert "4 diverged" in status.stdout
    assert "(diverged: 2 a step too coarse (complete at dt/4), 2 the loop's)" in status.stdout


def test_a_metric_that_grows_a_thousandfold_is_said():
    from ailc_cli.running.app import growth

    assert growth([{"k": 1, "int_s2": 1.0}, {"k": 2, "int_s2": 1.5e3}]) == (
        "int_s2 grew 1.5e+03× from k = 1 to k = 2"
    )
    assert growth([{"k": 1, "int_s2": 1.0}, {"k": 2, "int_s2": 999.0}]) == ""
    assert growth([{"k": 1, "int_z1_sq": 2.0}, {"k": 3, "int_z1_sq": 4e3}]).startswith(
        "int_z1_sq grew 2e+03×"
    )
    assert growth([{"k": 1, "int_s2": 0.0}, {"k": 2, "int_s2": 1.0}]) == ""


def test_a_resume_never_mixes_solvers(ailc):
    """A job folder written before the solver keys (its config.yaml without them, as every
    folder before trbdf2: it ran rk4) is not complete for a resume, which reruns it and
    keeps the other; a resume that changes the solver is another sweep, refused."""
    sweep = ["run", "-m", "chapter2", "q=1,2", "iterations=1", "T=1", "hydra.sweep.dir=S"]
    assert ailc(*sweep).returncode == 0
    old = ailc.cwd / "S" / "0" / "config.yaml"
    kept = ailc.cwd / "S" / "1" / "run.json"
    lines = old.read_text().splitlines(keepends=True)
    old.write_text("".join(x for x in lines if not x.startswith(("solver:", "rtol:", "atol:",
                                                                   "eta_min:"))))  # fmt: skip
    before = kept.stat().st_mtime_ns
    assert ailc(*sweep, "resume=true").returncode == 0
    assert "solver: rk4" in old.read_text()  # rerun, under the solver its config now names
    assert kept.stat().st_mtime_ns == before  # complete, kept
    res = ailc(*sweep, "resume=true", "solver=trbdf2")
    assert res.returncode == 2 and "not in this sweep" in res.stderr


def test_a_solver_failure_keeps_the_iterations_before_it(ailc):
    """Without the floor, η(t) = 3e^{−3t} outruns double precision: trbdf2 fails (its step
    below 1e-9·dt). The run is ``failed`` (exit 1) at a named k and t, and the summary keeps
    the iterations before it, which run.json counts as done."""
    res = ailc("run", "chapter2", "solver=trbdf2", "eta_min=0", "x0=[0.2,1.3]", "save=metrics",
               "iterations=3", "hydra.run.dir=R")  # fmt: skip
    assert res.returncode == 1
    record = json.loads((ailc.cwd / "R" / "run.json").read_text())
    assert record["status"] == "failed" and record["failed_t"] > 5.0
    line = f"could not proceed at k = {record['failed_k']}, t = {record['failed_t']:.4g} "
    said = res.stderr.strip().splitlines()[-1]
    assert line in said and f"; {record['iterations_done']} iteration(s) done" in said
    rows = (ailc.cwd / "R" / "summary.csv").read_text().splitlines()[1:]
    assert len(rows) == record["failed_k"] == record["iterations_done"] + 1


def test_regularised_from_in_chapter_6():
    """Chapter 6's η_1, η_2 (6.25) take the floor too: 3e^{−2t} = 0.1 at t = ln(30)/2."""
    _, _, rows = simulate("chapter6", ["variant=corrected", "iterations=1", "eta_min=0.1"])
    assert rows[0]["regularised_from"] == pytest.approx(math.ceil(math.log(30) / 2 / 1e-3) * 1e-3)


@pytest.mark.parametrize("m", [1, 2, 3, 8, 30])
def test_the_newton_matrix_factors_solve_what_numpy_solves(m):
    """TR-BDF2 factors I − γh Pᵀ B once per Jacobian and step (engine._lu) and solves with the
    factors at every Newton iteration (engine._lu_solve): row swaps and multipliers must agree,
    which only matrices with several pivots test."""
    from ailc_cli.engine.loop import _lu, _lu_solve

    rng = np.random.default_rng(m)
    for _ in range(20):
        A, b = rng.normal(size=(m, m)), rng.normal(size=m)
        M, piv, x = A.copy(), np.empty(m, dtype=np.int64), b.copy()
        _lu(M, piv)
        _lu_solve(M, piv, x)
        assert np.allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-10)
