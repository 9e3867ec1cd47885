"""The schema of ``hydra/sweeper=ailc`` (:mod:`hydra_plugins.ailc_sweeper.ailc_sweeper`), in a
module whose name starts with ``_``, which Hydra's scan of its plugins does not execute again: a
config that holds it pickles (a job's return, from a worker of a submitit task, which scans the
plugins after its config arrived) only while the class is the module's own."""

from dataclasses import dataclass, field
from typing import Dict, List, Optional


@dataclass
class AilcSweeperConf:
    _target_: str = "hydra_plugins.ailc_sweeper.ailc_sweeper.AilcSweeper"
    max_batch_size: Optional[int] = None
    params: Optional[Dict[str, str]] = None
    skip: List[int] = field(default_factory=list)  # job numbers not to launch
