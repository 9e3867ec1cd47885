"""The observer LMIs (5.11) and (6.10): the book's printed gains, the solver, infeasibility."""

from __future__ import annotations

import numpy as np
import pytest

from ailc_cli.components import lmi


def test_printed_chapter5_gain_and_P_are_hurwitz_and_lyapunov():
    res, cmax = lmi.book(5)
    assert res.feasible, res.reason
    assert np.max(res.eig_A.real) == pytest.approx(-1.6447, abs=1e-4)  # s² + 3.2894 s + 2.9764
    assert np.max(res.eig_lyap) == pytest.approx(-0.5696, abs=1e-3)  # AᵀP + PA < 0
    assert res.eig_P.min() == pytest.approx(0.1893, abs=1e-4)  # P > 0
    # they solve (5.9) for every c < c_max, i.e. for λ > 5/(c_max − 1/(1+δ)²) ≈ 12.15
    a, c0 = lmi.c_parts(5, 2, lmi.DELTA, 1.0, 0.0)
    assert cmax == pytest.approx(1.392, abs=2e-3)
    assert a / (cmax - c0) == pytest.approx(12.15, abs=0.05)
    Abar, Bbar, _ = lmi.structure(2, 1)
    assert lmi.verify(lmi.BOOK_K0_5, lmi.BOOK_P5, lmi.BOOK_Q5, Abar, Bbar, 0.99 * cmax).feasible
    assert not lmi.verify(lmi.BOOK_K0_5, lmi.BOOK_P5, lmi.BOOK_Q5, Abar, Bbar, 1.01 * cmax).feasible


def test_printed_chapter6_gain_and_P_satisfy_lyapunov_but_not_6_7():
    res, cmax = lmi.book(6)
    assert res.feasible, res.reason
    assert np.max(res.eig_lyap) == pytest.approx(-8.020, abs=1e-2)
    # a finding: the printed 4×4 P is ~14× chapter 5's, so cPPᵀ dominates: it satisfies (6.7)
    # only for c < 0.099, below the λ-free part (D2² + 1)/(1 + δ)² ≈ 0.98 — for no λ > 0
    _, c0 = lmi.c_parts(6, 2, lmi.DELTA, 1.0, 0.0)
    assert cmax == pytest.approx(0.0990, abs=1e-3)
    assert cmax < c0


def test_solver_solution_of_5_11_is_feasible_and_verified():
    res = lmi.solve(lmi.BOOK_Q5, chapter=5)
    assert res.feasible
    A = np.array([[-res.K0[0, 0], 1.0], [-res.K0[1, 0], 0.0]])  # A = [[−k1, 1], [−k2, 0]]
    assert np.allclose(A, res.A)
    assert np.max(np.linalg.eigvals(A).real) < -1.0
    assert np.linalg.eigvalsh(res.P).min() > 1e-3
    ric = A.T @ res.P + res.P @ A + res.c * res.P @ res.P + lmi.BOOK_Q5  # (5.9)
    assert np.linalg.eigvalsh(ric).max() < -1e-3
    assert res.lam > 0 and res.c == pytest.approx(5.0 / res.lam + 1.0 / 1.01**2, rel=1e-9)
    # the Schur form (5.11) itself, with M = P K0
    M = res.P @ res.K0
    Abar, Bbar, _ = lmi.structure(2, 1)
    S11 = res.P @ Abar + M @ Bbar + Bbar.T @ M.T + Abar.T @ res.P + lmi.BOOK_Q5
    S = np.block([[S11, res.P], [res.P, -np.eye(2) / res.c]])
    assert np.linalg.eigvalsh(S).max() < 0


def test_solver_solution_of_6_10_is_feasible_and_verified():
    res = lmi.solve(lmi.BOOK_Q6, chapter=6)
    assert res.feasible and res.K0.shape == (4, 2)
    assert np.max(res.eig_A.real) < -1.0
    assert res.eig_riccati.max() < -1e-3


def test_fixed_lambda_solution_and_an_infeasible_request():
    assert lmi.solve(lmi.BOOK_Q5, chapter=5, lam=20.0).feasible
    # λ = 0.01 makes c = 5/λ + … = 501: AᵀP + PA + 501 PPᵀ < −Q has no solution
    with pytest.raises(lmi.LMIInfeasible, match="infeasible"):
        lmi.solve(lmi.BOOK_Q5, chapter=5, lam=0.01)
    with pytest.raises(lmi.LMIInfeasible, match="positive definite"):
        lmi.solve(-np.eye(2), chapter=5)


def test_verify_rejects_a_non_hurwitz_gain():
    Abar, Bbar, _ = lmi.structure(2, 1)
    res = lmi.verify(np.array([[-1.0], [1.0]]), lmi.BOOK_P5, lmi.BOOK_Q5, Abar, Bbar, 0.0)
    assert not res.feasible and "Hurwitz" in res.reason


def test_main_exit_codes(capsys):
    assert lmi.main(["chapter5"]) == 0
    out = capsys.readouterr().out
    assert "3.2894" in out and "feasible: yes" in out and "eig(AᵀP + PA)" in out
    assert lmi.main(["chapter6"]) == 0
    capsys.readouterr()
    assert lmi.main(["chapter5", "lam=0.01"]) == 2
    err = capsys.readouterr().err
    assert "infeasible" in err and len(err.strip().splitlines()) == 1
    assert lmi.main(["chapter7"]) == 2
    assert "unknown name" in capsys.readouterr().err
    assert lmi.main([]) == 2
