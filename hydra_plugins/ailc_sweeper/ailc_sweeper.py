"""``hydra/sweeper=ailc``: Hydra's basic sweeper (the same jobs, in the same order, with the
same numbers), with two differences:

- the jobs whose numbers are in ``skip`` are not launched (a resumed sweep's complete jobs:
  ``ailc run -m ... resume=true``); the others are launched in runs of consecutive numbers, so
  each job keeps its number, and so its folder, under any launcher;
- the jobs are not composed once more before they are launched (the basic sweeper's
  ``validate_batch_is_legal``): ``ailc run`` has checked every job before Hydra starts. A
  failed job does not stop the other runs; the first failure is raised after all ran.
"""

import itertools
from pathlib import Path
from typing import Any, Dict, List, Optional

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import JobStatus
from omegaconf import OmegaConf

from hydra_plugins.ailc_launcher.ailc_launcher import AilcLauncher
from hydra_plugins.ailc_sweeper._conf import AilcSweeperConf

ConfigStore.instance().store(group="hydra/sweeper", name="ailc", node=AilcSweeperConf)


def _runs(numbers: List[int]) -> List[List[int]]:
    """Consecutive runs of sorted job numbers: [0, 1, 3, 4, 7] -> [[0, 1], [3, 4], [7]]."""
    return [
        [n for _, n in group]
        for _, group in itertools.groupby(enumerate(numbers), lambda p: p[1] - p[0])
    ]


class AilcSweeper(BasicSweeper):
    def __init__(self, max_batch_size: Optional[int], params: Optional[Dict[str, str]] = None,
                 skip: Optional[List[int]] = None) -> None:  # fmt: skip
        super().__init__(max_batch_size, params)
        self.skip = set(skip or ())

    def sweep(self, arguments: List[str]) -> Any:
        assert self.config is not None and self.launcher is not None
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        overrides = parser.parse_overrides([*self._parse_config(), *arguments])
        self.overrides = self.split_arguments(overrides, self.max_batch_size)
        sweep_dir = Path(self.config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(self.config, sweep_dir / "multirun.yaml")
        if isinstance(self.launcher, AilcLauncher):  # its progress bar counts the whole sweep
            total = sum(len(batch) for batch in self.overrides)
            self.launcher.expect(total - len([n for n in self.skip if n < total]))
        returns, first = [], 0
        while not self.is_done():
            batch = self.get_job_batch()
            todo = [n for n in range(first, first + len(batch)) if n not in self.skip]
            for run in _runs(todo):
                jobs = [batch[n - first] for n in run]
                returns.append(self.launcher.launch(jobs, initial_job_idx=run[0]))
            first += len(batch)
        failed = [r for results in returns for r in results if r.status == JobStatus.FAILED]
        if failed:
            _ = failed[0].return_value  # raises the job's error, as the basic sweeper does
        return returns
