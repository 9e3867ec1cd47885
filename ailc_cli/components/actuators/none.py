"""No actuator nonlinearity, u = v, of the form u = v (:mod:`ailc_cli.components.actuator`);
conf/actuator/none.yaml."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.actuator import FORM_NONE, no_memory, no_memory_initial

FORM = FORM_NONE
update = no_memory  # memoryless
initial = no_memory_initial


class NoActuator(NamedTuple):
    """u = v: no parameters."""


def make(node) -> NoActuator:
    return NoActuator()


@njit(cache=True)
def identity(v: float, t: float, z: np.ndarray, a: NoActuator) -> float:
    """u = v."""
    return v


@njit(cache=True)
def actuate(v: float, t: float, z: np.ndarray, a: NoActuator) -> float:
    """u = v."""
    return v
