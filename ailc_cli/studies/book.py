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
from pathlib import Path

from omegaconf import DictConfig
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ailc_cli.config.checks import CONF_DIR
from ailc_cli.errors import ConfigError
from ailc_cli.interrupt import record_once
from ailc_cli.records.figures import FigureSpec, Run, draw, save
from ailc_cli.records.tables import (
    PipeConsole,
    print_table,
    to_markdown,
    write_atomic,
    write_tables,
)
from ailc_cli.records.traces import git_commit, versions
from ailc_cli.running.pool import Lost, Pool
from ailc_cli.studies.catalogue import Experiment, experiments
from ailc_cli.studies.claims import claims_markdown, evaluate_claims, first_and_last

# ---------------------------------------------------------------- running


def run_overrides(e: Experiment, extra: list[str]) -> list[str]:
    """The overrides of experiment ``e``'s run: the book's, what it saves, then ``extra``."""
    return [*e.overrides, *e.saving(), *extra]


def _run_one(exp_id: str, cfg: DictConfig, overrides: list[str], out: str) -> dict:
    """Worker: run one experiment (``cfg``: composed and checked by :func:`check_overrides`)
    into ``out/runs/<id>`` and draw its figures into ``out/figures``; never raises."""
    from ailc_cli.running.app import run_folder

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
            files = own_figures(next(e for e in experiments() if e.id == exp_id), Path(out))
        except Exception as exc:  # noqa: BLE001 - reported, not raised
            status, reason = "failed", f"figures: {type(exc).__name__}: {exc}"
    return {"id": exp_id, "status": status, "reason": reason, "wall_s": wall, "files": files,
            "figures_s": time.perf_counter() - start - wall}  # fmt: skip


def _pair_one(exp_id: str, out: str) -> list[str]:
    """Worker: the comparison figures of ``_book`` experiment ``exp_id`` and its partner."""
    return comparison_figures(next(e for e in experiments() if e.id == exp_id), Path(out))


def run_book(
    chapters: list[str] | None,
    out: Path,
    extra: list[str],
    cfgs: dict[str, DictConfig],
    pool: Pool,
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
            pool.submit(("run", e.id), _run_one, e.id, cfgs[e.id], overrides, str(out))

        def done(key: tuple[str, str], value) -> None:
            kind, exp_id = key
            if kind == "pair":  # the comparison figures of exp_id and its partner
                if isinstance(value, Lost):
                    results[exp_id].update(
                        status="failed", reason=f"comparison figures: its worker {value.why}"
                    )
                else:
                    results[exp_id]["files"] += value
                return
            r = value if not isinstance(value, Lost) else {
                "id": exp_id, "status": "failed", "reason": f"its worker {value.why}",
                "wall_s": 0.0, "files": [], "figures_s": 0.0}  # fmt: skip
            results[exp_id] = r
            bar.update(task, advance=1, last=f"{exp_id}: {r['status']}")
            if not console.is_terminal:
                print(f"[book] {exp_id}: {r['status']} {r['reason']} ({r['wall_s']:.1f} s)",
                      flush=True)  # fmt: skip
            book_id = _pair_ready(exp_id, results)
            if book_id:
                pool.submit(("pair", book_id), _pair_one, book_id, str(out))

        pool.run(done)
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
    from ailc_cli.engine.loop import steps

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


# ---------------------------------------------------------------- tables and figures


def _fmt_num(x: float) -> str:
    return f"{x:.4g}" if math.isfinite(x) else str(x)


def overview(out: Path, results: list[dict]) -> list[dict]:
    """One row per experiment: first and last of its metric, ratio, final max |e1|, bound."""
    rows = []
    by_id = {e.id: e for e in experiments()}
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
                first, last = first_and_last(run, e.metric)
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
                from ailc_cli.components.boundary_layer import m_of_b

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

    chapters, out, jobs, extra = None, Path("outputs/book"), 2, []
    known = sorted({_chapter_of(e) for e in experiments()}, key=int)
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
        elif key == "user":  # the book is the book's own components
            raise ConfigError("user: ailc book runs the book's own experiments and components; "
                              "a folder of one's own joins ailc run, compare and tune")  # fmt: skip
        elif eq:
            extra.append(a)
        else:
            raise ConfigError(f"book: unexpected argument {a!r} (expected key=value)")
    return chapters, out, jobs, extra


def _out_folder(value: str) -> Path:
    """``out=DIR``: a folder that exists, or can be made inside the nearest existing folder."""
    from ailc_cli.running.folder import FolderError, check_path

    if not value.strip():
        raise ConfigError("out: expected a folder, got ''")
    out = Path(value)
    try:
        check_path(out, "out")
    except FolderError as exc:
        raise ConfigError(str(exc)) from None
    existing = next(p for p in (out, *out.absolute().parents) if p.exists())
    if not existing.is_dir():
        raise ConfigError(f"out: {existing} exists and is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ConfigError(f"out: cannot write in {existing}")
    return out


def _selected(chapters: list[str] | None) -> list[Experiment]:
    return [e for e in experiments() if chapters is None or _chapter_of(e) in chapters]


def _check_one(exp_id: str, extra: list[str]) -> DictConfig:
    """Experiment ``exp_id`` with the book's overrides and ``extra``, composed and checked as
    ``ailc run`` composes and checks it (without Hydra's node); ConfigError names it."""
    from ailc_cli.config.jobs import as_hydra, check

    e = next(e for e in experiments() if e.id == exp_id)
    try:
        (job,) = check(e.config, as_hydra(run_overrides(e, extra)), multirun=False)
    except ConfigError as exc:
        raise ConfigError(f"{exc} (in experiment {e.id})") from None
    return job.cfg


def check_overrides(
    chapters: list[str] | None, extra: list[str], pool: Pool | None = None
) -> dict[str, DictConfig]:
    """Every selected experiment with the book's overrides passes ``ailc run``'s checks;
    returns each one's config by id, composed as a run composes it (without Hydra's node).
    With ``pool`` the experiments are checked in its workers at once; the error raised is
    that of the first failing experiment in the book's order, as without."""
    ids = [e.id for e in _selected(chapters)]
    if pool is None:
        return {i: _check_one(i, extra) for i in ids}
    for i in ids:
        pool.submit(i, _check_one, i, extra)
    checked: dict[str, object] = {}
    pool.run(checked.__setitem__)
    for i in ids:  # the first failing experiment in the book's order, as without a pool
        if isinstance(checked[i], Lost):
            lost = checked[i]
            raise lost.error or ConfigError(f"{i}: its worker {lost.why}")
    return checked


def _prepare() -> None:
    """Before the workers are forked: import and load what each of them would otherwise
    import or load on its own (the run and figure modules, numba's registries), and read the
    versions and the git commit once. Not scipy.signal (0.9 s): only §5.4's corrected
    experiments filter with it, and the worker that runs one imports it while the other works
    (the book 19.3 → 18.3 s, medians of three alternated runs)."""
    from numba.core.registry import cpu_target

    import ailc_cli.config.jobs  # noqa: F401
    import ailc_cli.running.app  # noqa: F401

    cpu_target.target_context.refresh()  # what numba loads before its first compiled call
    cpu_target.typing_context.refresh()
    versions()
    git_commit()


def _pool(jobs: int, n: int) -> Pool:
    """``min(jobs, n)`` workers (at least 1) of the worker pool, forked from this process
    once it has prepared them (:func:`_prepare`): no worker imports the modules or loads
    numba's registries again; each runs experiment after experiment (``reuse``), so the
    compiled loops it loaded serve the next experiment of the same scheme (the reduced book
    ``iterations=3``: 11-14 s, as with the ProcessPoolExecutor it replaced, against 24-25 s
    with a process per experiment). An interrupt
    reaches each running experiment as SIGTERM, which its run folder records (as a sweep's
    jobs do)."""
    _prepare()
    return Pool(min(jobs, n), started=record_once, reuse=True)


def main(args: list[str]) -> int:
    """``ailc book [chapters=[3,4]] [out=DIR] [jobs=N] [key=value ...]`` (other keys are
    overrides given to every experiment, e.g. ``iterations=2 dt=2e-3`` for a reduced book).
    Every argument is checked before anything runs or is written."""

    try:
        chapters, out, jobs, extra = parse_args(args)
    except ConfigError as exc:
        print(f"ailc: error: {exc}", file=sys.stderr)
        return 2
    from ailc_cli.running.folder import BOOK_MARKS, FolderError, own_output

    pool = _pool(jobs, len(_selected(chapters)))
    try:
        cfgs = check_overrides(chapters, extra, pool)
        lock = own_output(out, BOOK_MARKS)  # one book per folder, never inside another's
    except (ConfigError, FolderError) as exc:
        print(f"ailc: error: {exc}", file=sys.stderr)
        return 2
    try:
        return _book(chapters, out, extra, cfgs, pool)
    finally:
        lock.release()


def _book(chapters: list[str] | None, out: Path, extra: list[str], cfgs: dict,
          pool: Pool) -> int:  # fmt: skip
    """The book into ``out``, which :func:`main` owns, its configs checked."""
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
    print_table(PipeConsole(), timing, "the book's experiments (timing.md)")
    print(f"book: {out}/book.md ({total:.1f} s)")
    bad = [r for r in results if r["status"] != "complete"]
    return 1 if bad else 0
