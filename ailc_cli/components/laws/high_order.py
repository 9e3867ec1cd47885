"""Chapter 1's high-order ILC (1.4): u_k = Σ_i a_i u_{k−i}(t) + Σ_i b_i e_{k−i}(t), i = 1..n; of
the form (1.5) (:mod:`ailc_cli.components.law`): a = [a_1..a_n], b = [b_1..b_n]."""

from __future__ import annotations

from ailc_cli.components.law import FORM_1_5, Coefficients

FORM = FORM_1_5


def coefficients(cfg) -> Coefficients:
    """Its coefficients of (1.5), the lists a and b padded with zeros to one length n."""
    a, b = [float(x) for x in cfg.a], [float(x) for x in cfg.b]
    n = max(len(a), len(b))
    a, b = a + [0.0] * (n - len(a)), b + [0.0] * (n - len(b))
    return Coefficients.repeating()._replace(a=a, b=b, bd=[0.0] * n, bi=[0.0] * n)
