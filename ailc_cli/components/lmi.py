"""The observer LMIs: (5.11) of §5.3 (n-dimensional) and (6.10) of §6.3 (2n-dimensional).

Both are the Schur form (Lemma 5.1) of a Riccati-type inequality

    AᵀP + PA + c PPᵀ < −Q,   A = Ā + K0 B̄,                                     (5.9), (6.7)

with c = (n+3)/λ + 1/‖CCᵀ + δI‖²  (5.9)  or  c = (n/m1 + 1)/λ + (D2² + 1)/‖CCᵀ + δI‖²  (6.7).
With M = P K0 the inequality is linear in P and M for a fixed c, and the lower-right block
−I/c of (5.11)/(6.10) is linear in t = 1/c. So P, M and λ are found *simultaneously*, as the book
says, by one semidefinite programme in (P, M, t) with 0 < t < 1/c0 (c0 = the λ-free part of c);
then K0 = P⁻¹M and λ = a/(1/t − c0) with a = n+3 (5.9) or n/m1 + 1 (6.7). A fixed λ can be
given instead (t is then a constant). The problem is solved by cvxpy with the Clarabel
interior-point solver, as a feasibility problem with a strict margin.

Every returned solution is verified numerically, independently of the solver's status: A is
Hurwitz, P > 0, AᵀP + PA < 0 and AᵀP + PA + cPPᵀ + Q < 0, each with a margin. An infeasible
request (or an unverifiable answer) raises :class:`LMIInfeasible` with a one-line reason.

``ailc lmi chapter5|chapter6`` (:func:`main`) prints the book's printed gains checked the same
way and the solver's solution.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

# §5.3.4: "By using Matlab LMI toolbox, we can obtain K0 = [3.2894, 2.9764]ᵀ and P = ..."
BOOK_Q5 = np.diag([0.001, 0.002])
BOOK_K0_5 = np.array([[3.2894], [2.9764]])
BOOK_P5 = np.array([[0.4741, -0.2848], [-0.2848, 0.4741]])

# §6.4: Q = diag{0.001, 0.002, 0.003, 0.004}, K0 = [K1; K2], K1 = diag(3.2821, 3.2824),
# K2 = diag(2.9695, 2.9698), and the printed 4×4 P.
BOOK_Q6 = np.diag([0.001, 0.002, 0.003, 0.004])
BOOK_K0_6 = np.array([[3.2821, 0.0], [0.0, 3.2824], [2.9695, 0.0], [0.0, 2.9698]])
BOOK_P6 = np.array(
    [
        [6.6823, 0.0, -4.01, 0.0],
        [0.0, 6.6823, 0.0, -4.0102],
        [-4.01, 0.0, 6.6823, 0.0],
        [0.0, -4.0102, 0.0, 6.6823],
    ]
)

DELTA = 0.01  # δ of (5.27)/(6.18): not given in the book for the LMI (spec decision δ = 0.01)
MARGIN = 1e-7  # strictness of every "< 0" / "> 0", in the solver and in the verification


class LMIInfeasible(ValueError):
    """The LMI has no solution for the request, or the solver's answer failed verification."""


@dataclass
class LMIResult:
    """A verified solution: gain K0 (N×m), P (N×N), λ, c, and the checks' numbers."""

    K0: np.ndarray
    P: np.ndarray
    lam: float
    c: float
    A: np.ndarray
    eig_A: np.ndarray
    eig_P: np.ndarray
    eig_lyap: np.ndarray  # eigenvalues of AᵀP + PA
    eig_riccati: np.ndarray  # eigenvalues of AᵀP + PA + cPPᵀ + Q
    feasible: bool
    reason: str = ""


def structure(n: int, blocks: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ā, B̄ and C of (5.10) (``blocks = 1``: SISO of order n) or (6.9) (``blocks = m``: m
    outputs, two states each, N = 2m).

    (5.10): Ā has the identity above the diagonal, B̄ = [−1, 0, …, 0], C = [1, 0, …, 0]ᵀ.
    (6.9):  Ā = [[O, I], [O, O]], B̄ = [−I, O], C = [I; O].
    """
    if blocks == 1:
        Abar = np.eye(n, k=1)
        Bbar = np.zeros((1, n))
        Bbar[0, 0] = -1.0
        C = np.zeros((n, 1))
        C[0, 0] = 1.0
        return Abar, Bbar, C
    m = blocks
    Abar = np.zeros((2 * m, 2 * m))
    Abar[:m, m:] = np.eye(m)
    Bbar = np.hstack([-np.eye(m), np.zeros((m, m))])
    C = np.vstack([np.eye(m), np.zeros((m, m))])
    return Abar, Bbar, C


def c_parts(chapter: int, n: int, delta: float, m1: float, D2: float) -> tuple[float, float]:
    """(a, c0) with c = a/λ + c0: (5.9) a = n + 3, c0 = 1/‖CCᵀ+δI‖²; (6.7) a = n/m1 + 1,
    c0 = (D2² + 1)/‖CCᵀ+δI‖². ‖CCᵀ + δI‖ = 1 + δ (spectral norm) in both."""
    norm2 = (1.0 + delta) ** 2
    if chapter == 5:
        return n + 3.0, 1.0 / norm2
    return n / m1 + 1.0, (D2 * D2 + 1.0) / norm2


def verify(K0, P, Q, Abar, Bbar, c: float, margin: float = MARGIN) -> LMIResult:
    """Check a gain and P: A = Ā + K0 B̄ Hurwitz, P > 0, AᵀP + PA < 0, AᵀP + PA + cPPᵀ + Q < 0
    (5.9)/(6.7), each by at least ``margin``. ``feasible`` and ``reason`` report the outcome."""
    K0 = np.atleast_2d(np.asarray(K0, dtype=float))
    P = np.asarray(P, dtype=float)
    A = Abar + K0 @ Bbar
    lyap = A.T @ P + P @ A
    ric = lyap + c * P @ P.T + Q
    eig_A = np.linalg.eigvals(A)
    eig_P = np.linalg.eigvalsh(0.5 * (P + P.T))
    eig_l = np.linalg.eigvalsh(0.5 * (lyap + lyap.T))
    eig_r = np.linalg.eigvalsh(0.5 * (ric + ric.T))
    reason = ""
    if np.max(np.abs(P - P.T)) > 1e-9 * max(1.0, np.max(np.abs(P))):
        reason = "P is not symmetric"
    elif not np.max(eig_A.real) < -margin:
        reason = f"A is not Hurwitz (max Re λ(A) = {np.max(eig_A.real):.4g})"
    elif not eig_P.min() > margin:
        reason = f"P is not positive definite (λ_min(P) = {eig_P.min():.4g})"
    elif not eig_l.max() < -margin:
        reason = f"AᵀP + PA is not negative definite (λ_max = {eig_l.max():.4g})"
    elif not eig_r.max() < -margin:
        reason = f"AᵀP + PA + cPPᵀ + Q is not negative definite (λ_max = {eig_r.max():.4g})"
    return LMIResult(K0, P, np.nan, c, A, eig_A, eig_P, eig_l, eig_r, not reason, reason)


def max_c(K0, P, Q, Abar, Bbar) -> float:
    """The largest c for which (K0, P) satisfies AᵀP + PA + cPPᵀ + Q < 0 (bisection); 0 when
    not even c = 0 works. Says how large λ must be for a printed solution."""
    if not verify(K0, P, Q, Abar, Bbar, 0.0).feasible:
        return 0.0
    lo, hi = 0.0, 1.0
    while verify(K0, P, Q, Abar, Bbar, hi).feasible and hi < 1e12:
        lo, hi = hi, 2.0 * hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if verify(K0, P, Q, Abar, Bbar, mid).feasible else (lo, mid)
    return lo


def solve(
    Q,
    chapter: int = 5,
    lam: float | None = None,
    delta: float = DELTA,
    m1: float = 1.0,
    D2: float = 0.0,
    margin: float = MARGIN,
) -> LMIResult:
    """Solve (5.11) (``chapter=5``, N = n = Q's size) or (6.10) (``chapter=6``, N = 2n) for Q.

    ``lam=None``: λ is a variable (through t = 1/c); otherwise λ is fixed. Raises
    :class:`LMIInfeasible` when the solver finds no solution or its answer fails :func:`verify`.
    """
    import cvxpy as cp

    Q = np.asarray(Q, dtype=float)
    N = Q.shape[0]
    if Q.shape != (N, N) or np.max(np.abs(Q - Q.T)) > 0 or np.linalg.eigvalsh(Q).min() <= 0:
        raise LMIInfeasible("Q must be a symmetric positive definite matrix")
    if chapter == 5:
        n, blocks = N, 1
    elif chapter == 6:
        if N % 2:
            raise LMIInfeasible(f"(6.10) needs a 2n×2n Q, got {N}×{N}")
        n, blocks = N // 2, N // 2
    else:
        raise LMIInfeasible(f"no observer LMI in chapter {chapter}")
    Abar, Bbar, _ = structure(N, blocks)
    a, c0 = c_parts(chapter, n, delta, m1, D2)
    P = cp.Variable((N, N), symmetric=True)
    M = cp.Variable((N, Bbar.shape[0]))
    if lam is None:
        t = cp.Variable()
        extra = [t >= margin, t <= 1.0 / c0 - margin]
    else:
        if not lam > 0:
            raise LMIInfeasible(f"λ must be > 0, got {lam}")
        t = 1.0 / (a / lam + c0)
        extra = []
    S11 = P @ Abar + M @ Bbar + Bbar.T @ M.T + Abar.T @ P + Q
    S = cp.bmat([[S11, P], [P, -t * np.eye(N)]])
    S = 0.5 * (S + S.T)
    cons = [S << -margin * np.eye(2 * N), P >> margin * np.eye(N), *extra]
    problem = cp.Problem(cp.Minimize(0), cons)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        raise LMIInfeasible(f"the solver failed: {exc}") from None
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or P.value is None:
        raise LMIInfeasible(
            f"the LMI is infeasible for this request (solver status: {problem.status})"
        )
    Pv = 0.5 * (P.value + P.value.T)
    K0 = np.linalg.solve(Pv, M.value)
    tv = float(t.value) if lam is None else float(t)
    c = 1.0 / tv
    lam_v = a / (c - c0) if lam is None else float(lam)
    # verify with half the solver's margin: the solver's own tolerance is far smaller
    res = verify(K0, Pv, Q, Abar, Bbar, c, margin=0.5 * margin)
    res.lam = lam_v
    if not res.feasible:
        raise LMIInfeasible(f"the solver's answer failed verification: {res.reason}")
    return res


def book(chapter: int, delta: float = DELTA) -> tuple[LMIResult, float]:
    """The book's printed K0 and P checked by :func:`verify` at c = c0 (λ = ∞), and the largest
    c they satisfy (so λ ≥ a / (c_max − c0) makes them a solution of (5.9)/(6.7))."""
    if chapter == 5:
        Q, K0, P, blocks = BOOK_Q5, BOOK_K0_5, BOOK_P5, 1
    else:
        Q, K0, P, blocks = BOOK_Q6, BOOK_K0_6, BOOK_P6, 2
    Abar, Bbar, _ = structure(Q.shape[0], blocks)
    res = verify(K0, P, Q, Abar, Bbar, 0.0)
    return res, max_c(K0, P, Q, Abar, Bbar)


def _fmt(x) -> str:
    return np.array2string(np.real_if_close(np.asarray(x)), precision=4, suppress_small=True)


def _show(title: str, res: LMIResult) -> None:
    print(title)
    K0 = res.K0.T if res.K0.shape[1] == 1 else res.K0
    print(f"  K0 = {_fmt(K0)}".replace("\n", "\n       "))
    print(f"  P = {_fmt(res.P)}".replace("\n", "\n      "))
    if np.isfinite(res.lam):
        print(f"  λ = {res.lam:.6g}   c = {res.c:.6g}")
    print(f"  eig(A) = {_fmt(res.eig_A)}")
    print(f"  eig(P) = {_fmt(res.eig_P)}")
    print(f"  eig(AᵀP + PA) = {_fmt(res.eig_lyap)}")
    print(f"  eig(AᵀP + PA + cPPᵀ + Q) = {_fmt(res.eig_riccati)}")
    print(f"  feasible: {'yes' if res.feasible else 'no — ' + res.reason}")


def main(args: list[str]) -> int:
    """``ailc lmi chapter5|chapter6 [lam=X] [delta=X] [m1=X] [D2=X]``: 0, or 2 with a reason."""
    usage = "usage: ailc lmi chapter5|chapter6 [lam=X] [delta=X] [m1=X] [D2=X]"
    if not args or args[0] not in ("chapter5", "chapter6"):
        got = f"'{args[0]}'" if args else "nothing"
        print(f"ailc: error: lmi: unknown name {got}; available: chapter5, chapter6\n{usage}",
              file=sys.stderr)  # fmt: skip
        return 2
    chapter = 5 if args[0] == "chapter5" else 6
    opts = {"lam": None, "delta": DELTA, "m1": 1.0, "D2": 0.0}
    for a in args[1:]:
        key, _, value = a.partition("=")
        try:
            if key not in opts:
                raise ValueError
            opts[key] = float(value)
            if not np.isfinite(opts[key]):
                raise ValueError
        except ValueError:
            want = "an option" if key not in opts else "a finite number"
            print(f"ailc: error: {key}: expected {want}, got {a!r} ({usage})", file=sys.stderr)
            return 2
    Q = BOOK_Q5 if chapter == 5 else BOOK_Q6
    eq = "(5.11)" if chapter == 5 else "(6.10)"
    printed, cmax = book(chapter, opts["delta"])
    a, c0 = c_parts(chapter, Q.shape[0] // (1 if chapter == 5 else 2), opts["delta"],
                    opts["m1"], opts["D2"])  # fmt: skip
    _show(f"the book's printed K0 and P (Q = diag{_fmt(np.diag(Q))}), checked at c = 0:", printed)
    if cmax > c0:
        print(f"  they satisfy {eq} for c < {cmax:.4g}, i.e. λ > {a / (cmax - c0):.4g}")
    else:
        print(f"  they satisfy {eq} for no λ > 0 (c_max = {cmax:.4g} ≤ c0 = {c0:.4g})")
    try:
        res = solve(Q, chapter=chapter, lam=opts["lam"], delta=opts["delta"], m1=opts["m1"],
                    D2=opts["D2"])  # fmt: skip
    except LMIInfeasible as exc:
        print(f"solver (cvxpy + Clarabel) for {eq}: infeasible")
        print(f"ailc: error: lmi {args[0]}: {exc}", file=sys.stderr)
        return 2
    _show(f"solver (cvxpy + Clarabel) for {eq}, Q as the book's:", res)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(sys.argv[1:]))
