"""``hydra/launcher=ailc``: the jobs of a sweep in parallel, each in a forked worker process.

It runs any Hydra task function. What it promises beyond Hydra's basic launcher:

- ``n_jobs`` workers at once (default: the CPUs this process may use); each job is its own
  process, forked from the driver, so what the driver has imported and compiled (numba's
  loops) is there without being loaded again;
- each job is composed once: a worker runs the config its caller composed and checked for it
  (:func:`hand_over`; ``ailc run -m`` does this), or else composes its own job, in parallel
  with the other workers, as Hydra's basic launcher would;
- in an interactive terminal, one progress bar over the sweep's jobs (done/total, failed,
  ETA); what the jobs print is shown above it as each job ends;
- a worker that dies (``kill -9``, out of memory) fails its own job only: the other jobs run to
  the end, and the dead job's return is a :class:`WorkerDied` failure;
- workers end when the driver dies (``PR_SET_PDEATHSIG``: they get SIGTERM); an interrupt of
  the driver (SIGINT, SIGTERM) is passed on to the running workers, which are waited for before
  the interrupt goes on.
"""

import contextlib
import ctypes
import io
import logging
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path

from hydra._internal.config_loader_impl import get_overrides_dirname
from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import (
    JobReturn,
    JobStatus,
    configure_log,
    run_job,
    setup_globals,
)
from hydra.errors import CompactHydraException
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf, open_dict
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from ailc_cli.interrupt import handled, raise_pending, record_once
from ailc_cli.records.tables import PipeConsole

log = logging.getLogger(__name__)

_PR_SET_PDEATHSIG = 1
GRACE_S = 30.0  # how long interrupted workers get to record it before they are killed


@dataclass
class AilcLauncherConf:
    _target_: str = "hydra_plugins.ailc_launcher.ailc_launcher.AilcLauncher"
    n_jobs: int = 0  # 0: one worker per CPU this process may use


ConfigStore.instance().store(group="hydra/launcher", name="ailc", node=AilcLauncherConf)

# The jobs' configs as their caller composed and checked them, by the job's overrides.
_COMPOSED: dict[tuple[str, ...], tuple[DictConfig, DictConfig]] = {}


def hand_over(jobs: dict[tuple[str, ...], tuple[DictConfig, DictConfig]]) -> None:
    """Give the launcher a sweep's jobs already composed: by the job's overrides as the sweeper
    words them, its config without Hydra's node and its group choices (Hydra's
    ``hydra.runtime.choices``). The worker of such a job runs this config instead of composing
    it again."""
    _COMPOSED.clear()
    _COMPOSED.update(jobs)


class WorkerDied(CompactHydraException):
    """A job's worker process ended without returning (killed, or crashed)."""


def end_with_parent(parent: int) -> None:
    """In a worker: get SIGTERM when the driver dies; end now if it already has."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:
        os._exit(143)


def job_config(master: DictConfig, loader, overrides: Sequence[str], idx: int) -> DictConfig:
    """The config of job ``idx``: the one handed over, with the sweep's Hydra node (``master``'s,
    which Hydra's ``load_sweep_config`` starts from too) set for this job as Hydra sets it (its
    group choices, its task overrides and their ``override_dirname``); else composed here by
    ``loader`` as Hydra's own launchers compose it."""
    if tuple(overrides) in _COMPOSED:
        config, choices = _COMPOSED[tuple(overrides)]
        job = master.hydra.job.config.override_dirname
        parsed = OverridesParser.create().parse_overrides(list(overrides))
        with open_dict(config):
            config.hydra = master.hydra
            config.hydra.runtime.choices = choices
            config.hydra.overrides.task = list(overrides)
            config.hydra.job.override_dirname = get_overrides_dirname(
                overrides=parsed, kv_sep=job.kv_sep, item_sep=job.item_sep,
                exclude_keys=job.exclude_keys)  # fmt: skip
        OmegaConf.copy_cache(from_config=master, to_config=config)
    else:
        config = loader.load_sweep_config(master, list(overrides))
    with open_dict(config):
        config.hydra.job.id = idx
        config.hydra.job.num = idx
    return config


def _worker(conn, parent, idx, overrides, launcher, capture: bool) -> None:
    """A forked worker: take or compose job ``idx``, run it, send back its JobReturn and
    (``capture``) what it printed on stdout and on stderr."""
    out, err = io.StringIO(), io.StringIO()
    try:
        end_with_parent(parent)
        handled()  # an interrupt pending in the driver when it forked is the driver's
        record_once()  # the terminal's SIGINT and the driver's SIGTERM: one is recorded
        with contextlib.ExitStack() as stack:
            if capture:
                stack.enter_context(contextlib.redirect_stdout(out))
                stack.enter_context(contextlib.redirect_stderr(err))
            config = job_config(launcher.config, launcher.hydra_context.config_loader,
                                overrides, idx)  # fmt: skip
            ret = run_job(hydra_context=launcher.hydra_context,
                          task_function=launcher.task_function, config=config,
                          job_dir_key="hydra.sweep.dir",
                          job_subdir_key="hydra.sweep.subdir")  # fmt: skip
    except KeyboardInterrupt:  # SIGINT or SIGTERM: the task recorded what it could
        os._exit(130)
    except Exception as exc:  # noqa: BLE001 - a job whose config does not compose fails alone
        ret = JobReturn(overrides=list(overrides), status=JobStatus.FAILED)
        ret._return_value = exc
    try:
        conn.send((ret, out.getvalue(), err.getvalue()))
    except Exception as exc:  # noqa: BLE001 - an unpicklable return value: say so instead
        ret.status = JobStatus.FAILED
        ret._return_value = RuntimeError(f"the job's return value cannot be sent back: {exc}")
        conn.send((ret, out.getvalue(), err.getvalue()))
    conn.close()


def death(code: int | None) -> str:
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exited with code {code} before returning"


def _failed(ret: JobReturn) -> bool:
    """A job that raised, or an ailc job that recorded a failure (its task returns the status)."""
    value = ret._return_value
    return ret.status == JobStatus.FAILED or (
        isinstance(value, str) and value in ("failed", "interrupted")
    )


class AilcLauncher(Launcher):
    def __init__(self, n_jobs: int = 0) -> None:
        self.n_jobs = n_jobs if n_jobs > 0 else len(os.sched_getaffinity(0))
        self.config: DictConfig | None = None
        self.task_function: TaskFunction | None = None
        self.hydra_context: HydraContext | None = None
        self.total = 0  # the jobs the sweep launches in all (the bar's total)
        self.done = 0
        self.failed = 0

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.config = config
        self.hydra_context = hydra_context
        self.task_function = task_function

    def expect(self, total: int) -> None:
        """The sweep will launch ``total`` jobs, in one or more :meth:`launch` calls."""
        self.total = total

    def launch(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        assert self.config is not None and self.hydra_context is not None
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        log.info(f"Launching {len(job_overrides)} jobs locally, {self.n_jobs} at a time")
        self.total = max(self.total, self.done + len(job_overrides))
        console = PipeConsole()
        with Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                      TextColumn("{task.fields[failed]} failed"), TimeElapsedColumn(),
                      TextColumn("ETA"), TimeRemainingColumn(), console=console,
                      disable=not console.is_terminal, redirect_stdout=False,
                      redirect_stderr=False) as bar:  # fmt: skip
            task = bar.add_task("sweep", total=self.total, completed=self.done,
                                failed=self.failed)  # fmt: skip
            results = self._run_all(job_overrides, initial_job_idx, bar, task)
        return [results[i] for i in sorted(results)]

    def _run_all(self, job_overrides, initial_job_idx, bar, task) -> dict[int, JobReturn]:
        ctx = multiprocessing.get_context("fork")
        pending = list(enumerate(job_overrides, start=initial_job_idx))
        running: dict = {}  # process -> (job index, overrides)
        results: dict[int, JobReturn] = {}
        capture = not bar.disable
        try:
            while pending or running:
                while pending and len(running) < self.n_jobs:
                    idx, overrides = pending.pop(0)
                    running[self._start(ctx, idx, overrides, capture)] = idx, overrides
                self._collect(running, results, bar, task, timeout=None)
                raise_pending()
        except KeyboardInterrupt:
            self._stop(running, results, bar, task)
            raise
        return results

    def _start(self, ctx, idx: int, overrides: Sequence[str], capture: bool):
        receive, send = ctx.Pipe(duplex=False)
        process = ctx.Process(target=_worker,
                              args=(send, os.getpid(), idx, overrides, self, capture))  # fmt: skip
        process.start()
        send.close()
        process.receive = receive
        return process

    def _collect(self, running: dict, results: dict, bar, task, timeout: "float | None") -> None:
        """Take the returns of the workers that ended, waiting up to ``timeout`` s for one."""
        ready = wait([p.sentinel for p in running] + [p.receive for p in running], timeout)
        for process in [p for p in running if p.sentinel in ready or p.receive in ready]:
            idx, overrides = running.pop(process)
            try:
                ret, printed, errors = process.receive.recv()
            except (EOFError, OSError):
                ret, printed, errors = None, "", ""
            process.join()
            process.receive.close()
            if ret is None:
                ret = JobReturn(overrides=list(overrides), status=JobStatus.FAILED)
                ret._return_value = WorkerDied(
                    f"job {idx} ({' '.join(overrides)}): its worker {death(process.exitcode)}"
                )
            results[idx] = ret
            self.done += 1
            self.failed += _failed(ret)
            if printed:
                bar.console.print(printed, end="", markup=False, highlight=False)
            if errors and sys.stderr.isatty():  # the bar's terminal: above the bar too
                bar.console.print(errors, end="", markup=False, highlight=False)
            elif errors:
                sys.stderr.write(errors)
            bar.update(task, completed=self.done, failed=self.failed)

    def _stop(self, running: dict, results: dict, bar, task) -> None:
        """Pass an interrupt on to the workers and wait for them to record it."""
        for process in running:
            if process.is_alive():
                os.kill(process.pid, signal.SIGTERM)
        deadline = time.monotonic() + GRACE_S
        while running and time.monotonic() < deadline:
            self._collect(running, results, bar, task, timeout=deadline - time.monotonic())
        for process in running:
            process.kill()
        while running:
            self._collect(running, results, bar, task, timeout=None)
