"""``hydra/launcher=ailc``: the jobs of a sweep in parallel, each in a forked worker process.

It runs any Hydra task function. What it promises beyond Hydra's basic launcher:

- ``n_jobs`` workers at once (default: the CPUs this process may use) in ailc's one worker
  pool (:mod:`ailc_cli.running.pool`, which ``ailc tune`` and ``ailc book`` use too): each
  worker is a process forked from the driver, so what the driver has imported and compiled
  (numba's loops) is there without being loaded again, and runs job after job (the pool's
  ``reuse``): a job leaves its worker as Hydra's ``run_job`` leaves a process (the working
  folder, ``HydraConfig``, the environment restored; the job's logging replaced by the next
  job's), with the master config's Hydra node given back;
- each job is composed once: a worker runs the config its caller composed and checked for it
  (:func:`ailc_cli.config.jobs.hand_over`; ``ailc run -m`` does this), or else composes its
  own job, in parallel with the other workers, as Hydra's basic launcher would;
- in an interactive terminal, one progress bar over the sweep's jobs (done/total, failed,
  ETA); what the jobs print is shown above it as each job ends; elsewhere (a log, SLURM's
  output file) a line ``[sweep] done/total jobs done, failed, s, s left`` every
  ``progress_every`` seconds, beside each job's own line;
- a worker that dies (``kill -9``, out of memory) fails its own job only: the other jobs run to
  the end, and the dead job's return is a :class:`WorkerDied` failure;
- workers end when the driver dies (``PR_SET_PDEATHSIG``: they get SIGTERM); an interrupt of
  the driver (SIGINT, SIGTERM) is passed on to the running workers, which are waited for before
  the interrupt goes on.
"""

import contextlib
import copy
import functools
import io
import logging
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from hydra import version
from hydra._internal.config_loader_impl import get_overrides_dirname
from hydra._internal.deprecation_warning import deprecation_warning
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override
from hydra.core.utils import (
    JobReturn,
    JobRuntime,
    JobStatus,
    _flush_loggers,
    configure_log,
    env_override,
    setup_globals,
)
from hydra.errors import CompactHydraException
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf, flag_override, open_dict, read_write
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from ailc_cli.config.jobs import handed_over, made
from ailc_cli.interrupt import record_once
from ailc_cli.records.tables import PipeConsole
from ailc_cli.records.yaml_text import container, dump, to_yaml
from ailc_cli.running.pool import Lost, Pool

log = logging.getLogger(__name__)
# what Hydra's run_job warns when a job's hydra.job.chdir is unset under version_base < 1.2
CHDIR_WARNING = (
    "Future Hydra versions will no longer change working directory at job runtime by default.\n"
    "See https://hydra.cc/docs/1.2/upgrades/1.1_to_1.2/changes_to_job_working_dir/ for more "
    "information."
)


@dataclass
class AilcLauncherConf:
    _target_: str = "hydra_plugins.ailc_launcher.ailc_launcher.AilcLauncher"
    n_jobs: int = 0  # 0: one worker per CPU this process may use
    # seconds between the lines of the sweep's progress outside a terminal (≤ 0: every job)
    progress_every: float = 10.0


ConfigStore.instance().store(group="hydra/launcher", name="ailc", node=AilcLauncherConf)


class WorkerDied(CompactHydraException):
    """A job's worker process ended without returning (killed, or crashed)."""


def _put(container: DictConfig, nodes: dict) -> None:
    """``container[key] = node`` for each of ``nodes`` without OmegaConf's deep copy of the
    node, which moves."""
    with flag_override(container, "no_deepcopy_set_nodes", True), open_dict(container):
        for key, node in nodes.items():
            node._set_parent(None)
            container[key] = node


# the overrides this worker's jobs were given, parsed (the jobs of a sweep share most of them)
_PARSED: dict[str, Override] = {}


def _parsed(overrides: Sequence[str]) -> list[Override]:
    """``overrides`` parsed as Hydra parses them, each text once per worker."""
    new = [o for o in dict.fromkeys(overrides) if o not in _PARSED]
    if new:
        _PARSED.update(zip(new, OverridesParser.create().parse_overrides(new), strict=True))
    return [_PARSED[o] for o in overrides]


@dataclass
class _Lent:
    """In a worker, the master's Hydra node that job_config lends the jobs handed over, the
    group choices (as handed over) set in it last, and the node as a container, once made for
    them (it differs from job to job only in the keys job_config and run_owned set: the job's
    number, overrides, override_dirname and folder)."""

    node: DictConfig | None = None
    choices: DictConfig | None = None
    container: dict | None = None
    texts: dict | None = None  # the lines of hydra.yaml of each entry of the node not PER_JOB


_LENT = _Lent()


def job_config(master: DictConfig, loader, overrides: Sequence[str], idx: int) -> DictConfig:
    """The config of job ``idx``: the one handed over (made from its recipe), with the sweep's
    Hydra node (``master``'s, which Hydra's ``load_sweep_config`` starts from too) set for this
    job as Hydra sets it (its group choices, its task overrides and their
    ``override_dirname``); else composed here by
    ``loader`` as Hydra's own launchers compose it. ``master`` is the worker's own (forked
    with it, and its jobs run one at a time): its Hydra node joins the job's config uncopied,
    its per-job keys set anew for each job, and goes back to ``master`` when the job ends
    (:func:`_job`)."""
    if (handed := handed_over(overrides)) is not None:
        recipe, choices = handed
        config = made(recipe)
        hydra = master._get_node("hydra")
        dirname = hydra.job.config.override_dirname
        with read_write(hydra), open_dict(hydra):
            if _LENT.node is not hydra or _LENT.choices is not choices:  # not the job before's
                hydra.runtime.choices = choices
                _LENT.node, _LENT.choices, _LENT.container = hydra, choices, None
            hydra.overrides.task = list(overrides)
            hydra.job.override_dirname = get_overrides_dirname(
                overrides=_parsed(overrides), kv_sep=dirname.kv_sep, item_sep=dirname.item_sep,
                exclude_keys=dirname.exclude_keys)  # fmt: skip
        _put(config, {"hydra": hydra})
        OmegaConf.copy_cache(from_config=master, to_config=config)
    else:
        config = loader.load_sweep_config(master, list(overrides))
    with open_dict(config):
        config.hydra.job.id = idx
        config.hydra.job.num = idx
    return config


def _job(idx: int, overrides: Sequence[str], launcher, capture: bool
         ) -> tuple[JobReturn, str, str]:  # fmt: skip
    """A worker's task (:mod:`ailc_cli.running.pool`, whose workers run job after job): take
    or compose job ``idx`` and run it; its JobReturn and (``capture``) what it printed on
    stdout and on stderr. The master config's Hydra node, which the job's config borrowed, is
    the master's again when it returns. A job handed over returns without its configs (the
    driver holds them, and the job's ``.hydra/`` records them): pickled in the worker and
    unpickled by the driver they cost 256 short jobs ~8 ms of wall time each (36-38 -> 27-29)."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.ExitStack() as stack:
            if capture:
                stack.enter_context(contextlib.redirect_stdout(out))
                stack.enter_context(contextlib.redirect_stderr(err))
            config = job_config(launcher.config, launcher.hydra_context.config_loader,
                                overrides, idx)  # fmt: skip
            ret = run_owned(launcher.hydra_context, launcher.task_function, config)
        if handed_over(overrides) is not None:  # the driver has its configs: not sent back
            ret.cfg = ret.hydra_cfg = None
    except Exception as exc:  # noqa: BLE001 - a job whose config does not compose fails alone
        ret = failed_return(overrides, exc)
    finally:
        launcher.config._get_node("hydra")._set_parent(launcher.config)
    return ret, out.getvalue(), err.getvalue()


def run_owned(hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
              ) -> JobReturn:  # fmt: skip
    """Hydra's ``run_job`` (``hydra.core.utils``, Hydra 1.3) for a job of a sweep, in its folder
    ``hydra.sweep.dir/hydra.sweep.subdir``, for a ``config`` this worker owns: the same Hydra
    node (``HydraConfig``), task config, working folder, logging, ``.hydra/`` files,
    environment and callbacks, without its copies (two masked copies of the Hydra node, a copy
    of the whole config and one of the Hydra node: ~45 ms of a short job). The Hydra node is
    shared by ``HydraConfig`` and the JobReturn, and the task's config shares the task's nodes
    (a copy only when callbacks, which get the whole config, run); ``hydra.yaml`` of the node
    job_config lends is written from its container (:func:`_hydra_yaml`)."""
    callbacks = hydra_context.callbacks
    old_cwd = os.getcwd()
    instance = HydraConfig.instance()
    orig_hydra_cfg = instance.cfg
    hydra_node = config._get_node("hydra")
    readonly = hydra_node._get_node_flag("readonly")
    OmegaConf.set_readonly(hydra_node, True)
    view = OmegaConf.create()  # HydraConfig.set_config's masked copy, uncopied
    _put(view, {"hydra": hydra_node})
    hydra_node._set_parent(config)  # its interpolations see the whole config, as in Hydra
    instance.cfg = view
    _chdir = None
    output_dir = os.path.join(str(OmegaConf.select(config, "hydra.sweep.dir")),
                              str(OmegaConf.select(config, "hydra.sweep.subdir")))  # fmt: skip
    with read_write(config.hydra.runtime), open_dict(config.hydra.runtime):
        config.hydra.runtime.output_dir = os.path.abspath(output_dir)
    try:
        ret = JobReturn()
        task_cfg = _task_part(config) if not callbacks.callbacks else _task_copy(config)
        ret.cfg = task_cfg
        ret.hydra_cfg = view
        ret.overrides = OmegaConf.to_container(config.hydra.overrides.task)
        Path(output_dir).mkdir(parents=True, exist_ok=True)
        _chdir = _alone(hydra_node, view, config, lambda: hydra_node.job.chdir)
        if _chdir is None:  # as Hydra decides it
            _chdir = not version.base_at_least("1.2")
            if _chdir:
                deprecation_warning(message=CHDIR_WARNING, stacklevel=2)
        if _chdir:
            os.chdir(output_dir)
            ret.working_dir = output_dir
        else:
            ret.working_dir = os.getcwd()
        configure_log(config.hydra.job_logging, config.hydra.verbose)
        if config.hydra.output_subdir is not None:
            folder = Path(config.hydra.runtime.output_dir) / config.hydra.output_subdir
            folder.mkdir(parents=True, exist_ok=True)
            task = config.hydra.overrides.task
            for name, text in (("config.yaml", to_yaml(task_cfg)),
                               ("hydra.yaml", _hydra_yaml(view, hydra_node)),
                               ("overrides.yaml", to_yaml(task))):  # fmt: skip
                (folder / name).write_text(text, encoding="utf-8")
        env_set = _alone(
            hydra_node,
            view,
            config,
            lambda: OmegaConf.to_container(hydra_node.job.env_set, resolve=True),
        )
        with env_override(env_set):
            callbacks.on_job_start(config=config, task_function=task_function)
            try:
                ret.return_value = task_function(task_cfg)
                ret.status = JobStatus.COMPLETED
            except Exception as e:  # noqa: BLE001 - as Hydra's run_job: the job's failure
                ret.return_value = e
                ret.status = JobStatus.FAILED
        ret.task_name = JobRuntime.instance().get("name")
        _flush_loggers()
        callbacks.on_job_end(config=config, job_return=ret)
        return ret
    finally:
        instance.cfg = orig_hydra_cfg
        OmegaConf.set_readonly(hydra_node, readonly)  # as given: it may serve the next job
        if _chdir:
            os.chdir(old_cwd)


def _hydra_yaml(view: DictConfig, node: DictConfig) -> str:
    """``hydra.yaml``: ``to_yaml(view)`` of the job's Hydra ``node``; for the node job_config
    lends (:data:`_LENT`), its container made once per group choice in this worker, the job's
    own keys put in, and the lines of the entries that hold none of them written once too."""
    if node is not _LENT.node:
        return to_yaml(view)
    if _LENT.container is None:
        _LENT.container = container(view)["hydra"]
        _LENT.texts = {k: None if k in PER_JOB else _entry(k, v)
                       for k, v in _LENT.container.items()}  # fmt: skip
    plain = _LENT.container
    plain["job"].update(id=node.job.id, num=node.job.num,
                        override_dirname=node.job.override_dirname)  # fmt: skip
    plain["overrides"]["task"] = list(node.overrides.task)
    plain["runtime"]["output_dir"] = node.runtime.output_dir
    return "hydra:\n" + "".join(_entry(k, plain[k]) if text is None else text
                                 for k, text in _LENT.texts.items())  # fmt: skip


# the entries of the Hydra node in which a job's keys are (job_config's and run_owned's)
PER_JOB = ("overrides", "job", "runtime")


def _entry(key: str, value) -> str:
    """The lines of ``hydra.yaml`` that the Hydra node's entry ``key`` takes: a block mapping's
    entries are written each alone, so the file is the concatenation of its entries' lines."""
    return dump({"hydra": {key: value}}).removeprefix("hydra:\n")


def _task_part(config: DictConfig) -> DictConfig:
    """The task's config: ``config`` without its Hydra node, with its flags; its nodes shared,
    not copied, and their parent the task's config (its interpolations resolve there, as in
    the copy Hydra's ``run_job`` hands the task)."""
    task = OmegaConf.create(flags=dict(config._metadata.flags))
    _put(task, {key: config._get_node(key) for key in config if key != "hydra"})
    return task


def _task_copy(config: DictConfig) -> DictConfig:
    """The task's config as Hydra's ``run_job`` makes it, a copy: callbacks get ``config``, which
    the task's changes must not reach."""
    hydra_node = config._get_node("hydra")
    with read_write(config), open_dict(config):
        del config["hydra"]
    task = copy.deepcopy(config)
    _put(config, {"hydra": hydra_node})
    return task


def _alone(hydra_node: DictConfig, view: DictConfig, config: DictConfig, read):
    """``read()`` with the Hydra node's interpolations resolved in the node alone, as Hydra's
    ``run_job`` reads ``hydra.job.chdir`` and ``env_set`` from its copy of ``HydraConfig``,
    where the task's keys are not in reach (``${q}`` there fails, as with the basic launcher)."""
    hydra_node._set_parent(view)
    try:
        return read()
    finally:
        hydra_node._set_parent(config)


def failed_return(overrides: Sequence[str], error: BaseException) -> JobReturn:
    """The JobReturn of a job that failed with ``error`` before it could return one."""
    ret = JobReturn(overrides=list(overrides), status=JobStatus.FAILED)
    ret._return_value = error
    return ret


def _failed(ret: JobReturn) -> bool:
    """A job that raised, or an ailc job that recorded a failure (its task returns the status)."""
    value = ret._return_value
    return ret.status == JobStatus.FAILED or (
        isinstance(value, str) and value in ("failed", "interrupted")
    )


def _progress(done: int, total: int, failed: int, here: int, elapsed: float) -> str:
    """A sweep's progress as one line (outside a terminal, where the bar is not drawn): its
    jobs done of all, failed, and the time left at the pace of the ``here`` done in
    ``elapsed`` seconds by this launch."""
    left = (total - done) * elapsed / here if here else float("nan")
    return (f"[sweep] {done}/{total} jobs done, {failed} failed, {elapsed:.0f} s, "
            f"{left:.0f} s left")  # fmt: skip


class AilcLauncher(Launcher):
    def __init__(self, n_jobs: int = 0, progress_every: float = 10.0) -> None:
        self.n_jobs = n_jobs if n_jobs > 0 else len(os.sched_getaffinity(0))
        self.progress_every = progress_every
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
        """The jobs in the pool, ``n_jobs`` at a time; each one's return as it ends."""
        results: dict[int, JobReturn] = {}
        capture = not bar.disable
        pool = Pool(self.n_jobs, started=record_once, reuse=True)
        job = functools.partial(_job, launcher=self, capture=capture)  # forked, not pickled
        for idx, overrides in enumerate(job_overrides, start=initial_job_idx):
            pool.submit((idx, tuple(overrides)), job, idx, overrides)
        started = told = time.monotonic()
        first = self.done

        def done(key: tuple, value) -> None:
            nonlocal told
            idx, overrides = key
            if isinstance(value, Lost):
                died = WorkerDied(f"job {idx} ({' '.join(overrides)}): its worker {value.why}")
                ret, printed, errors = failed_return(overrides, died), "", ""
            else:
                ret, printed, errors = value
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
            if bar.disable and time.monotonic() - told >= self.progress_every:
                told = time.monotonic()
                bar.console.print(_progress(self.done, self.total, self.failed,
                                            self.done - first, told - started),
                                  markup=False, highlight=False)  # fmt: skip

        pool.run(done)
        return results
