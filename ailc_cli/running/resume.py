"""Resuming a sweep: ``ailc run -m ... resume=true`` with the same ``hydra.sweep.dir``.

Only the jobs that are not complete are simulated. The sweep folder's job folders are matched
to this sweep's jobs by their overrides (``.hydra/overrides.yaml``), not by their numbers. A
job is complete when its ``run.json`` says ``complete`` or ``diverged`` (a deterministic end:
rerunning gives the same), its files are what that run wrote (:mod:`ailc_cli.records.manifest`) and
its ``config.yaml`` is the resolved config the job would run now. Complete job folders are kept
untouched, only renamed to their job's number (and ``.hydra/hydra.yaml`` told it) if the sweep
lists its jobs in another order; every other job folder (a ``.part`` trace, failed,
interrupted, changed files, another config, no record) is deleted and its job runs again.
The sweep's summary goes before any job folder changes, and is written anew when the jobs
end: a resume that is killed leaves none. A job folder locked by a live process is refused;
one whose owner is gone is taken over. A job folder that is no job of this sweep is refused:
the resumed sweep must be the same sweep. A job folder that a killed resume left parked
(``.resume-N``) is matched like any other.
"""

from __future__ import annotations

import contextlib
import json
import shutil
from pathlib import Path

import yaml

from ailc_cli.records.manifest import damage
from ailc_cli.records.tables import write_atomic
from ailc_cli.records.yaml_text import to_yaml
from ailc_cli.running.folder import LOCK, FolderError, lock_alive

# the sweep's summary tables, written when its jobs end (ailc_cli.running.app.sweep_summary)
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


# what a job folder holds when its job was killed before Hydra wrote its overrides: its lock,
# Hydra's partial .hydra/ and its log (``<job name>.log``)
LEFTOVERS = (LOCK, ".hydra")


def _is_sweep(sweep: Path) -> None:
    """Refuse to resume into what is not a sweep folder: a single run's folder, or a folder
    with files but no ``multirun.yaml``."""
    if (sweep / "run.json").exists() or (sweep / "traces.h5").exists():
        raise FolderError(f"resume: {sweep} holds a single run (run.json), not a sweep; "
                          "choose the sweep's own hydra.sweep.dir")  # fmt: skip
    held = [p.name for p in sweep.iterdir() if p.name != LOCK]
    if held and not (sweep / "multirun.yaml").exists():
        raise FolderError(f"resume: {sweep} is not a sweep folder (no multirun.yaml; it holds "
                          f"{', '.join(sorted(held)[:3])}); choose the sweep's folder")  # fmt: skip


def _number(folder: Path) -> int | None:
    """The job number of a job folder (``N``), or of one a killed resume left parked
    (``.resume-N``, on its way to number N); None for any other name."""
    name = folder.name.removeprefix(".resume-")
    return int(name) if name.isdigit() else None


def _killed_early(folder: Path) -> bool:
    """Whether a job folder without overrides is one Hydra made and a kill cut short (only
    :data:`LEFTOVERS` and a log in it), not a folder of the user's that is named by a number."""
    return all(p.name in LEFTOVERS or (p.suffix == ".log" and p.is_file())
               for p in folder.iterdir())  # fmt: skip


def plan(sweep: Path, jobs: list[list[str]], configs: list[str]) -> list[int]:
    """Prepare ``sweep`` for its rerun; return the numbers of the complete jobs (to skip).
    ``configs[n]`` is the resolved config job ``n`` writes into its ``config.yaml``. A job
    given twice (``q=1,1``) is two jobs, as in Hydra: each of its folders is matched to one."""
    _is_sweep(sweep)
    numbers: dict[tuple[str, ...], list[int]] = {}
    for n, job in enumerate(jobs):
        numbers.setdefault(tuple(job), []).append(n)
    found: dict[int, Path] = {}
    stale: list[Path] = []
    numbered = [p for p in sweep.iterdir()
                if _number(p) is not None and (p.is_dir() or p.is_symlink())]  # fmt: skip
    for folder in sorted(numbered, key=lambda p: (_number(p), p.name.startswith("."))):
        if folder.is_symlink():
            raise FolderError(f"resume: {folder} is a symbolic link, not a job folder a "
                              "sweep wrote; move it, or start the sweep again with "
                              "replace=true")  # fmt: skip
        if lock_alive(folder / LOCK):
            raise FolderError(f"resume: job folder {folder} is in use by a running process")
        key = _overrides(folder)
        if key is None and _killed_early(folder):  # killed before Hydra wrote its overrides
            stale.append(folder)
        elif key is None:
            raise FolderError(f"resume: {folder} is not a job folder of a sweep (no "
                              ".hydra/overrides.yaml); move it, or start the sweep again "
                              "with replace=true")  # fmt: skip
        elif key not in numbers:
            raise FolderError(f"resume: {folder} holds a job that is not in this sweep "
                              f"({' '.join(key)}); resume the same sweep")  # fmt: skip
        else:
            free = [n for n in numbers[key] if n not in found]
            if not free:  # the same job twice more than the sweep lists it
                stale.append(folder)
            else:  # its own number if that is one of the job's, else the first free one
                n = _number(folder) if _number(folder) in free else free[0]
                found[n] = folder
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
        _renumber(folder.rename(sweep / str(n)), n)
    return sorted(keep)


def _renumber(folder: Path, n: int) -> None:
    """A kept job folder moved to number ``n``: its ``.hydra/hydra.yaml`` says so too (its job
    ``num``, and its ``id`` where the launcher made that the number)."""
    from omegaconf import OmegaConf

    path = folder / ".hydra" / "hydra.yaml"
    if not path.is_file():
        return
    node = OmegaConf.load(path)
    job = node.hydra.job
    if str(job.get("id")) == str(job.get("num")):
        job.id = str(n)
    job.num = n
    write_atomic(path, to_yaml(node))
