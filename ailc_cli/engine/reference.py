"""Desired trajectories: sums of sinusoids, with their exact derivatives (Assumption 2.5).

y_d(t) = Σ_i a_i sin(ω_i t + φ_i), so y_d^{(r)}(t) = Σ_i a_i ω_i^r sin(ω_i t + φ_i + rπ/2).
The book's references are all of this form: sin t (X_d = [sin t, cos t]), sin t + sin 1.5t,
sin t + cos 0.5t = sin t + sin(0.5t + π/2), ...

**The contract of a reference.** A controller of relative degree n ≤ 2 reads y_d and its first
n derivatives (Assumption 2.5: bounded, known, n times differentiable) at each stage time of the
RK4 grid as ``Yd[channel, r]`` = y_d^{(r)}(t) (``channel``: the output of a multi-output plant,
0 for SISO), from the table :func:`tabulate` computes once per run with
``derivative(ref, t, r, channel)``: y_d is known in advance, so no iteration evaluates it again.
The ``reference`` node of an experiment gives ``amplitude``, ``omega``, ``phase`` (lists of equal
length; ``channel`` for chapter 6's two joints), made into a :class:`Reference` by
:func:`make_reference`; the derivatives are exact, never differenced numerically.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

ORDERS = 3  # y_d, ẏ_d, ÿ_d: the controllers' relative degree is at most 2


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


def from_config(node) -> Reference:
    """The :class:`Reference` of an experiment's ``reference`` node."""
    return make_reference(node.amplitude, node.omega, node.phase, node.get("channel"))


@njit(cache=True)
def derivative(ref: Reference, t: float, r: int, channel: int = 0) -> float:
    """y_d^{(r)}(t) of output ``channel``."""
    total = 0.0
    for i in range(len(ref.amplitude)):
        if ref.channel[i] == channel:
            w = ref.omega[i]
            total += ref.amplitude[i] * w**r * math.sin(w * t + ref.phase[i] + 0.5 * r * math.pi)
    return total


def at(ref: Reference, t: float, outputs: int = 1) -> np.ndarray:
    """``Yd`` at one time t, as the engine's loop hands it to an ``rhs`` (to call one alone)."""
    return np.array([[derivative(ref, t, r, c) for r in range(ORDERS)] for c in range(outputs)])


@njit(cache=True)
def tabulate(ref: Reference, dt: float, n_steps: int, outputs: int, R: np.ndarray) -> None:
    """``R`` (shape (3 n_steps + 1, outputs, ORDERS)) = y_d^{(r)} of each output at the stage
    times of the RK4 grid: row 3n + j at t_n + (0, dt/2, dt)[j] (t_n = n dt; at t_N = T only
    j = 0, the signals after the last step), computed as the engine's loop computes its stage
    times, so that a value read from the table is the one ``derivative`` gives at that stage,
    to the last bit. It fills an array it is handed: a compiled function returning a new
    array boxes it through Python, where a signal's handler can leave its exception set
    (:func:`ailc_cli.records.metrics._columns`)."""
    h = 0.5 * dt
    for n in range(n_steps + 1):
        t = n * dt
        for j in range(3 if n < n_steps else 1):
            ts = t if j == 0 else (t + h if j == 1 else t + dt)
            for c in range(outputs):
                for r in range(ORDERS):
                    R[3 * n + j, c, r] = derivative(ref, ts, r, c)
