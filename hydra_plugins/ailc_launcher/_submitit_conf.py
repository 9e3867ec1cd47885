"""The schemas of ailc's submitit launchers (:mod:`hydra_plugins.ailc_launcher.ailc_submitit`):
the plugin's, with ``jobs_per_task`` and ailc's launcher class. In a module of its own whose name
starts with ``_``, which Hydra's scan of its plugins does not execute again: a config made of these
classes pickles (to a worker, a submitit task) only while they are the module's own."""

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore
from hydra_plugins.hydra_submitit_launcher.config import LocalQueueConf, SlurmQueueConf


@dataclass
class AilcLocalConf(LocalQueueConf):
    _target_: str = "hydra_plugins.ailc_launcher.ailc_submitit.AilcLocalLauncher"
    jobs_per_task: int = 0  # 0: one task per CPU of the driver (over cpus_per_task)


@dataclass
class AilcSlurmConf(SlurmQueueConf):
    _target_: str = "hydra_plugins.ailc_launcher.ailc_submitit.AilcSlurmLauncher"
    jobs_per_task: int = 0  # 0: array_parallelism tasks


def store() -> None:
    """Store the schemas as options ``ailc_submitit_local`` and ``ailc_submitit_slurm`` of
    ``hydra/launcher``, which ``ailc run`` chooses for ``hydra/launcher=submitit_local`` and
    ``submitit_slurm`` (:data:`ailc_cli.config.jobs.LAUNCHERS`)."""
    ConfigStore.instance().store(group="hydra/launcher", name="ailc_submitit_local",
                                 node=AilcLocalConf, provider="ailc")  # fmt: skip
    ConfigStore.instance().store(group="hydra/launcher", name="ailc_submitit_slurm",
                                 node=AilcSlurmConf, provider="ailc")  # fmt: skip
