"""The ``ailc`` command.

``ailc run NAME [-m] [overrides...]`` composes ``conf/NAME.yaml`` with Hydra overrides and runs
it (``-m``: a multirun sweep through Hydra's launcher). Every job of the run is composed and
checked first: a bad key or value stops everything with exit code 2 before any simulation.
``ailc list`` shows the experiments and config groups; ``ailc lmi`` solves an observer LMI.

Exit codes: 0 done; 1 a job failed; 2 bad usage or config; 3 a simulation diverged.
"""

from __future__ import annotations

import copy
import itertools
import os
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from ailc_cli.config import CONF_DIR, ConfigError, check_components, experiments, validate
from ailc_cli.interrupt import catch_signals, exit_code, signal_name, silence_stdout

if TYPE_CHECKING:
    from hydra.core.override_parser.types import Override
    from omegaconf import DictConfig

USAGE = """usage: ailc run NAME [-m] [key=value ...]   run an experiment (-m: a sweep)
       ailc list                             the experiments and config groups
       ailc lmi chapter5|chapter6 [key=value]  solve and verify the observer LMI (5.11)/(6.10)
       ailc book [chapters=[2,3]] [out=DIR] [jobs=N] [key=value]  every experiment of the book
       ailc plot RUN_FOLDER                  the figures of a run
       ailc plot SWEEP x=KEY metric=METRIC   a metric's mean and spread against a swept key
       ailc table FOLDER                     Markdown, CSV and LaTeX tables of a run or sweep
       ailc status SWEEP_DIR                 how many jobs are complete, running, failed, ...
       ailc table SWEEP by=KEY [metric=M]    the metrics' statistics per value of a swept key
       ailc compare NAME laws=[book,p_type,...] [out=DIR] [key=value]  one experiment, many laws
       ailc tune NAME [key=value] KEY=interval(a,b) objective=METRIC trials=N  search gains"""

# choices that an optional extra of the package provides: what to say when it is not installed
EXTRAS = {"hydra/launcher=ray": " (hydra/launcher=ray comes with the ray extra: "
                                "pip install -e '.[ray]'; docs/cluster.md)"}  # fmt: skip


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
    """The config groups of experiment ``name``: conf's folders and its own (exp, variant)."""
    own = CONF_DIR / name
    found = {p.name for p in CONF_DIR.iterdir() if p.is_dir() and p.name != name}
    return found | ({p.name for p in own.iterdir() if p.is_dir()} if own.is_dir() else set())


def _typed(text: str) -> str:
    """An override as typed, shortened if it is very long."""
    return text if len(text) <= 80 else f"{text[:60]}… ({len(text)} characters)"


def _parse_reason(exc: Exception, text: str) -> str:
    """The short reason of a parser error: its message without Hydra's boilerplate."""
    raw = str(exc).splitlines()
    head = "LexerNoViableAltException: "
    if len(raw) > 1 and raw[0].startswith(head) and "^" in raw[1]:
        at = raw[1].index("^") - len(head)
        if 0 <= at < len(text):
            return f"unexpected character {text[at]!r} at position {at + 1}"
    lines = [ln.strip() for ln in raw if ln.strip()]
    lines = [ln for ln in lines if not ln.startswith(("See https", "Error parsing override"))]
    reason = (lines[0] if lines else type(exc).__name__).split("; use ")[0]
    return reason if len(reason) <= 120 else reason[:117] + "..."


def parse(overrides: list[str]) -> list[Override]:
    """Each override parsed alone (so that a bad one is named as typed); ``~key`` outside
    ``hydra`` is refused: every key of an experiment's config is used."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    parser = OverridesParser.create()
    parsed = []
    for text in overrides:
        try:
            (o,) = parser.parse_overrides([text])
        except (OverrideParseException, ValueError) as exc:  # ValueError: a 5000-digit int
            raise ConfigError(f"{_typed(text)}: cannot parse this override "
                              f"({_parse_reason(exc, text)})") from None  # fmt: skip
        key = o.key_or_group
        if not key:
            raise ConfigError(f"{_typed(text)}: cannot parse this override (no key before '=')")
        if o.is_delete() and not is_hydra(key):
            raise ConfigError(f"{key}: deleting a key is refused ({_typed(text)}); every key "
                              "of the experiment is used: set a value instead")  # fmt: skip
        parsed.append(o)
    return parsed


def is_hydra(text: str) -> bool:
    """A key or override of Hydra's own config (``hydra.run.dir=...``, ``hydra/launcher``)."""
    key = text.lstrip("+~").split("=", 1)[0]
    return key == "hydra" or key.startswith(("hydra.", "hydra/"))


def _combinations(overrides: list[str], multirun: bool) -> list[list[str]]:
    """The override lists of the jobs of a run, as Hydra's basic sweeper expands a sweep (one
    entry per key: a key given twice keeps its first place and its last value)."""
    by_key: dict[str, list[str]] = {}
    for o in parse(overrides):
        key = o.get_key_element()
        if o.is_sweep_override():
            if not multirun:
                raise ConfigError(f"{o.key_or_group}: a sweep ({o.input_line}) needs -m")
            values = list(o.sweep_string_iterator())
        else:
            values = [o.get_value_element_as_str()]
        by_key[key] = [f"{key}={v}" for v in values]
    return [list(job) for job in itertools.product(*by_key.values())]


def _is_choice(o: Override, groups: set[str]) -> bool:
    """A group choice (``law=p_type``, ``+exp=2``) or a Hydra override, not a value."""
    return o.key_or_group.split("/")[0] in groups or is_hydra(o.key_or_group)


class Job(NamedTuple):
    """A job of a run, composed and checked."""

    overrides: list[str]  # as typed, Hydra's own included
    cfg: DictConfig  # its config, without Hydra's node: what it runs and writes as config.yaml
    base: DictConfig  # the experiment composed with its group choices (shared), Hydra's node in

    def with_hydra(self) -> DictConfig:
        """``cfg`` with Hydra's node (which may interpolate its values: ``hydra.run.dir``)."""
        from omegaconf import open_dict

        cfg = copy.deepcopy(self.cfg)
        with open_dict(cfg):
            cfg.hydra = self.base.hydra
        return cfg


def check(name: str, overrides: list[str], multirun: bool) -> list[Job]:
    """Compose and validate every job of the run; raise ConfigError on the first bad one.

    The experiment is composed by Hydra once per distinct group choice (``law=...``,
    ``exp=...``, ``hydra...``): that is also the schema of :func:`validate`. Each job's value
    overrides are then applied to a copy of its task part by Hydra's own override step, as
    Hydra's composition applies them (Hydra's node is left out: it is large, and the same for
    every job of a group choice)."""
    from hydra import initialize_config_dir
    from hydra._internal.config_loader_impl import ConfigLoaderImpl
    from omegaconf import open_dict

    groups = _groups(name)
    try:
        jobs = _combinations(overrides, multirun)
        if not multirun:  # one job: its overrides as typed (Hydra re-escapes the values)
            jobs = [list(overrides)]
        texts = sorted({o for job in jobs for o in job})
        parsed = dict(zip(texts, parse(texts), strict=True))
        bases: dict[tuple[str, ...], tuple[DictConfig, DictConfig]] = {}
        checked = []
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            for job in jobs:
                chosen = tuple(o for o in job if _is_choice(parsed[o], groups))
                if chosen not in bases:
                    base = _compose_base(name, list(chosen))
                    task = copy.deepcopy(base)
                    with open_dict(task):
                        del task["hydra"]
                    bases[chosen] = base, task
                base, task = bases[chosen]
                cfg = copy.deepcopy(task)
                values = [parsed[o] for o in job if o not in chosen]
                ConfigLoaderImpl._apply_overrides_to_config(values, cfg)
                validate(cfg, task)
                check_components(cfg, base.hydra.runtime.choices)
                checked.append(Job(job, cfg, base))
        return checked
    except ConfigError:
        raise
    except _compose_errors() as exc:
        raise ConfigError(_explain(name, exc) or _first_line(exc)) from None


def _compose_base(name: str, chosen: list[str]) -> DictConfig:
    """``name`` composed with its group choices; an error that names no key is pinned on the
    first choice that fails alone."""
    from hydra import compose

    try:
        return compose(name, overrides=chosen, return_hydra_config=True)
    except _compose_errors() as exc:
        message = _explain(name, exc)
        if message:
            raise ConfigError(message) from None
        for o in chosen:
            try:
                compose(name, overrides=[o])
            except _compose_errors():  # this one is the culprit
                raise ConfigError(f"{_typed(o)}: {_first_line(exc)}") from None
        raise ConfigError(f"{' '.join(chosen)}: {_first_line(exc)}") from None


def _compose_errors() -> tuple[type[Exception], ...]:
    """What Hydra and OmegaConf raise for a config they cannot compose."""
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    return HydraException, OmegaConfBaseException, ValueError


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _explain(name: str, exc: Exception) -> str | None:
    """A Hydra error as one line that names its key, or None when it names none."""
    text = str(exc).strip()
    m = re.search(r"Could not override '([^']+)'", text)
    if m:
        return f"{m.group(1)}: unknown key for {name} (see `ailc run {name} --help`)"
    m = re.search(r"Could not find '([^']+)'", text)
    if m:
        path = m.group(1)
        group = path.rsplit("/", 1)[0] if path.startswith("hydra/") else path.split("/")[0]
        option = path.split("/")[-1]
        options = re.findall(r"^\t(\S+)$", text, flags=re.M)
        extra = EXTRAS.get(f"{group}={option}", "")
        return f"{group}: no option '{option}' for {name}; " \
               f"available: {', '.join(options) or 'none'}{extra}"  # fmt: skip
    m = re.search(r"An item is already at '([^']+)'", text)
    if m:
        return f"{m.group(1)}: already a key of {name}: set it without the +"
    m = re.match(r"Error merging override (.+)", text)
    if m:
        cause = f" ({_first_line(exc.__cause__)})" if exc.__cause__ else ""
        return f"{_typed(m.group(1))}: cannot apply this override{cause}"
    key = getattr(exc, "full_key", None)  # OmegaConf's errors know their key
    return f"{key}: {_first_line(exc)}" if key else None


def _take_flags(overrides: list[str]) -> tuple[dict[str, bool], list[str]]:
    """ailc's own options ``replace=true|false`` (a finished run folder is replaced as a
    whole) and ``resume=true|false`` (a sweep runs only its jobs that are not complete), taken
    out of the overrides before Hydra sees them."""
    flags, rest = {"replace": False, "resume": False}, []
    for o in overrides:
        name, _, value = o.partition("=")
        if name in flags:
            if value.lower() not in ("true", "false"):
                raise ConfigError(f"{name}: expected true or false, got {value!r}")
            flags[name] = value.lower() == "true"
        else:
            rest.append(o)
    return flags, rest


def _resolved(cfg: DictConfig) -> str:
    """The resolved YAML that a job of ``cfg`` (a :class:`Job`'s) writes as its config.yaml."""
    from omegaconf import OmegaConf

    return OmegaConf.to_yaml(cfg, resolve=True)


def output_folder(cfg: DictConfig, multirun: bool) -> tuple[str, str]:
    """(key, folder): ``hydra.run.dir`` or ``hydra.sweep.dir`` of a composed job, resolved."""
    from hydra.core.utils import setup_globals
    from omegaconf import OmegaConf

    key = "hydra.sweep.dir" if multirun else "hydra.run.dir"
    setup_globals()  # the ${now:...} resolver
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


def check_room(checked: list[Job], n_jobs: int, folder: str) -> list:
    """Refuse a run whose traces cannot fit on the disk under ``folder`` (all ``n_jobs`` jobs
    together, estimated from the checked ones, as their save mode keeps them) or in memory
    (one job), or that names a ``save_signals`` its loop lacks, before anything is written.
    The message names dt, T, iterations and the size. Returns the closed
    loops built for the estimate (one per distinct structure)."""
    import shutil

    from omegaconf import DictConfig, ListConfig, OmegaConf

    from ailc_cli.experiment import build_loop, footprint
    from ailc_cli.traces import SPARE_BYTES

    loops: dict[str, object] = {}  # a loop's signals do not depend on top-level numbers
    disk = 0
    for job, cfg, _ in checked:
        kept = {k: v for k, v in cfg.items() if not k.startswith("save")
                and isinstance(v, DictConfig | ListConfig | str)}  # fmt: skip
        shape = OmegaConf.to_yaml(kept)
        if shape not in loops:
            try:
                loops[shape] = build_loop(cfg)
            except Exception as exc:  # noqa: BLE001 - a config the scheme cannot build
                raise ConfigError(f"{cfg.scheme}: cannot build the closed loop from this config "
                                  f"({type(exc).__name__}: {_first_line(exc)})") from None
        on_disk, in_memory = footprint(cfg, loops[shape])
        disk += on_disk
        what = f"dt = {cfg.dt}, T = {cfg.T} and {cfg.iterations} iterations"
        key = next((k for k in ("dt", "T", "iterations")
                    if any(o.startswith(f"{k}=") for o in job)), "dt")  # fmt: skip
        if in_memory > _available_memory():
            raise ConfigError(f"{key}: one iteration of {what} needs {_size(in_memory)} of "
                              f"memory, more than the {_size(_available_memory())} "
                              "available")  # fmt: skip
    disk = disk * n_jobs // len(checked)
    place = Path(os.path.abspath(folder))
    while not place.exists():
        place = place.parent
    free = shutil.disk_usage(place).free
    if disk + SPARE_BYTES > free:
        jobs_text = f" ({n_jobs} jobs)" if n_jobs > 1 else ""
        raise ConfigError(f"{key}: the traces of {what}{jobs_text} take {_size(disk)}, more "
                          f"than the {_size(free)} free on the disk of {place}")  # fmt: skip
    return list(loops.values())


def _prepare_workers(loops: list) -> None:
    """Before a sweep forks its workers: compile (or load) its closed loops and read the
    versions and the git commit once, so that every worker inherits them."""
    from ailc_cli.engine import warm_up
    from ailc_cli.traces import git_commit, versions

    for loop in loops:
        warm_up(loop)
    versions()
    git_commit()


def _quote(path: str, key: str) -> str:
    """``path`` as a quoted Hydra override value; a path with characters that Hydra would read
    again (``$``, a backslash, a quote) is refused."""
    bad = sorted(set(path) & set("$\\'\""))
    if bad:
        raise ConfigError(f"{key}: a folder whose path holds {' '.join(bad)} is not supported, "
                          f"got {path!r}")  # fmt: skip
    return f"'{path}'"


def _task(overrides: list[str]) -> list[str]:
    """The overrides of the task, without Hydra's own."""
    return [o for o in overrides if not is_hydra(o)]


def sweep_jobs(overrides: list[str]) -> list[list[str]]:
    """The task overrides of every job of a sweep, in the order and the words of Hydra's basic
    sweeper (``hydra`` overrides left out)."""
    return [_task(job) for job in _combinations(overrides, multirun=True)]


def _run(args: list[str]) -> int:
    if "-h" in args or "--help" in args:
        from ailc_cli.help import run_help

        return run_help(args)
    multirun = any(a in ("-m", "--multirun") for a in args)
    rest = [a for a in args if a not in ("-m", "--multirun")]
    if not rest or rest[0].startswith("-") or "=" in rest[0]:
        _fail("ailc run needs an experiment NAME first\n" + USAGE)
    name, overrides = rest[0], quote_exp(rest[1:])
    known = experiments()
    if name not in known:
        _fail(f"unknown experiment '{name}'; available: {', '.join(known)}")
    os.environ.setdefault("AILC_CONF_DIR", str(CONF_DIR))
    from ailc_cli import resume
    from ailc_cli.folder import FolderError, claim

    try:
        flags, overrides = _take_flags(overrides)
        if flags["resume"] and not multirun:
            raise ConfigError("resume: resumes a sweep: needs -m and its hydra.sweep.dir")
        if flags["resume"] and flags["replace"]:
            raise ConfigError("resume: resume=true keeps complete jobs, replace=true deletes them")
        checked = check(name, overrides, multirun)
        key, folder = output_folder(checked[0].with_hydra(), multirun)
        jobs = sweep_jobs(overrides) if multirun else [_task(overrides)]
        loops = check_room(checked, len(jobs), folder)
        folder = os.path.abspath(folder) if folder.strip() else folder
        quoted = _quote(folder, key)
        lock = claim(folder, key, flags["replace"], keep=flags["resume"])
        if flags["resume"]:
            done = resume.plan(Path(folder), jobs, [_resolved(job.cfg) for job in checked])
            overrides.append(f"hydra.sweeper.skip=[{','.join(map(str, done))}]")
    except (ConfigError, FolderError) as exc:
        _fail(str(exc))
    overrides = [o for o in overrides if not o.startswith(key + "=")]
    overrides.append(f"{key}={quoted}")

    import hydra

    from ailc_cli import app
    from hydra_plugins.ailc_launcher.ailc_launcher import hand_over

    @hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name=name)
    def hydra_main(cfg) -> None:
        return app.run_job(cfg)

    sys.argv = ["ailc", *(["--multirun"] if multirun else []), *overrides]
    os.environ["HYDRA_FULL_ERROR"] = "1"  # an error reaches this function, told in one line
    if multirun:
        _prepare_workers(loops)
        hand_over({tuple(_task(job.overrides)): (job.cfg, job.base.hydra.runtime.choices)
                   for job in checked})  # fmt: skip
    app.FINISHED.clear()
    statuses = app.FINISHED
    try:
        hydra_main()
    except KeyboardInterrupt as exc:
        if not multirun:
            app.record_interrupted(Path(folder))
        print(f"ailc: interrupted ({signal_name(exc)}); {folder} records it", file=sys.stderr)
        return exit_code(exc)
    except Exception as exc:  # noqa: BLE001 - Hydra's own errors (HYDRA_FULL_ERROR below)
        print(f"ailc: error: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
        statuses = [*statuses, "failed"]
    finally:
        if multirun:
            _stop_ray()
            statuses = app.sweep_summary(Path(folder), jobs)
        lock.release()
    if any(s != "complete" and s != "diverged" for s in statuses) or not statuses:
        return 1
    return 3 if "diverged" in statuses else 0


def _stop_ray() -> None:
    """A sweep under ``hydra/launcher=ray``: end (or leave) the Ray it started before the sweep
    summary is read from the job folders. hydra-ray-launcher waits for its jobs in order and
    stops at the first whose worker died (when Ray's retries are spent); the jobs still running
    then (and after an interrupt, all that run) are ended here, so that the summary counts
    them failed, not running."""
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        ray.shutdown()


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
    print("launchers (ailc run -m): hydra/launcher=ailc (default: parallel, one worker per CPU), "
          "hydra/launcher=basic (one job after another), submitit_local, submitit_slurm, "
          "ray (the ray extra; docs/cluster.md)")  # fmt: skip
    return 0


def _sweep_status(rest: list[str]) -> int:
    """``ailc status SWEEP_DIR``: how many jobs are complete, running, failed, not started."""
    from omegaconf import OmegaConf

    from ailc_cli.app import sweep_status

    if len(rest) != 1 or not (Path(rest[0]) / "multirun.yaml").is_file():
        _fail(f"ailc status needs one sweep folder (with its multirun.yaml), got {rest}")
    sweep = Path(rest[0])
    try:
        task = list(OmegaConf.load(sweep / "multirun.yaml").hydra.overrides.task)
        jobs = sweep_jobs(task)
    except Exception as exc:  # noqa: BLE001 - a damaged multirun.yaml
        _fail(f"{sweep / 'multirun.yaml'}: cannot read its sweep ({_first_line(exc)})")
    counts, size = sweep_status(sweep, jobs)
    told = ", ".join(f"{n} {status}" for status, n in counts.items() if status != "not run")
    print(f"sweep {sweep}: {len(jobs)} jobs: {told}, {counts['not run']} not started; "
          f"{_size(size)} on disk")  # fmt: skip
    return 0


# the arguments of ailc plot / table that ask for a sweep's statistics over one of its keys
STATISTICS = {"plot": ("x", "metric"), "table": ("by", "metric")}


def _plot_or_table(command: str, rest: list[str]) -> int:
    from ailc_cli.tables import BadFile, read_rows, write_tables

    if not rest or not Path(rest[0]).is_dir():
        _fail(f"ailc {command} needs one existing folder, got {rest}")
    folder = Path(rest[0])
    options = _statistics_options(command, rest[1:])
    try:
        if options:
            return _statistics(command, folder, options)
        if command == "plot":
            from ailc_cli.figures import plot_run

            files = plot_run(folder)
            print(f"{len(files)} files in {folder / 'figures'}")
            return 0
        for stem in ("sweep_summary", "summary"):
            if (folder / f"{stem}.csv").exists():
                rows = read_rows(folder / f"{stem}.csv", numbers=stem == "summary")
                write_tables(folder / "tables", stem, rows, str(folder))
                print(f"{folder / 'tables'}/{stem}.md, .csv, .tex")
                return 0
    except BadFile as exc:
        _fail(str(exc))
    _fail(f"{folder}: no summary.csv or sweep_summary.csv")
    return 2


def _statistics_options(command: str, args: list[str]) -> dict[str, str]:
    """``by=KEY`` / ``x=KEY`` and ``metric=METRIC`` of ailc table / plot (exit 2 on others)."""
    key, _ = allowed = STATISTICS[command]
    options = {}
    for arg in args:
        name, _, value = arg.partition("=")
        if name not in allowed:
            _fail(f"{_typed(name)}: not an argument of ailc {command}; expected FOLDER "
                  f"[{key}=KEY metric=METRIC]")  # fmt: skip
        if not value:
            _fail(f"{name}: needs a value ({arg!r})")
        options[name] = value
    if options and key not in options:
        _fail(f"metric: needs {key}=KEY as well (the key of the sweep to aggregate over)")
    return options


def _statistics(command: str, folder: Path, options: dict[str, str]) -> int:
    """A sweep's last-iteration metrics per value of one key: a table or a figure."""
    from ailc_cli.analysis import UnknownName, plot_by, table_by
    from ailc_cli.tables import to_markdown

    try:
        if command == "plot":
            files = plot_by(folder, options["x"], options.get("metric"))
            print(f"{len(files)} files in {folder / 'figures'}")
            return 0
        rows, stem = table_by(folder, options["by"], options.get("metric"))
    except UnknownName as exc:
        _fail(str(exc))
    print(to_markdown(rows), end="")
    print(f"{stem}.md, .csv, .tex")
    return 0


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
    if command == "status":
        return _sweep_status(rest)
    if command == "compare":
        from ailc_cli import compare

        return compare.main(rest)
    if command == "tune":
        from ailc_cli import tune

        return tune.main(rest)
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
