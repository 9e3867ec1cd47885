"""The ``ailc`` command.

``ailc run NAME [-m] [overrides...]`` composes ``conf/NAME.yaml`` with Hydra overrides and runs
it (``-m``: a multirun sweep through Hydra's launcher). Every job of the run is composed and
checked first; a bad key or value stops everything with exit code 2 before any simulation.
``ailc list`` shows the experiments and config groups; ``ailc lmi`` solves an observer LMI.

Exit codes: 0 done; 1 a job failed; 2 bad usage or config; 3 a simulation diverged.
"""

from __future__ import annotations

import itertools
import os
import re
import sys

from ailc_cli.config import CONF_DIR, ConfigError, experiments, validate

USAGE = """usage: ailc run NAME [-m] [key=value ...]   run an experiment (-m: a sweep)
       ailc list                             the experiments and config groups
       ailc lmi chapter5|chapter6 [key=value]  solve and verify the observer LMI (5.11)/(6.10)
       ailc book [chapters=[2,3]] [out=DIR] [jobs=N] [key=value]  every experiment of the book
       ailc plot RUN_FOLDER                  the figures of a run
       ailc table FOLDER                     Markdown, CSV and LaTeX tables of a run or sweep
       ailc compare NAME laws=[book,p_type,...] [out=DIR] [key=value]  one experiment, many laws"""

MAX_CHECKED_JOBS = 512


def _fail(message: str) -> None:
    print(f"ailc: error: {message}", file=sys.stderr)
    sys.exit(2)


def quote_exp(overrides: list[str]) -> list[str]:
    """``exp=2`` selects config group ``exp`` option ``2``; Hydra needs a string there."""
    out = []
    for o in overrides:
        m = re.fullmatch(r"exp=([0-9][0-9,]*)", o)
        out.append("exp=" + ",".join(f"'{v}'" for v in m.group(1).split(",")) if m else o)
    return out


def _groups(name: str) -> set[str]:
    return {p.name for p in CONF_DIR.iterdir() if p.is_dir() and p.name != name} | {"exp"}


def _combinations(overrides: list[str], multirun: bool) -> list[list[str]]:
    """Every job's override list (a sweep expanded as Hydra's basic sweeper does)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    choices = []
    for o in parsed:
        key = o.get_key_element()
        if o.is_sweep_override():
            if not multirun:
                raise ConfigError(f"{key}: a sweep ({o.input_line}) needs -m")
            values = list(o.sweep_string_iterator())
        else:
            values = [o.get_value_element_as_str()]
        choices.append([f"{key}={v}" for v in values])
    return [list(c) for c in itertools.islice(itertools.product(*choices), MAX_CHECKED_JOBS)]


def check(name: str, overrides: list[str], multirun: bool) -> None:
    """Compose and validate every job of the run; raise ConfigError on the first bad one."""
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    groups = _groups(name)
    try:
        jobs = _combinations(overrides, multirun)
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            for job in jobs:
                chosen = [o for o in job if re.split(r"[=@]", o.lstrip("+~"))[0].split("/")[0]
                          in groups]  # fmt: skip
                cfg = compose(name, overrides=job)
                defaults = compose(name, overrides=chosen)
                validate(cfg, defaults)
    except ConfigError:
        raise
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        raise ConfigError(_explain(name, exc)) from None


def _explain(name: str, exc: Exception) -> str:
    text = str(exc).strip()
    m = re.search(r"Could not override '([^']+)'", text)
    if m:
        return f"{m.group(1)}: unknown key for {name} (see `ailc list` and conf/{name}.yaml)"
    m = re.search(r"Could not find '([^']+)'", text)
    if m:
        group = m.group(1).split("/")[0]
        options = re.findall(r"^\t(\S+)$", text, flags=re.M)
        return f"{group}: no option '{m.group(1).split('/')[-1]}' for {name}; " \
               f"available: {', '.join(options) or 'none'}"  # fmt: skip
    return text.splitlines()[0] if text else type(exc).__name__


def _run(args: list[str]) -> int:
    multirun = any(a in ("-m", "--multirun") for a in args)
    rest = [a for a in args if a not in ("-m", "--multirun")]
    if not rest or rest[0].startswith("-") or "=" in rest[0]:
        _fail("ailc run needs an experiment NAME first\n" + USAGE)
    name, overrides = rest[0], quote_exp(rest[1:])
    known = experiments()
    if name not in known:
        _fail(f"unknown experiment '{name}'; available: {', '.join(known)}")
    os.environ.setdefault("AILC_CONF_DIR", str(CONF_DIR))
    try:
        check(name, overrides, multirun)
    except ConfigError as exc:
        _fail(str(exc))

    import hydra

    from ailc_cli import app

    @hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name=name)
    def hydra_main(cfg) -> None:
        app.run_job(cfg)

    sys.argv = ["ailc", *(["--multirun"] if multirun else []), *overrides]
    hydra_main()
    if "diverged" in app.STATUSES:
        return 3
    if "failed" in app.STATUSES or not app.STATUSES:
        return 1
    return 0


def _list() -> int:
    print("experiments (ailc run NAME exp=N):")
    for name, exps in experiments().items():
        own = [f"exp = {', '.join(exps) or '(one experiment)'}"]
        for group in sorted(
            p for p in (CONF_DIR / name).glob("*") if p.is_dir() and p.name != "exp"
        ):
            own.append(f"{group.name} = {', '.join(sorted(q.stem for q in group.glob('*.yaml')))}")
        print(f"  {name:<16} {'   '.join(own)}")
    print("config groups (key=option):")
    for group in sorted(p for p in CONF_DIR.iterdir() if p.is_dir() and p.name != "hydra"):
        if (group.parent / f"{group.name}.yaml").exists():
            continue
        options = sorted(p.stem for p in group.glob("*.yaml"))
        print(f"  {group.name:<16} {', '.join(options)}")
    print("launchers: hydra/launcher=basic (default), hydra/launcher=joblib (parallel)")
    return 0


def _plot_or_table(command: str, rest: list[str]) -> int:
    from pathlib import Path

    if len(rest) != 1 or not Path(rest[0]).is_dir():
        _fail(f"ailc {command} needs one existing folder, got {rest}")
    folder = Path(rest[0])
    if command == "plot":
        from ailc_cli.figures import plot_run

        if not (folder / "traces.h5").exists():
            _fail(f"{folder}: no traces.h5 (not a finished run folder)")
        files = plot_run(folder)
        print(f"{len(files)} files in {folder / 'figures'}")
        return 0
    from ailc_cli.book import write_tables
    from ailc_cli.tables import read_csv

    for stem in ("sweep_summary", "summary"):
        if (folder / f"{stem}.csv").exists():
            write_tables(folder / "tables", stem, read_csv(folder / f"{stem}.csv"), str(folder))
            print(f"{folder / 'tables'}/{stem}.md, .csv, .tex")
            return 0
    _fail(f"{folder}: no summary.csv or sweep_summary.csv")
    return 2


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    if not args or args[0] in ("-h", "--help", "help"):
        print(USAGE)
        sys.exit(0 if args else 2)
    command, rest = args[0], args[1:]
    if command == "run":
        sys.exit(_run(rest))
    if command == "list":
        sys.exit(_list())
    if command == "lmi":
        from ailc_cli import lmi

        sys.exit(lmi.main(rest))
    if command == "book":
        from ailc_cli import book

        sys.exit(book.main(rest))
    if command in ("plot", "table"):
        sys.exit(_plot_or_table(command, rest))
    if command == "compare":
        from ailc_cli import compare

        sys.exit(compare.main(rest))
    _fail(f"unknown command '{command}'\n{USAGE}")
