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
from pathlib import Path

from ailc_cli.config import CONF_DIR, ConfigError, experiments, validate
from ailc_cli.interrupt import catch_signals, exit_code, signal_name, silence_stdout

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


def _take_replace(overrides: list[str]) -> tuple[bool, list[str]]:
    """``replace=true|false``: ailc's own option (a finished run folder is replaced as a whole),
    taken out of the overrides before Hydra sees them."""
    replace, rest = False, []
    for o in overrides:
        if o.split("=", 1)[0] == "replace":
            value = o.split("=", 1)[1].lower() if "=" in o else ""
            if value not in ("true", "false"):
                raise ConfigError(f"replace: expected true or false, got {value!r}")
            replace = value == "true"
        else:
            rest.append(o)
    return replace, rest


def output_folder(name: str, overrides: list[str], multirun: bool) -> tuple[str, str]:
    """(key, folder): ``hydra.run.dir`` or ``hydra.sweep.dir`` as this run resolves it."""
    from hydra import compose, initialize_config_dir
    from hydra.core.utils import setup_globals
    from omegaconf import OmegaConf

    key = "hydra.sweep.dir" if multirun else "hydra.run.dir"
    setup_globals()  # the ${now:...} resolver
    ours = [o for o in overrides if _is_hydra(o)]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(name, overrides=ours, return_hydra_config=True)
    value = OmegaConf.select(cfg, key)
    return key, "" if value is None else str(value)


def _size(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return ""


def _available_memory() -> int:
    with open("/proc/meminfo") as f:
        info = dict(line.split(":", 1) for line in f)
    return int(info["MemAvailable"].split()[0]) * 1024


def check_room(name: str, jobs: list[list[str]], folder: str) -> None:
    """Refuse a run whose traces cannot fit on the disk under ``folder`` (all jobs together)
    or in memory (one job), before anything is written. The message names dt, T, iterations
    and the size."""
    import shutil

    from hydra import compose, initialize_config_dir
    from omegaconf import DictConfig, ListConfig, OmegaConf

    from ailc_cli.experiment import build_loop, footprint
    from ailc_cli.traces import SPARE_BYTES

    loops: dict[str, object] = {}  # a loop's signals do not depend on top-level numbers
    disk = 0
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        for job in jobs:
            cfg = compose(name, overrides=job)
            kept = {k: v for k, v in cfg.items() if isinstance(v, DictConfig | ListConfig | str)}
            shape = OmegaConf.to_yaml(kept)
            if shape not in loops:
                loops[shape] = build_loop(cfg)
            on_disk, in_memory = footprint(cfg, loops[shape])
            disk += on_disk
            what = f"dt = {cfg.dt}, T = {cfg.T} and {cfg.iterations} iterations"
            key = next((k for k in ("dt", "T", "iterations") if any(
                o.startswith(f"{k}=") for o in job)), "dt")  # fmt: skip
            if in_memory > _available_memory():
                raise ConfigError(f"{key}: one iteration of {what} needs {_size(in_memory)} of "
                                  f"memory, more than the {_size(_available_memory())} "
                                  "available")  # fmt: skip
    place = Path(os.path.abspath(folder))
    while not place.exists():
        place = place.parent
    free = shutil.disk_usage(place).free
    if disk + SPARE_BYTES > free:
        jobs_text = f" ({len(jobs)} jobs)" if len(jobs) > 1 else ""
        raise ConfigError(f"{key}: the traces of {what}{jobs_text} take {_size(disk)}, more "
                          f"than the {_size(free)} free on the disk of {place}")  # fmt: skip


def _quote(path: str) -> str:
    return "'" + path.replace("'", "\\'") + "'"


def _is_hydra(override: str) -> bool:
    return override.lstrip("+~").startswith(("hydra.", "hydra/"))


def _task(overrides: list[str]) -> list[str]:
    """The overrides of the task, without Hydra's own."""
    return [o for o in overrides if not _is_hydra(o)]


def sweep_jobs(overrides: list[str]) -> list[list[str]]:
    """The task overrides of every job of a sweep, in the order of Hydra's basic sweeper (one
    entry per key, the last value given for a key winning; ``hydra`` overrides left out)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    by_key: dict[str, list[str]] = {}
    for o in OverridesParser.create().parse_overrides(overrides):
        key = o.get_key_element()
        if _is_hydra(key):
            continue
        if o.is_sweep_override():
            by_key[key] = [f"{key}={v}" for v in o.sweep_string_iterator()]
        else:
            by_key[key] = [f"{key}={o.get_value_element_as_str()}"]
    return [list(job) for job in itertools.product(*by_key.values())]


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
    from ailc_cli.folder import FolderError, claim

    try:
        replace, overrides = _take_replace(overrides)
        check(name, overrides, multirun)
        key, folder = output_folder(name, overrides, multirun)
        jobs = sweep_jobs(overrides) if multirun else [_task(overrides)]
        check_room(name, jobs, folder)
        folder = os.path.abspath(folder) if folder.strip() else folder
        lock = claim(folder, key, replace)
    except (ConfigError, FolderError) as exc:
        _fail(str(exc))
    overrides = [o for o in overrides if not o.startswith(key + "=")]
    overrides.append(f"{key}={_quote(folder)}")

    import hydra

    from ailc_cli import app

    @hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name=name)
    def hydra_main(cfg) -> None:
        return app.run_job(cfg)

    sys.argv = ["ailc", *(["--multirun"] if multirun else []), *overrides]
    os.environ["HYDRA_FULL_ERROR"] = "1"  # an error reaches this function, told in one line
    statuses = app.FINISHED
    try:
        hydra_main()
    except KeyboardInterrupt as exc:
        print(f"ailc: interrupted ({signal_name(exc)}); {folder} records it", file=sys.stderr)
        return exit_code(exc)
    except Exception as exc:  # noqa: BLE001 - Hydra's own errors (HYDRA_FULL_ERROR below)
        print(f"ailc: error: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
        statuses = [*statuses, "failed"]
    finally:
        if multirun:
            statuses = app.sweep_summary(Path(folder), jobs)
        lock.release()
    if any(s != "complete" and s != "diverged" for s in statuses) or not statuses:
        return 1
    return 3 if "diverged" in statuses else 0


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


def _dispatch(args: list[str]) -> int:
    if not args or args[0] in ("-h", "--help", "help"):
        print(USAGE)
        return 0 if args else 2
    command, rest = args[0], args[1:]
    if command == "run":
        return _run(rest)
    if command == "list":
        return _list()
    if command == "lmi":
        from ailc_cli import lmi

        return lmi.main(rest)
    if command == "book":
        from ailc_cli import book

        return book.main(rest)
    if command in ("plot", "table"):
        return _plot_or_table(command, rest)
    if command == "compare":
        from ailc_cli import compare

        return compare.main(rest)
    _fail(f"unknown command '{command}'\n{USAGE}")
    return 2


def main(argv: list[str] | None = None) -> None:
    """``ailc``: exits with the command's code. A closed output pipe (``| head``) does not
    change it; SIGINT exits 130 and SIGTERM 143 with one line, never a traceback."""
    catch_signals()
    try:
        code = _dispatch(sys.argv[1:] if argv is None else argv)
        sys.stdout.flush()
    except BrokenPipeError:
        silence_stdout()
        code = 0
    except KeyboardInterrupt as exc:
        print(f"ailc: interrupted ({signal_name(exc)})", file=sys.stderr)
        code = exit_code(exc)
    traces = sys.modules.get("ailc_cli.traces")
    if traces is not None and traces.hdf5_failed():  # skip HDF5's exit handler: it can crash
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)
