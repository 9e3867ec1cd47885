"""``hydra/launcher=ailc``: the jobs of a sweep in parallel, each in a forked worker process.

It runs any Hydra task function. What it promises beyond Hydra's basic launcher:

- ``n_jobs`` workers at once (default: the CPUs this process may use); each job is its own
  process, forked from the driver, so what the driver has imported and compiled (numba's
  loops) is there without being loaded again; each worker composes its own job's config;
- a worker that dies (``kill -9``, out of memory) fails its own job only: the other jobs run to
  the end, and the dead job's return is a :class:`WorkerDied` failure;
- workers end when the driver dies (``PR_SET_PDEATHSIG``: they get SIGTERM); an interrupt of
  the driver (SIGINT, SIGTERM) is passed on to the running workers, which are waited for before
  the interrupt goes on.
"""


import ctypes
import logging
import multiprocessing
import os
import signal
import time
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path

from hydra.core.config_store import ConfigStore
from hydra.core.utils import JobReturn, JobStatus, configure_log, run_job, setup_globals
from hydra.errors import CompactHydraException
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict

from ailc_cli.interrupt import handled, raise_pending

log = logging.getLogger(__name__)

_PR_SET_PDEATHSIG = 1
GRACE_S = 30.0  # how long interrupted workers get to record it before they are killed


@dataclass
class AilcLauncherConf:
    _target_: str = "hydra_plugins.ailc_launcher.ailc_launcher.AilcLauncher"
    n_jobs: int = 0  # 0: one worker per CPU this process may use


ConfigStore.instance().store(group="hydra/launcher", name="ailc", node=AilcLauncherConf)


class WorkerDied(CompactHydraException):
    """A job's worker process ended without returning (killed, or crashed)."""


def end_with_parent(parent: int) -> None:
    """In a worker: get SIGTERM when the driver dies; end now if it already has."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:
        os._exit(143)


def _worker(conn, parent, idx, overrides, launcher) -> None:
    """A forked worker: compose job ``idx`` (in parallel with the other workers), run it, send
    its JobReturn back."""
    try:
        end_with_parent(parent)
        handled()  # an interrupt pending in the driver when it forked is the driver's
        config = launcher.hydra_context.config_loader.load_sweep_config(
            launcher.config, list(overrides)
        )
        with open_dict(config):
            config.hydra.job.id = idx
            config.hydra.job.num = idx
        ret = run_job(hydra_context=launcher.hydra_context, task_function=launcher.task_function,
                      config=config, job_dir_key="hydra.sweep.dir",
                      job_subdir_key="hydra.sweep.subdir")  # fmt: skip
    except KeyboardInterrupt:  # SIGINT or SIGTERM: the task recorded what it could
        os._exit(130)
    except Exception as exc:  # noqa: BLE001 - a job whose config does not compose fails alone
        ret = JobReturn(overrides=list(overrides), status=JobStatus.FAILED)
        ret._return_value = exc
    try:
        conn.send(ret)
    except Exception as exc:  # noqa: BLE001 - an unpicklable return value: say so instead
        ret.status = JobStatus.FAILED
        ret._return_value = RuntimeError(f"the job's return value cannot be sent back: {exc}")
        conn.send(ret)
    conn.close()


def death(code: int | None) -> str:
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exited with code {code} before returning"


class AilcLauncher(Launcher):
    def __init__(self, n_jobs: int = 0) -> None:
        self.n_jobs = n_jobs if n_jobs > 0 else len(os.sched_getaffinity(0))
        self.config: DictConfig | None = None
        self.task_function: TaskFunction | None = None
        self.hydra_context: HydraContext | None = None

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.config = config
        self.hydra_context = hydra_context
        self.task_function = task_function

    def launch(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        assert self.config is not None and self.hydra_context is not None
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        log.info(f"Launching {len(job_overrides)} jobs locally, {self.n_jobs} at a time")
        ctx = multiprocessing.get_context("fork")
        pending = list(enumerate(job_overrides, start=initial_job_idx))
        running: dict = {}  # process -> (job index, overrides, connection)
        results: dict[int, JobReturn] = {}
        try:
            while pending or running:
                while pending and len(running) < self.n_jobs:
                    idx, overrides = pending.pop(0)
                    running[self._start(ctx, idx, overrides)] = idx, overrides
                self._collect(running, results, timeout=None)
                raise_pending()
        except KeyboardInterrupt:
            self._stop(running, results)
            raise
        return [results[i] for i in sorted(results)]

    def _start(self, ctx, idx: int, overrides: Sequence[str]):
        receive, send = ctx.Pipe(duplex=False)
        process = ctx.Process(target=_worker, args=(send, os.getpid(), idx, overrides, self))
        process.start()
        send.close()
        process.receive = receive
        return process

    def _collect(self, running: dict, results: dict, timeout: "float | None") -> None:
        """Take the returns of the workers that ended, waiting up to ``timeout`` s for one."""
        ready = wait([p.sentinel for p in running] + [p.receive for p in running], timeout)
        for process in [p for p in running if p.sentinel in ready or p.receive in ready]:
            idx, overrides = running.pop(process)
            try:
                ret = process.receive.recv()
            except (EOFError, OSError):
                ret = None
            process.join()
            process.receive.close()
            if ret is None:
                ret = JobReturn(overrides=list(overrides), status=JobStatus.FAILED)
                ret._return_value = WorkerDied(
                    f"job {idx} ({' '.join(overrides)}): its worker {death(process.exitcode)}"
                )
            results[idx] = ret

    def _stop(self, running: dict, results: dict) -> None:
        """Pass an interrupt on to the workers and wait for them to record it."""
        for process in running:
            if process.is_alive():
                os.kill(process.pid, signal.SIGTERM)
        deadline = time.monotonic() + GRACE_S
        while running and time.monotonic() < deadline:
            self._collect(running, results, timeout=deadline - time.monotonic())
        for process in running:
            process.kill()
        while running:
            self._collect(running, results, timeout=None)
