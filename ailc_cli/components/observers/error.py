"""The error observer (5.87) of §5.4, of the form (5.87) (:mod:`ailc_cli.components.observer`):
ẑ' = A_c ẑ + K_o(z1 − ẑ1) (conf/observer/error.yaml)."""

from __future__ import annotations

from ailc_cli.components.observer import FORM_5_87, error_gains
from ailc_cli.ranges import gain_pair

FORM = FORM_5_87
gains = error_gains  # (k_o1, k_o2) from observer.K_o

# The ranges of its keys (``observer.<key>``).
RULES = {"K_o": gain_pair}
