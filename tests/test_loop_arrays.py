"""The arrays the compiled loops lend: :func:`ailc_cli.engine.loop.unowned` and the sizes
``_call`` checks before a loop reads and writes by its model's sizes unchecked."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from numba import njit

from ailc_cli.engine.loop import Solver, run_iteration, unowned
from ailc_cli.running.experiment import build_loop, compose

ROOT = Path(__file__).resolve().parents[1]


class Net(NamedTuple):
    centres: np.ndarray
    width: float


class Params(NamedTuple):
    gain: float
    steps: int
    on: bool
    net: Net
    pair: tuple


@njit
def _through_copy(p):  # pragma: no cover - compiled
    q = unowned(p)
    q.net.centres[0] = 7.0  # written through the unowned copy, seen by the owner
    view = q.pair[1][1:]  # a view of an unowned array writes the owner's data too
    view[0] = -3.0
    return q.gain, q.steps, q.on, q.net.width, q.net.centres[1], q.pair[0][0]


def test_an_unowned_copy_reads_and_writes_its_owners_data():
    p = Params(2.5, 4, True, Net(np.array([1.0, 2.0]), 0.5), (np.array([9.0]), np.zeros(3)))
    assert _through_copy(p) == (2.5, 4, True, 0.5, 2.0, 9.0)
    assert p.net.centres[0] == 7.0
    assert list(p.pair[1]) == [0.0, -3.0, 0.0]


# numba's allocation counts (NUMBA_NRT_STATS, read at its import: a process of its own) around
# unowned copies of tuples whose other members are reference-counted too; a member counted once
# too few was freed under its owner (a red-team finding: a crash with a typed list)
BALANCE = """
import numpy as np
from numba import njit
from numba.core.runtime import rtsys
from numba.typed import List
from ailc_cli.engine.loop import unowned

@njit
def inside(n):
    t = (np.zeros(2), str(n) + "abc", [1.0, 2.0])
    total = 0.0
    for _ in range(5):
        q = unowned(t)
        total += len(q[1]) + q[2][1] + q[0].size
    return total

@njit
def lent(p, n):
    total = 0.0
    for _ in range(n):
        q = unowned(p)
        total += q[1][0] + len(q[2])
    return total

inside(1)  # compiled first: numba's runtime (and its counts) starts with the first compile
lent((np.zeros(2), List([0.0]), "mode"), 1)
before = rtsys.get_allocation_stats()
assert inside(12345) == 5 * (8 + 2.0 + 2)
items = List([1.0, 2.0, 3.0])
for k in range(5):
    assert lent((np.zeros(2), items, "mode"), 3) == 3 * (1.0 + 4)
    items.append(float(k))
del items
after = rtsys.get_allocation_stats()
print(after.alloc - before.alloc, after.free - before.free,
      after.mi_alloc - before.mi_alloc, after.mi_free - before.mi_free)
"""


def test_unowned_keeps_the_other_members_reference_counts_balanced(tmp_path):
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    env = dict(os.environ, NUMBA_NRT_STATS="1", NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               PYTHONPATH=path)  # fmt: skip
    r = subprocess.run([sys.executable, "-c", BALANCE], env=env, capture_output=True, text=True,
                       timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    alloc, free, mi_alloc, mi_free = map(int, r.stdout.split())
    assert alloc > 0 and mi_alloc > 0  # the run allocated: the counts are live
    assert (alloc, mi_alloc) == (free, mi_free)


def test_arrays_that_do_not_fit_the_model_are_refused():
    cfg = compose("chapter2", ["T=0.01", "solver=rk4", "x0=[0.2,1.3]"])
    loop = build_loop(cfg)
    n_steps = 10
    x0 = np.array([0.2, 1.3])
    fits = np.zeros((n_steps + 1, 1))
    it = run_iteration(loop, 1, x0, fits, None, cfg.T, cfg.dt, 1e8, Solver("rk4"))
    assert it.n_valid == n_steps + 1
    with pytest.raises(ValueError, match="do not fit its states"):  # one row short
        run_iteration(loop, 1, x0, fits[:-1], None, cfg.T, cfg.dt, 1e8, Solver("rk4"))
    other = dataclasses.replace(it, S=np.ascontiguousarray(it.S[:, :5]))  # another model's
    with pytest.raises(ValueError, match="do not fit its states"):
        run_iteration(loop, 2, x0, fits, other, cfg.T, cfg.dt, 1e8, Solver("rk4"))
