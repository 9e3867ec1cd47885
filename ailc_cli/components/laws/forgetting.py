"""Chapter 1's ILC with a forgetting factor (1.6): u_k = p u_{k−1} + q1 e_{k−1} + q2 e_k; of the
form (1.5) (:mod:`ailc_cli.components.law`): a = [p], b = [q1], c_p = q2."""

from __future__ import annotations

from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg) -> Coefficients:
    """Its coefficients of (1.5), from the config's gains."""
    return Coefficients.repeating()._replace(a=[float(cfg.p)], b=[float(cfg.q1)], c_p=float(cfg.q2))
