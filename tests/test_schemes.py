"""The contract of a scheme module (ailc_cli/schemes/__init__.py), checked of every controller
the package ships: what a controller of one's own must offer too."""

from __future__ import annotations

import inspect

import pytest

from ailc_cli.components.form import Form
from ailc_cli.config.checks import COMPONENT_GROUPS, SCHEMES, controller
from ailc_cli.engine.loop import ClosedLoop
from ailc_cli.running.experiment import build_loop, compose

# One experiment per controller, as the book composes it (a classical law around chapter 2).
BUILT = {"chapter2": ("chapter2", []), "chapter3": ("chapter3", []), "chapter4": ("chapter4", []),
         "chapter5": ("chapter5", []), "chapter5_error": ("chapter5_error", []),
         "chapter6": ("chapter6", []), "classical": ("chapter2", ["law=pd_type"]),
         "scalar": ("scalar", [])}  # fmt: skip


@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_module_offers_the_contract(scheme):
    """Rules 1, 2 and 4-8: build(cfg); STATES, SIGNALS and SIG by name; ACCEPTS per component
    group; the forms it takes; RULES (and LAW_RULES) of callables; check(cfg); a bool
    CHOSEN_BY_LAW."""
    module = controller(scheme)
    assert list(inspect.signature(module.build).parameters) == ["cfg"]
    for names in (module.STATES, module.SIGNALS):
        assert all(isinstance(n, str) for n in names) and len(set(names)) == len(names)
    assert module.SIG._fields == tuple(module.SIGNALS)
    assert tuple(module.SIG) == tuple(range(len(module.SIGNALS)))
    assert set(module.ACCEPTS) <= set(COMPONENT_GROUPS)
    for options, needs in module.ACCEPTS.values():
        assert all(isinstance(o, str) for o in options) and isinstance(needs, str) and needs
    assert isinstance(module.PLANT_FORM, Form) and module.PLANT_FORM.family == "plant"
    assert isinstance(module.ACTUATOR_FORM, Form) and module.ACTUATOR_FORM.family == "actuator"
    law = getattr(module, "LAW_FORM", None)  # one form, or a tuple of the forms it takes
    laws = law if isinstance(law, tuple) else () if law is None else (law,)
    assert (law is None or laws) and all(isinstance(f, Form) and f.family == "law" for f in laws)
    tables = [module.RULES, *getattr(module, "LAW_RULES", {}).values()]
    assert all(isinstance(k, str) and callable(r) for t in tables for k, r in t.items())
    if hasattr(module, "check"):
        assert list(inspect.signature(module.check).parameters) == ["cfg"]
    assert getattr(module, "CHOSEN_BY_LAW", False) in (True, False)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_build_gives_a_closed_loop_with_the_declared_columns(scheme):
    """Rule 1 and 2: build of an experiment's checked config is a ClosedLoop whose state and
    signal columns begin with STATES and SIGNALS, in order."""
    name, overrides = BUILT[scheme]
    cfg = compose(name, overrides)
    assert cfg.scheme == scheme
    loop = build_loop(cfg)
    module = controller(scheme)
    assert isinstance(loop, ClosedLoop)
    assert loop.states[: len(module.STATES)] == list(module.STATES)
    assert loop.signals[: len(module.SIGNALS)] == list(module.SIGNALS)
