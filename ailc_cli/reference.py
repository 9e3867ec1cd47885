"""Desired trajectories: sums of sinusoids, with their exact derivatives (Assumption 2.5).

y_d(t) = Σ_i a_i sin(ω_i t + φ_i), so y_d^{(r)}(t) = Σ_i a_i ω_i^r sin(ω_i t + φ_i + rπ/2).
The book's references are all of this form: sin t (X_d = [sin t, cos t]), sin t + sin 1.5t,
sin t + cos 0.5t = sin t + sin(0.5t + π/2), ...
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit


class Reference(NamedTuple):
    """Terms of the sum; ``channel[i]`` is the output a term belongs to (0 for SISO plants)."""

    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray
    channel: np.ndarray


def make_reference(amplitude, omega, phase, channel=None) -> Reference:
    a = np.asarray(amplitude, dtype=np.float64)
    ch = np.zeros(a.size, dtype=np.int64) if channel is None else np.asarray(channel, np.int64)
    return Reference(a, np.asarray(omega, np.float64), np.asarray(phase, np.float64), ch)


@njit(cache=True)
def derivative(ref: Reference, t: float, r: int, channel: int = 0) -> float:
    """y_d^{(r)}(t) of output ``channel``."""
    total = 0.0
    for i in range(ref.amplitude.shape[0]):
        if ref.channel[i] == channel:
            w = ref.omega[i]
            total += ref.amplitude[i] * w**r * math.sin(w * t + ref.phase[i] + 0.5 * r * math.pi)
    return total
