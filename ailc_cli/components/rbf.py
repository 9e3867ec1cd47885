"""Gaussian radial-basis-function networks (3.3), shared by chapters 3-6.

φ_j(Z) = exp(−‖Z − c_j‖² / σ_j²), j = 1..l  (3.3), with the book's centre rule
c_j = (2j − l)/l · w, j = 1..l, for a per-input width vector w (§3.5: "μ_Ξj = (1/l)(2j − l)[2, 3,
1, 1.5]"). The network output is Ŵᵀφ(Z); the weights belong to the learning law, not to the net.

A net is a :class:`RBF` NamedTuple that the compiled closed loop carries in its params. It holds
its own scratch arrays (``z``: the gathered input vector, ``phi``: the basis vector), so that
evaluating it inside the RK4 loop allocates nothing: arrays in a NamedTuple are mutable.
``inputs`` picks the net's input vector Z out of a scheme's vector of candidate signals (its
``INPUTS`` names), which makes the inputs configurable per net.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import DictConfig, ListConfig

from ailc_cli.ranges import is_number


class RBF(NamedTuple):
    """A Gaussian RBF net: ``centres`` (l, q), ``inv_width2`` (l,) = 1/σ_j², ``inputs`` (q,)
    indices into a scheme's candidate-input vector, scratch ``z`` (q,) and ``phi`` (l,), and
    ``centres_t``, the centres again as a contiguous (q, l) array (what :func:`evaluate` reads:
    its inner loop then runs over the neurons, contiguously)."""

    centres: np.ndarray
    inv_width2: np.ndarray
    inputs: np.ndarray
    z: np.ndarray
    phi: np.ndarray
    centres_t: np.ndarray


def book_centres(neurons: int, w) -> np.ndarray:
    """c_j = (2j − l)/l · w, j = 1..l (§3.5): an (l, q) array, row j−1 is c_j."""
    l = int(neurons)
    w = np.asarray(w, dtype=np.float64)
    j = np.arange(1, l + 1, dtype=np.float64)
    return ((2.0 * j - l) / l)[:, None] * w[None, :]


def make_rbf(neurons: int, w, width: float, inputs=None) -> RBF:
    """A net of ``neurons`` Gaussians with the book's centres for width vector ``w`` and common
    width σ = ``width``; ``inputs`` are candidate indices (default 0..q−1)."""
    c = book_centres(neurons, w)
    l, q = c.shape
    idx = np.arange(q, dtype=np.int64) if inputs is None else np.asarray(inputs, dtype=np.int64)
    if idx.shape != (q,):
        raise ValueError(f"{q} centre widths need {q} inputs, got {idx.size}")
    inv = np.full(l, 1.0 / (float(width) ** 2))
    return RBF(c, inv, idx, np.zeros(q), np.zeros(l), np.ascontiguousarray(c.T))


def from_config(net, names: list[str]) -> RBF:
    """A net from a config mapping ``{neurons, centres, width, inputs}``; ``names`` are the
    scheme's candidate inputs (a ConfigError for an unknown one)."""
    from ailc_cli.errors import ConfigError

    idx = []
    for name in net.inputs:
        if name not in names:
            raise ConfigError(f"nn inputs: unknown input {name!r}; available: {', '.join(names)}")
        idx.append(names.index(name))
    return make_rbf(int(net.neurons), list(net.centres), float(net.width), idx)


@njit(cache=True, inline="always")
def evaluate(net: RBF, Z: np.ndarray, out: np.ndarray) -> None:
    """out[j] = φ_j(Z) = exp(−‖Z − c_j‖² / σ_j²)  (3.3).

    ‖Z − c_j‖² is summed over the inputs in order, (((0 + r_1²) + r_2²) + ...), input by input
    for all neurons at once (``out`` holds the partial sums)."""
    ct, inv = net.centres_t, net.inv_width2
    q, l = ct.shape
    for j in range(l):
        out[j] = 0.0
    for i in range(q):
        zi = Z[i]
        for j in range(l):
            r = zi - ct[i, j]
            out[j] += r * r
    for j in range(l):
        out[j] = math.exp(-out[j] * inv[j])


@njit(cache=True, inline="always")
def evaluate_inputs(net: RBF, candidates: np.ndarray) -> np.ndarray:
    """Gather Z = candidates[inputs] into ``net.z``, evaluate φ(Z) into ``net.phi``; return it."""
    for i in range(net.inputs.shape[0]):
        net.z[i] = candidates[net.inputs[i]]
    evaluate(net, net.z, net.phi)
    return net.phi


def phi(net: RBF, Z) -> np.ndarray:
    """φ(Z) as a new array (for tests and plots, not the hot path)."""
    out = np.empty(net.centres.shape[0])
    evaluate(net, np.asarray(Z, dtype=np.float64), out)
    return out


def rbf_net(net) -> str | None:
    """An RBF net (3.3): ``neurons`` ≥ 1, ``width`` σ > 0, one centre width per input."""
    if not isinstance(net, DictConfig):
        return "a mapping {neurons, centres, width, inputs}"
    neurons, width = net.get("neurons"), net.get("width")
    centres, inputs = net.get("centres"), net.get("inputs")
    if not (isinstance(neurons, int) and not isinstance(neurons, bool) and neurons >= 1):
        return "neurons: a whole number ≥ 1"
    if not (is_number(width) and width > 0 and math.isfinite(width)):
        return "width: a finite number > 0"
    if not isinstance(centres, ListConfig) or not len(centres):
        return "centres: a non-empty list of numbers (the w of c_j = (2j − l)/l · w)"
    if not all(is_number(x) and math.isfinite(x) for x in centres):
        return "centres: a list of finite numbers"
    if isinstance(inputs, ListConfig) and len(inputs) != len(centres):
        return f"one centre width per input ({len(inputs)} inputs, {len(centres)} widths)"
    return None
