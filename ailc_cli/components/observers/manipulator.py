"""The manipulator's observer (6.8)/(6.29) of §6.3, of the form (6.8)
(:mod:`ailc_cli.components.observer`): x̂1' = K1 z1 + x̂2, x̂2' = K2 z1 + f̂ + Ĝu − u_r per joint;
K0 and P the book's printed ones or from the LMI (6.10) (conf/observer/manipulator.yaml)."""

from __future__ import annotations

from ailc_cli.components.observer import FORM_6_8, manipulator_gains
from ailc_cli.ranges import choice, non_negative, positive, q_diag

FORM = FORM_6_8
gains = manipulator_gains  # K0, P and what to record, from observer.gain, .Q, .lam, .m1, .D2

# The ranges of its keys (``observer.<key>``).
RULES = {"gain": choice("book", "lmi"), "Q": q_diag, "m1": positive, "D2": non_negative}
