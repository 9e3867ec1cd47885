"""The jobs of a run, composed and checked before anything runs.

:func:`check` turns an experiment's name and its overrides (a sweep's included) into the list
of its jobs, each composed by Hydra and validated (:func:`ailc_cli.config.checks.validate`, the
components its controller accepts): the first bad key, value or combination raises a
:class:`ConfigError` that names it, in one line. ``ailc run``, the book, ``ailc tune``, the
help and the Python API (:func:`ailc_cli.running.experiment.compose`) all check through it.
"""

from __future__ import annotations

import copy
import itertools
import os
import pickle
import re
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from ailc_cli.config.checks import (
    COMPONENT_GROUPS,
    CONF_DIR,
    DECIDING,
    check_components,
    check_physics,
    experiment_file,
    option_folders,
    validate,
)
from ailc_cli.errors import ConfigError

if TYPE_CHECKING:
    from hydra.core.override_parser.types import Override
    from omegaconf import DictConfig

# the name of ailc's Hydra task, a single run's and a sweep's job's: the job's log is cli.log
JOB_NAME = "cli"
# choices that an optional extra of the package provides: what to say when it is not installed
EXTRAS = {"hydra/launcher=ray": " (hydra/launcher=ray comes with the ray extra: "
                                "pip install -e '.[ray]'; docs/cluster.md)"}  # fmt: skip


# hydra-submitit-launcher's launchers, run as ailc's (hydra_plugins/ailc_launcher/ailc_submitit.py:
# a chunk of jobs per array task, hydra.launcher.jobs_per_task)
LAUNCHERS = {"hydra/launcher=submitit_local": "hydra/launcher=ailc_submitit_local",
             "hydra/launcher=submitit_slurm": "hydra/launcher=ailc_submitit_slurm"}  # fmt: skip


def as_hydra(overrides: list[str]) -> list[str]:
    """The overrides as typed, in Hydra's words: ``exp=2`` selects config group ``exp`` option
    ``2``, for which Hydra needs a string (``exp='2'``); ``hydra/launcher=submitit_local`` and
    ``submitit_slurm`` choose ailc's versions of them (:data:`LAUNCHERS`)."""
    out = []
    for o in overrides:
        m = re.fullmatch(r"exp=([0-9][0-9,]*)", o)
        o = "exp=" + ",".join(f"'{v}'" for v in m.group(1).split(",")) if m else o
        out.append(LAUNCHERS.get(o, o))
    return out


def _groups(name: str) -> set[str]:
    """The config groups of experiment ``name``: conf's folders and its own (exp, variant)."""
    own = CONF_DIR / name
    found = {p.name for p in CONF_DIR.iterdir() if p.is_dir() and p.name != name}
    return found | ({p.name for p in own.iterdir() if p.is_dir()} if own.is_dir() else set())


def user_folder(name: str, folder: str) -> str:
    """``user=DIR``: a folder of one's own components joins the run. Its YAML (``DIR/plant/
    my_plant.yaml``: option ``plant=my_plant``) is found after the experiment's own: the
    override returned appends DIR to the experiment's ``hydra.searchpath`` (a plain
    ``hydra.searchpath=[...]`` would replace that list, which holds the experiment's ``exp``
    and ``variant`` groups). Its modules (``module: my_plant``) are found through
    ``sys.path`` and, for the jobs a launcher starts, ``PYTHONPATH``."""

    path = Path(folder).expanduser().resolve()
    if not folder or not path.is_dir():
        raise ConfigError(f"user: expected a folder of one's own components, got {folder!r}")
    if set(str(path)) & set("$\\'\",[]"):
        raise ConfigError(f"user: a folder whose path holds $ \\ ' \" , [ ] is not supported, "
                          f"got {str(path)!r}")  # fmt: skip
    for mine in sorted(path.glob("*.yaml")):  # an experiment of one's own: its own name
        if (CONF_DIR / mine.name).is_file():
            raise ConfigError(f"user: {mine} has the name of the package's experiment "
                              f"{mine.stem} ({CONF_DIR / mine.name}), which ailc would run "
                              "instead: give it a name of its own")  # fmt: skip
    for mine in sorted(path.glob("*/*.yaml")):  # the package's options come first in the path
        group = mine.parent.name
        for conf in option_folders(name, group):
            if (conf / mine.name).is_file():
                raise ConfigError(f"user: {mine} has the name of the package's option "
                                  f"{group}={mine.stem} ({conf / mine.name}), which Hydra "
                                  "would choose instead: give it a name of its own")  # fmt: skip
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))
    known = os.environ.get("PYTHONPATH", "")
    if str(path) not in known.split(os.pathsep):
        os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(path), known]))
    entries = [*_own_searchpath(name, path), f"file://{path}"]
    return "hydra.searchpath=[" + ",".join(f"'{e}'" for e in entries) + "]"


def _own_searchpath(name: str, user: Path) -> list[str]:
    """The entries of experiment ``name``'s own ``hydra.searchpath``, resolved (its ``exp`` and
    ``variant`` groups; ``user``: the folder that may hold an experiment of one's own, whose
    search path then starts with the package's conf/: its groups)."""
    import yaml

    path = experiment_file(name, [f"user={user}"])
    own = yaml.safe_load(path.read_text()) or {}
    package = [] if path.parent == CONF_DIR else [f"file://{CONF_DIR}"]
    return package + [e.replace("${oc.env:AILC_CONF_DIR}", str(CONF_DIR))
                      for e in own.get("hydra", {}).get("searchpath", [])]  # fmt: skip


def config_dir(name: str, overrides: list[str]) -> str:
    """The folder Hydra composes experiment ``name`` from: the package's conf/, or the folder of
    one's own that holds it (``overrides``: with :func:`user_folder`'s search path). Hydra
    finds a primary config only there, not on a search path given in the overrides."""
    user = _user_of(overrides)
    return str(experiment_file(name, [f"user={user}"] if user else []).parent)


def with_user(name: str, overrides: list[str]) -> list[str]:
    """``overrides`` with a ``user=DIR`` among them replaced by :func:`user_folder`'s override:
    how ``ailc tune`` and :func:`ailc_cli.running.experiment.compose` take ``user=DIR`` as ``ailc
    run``
    does (which takes it out with its other flags)."""
    given = [o.split("=", 1)[1] for o in overrides if o.startswith("user=")]
    if len(given) > 1:
        raise ConfigError(f"user: given twice ({', '.join(given)}): one folder of one's own "
                          "components per run")  # fmt: skip
    return [user_folder(name, o.split("=", 1)[1]) if o.startswith("user=") else o
            for o in overrides]  # fmt: skip


def typed(text: str) -> str:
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
            raise ConfigError(f"{typed(text)}: cannot parse this override "
                              f"({_parse_reason(exc, text)})") from None  # fmt: skip
        key = o.key_or_group
        if not key:
            raise ConfigError(f"{typed(text)}: cannot parse this override (no key before '=')")
        if o.is_delete() and not is_hydra(key):
            raise ConfigError(f"{key}: deleting a key is refused ({typed(text)}); every key "
                              "of the experiment is used: set a value instead")  # fmt: skip
        parsed.append(o)
    return parsed


def is_hydra(text: str) -> bool:
    """A key or override of Hydra's own config (``hydra.run.dir=...``, ``hydra/launcher``)."""
    key = text.lstrip("+~").split("=", 1)[0]
    return key == "hydra" or key.startswith(("hydra.", "hydra/"))


def _combinations(parsed: list[Override], multirun: bool) -> list[list[str]]:
    """The override lists of the jobs of a run (``parsed``: its overrides, :func:`parse`), as
    Hydra's basic sweeper expands a sweep (one entry per key: a key given twice keeps its first
    place and its last value)."""
    by_key: dict[str, list[str]] = {}
    for o in parsed:
        key = o.get_key_element()
        if o.is_sweep_override():
            if not multirun:
                raise ConfigError(f"{o.key_or_group}: a sweep ({o.input_line}) needs -m")
            values = list(o.sweep_string_iterator())
        else:
            values = [o.get_value_element_as_str()]
        by_key[key] = [f"{key}={v}" for v in values]
    return [list(job) for job in itertools.product(*by_key.values())]


def _elements(parsed: list[Override]) -> dict[str, Override]:
    """The overrides of the jobs of a sweep that set a key to one number of a sweep's
    (``seed=3`` of ``seed=range(100)``), by their text as :func:`_combinations` words it, made
    from the sweep's element instead of parsing the text again (~0.3 ms each: a Monte Carlo
    sweep's jobs each have their own)."""
    from hydra.core.override_parser.types import Override, ValueType

    made = {}
    for o in parsed:
        if not o.is_sweep_override():
            continue
        key = o.get_key_element()
        for text, value in zip(o.sweep_string_iterator(), o.sweep_iterator(), strict=True):
            if type(value) in (int, float):  # its text parses back to it
                line = f"{key}={text}"
                made[line] = Override(type=o.type, key_or_group=o.key_or_group,
                                      value_type=ValueType.ELEMENT, _value=value,
                                      package=o.package, input_line=line)  # fmt: skip
    return made


def _is_choice(o: Override, groups: set[str]) -> bool:
    """A group choice (``law=p_type``, ``+exp=2``) or a Hydra override, not a value."""
    return o.key_or_group.split("/")[0] in groups or is_hydra(o.key_or_group)


class Job:
    """A job of a run, composed and checked. A single run keeps its config; a sweep's job keeps
    how it is made instead (its recipe: the pickled config its base's jobs start from, and its
    own overrides), ~1 KB against ~70 KB, and makes it anew each time it is asked for."""

    __slots__ = ("overrides", "base", "_cfg", "recipe")

    def __init__(self, overrides: list[str], base: DictConfig, cfg: DictConfig | None,
                 recipe: Recipe) -> None:  # fmt: skip
        self.overrides = overrides  # as typed, Hydra's own included
        self.base = base  # the experiment composed with its group choices (shared), Hydra's node in
        self._cfg = cfg
        self.recipe = recipe

    @property
    def cfg(self) -> DictConfig:
        """Its config, without Hydra's node: what it runs and writes as config.yaml."""
        return self._cfg if self._cfg is not None else made(self.recipe)

    def with_hydra(self) -> DictConfig:
        """``cfg`` with Hydra's node (which may interpolate its values: ``hydra.run.dir``)."""
        from omegaconf import open_dict

        cfg = made(self.recipe) if self._cfg is None else copy.deepcopy(self._cfg)
        with open_dict(cfg):
            cfg.hydra = self.base.hydra
        return cfg


def made(recipe: Recipe) -> DictConfig:
    """A job's config from its recipe: a copy of the config it starts from (unpickled: 5x faster
    than OmegaConf's deepcopy) with its overrides applied by Hydra's own override step."""
    from hydra._internal.config_loader_impl import ConfigLoaderImpl

    start, values = recipe
    cfg = pickle.loads(start)
    ConfigLoaderImpl._apply_overrides_to_config(list(values), cfg)
    return cfg


def check(name: str, overrides: list[str], multirun: bool) -> list[Job]:
    """Compose and validate every job of the run; raise ConfigError on the first bad one.

    The experiment is composed by Hydra once per distinct group choice (``law=...``,
    ``exp=...``, ``hydra...``): that is also the schema of :func:`validate`. Each job's value
    overrides are then applied to a copy of its task part by Hydra's own override step, as
    Hydra's composition applies them (Hydra's node is left out: it is large, and the same for
    every job of a group choice). The value overrides that every job has are applied once
    (:func:`_fixed`, :func:`_base`); where the task part with them passes the checks itself
    and holds no interpolation, each job starts from a copy of it, and the checks of one key
    look at the keys the job's own overrides change alone
    (:func:`ailc_cli.config.checks.validate`'s ``only``), and the components, which read only
    keys of :data:`ailc_cli.config.checks.DECIDING`, are not checked again unless a job changes
    one of those (then every key is checked). Else every job starts from the task part, and
    every key is checked. The physics hooks run once for the jobs whose overrides differ only in
    keys of :data:`RECORDING` (a Monte Carlo sweep's seeds). A sweep's jobs are checked on one
    scratch config per group choice (:func:`_scratch`) and keep their recipes, not their
    configs (:class:`Job`)."""
    from hydra import initialize_config_dir
    from hydra._internal.config_loader_impl import ConfigLoaderImpl

    groups = _groups(name)
    try:
        given = parse(overrides)
        _check_hydra(name, given)
        jobs = _combinations(given, multirun)
        if not multirun:  # one job: its overrides as typed (Hydra re-escapes the values)
            jobs = [list(overrides)]
        texts = sorted({o for job in jobs for o in job})
        parsed = _elements(given) if multirun else {}
        rest = [o for o in texts if o not in parsed]
        parsed.update(zip(rest, parse(rest), strict=True))
        _check_mode(parsed.values(), multirun)
        fixed = _fixed(jobs, parsed, groups)
        bases: dict[tuple[str, ...], _Base] = {}
        hooked: set[tuple] = set()  # the overrides whose physics hooks passed, RECORDING aside
        scratch: dict[tuple[str, ...], tuple[DictConfig, frozenset[str]]] = {}
        checked = []
        with initialize_config_dir(config_dir=config_dir(name, overrides), version_base="1.3",
                                   job_name=JOB_NAME):  # fmt: skip
            for job in jobs:
                chosen = tuple(o for o in job if _is_choice(parsed[o], groups))
                if chosen not in bases:
                    bases[chosen] = _base(name, chosen, [parsed[o] for o in job if o in fixed])
                b = bases[chosen]
                values = [parsed[o] for o in job if o not in chosen]
                if b.start is not None:  # the base with the overrides every job has, checked
                    values = [o for o in values if o.input_line not in fixed]
                    only = _changed(values)
                    start = b.start
                else:
                    only, start = None, b.frozen
                cfg = _scratch(scratch, chosen, start, values) if multirun else None
                if cfg is None:
                    cfg = pickle.loads(start)  # a copy, 5x faster than a deepcopy
                ConfigLoaderImpl._apply_overrides_to_config(values, cfg)
                validate(cfg, b.task, only)
                if only is None:  # else as the base, which passed
                    check_components(cfg, b.choices, b.task)
                read = (
                    chosen,
                    frozenset(
                        o.input_line
                        for o in values
                        if o.key_or_group.split(".")[0] not in RECORDING
                    ),
                )
                if read not in hooked:  # the components' own, once accepted
                    check_physics(cfg, b.task)
                    hooked.add(read)
                checked.append(Job(job, b.base, None if multirun else cfg,
                                   (start, tuple(values))))  # fmt: skip
        return checked
    except ConfigError:
        raise
    except _compose_errors() as exc:
        raise ConfigError(_explain(name, exc) or first_line(exc)) from None


# The keys that the physics hooks (check_physics: the components' and the controllers' own
# checks) do not read, by their contract (docs/extending.md): the seed of a run's draws and
# what it records. A sweep's jobs that differ only in these have their hooks run once.
RECORDING = frozenset({"seed", "save", "save_every", "save_signals", "save_iterations"})


class _Base(NamedTuple):
    """An experiment composed with a job's group choices, as :func:`check` starts its jobs."""

    base: DictConfig  # with Hydra's node
    task: DictConfig  # without it: the schema and the defaults of the checks
    choices: DictConfig  # Hydra's hydra.runtime.choices
    frozen: bytes  # task, pickled
    start: bytes | None  # task with the overrides every job has, pickled, if it passes whole


def _base(name: str, chosen: tuple[str, ...], fixed: list[Override]) -> _Base:
    """``name`` composed with the group choices ``chosen``, and the start of its jobs' configs:
    with the value overrides every job has (``fixed``: :func:`_fixed`) applied, where that
    config passes every check itself (:func:`_passes`)."""
    from hydra._internal.config_loader_impl import ConfigLoaderImpl
    from omegaconf import open_dict

    base = _compose_base(name, list(chosen))
    choices = base.hydra.runtime.choices
    task = copy.deepcopy(base)
    with open_dict(task):
        del task["hydra"]
    frozen = pickle.dumps(task, pickle.HIGHEST_PROTOCOL)
    start = pickle.loads(frozen)
    try:
        ConfigLoaderImpl._apply_overrides_to_config(fixed, start)
    except _compose_errors():  # each job's own order of overrides says which is refused
        return _Base(base, task, choices, frozen, None)
    passes = _passes(start, task, choices)
    return _Base(base, task, choices, frozen,
                 pickle.dumps(start, pickle.HIGHEST_PROTOCOL) if passes else None)  # fmt: skip


def _fixed(jobs: list[list[str]], parsed: dict[str, Override], groups: set[str]) -> set[str]:
    """The value overrides that every job has, where none of their keys holds or is held by
    a key another override sets (``x0=[1,2]`` and ``x0.0=3,4``: then the order matters): these
    are applied once, before each job's own (Hydra applies a job's overrides in its order)."""
    common = set.intersection(*(set(job) for job in jobs)) if jobs else set()
    common = {o for o in common if not _is_choice(parsed[o], groups)}
    others = {parsed[o].key_or_group for job in jobs for o in job if o not in common}
    keys = [parsed[o].key_or_group for o in common]
    nested = any(a == b or a.startswith(b + ".") or b.startswith(a + ".")
                 for a in keys for b in others)  # fmt: skip
    return set() if nested else common


def _scratch(scratch: dict, chosen: tuple[str, ...], start: bytes,
             values: list[Override]) -> DictConfig | None:  # fmt: skip
    """The one config a sweep checks the jobs of a group choice on, that each job's overrides
    then set (``values``: changes of the same keys, to values that replace the key's, as a
    product sweep's jobs' are); it is then the job's own config, as made from ``start``. None
    where a job's overrides are not such (a copy of ``start`` is checked instead)."""
    from hydra.core.override_parser.types import OverrideType

    keys = frozenset(o.key_or_group for o in values)
    if not all(o.type == OverrideType.CHANGE and o.package is None
               and not isinstance(o.value(), dict) for o in values):  # fmt: skip
        return None
    if chosen not in scratch:  # a group choice's jobs all start from the same config
        scratch[chosen] = (pickle.loads(start), keys)
    cfg, first = scratch[chosen]
    return cfg if keys == first else None


def _passes(cfg: DictConfig, task: DictConfig, choices: DictConfig) -> bool:
    """Whether ``cfg`` (``task``, the experiment composed with its group choices ``choices``, with
    the overrides every job has) holds no interpolation and passes :func:`validate` and
    :func:`check_components` itself: then the checks of a job's own value overrides need look
    at the keys they change alone."""
    from omegaconf import OmegaConf

    if "${" in OmegaConf.to_yaml(cfg):
        return False
    try:
        validate(cfg, task)
        check_components(cfg, choices, task)
    except ConfigError:
        return False
    return True


def _changed(values: list[Override]) -> frozenset[str] | None:
    """The top-level keys that the value overrides ``values`` change, or None where one is not
    a plain change (``+key``, ``++key``, a package), holds an interpolation or changes a key of
    :data:`DECIDING` (which decides what the other checks read)."""
    from hydra.core.override_parser.types import OverrideType

    if any(o.type != OverrideType.CHANGE or o.package is not None
           or "${" in o.input_line for o in values):  # fmt: skip
        return None
    keys = frozenset(o.key_or_group.split(".", 1)[0] for o in values)
    return None if keys & DECIDING else keys


# The keys of Hydra's config a user may set: what names the run's or sweep's folder, the
# launcher and its options, the choice of logging, the job's name and environment. Every
# other ``hydra.`` key (``hydra.sweep.subdir``, ``hydra.output_subdir``, ``hydra.sweeper.*``,
# ``hydra.runtime.*``, a log handler's file, ...) changes where a job's files go, or which jobs
# run, behind the back of the summary, status, resume and ``load_sweep``, which read the
# layout ailc gives a sweep: refused.
HYDRA_KEYS = ("hydra.run.dir", "hydra.sweep.dir", "hydra.mode", "hydra.verbose",
              "hydra.job.name", "hydra.job.chdir")  # fmt: skip
HYDRA_PREFIXES = ("hydra.launcher.", "hydra.job.env_set.", "hydra.job.config.override_dirname.")
# hydra.job.name names the job's log file (NAME.log in its folder): a plain file name
JOB_NAME_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}")
HYDRA_GROUPS = ("hydra/launcher", "hydra/job_logging", "hydra/hydra_logging")


def _check_hydra(name: str, parsed: Iterable[Override]) -> None:
    """Each override of Hydra's config is one a user may set (:data:`HYDRA_KEYS`), with one
    value (a sweep over a Hydra key would make jobs that differ in nothing the summary sees),
    never deleted; ``hydra.searchpath`` only as ``user=DIR`` makes it: the experiment's own
    entries, then one folder."""
    for o in parsed:
        key = o.key_or_group
        if not is_hydra(key):
            continue
        if key == "hydra.searchpath" and not o.is_delete() and _appends_one(name, o):
            continue
        allowed = key in HYDRA_KEYS or key.startswith(HYDRA_PREFIXES) or key in HYDRA_GROUPS
        if not allowed:
            hint = " (a folder of one's own configs: user=DIR)" if key == "hydra.searchpath" else ""
            raise ConfigError(f"{key}: refused{hint}: ailc lays out run and sweep folders "
                              "itself; Hydra keys a run may set: hydra.run.dir, hydra.sweep.dir, "
                              "hydra/launcher, hydra.launcher.*, hydra.job.name, "
                              "hydra.job.env_set.*, hydra/job_logging")  # fmt: skip
        if o.is_delete():
            raise ConfigError(f"{key}: deleting a Hydra key is refused ({typed(o.input_line)})")
        if key == "hydra.job.name" and not (
            isinstance(o.value(), str) and JOB_NAME_RE.fullmatch(o.value())
        ):
            raise ConfigError(f"hydra.job.name: expected a plain file name (letters, digits, _ . "
                              f"-), got {o.get_value_element_as_str()!r}: it names the job's "
                              "log file in its folder")  # fmt: skip
        if (
            key == "hydra.launcher.jobs_per_task"
            and not o.is_sweep_override()
            and not (type(o.value()) is int and o.value() >= 0)
        ):
            raise ConfigError(f"hydra.launcher.jobs_per_task: expected 0 (as many array tasks as "
                              f"run at once) or a number of jobs per task, got "
                              f"{o.get_value_element_as_str()!r}")  # fmt: skip
        if o.is_sweep_override():
            raise ConfigError(f"{key}: one value per run, not a sweep ({typed(o.input_line)}): "
                              "the jobs would differ in nothing the sweep's summary and "
                              "resume tell apart")  # fmt: skip


def _appends_one(name: str, o: Override) -> bool:
    """Whether ``hydra.searchpath=[...]`` is the experiment's own search path plus one folder,
    as :func:`user_folder` writes it."""
    value = o.value()
    if not isinstance(value, list) or not value or not str(value[-1]).startswith("file://"):
        return False
    entries = _own_searchpath(name, Path(str(value[-1]).removeprefix("file://")))
    return len(value) == len(entries) + 1 and [str(v) for v in value[:-1]] == entries


def _check_mode(parsed: Iterable[Override], multirun: bool) -> None:
    """``hydra.mode``, if given, must be the one ``-m`` chooses: a sweep is ``MULTIRUN`` (``-m``),
    anything else a single run into its own folder."""
    for o in parsed:
        if o.key_or_group == "hydra.mode" and str(o.value()).upper() != (
            "MULTIRUN" if multirun else "RUN"
        ):
            given = "with" if multirun else "without"
            raise ConfigError(f"hydra.mode: {o.value()} {given} -m: a sweep is asked with -m "
                              "(MULTIRUN), a single run without (RUN)")  # fmt: skip


def run_config(job: Job, overrides: list[str], folder: str) -> DictConfig:
    """The config of a single run into ``folder`` as Hydra's ``run`` composes it for
    ``overrides`` (the final list: ``hydra.run.dir=folder`` included), made from the job's own
    composition instead of two more (``hydra.main`` composes once to read the mode and once to
    run): its Hydra node records the overrides, ``override_dirname`` and the mode as Hydra's
    composition records them (``ConfigLoaderImpl._load_configuration_impl``); the job's name
    (``JOB_NAME`` unless ``hydra.job.name`` is given) is the check's, which names the task
    as a sweep does (:func:`ailc_cli.cli.commands._sweep_main`)."""
    from hydra._internal.config_loader_impl import get_overrides_dirname
    from hydra.types import RunMode
    from omegaconf import open_dict

    cfg = job.with_hydra()
    if cfg.hydra.mode is None:  # as Hydra's _run_app records it
        overrides = [*overrides, "hydra.mode=RUN"]
    parsed = parse(overrides)
    task = [o for o in parsed if not o.is_hydra_override()]
    dirname = cfg.hydra.job.config.override_dirname
    with open_dict(cfg):
        cfg.hydra.run.dir = folder  # the job's other Hydra overrides are composed in
        cfg.hydra.overrides.hydra = [o.input_line for o in parsed if o.is_hydra_override()]
        cfg.hydra.overrides.task = [o.input_line for o in task]
        cfg.hydra.job.override_dirname = get_overrides_dirname(
            overrides=task, kv_sep=dirname.kv_sep, item_sep=dirname.item_sep,
            exclude_keys=dirname.exclude_keys)  # fmt: skip
        cfg.hydra.mode = RunMode.RUN
    return cfg


def _compose_base(name: str, chosen: list[str]) -> DictConfig:
    """``name`` composed with its group choices; an error that names no key is pinned on the
    first choice that fails alone."""
    from hydra import compose

    try:
        return compose(name, overrides=chosen, return_hydra_config=True)
    except _compose_errors() as exc:
        message = _explain(name, exc, _user_of(chosen))
        if message:
            raise ConfigError(message) from None
        for o in chosen:
            try:
                compose(name, overrides=[o])
            except _compose_errors():  # this one is the culprit
                raise ConfigError(f"{typed(o)}: {first_line(exc)}") from None
        raise ConfigError(f"{' '.join(chosen)}: {first_line(exc)}") from None


def _compose_errors() -> tuple[type[Exception], ...]:
    """What Hydra and OmegaConf raise for a config they cannot compose."""
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    return HydraException, OmegaConfBaseException, ValueError


def first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _user_of(overrides: list[str]) -> Path | None:
    """The folder of one's own that :func:`user_folder`'s search path names last, if any."""
    for o in overrides:
        if o.startswith("hydra.searchpath=") and "file://" in o:
            return Path(o.rsplit("file://", 1)[1].rstrip("]'\""))
    return None


def _explain(name: str, exc: Exception, user: Path | None = None) -> str | None:
    """A Hydra error as one line that names its key, or None when it names none; ``user``:
    the folder of one's own, where an option was looked for too."""
    text = str(exc).strip()
    m = re.search(r"Could not override '([^']+)'", text)
    if m and m.group(1) in COMPONENT_GROUPS:  # a group the experiment's defaults do not list
        return (
            f"{m.group(1)}: {name} has no {m.group(1)} to choose: its own is written in "
            f"its config (its keys: `ailc run {name} --help`)"
        )
    if m:
        return f"{m.group(1)}: unknown key for {name} (see `ailc run {name} --help`)"
    m = re.search(r"Could not find '([^']+)'", text)
    if m:
        path = m.group(1)
        group = path.rsplit("/", 1)[0] if path.startswith("hydra/") else path.split("/")[0]
        option = path.split("/")[-1]
        options = re.findall(r"^\t(\S+)$", text, flags=re.M)
        extra = EXTRAS.get(f"{group}={option}", "")
        if user is not None:  # where it looked in the folder of one's own, and a likely slip
            stray = user / f"{option}.yaml"
            extra += (f" (looked in {user / group}/ too; {stray} is not in a group folder: "
                      f"move it to {user / group}/)" if stray.is_file() else
                      f" (looked in {user / group}/ too)")  # fmt: skip
        return f"{group}: no option '{option}' for {name}; " \
               f"available: {', '.join(options) or 'none'}{extra}"  # fmt: skip
    m = re.search(r"An item is already at '([^']+)'", text)
    if m:
        return f"{m.group(1)}: already a key of {name}: set it without the +"
    m = re.match(r"Error merging override (.+)", text)
    if m:
        cause = f" ({first_line(exc.__cause__)})" if exc.__cause__ else ""
        return f"{typed(m.group(1))}: cannot apply this override{cause}"
    key = getattr(exc, "full_key", None)  # OmegaConf's errors know their key
    return f"{key}: {first_line(exc)}" if key else None


def resolved(cfg: DictConfig) -> str:
    """The resolved YAML that a job of ``cfg`` (a :class:`Job`'s) writes as its config.yaml."""
    from ailc_cli.records.yaml_text import to_yaml

    return to_yaml(cfg, resolve=True)


def task_overrides(overrides: list[str]) -> list[str]:
    """The overrides of the task, without Hydra's own."""
    return [o for o in overrides if not is_hydra(o)]


def sweep_jobs(overrides: list[str]) -> list[list[str]]:
    """The task overrides of every job of a sweep, in the order and the words of Hydra's basic
    sweeper (``hydra`` overrides left out)."""
    return [task_overrides(job) for job in _combinations(parse(overrides), multirun=True)]


# The jobs of a sweep as ``ailc run -m`` checked them, by the job's overrides: their recipes.
Recipe = tuple[bytes, tuple["Override", ...]]
_COMPOSED: dict[tuple[str, ...], tuple[Recipe, DictConfig]] = {}


def hand_over(jobs: dict[tuple[str, ...], tuple[Recipe, DictConfig]]) -> None:
    """Give a launcher a sweep's jobs as checked: by the job's overrides as the sweeper words
    them, how its config without Hydra's node is made (:attr:`Job.recipe`, :func:`made`) and
    its group choices (Hydra's ``hydra.runtime.choices``). The worker of such a job makes this
    config instead of composing it again (``hydra/launcher=ailc``: :func:`handed_over`)."""
    _COMPOSED.clear()
    _COMPOSED.update(jobs)


def handed_over(overrides: Iterable[str]) -> tuple[Recipe, DictConfig] | None:
    """The recipe and group choices handed over for the job of ``overrides``, if any."""
    return _COMPOSED.get(tuple(overrides))
