"""Config checks that run before anything is simulated: :func:`validate` (the schema,
:mod:`ailc_cli.config.schema`, then the ranges), :func:`check_components` (the controller is
written for the components chosen) and :func:`check_physics` (the components' own hooks).

- ranges: each key lies in the range its owner declares (:func:`rules_of`: the run keys here,
  each controller's ``RULES`` and its law's ``LAW_RULES`` in its scheme module, each
  component's ``RULES`` in its module), and the run keys' rules that tie keys together (T/dt,
  x0 against x0_interval, ...) hold;
- physics, the hooks of their component: delays τ(t) ≥ 0 for all t (the plant's), M(q) > 0
  (chapter 6's arm), the observer LMI (5.11)/(6.10) solvable when ``observer.gain=lmi``, and
  the controller's own ``check`` (a classical law's control direction, a Q-filter's cutoff).

A violation raises :class:`ConfigError` with one line that names the key (its dotted path).
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path
from types import MappingProxyType

from omegaconf import DictConfig, ListConfig, OmegaConf

from ailc_cli import PACKAGE_DIR
from ailc_cli.components import actuator, law, manipulator, observer, plant
from ailc_cli.config.schema import check_finite, check_lengths, check_types
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import (
    Rule,
    apply,
    choice,
    count,
    is_number,
    names,
    positive,
    seed,
    show,
    tolerance,
)

# The experiments' YAML: conf/ at the top of a source checkout (an editable install), or the copy
# that a wheel ships inside the package (pyproject's package-dir: a non-editable install).
_SHIPPED = Path(PACKAGE_DIR) / "conf"
CONF_DIR = _SHIPPED if _SHIPPED.is_dir() else Path(PACKAGE_DIR).parent / "conf"
# The YAMLs' search paths name the package's conf folder through this variable; it is ailc's
# own, set here whatever the environment says (another value would compose other configs).
os.environ["AILC_CONF_DIR"] = str(CONF_DIR)


def option_folders(name: str, group: str) -> tuple[Path, Path]:
    """Where the options of ``group`` are for experiment ``name``, in Hydra's order: the
    experiment's own folder (``conf/NAME/GROUP``), then the shared one (``conf/GROUP``)."""
    return CONF_DIR / name / group, CONF_DIR / group


def _save_iterations(cfg: DictConfig) -> str | None:
    """``save_iterations``: null, or iteration numbers k in 1..iterations, or −1 (the last)."""
    ks, n = cfg.get("save_iterations"), cfg.get("iterations")
    if ks is None or not isinstance(n, int):
        return None
    want = f"null or a non-empty list of iterations k in 1..{n}, or −1 for the last"
    if not isinstance(ks, ListConfig) or not len(ks):
        return want
    ok = all(isinstance(k, int) and not isinstance(k, bool) and (k == -1 or 1 <= k <= n)
             for k in ks)  # fmt: skip
    return None if ok else want


# The ranges of the run keys every experiment has (conf/run/default.yaml, with iterations and T).
RUN_RULES: dict[str, Rule] = {
    "seed": seed,
    "iterations": count,
    "T": positive,
    "dt": positive,
    "diverge_bound": positive,
    "solver": choice("rk4", "trbdf2"),  # ailc_cli.engine.loop.RK4, TRBDF2
    "rtol": tolerance,
    "atol": positive,
    "save": choice("full", "metrics"),
    "save_every": count,
    "save_signals": names,  # names the loop has: traces.save_plan, through experiment.check_room
}

SCHEMES = ("chapter2", "chapter3", "chapter4", "chapter5", "chapter5_error", "chapter6",
           "classical", "scalar")  # fmt: skip


@functools.cache
def rules_of(scheme: str, law: str | None) -> MappingProxyType:
    """Every range rule for a config of controller ``scheme`` and law ``law``, each declared by
    its owner: the run keys'; each controller's ``RULES`` (a classical law runs around a
    chapter's config, whose keys keep their chapter's ranges; controllers that share a key
    declare one rule for it), those of the controller that runs last, with its law's own
    ``LAW_RULES`` (Chien's γ, the high-order law's lists); each component module's, under its
    group. Read-only: made once per pair, as a sweep checks every job."""
    rules = dict(RUN_RULES)
    for name in SCHEMES:
        rules.update(controller(name).RULES)
    running = controller(scheme)
    rules.update(running.RULES)
    rules.update(getattr(running, "LAW_RULES", {}).get(law, {}))
    return MappingProxyType(rules)  # a component's keys: its module's RULES, once accepted


# the run keys that check_values' ties read
TIED = frozenset({"T", "dt", "x0_interval", "x0", "rand", "save_iterations", "iterations"})


def check_values(cfg: DictConfig, only: frozenset[str] | None = None) -> None:
    """The range rules (:func:`rules_of`; ``only``: those of these top-level keys, the others
    as in a config that passed), and the rules that tie run keys together (:data:`TIED`;
    with ``only``, where it holds one of them)."""
    pair = (cfg.scheme, OmegaConf.select(cfg, "law.name"))
    apply(cfg, rules_of(*pair) if only is None else _only(*pair, only))
    if only is None or only & TIED:
        _ties(cfg)


@functools.lru_cache(maxsize=256)
def _only(scheme: str, law: str | None, only: frozenset[str]) -> MappingProxyType:
    """:func:`rules_of` of the top-level keys ``only``, in their order."""
    return MappingProxyType({k: rule for k, rule in rules_of(scheme, law).items()
                             if k.split(".", 1)[0] in only})  # fmt: skip


def _ties(cfg: DictConfig) -> None:
    """The rules that tie run keys together: dt divides T, x0 and x0_interval, rand,
    save_iterations against iterations."""
    steps = cfg.T / cfg.dt
    if cfg.dt > cfg.T or abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
        raise ConfigError(f"dt: expected a step that divides T = {cfg.T}, got {cfg.dt!r}")
    n = len(cfg.x0_interval)
    for i, pair in enumerate(cfg.x0_interval):
        if len(pair) != 2 or pair[0] > pair[1]:
            raise ConfigError(f"x0_interval: entry {i} must be [low, high], got {show(pair)}")
    if cfg.x0 is not None:
        if not isinstance(cfg.x0, ListConfig) or not all(is_number(x) for x in cfg.x0):
            raise ConfigError(f"x0: expected null or a list of {n} numbers, got {show(cfg.x0)}")
        if len(cfg.x0) != n:
            raise ConfigError(f"x0: expected {n} numbers (one per state), got {len(cfg.x0)}")
    rand = cfg.rand
    if not (rand == "uniform" or (is_number(rand) and math.isfinite(rand))):
        raise ConfigError(f"rand: expected 'uniform' or a number, got {rand!r}")
    problem = _save_iterations(cfg)
    if problem:
        raise ConfigError(f"save_iterations: expected {problem}, got {show(cfg.save_iterations)}")


def check_physics(cfg: DictConfig, defaults: DictConfig) -> None:
    """The hooks of the components and of the controller, after :func:`check_components`
    accepted them: the plant's delays ≥ 0 and nonlinearity, the actuator's dead zone, chapter
    6's arm positive definite, the observer's LMI solvable, the controller's own (a classical
    law's control direction, a Q-filter's cutoff)."""
    plant.check(cfg, defaults)
    actuator.check(cfg, defaults)
    arm = manipulator.of_config(cfg)
    if arm is not None:
        manipulator.check_inertia(cfg, defaults, arm)
    observer.check(cfg, defaults, None if arm is None else arm.inertia_bounds(arm.params)[0])
    hook = getattr(controller(cfg.scheme), "check", None)
    if hook is not None:
        hook(cfg)


COMPONENT_GROUPS = ("plant", "actuator", "observer", "law")


# What a controller module must offer (ailc_cli/schemes/__init__.py, rules 1, 2, 4-6).
CONTRACT = ("build", "STATES", "SIGNALS", "SIG", "ACCEPTS", "PLANT_FORM", "ACTUATOR_FORM",
            "OBSERVER_FORM", "RULES")  # fmt: skip


def controller(scheme: str):
    """The module of controller ``scheme``: the package's (``ailc_cli/schemes/<scheme>.py``),
    or a module of one's own that a law's YAML of one's own names (``scheme: MODULE``, its
    folder joined with ``user=DIR``), checked for the contract's names."""
    import importlib

    if scheme in SCHEMES:
        return importlib.import_module(f"ailc_cli.schemes.{scheme}")
    from ailc_cli.components.extension import load

    try:
        module = load(scheme)
    except ValueError as exc:
        raise ConfigError(f"scheme={scheme}: {exc}") from None
    missing = [name for name in CONTRACT if not hasattr(module, name)]
    if missing:
        raise ConfigError(f"scheme={scheme}: module {scheme!r} lacks {', '.join(missing)} (see "
                          "ailc_cli/schemes/__init__.py)")  # fmt: skip
    return module


def accepts(scheme: str) -> dict[str, tuple[tuple[str, ...], str]]:
    """The ``ACCEPTS`` of controller ``scheme``: per component group, (the options its loop
    reads, what it needs)."""
    return getattr(controller(scheme), "ACCEPTS", {})


# The key that names a component's module, by group: every plant's, actuator's, observer's and
# law's YAML names one (chapter 1's and §1.2.2's laws too, and the time-domain baselines).
MODULE_KEYS = {"plant": "plant.module", "law": "law.module", "actuator": "actuator.module",
               "observer": "observer.module"}  # fmt: skip
# Where each family's forms are declared (what a module's FORM must be one of).
FORMS_IN = {"plant": plant.FORMS_IN, "actuator": actuator.FORMS_IN, "law": law.FORMS_IN,
            "observer": observer.FORMS_IN}  # fmt: skip
# The groups whose every option is a module (the book's and one's own alike).
MODULE_GROUPS = ("plant", "actuator", "observer")


def check_module(cfg: DictConfig, scheme: str, group: str, choice: str | None = None,
                 chosen: str | None = None) -> None:  # fmt: skip
    """A plant (``plant.module``), a weight law (``law.module``) or an actuator
    (``actuator.module``): importable, of a form that offers the one the controller needs (its
    ``PLANT_FORM``, ``LAW_FORM`` or ``ACTUATOR_FORM``), with the functions of that form's
    contract (:class:`ailc_cli.components.form.Form`). A refusal names the option ``choice``
    where the module is the package's one that its YAML names (``chosen``), else the key."""
    from ailc_cli.components.actuator import FORM_BLACK_BOX
    from ailc_cli.components.extension import guarded, is_own, load
    from ailc_cli.components.form import form_of, shown

    attribute = f"{group.upper()}_FORM"  # PLANT_FORM, LAW_FORM, ACTUATOR_FORM, OBSERVER_FORM
    key = MODULE_KEYS[group]
    name = OmegaConf.select(cfg, key)
    # the book's module is named by the option that chose it, one's own (or another) by its key
    by_option = choice is not None and not is_own(str(name)) and name == chosen
    text = f"{group}={choice}" if by_option else f"{key}={name}"
    needs = getattr(controller(scheme), attribute, None)
    if needs is None and group not in accepts(scheme):
        raise ConfigError(f"{text}: {scheme}'s controller has no {group} to choose")
    if needs is None:
        raise ConfigError(f"{text}: {scheme}'s controller takes only its own {group}s "
                          f"({accepts(scheme)[group][1]})")  # fmt: skip
    try:  # the form first: what the controller needs decides which functions must be there
        module = load(str(name))
        offered = form_of(module, group, FORMS_IN[group])
        if offered.offers(needs):
            offered.check(module)
    except ValueError as exc:
        raise ConfigError(f"{text}: {exc}") from None
    if not offered.offers(needs):
        article = "an" if group[0] in "aeiou" else "a"
        if getattr(controller(scheme), "CHOSEN_BY_LAW", False) and group != "law":
            raise ConfigError(f"law={law_name(cfg)}: its controller ({scheme}) needs {article} "
                              f"{group} of the form {shown(needs)}, not {text} (of the form "
                              f"{offered})")  # fmt: skip
        raise ConfigError(f"{text}: the module offers {article} {group} of the form {offered}; "
                          f"{scheme}'s controller needs {shown(needs)}")  # fmt: skip
    if group == "plant" and cfg.get("estimates") == "true_model":  # chapter 6's wiring check
        missing = [f for f in ("f_true", "g_true") if not hasattr(module, f)]
        if missing:
            raise ConfigError(f"estimates=true_model: {text} defines no {' or '.join(missing)} "
                              "(the true f and M^{-1} of (6.4) that it uses)")  # fmt: skip
    if group == "actuator" and offered.offers(FORM_BLACK_BOX):  # its memory, as the loop reads it
        from ailc_cli.components.actuator import black_box_actuator

        guarded(text, module, "make(node) or initial(A)",
                lambda: black_box_actuator(cfg.actuator), (ValueError,))  # fmt: skip


def package_option(group: str, option: str | None) -> bool:
    """Whether ``group=option`` is one of the package's (conf/<group>/<option>.yaml)."""
    return option is not None and (CONF_DIR / group / f"{option}.yaml").is_file()


def law_name(cfg: DictConfig) -> str | None:
    """The name of the config's law (``law.name``)."""
    return OmegaConf.select(cfg, "law.name")


def check_components(cfg: DictConfig, choices: DictConfig, defaults: DictConfig) -> None:
    """Refuse a component that the controller of ``cfg.scheme`` is not written for, so that a
    run never records one it did not simulate. Every plant and actuator is a module (its node's
    ``module``), and a law along the iterations names one (``law.module``): each is checked by
    the form it offers (:func:`check_module`; ``defaults``: the experiment as its group choices
    compose it, to tell the option's module from another set by a value override). A law is
    also chosen by name unless it is one's own (its YAML not the package's): the book's laws
    set their controller's gains. The other groups are chosen by name: the controller's
    ``ACCEPTS`` maps a group to (the options its loop reads, what it needs), checked for the
    option chosen (``choices``: Hydra's ``hydra.runtime.choices``) and the ``name`` the group's
    node carries (a value override may set it); a component group the controller does not
    declare is refused. A controller that its law brings (``CHOSEN_BY_LAW``: the law's YAML
    sets ``scheme``) has the law named in what it refuses: that is the choice that set it."""
    scheme = cfg.get("scheme")
    declared = accepts(scheme)
    by_law = getattr(controller(scheme), "CHOSEN_BY_LAW", False)
    groups = ("law", *(g for g in COMPONENT_GROUPS if g != "law")) if by_law else COMPONENT_GROUPS
    for group in MODULE_GROUPS:
        if OmegaConf.select(cfg, MODULE_KEYS[group]) is None:
            raise ConfigError(f"{group}={choices.get(group)}: its YAML names no module "
                              f"({MODULE_KEYS[group].split('.')[-1]}: an import path; see "
                              "docs/extending.md)")  # fmt: skip
    by_name = package_option("law", choices.get("law"))  # the book's law: its name first
    for group, key in MODULE_KEYS.items():
        if OmegaConf.select(cfg, key) is not None and not (group == "law" and by_name):
            check_module(cfg, scheme, group, choices.get(group), OmegaConf.select(defaults, key))
            groups = tuple(g for g in groups if g != group)  # a law of one's own: its form
    for group in groups:
        node = cfg.get(group)
        named = node.get("name") if isinstance(node, DictConfig) else node
        given = [(f"{group}={choices.get(group)}", choices.get(group)),
                 (f"{group}.name={named}", named)]  # fmt: skip
        for text, option in given:
            if option is None:
                continue
            if group not in declared:
                raise ConfigError(f"{text}: {scheme}'s controller has no {group} to choose")
            options, needs = declared[group]
            if option in options:
                continue
            if by_law and group != "law":
                raise ConfigError(f"law={law_name(cfg)}: its controller ({scheme}) needs "
                                  f"{needs}, not {text}")  # fmt: skip
            raise ConfigError(f"{text}: {scheme}'s controller needs {needs}")
        if named is not None and choices.get(group) is not None and named != choices.get(group):
            raise ConfigError(f"{group}.name={named}: {group}={choices.get(group)} is the option "
                              f"chosen; choose another with {group}=...")  # fmt: skip
        if group == "law" and OmegaConf.select(cfg, "law.module") is not None:  # and its form
            check_module(cfg, scheme, "law", choices.get("law"),
                         OmegaConf.select(defaults, "law.module"))  # fmt: skip


# What every experiment's YAML sets beside the run keys (conf/run/default.yaml): an experiment
# of one's own too (docs/extending.md, "A controller of one's own").
EXPERIMENT_KEYS = ("scheme", "experiment.number", "iterations", "T", "x0_interval", "rand",
                   "reference")  # fmt: skip


# The top-level keys whose values decide which rules apply (rules_of) and what the components
# check (check_components) reads beside them.
DECIDING = frozenset({"scheme", "estimates", *COMPONENT_GROUPS})


def validate(cfg: DictConfig, defaults: DictConfig, only: frozenset[str] | None = None) -> None:
    """Raise :class:`ConfigError` unless ``cfg`` is fit to run (``defaults``: the experiment
    composed with the same group choices, the schema).

    ``only``: the top-level keys whose values may differ from ``defaults``, which passed these
    checks itself and holds no interpolation, none of them a key of :data:`DECIDING`: the
    checks of one key (finite, typed, in range) run for those keys alone, in the order of the
    full check, so that the first refusal is the one the full check gives; the checks that tie
    keys together (the run keys' ties) run whole where ``only`` holds one of their keys.
    (None: every key.)"""
    for key in EXPERIMENT_KEYS if only is None else ():  # else ``defaults`` passed this
        if OmegaConf.select(defaults, key) is None:
            raise ConfigError(f"{key}: every experiment's YAML sets it (see docs/extending.md, "
                              "'A controller of one's own')")  # fmt: skip
    if cfg.get("scheme") != defaults.get("scheme"):  # the controller is the experiment's own
        raise ConfigError(f"scheme: set by the experiment and its law ({defaults.get('scheme')!r}"
                          f"), got {cfg.get('scheme')!r}")  # fmt: skip
    check_finite(cfg, only=only)
    check_types(cfg, defaults, only=only)
    check_lengths(cfg, defaults, only=only)
    check_values(cfg, only=only)


def experiment_file(name: str, args: list[str] = ()) -> Path:
    """The YAML of experiment ``name``: the package's (``conf/NAME.yaml``) or, where ``args``
    join a folder of one's own (``user=DIR``), one of one's own (``DIR/NAME.yaml``: a
    controller's experiment, docs/extending.md); ConfigError naming both places otherwise."""
    if (CONF_DIR / f"{name}.yaml").is_file():
        return CONF_DIR / f"{name}.yaml"
    users = [a.split("=", 1)[1] for a in args if a.startswith("user=")]
    own = [Path(u).expanduser().resolve() / f"{name}.yaml" for u in users]
    if own and own[-1].is_file():
        return own[-1]
    where = f", nor {own[-1]}" if own else " (one of one's own: its folder with user=DIR)"
    raise ConfigError(f"unknown experiment '{name}'; available: {', '.join(experiments())}"
                      f"{where}")  # fmt: skip


def experiments() -> dict[str, list[str]]:
    """Experiment configs and their book experiment numbers."""
    found = {}
    for path in sorted(CONF_DIR.glob("*.yaml")):
        exp_dir = CONF_DIR / path.stem / "exp"
        found[path.stem] = sorted(p.stem for p in exp_dir.glob("*.yaml"))
    return found
