"""Every experiment × exp × variant, and each component group swapped for each of its options one
at a time, composed, checked and built without integrating (what ``ailc run`` does before it
simulates): a choice either builds a closed loop whose controller declares it (its scheme's
``ACCEPTS``), or is refused with one line that names the group and the option (exit 2 in the
CLI), never by a failure inside the build."""

from __future__ import annotations

import os

import pytest

from ailc_cli.config.checks import CONF_DIR, accepts, experiments
from ailc_cli.config.jobs import check, quote_exp
from ailc_cli.errors import ConfigError
from ailc_cli.running.experiment import check_room

GROUPS = ("plant", "actuator", "observer", "law")


def _options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


def _variants(name: str) -> list[str | None]:
    folder = CONF_DIR / name / "variant"
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else [None]


CASES = [
    *[(name, [f"exp={e}"] + ([f"variant={v}"] if v else []))
      for name, exps in experiments().items() for e in exps for v in _variants(name)],
    *[(name, [f"{g}={o}"]) for name in experiments() for g in GROUPS for o in _options(g)
      if (CONF_DIR / f"{name}.yaml").read_text().count(f"- {g}:")],
]  # fmt: skip


@pytest.fixture(autouse=True)
def _conf_dir(monkeypatch):
    monkeypatch.setenv("AILC_CONF_DIR", str(CONF_DIR))


@pytest.mark.parametrize(("name", "overrides"), CASES, ids=[" ".join([n, *o]) for n, o in CASES])
def test_a_choice_builds_as_declared_or_is_refused_by_name(name, overrides, tmp_path) -> None:
    try:
        (job,) = check(name, quote_exp(overrides), multirun=False)
        ((loop, _),) = check_room([job], 1, str(tmp_path))
    except ConfigError as exc:
        group, _, option = overrides[0].partition("=")
        assert group in GROUPS, f"{name} {overrides}: the book's own configs must build: {exc}"
        assert str(exc).startswith(f"{group}={option}: "), str(exc)
        return
    choices = job.base.hydra.runtime.choices
    declared = accepts(job.cfg.scheme)
    for group in GROUPS:
        node = job.cfg.get(group)
        named = node.get("name") if hasattr(node, "get") else node
        for option in (choices.get(group), named):
            assert option is None or option in declared[group][0], f"{group}: {option} undeclared"
    assert loop.states and loop.signals and os.listdir(tmp_path) == []  # built, nothing written


@pytest.mark.parametrize(
    ("name", "overrides", "message"),
    [
        ("chapter2", ["actuator.name=backlash"], "actuator.name=backlash: chapter2's controller"),
        ("chapter5", ["actuator.name=none"], "actuator.name=none: chapter5's controller needs"),
        ("chapter6", ["actuator=saturation"], "actuator=saturation: chapter6's controller"),
        ("chapter5", ["observer.name=error"], "observer.name=error: chapter5's controller needs"),
        (
            "chapter2",
            ["law=p_type", "actuator.name=saturation"],
            "law=p_type: its controller (classical) needs a dead zone (2.3), a backlash-like "
            "hysteresis (4.3), none or a module of one's own (ailc_cli.components.actuator), not "
            "actuator.name=saturation",
        ),
    ],
)
def test_a_component_renamed_by_a_value_override_is_refused(name, overrides, message) -> None:
    """The name a group's node carries is checked as its option is: a run cannot record a
    component (``actuator: {name: backlash}``) that its loop does not read."""
    with pytest.raises(ConfigError) as refused:
        check(name, overrides, multirun=False)
    assert str(refused.value).startswith(message), str(refused.value)


@pytest.mark.parametrize("name", list(experiments()))
def test_the_help_lists_the_component_options_that_pass_the_checks(name) -> None:
    """``ailc run NAME --help`` lists, for plant, actuator and law, just the options that the
    checks accept (with the other choices at their defaults)."""
    from ailc_cli.cli.help import experiment_help

    for line in experiment_help(name, []).splitlines():
        group = line.split("=")[0].strip()
        if group not in GROUPS or "options:" not in line:
            continue
        listed = line.split("options:")[1].strip().split(", ")
        for option in _options(group):
            try:
                check(name, [f"{group}={option}"], multirun=False)
                passes = True
            except ConfigError:
                passes = False
            assert passes == (option in listed), f"{name} {group}={option}: listed {listed}"
