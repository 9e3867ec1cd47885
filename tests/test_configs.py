"""Every experiment × exp × variant, and each component group swapped for each of its options one
at a time, composed, checked and built without integrating (what ``ailc run`` does before it
simulates): a choice either builds a closed loop whose controller declares it (its scheme's
``ACCEPTS``), or is refused with one line that names the group and the option (exit 2 in the
CLI), never by a failure inside the build."""

from __future__ import annotations

import os

import pytest
from omegaconf import OmegaConf

from ailc_cli.components.extension import load
from ailc_cli.components.form import form_of
from ailc_cli.config.checks import (
    CONF_DIR,
    FORMS_IN,
    MODULE_GROUPS,
    MODULE_KEYS,
    accepts,
    controller,
    experiments,
)
from ailc_cli.config.jobs import as_hydra, check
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
        (job,) = check(name, as_hydra(overrides), multirun=False)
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
        module = OmegaConf.select(job.cfg, MODULE_KEYS[group]) if group in MODULE_KEYS else None
        if group in MODULE_GROUPS or module is not None:  # of the form the controller needs
            needs = getattr(controller(job.cfg.scheme), f"{group.upper()}_FORM")
            assert form_of(load(node.module), group, FORMS_IN[group]).offers(needs), group
            continue
        named = node.get("name") if hasattr(node, "get") else node
        for option in (choices.get(group), named):
            assert option is None or option in declared[group][0], f"{group}: {option} undeclared"
    assert loop.states and loop.signals and os.listdir(tmp_path) == []  # built, nothing written


@pytest.mark.parametrize(
    ("name", "overrides", "message"),
    [
        ("chapter2", ["actuator.module=ailc_cli.components.actuators.backlash"],
         "actuator.module=ailc_cli.components.actuators.backlash: the module offers an actuator "
         "of the form u = A(v, t, z); chapter2's controller needs (2.3)"),
        ("chapter5", ["actuator.module=ailc_cli.components.actuators.none"],
         "actuator.module=ailc_cli.components.actuators.none: the module offers an actuator of "
         "the form u = v; chapter5's controller needs (5.3)"),
        ("chapter6", ["actuator=saturation"], "actuator=saturation: the module offers an "
         "actuator of the form (5.3); chapter6's controller needs u = v"),
        ("chapter5", ["observer.module=ailc_cli.components.observers.error"],
         "observer.module=ailc_cli.components.observers.error: the module offers an observer of "
         "the form (5.87); chapter5's controller needs (5.12)"),
        (
            "chapter2",
            ["law=p_type", "actuator.module=ailc_cli.components.actuators.saturation"],
            "law=p_type: its controller (classical) needs an actuator of the form "
            "u = A(v, t, z), not actuator.module=ailc_cli.components.actuators.saturation (of "
            "the form (5.3))",
        ),
        ("chapter2", ["actuator.name=backlash"], "actuator.name: unknown key for chapter2"),
    ],
)  # fmt: skip
def test_a_component_renamed_by_a_value_override_is_refused(name, overrides, message) -> None:
    """The module a group's node names is checked as its option is, a value override's too: a
    run cannot record a component (``actuator: {module: ...backlash}``) that its loop does not
    read; a node has no name to rename it by."""
    with pytest.raises(ConfigError) as refused:
        check(name, overrides, multirun=False)
    assert str(refused.value).startswith(message), str(refused.value)


@pytest.mark.parametrize("name", list(experiments()))
def test_the_help_lists_the_component_options_that_pass_the_checks(name, monkeypatch) -> None:
    """``ailc run NAME --help`` lists, for plant, actuator and law, just the options that the
    checks accept (with the other choices at their defaults)."""
    from ailc_cli.cli.help import experiment_help

    monkeypatch.setenv("COLUMNS", "1000")  # each group's options on one line (no folding)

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


PROBES = [-1, 0, 1e-15, 0.5, 1, 1.5, 3, 2**63, "x", "book", "printed", None]


def _verdict(rule, value) -> str | None:
    try:
        return rule(value)
    except TypeError:
        return "TypeError"


def test_controllers_that_share_a_key_declare_one_rule() -> None:
    """Each controller declares the ranges of its own keys (its ``RULES``, no global table);
    where two declare the same key, their rules give the same verdict on every probe, so no
    key's range depends on which controller's declaration was read first."""
    from ailc_cli.config.checks import SCHEMES, controller

    seen: dict = {}
    for scheme in SCHEMES:
        for key, rule in controller(scheme).RULES.items():
            if key in seen:
                first, other = seen[key]
                assert [_verdict(rule, v) for v in PROBES] == \
                    [_verdict(other, v) for v in PROBES], (key, scheme, first)  # fmt: skip
            else:
                seen[key] = scheme, rule
    assert {"lam", "q1", "gamma", "nn.xi", "qfilter.cutoff", "kp"} <= set(seen)


@pytest.mark.parametrize(("name", "overrides", "message"), [
    ("scalar", ["law=chien", "gamma=1"], None),  # Chien's γ ∈ [0, 1] (1.20)
    ("scalar", ["law=chien", "gamma=1.5"], "gamma: expected a number in [0, 1] (1.20)"),
    ("chapter3", ["gamma=1"], "gamma: expected a number in (0, 1), got 1"),  # the mixed laws' γ
    ("chapter2", ["law=high_order", "b=[0.5,0.2]"], None),  # b_1..b_n of (1.4)
    ("chapter2", ["law=high_order", "b=[0.5,nan]"], "b[1]: expected a finite number"),
    ("chapter2", ["b=1"], "b: expected a finite number > 1 (Lemma 2.2), got 1"),
    ("chapter2", ["actuator.b_l=0.5"], "actuator.b_l: expected a number ≤ 0 (2.3)"),
    ("chapter3", ["plant.tau1.c=0.01"], "plant.tau1.c: a delay must be ≥ 0 for all t"),
])  # fmt: skip
def test_a_law_or_component_ranges_its_own_keys(name, overrides, message) -> None:
    """A law that ranges a key its own way declares it (``LAW_RULES``), as a component declares
    its keys' ranges and physics (``RULES`` and its check hook): the same key is accepted or
    refused by whose it is."""
    if message is None:
        check(name, overrides, multirun=False)
        return
    with pytest.raises(ConfigError, match=None) as exc:
        check(name, overrides, multirun=False)
    assert str(exc.value).startswith(message), str(exc.value)
