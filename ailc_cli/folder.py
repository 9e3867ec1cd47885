"""Owning a run or sweep folder: one run per folder, and never a stale result beside a new one.

A process owns a folder while its lock file ``.ailc.lock`` names it (host, pid and the pid's
start time, so that a reused pid is not mistaken for the owner). :func:`claim` is called
before Hydra writes anything into the folder (Hydra writes ``.hydra/`` and the job log before
the task function runs):

- a path that is a file, an empty path, or a place where no folder can be made or written
  (EACCES, EROFS, ENOSPC, ...) is refused;
- a folder locked by a live process is refused; a lock whose owner no longer runs on this host
  is taken over (atomically: of two processes taking over the same stale lock, one wins);
- a folder that holds anything else (a finished or an interrupted run) is refused, unless the
  run says ``replace=true``: then everything in it is deleted first, so the folder is replaced
  as a whole and never mixes two runs.

A refusal raises :class:`FolderError` with one line; the CLI exits 2 on it.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
from pathlib import Path

LOCK = ".ailc.lock"


class FolderError(RuntimeError):
    """The folder cannot be owned by this run; the message is one line."""


def _start_time(pid: int) -> str | None:
    """The start time of process ``pid`` (field 22 of /proc/PID/stat), None if it is gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def _me() -> dict:
    return {"host": socket.gethostname(), "pid": os.getpid(), "start": _start_time(os.getpid())}


def _alive(owner: dict) -> bool:
    """Whether the lock's owner still runs (a process on another host is assumed to)."""
    if owner.get("host") != socket.gethostname():
        return True
    pid, start = owner.get("pid"), owner.get("start")
    return isinstance(pid, int) and start is not None and _start_time(pid) == start


def lock_alive(lock: Path) -> bool:
    """Whether the lock file ``lock`` exists and its owner still runs."""
    owner = _read_owner(lock)
    return bool(owner) and _alive(owner)


def _read_owner(lock: Path) -> dict | None:
    try:
        return json.loads(lock.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}  # half-written or garbage: its writer died while writing it


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


class Lock:
    """A lock on ``folder`` that this process holds; :meth:`release` removes it if this
    Lock took it (a lock the process already held stays with its first taker)."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.path = folder / LOCK
        self.taken = False

    def release(self) -> None:
        if self.taken and _read_owner(self.path) == _me():
            with contextlib.suppress(OSError):
                self.path.unlink()


def _take(folder: Path, key: str) -> Lock:
    """Create the lock file, taking over a stale one; raise FolderError if a live owner has it."""
    lock = Lock(folder)
    for _ in range(3):
        try:
            fd = os.open(lock.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            owner = _read_owner(lock.path)
            if owner == _me():
                return lock
            if owner and _alive(owner):
                raise FolderError(f"{key}: {folder} is in use by process {owner.get('pid')} on "
                                  f"{owner.get('host')}") from None  # fmt: skip
            stale = lock.path.with_name(f"{LOCK}.stale.{os.getpid()}")
            with contextlib.suppress(FileNotFoundError):  # another process took it over first
                os.rename(lock.path, stale)
                stale.unlink()
            continue
        except OSError as exc:
            raise FolderError(f"{key}: cannot write into {folder} ({_why(exc)})") from None
        try:
            with os.fdopen(fd, "w") as f:
                f.write(json.dumps(_me()))
        except OSError as exc:
            with contextlib.suppress(OSError):
                lock.path.unlink()
            raise FolderError(f"{key}: cannot write into {folder} ({_why(exc)})") from None
        lock.taken = True
        return lock
    raise FolderError(f"{key}: {folder} is being taken over by another process")


def contents(folder: Path) -> list[Path]:
    """What the folder holds besides lock files."""
    return sorted(p for p in folder.iterdir() if not p.name.startswith(LOCK))


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


def claim(folder_text: str, key: str, replace: bool, keep: bool = False) -> Lock:
    """Own the folder ``folder_text`` (the value of config key ``key``) for one run; ``keep``:
    what it holds is the sweep being resumed (``resume=true``), kept as it is."""
    if not folder_text.strip():
        raise FolderError(f"{key}: expected a folder, got an empty path")
    folder = Path(folder_text)
    if folder.exists() and not folder.is_dir():
        raise FolderError(f"{key}: {folder} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FolderError(f"{key}: cannot make the folder {folder} ({_why(exc)})") from None
    lock = _take(folder, key)
    if keep:
        return lock
    try:
        held = contents(folder)
        if held and not replace:
            raise FolderError(f"{key}: {folder} holds {_describe(folder)}; "
                              "choose another folder or rerun with replace=true")  # fmt: skip
        # the marks of a finished run go first, so an interrupted deletion never leaves a
        # folder that looks finished
        for name in ("run.json", "sweep_summary.csv", "traces.h5", "summary.csv"):
            if (folder / name).exists():
                _remove(folder / name)
        for path in contents(folder):
            _remove(path)
    except FolderError:
        lock.release()
        raise
    except OSError as exc:
        lock.release()
        raise FolderError(f"{key}: cannot clear {folder} for replace=true ({_why(exc)})") from None
    return lock


# what a run writes into its folder, the mark of a finished run first
RESULTS = ("run.json", "traces.h5", "traces.h5.part", "summary.csv", "summary.md", "config.yaml")


def own_job(folder: Path) -> Lock:
    """Own a job's folder (made by Hydra, holding its ``.hydra/`` and log, or already claimed by
    this process): lock it, and delete what an earlier attempt of the same job left there (a
    requeued cluster job, or a book rerun), so the folder never mixes two attempts."""
    key = "hydra.runtime.output_dir"
    lock = _take(folder, key)
    try:
        for name in RESULTS:
            with contextlib.suppress(FileNotFoundError):
                (folder / name).unlink()
    except OSError as exc:
        lock.release()
        raise FolderError(f"{key}: cannot clear {folder} ({_why(exc)})") from None
    return lock


def _describe(folder: Path) -> str:
    run = folder / "run.json"
    if run.exists():
        try:
            return f"a run that is {json.loads(run.read_text())['status']} (run.json)"
        except (OSError, ValueError, KeyError, TypeError):
            return "a run (an unreadable run.json)"
    if (folder / "sweep_summary.csv").exists():
        return "a sweep"
    return f"files of another run ({', '.join(p.name for p in contents(folder)[:3])})"
