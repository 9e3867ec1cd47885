"""Resuming a sweep: ``ailc run -m ... resume=true`` with the same ``hydra.sweep.dir``.

Only the jobs that are not complete are simulated. The sweep folder's job folders are matched
to this sweep's jobs by their overrides (``.hydra/overrides.yaml``), not by their numbers. A
job is complete when its ``run.json`` says ``complete`` or ``diverged`` (a deterministic end:
rerunning gives the same), its files are what that run wrote (:mod:`ailc_cli.manifest`) and its
``config.yaml`` is the resolved config the job would run now. Complete job folders are kept
untouched, only renamed to their job's number if the sweep lists its jobs in another order;
every other job folder (a ``.part`` trace, failed, interrupted, changed files, another config,
no record) is deleted and its job runs again. The sweep's summary goes before any job folder
changes, and is written anew when the jobs end: a resume that is killed leaves none. A job
folder locked by a live process is refused; one whose owner is gone is taken over. A job folder
that is no job of this sweep is refused: the resumed sweep must be the same sweep.
"""

from __future__ import annotations

import contextlib
import json
import shutil
from pathlib import Path

import yaml

from ailc_cli.folder import LOCK, FolderError, lock_alive
from ailc_cli.manifest import damage

# the sweep's summary tables, written when its jobs end (ailc_cli.app.sweep_summary)
SUMMARY = ("sweep_summary.csv", "sweep_summary.md")


def _overrides(folder: Path) -> tuple[str, ...] | None:
    try:
        return tuple(yaml.safe_load((folder / ".hydra" / "overrides.yaml").read_text()))
    except (OSError, yaml.YAMLError, TypeError):
        return None


def _complete(folder: Path, config: str) -> bool:
    try:
        record = json.loads((folder / "run.json").read_text())
        return (record["status"] in ("complete", "diverged") and not damage(folder, record)
                and (folder / "config.yaml").read_text() == config)  # fmt: skip
    except (OSError, ValueError, KeyError, TypeError):
        return False


def plan(sweep: Path, jobs: list[list[str]], configs: list[str]) -> list[int]:
    """Prepare ``sweep`` for its rerun; return the numbers of the complete jobs (to skip).
    ``configs[n]`` is the resolved config job ``n`` writes into its ``config.yaml``."""
    number = {tuple(job): n for n, job in enumerate(jobs)}
    found: dict[int, Path] = {}
    stale: list[Path] = []
    for folder in sorted(p for p in sweep.iterdir() if p.is_dir() and p.name.isdigit()):
        if lock_alive(folder / LOCK):
            raise FolderError(f"resume: job folder {folder} is in use by a running process")
        key = _overrides(folder)
        if key is None:  # killed before Hydra wrote its overrides: nothing to keep
            stale.append(folder)
        elif key not in number:
            raise FolderError(f"resume: {folder} holds a job that is not in this sweep "
                              f"({' '.join(key)}); resume the same sweep")  # fmt: skip
        elif number[key] in found:
            stale.append(folder)
        else:
            found[number[key]] = folder
    for stem in SUMMARY:  # the folders change from here on: a summary would describe others
        with contextlib.suppress(FileNotFoundError):
            (sweep / stem).unlink()
    keep = {n: f for n, f in found.items() if _complete(f, configs[n])}
    stale += [f for n, f in found.items() if n not in keep]
    for folder in stale:
        shutil.rmtree(folder)
    moving = {n: f for n, f in keep.items() if f.name != str(n)}
    parked = {n: f.rename(sweep / f".resume-{n}") for n, f in moving.items()}
    for n, folder in parked.items():
        folder.rename(sweep / str(n))
    return sorted(keep)
