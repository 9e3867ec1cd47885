"""The contract of a manipulator (6.1), and GL matrices (§6.2.2).

**The contract of a manipulator** (6.1), M(q) q̈ + C(q, q̇) q̇ + G(q) + H(y_τ) = u + d with
n = 2 joints and the output delays y_τi = q_i(t − τ_i(t)), which chapter 6's controller closes
its loop around. The book's (:mod:`ailc_cli.components.plants.manipulator`) and a manipulator
of one's own are modules that the plant's YAML names (``module: my_arm``, found through
``ailc run ... user=DIR``) and that define

- ``FORM = FORM_6_1`` (:data:`FORM_6_1`);
- ``make(node, g_sign) -> P``: its parameters, a NamedTuple of numbers, from its YAML node
  (``g_sign`` is +1: chapter 6 has no sign to flip);
- ``taus(t, P) -> (τ1, τ2)`` and ``accel(t, q1, q2, dq1, dq2, y_tau1, y_tau2, u1, u2, rand1,
  rand2, P) -> (q̈1, q̈2)``: two ``numba.njit`` functions; ``rand_i`` is the step's random
  number on [0, 1] of joint i (seeded), for a disturbance. The delays must stay ≥ 0 (a
  negative one reads the future: checked before a run where the module declares its ``DELAYS``,
  as a plant of :mod:`ailc_cli.components.plant` does);
- ``mass_matrix(q, P) -> M(q)`` (a 2×2 numpy array): M(0)^{−1} is the nominal Ĝ that the
  weights Ŵ_g,0 start from (6.43);
- ``inertia_bounds(P) -> (m1, m2)`` with m1 I ≤ M(q) ≤ m2 I for every q (6.2): m1 enters the
  observer's LMI (6.10) (unless ``observer.m1`` is given), and a run whose m1 is not > 0 is
  refused before it starts;
- for ``estimates=true_model`` only (a wiring check, not the book), ``f_true(q1, q2, dq1, dq2,
  P) -> f`` = −M^{−1}(C q̇ + G) and ``g_true(q1, q2, P) -> (g11, g12, g21, g22)`` = M^{−1}(q),
  two ``numba.njit`` functions (6.4). Without them that option is refused before a run.

The loop is compiled with these functions in it, cached under the module's name and a hash of
its source file. Where ``y(t)`` comes from before t = 0 is the node's ``history`` (``initial``,
the default, or ``zero``), read by the controller's loop, not by the module.

GL matrices (§6.2.2): a GL matrix {W} is an n×m array of vectors W_ij ∈ R^{n_ij}; the GL product
[{W}ᵀ·{Φ}] is the n×m matrix of the inner products W_ijᵀ φ_ij. :class:`GL` stores such a
matrix flat (row-major over (i, j), each block contiguous) with offsets, so that its blocks can
be a slice of the closed loop's state vector; :func:`gl_product` evaluates the product.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit
from omegaconf import DictConfig, OmegaConf

from ailc_cli.components.extension import made, source_key
from ailc_cli.components.form import Form
from ailc_cli.components.plant import plant_module
from ailc_cli.errors import ConfigError
from ailc_cli.ranges import is_number

CONTRACT = "ailc_cli.components.manipulator"
FORM_6_1 = Form("(6.1)", "plant", (("make", 2), ("taus", 2), ("accel", 12), ("mass_matrix", 2),
                ("inertia_bounds", 1)), ("taus", "accel"), CONTRACT)  # fmt: skip


class ManipulatorPlant(NamedTuple):
    """A manipulator of the form (6.1) as chapter 6's controller assembles it: its parameters,
    the contract's functions (``f_true`` and ``g_true`` None where a module has none) and
    ``key``: unique per their source (the compiled loop's name)."""

    params: tuple
    taus: Callable
    accel: Callable
    mass_matrix: Callable
    inertia_bounds: Callable
    f_true: Callable | None
    g_true: Callable | None
    key: str


def manipulator_plant(cfg) -> ManipulatorPlant:
    """The manipulator that ``cfg`` chooses: the module that its node names (``plant.module``)."""
    module = plant_module(str(cfg.plant.module))
    functions = (getattr(module, name) for name, _ in FORM_6_1.functions[1:])
    return ManipulatorPlant(made(module, cfg.plant, 1.0), *functions,
                            getattr(module, "f_true", None), getattr(module, "g_true", None),
                            source_key(module))  # fmt: skip


# GL matrices (§6.2.2)


class GL(NamedTuple):
    """The block structure of an n×m GL matrix: block (i, j) of length ``sizes[i, j]`` starts at
    ``offsets[i, j]`` of the flat weight vector; ``total`` is the flat length."""

    sizes: np.ndarray
    offsets: np.ndarray
    total: int


def gl_structure(sizes) -> GL:
    """A :class:`GL` for block sizes n_ij (an n×m array of whole numbers ≥ 1)."""
    sizes = np.asarray(sizes, dtype=np.int64)
    if sizes.ndim != 2 or np.any(sizes < 1):
        raise ValueError(f"GL block sizes must be an n×m array of numbers ≥ 1, got {sizes}")
    flat = sizes.ravel()
    offsets = np.concatenate([[0], np.cumsum(flat)[:-1]]).reshape(sizes.shape).astype(np.int64)
    return GL(sizes, offsets, int(flat.sum()))


@njit(cache=True)
def gl_product(gl: GL, W: np.ndarray, Phi: np.ndarray, out: np.ndarray) -> None:
    """out[i, j] = W_ijᵀ φ_ij: the GL product [{W}ᵀ·{Φ}] (§6.2.2). ``W`` and ``Phi`` are flat
    with ``gl``'s layout."""
    n, m = gl.sizes.shape
    for i in range(n):
        for j in range(m):
            o = gl.offsets[i, j]
            acc = 0.0
            for r in range(gl.sizes[i, j]):
                acc += W[o + r] * Phi[o + r]
            out[i, j] = acc


@njit(cache=True)
def gl_entry(gl: GL, W: np.ndarray, i: int, j: int, phi: np.ndarray, bias: int) -> float:
    """W_ijᵀ φ̄ for block (i, j) with a basis shared by the blocks: φ̄ = [φ, 1] when ``bias``
    is 1 (the block then has len(φ) + 1 entries, (6.12)), φ̄ = φ when it is 0."""
    o = gl.offsets[i, j]
    l = gl.sizes[i, j] - bias
    acc = W[o + l] if bias else 0.0
    for r in range(l):
        acc += W[o + r] * phi[r]
    return acc


def of_config(cfg: DictConfig):
    """Chapter 6's arm as its controller will build it (:func:`manipulator_plant`), or None
    for another controller (its plant and module checked before: config.checks.
    check_components); what a module's ``make`` raises is a ConfigError naming
    ``plant.module``."""
    node = cfg.get("plant")
    if cfg.get("scheme") != "chapter6" or not isinstance(node, DictConfig):
        return None
    module = node.get("module")
    try:
        return manipulator_plant(cfg)
    except Exception as exc:  # noqa: BLE001 - a module of one's own: any error is its
        reason = (str(exc).splitlines() or [""])[0]
        raise ConfigError(f"plant.module={module}: make(node, g_sign) failed: "
                          f"{type(exc).__name__}: {reason}") from None  # fmt: skip


def check_inertia(cfg: DictConfig, defaults: DictConfig, plant) -> None:
    """Chapter 6's arm has a positive definite M(q): m1 > 0 in m1 I ≤ M(q) (6.2), which the
    observer's LMI (6.10) and the controller's nominal Ĝ = M(0)^{−1} need. The key named is the
    first of the plant's numbers that differs from its default; ``plant``: :func:`of_config`."""
    m1 = plant.inertia_bounds(plant.params)[0]
    if not m1 > 0:
        node, base = cfg.plant, OmegaConf.select(defaults, "plant")
        changed = [f"plant.{k}" for k, v in node.items() if isinstance(base, DictConfig)
                   and is_number(v) and v != base.get(k)]  # fmt: skip
        raise ConfigError(f"{(changed or ['plant'])[0]}: M(q) of (6.1) is not positive definite "
                          f"for these parameters (m1 of (6.2) = {m1:.4g})")  # fmt: skip
