"""The HDF5 trace file of a run, written so that it never looks complete when it is not.

The file is written as ``traces.h5.part`` with ``status = "running"`` and flushed after every
iteration. When the run ends (complete or diverged) the file is renamed to ``traces.h5`` and
only then is its final status set, so a ``.part`` file never says ``complete``: a ``kill -9``
leaves a ``.part`` that says ``running``, an interrupted or failed run one that says
``interrupted`` or ``failed``, and a kill between the rename and the status a ``traces.h5``
that still says ``running``. Before each iteration is written, the free space of the disk is
checked against its size: a disk that fills stops the run with :class:`DiskFull` before HDF5
hits ENOSPC (which can leave HDF5's own state broken).

Layout: root attributes ``status``, ``diverged_k``, ``diverged_t``, ``config`` (resolved YAML),
``overrides``, ``seed``, ``versions`` (JSON), ``git_commit``, ``created``; group
``iterations/kNNN`` per iteration with dataset ``t``, one dataset per state and signal, and the
iteration's metrics as attributes; dataset ``metrics`` (one row per iteration) at the end.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import json
import os
import re
import shutil
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from ailc_cli import PACKAGE_DIR, __version__
from ailc_cli.tables import BadFile

if TYPE_CHECKING:  # annotations only: reading a trace file needs no compiled engine
    from ailc_cli.engine import ClosedLoop, Iteration

_PACKAGES = ["numpy", "scipy", "numba", "llvmlite", "hydra-core", "omegaconf", "h5py", "rich"]


@functools.cache
def versions() -> dict[str, str]:
    """Python and the versions of the packages a result depends on (once per process)."""
    import platform

    found = {"python": platform.python_version(), "ailc": __version__}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "absent"
    return found


@functools.cache
def git_commit() -> str:
    """The git commit, ``-dirty`` if the work tree has changes; ``unknown`` outside git (once
    per process: a sweep's driver asks before it forks its workers)."""
    try:
        run = lambda *a: subprocess.run(  # noqa: E731
            ["git", *a], cwd=PACKAGE_DIR, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        commit = run("rev-parse", "HEAD")
        dirty = run("status", "--porcelain", "--untracked-files=no")
        return commit + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


class DiskFull(OSError):
    """The disk has no room for the next iteration's traces."""


# room kept free beyond the datasets themselves: HDF5's metadata, the summary tables, run.json
SPARE_BYTES = 4 << 20


def iteration_bytes(loop: ClosedLoop, n_points: int) -> int:
    """Bytes of one iteration's datasets (t, every state and signal) with ``n_points`` rows."""
    return 8 * n_points * (1 + len(loop.states) + len(loop.signals))


def ensure_room(folder: Path, need: int) -> None:
    """Raise :class:`DiskFull` unless the disk under ``folder`` has ``need`` bytes to spare."""
    free = shutil.disk_usage(folder).free
    if free < need + SPARE_BYTES:
        raise DiskFull(errno.ENOSPC, f"No space left on device: {need} bytes needed, {free} free")


class TraceWriter:
    """Writes one run's traces iteration by iteration; see the module docstring."""

    def __init__(self, path: Path, loop: ClosedLoop, meta: dict[str, str | int]):
        self.path = Path(path)
        self.part = self.path.with_name(self.path.name + ".part")
        self.loop = loop
        self.rows: list[dict[str, float]] = []
        # HDF5 complains as its objects are freed after a failed write; flush() and the read-back
        # of the closed file are what tell a failure, so those complaints are not printed
        _quiet_h5py()
        self.file = h5py.File(self.part, "w")
        attrs = self.file.attrs
        attrs["status"] = "running"
        attrs["created"] = datetime.now(UTC).isoformat(timespec="seconds")
        for key, value in meta.items():
            attrs[key] = value
        attrs["versions"] = json.dumps(versions())
        attrs["git_commit"] = git_commit()
        attrs["states"] = json.dumps(loop.states)
        attrs["signals"] = json.dumps(loop.signals)
        attrs["loop_info"] = json.dumps(loop.info)
        self.file.create_group("iterations")
        self.file.flush()

    def add(self, it: Iteration, metrics: dict[str, float]) -> None:
        """Write one iteration's traces and metrics, and flush them to disk."""
        ensure_room(self.path.parent, iteration_bytes(self.loop, it.n_valid))
        with _hdf5_writes(self.path.parent):
            group = self.file["iterations"].create_group(f"k{it.k:03d}")
            n = it.n_valid
            group.create_dataset("t", data=it.t[:n])
            group.create_dataset("x0", data=it.x0)
            # uncompressed: lzf (with shuffle) shrank these float64 traces by ~20 % at ~20×
            # the write time (1.15 s against 0.06 s per iteration of chapter5_error exp 2)
            for j, name in enumerate(self.loop.states):
                group.create_dataset(name, data=it.Y[:n, j])
            for j, name in enumerate(self.loop.signals):
                group.create_dataset(name, data=it.S[:n, j])
            for key, value in metrics.items():
                group.attrs[key] = value
            self.file.flush()
        self.rows.append(metrics)

    def close(self, status: str, diverged: tuple[int, float] | None = None) -> None:
        """Write the metrics table, check that the closed file reads back whole, make it
        visible under its final name, and only then record the final status."""
        ensure_room(self.path.parent, 0)  # the metrics table and HDF5's metadata fit the spare
        with _hdf5_writes(self.path.parent):
            if self.rows:
                keys = list(self.rows[0])
                table = np.array([tuple(r.get(k, np.nan) for k in keys) for r in self.rows],
                                 dtype=[(k, "f8") for k in keys])  # fmt: skip
                self.file.create_dataset("metrics", data=table)
            if diverged is not None:
                self.file.attrs["diverged_k"], self.file.attrs["diverged_t"] = diverged
            self.file.flush()  # raises on a full disk, where close() would only complain
            self.file.close()
            _verify(self.part, "running", len(self.rows))
            os.replace(self.part, self.path)
            try:
                ensure_room(self.path.parent, 0)
                with h5py.File(self.path, "r+") as f:
                    f.attrs["status"] = status
                    f.flush()
                _verify(self.path, status, len(self.rows))
            except (OSError, RuntimeError, ValueError):  # the disk filled meanwhile: not complete
                os.replace(self.path, self.part)
                raise

    def abort(self, status: str) -> None:
        """End a run that did not finish: the ``.part`` keeps what was flushed and says
        ``status`` (``interrupted`` or ``failed``) where it still can be written."""
        try:
            with _hdf5_writes(self.path.parent):
                if self.file.id.valid:
                    self.file.attrs["status"] = status
                    self.file.close()
        except (OSError, RuntimeError, ValueError):  # a full disk: the .part says "running"
            pass


_hdf5_failed = False


def hdf5_failed() -> bool:
    """Whether an HDF5 write failed in this process. The library's state may then be broken
    (its exit handler can crash), so the process should end with ``os._exit``."""
    return _hdf5_failed


@contextlib.contextmanager
def _hdf5_writes(folder: Path):
    """Writes to a trace file in ``folder``: a failure marks HDF5's state as broken, and is told
    by its system error (a full disk) where HDF5 names one or the disk is full."""
    global _hdf5_failed
    try:
        yield
    except (OSError, RuntimeError, ValueError) as exc:
        _hdf5_failed = True
        code = re.search(r"errno = (\d+)", str(exc))  # HDF5 names the system error so
        if code or shutil.disk_usage(folder).free < SPARE_BYTES:
            number = int(code.group(1)) if code else errno.ENOSPC
            raise OSError(number, os.strerror(number)) from exc
        raise


_quieted = False


def _quiet_h5py() -> None:
    """Stop printing what h5py's objects raise as they are freed (once per process)."""
    global _quieted
    if _quieted:
        return
    previous = sys.unraisablehook

    def quiet(unraisable) -> None:
        if "h5py" not in repr(unraisable.object) and "h5py" not in str(unraisable.exc_value):
            previous(unraisable)

    sys.unraisablehook = quiet
    _quieted = True


def _verify(path: Path, status: str, n_iterations: int) -> None:
    """Raise OSError unless the closed file opens, says ``status`` and holds every iteration
    (HDF5 closes a file whose last writes failed without raising)."""
    try:
        with h5py.File(path, "r") as f:
            ok = f.attrs["status"] == status and len(f["iterations"]) == n_iterations
    except (OSError, KeyError, RuntimeError):
        ok = False
    if not ok:
        raise OSError(errno.EIO, f"{path.name} does not read back whole after writing")


def read_status(path: Path) -> str:
    with h5py.File(path, "r") as f:
        return str(f.attrs["status"])


def read_traces(path: Path) -> tuple[str, list[str], set[str]]:
    """(status, iteration keys, signal names) of a traces file, or :class:`BadFile` when it is
    missing, empty, truncated, not HDF5, or lacks what a run writes (its attributes, at least
    one iteration, and in every iteration t and each state and signal)."""
    if not path.exists():
        raise BadFile(f"{path}: missing (not a finished run folder)")
    if path.stat().st_size == 0:
        raise BadFile(f"{path}: empty file")
    try:
        with h5py.File(path, "r") as f:
            missing = [a for a in ("status", "states", "signals") if a not in f.attrs]
            if missing:
                raise BadFile(f"{path}: not the traces of a run (no attribute {missing[0]!r})")
            names = set(json.loads(f.attrs["states"])) | set(json.loads(f.attrs["signals"]))
            its = f.get("iterations")
            if not isinstance(its, h5py.Group) or not len(its):
                raise BadFile(f"{path}: no iterations in it")
            for key in its:
                lacking = sorted({"t", *names} - set(its[key]))
                if lacking:
                    raise BadFile(f"{path}: iteration {key} lacks {', '.join(lacking[:3])}")
            return str(f.attrs["status"]), sorted(its), names
    except OSError as exc:
        reason = " ".join(str(exc).removeprefix("Unable to synchronously open file ").split())
        reason = reason.strip("()")
        raise BadFile(f"{path}: not a readable HDF5 file ({reason})") from None
    except ValueError as exc:  # a bad JSON attribute
        if isinstance(exc, BadFile):
            raise
        raise BadFile(f"{path}: corrupt attributes ({exc})") from None
