"""Observers: what the output-feedback controllers see of the state, and their gains.

**The contract of an observer.** An observer is a config group (``conf/observer/<name>.yaml``,
chosen with ``observer=<name>``, its keys set with ``observer.<key>=...``) whose node names its
module by import path (``module: ailc_cli.components.observers.state``, or ``module:
my_observer`` found through ``ailc run ... user=DIR``), as every plant, actuator and law does.
The module defines

- ``FORM``: the form it offers, one of the :class:`~ailc_cli.components.form.Form`
  declarations here; a controller takes only observers of its ``OBSERVER_FORM``;
- ``gains(cfg) -> ...`` (forms (5.12) and (5.87)) or ``gains(cfg, m1_bound) -> ...`` (form
  (6.8)): the gains the controller's loop uses, from the config (the book's modules: the
  printed ones, or the observer's LMI solved and verified);
- optionally ``RULES`` (the ranges of its keys, ``observer.<key>``) and
  ``check(cfg, defaults)``, run before a run (not reading ``seed`` or ``save*``:
  :data:`ailc_cli.config.jobs.RECORDING`).

The forms:

- :data:`FORM_NONE`: the controller measures the state it feeds back (chapters 1-4, no gains);
- :data:`FORM_5_12`, (5.12) of §5.3: X̂' = A X̂ + K0 y + B(Ψ + v), A = A0 − K0 C, on one delayed
  output; ``gains`` gives K0 (2,), the P (2×2) that the driver of (5.36) uses and what to
  record of them (:func:`state_gains`: the LMI (5.11));
- :data:`FORM_5_87`, (5.87) of §5.4: ẑ' = A_c ẑ + K_o(z1 − ẑ1), A_c = A − B K_cᵀ, of the
  tracking error z1 = y − y_d (K_c is its controller's (5.95)); ``gains`` gives (k_o1, k_o2)
  (:func:`error_gains`);
- :data:`FORM_6_8`, (6.8)/(6.29) of §6.3: x̂1' = K1 z1 + x̂2, x̂2' = K2 z1 + f̂ + Ĝu − u_r, per
  joint; ``gains`` gives K0 = [K1; K2] (4×2), the P (4×4) of the drivers (6.42)-(6.43) and
  what to record (:func:`manipulator_gains`: the LMI (6.10), m1 defaulting to the arm's bound).

Each observer's input channel B(...) carries its controller's own estimates (Ψ + v of (5.35),
−K_cᵀẑ of (5.95), f̂ + Ĝu − u_r of (6.36)), and the P of its LMI enters its controller's
learning laws, so the equation is written in that controller's loop and an observer module
gives its gains: each controller takes the observers of the one form it is written with; the
state-feedback controllers take :data:`FORM_NONE`. An infeasible LMI is refused as a config
error (``observer.gain: lmi: ...``), checked before any simulation by :func:`check`.
"""

from __future__ import annotations

from functools import lru_cache
from types import ModuleType

import numpy as np
from omegaconf import DictConfig

from ailc_cli.components.extension import apply_rules, load, run_hook
from ailc_cli.components.form import Form, checked_form
from ailc_cli.errors import ConfigError

CONTRACT = "ailc_cli.components.observer"
FORMS_IN = CONTRACT  # where the observer forms are declared
# no observer: the controller measures the state it feeds back
FORM_NONE = Form("no observer", "observer", (), (), CONTRACT)
# the state observer (5.12), whose K0 and P (5.11) the controller of §5.3 uses
FORM_5_12 = Form("(5.12)", "observer", (("gains", 1),), (), CONTRACT)
# the error observer (5.87), whose ẑ the controller of §5.4 feeds back
FORM_5_87 = Form("(5.87)", "observer", (("gains", 1),), (), CONTRACT)
# the manipulator's observer (6.8)/(6.29), per joint, whose K0 and P (6.10) chapter 6 uses
FORM_6_8 = Form("(6.8)", "observer", (("gains", 2),), (), CONTRACT)


def observer_module(cfg) -> ModuleType:
    """The module of the config's observer (``observer.module``), checked against its form."""
    module = load(str(cfg.observer.module))
    checked_form(module, "observer", FORMS_IN)
    return module


@lru_cache(maxsize=64)
def _solve(chapter: int, Q: tuple[float, ...], lam: float | None, delta: float, m1: float,
           D2: float):  # fmt: skip
    """The observer LMI (5.11) (``chapter`` 5) or (6.10) (6), set up and solved in this one
    place, for the check before a run and for the run's gains alike (cached: a sweep asks
    once per request); an infeasible LMI is a ConfigError."""
    from ailc_cli.components import lmi

    try:
        return lmi.solve(np.diag(Q), chapter=chapter, lam=lam, delta=delta, m1=m1, D2=D2)
    except lmi.LMIInfeasible as exc:
        eq = "(6.10)" if chapter == 6 else "(5.11)"
        raise ConfigError(f"observer.gain: lmi: the LMI {eq} has no solution for observer.Q = "
                          f"{list(Q)}, observer.lam = {lam}, delta = {delta} ({exc}); use "
                          f"observer.gain=book or change them") from None  # fmt: skip


def _solved(cfg, chapter: int, m1: float, D2: float):
    """:func:`_solve` for the config's ``observer.Q`` (one entry per observer state: its
    length is checked with the config), ``observer.lam`` and ``delta``."""
    ob = cfg.observer
    return _solve(chapter, tuple(float(q) for q in ob.Q), None if ob.lam is None else
                  float(ob.lam), float(cfg.delta), float(m1), float(D2))  # fmt: skip


def check(cfg, defaults, m1_bound: float | None) -> None:
    """What the observer's module declares of itself, once a controller accepted it (its
    ``RULES``, then its ``check`` hook), and, with ``observer.gain=lmi``, that the LMI its
    gains come from has a solution: (5.11) of an observer of the form (5.12), (6.10) of one of
    the form (6.8), whose m1 defaults to
    ``m1_bound`` (the arm's (6.2); None: no arm to check it with, as where the controller
    refuses the plant)."""
    ob = cfg.get("observer")
    if not isinstance(ob, DictConfig) or ob.get("module") is None:
        return
    module = observer_module(cfg)
    apply_rules(cfg, module, "observer")
    run_hook(cfg, defaults, module, "observer")
    if ob.get("gain") != "lmi":
        return
    form = module.FORM
    if form == FORM_5_12:
        _solved(cfg, chapter=5, m1=1.0, D2=0.0)
    elif form == FORM_6_8 and (ob.m1 is not None or m1_bound is not None):
        _solved(cfg, chapter=6, m1=ob.m1 if ob.m1 is not None else m1_bound, D2=ob.D2)


def state_gains(cfg) -> tuple[np.ndarray, np.ndarray, dict]:
    """K0 (2,) and P (2×2) of the state observer (5.12): the book's printed values, or the LMI
    (5.11) solved for ``observer.Q`` (verified; an infeasible request raises ConfigError),
    and what to record of them."""
    from ailc_cli.components import lmi

    ob = cfg.observer
    if ob.gain == "book":
        return lmi.BOOK_K0_5.ravel(), lmi.BOOK_P5, {"observer_gain": "book"}
    res = _solved(cfg, chapter=5, m1=1.0, D2=0.0)
    info = {
        "observer_gain": "lmi", "lmi_K0": res.K0.ravel().tolist(), "lmi_P": res.P.tolist(),
        "lmi_lambda": res.lam, "lmi_eig_A": [str(x) for x in res.eig_A],
        "lmi_eig_ATP_PA": res.eig_lyap.tolist(),
    }  # fmt: skip
    return res.K0.ravel().copy(), res.P.copy(), info  # the cached solution stays as solved


def error_gains(cfg) -> tuple[float, float]:
    """K_o = (k_o1, k_o2) of the error observer (5.87), n = 2."""
    K_o = cfg.observer.K_o
    return float(K_o[0]), float(K_o[1])


def manipulator_gains(cfg, m1_bound: float) -> tuple[np.ndarray, np.ndarray, dict]:
    """K0 (4×2) and P (4×4) of the observer (6.8): the printed values of §6.5, or the LMI
    (6.10) solved for ``observer.Q`` with m1 (default ``m1_bound``: the manipulator's bound
    (6.2)) and D2, and what to record of them."""
    from ailc_cli.components import lmi

    ob = cfg.observer
    if ob.gain == "book":
        return lmi.BOOK_K0_6, lmi.BOOK_P6, {"observer_gain": "book"}
    m1 = float(ob.m1) if ob.m1 is not None else m1_bound
    res = _solved(cfg, chapter=6, m1=m1, D2=float(ob.D2))
    info = {"observer_gain": "lmi", "lmi_K0": res.K0.tolist(), "lmi_P": res.P.tolist(),
            "lmi_lambda": res.lam, "lmi_m1": m1,
            "lmi_eig_A": [str(x) for x in res.eig_A]}  # fmt: skip
    return res.K0.copy(), res.P.copy(), info
