"""The one worker pool (ailc_cli.running.pool): its four promises, each on real processes."""

from __future__ import annotations

import os
import signal
import time

import pytest

from ailc_cli.running.pool import Lost, Pool


def _pid_and(value):
    return os.getpid(), value


def _sleep_then(seconds: float, value):
    time.sleep(seconds)
    return value


def _kill_myself():
    os.kill(os.getpid(), signal.SIGKILL)


def _raise(message: str):
    raise ValueError(message)


def _unpicklable():
    return lambda: None


def _record_an_interrupt(seconds: float):
    """A task that records an interrupt as a run does: it returns what it recorded."""
    try:
        time.sleep(seconds)
    except KeyboardInterrupt as exc:
        return f"recorded {type(exc).__name__}"
    return "not interrupted"


def test_each_task_runs_in_a_process_of_its_own_and_done_may_submit_more():
    """Promises 1 and 2: every task's value reaches done, each from a process of its own
    (forked, not this one), and a task done submits runs too."""
    pool = Pool(2)
    for i in range(4):
        pool.submit(i, _pid_and, i)
    got: dict = {}

    def done(key, value):
        got[key] = value
        if key == 0:
            pool.submit("more", _pid_and, "more")

    pool.run(done)
    assert sorted(map(str, got)) == ["0", "1", "2", "3", "more"]
    assert {v for _, v in got.values()} == {0, 1, 2, 3, "more"}
    pids = [pid for pid, _ in got.values()]
    assert len(set(pids)) == 5 and os.getpid() not in pids


def test_at_most_workers_tasks_run_at_once():
    """Promise 1: with one worker, two 0.3 s tasks take at least 0.6 s; with two, less."""
    for workers, at_least, below in ((1, 0.6, 10.0), (2, 0.3, 0.6)):
        pool = Pool(workers)
        pool.submit("a", _sleep_then, 0.3, "a")
        pool.submit("b", _sleep_then, 0.3, "b")
        start = time.monotonic()
        pool.run(lambda key, value: None)
        assert at_least <= time.monotonic() - start < below


def test_reused_workers_run_task_after_task_and_a_dead_one_is_replaced():
    """With ``reuse`` one worker runs the queued tasks one after another in one process; a
    task that kills its worker is Lost, and the next task gets a new worker; run returns with
    every worker ended."""
    import multiprocessing

    pool = Pool(1, reuse=True)
    for i in range(3):
        pool.submit(i, _pid_and, i)
    pool.submit("killed", _kill_myself)
    pool.submit("after", _pid_and, "after")
    got: dict = {}
    pool.run(got.__setitem__)
    first = {got[i][0] for i in range(3)}
    assert len(first) == 1 and first != {os.getpid()}
    assert got["killed"] == Lost("killed by SIGKILL")
    assert got["after"][1] == "after" and got["after"][0] not in first
    assert multiprocessing.active_children() == []


def test_a_reused_worker_keeps_the_function_it_ran_and_is_sent_only_the_next_arguments():
    """With ``reuse``, a task function that cannot be pickled (it holds a lambda) runs task
    after task in the worker it was forked with: only the arguments of the next tasks are
    sent; another function is sent with its arguments."""
    import functools

    pool = Pool(1, reuse=True)
    task = functools.partial(_holding, lambda: None)  # pickle refuses it
    for i in range(2):
        pool.submit(i, task, i)
    pool.submit(2, _pid_and, 2)
    got: dict = {}
    pool.run(got.__setitem__)
    assert [got[i][1] for i in range(3)] == [0, 1, 2]
    assert len({got[i][0] for i in range(3)}) == 1  # one worker ran the three


def _holding(unpicklable, value):
    return os.getpid(), value


def test_a_task_that_returns_nothing_is_lost_with_why_and_the_others_run_on():
    """Promise 2: a killed worker, an exception and an unpicklable value each come back as
    Lost saying why; the other tasks' values arrive."""
    pool = Pool(2)
    pool.submit("killed", _kill_myself)
    pool.submit("raised", _raise, "no such gain")
    pool.submit("unpicklable", _unpicklable)
    pool.submit("fine", _pid_and, 1)
    got: dict = {}
    pool.run(got.__setitem__)
    assert got["killed"] == Lost("killed by SIGKILL")
    assert got["raised"].why == "raised ValueError: no such gain"
    assert isinstance(got["raised"].error, ValueError)
    assert got["unpicklable"].why.startswith("returned a value that cannot be sent back")
    assert got["fine"][1] == 1


def test_an_interrupt_stops_the_queue_and_reaches_the_running_tasks():
    """Promise 4: a KeyboardInterrupt raised by done stops the queue; the running task gets
    SIGTERM (raised as KeyboardInterrupt in it, as in a run), records it, and what it returns
    still reaches done before the interrupt goes on."""
    from ailc_cli.interrupt import catch_signals

    previous = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    catch_signals()  # as the ailc command's process has them, inherited by its workers
    try:
        pool = Pool(2)
        pool.submit("first", _pid_and, 0)
        pool.submit("long", _record_an_interrupt, 30.0)
        pool.submit("queued", _pid_and, 2)
        got: dict = {}

        def done(key, value):
            got[key] = value
            if key == "first":
                time.sleep(0.3)  # the long task is running
                raise KeyboardInterrupt

        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            pool.run(done)
        assert time.monotonic() - start < 10.0
        assert got["long"] == "recorded Terminated" and "queued" not in got
    finally:
        signal.signal(signal.SIGTERM, previous[0])
        signal.signal(signal.SIGINT, previous[1])
