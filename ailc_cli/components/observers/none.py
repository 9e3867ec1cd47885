"""No observer (chapters 1-4): the controller measures the state it feeds back
(conf/observer/none.yaml)."""

from __future__ import annotations

from ailc_cli.components.observer import FORM_NONE

FORM = FORM_NONE
