"""``hydra/launcher=submitit_local`` and ``submitit_slurm`` as ailc runs them: the launchers of
hydra-submitit-launcher 1.2.0, with one key more, ``jobs_per_task``.

The plugin submits one array task per job, and each task is a new Python process that imports
Hydra and ailc, composes its job again and loads the compiled closed loop: ~2 CPU-s per job
here, for a job of 25 ms under ``hydra/launcher=ailc``; and ``submitit_local`` starts every
task at once. Here an array task runs ``jobs_per_task`` consecutive jobs of the sweep, in ailc's
own launcher (:class:`AilcLauncher`: ``cpus_per_task`` workers, default 1, forked in the task,
each job's config the one ``ailc run -m`` composed and checked, handed to the task with it), so
that the task's start is paid once per chunk. ``jobs_per_task: 0`` (the default): as many tasks
as run at once (``submitit_local``: one per CPU of the driver, over ``cpus_per_task``;
``submitit_slurm``: ``array_parallelism``), the jobs shared out evenly; ``jobs_per_task: 1`` is
the plugin's one job per task. SLURM's SIGTERM (preemption, time-out) stops a task's jobs as
Ctrl-C does: their folders record ``interrupted``, and ``resume=true`` runs them again.

``ailc run`` chooses these for ``hydra/launcher=submitit_local`` and ``submitit_slurm``
(:data:`ailc_cli.config.jobs.LAUNCHERS`), as options ``ailc_submitit_local`` and
``ailc_submitit_slurm`` (:mod:`hydra_plugins.ailc_launcher._submitit_conf`: the plugin's keys and
types, ``jobs_per_task``, ailc's launcher class). They are options of their own, not the
plugin's stored again under its names: Hydra's scan of its plugins runs the plugin's config
module again, after or before this one depending on where each is installed, and a YAML of the
plugin's name would be matched to the plugin's schema, which has no ``jobs_per_task``.
"""

import math
import os
from pathlib import Path
from typing import Any, Dict, List, Sequence, Tuple

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, setup_globals
from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf
from hydra_plugins.hydra_submitit_launcher.submitit_launcher import BaseSubmititLauncher
from omegaconf import DictConfig, OmegaConf

from ailc_cli.config.jobs import Recipe, hand_over, handed_over
from ailc_cli.interrupt import catch_signals
from hydra_plugins.ailc_launcher._submitit_conf import store
from hydra_plugins.ailc_launcher.ailc_launcher import AilcLauncher, failed_return, log

store()

Handed = Dict[Tuple[str, ...], Tuple[Recipe, DictConfig]]


class _ChunkLauncher(BaseSubmititLauncher):
    """The plugin's launcher, whose array tasks each run a chunk of consecutive jobs."""

    def __init__(self, jobs_per_task: int = 0, **params: Any) -> None:
        super().__init__(**params)
        self.jobs_per_task = jobs_per_task

    def _at_once(self) -> int:
        """How many tasks run at once: the number ``jobs_per_task: 0`` shares the jobs out to."""
        raise NotImplementedError

    def launch(
        self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
    ) -> Sequence[JobReturn]:
        size = self.jobs_per_task or math.ceil(len(job_overrides) / max(self._at_once(), 1))
        chunks = [[list(o) for o in job_overrides[i : i + size]]
                  for i in range(0, len(job_overrides), size)]  # fmt: skip
        executor = self._executor()
        log.info(f"Submitit '{self._EXECUTOR}': {len(job_overrides)} jobs in {len(chunks)} "
                 f"tasks of up to {size}, in {self.config.hydra.sweep.dir}")  # fmt: skip
        state = Singleton.get_state()
        args = [(chunk, initial_job_idx + n * size, _handed(chunk), state)
                for n, chunk in enumerate(chunks)]  # fmt: skip
        tasks = executor.map_array(self, *zip(*args, strict=True))
        pairs = zip(tasks, chunks, strict=True)
        return [ret for task, chunk in pairs for ret in _returns(task, chunk)]

    def _executor(self):
        """The plugin's executor, with its parameters, and the sweep folder, as the plugin's
        ``launch`` makes them (hydra-submitit-launcher 1.2.0)."""
        import submitit

        init_keys = {"max_num_timeout"}
        executor = submitit.AutoExecutor(
            cluster=self._EXECUTOR, folder=self.params["submitit_folder"],
            **{f"{self._EXECUTOR}_{k}": v for k, v in self.params.items() if k in init_keys},
        )  # fmt: skip
        base = set(OmegaConf.structured(BaseQueueConf).keys())
        executor.update_parameters(**{
            k if k in base else f"{self._EXECUTOR}_{k}": v for k, v in self.params.items()
            if k not in init_keys | {"submitit_folder"}
        })  # fmt: skip
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        if "mode" in self.config.hydra.sweep:
            os.chmod(sweep_dir, mode=int(str(self.config.hydra.sweep.mode), 8))
        return executor

    def __call__(self, jobs: List[List[str]], first: int, handed: Handed,
                 singleton_state: Dict[type, Singleton]) -> List[JobReturn]:  # fmt: skip
        """An array task: its jobs (numbers ``first``, ``first + 1``, ...), each made from the
        recipe handed over, in ailc's launcher with ``cpus_per_task`` workers."""
        Singleton.set_state(singleton_state)
        setup_globals()
        catch_signals()  # SIGTERM stops the jobs as Ctrl-C does (submitit's handler ignores it)
        hand_over(handed)
        inner = AilcLauncher(n_jobs=self.params.get("cpus_per_task") or 1)
        inner.setup(hydra_context=self.hydra_context, task_function=self.task_function,
                    config=self.config)  # fmt: skip
        return list(inner.launch(jobs, first))


def _handed(chunk: List[List[str]]) -> Handed:
    """How the configs ``ailc run -m`` checked for the jobs of ``chunk`` are made (their
    recipes: the pickle a group choice's jobs start from, once per task, and each job's own
    overrides)."""
    return {tuple(o): h for o in chunk if (h := handed_over(o)) is not None}


def _returns(task, chunk: List[List[str]]) -> List[JobReturn]:
    """The JobReturns of an array task; where the task ended without them (killed, out of
    memory, its time up), each of its jobs failed with the task's error."""
    from submitit.core.utils import FailedJobError, UncompletedJobError

    try:
        return task.results()[0]
    except (FailedJobError, UncompletedJobError) as exc:
        return [failed_return(overrides, exc) for overrides in chunk]


class AilcLocalLauncher(_ChunkLauncher):
    _EXECUTOR = "local"

    def _at_once(self) -> int:
        return len(os.sched_getaffinity(0)) // (self.params.get("cpus_per_task") or 1)


class AilcSlurmLauncher(_ChunkLauncher):
    _EXECUTOR = "slurm"

    def _at_once(self) -> int:
        return self.params["array_parallelism"]
