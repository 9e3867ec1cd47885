"""Chapter 1's closed-loop P-type ILC (1.2): u_k(t) = u_{k−1}(t) + q e_k(t); of the form (1.5)
(:mod:`ailc_cli.components.law`): a = [1], c_p = q."""

from __future__ import annotations

from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg) -> Coefficients:
    """Its coefficients of (1.5), from the config's gains."""
    return Coefficients.repeating()._replace(c_p=float(cfg.q))
