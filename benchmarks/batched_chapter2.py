"""A sweep of chapter 2 experiment 1 as one compiled function: the yardstick for ``ailc run -m``.

Issue 11: the 64-job sweep

    ailc run -m chapter2 'x0=[0.2,1.3]' 'q=range(0.25,16.25,0.25)' iterations=10 save=metrics

must take at most 10x this: one ``@njit(parallel=True)`` function with ``prange`` over the jobs,
each job running its iterations in sequence (iteration k learning from iteration k − 1's β̂)
through the monolithic kernel ``monolithic_chapter2.chapter2_exp1`` with the job's learning gain
q. Nothing else: no processes, no configs, no files, no metrics but ∫s² (computed afterwards
from the stored s, by ``np.trapezoid`` as ``Chapter2Exp1.int_s2`` does).

Every job owns its work arrays (slices of arrays allocated once, outside the parallel loop: its
states, two β̂ buffers used in turn, its rows of s), so the threads share nothing they write.

    .venv/bin/python benchmarks/batched_chapter2.py               # check against the monolithic
    .venv/bin/python benchmarks/batched_chapter2.py SWEEP_FOLDER  # ...and against an ailc sweep
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

sys.path.insert(0, str(Path(__file__).resolve().parent))

from monolithic_chapter2 import chapter2_exp1  # noqa: E402

# the sweep of issue 11: x0 = [0.2, 1.3], q = 0.25, 0.5, ..., 16 (Hydra's range(0.25, 16.25,
# 0.25); multiples of 0.25 are exact in binary), 10 iterations, §2.5's T and dt
SWEEP_X0 = (0.2, 1.3)
SWEEP_QS = 0.25 * np.arange(1, 65)
SWEEP_ITERATIONS = 10
T, DT = 10.0, 1.0e-3


@njit(parallel=True, cache=True)
def batched_chapter2(x0s, qs, dt, n_steps, iterations, X, beta, s, n_valid):  # pragma: no cover
    """Job j (0 <= j < len(qs)) runs ``iterations`` iterations from x(0) = ``x0s[j]`` with
    gain ``qs[j]``, β̂_0 = 0. Work arrays, one slice per job: ``X`` (jobs, n_steps + 1, 2),
    ``beta`` (jobs, 2, n_steps + 1, 4) (β̂_{k−1} and β̂_k in turn). Fills ``s`` (jobs,
    iterations, n_steps + 1) with s_k and ``n_valid`` (jobs, iterations) with the valid rows.
    Rows past a divergence are zero, as in ``Chapter2Exp1.run`` (fresh zero arrays)."""
    for j in prange(qs.shape[0]):
        beta[j, 1, :, :] = 0.0  # β̂_0 = 0: iteration 0 reads buffer 1 and writes buffer 0
        for k in range(iterations):
            cur = k % 2
            rows = chapter2_exp1(x0s[j], qs[j], beta[j, 1 - cur], dt, n_steps, X[j],
                                 beta[j, cur], s[j, k])  # fmt: skip
            n_valid[j, k] = rows
            beta[j, cur, rows:, :] = 0.0
            s[j, k, rows:] = 0.0


class Batched:
    """The yardstick for a sweep over (x0, q): work arrays allocated once, ``run()`` the
    compiled call, ``int_s2()`` ∫s² per job and iteration."""

    def __init__(self, x0s, qs, iterations: int, T: float = T, dt: float = DT):
        self.qs = np.ascontiguousarray(qs, dtype=np.float64)
        jobs = self.qs.shape[0]
        self.x0s = np.ascontiguousarray(np.broadcast_to(x0s, (jobs, 2)), dtype=np.float64)
        self.iterations, self.dt = int(iterations), float(dt)
        self.n_steps = int(round(float(T) / self.dt))
        n = self.n_steps + 1
        self.t = np.arange(n) * self.dt  # as Chapter2Exp1.t
        self.X = np.empty((jobs, n, 2))
        self.beta = np.empty((jobs, 2, n, 4))
        self.s = np.empty((jobs, self.iterations, n))
        self.n_valid = np.empty((jobs, self.iterations), dtype=np.int64)

    def run(self) -> float:
        """Every job's iterations; returns the wall time of the compiled call."""
        start = time.perf_counter()
        batched_chapter2(self.x0s, self.qs, self.dt, self.n_steps, self.iterations, self.X,
                         self.beta, self.s, self.n_valid)  # fmt: skip
        return time.perf_counter() - start

    def int_s2(self) -> np.ndarray:
        """(jobs, iterations): ∫s² of each iteration, np.trapezoid as Chapter2Exp1.int_s2."""
        return np.array([[float(np.trapezoid(s_k**2, self.t)) for s_k in job] for job in self.s])


def monolithic_int_s2(x0s, qs, iterations: int, T: float = T, dt: float = DT) -> np.ndarray:
    """(jobs, iterations): the same ∫s² from the monolithic kernel, job by job, iteration by
    iteration, through ``Chapter2Exp1.run`` (fresh arrays every iteration)."""
    from types import SimpleNamespace

    from monolithic_chapter2 import Chapter2Exp1

    qs = np.asarray(qs, dtype=np.float64)
    x0s = np.broadcast_to(np.asarray(x0s, dtype=np.float64), (qs.shape[0], 2))
    out = np.empty((qs.shape[0], iterations))
    for j, q in enumerate(qs):
        mono = Chapter2Exp1(SimpleNamespace(dt=dt, T=T, q=float(q)))
        previous = None
        for k in range(iterations):
            previous = mono.run(x0s[j], None, previous)
            out[j, k] = mono.int_s2(previous)
    return out


def sweep_int_s2(folder) -> dict[tuple[tuple[float, float], float], list[float]]:
    """∫s² per iteration of every job of an ``ailc run -m chapter2`` sweep folder, keyed by
    (x0, q) read from the job's config.yaml (the config the job ran), from its summary.csv."""
    from omegaconf import OmegaConf

    out = {}
    for cfg_path in sorted(Path(folder).glob("*/config.yaml")):
        cfg = OmegaConf.load(cfg_path)
        with open(cfg_path.parent / "summary.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        if [int(r["k"]) for r in rows] != list(range(1, len(rows) + 1)):
            raise ValueError(f"{cfg_path.parent}: summary.csv is not k = 1, 2, ...")
        key = (tuple(float(x) for x in cfg.x0), float(cfg.q))
        out[key] = [float(r["int_s2"]) for r in rows]
    return out


def compare_sweep(yard: Batched, int_s2: np.ndarray, folder) -> float:
    """Largest relative difference of ailc's ∫s² (the sweep folder's) from the yardstick's,
    over every job and iteration; raises unless the folder has every (x0, q) job of ``yard``
    with all its iterations."""
    ailc = sweep_int_s2(folder)
    worst = 0.0
    for j, q in enumerate(yard.qs):
        key = (tuple(float(x) for x in yard.x0s[j]), float(q))
        if key not in ailc or len(ailc[key]) != yard.iterations:
            raise ValueError(f"{folder}: no job with x0 = {list(key[0])}, q = {q:g} and "
                             f"{yard.iterations} iterations")  # fmt: skip
        a, b = np.asarray(ailc[key]), int_s2[j]
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300))))
    return worst


def check(sweep_folder=None) -> int:
    """The batched yardstick against the monolithic kernel run job by job (∫s² bit-identical,
    every job and iteration), and against an ailc sweep folder if one is given."""
    yard = Batched(SWEEP_X0, SWEEP_QS, SWEEP_ITERATIONS)
    yard.run()
    ours = yard.int_s2()
    mono = monolithic_int_s2(SWEEP_X0, SWEEP_QS, SWEEP_ITERATIONS)
    same = ours == mono
    print(
        f"batched vs monolithic job by job: {int(same.sum())} of {same.size} ∫s² "
        f"bit-identical; diverged iterations: {int((yard.n_valid < yard.n_steps + 1).sum())}"
    )
    if not same.all():
        j, k = np.argwhere(~same)[0]
        print(f"  first difference: q = {yard.qs[j]:g}, k = {k + 1}: {ours[j, k]!r} vs "
              f"{mono[j, k]!r}")  # fmt: skip
        return 1
    if sweep_folder is not None:
        worst = compare_sweep(yard, ours, sweep_folder)
        print(f"ailc sweep {sweep_folder} vs batched: largest relative ∫s² difference {worst:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(check(sys.argv[1] if len(sys.argv) > 1 else None))
