"""Owning a run or sweep folder: one run per folder, and never a stale result beside a new one.

A process owns a folder while it holds an ``flock`` on the folder's ``.ailc.lock``, whose text
names it (host, pid); the kernel ends the flock when the process dies. :func:`claim` is called
before Hydra writes anything into the folder (Hydra writes ``.hydra/`` and the job log before
the task function runs):

- a path that is a file, an empty path, or a place where no folder can be made or written
  (EACCES, EROFS, ENOSPC, ...) is refused;
- a folder locked by a live process, or inside one, is refused; a lock file whose process no
  longer runs on this host is taken over (of two processes taking it, one wins); a lock file
  written on another host is respected;
- a folder that holds anything else (a finished or an interrupted run) is refused, unless the
  run says ``replace=true``: then everything in it is deleted first (unless a live run holds a
  folder inside it), so the folder is replaced as a whole and never mixes two runs. Only what
  runs write (:func:`foreign`: a run's and a sweep's files and folders, by name) is ever
  deleted: a folder that holds anything else (a ``thesis.tex``) is refused, even with
  ``replace=true``.

A refusal raises :class:`FolderError` with one line; the CLI exits 2 on it.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import socket
import time
from pathlib import Path

LOCK = ".ailc.lock"


class FolderError(RuntimeError):
    """The folder cannot be owned by this run; the message is one line."""


def _me() -> dict:
    return {"host": socket.gethostname(), "pid": os.getpid()}


def _read_owner(lock: Path) -> dict | None:
    """What the lock file says of its owner; None if there is no lock file."""
    try:
        owner = json.loads(lock.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}  # being written, or garbage
    return owner if isinstance(owner, dict) else {}


def _foreign(owner: dict | None) -> bool:
    """A lock written on another host: whether its process runs cannot be told from here."""
    return bool(owner) and owner.get("host") != socket.gethostname()


def lock_alive(lock: Path) -> bool:
    """Whether the lock file ``lock`` is held: by a live process here (its ``flock``), or by a
    process on another host."""
    owner = _read_owner(lock)
    if owner is None:
        return False
    if _foreign(owner) or owner == _me():
        return True
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # also lets go of the flock taken just now
    return False


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


class Lock:
    """A lock on ``folder`` that this process holds (an ``flock`` on ``.ailc.lock``, ended by
    the kernel when the process dies); :meth:`release` removes it if this Lock took it (a lock
    the process already held stays with its first taker)."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.path = folder / LOCK
        self.fd: int | None = None

    def release(self) -> None:
        if self.fd is not None:
            with contextlib.suppress(OSError):
                self.path.unlink()
            os.close(self.fd)
            self.fd = None


def _in_use(key: str, folder: Path) -> FolderError:
    return FolderError(f"{key}: {folder} is in use by {_owner_text(folder / LOCK)}")


def take(folder: Path, key: str) -> Lock:
    """Lock ``folder`` for this process; raise FolderError if a live process holds it.

    The lock is an ``flock`` on ``.ailc.lock``, whose text names the owner (host, pid): a lock
    file left by a process that died is simply locked again (taken over); one that names
    another host is respected, since its process cannot be checked from here."""
    lock = Lock(folder)
    for _ in range(5):
        owner = _read_owner(lock.path)
        if owner == _me():
            return lock
        if _foreign(owner):
            raise _in_use(key, folder)
        try:
            fd = os.open(lock.path, os.O_CREAT | os.O_RDWR, 0o644)
        except OSError as exc:
            raise FolderError(f"{key}: cannot write into {folder} ({_why(exc)})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            time.sleep(0.05)  # let its owner finish writing its name
            raise _in_use(key, folder) from None
        try:
            if os.fstat(fd).st_ino != os.stat(lock.path).st_ino:
                raise FileNotFoundError  # its owner removed it meanwhile: lock the new one
            os.ftruncate(fd, 0)
            os.write(fd, json.dumps(_me()).encode())
        except FileNotFoundError:
            os.close(fd)
            continue
        except OSError as exc:
            os.close(fd)
            raise FolderError(f"{key}: cannot write into {folder} ({_why(exc)})") from None
        lock.fd = fd
        return lock
    raise FolderError(f"{key}: {folder} is being locked and released by other processes")


def contents(folder: Path) -> list[Path]:
    """What the folder holds besides lock files."""
    return sorted(p for p in folder.iterdir() if not p.name.startswith(LOCK))


# what ``ailc run`` writes into a run or sweep folder, and what ``ailc plot``/``table`` add
RUN_NAMES = {"run.json", "traces.h5", "traces.h5.part", "summary.csv", "summary.md",
             "config.yaml", ".hydra", "figures", "tables", "multirun.yaml", "sweep_summary.csv",
             "sweep_summary.md"}  # fmt: skip


def foreign(folder: Path) -> list[str]:
    """What ``folder`` holds that no run wrote, as paths relative to it: everything but
    :data:`RUN_NAMES`, Hydra's job log (``*.log``), a resume's parked ``.resume-N``, numbered
    job folders and the folders of runs made inside it, which are looked into in turn."""
    found = []
    for path in contents(folder):
        name = path.name
        if path.is_symlink():
            found.append(name)
        elif path.is_dir() and (name.isdigit() or name.startswith(".resume-") or _is_run(path)):
            found += [f"{name}/{inner}" for inner in foreign(path)]
        elif not (name in RUN_NAMES or (name.endswith(".log") and path.is_file())):
            found.append(name)
    return found


def _is_run(folder: Path) -> bool:
    """Whether a folder inside another is a run's or sweep's folder (a run into a subfolder)."""
    return any((folder / name).exists() for name in (LOCK, "run.json", ".hydra", "multirun.yaml"))


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


# the files that make a folder the output of some writer: a run, a sweep, a book, a tuning
# study, a comparison (each tuple: all of its files)
BOOK_MARKS = (("book.md",), ("claims.md", "timing.md"))
STUDY_MARKS = (("study.db", "trials.csv"),)
COMPARE_MARKS = (("compare.csv", "compare.md"),)
OUTPUT_MARKS = (("run.json",), ("traces.h5",), ("multirun.yaml",), *BOOK_MARKS, *STUDY_MARKS,
                *COMPARE_MARKS)  # fmt: skip


def _mark(folder: Path, marks: tuple[tuple[str, ...], ...]) -> tuple[str, ...] | None:
    """The first of ``marks`` whose files are all in ``folder``, or None."""
    return next((m for m in marks if all((folder / f).exists() for f in m)), None)


def inside_another(folder: Path, key: str) -> None:
    """Refuse ``folder`` inside a folder that a live process holds, or that is another
    writer's output (:data:`OUTPUT_MARKS`): every writer owns its folder, and no output goes
    inside another's. Checked along the absolute path and along the real one (a symbolic link
    that resolves inside such a folder)."""
    seen: set[Path] = set()
    for start in (Path(os.path.abspath(folder)), Path(folder).resolve()):
        for parent in start.parents:
            if parent in seen:
                continue
            seen.add(parent)
            if lock_alive(parent / LOCK):
                raise FolderError(f"{key}: {folder} is inside {parent}, which a running "
                                  f"process holds ({_owner_text(parent / LOCK)})")  # fmt: skip
            mark = _mark(parent, OUTPUT_MARKS)
            if mark:
                raise FolderError(f"{key}: {folder} is inside {parent}, the output of another "
                                  f"run ({mark[0]}); choose a folder outside it")  # fmt: skip


NAME_MAX = 255  # bytes of one path component (Linux, macOS)


def check_path(folder: Path | str, key: str) -> None:
    """Refuse a path the file system cannot hold (a component over :data:`NAME_MAX` bytes,
    ENAMETOOLONG) in one line, before anything asks the file system about it."""
    for part in Path(folder).parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise FolderError(f"{key}: a folder name of {len(os.fsencode(part))} bytes "
                              f"({part[:24]}...): more than the {NAME_MAX} a file system "
                              "takes")  # fmt: skip


def own_output(out: Path, mine: tuple[tuple[str, ...], ...], key: str = "out") -> Lock:
    """Own the output folder of a book, a tuning study or a comparison for the whole command,
    before anything is simulated: not a file, not another kind of writer's output (``mine``:
    the marks of its own kind, among :data:`OUTPUT_MARKS`: a book reruns into a book's folder),
    not inside another writer's folder (:func:`inside_another`), made and locked (a second
    writer into it is refused)."""
    check_path(out, key)
    if out.exists() and not out.is_dir():
        raise FolderError(f"{key}: {out} is a file, not a folder")
    other = _mark(out, tuple(m for m in OUTPUT_MARKS if m not in mine))
    if other:
        raise FolderError(f"{key}: {out} is the output of another run ({other[0]}); choose a "
                          "folder of its own")  # fmt: skip
    inside_another(out, key)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FolderError(f"{key}: cannot make the folder {out} ({_why(exc)})") from None
    return take(out, key)


def claim(folder_text: str, key: str, replace: bool, keep: bool = False) -> Lock:
    """Own the folder ``folder_text`` (the value of config key ``key``) for one run; ``keep``:
    what it holds is the sweep being resumed (``resume=true``), kept as it is."""
    if not folder_text.strip():
        raise FolderError(f"{key}: expected a folder, got an empty path")
    folder = Path(folder_text)
    check_path(folder, key)
    if folder.exists() and not folder.is_dir():
        raise FolderError(f"{key}: {folder} is a file, not a folder")
    inside_another(folder, key)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FolderError(f"{key}: cannot make the folder {folder} ({_why(exc)})") from None
    lock = take(folder, key)
    if keep:
        return lock
    try:
        held = contents(folder)
        others = foreign(folder) if held else []
        if others:  # never deleted, with or without replace=true
            shown = ", ".join(others[:3]) + (f" and {len(others) - 3} more" if len(others) > 3
                                             else "")  # fmt: skip
            raise FolderError(f"{key}: {folder} holds files no run wrote ({shown}); "
                              "choose another folder (replace=true replaces a run's own files "
                              "only)")  # fmt: skip
        busy = next((p for p in folder.rglob(LOCK) if p.parent != folder and lock_alive(p)), None)
        if busy is not None:
            raise FolderError(f"{key}: {folder} holds {busy.parent}, which a running process "
                              f"holds ({_owner_text(busy)}); it cannot be replaced")  # fmt: skip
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
    lock = take(folder, key)
    try:
        for name in RESULTS:
            with contextlib.suppress(FileNotFoundError):
                (folder / name).unlink()
    except OSError as exc:
        lock.release()
        raise FolderError(f"{key}: cannot clear {folder} ({_why(exc)})") from None
    return lock


def _owner_text(lock: Path) -> str:
    owner = _read_owner(lock) or {}
    return f"process {owner.get('pid', '?')} on {owner.get('host', 'this host')}"


def _describe(folder: Path) -> str:
    run = folder / "run.json"
    if run.exists():
        try:
            return f"a run that is {json.loads(run.read_text())['status']} (run.json)"
        except (OSError, ValueError, KeyError, TypeError):
            return "a run (an unreadable run.json)"
    if (folder / "sweep_summary.csv").exists() or (folder / "multirun.yaml").exists():
        return "a sweep"
    return f"files of another run ({', '.join(p.name for p in contents(folder)[:3])})"
