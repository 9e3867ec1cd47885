"""``ailc run --help`` (the usage of ``ailc run``) and ``ailc run NAME [group=option] --help``
(the experiment's config groups and keys, with their defaults and their meaning as the YAML
comments of ``conf/NAME.yaml`` and of the selected group files give it)."""

from __future__ import annotations

import re
import shutil
import sys
import textwrap
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from ailc_cli.config.checks import (
    COMPONENT_GROUPS,
    experiment_file,
    experiments,
    option_folders,
)
from ailc_cli.errors import ConfigError

RUN_USAGE = """usage: ailc run NAME [-m] [key=value ...]
       ailc run NAME [group=option ...] --help   the keys of NAME, their defaults and meaning

  NAME        an experiment: {names}
  key=value   a Hydra override of the experiment's config; group=option selects a group file
              (ailc list shows them); x0=[0.1,0.2] and nn.xi.width=3 reach into lists and
              mappings; every value is checked before anything runs
  -m          a sweep: key=a,b,c (or range(a,b)) runs one job per combination of values

exit codes: 0 done; 1 a job failed; 2 bad usage or config; 3 a simulation diverged"""

_KEY = re.compile(r"^(\s*)([A-Za-z_]\w*):(.*)$")


def _comment(rest: str) -> str:
    """The ``# comment`` of a YAML value's remainder, ignoring ``#`` inside quotes."""
    quote = None
    for i, ch in enumerate(rest):
        if ch in "'\"" and quote in (None, ch):
            quote = None if quote else ch
        elif ch == "#" and quote is None and (i == 0 or rest[i - 1].isspace()):
            return rest[i + 1 :].strip()
    return ""


def comments(path: Path, prefix: str = "") -> dict[str, str]:
    """Dotted key (after ``prefix``) -> the comment on its line of a YAML file, continued by the
    indented comment-only lines below it."""
    found: dict[str, str] = {}
    stack: list[tuple[int, str]] = []
    last = None
    for line in path.read_text().splitlines():
        m = _KEY.match(line)
        if m:
            indent = len(m.group(1))
            while stack and stack[-1][0] >= indent:
                stack.pop()
            stack.append((indent, m.group(2)))
            last = prefix + ".".join(k for _, k in stack)
            if _comment(m.group(3)):
                found[last] = _comment(m.group(3))
        elif last and line.startswith(" ") and line.lstrip().startswith("#"):
            found[last] = f"{found.get(last, '')} {line.strip().lstrip('#').strip()}".strip()
        else:
            last = None
    return found


def _header(path: Path) -> list[str]:
    """The comment lines at the top of a YAML file."""
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if not line.startswith("# @package"):
            lines.append(line.lstrip("#").strip())
    return lines


def _group_file(name: str, group: str, option: str) -> Path | None:
    for folder in option_folders(name, group):
        if (folder / f"{option}.yaml").exists():
            return folder / f"{option}.yaml"
    return None


def _leaves(node: DictConfig, prefix: str = ""):
    for key, value in node.items():
        path = f"{prefix}{key}"
        if isinstance(value, DictConfig):
            yield from _leaves(value, f"{path}.")
        else:
            shown = OmegaConf.to_container(value) if isinstance(value, ListConfig) else value
            yield path, "null" if shown is None else str(shown)


def _fits(name: str, group: str, option: str, folder, own: str, choices: dict) -> bool:
    """Whether ``group=option`` is one the controller it would run under declares (its scheme's
    ``ACCEPTS``), the other choices (or components' names) as they are: a law may set its own
    controller."""
    from ailc_cli.config.checks import accepts, package_option

    scheme = own
    if group == "law":
        scheme = OmegaConf.load(folder / f"{option}.yaml").get("scheme", own)
    elif choices.get("law") is not None:
        scheme = OmegaConf.load(folder.parent / "law" / f"{choices['law']}.yaml").get("scheme", own)
    chosen = {**choices, group: option}
    files = {g: _group_file(name, g, str(o)) for g, o in chosen.items() if o is not None}
    # a module (every plant and actuator, a law along the iterations): of the form needed
    modules = {g: f for g, f in files.items() if f is not None and _module_of(f, g) is not None}
    # a package option by name (its ACCEPTS), one's own by the form of its module alone
    named = [g for g in accepts(scheme) if g in chosen and (package_option(g, chosen[g])
                                                             or g not in modules)]  # fmt: skip
    if not all(chosen[g] in accepts(scheme)[g][0] for g in named):
        return False
    return all(_offers(path, scheme, g) for g, path in modules.items())


def _module_of(path, group: str) -> str | None:
    """The module that the YAML of ``group`` at ``path`` names (a law's: ``law.module``)."""
    node = OmegaConf.load(path)
    return OmegaConf.select(node, "law.module" if group == "law" else "module")


def _offers(path, scheme: str, group: str) -> bool:
    """Whether the YAML of ``group`` at ``path`` names a module of the form that controller
    ``scheme`` needs (its ``PLANT_FORM``, ``ACTUATOR_FORM`` or ``LAW_FORM``)."""
    from ailc_cli.components.extension import load
    from ailc_cli.components.form import form_of
    from ailc_cli.config.checks import FORMS_IN, controller

    module = _module_of(path, group)
    needs = getattr(controller(scheme), f"{group.upper()}_FORM", None)
    if module is None or needs is None:
        return False
    try:
        return form_of(load(str(module)), group, FORMS_IN[group]).offers(needs)
    except ValueError:  # a module that cannot be imported or declares no form: fits nothing
        return False


def experiment_help(name: str, overrides: list[str]) -> str:
    """The groups and keys of experiment ``name`` (with ``overrides``), defaults and meaning."""
    from ailc_cli.config.jobs import as_hydra, check, with_user

    (job,) = check(name, as_hydra(with_user(name, overrides)), multirun=False)
    cfg = job.with_hydra()
    choices = {g: o for g, o in cfg.hydra.runtime.choices.items() if not g.startswith("hydra")}
    path = experiment_file(name, overrides)  # the package's, or one of one's own (user=DIR)
    own = OmegaConf.load(path).scheme  # a law may set another controller
    given = {
        g: cfg[g].get("name") for g in COMPONENT_GROUPS if isinstance(cfg.get(g), DictConfig)
    }  # a node's name, where it has no group
    given.update(choices)
    meaning = comments(path)
    header = [folded for line in _header(path) for folded in _fold("", line)]
    lines = [f"usage: ailc run {name} [-m] [key=value ...]", *header]
    lines += ["", "config groups (group=option; the option used here):"]
    # a choice of one's own (user=DIR) is no package option: the others are listed without it
    known = {g: o for g, o in given.items() if _group_file(name, g, str(o)) is not None}
    for group, option in choices.items():
        path = _group_file(name, group, str(option))
        places = option_folders(name, group)
        folder = path.parent if path else next((f for f in places if f.is_dir()), None)
        options = sorted(p.stem for p in folder.glob("*.yaml")) if folder else []
        if group in COMPONENT_GROUPS:  # those a controller here takes
            options = [o for o in options if _fits(name, group, o, folder, own, known)]
        if path is None:
            options.append(f"{option} (user=DIR)")
        lines += _fold(f"  {f'{group} = {option}':<28} ", f"options: {', '.join(options)}")
        if path:
            global_ = "@package _global_" in path.read_text().split("\n", 1)[0]
            meaning.update(comments(path, "" if global_ else f"{group}."))
    lines += ["", "keys (key = default, and its meaning):"]
    shown: set[str] = set()
    for key, value in _leaves(OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])):
        parts = key.split(".")
        for mapping in (".".join(parts[:i]) for i in range(1, len(parts))):
            if mapping in meaning and mapping not in shown:  # a mapping's comment, once
                shown.add(mapping)
                lines += _fold(f"  {mapping + ':':<40} ", meaning[mapping])
        lines += _fold(f"  {f'{key} = {value}':<40} ", meaning.get(key, ""))
    return "\n".join(lines)


def _fold(head: str, text: str) -> list[str]:
    """``head`` and ``text`` folded at the terminal's width (a pipe's: 80) between words, never
    inside one: the text continues under its first column, or, where that leaves under 30
    columns, on lines of its own indented by six; a value or word longer than a line stays
    whole."""
    width = shutil.get_terminal_size().columns
    if len(head) + len(text) <= width or not text:
        return [(head + text).rstrip()]
    indent = len(head) if width - len(head) >= 30 else 6
    body = textwrap.wrap(text, width=width - indent, break_long_words=False,
                         break_on_hyphens=False)  # fmt: skip
    if indent == len(head):
        return [head + body[0], *(" " * indent + line for line in body[1:])]
    return [head.rstrip(), *(" " * indent + line for line in body)]


def run_help(args: list[str]) -> int:
    """``ailc run [NAME [overrides]] --help``: print the help; 0, or 2 for a bad NAME or key."""
    rest = [a for a in args if a not in ("-h", "--help", "-m", "--multirun")]
    names = experiments()
    if not rest:
        print(RUN_USAGE.format(names=", ".join(names)))
        return 0
    name = rest[0]
    try:
        experiment_file(name, rest[1:])
        print(experiment_help(name, rest[1:]))
    except ConfigError as exc:
        print(f"ailc: error: {exc}", file=sys.stderr)
        return 2
    return 0
