"""Signals and pipes: how a run stops when it is told to, and when its output goes away.

SIGTERM (SLURM preemption and time-outs, submitit's requeue signal) raises :class:`Terminated`,
a ``KeyboardInterrupt``, so that it stops a run exactly as SIGINT does: the run folder records
``interrupted`` and the command exits 143 (SIGINT: 130) with one line. A closed output pipe
(``ailc ... | head``) silences stdout instead of failing the command.
"""

from __future__ import annotations

import os
import signal
import sys


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived."""


# The interrupt that arrived and was not yet handled. Python swallows an exception raised in
# a weakref callback or a __del__ (where a signal handler may happen to run), so the run's
# loop also checks this between iterations (:func:`raise_pending`).
_pending: list[KeyboardInterrupt] = []
_once: list[bool] = [False]


def _interrupt(signum, frame) -> None:
    if _once[0] and _pending:  # the first is being recorded (record_once)
        return
    exc = Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
    _pending[:] = [exc]
    raise exc


def record_once() -> None:
    """In a process that records one interrupt and ends (a sweep's job worker, which its
    driver kills after a grace time): a second signal, while the first is being recorded, is
    not raised into the recording (a terminal's Ctrl-C reaches the worker, and then the
    driver passes it on as SIGTERM)."""
    _once[0] = True


def catch_signals() -> None:
    """SIGTERM raises :class:`Terminated` and SIGINT KeyboardInterrupt, also where the process
    was started with SIGINT ignored (a background job of a non-interactive shell); a swallowed
    one is not printed (it is raised again by :func:`raise_pending`)."""
    signal.signal(signal.SIGTERM, _interrupt)
    signal.signal(signal.SIGINT, _interrupt)
    previous = sys.unraisablehook

    def quiet(unraisable) -> None:
        if not isinstance(unraisable.exc_value, KeyboardInterrupt):
            previous(unraisable)

    sys.unraisablehook = quiet


def is_signal(exc: KeyboardInterrupt) -> bool:
    """Whether ``exc`` is the interrupt a signal raised (not one that code raised itself, such
    as a module of one's own at its import)."""
    return bool(_pending) and _pending[0] is exc


def raise_pending() -> None:
    """Raise an interrupt that arrived and was swallowed; call between units of work."""
    if _pending:
        raise _pending[0]


def handled() -> None:
    """The pending interrupt has been dealt with."""
    _pending.clear()


def _arrived(exc: KeyboardInterrupt) -> KeyboardInterrupt:
    """The interrupt that arrived last: a library that catches it and raises a plain
    KeyboardInterrupt in its place (``ray.get`` does) loses which signal it was."""
    return _pending[0] if _pending and not isinstance(exc, Terminated) else exc


def exit_code(exc: KeyboardInterrupt) -> int:
    """130 for SIGINT, 143 for SIGTERM (128 + the signal's number)."""
    return 143 if isinstance(_arrived(exc), Terminated) else 130


def signal_name(exc: KeyboardInterrupt) -> str:
    return "SIGTERM" if isinstance(_arrived(exc), Terminated) else "SIGINT"


def silence_stdout() -> None:
    """Point stdout at /dev/null, so that nothing more (nor Python's flush at exit) fails."""
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, sys.stdout.fileno())
    os.close(null)
