"""Nussbaum-type functions (Definition 4.1, (4.7)-(4.8)) for an unknown control direction.

A continuous N(ζ) is of Nussbaum type when
lim sup_{s→+∞} (1/s) ∫_0^s N(ζ) dζ = +∞  (4.7)  and  lim inf_{s→+∞} (1/s) ∫_0^s N(ζ) dζ = −∞  (4.8).
The book lists ζ² cos ζ, ζ² sin ζ and exp(ζ²) cos(πζ/2) (§4.2.3) and proves (4.9)-(4.11) for
ζ² sin ζ. Lemma 4.1 needs an *even* smooth N: ζ² cos ζ and exp(ζ²) cos(πζ/2) are even,
ζ² sin ζ is odd (offered because the book names it, but Lemma 4.1 does not cover it).
The default is ζ² cos ζ (spec decision: even and smooth, listed first).
"""

from __future__ import annotations

import math

from numba import njit

ZETA2_COS, ZETA2_SIN, EXP_ZETA2_COS = 0, 1, 2

KINDS = {"zeta2_cos": ZETA2_COS, "zeta2_sin": ZETA2_SIN, "exp_zeta2_cos": EXP_ZETA2_COS}


@njit(cache=True)
def nussbaum(kind: int, zeta: float) -> float:
    """N(ζ): ζ² cos ζ (``ZETA2_COS``), ζ² sin ζ (``ZETA2_SIN``) or exp(ζ²) cos(πζ/2)
    (``EXP_ZETA2_COS``), §4.2.3."""
    if kind == ZETA2_COS:
        return zeta * zeta * math.cos(zeta)
    if kind == ZETA2_SIN:
        return zeta * zeta * math.sin(zeta)
    return math.exp(zeta * zeta) * math.cos(0.5 * math.pi * zeta)


def kind_of(name: str) -> int:
    """The integer switch for a config name (``zeta2_cos``, ``zeta2_sin``, ``exp_zeta2_cos``)."""
    return KINDS[name]


def nussbaum_kind(v) -> str | None:
    """The range rule of a config's ``nussbaum`` key: one of :data:`KINDS`."""
    return None if v in KINDS else " or ".join(repr(c) for c in KINDS)
