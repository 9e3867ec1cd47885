"""The simulation engine: one iteration of a closed loop on [0, T], and the iteration axis.

A closed loop (a *model*) is two compiled functions with fixed signatures:

``rhs(t, y, z, p, Y, n, prev_Y, prev_S, noise, Yd, dy, sig)``
    writes the time derivative of the continuous state ``y`` into ``dy`` and every algebraic
    signal (controller output, actuator output, errors, difference-type estimates, ...) into
    ``sig``. ``Y`` is this iteration's state trajectory so far (rows ``0..n`` are valid): the
    history that delayed states are read from with :func:`delayed`. ``prev_Y`` and ``prev_S``
    are the previous iteration's state and signal traces on the same grid, read with
    :func:`at_time`: what difference- and mixed-type learning laws need. ``noise`` is the row
    of seeded random numbers held over the current step. ``Yd[c, r]`` is y_d^{(r)}(t) of
    output ``c``, r = 0, 1, 2 (:func:`ailc_cli.reference.tabulate`). ``z`` is a small discrete
    state (actuator memory such as backlash-like hysteresis), constant inside a step.
``update(z, sig, p)``
    advances ``z`` from the signals at a grid point; called once per step, after the signals at
    ``t_n`` have been computed.

``y``, ``noise``, ``Yd``, ``dy`` and ``sig`` are the loop's own work arrays, never views of
its traces: the loop copies into and out of them. A view made per stage costs two atomic
reference-count updates of its parent; measured, the views of the stage contract and the
reference's three sines per stage were together a fifth of chapter 2's iteration time.

:func:`bind` compiles the fixed-step RK4 loop :func:`_integrate` for a model. The loop is
written once; binding it gives every model its own compiled copy, with the model's ``rhs``
inlined into it, that numba can cache on disk, because the copy is an ordinary module-level
function to numba (in the cache folder of this version of the package's sources:
:mod:`ailc_cli`).
"""

from __future__ import annotations

import functools
import math
import time
import types
from collections import namedtuple
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ailc_cli.reference import Reference, tabulate

COMPLETE = 0
DIVERGED = 1


def columns(names: Sequence[str]) -> tuple:
    """Each name's column in ``names`` as an attribute (``SIG.v == names.index("v")``): a loop
    writes its states and signals by name, never by a counted position, so a name inserted in
    the list moves every column with it. A namedtuple of ints: numba compiles it in as
    constants."""
    return namedtuple("Columns", names)(*range(len(names)))


@njit(cache=True, inline="always")  # array arguments: inlined, no reference counting
def delayed(Y: np.ndarray, n: int, dt: float, t: float, y: np.ndarray, td: float, j: int) -> float:
    """State component ``j`` at the delayed time ``td = t - tau(t)``.

    Before t = 0 the initial function is the constant x(0) (spec decision). Inside the step
    being taken (``td`` past the last stored grid point ``n``) the value is interpolated between
    ``Y[n]`` and the current stage value ``y``; no unwritten grid slot is ever read.
    """
    if td <= 0.0:
        return Y[0, j]
    tn = n * dt
    if td >= tn:
        if t <= tn:
            return Y[n, j]
        w = (td - tn) / (t - tn)
        return (1.0 - w) * Y[n, j] + w * y[j]
    pos = td / dt
    i = int(pos)
    if i >= n:
        i = n - 1
    w = pos - i
    return (1.0 - w) * Y[i, j] + w * Y[i + 1, j]


@njit(cache=True, inline="always")  # as delayed
def at_time(trace: np.ndarray, dt: float, t: float, j: int) -> float:
    """Column ``j`` of a grid trace (the previous iteration's) at time ``t``, interpolated."""
    last = trace.shape[0] - 1
    pos = t / dt
    i = int(pos)
    if i >= last:
        return trace[last, j]
    w = pos - i
    return (1.0 - w) * trace[i, j] + w * trace[i + 1, j]


@njit(cache=True, inline="always")
def _healthy(v: np.ndarray, bound: float) -> bool:
    for x in v:
        if not (math.fabs(x) <= bound):  # False for nan as well
            return False
    return True


def _integrate(y0, z0, p, prev_Y, prev_S, noise, R, dt, n_steps, bound, Y, S):  # pragma: no cover
    """Classical fixed-step RK4 over one iteration; fills ``Y`` and ``S`` on the grid.

    ``R`` is the reference on the stage times (:func:`ailc_cli.reference.tabulate`). Returns
    ``(status, n)``: ``(COMPLETE, n_steps)``, or ``(DIVERGED, n)`` with ``n`` the first grid
    index whose state or signals are non-finite or exceed ``bound`` in magnitude; rows before
    ``n`` are valid. The four stages of a step (and the signals at t = T) are one call site of
    ``rhs`` in a loop over the stages, so that the model's ``rhs`` is inlined once (compiled
    once), not five times.
    """
    ny, n_sig, n_noise = y0.shape[0], S.shape[1], noise.shape[1]
    n_out, n_order = R.shape[1], R.shape[2]
    z = z0.copy()
    k = np.empty((4, ny))  # the stages' derivatives
    ys, dy = np.empty(ny), np.empty(ny)  # the stage's state and its derivative
    sig = np.empty(n_sig)
    w = np.empty(n_noise)
    Yd = np.empty((n_out, n_order))
    for i in range(ny):  # element by element: a slice assignment compiles numba's shape-error text
        Y[0, i] = y0[i]
    h = 0.5 * dt
    for n in range(n_steps + 1):
        t = n * dt
        for i in range(n_noise):
            w[i] = noise[n, i]
        for stage in range(4):
            if stage == 0:  # at the grid point: its signals are the row S[n]
                ts, row = t, 3 * n
                for i in range(ny):
                    ys[i] = Y[n, i]
            else:  # y + h k1 at t + h, y + h k2 at t + h, y + dt k3 at t + dt
                step = dt if stage == 3 else h
                ts, row = t + step, 3 * n + (2 if stage == 3 else 1)
                for i in range(ny):
                    ys[i] = Y[n, i] + step * k[stage - 1, i]
            for c in range(n_out):
                for r in range(n_order):
                    Yd[c, r] = R[row, c, r]
            rhs(ts, ys, z, p, Y, n, prev_Y, prev_S, w, Yd, dy, sig)  # noqa: F821
            for i in range(ny):
                k[stage, i] = dy[i]
            if stage == 0:
                for j in range(n_sig):
                    S[n, j] = sig[j]
                if not _healthy(sig, bound):
                    return DIVERGED, n
                if n == n_steps:  # the signals at t = T: no step after them
                    return COMPLETE, n_steps
                update(z, sig, p)  # noqa: F821
        for i in range(ny):
            ys[i] = Y[n, i] + dt / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
            Y[n + 1, i] = ys[i]
        if not _healthy(ys, bound):
            return DIVERGED, n + 1
    return COMPLETE, n_steps


@njit(cache=True)
def no_update(z: np.ndarray, sig: np.ndarray, p) -> None:
    """The ``update`` of a model without discrete state."""


def specialise(func: Callable, name: str, **names: Callable) -> Callable:
    """``func`` (a plain Python function) compiled with ``names`` in place of the globals of
    those names, as a function of its own: ``name`` must be unique per choice of ``names``,
    for it names the copy's entry in numba's on-disk cache."""
    scope = dict(func.__globals__, **names)
    copy = types.FunctionType(func.__code__, scope, name)
    copy.__qualname__ = name
    copy.__doc__ = func.__doc__
    return njit(cache=True)(copy)


def bind(name: str, rhs: Callable, update: Callable = no_update) -> Callable:
    """Compile the RK4 loop for one model, its ``rhs`` inlined at the loop's one call site
    (numba ``inline="always"``: no call per stage, and no reference counting of the arrays it
    is passed; measured 1.04-2.1× faster per iteration than a call). ``name`` must be unique
    per (rhs, update) pair: the loop is cached under it."""
    stage = njit(inline="always")(rhs.py_func)
    return specialise(_integrate, name, rhs=stage, update=update)


@functools.cache
def loop_of(name: str, key: str, rhs: Callable, update: Callable, **names: Callable) -> Callable:
    """The RK4 loop of controller ``name`` around the components whose compiled functions are
    ``names`` (``key``: unique per their sources): its ``rhs`` and ``update``, plain Python
    functions that call the components by those global names, compiled with them as
    ``rhs_<name>_<key>`` and ``update_<name>_<key>`` and bound as ``integrate_<name>_<key>``
    (once per process: a second build of the same combination gets the same loop). Every
    compiled function that takes the loop's params is compiled per combination: numba's cache
    index of a function lists the types it was compiled for, and a module's parameter type in a
    shared index would have to be imported to read the index in any run."""
    return bind(f"integrate_{name}_{key}", specialise(rhs, f"rhs_{name}_{key}", **names),
                specialise(update, f"update_{name}_{key}", **names))  # fmt: skip


def passes(ended: Iteration, learned: Iteration | None) -> Iteration:
    """The step between iterations of most loops: the next one learns from the one that ended."""
    return ended


@dataclass
class ClosedLoop:
    """A compiled closed loop and how to start each of its iterations.

    ``states`` names the columns of the state trace ``Y`` (the plant's states first),
    ``signals`` those of the signal trace ``S``. ``initial(x0, previous)`` returns ``(y0, z0)``
    for an iteration from the plant's initial state and the iteration it learns from (``None``
    for k = 1): this is where end values are carried over, e.g. β̂_k(0) = β̂_{k−1}(T).
    ``between(ended, learned)`` is the step between two iterations: from the iteration that
    ended and the one it learned from, the iteration the next one learns from (its previous
    traces and ``initial``'s ``previous``). It returns a new :class:`Iteration` and never edits
    ``ended``, which is what was recorded: §5.4's Q-filter filters a copy of the weights'
    traces; the classical laws carry their last n iterations in :attr:`Iteration.learned`.
    ``reference`` is y_d of each of the plant's ``outputs``, handed to ``rhs`` as ``Yd``.
    """

    name: str
    states: list[str]
    signals: list[str]
    params: tuple
    integrate: Callable
    initial: Callable[[np.ndarray, Iteration | None], tuple[np.ndarray, np.ndarray]]
    n_plant: int
    reference: Reference
    outputs: int = 1
    n_noise: int = 0
    info: dict = field(default_factory=dict)
    between: Callable[[Iteration, Iteration | None], Iteration] = passes
    _tables: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def reference_table(self, dt: float, n_steps: int) -> np.ndarray:
        """The reference on the grid's stage times (:func:`ailc_cli.reference.tabulate`),
        computed once per grid and reference: every iteration of a run reads the same table."""
        last = max(self.reference.channel, default=0)
        if last >= self.outputs:  # an rhs reads Yd[c] unchecked
            raise ValueError(f"{self.name}: the reference names output {last}, the plant has "
                             f"{self.outputs}")  # fmt: skip
        key = (dt, n_steps, self.reference, self.outputs)
        if key not in self._tables:
            self._tables[key] = tabulate(self.reference, dt, n_steps, self.outputs)
        return self._tables[key]


@dataclass
class Iteration:
    """One iteration's traces on the grid t = 0, dt, ..., T; rows ``n_valid`` on are unset."""

    k: int
    t: np.ndarray
    Y: np.ndarray
    S: np.ndarray
    x0: np.ndarray
    status: int
    n_valid: int
    wall_s: float
    learned: dict = field(default_factory=dict)  # what a loop's ``between`` carries forward

    def signal(self, loop: ClosedLoop, name: str) -> np.ndarray:
        return self.S[: self.n_valid, loop.signals.index(name)]

    def state(self, loop: ClosedLoop, name: str) -> np.ndarray:
        return self.Y[: self.n_valid, loop.states.index(name)]


def steps(T: float, dt: float) -> int:
    """N = round(T/dt), the number of steps of an iteration."""
    return int(round(T / dt))


def grid(T: float, dt: float) -> tuple[np.ndarray, int]:
    """The time grid of an iteration: N = round(T/dt) steps of exactly dt."""
    n_steps = steps(T, dt)
    return np.arange(n_steps + 1) * dt, n_steps


def warm_up(loop: ClosedLoop) -> None:
    """Compile (or load from the cache) ``loop.integrate`` with one step, outside any timing."""
    y0, z0 = loop.initial(np.zeros(loop.n_plant), None)
    Y = np.zeros((2, y0.size))
    S = np.zeros((2, len(loop.signals)))
    noise = np.zeros((2, max(loop.n_noise, 1)))
    R = loop.reference_table(1e-3, 1)
    loop.integrate(y0, z0, loop.params, Y.copy(), S.copy(), noise, R, 1e-3, 1, 1e300, Y, S)


def run_iteration(
    loop: ClosedLoop,
    k: int,
    x0: np.ndarray,
    noise: np.ndarray,
    previous: Iteration | None,
    T: float,
    dt: float,
    bound: float,
) -> Iteration:
    """Simulate iteration ``k`` from plant state ``x0``, learning from ``previous`` (what the
    loop's ``between`` step returned after the iteration before; None for k = 1)."""
    t, n_steps = grid(T, dt)
    y0, z0 = loop.initial(np.asarray(x0, dtype=np.float64), previous)
    Y = np.zeros((n_steps + 1, y0.size))
    S = np.zeros((n_steps + 1, len(loop.signals)))
    if previous is None:  # every estimate of iteration 0 is zero, e.g. β̂_0 ≡ 0 (2.24)
        prev_Y, prev_S = np.zeros_like(Y), np.zeros_like(S)
    else:
        prev_Y, prev_S = previous.Y, previous.S
    R = loop.reference_table(dt, n_steps)
    start = time.perf_counter()
    status, n = loop.integrate(y0, z0, loop.params, prev_Y, prev_S, noise, R, dt, n_steps, bound,
                               Y, S)  # fmt: skip
    wall = time.perf_counter() - start
    n_valid = n_steps + 1 if status == COMPLETE else n
    return Iteration(k, t, Y, S, np.asarray(x0, dtype=np.float64), int(status), n_valid, wall)
