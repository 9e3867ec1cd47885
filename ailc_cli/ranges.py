"""The range rules a scheme or a component declares for its keys (its ``RULES``): each takes a
value and returns None where it is in range, else what was expected; :func:`apply` checks a
config against a table of them. Below every layer: the schemes and components that declare
rules and the config checks that apply them all import it."""

from __future__ import annotations

import math
from collections.abc import Callable

from omegaconf import DictConfig, ListConfig, OmegaConf

from ailc_cli.errors import ConfigError

Rule = Callable[[object], "str | None"]


def is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def show(v) -> str:
    if isinstance(v, DictConfig | ListConfig):
        return str(OmegaConf.to_container(v))
    return repr(v)


def positive(v) -> str | None:
    return None if v > 0 and math.isfinite(v) else "a finite number > 0"


def non_negative(v) -> str | None:
    return None if v >= 0 and math.isfinite(v) else "a finite number ≥ 0"


def tolerance(v) -> str | None:
    return None if 1e-14 <= v < 1 else "a number in [1e-14, 1)"


def open_unit(v) -> str | None:
    return None if 0 < v < 1 else "a number in (0, 1)"


def above_one(v) -> str | None:
    return None if v > 1 and math.isfinite(v) else "a finite number > 1 (Lemma 2.2)"


def count(v) -> str | None:
    return None if isinstance(v, int) and v >= 1 else "a whole number ≥ 1"


def seed(v) -> str | None:
    ok = isinstance(v, int) and 0 <= v <= 2**63 - 1
    return None if ok else "a whole number in [0, 2**63 − 1] (an HDF5 int64 attribute)"


def unit_sign(v) -> str | None:
    return None if v in (1, -1) else "+1 or −1"


def choice(*options: str) -> Rule:
    def rule(v) -> str | None:
        return None if v in options else " or ".join(repr(o) for o in options)

    return rule


def q_diag(v) -> str | None:
    ok = isinstance(v, ListConfig) and len(v) >= 1 and all(is_number(x) and x > 0 for x in v)
    return None if ok else "a list of numbers > 0 (the diagonal of Q > 0)"


def gain_pair(v) -> str | None:
    ok = isinstance(v, ListConfig) and len(v) == 2 and all(is_number(x) and x > 0 for x in v)
    return None if ok else "a list of 2 numbers > 0 (n = 2)"


def null_or_positive(v) -> str | None:
    ok = is_number(v) and v > 0 and math.isfinite(v)
    return None if ok else "null or a finite number > 0"


def null_or_non_negative(v) -> str | None:
    ok = is_number(v) and v >= 0 and math.isfinite(v)
    return None if ok else "null or a finite number ≥ 0"


def names(v) -> str | None:
    ok = isinstance(v, ListConfig) and len(v) >= 1 and all(isinstance(x, str) for x in v)
    return None if ok else "null or a non-empty list of state and signal names"


def apply(cfg: DictConfig, rules: dict[str, Rule], prefix: str = "") -> None:
    """Raise ConfigError, naming the key, for the first value of ``cfg`` out of its rule's
    range; ``rules`` maps a dotted key (under ``prefix``; "" is the node itself) to its
    rule; a key that is absent or null is not checked."""
    for key, rule in rules.items():
        path = f"{prefix}.{key}" if prefix and key else prefix or key
        value = OmegaConf.select(cfg, path)
        if value is None:
            continue
        problem = rule(value)
        if problem:
            raise ConfigError(f"{path}: expected {problem}, got {value!r}")
