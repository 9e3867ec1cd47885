"""The one pool of worker processes: a sweep's jobs (``hydra/launcher=ailc``), ``ailc tune``'s
trials and ``ailc book``'s checks and experiments all run in it.

Each task runs in a process of its own, forked from this one when the task starts: what this
process imported and compiled (numba's loops) is there without being loaded again, and
nothing one task leaves in its process reaches another. What the pool promises:

1. at most ``workers`` tasks at once, started in the order they were submitted; ``done`` may
   submit more while others run;
2. a task's return value comes back to ``done(key, value)`` in this process, in the order the
   tasks end; a task whose process ends without returning one (killed, crashed, a value that
   cannot be pickled, an exception) comes back as :class:`Lost`, saying why; the others run on;
3. a worker ends when this process dies (``PR_SET_PDEATHSIG``: it gets SIGTERM); an interrupt
   pending here when it forked is not the worker's;
4. an interrupt here (SIGINT, SIGTERM, or a KeyboardInterrupt raised by ``done``) stops the
   queue and is passed on to the running tasks as SIGTERM; they get :data:`GRACE_S` seconds to
   record it (what they return still reaches ``done``), the rest are killed, and the interrupt
   goes on.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import time
from collections import deque
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from multiprocessing.connection import wait

from ailc_cli.interrupt import handled, raise_pending

GRACE_S = 30.0  # how long interrupted workers get to record it before they are killed
_PR_SET_PDEATHSIG = 1


@dataclass(frozen=True)
class Lost:
    """A task that returned nothing: ``why`` completes "its worker ..."; ``error`` is the
    exception the task raised, when it could be sent back."""

    why: str
    error: BaseException | None = None


def end_with_parent(parent: int) -> None:
    """In a worker: get SIGTERM when the process ``parent`` dies; end now if it already has."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:
        os._exit(143)


def death(code: int | None) -> str:
    """Why a worker that exited with ``code`` returned nothing."""
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exited with code {code} before returning"


def _serve(conn, parent: int, started: Callable[[], None] | None, fn: Callable, args: tuple,
           reuse: bool) -> None:  # fmt: skip
    """A forked worker: run ``fn(*args)`` (inherited from the fork) and send back what it
    returned, or why it did not; with ``reuse``, then each task received, until it receives
    None."""
    try:
        end_with_parent(parent)
        handled()
        if started is not None:
            started()
        while True:
            try:
                value = fn(*args)
            except Exception as exc:  # noqa: BLE001 - the task fails alone; the caller is told
                value = Lost(f"raised {type(exc).__name__}: {exc}", exc)
            try:
                conn.send(value)
            except Exception as exc:  # noqa: BLE001 - an unpicklable value (or exception)
                conn.send(Lost(f"returned a value that cannot be sent back: {exc}"))
            if not reuse:
                break
            task = conn.recv()
            if task is None:  # the pool is done with this worker
                break
            new_fn, args = task
            fn = fn if new_fn is None else new_fn  # None: the function it ran last
    except KeyboardInterrupt:  # SIGINT or SIGTERM: the task recorded what it could
        os._exit(130)
    conn.close()


class Pool:
    """Tasks ``fn(*args)`` in forked processes, ``workers`` at a time (module docstring).
    ``started`` runs first in every worker (its signal handlers, for instance). A task's
    process is its own unless ``reuse``: then a worker, once its task has ended, runs the next
    one queued (its ``args`` pickled to it, and ``fn`` unless it is the function the worker
    ran last, which it keeps: a function that holds a large object, a launcher with its
    config, is sent once, by the fork), so what a task loaded (numba's compiled loops) serves
    the next too; workers that a first task would have forked anyway."""

    def __init__(self, workers: int, started: Callable[[], None] | None = None,
                 reuse: bool = False) -> None:  # fmt: skip
        self.workers = max(1, workers)
        self.started = started
        self.reuse = reuse
        self._queue: deque[tuple[Hashable, Callable, tuple]] = deque()
        self._running: dict = {}  # process -> (key, its end of the pipe, the fn it runs)
        self._idle: list = []  # (process, its end of the pipe, its last fn): reused, waiting
        self._context = multiprocessing.get_context("fork")

    def submit(self, key: Hashable, fn: Callable, *args) -> None:
        """Queue ``fn(*args)``; its value reaches ``done`` with ``key``."""
        self._queue.append((key, fn, args))

    def run(self, done: Callable[[Hashable, object], None]) -> None:
        """Run the queued tasks (and those ``done`` submits) until none is left."""
        try:
            while self._queue or self._running:
                while self._queue and len(self._running) < self.workers:
                    self._start(*self._queue.popleft())
                self._collect(done, timeout=None)
                raise_pending()
        except KeyboardInterrupt:
            self._queue.clear()
            self._stop(done)
            raise
        finally:
            self._close_idle()

    def _start(self, key: Hashable, fn: Callable, args: tuple) -> None:
        if self._idle:
            process, conn, last = self._idle.pop()
            conn.send((None if fn is last else fn, args))
        else:
            conn, theirs = self._context.Pipe(duplex=self.reuse)
            process = self._context.Process(
                target=_serve, args=(theirs, os.getpid(), self.started, fn, args, self.reuse)
            )
            process.start()
            theirs.close()
        self._running[process] = key, conn, fn

    def _collect(self, done: Callable, timeout: float | None) -> None:
        """Give ``done`` the values of the tasks that ended, waiting up to ``timeout`` s."""
        ready = set(wait([p.sentinel for p in self._running]
                         + [c for _, c, _ in self._running.values()], timeout))  # fmt: skip
        for process in [p for p, (_, c, _) in self._running.items()
                        if p.sentinel in ready or c in ready]:  # fmt: skip
            key, conn, fn = self._running.pop(process)
            try:
                value = conn.recv()
            except (EOFError, OSError):
                value = None
            if self.reuse and value is not None and process.is_alive():
                self._idle.append((process, conn, fn))
            else:
                process.join()
                conn.close()
            done(key, Lost(death(process.exitcode)) if value is None else value)

    def _close_idle(self) -> None:
        """End the reused workers that wait for a task (told so: a forked worker holds copies
        of the other pipes' ends, so closing this one is no end-of-file to it)."""
        for process, conn, _ in self._idle:
            conn.send(None)
            conn.close()
            process.join()
        self._idle.clear()

    def _stop(self, done: Callable) -> None:
        """Pass an interrupt on to the running tasks and wait for them to record it."""
        self._close_idle()
        for process in self._running:
            if process.is_alive():
                os.kill(process.pid, signal.SIGTERM)
        deadline = time.monotonic() + GRACE_S
        while self._running and time.monotonic() < deadline:
            self._collect(done, timeout=deadline - time.monotonic())
        for process in self._running:
            process.kill()
        while self._running:
            self._collect(done, timeout=None)
        self._close_idle()
