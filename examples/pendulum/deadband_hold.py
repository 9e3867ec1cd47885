"""A deadband hold actuator, not in the book (the contract: ``ailc_cli.components.actuator``). The
output holds its last value until the command has moved a threshold δ away from it, then follows the
command:

    u(t) = u_n     if |v(t) − u_n| < δ,
    u(t) = v(t)    otherwise,

u_n the output at the last grid point: the valve or the DAC that ignores changes below its
resolution. Its memory is z = [u_n], rolled once per grid point; u_k(0) = ``u0``. It leaves a
bounded input error |u − v| < δ, a disturbance the controller's robust term must absorb.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ailc_cli.components.actuator import FORM_BLACK_BOX

FORM = FORM_BLACK_BOX  # a black-box actuator: u from v, t and its memory z


class DeadbandHold(NamedTuple):
    delta: float
    u0: float


def make(node) -> DeadbandHold:
    return DeadbandHold(float(node.delta), float(node.u0))


@njit(cache=True)
def actuate(v, t, z, A):
    """u from v and the held output z[0]; never writes z."""
    if math.fabs(v - z[0]) < A.delta:
        return z[0]
    return v


@njit(cache=True)
def update(z, u, v, A):
    """At each grid point, after its signals: the output just applied is held."""
    z[0] = u


def initial(A) -> np.ndarray:
    """The memory at the start of each iteration: u_k(0) holds u0."""
    return np.array([A.u0])
