"""Chapter 1's filtered ILC (1.5) with A = Q (low-pass on v_{k−1} only), B = q1, C = q2; of the
form (1.5) (:mod:`ailc_cli.components.law`): b = [q1], c_p = q2, A = Q on v_{k−1} only."""

from __future__ import annotations

from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg) -> Coefficients:
    """Its coefficients of (1.5), from the config's gains."""
    c = Coefficients.repeating()
    return c._replace(b=[float(cfg.q1)], c_p=float(cfg.q2), filter_u_only=True)
