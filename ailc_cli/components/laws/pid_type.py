"""Chapter 1's PID-type ILC: u_k = u_{k−1} + kp e_{k−1} + kd ė_{k−1} + ki ∫e_{k−1}; of the form
(1.5) (:mod:`ailc_cli.components.law`): a = [1], b = [kp], bd = [kd], bi = [ki]."""

from __future__ import annotations

from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg) -> Coefficients:
    """Its coefficients of (1.5), from the config's gains."""
    c = Coefficients.repeating()
    return c._replace(b=[float(cfg.kp)], bd=[float(cfg.kd)], bi=[float(cfg.ki)])
