"""Per-iteration metrics: the quantities the book's figures plot against the iteration."""

from __future__ import annotations

import re

import numpy as np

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


def components(have, base: str) -> list[str]:
    """The signal names ``base_1, base_2, ...`` of a vector signal (a MIMO scheme's), in order."""
    names = []
    while f"{base}_{len(names) + 1}" in have:
        names.append(f"{base}_{len(names) + 1}")
    return names


def _vector_metrics(loop: ClosedLoop, it: Iteration, t, have, out: dict) -> None:
    """Columns of MIMO schemes (chapter 6), for signals the scalar rules above do not name:
    ``int_s2`` = ∫‖s‖², ``int_es2`` = ∫‖e_s‖², ``int_z1_sq`` = ∫‖z1‖² (z1 = y − ŷ), ``max_abs_u``
    over the components u_i; ``int_e_q{i}_sq`` = ∫ e_qi² for each signal ``e_q{i}`` (joint
    tracking error q_i − q_id); ``min_sv_<X>`` = the smallest value of signal ``sv_min_<X>``
    over the iteration (e.g. the smallest singular value of the g-estimate)."""
    for base, col in (("s", "int_s2"), ("e_s", "int_es2"), ("z1", "int_z1_sq")):
        names = components(have, base)
        if base not in have and names:
            out[col] = integral(t, sum(it.signal(loop, n) ** 2 for n in names))
    names = components(have, "u")
    if "u" not in have and names:
        out["max_abs_u"] = max(peak(it.signal(loop, n)) for n in names)
    for name in loop.signals:
        if re.fullmatch(r"e_q\d+", name):
            out[f"int_{name}_sq"] = integral(t, it.signal(loop, name) ** 2)
    for name in loop.signals:
        if name.startswith("sv_min_"):
            trace = it.signal(loop, name)
            out[f"min_sv_{name[7:]}"] = float(np.min(trace)) if trace.size else NAN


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
    if "s" in have:
        out["int_s2"] = integral(t, it.signal(loop, "s") ** 2)
    if "e_s" in have:
        out["int_es2"] = integral(t, it.signal(loop, "e_s") ** 2)
    if "e1" in have:
        e1 = it.signal(loop, "e1")
        out["int_e1_sq"] = integral(t, e1**2)
        out["max_abs_e1"] = peak(e1)
        out["final_abs_e1"] = float(abs(e1[-1])) if e1.size else NAN
    if "z1" in have:  # observer error z1 = y − x̂1 (chapter 5: Fig. 5.9, 5.17)
        out["int_z1_sq"] = integral(t, it.signal(loop, "z1") ** 2)
    if "e_a" in have:  # filtered estimation error e_a of (5.90) (chapter 5.4)
        out["int_e_a_sq"] = integral(t, it.signal(loop, "e_a") ** 2)
    if "y_err" in have:  # true tracking error y − y_d where e1 is an estimate's error
        out["int_y_err_sq"] = integral(t, it.signal(loop, "y_err") ** 2)
    if "saturated" in have:  # 1 where the actuator saturates (|v| ≥ u_M), 0 elsewhere
        sat = it.signal(loop, "saturated")
        out["frac_saturated"] = float(np.mean(sat)) if sat.size else NAN
    for name in ("v", "u"):
        if name in have:
            out[f"max_abs_{name}"] = peak(it.signal(loop, name))
    if {"e_s", "eta"} <= have and "b" in loop.info:
        m = m_of_b(loop.info["b"])
        inside = np.abs(it.signal(loop, "e_s")) <= (1.0 + m) * it.signal(loop, "eta")
        out["es_bound_fraction"] = float(np.mean(inside)) if t.size else NAN
        out["es_bound_holds_until"] = (
            NAN if not t.size else float(t[np.argmin(inside)] if not inside.all() else t[-1])
        )
    _vector_metrics(loop, it, t, have, out)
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
