"""What the natural yardsticks (natural_chapter{2,3,4}.py) share, written once: the delayed
state read from the grid, the boundary-layer error of (2.6)-(2.8), the dead zone (2.3), and how
bench.py runs and times a loop. Inlined into each loop; the loops are compiled per process
(no numba cache: a cached loop would not see an edit here)."""

from __future__ import annotations

import time

import numpy as np
from numba import njit


@njit(inline="always")
def history(X, n, dt, t, x, td, j):  # pragma: no cover
    """x_j(td) from the grid rows 0..n (x(0) before t = 0), and, inside the step being taken,
    by the straight line from row n to the stage value ``x`` at ``t``."""
    if td <= 0.0:
        return X[0, j]
    tn = n * dt
    if td >= tn:
        if t <= tn:  # τ = 0 at t_n
            return X[n, j]
        a = (td - tn) / (t - tn)
        return (1.0 - a) * X[n, j] + a * x
    pos = td / dt
    i = min(int(pos), n - 1)
    a = pos - i
    return (1.0 - a) * X[i, j] + a * X[i + 1, j]


@njit(inline="always")
def layer_s(es, eta):  # pragma: no cover
    """s = e_s − η sat(e_s/η)  (2.6), (2.8): 0 inside the layer |e_s| ≤ η."""
    if es > eta:
        return es - eta
    if es < -eta:
        return es + eta
    return 0.0


@njit(inline="always")
def dead_zone(v, m, b_r, b_l):  # pragma: no cover
    """u = D(v) of slope ``m`` and break points ``b_l`` ≤ 0 ≤ ``b_r``  (2.3)."""
    if v >= b_r:
        return m * (v - b_r)
    if v <= b_l:
        return m * (v - b_l)
    return 0.0


class NaturalLoop:
    """A natural loop as bench.py uses it: ``run`` an iteration, ``time`` one, its ``s`` trace.
    A subclass gives its compiled ``kernel``, the arrays it fills (``_arrays``), the kernel's
    arguments (``_args``) and what a result holds (``_result``)."""

    kernel: staticmethod  # the compiled iteration

    def __init__(self, cfg):
        self.dt = float(cfg.dt)
        self.n_steps = int(round(float(cfg.T) / self.dt))
        self.t = np.arange(self.n_steps + 1) * self.dt

    def run(self, x0, noise, previous) -> dict:
        """Iteration from ``x0`` learning from ``previous`` (a result of this method, or
        :meth:`previous_of` an engine's iteration; None for k = 1)."""
        arrays = self._arrays()
        n_valid = self.kernel(*self._args(np.asarray(x0, dtype=np.float64), noise, previous,
                                          arrays))  # fmt: skip
        return {**self._result(arrays), "n_valid": n_valid}

    def time(self, x0, noise, previous) -> float:
        """Wall time of the compiled call alone (arrays allocated before the clock starts)."""
        args = self._args(np.asarray(x0, dtype=np.float64), noise, previous, self._arrays())
        start = time.perf_counter()
        self.kernel(*args)
        return time.perf_counter() - start

    def s(self, result) -> np.ndarray:
        return result["s"]
