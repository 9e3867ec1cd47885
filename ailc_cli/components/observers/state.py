"""The state observer (5.12) of §5.3, of the form (5.12) (:mod:`ailc_cli.components.observer`):
X̂' = A X̂ + K0 y + B(Ψ + v); K0 and P the book's printed ones or from the LMI (5.11)
(conf/observer/state.yaml)."""

from __future__ import annotations

from ailc_cli.components.observer import FORM_5_12, state_gains
from ailc_cli.ranges import choice, q_diag

FORM = FORM_5_12
gains = state_gains  # K0, P and what to record, from observer.gain, .Q, .lam and delta

# The ranges of its keys (``observer.<key>``).
RULES = {"gain": choice("book", "lmi"), "input": choice("v", "u"), "Q": q_diag}
