"""Desired trajectories: sums of sinusoids, with their exact derivatives (Assumption 2.5).

y_d(t) = Σ_i a_i sin(ω_i t + φ_i), so y_d^{(r)}(t) = Σ_i a_i ω_i^r sin(ω_i t + φ_i + rπ/2).
The book's references are all of this form: sin t (X_d = [sin t, cos t]), sin t + sin 1.5t,
sin t + cos 0.5t = sin t + sin(0.5t + π/2), ...

**The contract of a reference.** A controller of relative degree n reads y_d and its first n
derivatives at any t (Assumption 2.5: bounded, known, n times differentiable) through
``derivative(ref, t, r, channel)``, a compiled function of a :class:`Reference` (for each output
``channel`` of a multi-output plant, 0 for SISO). The ``reference`` node of an experiment gives
``amplitude``, ``omega``, ``phase`` (lists of equal length; ``channel`` for chapter 6's two
joints), made into a :class:`Reference` by :func:`make_reference`; the derivatives are exact,
never differenced numerically.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit


class Reference(NamedTuple):
    """Terms of the sum; ``channel[i]`` is the output a term belongs to (0 for SISO plants).

    Tuples, not arrays: a tuple of floats is a plain value to numba, while every array read
    from a parameter tuple costs two atomic reference-count updates per call — measured at
    about a tenth of chapter 2's run time for the three calls per RK4 stage."""

    amplitude: tuple[float, ...]
    omega: tuple[float, ...]
    phase: tuple[float, ...]
    channel: tuple[int, ...]


def make_reference(amplitude, omega, phase, channel=None) -> Reference:
    a = tuple(float(x) for x in amplitude)
    ch = (0,) * len(a) if channel is None else tuple(int(c) for c in channel)
    return Reference(a, tuple(float(x) for x in omega), tuple(float(x) for x in phase), ch)


@njit(cache=True)
def derivative(ref: Reference, t: float, r: int, channel: int = 0) -> float:
    """y_d^{(r)}(t) of output ``channel``."""
    total = 0.0
    for i in range(len(ref.amplitude)):
        if ref.channel[i] == channel:
            w = ref.omega[i]
            total += ref.amplitude[i] * w**r * math.sin(w * t + ref.phase[i] + 0.5 * r * math.pi)
    return total
