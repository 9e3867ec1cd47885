"""``ailc book``: every experiment of chapters 2-6 as the book ran them, with its figures, the
paper tables and a claims report.

The experiments run in parallel in a process pool, each into ``OUT/runs/<id>`` through the same
run function as ``ailc run``. Tables and claims contain no wall times (those go to
``timing.md``), so two runs with the same seed give byte-identical tables and claims.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from omegaconf import DictConfig
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ailc_cli.config import CONF_DIR
from ailc_cli.figures import FigureSpec, Run, draw, save
from ailc_cli.tables import to_markdown, write_atomic, write_tables
from ailc_cli.traces import git_commit, versions


@dataclass
class Experiment:
    """One experiment of the book: a config, its overrides, and the figures its captions name."""

    id: str
    config: str
    overrides: list[str]
    chapter: str
    title: str
    metric: str
    figures: list[FigureSpec] = field(default_factory=list)

    def saving(self) -> list[str]:
        """The save overrides that keep just the traces its figures draw (tables and claims
        read the metrics, which every run keeps): the figures' signals at every grid point (a
        thinned line would not draw the same file), of the iterations they show (first: k = 1,
        last: −1, a joined figure: all); no trace file when every figure is a metric."""
        drawn = [f for f in self.figures if f.kind != "metric"]
        if not drawn:
            return ["save=metrics"]
        names = ",".join(sorted({n for f in drawn for n in f.names}))
        ks = sorted({1 if f.k == "first" else -1 for f in drawn}, reverse=True)
        joined = any(f.kind == "joined" for f in drawn)
        iterations = "null" if joined else f"[{','.join(map(str, ks))}]"
        return [f"save_signals=[{names}]", f"save_iterations={iterations}"]


def _fig(number, kind, names, caption, k="last", log=False) -> FigureSpec:
    return FigureSpec(number, kind, list(names), caption, k, log)


def _siso(nums, first_k, last_k, actuator, metric="int_s2", extra=()) -> list[FigureSpec]:
    """The pattern of chapters 2-4: y vs y_d and v, u at the first and last iteration, ∫s²."""
    y1, y2, a1, a2, m = nums
    return [
        _fig(
            y1, "signals", ["x1", "y_d"], f"System output y_k versus y_d (k = {first_k})", "first"
        ),
        _fig(y2, "signals", ["x1", "y_d"], f"System output y_k versus y_d (k = {last_k})"),
        _fig(
            a1,
            "signals",
            ["v", "u"],
            f"The input v_k and output u_k of {actuator} (k = {first_k})",
            "first",
        ),
        _fig(
            a2, "signals", ["v", "u"], f"The input v_k and output u_k of {actuator} (k = {last_k})"
        ),
        *extra,
        _fig(m, "metric", [metric], "∫s_k² dt versus the number of iterations", log=True),
    ]


def _observer53(nums, last_k=10) -> list[FigureSpec]:
    f = nums
    return [
        _fig(f[0], "signals", ["xh1", "y_d"], "x̂_1,k versus y_d (k = 1)", "first"),
        _fig(f[1], "signals", ["x1", "xh1"], "x_1,k versus x̂_1,k (k = 1)", "first"),
        _fig(
            f[2],
            "signals",
            ["v", "u"],
            "The input v_k and output u_k of saturation (k = 1)",
            "first",
        ),
        _fig(f[3], "signals", ["xh1", "y_d"], f"x̂_1,k versus y_d (k = {last_k})"),
        _fig(f[4], "signals", ["x1", "xh1"], f"x_1,k versus x̂_1,k (k = {last_k})"),
        _fig(
            f[5],
            "signals",
            ["v", "u"],
            f"The input v_k and output u_k of saturation (k = {last_k})",
        ),
        _fig(f[6], "metric", ["int_z1_sq"], "∫z_1,k² dt versus the number of iterations", log=True),
        _fig(f[7], "metric", ["int_s2"], "∫s_k² dt versus the number of iterations"),
    ]


def _error54(nums, last_k) -> list[FigureSpec]:
    f = nums
    return [
        _fig(f[0], "signals", ["x1", "y_d"], "x_1,k versus y_d (k = 1)", "first"),
        _fig(f[1], "signals", ["xh1", "y_d"], "x̂_1,k versus y_d (k = 1)", "first"),
        _fig(f[2], "signals", ["u"], "Control input u_k (k = 1)", "first"),
        _fig(f[3], "signals", ["x1", "y_d"], f"x_1,k versus y_d (k = {last_k})"),
        _fig(f[4], "signals", ["xh1", "y_d"], f"x̂_1,k versus y_d (k = {last_k})"),
        _fig(f[5], "signals", ["u"], f"Control input u_k (k = {last_k})"),
        _fig(f[6], "metric", ["int_z1_sq"], "∫z_1,k² dt versus the number of iterations", log=True),
    ]


def _manipulator() -> list[FigureSpec]:
    q = ["q_1", "yd_1", "q_2", "yd_2"]
    return [
        _fig("6.1", "signals", q, "q_1,k and q_2,k versus q_1d and q_2d (k = 1)", "first"),
        _fig("6.2", "signals", q, "q_1,k and q_2,k versus q_1d and q_2d (k = 10)"),
        _fig(
            "6.3", "metric", ["int_e_q1_sq"], "∫(q_1,k − q_1d)² dt versus the iterations", log=True
        ),
        _fig(
            "6.4", "metric", ["int_e_q2_sq"], "∫(q_2,k − q_2d)² dt versus the iterations", log=True
        ),
    ]


def catalogue() -> list[Experiment]:
    """Every simulation experiment of the book, in the book's order."""
    dz, bl = "dead-zone characteristic", "backlash-like hysteresis"
    zeta = lambda n: _fig(n, "joined", ["zeta"], "The curve of Nussbaum gain ζ")  # noqa: E731
    out = [
        Experiment(
            "ch2_exp1",
            "chapter2",
            ["exp=1"],
            "2",
            "§2.5.1 Experiment 1",
            "int_s2",
            _siso(["2.4", "2.5", "2.6", "2.7", "2.8"], 1, 10, dz),
        ),
        Experiment(
            "ch2_exp2",
            "chapter2",
            ["exp=2"],
            "2",
            "§2.5.1 Experiment 2",
            "int_s2",
            _siso(["2.9", "2.10", "2.11", "2.12", "2.13"], 1, 10, dz),
        ),
        Experiment(
            "ch2_exp3",
            "chapter2",
            ["exp=3"],
            "2",
            "§2.5.2 adaptive control",
            "int_s2",
            [
                _fig("2.14", "signals", ["x1", "y_d"], "The system output y_k versus y_d"),
                _fig("2.15", "signals", ["v", "u"], f"The input v_k and output u_k of {dz}"),
                _fig("2.16", "joined", ["s"], "The curve of tracking error s(t)"),
            ],
        ),
        Experiment(
            "ch3_exp1",
            "chapter3",
            ["exp=1"],
            "3",
            "§3.5.1 Experiment 1",
            "int_s2",
            _siso(["3.4", "3.5", "3.6", "3.7", "3.8"], 1, 5, dz),
        ),
        Experiment(
            "ch3_exp2",
            "chapter3",
            ["exp=2"],
            "3",
            "§3.5.1 Experiment 2",
            "int_s2",
            _siso(["3.9", "3.10", "3.11", "3.12", "3.13"], 1, 15, dz),
        ),
        Experiment(
            "ch3_exp3",
            "chapter3",
            ["exp=3"],
            "3",
            "§3.5.1 Experiment 3",
            "int_s2",
            [
                _fig(
                    "3.14",
                    "metric",
                    ["int_s2"],
                    "∫s_k² dt versus the iterations (Exp. 3)",
                    log=True,
                )
            ],
        ),
        Experiment(
            "ch3_exp4",
            "chapter3",
            ["exp=4"],
            "3",
            "§3.5.2 adaptive NN control",
            "int_s2",
            [
                _fig("3.15", "signals", ["x1", "y_d"], "System output y_k versus y_d"),
                _fig("3.16", "signals", ["v", "u"], "The input v_k and output u_k of dead-zone"),
            ],
        ),
        Experiment(
            "ch4_exp1",
            "chapter4",
            ["exp=1"],
            "4",
            "§4.5.1 Experiment 1",
            "int_s2",
            _siso(["4.3", "4.4", "4.5", "4.6", "4.8"], 1, 5, bl, extra=[zeta("4.7")]),
        ),
        Experiment(
            "ch4_exp2",
            "chapter4",
            ["exp=2"],
            "4",
            "§4.5.1 Experiment 2",
            "int_s2",
            _siso(["4.9", "4.10", "4.11", "4.12", "4.14"], 1, 10, bl, extra=[zeta("4.13")]),
        ),
        Experiment(
            "ch4_exp3",
            "chapter4",
            ["exp=3"],
            "4",
            "§4.5.1 Experiment 3",
            "int_s2",
            [_fig("4.15", "metric", ["int_s2"], "∫s_k² dt versus iterations (Exp. 3)", log=True)],
        ),
        Experiment(
            "ch4_exp4",
            "chapter4",
            ["exp=4"],
            "4",
            "§4.5.2 Nussbaum adaptive NN",
            "int_s2",
            [
                _fig("4.16", "signals", ["x1", "y_d"], "y_k versus y_d"),
                _fig("4.17", "signals", ["v", "u"], f"The input v_k and output u_k of {bl}"),
            ],
        ),
    ]
    for variant in ("book", "corrected"):
        v = [f"variant={variant}"]
        out += [
            Experiment(
                f"ch5_exp1_{variant}",
                "chapter5",
                ["exp=1", *v],
                "5.3",
                f"§5.3.4 Experiment 1 ({variant})",
                "int_z1_sq",
                _observer53(["5.3", "5.4", "5.5", "5.6", "5.7", "5.8", "5.9", "5.10"]),
            ),
            Experiment(
                f"ch5_exp2_{variant}",
                "chapter5",
                ["exp=2", *v],
                "5.3",
                f"§5.3.4 Experiment 2 ({variant})",
                "int_z1_sq",
                _observer53(["5.11", "5.12", "5.13", "5.14", "5.15", "5.16", "5.17", "5.18"]),
            ),
            Experiment(
                f"ch5_error_exp1_{variant}",
                "chapter5_error",
                ["exp=1", *v],
                "5.4",
                f"§5.4 Experiment 1 ({variant})",
                "int_z1_sq",
                _error54(["5.23", "5.24", "5.25", "5.26", "5.27", "5.28", "5.29"], 5),
            ),
            Experiment(
                f"ch5_error_exp2_{variant}",
                "chapter5_error",
                ["exp=2", *v],
                "5.4",
                f"§5.4 Experiment 2 ({variant})",
                "int_z1_sq",
                _error54(["5.30", "5.31", "5.32", "5.33", "5.34", "5.35", "5.36"], 10),
            ),
            Experiment(
                f"ch6_{variant}",
                "chapter6",
                [*v],
                "6",
                f"§6.5 ({variant})",
                "int_e_q1_sq",
                _manipulator(),
            ),
        ]
    out.insert(
        out.index(next(e for e in out if e.id == "ch5_exp2_corrected")) + 1,
        Experiment(
            "ch5_exp3",
            "chapter5",
            ["exp=3"],
            "5.3",
            "§5.3.4.2 σ-modification",
            "int_z1_sq",
            [
                _fig("5.19", "signals", ["xh1", "y_d"], "x̂_1,k versus y_d"),
                _fig("5.20", "signals", ["x1", "xh1"], "x_1,k versus x̂_1,k"),
                _fig("5.21", "signals", ["v", "u"], "The input v_k and output u_k of saturation"),
            ],
        ),
    )
    return out


# ---------------------------------------------------------------- running


def run_overrides(e: Experiment, extra: list[str]) -> list[str]:
    """The overrides of experiment ``e``'s run: the book's, what it saves, then ``extra``."""
    return [*e.overrides, *e.saving(), *extra]


def _run_one(exp_id: str, cfg: DictConfig, overrides: list[str], out: str) -> dict:
    """Worker: run one experiment (``cfg``: composed and checked by :func:`check_overrides`)
    into ``out/runs/<id>`` and draw its figures into ``out/figures``; never raises."""
    from ailc_cli.app import run_folder

    start = time.perf_counter()
    files: list[str] = []
    try:
        status, _, diverged = run_folder(cfg, Path(out) / "runs" / exp_id, overrides)
        reason = f"diverged at k = {diverged[0]}, t = {diverged[1]:.4g}" if diverged else ""
    except Exception as exc:  # noqa: BLE001 - reported, not raised: the others go on
        status, reason = "failed", f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
    wall = time.perf_counter() - start
    if status in ("complete", "diverged"):
        try:
            files = own_figures(next(e for e in catalogue() if e.id == exp_id), Path(out))
        except Exception as exc:  # noqa: BLE001 - reported, not raised
            status, reason = "failed", f"figures: {type(exc).__name__}: {exc}"
    return {"id": exp_id, "status": status, "reason": reason, "wall_s": wall, "files": files,
            "figures_s": time.perf_counter() - start - wall}  # fmt: skip


def _pair_one(exp_id: str, out: str) -> tuple[str, list[str]]:
    """Worker: the comparison figures of ``_book`` experiment ``exp_id`` and its partner."""
    return exp_id, comparison_figures(next(e for e in catalogue() if e.id == exp_id), Path(out))


def run_book(
    chapters: list[str] | None,
    out: Path,
    extra: list[str],
    cfgs: dict[str, DictConfig],
    pool: ProcessPoolExecutor,
) -> list[dict]:
    """Run the selected experiments (``cfgs``: their configs by id) in ``pool`` into
    ``out/runs``, and in the same pool each book-vs-corrected comparison once both of its
    experiments ran (its files follow the ``_book`` experiment's own); one progress bar."""
    selected = _selected(chapters)
    console = Console()
    results: dict[str, dict] = {}
    with Progress(
        TextColumn("book"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[last]}"),
        console=console,
        disable=not console.is_terminal,
    ) as bar:
        task = bar.add_task("book", total=len(selected), last="")
        runs, pairs = set(), set()
        for e in _order(selected, cfgs):
            if not (CONF_DIR / f"{e.config}.yaml").exists():
                results[e.id] = {
                    "id": e.id,
                    "status": "failed",
                    "wall_s": 0.0,
                    "reason": f"no config conf/{e.config}.yaml",
                    "files": [],
                    "figures_s": 0.0,
                }
                bar.update(task, advance=1)
                continue
            overrides = run_overrides(e, extra)
            runs.add(pool.submit(_run_one, e.id, cfgs[e.id], overrides, str(out)))
        while runs or pairs:
            done, _ = wait(runs | pairs, return_when=FIRST_COMPLETED)
            for future in done:
                if future in pairs:
                    pairs.discard(future)
                    exp_id, files = future.result()
                    results[exp_id]["files"] += files
                    continue
                runs.discard(future)
                r = future.result()
                results[r["id"]] = r
                bar.update(task, advance=1, last=f"{r['id']}: {r['status']}")
                if not console.is_terminal:
                    print(
                        f"[book] {r['id']}: {r['status']} {r['reason']} ({r['wall_s']:.1f} s)",
                        flush=True,
                    )
                book_id = _pair_ready(r["id"], results)
                if book_id:
                    pairs.add(pool.submit(_pair_one, book_id, str(out)))
    return [results[e.id] for e in selected]


def _partner(book_id: str) -> str:
    return book_id.replace("_book", "_corrected")


def _pair_ready(exp_id: str, results: dict[str, dict]) -> str | None:
    """The ``_book`` experiment whose comparison can be drawn now that ``exp_id`` ran: it is
    one of the pair, and both ran (complete or diverged)."""
    book_id = exp_id.replace("_corrected", "_book")
    ran = (results.get(i, {}).get("status") for i in (book_id, _partner(book_id)))
    ok = book_id.endswith("_book") and all(s in ("complete", "diverged") for s in ran)
    return book_id if ok else None


# Rough costs on this machine, warm: a grid step of a closed loop (measured 1-15 µs by
# chapter, 4 µs in chapters 3-5) and a figure drawn as PNG and PDF. They only order
# the work, so rough values do.
STEP_S = 4e-6
FIGURE_S = 0.2


def _cost(e: Experiment, cfg: DictConfig | None) -> float:
    """The estimated seconds of experiment ``e``: its grid steps and its figures."""
    from ailc_cli.engine import steps

    sim = 0.0 if cfg is None else cfg.iterations * steps(cfg.T, cfg.dt) * STEP_S
    return sim + len(e.figures) * FIGURE_S


def _order(selected: list[Experiment], cfgs: dict[str, DictConfig]) -> list[Experiment]:
    """The experiments in the order they are handed to the workers: the longest of each
    config first, so that with a cold JIT cache the workers compile different schemes at once
    rather than the same one twice; then the others, longest first (:func:`_cost`), so that
    the last to start are short and the workers end together (the results are reported in
    the book's order all the same)."""
    by_cost = sorted(selected, key=lambda e: -_cost(e, cfgs.get(e.id)))  # stable: book order
    first = {}
    for e in by_cost:
        first.setdefault(e.config, e)
    return [*first.values(), *(e for e in by_cost if first[e.config] is not e)]


def _chapter_of(e: Experiment) -> str:
    return e.chapter.split(".")[0]


# ---------------------------------------------------------------- claims


@dataclass
class Claim:
    id: str
    chapter: str
    text: str
    figure: str
    quantity: str
    check: Callable[[dict[str, Run]], tuple[bool, str]]
    needs: list[str]


def _last_first(run: Run, metric: str) -> tuple[float, float]:
    _, values = run.metric(metric)
    return float(values[0]), float(values[-1])


def falls(exp_id: str, metric: str, factor: float = 0.5, rebound: float | None = None):
    """``metric`` ends below ``factor`` × its first value; with ``rebound``, it also has not
    bounced back: the last value is within ``rebound`` × the smallest one (for the claims that
    an error decreases *along the iteration axis*, not just from the first to the last)."""

    def check(runs):
        k, values = runs[exp_id].metric(metric)
        first, last = float(values[0]), float(values[-1])
        if first == 0.0:
            return False, f"{metric} = 0 in every iteration"
        low = int(np.argmin(values))
        text = f"{metric}: {first:.4g} → {last:.4g} (×{last / first:.3g})"
        ok = last < factor * first
        if last > 2.0 * values[low]:
            text += f"; it was {values[low]:.4g} at k = {int(k[low])}"
        if rebound is not None:
            ok = ok and last <= rebound * values[low]
        return bool(ok), text

    return check, [exp_id]


def worse(base: str, ref: str, metric: str, factor: float = 5.0):
    def check(runs):
        b, r = _last_first(runs[base], metric)[1], _last_first(runs[ref], metric)[1]
        return (
            b > factor * r,
            f"{metric} at the last k: {b:.4g} (baseline) vs {r:.4g} (×{b / r:.3g})",
        )

    return check, [base, ref]


def lower(a: str, b: str, metric: str, only_slightly: bool = False):
    """``a`` ends below ``b`` at the same iteration (``only_slightly``: by less than ×2)."""

    def check(runs):
        ka, va = runs[a].metric(metric)
        kb, vb = runs[b].metric(metric)
        k = int(min(ka[-1], kb[-1]))
        x, y = float(va[k - 1]), float(vb[k - 1])
        ok = x < y and (not only_slightly or x > 0.5 * y)
        return ok, f"{metric} at k = {k}: {x:.4g} ({a}) vs {y:.4g} ({b}) (×{x / y:.3g})"

    return check, [a, b]


def settles(exp_id: str, signal: str = "zeta", factor: float = 0.1):
    """The change of ``signal`` over the last iteration is small against that over the first
    (metric ``change_<signal>``, its value at T minus at 0)."""

    def check(runs):
        first, last = _last_first(runs[exp_id], f"change_{signal}")
        change = [abs(first), abs(last)]
        ok = change[1] < factor * max(change[0], 1e-300)
        return ok, f"|Δζ| over iteration 1: {change[0]:.4g}; over the last: {change[1]:.4g}"

    return check, [exp_id]


def claims() -> list[Claim]:
    dec = "tracking errors decrease along the iteration axis"
    cl = [
        ("c2.1", "2", dec, "2.8", falls("ch2_exp1", "int_s2", 0.1, rebound=2.0)),
        (
            "c2.2",
            "2",
            "perfect tracking performance for more complicated desired trajectory",
            "2.13",
            falls("ch2_exp2", "int_s2", 0.1),
        ),
        (
            "c2.3",
            "2",
            "the adaptive controller is unable to achieve good tracking performance, "
            "and the tracking error exists all the time",
            "2.14-2.16",
            worse("ch2_exp3", "ch2_exp1", "int_s2", 10.0),
        ),
        (
            "c3.1",
            "3",
            "the tracking performance has been improved through four times of learning",
            "3.8",
            falls("ch3_exp1", "int_s2", 0.5),
        ),
        ("c3.2", "3", dec, "3.13", falls("ch3_exp2", "int_s2", 0.1, rebound=2.0)),
        (
            "c3.3",
            "3",
            "fast adaption may improve the convergence rate in terms of iteration times",
            "3.13-3.14",
            lower("ch3_exp3", "ch3_exp2", "int_s2"),
        ),
        (
            "c3.4",
            "3",
            "the adaptive NN controller performs much worse than the proposed approach",
            "3.15-3.16",
            worse("ch3_exp4", "ch3_exp2", "int_s2", 10.0),
        ),
        (
            "c4.1",
            "4",
            "the tracking performance has been improved through four times of learning",
            "4.8",
            falls("ch4_exp1", "int_s2", 0.5),
        ),
        (
            "c4.2",
            "4",
            "the Nussbaum gain tends to stability in the 1st iteration",
            "4.7",
            settles("ch4_exp1"),
        ),
        (
            "c4.3",
            "4",
            "the Nussbaum gain tends to stability in the 1st iteration",
            "4.13",
            settles("ch4_exp2"),
        ),
        ("c4.4", "4", dec, "4.14", falls("ch4_exp2", "int_s2", 0.5, rebound=2.0)),
        (
            "c4.5",
            "4",
            "larger design parameters can only decrease the index of tracking error slightly",
            "4.14-4.15",
            lower("ch4_exp3", "ch4_exp2", "int_s2", only_slightly=True),
        ),
        (
            "c4.6",
            "4",
            "traditional adaptive control can't achieve perfect tracking performance",
            "4.16-4.17",
            worse("ch4_exp4", "ch4_exp2", "int_s2", 5.0),
        ),
    ]
    for v in ("book", "corrected"):
        cl += [
            (
                f"c5.1-{v}",
                "5.3",
                "the control performance has been improved greatly in the tenth "
                "iteration (∫z1² falls)",
                "5.9",
                falls(f"ch5_exp1_{v}", "int_z1_sq", 0.5),
            ),
            (
                f"c5.2-{v}",
                "5.3",
                "∫s² falls along the iterations",
                "5.10",
                falls(f"ch5_exp1_{v}", "int_s2", 0.5, rebound=2.0),
            ),
            (
                f"c5.3-{v}",
                "5.3",
                "improved greatly for the more complicated trajectory (∫z1²)",
                "5.17",
                falls(f"ch5_exp2_{v}", "int_z1_sq", 0.5),
            ),
            (
                f"c5.4-{v}",
                "5.3",
                "traditional adaptive controller can't get good tracking "
                "performance; tracking error always exists periodically",
                "5.19-5.21",
                worse("ch5_exp3", f"ch5_exp2_{v}", "int_z1_sq", 5.0),
            ),
            (
                f"c5.5-{v}",
                "5.4",
                "the error observer based AILC learns (∫z1² falls)",
                "5.29",
                falls(f"ch5_error_exp1_{v}", "int_z1_sq", 0.5, rebound=2.0),
            ),
            (
                f"c5.6-{v}",
                "5.4",
                "good control effect for more complex desired reference trajectory (∫z1² falls)",
                "5.36",
                falls(f"ch5_error_exp2_{v}", "int_z1_sq", 0.5),
            ),
            (
                f"c6.1-{v}",
                "6",
                dec + " (joint 1)",
                "6.3",
                falls(f"ch6_{v}", "int_e_q1_sq", 0.1, rebound=2.0),
            ),
            (
                f"c6.2-{v}",
                "6",
                dec + " (joint 2)",
                "6.4",
                falls(f"ch6_{v}", "int_e_q2_sq", 0.1, rebound=2.0),
            ),
        ]
    return [
        Claim(i, c, t, f, (chk[0].__qualname__.split(".")[0]), chk[0], chk[1])
        for i, c, t, f, chk in cl
    ]


CLAIM_COLUMNS = ["id", "chapter", "claim", "figure", "test", "experiments", "measured", "verdict"]


def evaluate_claims(out: Path, results: dict[str, dict], chapters: list[str] | None) -> list[dict]:
    rows = []
    for c in claims():
        if chapters is not None and c.chapter.split(".")[0] not in chapters:
            continue
        missing = [e for e in c.needs if results.get(e, {}).get("status") not in ("complete",)]
        row = {
            "id": c.id,
            "chapter": c.chapter,
            "claim": c.text,
            "figure": c.figure,
            "test": c.quantity,
            "experiments": " ".join(c.needs),
        }
        if missing:
            reasons = "; ".join(
                f"{e}: {results.get(e, {}).get('status', 'not run')} "
                f"{results.get(e, {}).get('reason', '')}".strip()
                for e in missing
            )
            row.update(measured=reasons, verdict="not run")
        else:
            ok, measured = c.check({e: Run(out / "runs" / e) for e in c.needs})
            row.update(measured=measured, verdict="reproduced" if ok else "not reproduced")
        rows.append(row)
    return rows


def claims_markdown(rows: list[dict]) -> str:
    head = (
        "# Claims of the book's simulation sections, tested\n\n"
        "Each row: a claim in the book's words, the figure it refers to, the test and its "
        "experiments, what our run measured, and whether it reproduces the claim.\n\n"
        "Tests: *falls* — the metric's last value is below a factor (0.1 or 0.5) of its first; "
        "for the claims that errors decrease *along the iteration axis* (or that a scheme "
        "learns) also within 2× of its smallest value, so that an error which falls and grows "
        'back is not counted ("it was … at k = …" names the smallest); *worse* — the '
        "baseline's last value is above a factor (5 or 10) of the AILC's; *lower* — one "
        "experiment ends below the other at the same k (*only slightly*: by less than ×2); "
        "*settles* — the change of ζ over the last iteration is below 0.1 × its change over "
        "the first.\n\n"
    )
    return head + to_markdown(rows, CLAIM_COLUMNS)


def parse_claims(text: str) -> list[dict]:
    """Read back the table that :func:`claims_markdown` writes."""
    lines = [ln for ln in text.splitlines() if ln.startswith("|")]
    keys = [k.strip() for k in lines[0].strip("|").split("|")]
    rows = []
    for line in lines[2:]:
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]
        rows.append(dict(zip(keys, cells, strict=True)))
    return rows


# ---------------------------------------------------------------- tables and figures


def _fmt_num(x: float) -> str:
    return f"{x:.4g}" if math.isfinite(x) else str(x)


def overview(out: Path, results: list[dict]) -> list[dict]:
    """One row per experiment: first and last of its metric, ratio, final max |e1|, bound."""
    rows = []
    by_id = {e.id: e for e in catalogue()}
    for r in results:
        e = by_id[r["id"]]
        row = {
            "experiment": e.id,
            "section": e.title,
            "figures": _figures(e),
            "status": r["status"],
            "metric": e.metric,
        }
        folder = out / "runs" / e.id
        if (folder / "summary.csv").exists():
            run = Run(folder)
            if e.metric in run.rows[0]:
                first, last = _last_first(run, e.metric)
                ratio = last / first if first else float("nan")
                row.update(
                    iterations=len(run.rows),
                    first=_fmt_num(first),
                    last=_fmt_num(last),
                    ratio=_fmt_num(ratio),
                )
            if "max_abs_e1" in run.rows[0]:
                row["final_max_abs_e1"] = _fmt_num(float(run.rows[-1]["max_abs_e1"]))
            bound = json.loads((folder / "run.json").read_text()).get("info", {})
            if {"b", "epsilon", "K"} <= set(bound):
                from ailc_cli.boundary_layer import m_of_b

                m = m_of_b(bound["b"])
                row["theorem_bound"] = _fmt_num(
                    (1 + m) ** 2 * bound["epsilon"] ** 2 / (2 * bound["K"])
                )
        rows.append(row)
    keys = [
        "experiment",
        "section",
        "figures",
        "status",
        "metric",
        "iterations",
        "first",
        "last",
        "ratio",
        "final_max_abs_e1",
        "theorem_bound",
    ]
    return [{k: row.get(k, "") for k in keys} for row in rows]


def _figures(e: Experiment) -> str:
    nums = [f.number for f in e.figures]
    return f"{nums[0]}-{nums[-1]}" if len(nums) > 1 else (nums[0] if nums else "")


def experiment_tables(out: Path, results: list[dict]) -> None:
    for r in results:
        summary = out / "runs" / r["id"] / "summary.csv"
        if summary.exists():
            rows = [
                {k: v for k, v in row.items() if k != "wall_s"} for row in Run(summary.parent).rows
            ]
            write_tables(out / "tables", r["id"], rows, f"Per-iteration metrics of {r['id']}")


def own_figures(e: Experiment, out: Path) -> list[str]:
    """The book's figures of experiment ``e`` from its run folder, as paths relative to ``out``.
    A figure whose signals the run lacks is an error, not a silent gap."""
    run = Run(out / "runs" / e.id)
    files: list[str] = []
    for spec in e.figures:
        missing = [n for n in spec.names if not run.has(n)]
        if missing:
            raise KeyError(f"{e.id}: Fig. {spec.number} needs {sorted(missing)}, not in the run")
        stem = out / "figures" / f"fig{spec.number.replace('.', '-')}_{e.id}"
        title = f"Fig. {spec.number} — {spec.caption} — {e.title}"
        files += [str(p.relative_to(out)) for p in save(draw(spec, run, title), stem)]
    return files


def comparison_figures(e: Experiment, out: Path) -> list[str]:
    """Chapters 5 and 6: each metric figure of ``_book`` experiment ``e`` with its
    ``_corrected`` partner's, side by side (both ran), as paths relative to ``out``."""
    files: list[str] = []
    for spec in e.figures:
        if spec.kind != "metric":
            continue
        runs = {"book": out / "runs" / e.id, "corrected": out / "runs" / _partner(e.id)}
        both = FigureSpec(spec.number, "metric", spec.names, spec.caption, log=spec.log,
                          runs=runs)  # fmt: skip
        number = spec.number.replace(".", "-")
        stem = out / "figures" / f"fig{number}_{e.id[:-5]}_book_vs_corrected"
        title = f"Fig. {spec.number} — {spec.caption} — {e.title} vs corrected"
        files += [str(p.relative_to(out)) for p in save(draw(both, None, title), stem)]
    return files


def index(out: Path, results: list[dict], claim_rows: list[dict], files: dict, seed) -> str:
    lines = [
        "# The book, reproduced",
        "",
        f"- seed: {seed}",
        f"- git commit: {git_commit()}",
        f"- versions: {json.dumps(versions(), sort_keys=True)}",
        "",
        "## Experiments",
        "",
        "| experiment | status | reason | tables | figures |",
        "|---|---|---|---|---|",
    ]
    for r in results:
        figs = " ".join(
            f"[{Path(f).stem}]({f})" for f in files.get(r["id"], []) if f.endswith(".png")
        )
        table = f"[md](tables/{r['id']}.md)" if (out / "tables" / f"{r['id']}.md").exists() else ""
        lines.append(f"| {r['id']} | {r['status']} | {r['reason']} | {table} | {figs} |")
    verdicts = [row["verdict"] for row in claim_rows]
    lines += [
        "",
        "## Claims",
        "",
        f"[claims.md](claims.md): {verdicts.count('reproduced')} reproduced, "
        f"{verdicts.count('not reproduced')} not reproduced, {verdicts.count('not run')} "
        "not run.",
        "",
        "Overview: [overview.md](tables/overview.md), "
        "[csv](tables/overview.csv), [LaTeX](tables/overview.tex); wall times: "
        "[timing.md](timing.md).",
        "",
    ]
    return "\n".join(lines)


def parse_args(args: list[str]) -> tuple[list[str] | None, Path, int, list[str]]:
    """(chapters, out, jobs, overrides) of ``ailc book`` arguments; ConfigError names a bad one."""
    from ailc_cli.config import ConfigError

    chapters, out, jobs, extra = None, Path("outputs/book"), 2, []
    known = sorted({_chapter_of(e) for e in catalogue()}, key=int)
    for a in args:
        key, eq, value = a.partition("=")
        if key == "chapters":
            chapters = [c.strip() for c in value.strip("[]").split(",") if c.strip()]
            if not chapters or not set(chapters) <= set(known):
                raise ConfigError(f"chapters: expected some of {known}, got {value!r}")
        elif key == "out":
            out = _out_folder(value)
        elif key == "jobs":
            if not re.fullmatch(r"[0-9]+", value) or int(value) < 1:
                raise ConfigError(f"jobs: expected a whole number ≥ 1 (worker processes), "
                                  f"got {value!r}")  # fmt: skip
            jobs = int(value)
        elif eq:
            extra.append(a)
        else:
            raise ConfigError(f"book: unexpected argument {a!r} (expected key=value)")
    return chapters, out, jobs, extra


def _out_folder(value: str) -> Path:
    """``out=DIR``: a folder that exists, or can be made inside the nearest existing folder."""
    from ailc_cli.config import ConfigError

    if not value.strip():
        raise ConfigError("out: expected a folder, got ''")
    out = Path(value)
    existing = next(p for p in (out, *out.absolute().parents) if p.exists())
    if not existing.is_dir():
        raise ConfigError(f"out: {existing} exists and is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ConfigError(f"out: cannot write in {existing}")
    return out


def _selected(chapters: list[str] | None) -> list[Experiment]:
    return [e for e in catalogue() if chapters is None or _chapter_of(e) in chapters]


def _check_one(exp_id: str, extra: list[str]) -> DictConfig:
    """Experiment ``exp_id`` with the book's overrides and ``extra``, composed and checked as
    ``ailc run`` composes and checks it (without Hydra's node); ConfigError names it."""
    from ailc_cli.config import ConfigError
    from ailc_cli.jobs import check, quote_exp

    e = next(e for e in catalogue() if e.id == exp_id)
    try:
        (job,) = check(e.config, quote_exp(run_overrides(e, extra)), multirun=False)
    except ConfigError as exc:
        raise ConfigError(f"{exc} (in experiment {e.id})") from None
    return job.cfg


def check_overrides(
    chapters: list[str] | None, extra: list[str], pool: ProcessPoolExecutor | None = None
) -> dict[str, DictConfig]:
    """Every selected experiment with the book's overrides passes ``ailc run``'s checks;
    returns each one's config by id, composed as a run composes it (without Hydra's node).
    With ``pool`` the experiments are checked in its workers at once; the error raised is
    that of the first failing experiment in the book's order, as without."""
    os.environ.setdefault("AILC_CONF_DIR", str(CONF_DIR))
    ids = [e.id for e in _selected(chapters)]
    if pool is None:
        return {i: _check_one(i, extra) for i in ids}
    futures = {i: pool.submit(_check_one, i, extra) for i in ids}
    return {i: f.result() for i, f in futures.items()}


def _prepare() -> None:
    """Before the workers are forked: import and load what each of them would otherwise
    import or load on its own (the run and figure modules, numba's registries, scipy.signal
    for §5.4's Q-filter), and read the versions and the git commit once."""
    import scipy.signal  # noqa: F401 - imported lazily where it is used
    from numba.core.registry import cpu_target

    import ailc_cli.app  # noqa: F401
    import ailc_cli.cli  # noqa: F401

    cpu_target.target_context.refresh()  # what numba loads before its first compiled call
    cpu_target.typing_context.refresh()
    versions()
    git_commit()


def _worker_started(parent: int) -> None:
    """A forked worker: the signal handlers of a new process (SIGTERM ends it, SIGINT raises
    KeyboardInterrupt), as the spawned workers had, not the book process's; end when the book's
    process dies; an interrupt pending there when it forked is not this worker's."""
    import signal

    from ailc_cli.interrupt import handled
    from hydra_plugins.ailc_launcher.ailc_launcher import end_with_parent

    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    end_with_parent(parent)
    handled()


def _pool(jobs: int, n: int) -> ProcessPoolExecutor:
    """``min(jobs, n)`` worker processes (at least 1), forked from this process once it has
    prepared them (:func:`_prepare`): no worker imports the modules or loads numba's
    registries again. The workers are forked at the first submit, before any thread of this
    process (the progress bar's, the pool's own) starts."""
    _prepare()
    return ProcessPoolExecutor(max_workers=max(1, min(jobs, n)), mp_context=get_context("fork"),
                               initializer=_worker_started, initargs=(os.getpid(),))  # fmt: skip


def main(args: list[str]) -> int:
    """``ailc book [chapters=[3,4]] [out=DIR] [jobs=N] [key=value ...]`` (other keys are
    overrides given to every experiment, e.g. ``iterations=2 dt=2e-3`` for a reduced book).
    Every argument is checked before anything runs or is written."""
    from ailc_cli.config import ConfigError

    try:
        chapters, out, jobs, extra = parse_args(args)
    except ConfigError as exc:
        print(f"ailc: error: {exc}", file=sys.stderr)
        return 2
    with _pool(jobs, len(_selected(chapters))) as pool:
        try:
            cfgs = check_overrides(chapters, extra, pool)
        except ConfigError as exc:
            pool.shutdown(cancel_futures=True)
            print(f"ailc: error: {exc}", file=sys.stderr)
            return 2
        start = time.perf_counter()
        results = run_book(chapters, out, extra, cfgs, pool)
    by_id = {r["id"]: r for r in results}
    claim_rows = evaluate_claims(out, by_id, chapters)
    write_atomic(out / "claims.md", claims_markdown(claim_rows))
    experiment_tables(out, results)
    write_tables(out / "tables", "overview", overview(out, results), "The book's experiments")
    files = {r["id"]: list(r["files"]) for r in results}
    total = time.perf_counter() - start
    timing = [
        {
            "experiment": r["id"],
            "status": r["status"],
            "wall_s": f"{r['wall_s']:.2f}",
            "figures_s": f"{r['figures_s']:.2f}",
        }
        for r in results
    ] + [{"experiment": "total", "status": "", "wall_s": f"{total:.2f}", "figures_s": ""}]
    write_atomic(out / "timing.md", to_markdown(timing))
    seed = next((a.split("=", 1)[1] for a in extra if a.startswith("seed=")), "0 (default)")
    write_atomic(out / "book.md", index(out, results, claim_rows, files, seed))
    Console().print(to_markdown(timing))
    print(f"book: {out}/book.md ({total:.1f} s)")
    bad = [r for r in results if r["status"] != "complete"]
    return 1 if bad else 0
