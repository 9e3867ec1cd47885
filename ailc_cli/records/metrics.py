"""Per-iteration metrics: the quantities the book's figures plot against the iteration."""

from __future__ import annotations

import functools
import re

import numpy as np
from numba import njit

from ailc_cli.components.boundary_layer import m_of_b
from ailc_cli.engine.loop import ClosedLoop, Iteration

NAN = float("nan")


def integral(t: np.ndarray, f: np.ndarray) -> float:
    """∫_0^T f dt by the trapezoid rule on the grid (NaN without a valid grid point: an
    iteration that diverged at t = 0)."""
    return float(np.trapezoid(f, t)) if t.size else NAN


def peak(f: np.ndarray) -> float:
    """max |f| over the valid grid points (NaN if there are none)."""
    return float(np.max(np.abs(f))) if f.size else NAN


@njit(cache=True)
def _columns(S: np.ndarray, n: int, t: np.ndarray, cols: np.ndarray, terms: np.ndarray,
             peaks: np.ndarray) -> None:  # pragma: no cover - compiled  # fmt: skip
    """For each column c = cols[j] (n ≥ 1), read from S in a compiled loop: for the first
    ``len(terms)`` columns ``terms[j]`` = the terms d (f[1:] + f[:-1]) / 2 of ``np.trapezoid``
    of f = S[:n, c]², whose sum (numpy's own) is then :func:`integral` of the squares to the
    bit, and for every column ``peaks[j]`` = max |f| as
    :func:`peak` gives it (``np.max`` of values with a NaN is NaN). It writes into arrays it
    is handed and returns nothing: a compiled function that returns new arrays boxes them
    through Python, where a signal's handler may run and leave its exception set, which Python
    then reports as a SystemError ("returned a result with an exception set") in place of the
    interrupt (seen once in 25 SIGTERMs)."""
    for j in range(cols.size):
        c, squared = cols[j], j < terms.shape[0]
        x = S[0, c]
        top, nan, f0 = abs(x), x != x, x * x
        for i in range(1, n):
            x = S[i, c]
            top, nan = max(top, abs(x)), nan or x != x
            if squared:
                f1 = x * x
                terms[j, i - 1] = (t[i] - t[i - 1]) * (f1 + f0) / 2.0
                f0 = f1
        peaks[j] = np.nan if nan else top


@njit(cache=True)
def _inside(e_s: np.ndarray, eta: np.ndarray, width: float,
            out: np.ndarray) -> None:  # pragma: no cover - compiled  # fmt: skip
    """``out`` = (how many grid points have |e_s| ≤ width η, the first that does not or −1)."""
    count, first = 0, -1
    for i in range(e_s.size):
        if abs(e_s[i]) <= width * eta[i]:
            count += 1
        elif first < 0:
            first = i
    out[0], out[1] = count, first


def components(have, base: str) -> list[str]:
    """The signal names ``base_1, base_2, ...`` of a vector signal (a MIMO scheme's), in order."""
    names = []
    while f"{base}_{len(names) + 1}" in have:
        names.append(f"{base}_{len(names) + 1}")
    return names


@functools.lru_cache(maxsize=16)
def _vector_plan(signals: tuple[str, ...]) -> tuple:
    """What :func:`_vector_metrics` reads of a loop with these signals, found once: the
    components of each vector ∫‖·‖² column, of u, and the e_q and sv_min signals."""
    have = set(signals)
    sums = tuple((col, tuple(components(have, base)))
                 for base, col in (("s", "int_s2"), ("e_s", "int_es2"), ("z1", "int_z1_sq"))
                 if base not in have and components(have, base))  # fmt: skip
    u = () if "u" in have else tuple(components(have, "u"))
    eq = tuple(name for name in signals if re.fullmatch(r"e_q\d+", name))
    sv = tuple(name for name in signals if name.startswith("sv_min_"))
    return sums, u, eq, sv


def _vector_metrics(loop: ClosedLoop, it: Iteration, t, out: dict) -> None:
    """Columns of MIMO schemes (chapter 6), for signals the scalar rules above do not name:
    ``int_s2`` = ∫‖s‖², ``int_es2`` = ∫‖e_s‖², ``int_z1_sq`` = ∫‖z1‖² (z1 = y − ŷ), ``max_abs_u``
    over the components u_i; ``int_e_q{i}_sq`` = ∫ e_qi² for each signal ``e_q{i}`` (joint
    tracking error q_i − q_id); ``min_sv_<X>`` = the smallest value of signal ``sv_min_<X>``
    over the iteration (e.g. the smallest singular value of the g-estimate)."""
    sums, u, eq, sv = _vector_plan(tuple(loop.signals))
    for col, names in sums:
        out[col] = integral(t, sum(it.signal(loop, n) ** 2 for n in names))
    if u:
        out["max_abs_u"] = max(peak(it.signal(loop, n)) for n in u)
    for name in eq:
        out[f"int_{name}_sq"] = integral(t, it.signal(loop, name) ** 2)
    for name in sv:
        trace = it.signal(loop, name)
        out[f"min_sv_{name[7:]}"] = float(np.min(trace)) if trace.size else NAN


# the scalar signals whose ∫ f² is a column, in the order the columns come: (signal, column)
SQUARED = (
    ("s", "int_s2"),
    ("e_s", "int_es2"),
    ("e1", "int_e1_sq"),
    ("z1", "int_z1_sq"),  # observer error z1 = y − x̂1 (chapter 5: Fig. 5.9, 5.17)
    ("e_a", "int_e_a_sq"),  # filtered estimation error e_a of (5.90) (chapter 5.4)
    ("y_err", "int_y_err_sq"),  # true tracking error y − y_d where e1 is an estimate's error
)
# the scalar signals whose peak |f| is a column (max_abs_<name>)
PEAKED = ("e1", "v", "u")


def _scalar_columns(loop: ClosedLoop, it: Iteration, t: np.ndarray, have: set) -> tuple:
    """∫ f² and max |f| of the scalar signals of :data:`SQUARED` and :data:`PEAKED` that the
    loop has, by name (NaN without a valid grid point), read from S by one compiled call
    (:func:`_columns`)."""
    squared = [name for name, _ in SQUARED if name in have]  # first: their terms are formed
    names = squared + [name for name in PEAKED if name in have and name not in squared]
    if not t.size:
        return dict.fromkeys(squared, NAN), dict.fromkeys(names, NAN)
    cols = np.array([loop.signals.index(n) for n in names], dtype=np.int64)
    terms, peaks = np.empty((len(squared), t.size - 1)), np.empty(cols.size)
    _columns(it.S, t.size, t, cols, terms, peaks)
    sq = [float(row.sum()) for row in terms]  # each row contiguous: summed as np.trapezoid sums
    return dict(zip(squared, sq, strict=True)), dict(zip(names, peaks.tolist(), strict=True))


def iteration_metrics(loop: ClosedLoop, it: Iteration) -> dict[str, float]:
    """``int_s2`` = ∫ s², ``int_e1_sq`` = ∫ e1², ``max_abs_e1``, peak |v| and |u|, and (where the
    scheme has a boundary layer) where Theorem 2.1's limit |e_s| ≤ (1+m) η holds already:
    ``es_bound_fraction`` of the grid, and ``es_bound_holds_until``, the first time it fails.

    A scheme can ask for more columns through ``loop.info`` (chapter 2 asks for none):
    ``end_values`` → ``<name>_T`` (value at t = T), ``change_values`` → ``change_<name>``
    (value at T minus value at 0), ``peak_values`` → ``max_abs_<name>``. Where η(t) has a
    floor (``loop.info["eta_min"]`` > 0), ``regularised_from`` is the first grid time at which
    it acts (NaN if it does not); under TR-BDF2, ``solver_steps``, ``solver_rejected``,
    ``solver_rhs_calls``, ``solver_h_min`` and ``solver_newton_failed`` say what the
    integration took."""
    t = it.t[: it.n_valid]
    out: dict[str, float] = {"k": it.k}
    have = set(loop.signals)
    sq, peaks = _scalar_columns(loop, it, t, have)
    for name, col in SQUARED:
        if name not in have:
            continue
        out[col] = sq[name]
        if name == "e1":  # its peak and its end value follow its integral
            e1 = it.signal(loop, "e1")
            out["max_abs_e1"] = peaks["e1"]
            out["final_abs_e1"] = float(abs(e1[-1])) if e1.size else NAN
    if "saturated" in have:  # 1 where the actuator saturates (|v| ≥ u_M), 0 elsewhere
        sat = it.signal(loop, "saturated")
        out["frac_saturated"] = float(np.mean(sat)) if sat.size else NAN
    for name in ("v", "u"):
        if name in have:
            out[f"max_abs_{name}"] = peaks[name]
    if {"e_s", "eta"} <= have and "b" in loop.info:
        m = m_of_b(loop.info["b"])
        inside = np.empty(2, dtype=np.int64)
        _inside(it.signal(loop, "e_s"), it.signal(loop, "eta"), 1.0 + m, inside)
        count, first = int(inside[0]), int(inside[1])
        out["es_bound_fraction"] = count / t.size if t.size else NAN
        out["es_bound_holds_until"] = NAN if not t.size else float(t[first if first >= 0 else -1])
    _vector_metrics(loop, it, t, out)
    for name in loop.info.get("end_values", ()):  # estimates carried over, e.g. β̂_k(T), ζ_k(T)
        trace = it.signal(loop, name)
        out[f"{name}_T"] = float(trace[-1]) if trace.size else NAN
    for name in loop.info.get("change_values", ()):  # e.g. ζ_k(T) − ζ_k(0)
        trace = it.signal(loop, name)
        out[f"change_{name}"] = float(trace[-1] - trace[0]) if trace.size else NAN
    for name in loop.info.get("peak_values", ()):  # e.g. NN weight norms
        trace = it.signal(loop, name)
        out[f"max_abs_{name}"] = peak(trace)
    floor = loop.info.get("eta_min", 0.0)
    layer = next((n for n in ("eta", "eta_1") if n in have), None)  # chapter 6: η_1, η_2 alike
    if layer and floor > 0.0:  # from when η(t) = eta_min, not the book's ε e^{−Kt}
        floored = it.signal(loop, layer) <= floor
        out["regularised_from"] = float(t[np.argmax(floored)]) if floored.any() else NAN
    for key, value in it.solver_stats.items():  # TR-BDF2's work: steps, rejected, rhs calls
        out[f"solver_{key}"] = value
    out["wall_s"] = it.wall_s
    return out


def theorem_bounds(loop: ClosedLoop) -> dict[str, float]:
    """Theorem 2.1: lim ∫ e_s² ≤ (1+m)² ε² / (2K), and the width factor m (Lemma 2.2)."""
    info = loop.info
    if not {"b", "epsilon", "K"} <= set(info):
        return {}
    m = m_of_b(info["b"])
    return {"m": m, "int_es2_limit_bound": (1.0 + m) ** 2 * info["epsilon"] ** 2 / (2 * info["K"])}
