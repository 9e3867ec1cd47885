"""``ailc compare NAME laws=[book,p_type,pd_type,adaptive] [out=DIR] [key=value ...]``.

Runs one experiment (plant, actuator, reference, initial states, seed: everything but the law)
under each law and writes into one folder ``compare.md``/``.csv``/``.tex`` (per law and
iteration: ∫e1², ∫s² where the scheme has s, max|e1|, peak |v|, status) and
``compare_int_e1_sq.png``/``.pdf`` (∫e1² against the iteration, one line per law).

``book`` is the chapter's own AILC law (its default ``law``), ``adaptive`` the chapter's
adaptive-control baseline law file (``adaptive_chN``, run on the same experiment, not on the
book's baseline experiment number); any other name is a file of ``conf/law`` (or of
``DIR/law``). The other
overrides apply to every law, so they must be keys every law's config has (e.g. ``exp=2``,
``seed=3``, ``iterations=8``, ``x0=[0,1]``); ``user=DIR`` joins a folder of one's own components
as ``ailc run`` does (``laws=[book,my_law] user=DIR``: a law of one's own beside the book's).
Exit codes: 0 done (diverged laws are marked in the table), 2 bad usage or config (nothing is
simulated until every law's config passed).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

ADAPTIVE = {"chapter2": "adaptive_ch2", "chapter3": "adaptive_ch3", "chapter4": "adaptive_ch4",
            "chapter5": "adaptive_ch5"}  # fmt: skip
COLUMNS = ("int_e1_sq", "int_s2", "max_abs_e1", "max_abs_v")


def _fail(message: str) -> int:
    print(f"ailc: error: {message}", file=sys.stderr)
    return 2


def _parse(args: list[str]) -> tuple[str, list[str], Path | None, list[str]]:
    name, laws, out, rest = args[0], ["book", "p_type", "pd_type", "adaptive"], None, []
    for a in args[1:]:
        if a.startswith("laws="):
            text = a[len("laws=") :].strip()
            laws = [x.strip() for x in text.strip("[]").split(",") if x.strip()]
        elif a.startswith("out="):
            out = Path(a[len("out=") :])
        else:
            rest.append(a)
    return name, laws, out, rest


def law_overrides(name: str, law: str) -> list[str]:
    """The law override of ``law`` for experiment ``name`` (none for ``book``)."""
    if law == "book":
        return []
    if law == "adaptive":
        if name not in ADAPTIVE:
            raise KeyError(f"laws: experiment '{name}' has no adaptive baseline law")
        return [f"law={ADAPTIVE[name]}"]
    return [f"law={law}"]


def compare(name: str, laws: list[str], overrides: list[str], out: Path) -> list[dict]:
    """Run ``name`` under each law; write the table and the figure into ``out``; the rows."""
    from ailc_cli.running.experiment import build_loop, compose, iterate

    cfgs = {law: compose(name, [*overrides, *law_overrides(name, law)]) for law in laws}
    rows: list[dict] = []
    for law, cfg in cfgs.items():
        loop = build_loop(cfg)
        status = "complete"
        for it, m in iterate(cfg, loop):
            if it.status != 0:
                status = "diverged"
            row = {"law": law, "law_file": str(cfg.law.name), "k": m["k"]}
            for col in COLUMNS:
                row[col] = m.get(col, float("nan"))
            row["status"] = status if it.status else "complete"
            rows.append(row)
    write(out, name, rows)
    return rows


def write(out: Path, name: str, rows: list[dict]) -> None:
    import matplotlib.pyplot as plt

    from ailc_cli.records.figures import save
    from ailc_cli.records.tables import write_tables

    out.mkdir(parents=True, exist_ok=True)
    caption = f"{name}: per-iteration errors under each law (ailc compare)"
    write_tables(out, "compare", rows, caption)
    fig, ax = plt.subplots(layout="constrained")
    for law in dict.fromkeys(r["law"] for r in rows):
        mine = [r for r in rows if r["law"] == law]
        ks = [r["k"] for r in mine]
        vals = [r["int_e1_sq"] for r in mine]
        label = law if law == mine[0]["law_file"] else f"{law} ({mine[0]['law_file']})"
        ax.semilogy(ks, vals, marker="o", ms=3, lw=1.0, label=label)
    ax.set_xlabel("iteration k")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel(r"$\int_0^T e_1^2\,dt$")
    ax.set_title(f"{name}: AILC and classical ILC on the same experiment", fontsize=8)
    ax.legend(fontsize=7)
    save(fig, out / "compare_int_e1_sq")


def last_values(rows: list[dict], column: str = "int_e1_sq") -> dict[str, float]:
    """Each law's value of ``column`` at its last iteration."""
    out: dict[str, float] = {}
    for r in rows:
        out[r["law"]] = r[column]
    return out


def main(args: list[str]) -> int:
    from ailc_cli.config.checks import experiment_file
    from ailc_cli.errors import ConfigError

    if not args or args[0].startswith("-") or "=" in args[0]:
        usage = "ailc compare NAME laws=[book,p_type,pd_type,adaptive] [out=DIR] [key=value]"
        return _fail(f"ailc compare needs an experiment NAME first: {usage}")
    name, laws, out, rest = _parse(args)
    try:
        experiment_file(name, rest)
    except ConfigError as exc:
        return _fail(str(exc))
    if not laws or len(set(laws)) != len(laws):
        return _fail(f"laws: expected a list of distinct law names, got {laws}")
    out = out or Path("outputs") / "compare" / name
    from ailc_cli.config.jobs import as_hydra, check, with_user

    try:  # every law's config is checked before anything is simulated
        checked = [check(name, as_hydra(with_user(name, [*rest, *law_overrides(name, law)])),
                         multirun=False) for law in laws]  # fmt: skip
    except (ConfigError, KeyError) as exc:
        return _fail(str(exc).strip("'\""))
    from ailc_cli.running.experiment import check_room
    from ailc_cli.running.folder import COMPARE_MARKS, FolderError, check_path, own_output

    try:  # the outputs' folder is owned before anything is simulated
        check_path(out, "out")  # before the file system is asked about it
        existed = out.exists()
        lock = own_output(out, COMPARE_MARKS)
    except FolderError as exc:
        return _fail(str(exc))
    try:  # and every law's loop built (a module of one's own compiled, one step taken)
        for jobs in checked:
            check_room(jobs, 1, str(out))
    except ConfigError as exc:
        lock.release()
        if not existed:  # made for this comparison, still empty
            out.rmdir()
        return _fail(str(exc))
    try:
        rows = compare(name, laws, rest, out)
    finally:
        lock.release()
    for law, v in last_values(rows).items():
        print(f"  {law:<14} ∫e1² at k = {max(r['k'] for r in rows if r['law'] == law)}: "
              f"{v:.4g}" if math.isfinite(v) else f"  {law:<14} ∫e1²: nan")  # fmt: skip
    print(f"{out}/compare.md, .csv, .tex, compare_int_e1_sq.png, .pdf")
    return 0
