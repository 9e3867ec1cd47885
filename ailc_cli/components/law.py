"""Learning- and adaptation-law pieces shared by the chapters, each written once.

* Difference type (along the iteration axis, algebraic in the current signals):
  θ̂_k(t) = θ̂_{k−1}(t) + q s_k(t) ψ(t)  — (2.24), (3.26), (3.27), (4.31); θ̂_0 ≡ 0.
* Mixed (differential-difference) type: (1−γ) θ̂_k'(t) = −γ θ̂_k(t) + γ θ̂_{k−1}(t) + drive(t),
  θ̂_k(0) = θ̂_{k−1}(T), θ̂_0 ≡ 0 — (3.28), (4.32), Chien's (1.20). An ODE state of the closed
  loop; γ → 0 gives the differential law (1.8), γ → 1 the difference law (1.11).
* σ-modification (time-domain adaptive baselines): θ̂' = Γ(drive − σ θ̂), the sign the
  Lyapunov argument supports; ``sign = −1`` gives the printed θ̂' = −Γ(drive + σ θ̂)
  (§2.5.2, §3.5.2, §4.5.2; spec decision).
* The Q-filter between iterations (not given in the book): a zero-phase low-pass of what an
  iteration learned, before the next one learns from it (:func:`q_filter`).

The previous iteration's values come from its grid traces, interpolated as
:func:`engine.at_time` interpolates them.

**The contract of a weight law** for chapter 3's NN weights Ŵ_Ξ, Ŵ_Ψ, which its controller
(3.25) learns along the iterations (:func:`weight_law`). The book's is the difference law
(3.26)/(3.27) (:func:`difference_law`). A law of one's own is a Python module that the law's
YAML names by import path in the law's node (``law: {name: my_law, module: my_law, ...}``,
found through ``ailc run ... user=DIR``), beside the gains the controller reads, top-level keys
(q1, q2, q3, γ of (3.28), which still learns β̂); its own keys are in that node (``law.<key>``);
the module defines

- ``FORM = "(3.26)"``: the form it offers (a controller refuses any other, before a run);
- ``make(node) -> L``: its parameters, a NamedTuple of numbers, from the law's node;
- ``weights(prev_S, dt, t, col, q, drive, phi, sig, L) -> Ŵ_k(t)ᵀφ``: a ``numba.njit``
  function that writes Ŵ_k(t) into ``sig[col + j]`` (j < len(phi)) from Ŵ_{k−1}(t) (the
  previous iteration's trace ``prev_S``, same columns, on the grid of step ``dt``: read it
  with :func:`ailc_cli.engine.loop.at_time`), the gain ``q``, the drive (s_k, or s_k μ_k) and φ.

As with a plant of one's own (:mod:`ailc_cli.components.plant`), the loop is compiled with it and
cached under the module's name and a hash of its source file.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import OmegaConf

from ailc_cli.components.extension import load, made, source_key
from ailc_cli.components.form import Form, form_of
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import is_number

CONTRACT = "ailc_cli.components.law"
FORMS_IN = CONTRACT  # where the law forms are declared
# a law of Ŵ_k(t) from Ŵ_{k−1}(t), the gain, the drive and φ (the contract above)
FORM_3_26 = Form("(3.26)", "law", (("make", 1), ("weights", 9)), ("weights",), CONTRACT)


@njit(cache=True)
def difference(prev: float, q: float, s: float, drive: float) -> float:
    """θ̂_k(t) = θ̂_{k−1}(t) + q s_k(t) drive(t)  — (2.24), (3.26), (3.27), (4.31)."""
    return prev + q * s * drive


@njit(cache=True)
def mixed_rate(x: float, prev: float, gamma: float, drive: float) -> float:
    """θ̂_k' from (1−γ) θ̂_k' = −γ θ̂_k + γ θ̂_{k−1}(t) + drive  — (3.28), (4.32), (1.20)."""
    return (-gamma * x + gamma * prev + drive) / (1.0 - gamma)


@njit(cache=True)
def sigma_modification_rate(x: float, Gamma: float, drive: float, sigma: float, sign: float):
    """θ̂' = sign Γ (drive − sign σ θ̂): Γ(drive − σθ̂) for ``sign = +1`` (derived), the printed
    −Γ(drive + σθ̂) for ``sign = −1`` — §2.5.2, §3.5.2 exp 4, §4.5.2 exp 4."""
    return sign * Gamma * (drive - sign * sigma * x)


@njit(cache=True, inline="always")
def difference_weights(prev_S, dt, t, col, q, s, phi, sig) -> float:
    """The difference law (3.26)/(3.27)/(4.31) for a weight vector Ŵ of ``len(phi)`` entries kept
    in signal columns ``col, col+1, ...``: writes Ŵ_k(t) = Ŵ_{k−1}(t) + q s φ into ``sig`` (so
    the next iteration can read it from this one's trace) and returns Ŵ_k(t)ᵀ φ."""
    # Ŵ_{k−1}(t) by the interpolation of engine.at_time, with the grid position found once
    last = prev_S.shape[0] - 1
    pos = t / dt
    i = int(pos)
    a = pos - i
    out = 0.0
    for j in range(phi.shape[0]):
        if i >= last:
            prev = prev_S[last, col + j]
        else:
            prev = (1.0 - a) * prev_S[i, col + j] + a * prev_S[i + 1, col + j]
        w = difference(prev, q, s, phi[j])
        sig[col + j] = w
        out += w * phi[j]
    return out


class NoParams(NamedTuple):
    """The parameters of a law that has none of its own."""

    none: float = 0.0


@njit(cache=True)
def difference_law(prev_S, dt, t, col, q, drive, phi, sig, L) -> float:
    """(3.26)/(3.27) in the weight-law contract (``L`` unused)."""
    return difference_weights(prev_S, dt, t, col, q, drive, phi, sig)


class WeightLaw(NamedTuple):
    """A weight law as a controller assembles it: its parameters, its compiled ``weights``,
    and ``key``: unique per its source (the compiled loop's name)."""

    params: tuple
    weights: Callable
    key: str


def law_module(name: str):
    """The module of a weight law of one's own (``law.module``), checked against the contract."""
    module = load(name)
    form_of(module, "law", FORMS_IN).check(module)
    return module


def weight_law(cfg) -> WeightLaw:
    """The weight law that ``cfg`` chooses: the difference law (3.26)/(3.27), or the module
    that ``law.module`` names."""
    name = OmegaConf.select(cfg, "law.module")
    if name is None:
        return WeightLaw(NoParams(), difference_law, "difference")
    module = law_module(str(name))
    return WeightLaw(made(module, cfg.law), module.weights, source_key(module))


def q_filter(trace: np.ndarray, cutoff: float | None, order: int, dt: float) -> np.ndarray:
    """The zero-phase low-pass Q-filter of a learned trace along time (axis 0), between
    iterations: filtfilt of a digital Butterworth of ``order`` with cutoff ``cutoff`` rad/s (gain
    1/2 there: −3 dB each pass), which must lie below the Nyquist frequency π/dt
    (:func:`check_cutoff` refuses one at or above it); a copy when
    ``cutoff`` is
    None. Not given in the book: the classical laws' Q of §1.2.1 and §5.4's corrected variant."""
    if cutoff is None:
        return np.array(trace, dtype=np.float64)
    from scipy.signal import butter, filtfilt

    b, a = butter(order, cutoff * dt / math.pi)  # rad/s → fraction of the Nyquist frequency π/dt
    return filtfilt(b, a, np.asarray(trace, dtype=np.float64), axis=0)


def check_cutoff(cfg) -> None:
    """The Q-filter's cutoff (``qfilter.cutoff``) lies below the Nyquist frequency π/dt: a
    digital Butterworth needs Wn = cutoff·dt/π < 1 (:func:`q_filter`)."""
    cutoff = OmegaConf.select(cfg, "qfilter.cutoff")
    if is_number(cutoff) and cutoff * cfg.dt >= math.pi:
        raise ConfigError(f"qfilter.cutoff: expected a cutoff below the Nyquist frequency "
                          f"π/dt = {math.pi / cfg.dt:.6g} rad/s, got {cutoff!r}")  # fmt: skip
