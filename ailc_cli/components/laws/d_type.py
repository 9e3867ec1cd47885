"""Chapter 1's Arimoto's D-type ILC: u_k(t) = u_{k−1}(t) + kd ė_{k−1}(t); of the form (1.5)
(:mod:`ailc_cli.components.law`): a = [1], bd = [kd]."""

from __future__ import annotations

from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg) -> Coefficients:
    """Its coefficients of (1.5), from the config's gains."""
    return Coefficients.repeating()._replace(bd=[float(cfg.kd)])
