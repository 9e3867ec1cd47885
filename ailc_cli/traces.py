"""The HDF5 trace file of a run, written so that it never looks complete when it is not.

The file is written as ``traces.h5.part`` with ``status = "running"`` and flushed after every
iteration; only when the run ends (complete or diverged) is the status set and the file renamed
to ``traces.h5``. A crash or ``kill -9`` therefore leaves at most a ``.part`` file.

Layout: root attributes ``status``, ``diverged_k``, ``diverged_t``, ``config`` (resolved YAML),
``overrides``, ``seed``, ``versions`` (JSON), ``git_commit``, ``created``; group
``iterations/kNNN`` per iteration with dataset ``t``, one dataset per state and signal, and the
iteration's metrics as attributes; dataset ``metrics`` (one row per iteration) at the end.
"""

from __future__ import annotations

import json
import os
import subprocess
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import h5py
import numpy as np

from ailc_cli import PACKAGE_DIR, __version__
from ailc_cli.engine import ClosedLoop, Iteration

_PACKAGES = ["numpy", "scipy", "numba", "llvmlite", "hydra-core", "omegaconf", "h5py", "rich"]


def versions() -> dict[str, str]:
    """Python and the versions of the packages a result depends on."""
    import platform

    found = {"python": platform.python_version(), "ailc": __version__}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "absent"
    return found


def git_commit() -> str:
    """The git commit, ``-dirty`` if the work tree has changes; ``unknown`` outside git."""
    try:
        run = lambda *a: subprocess.run(  # noqa: E731
            ["git", *a], cwd=PACKAGE_DIR, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        commit = run("rev-parse", "HEAD")
        dirty = run("status", "--porcelain", "--untracked-files=no")
        return commit + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


class TraceWriter:
    """Writes one run's traces iteration by iteration; see the module docstring."""

    def __init__(self, path: Path, loop: ClosedLoop, meta: dict[str, str | int]):
        self.path = Path(path)
        self.part = self.path.with_name(self.path.name + ".part")
        self.loop = loop
        self.rows: list[dict[str, float]] = []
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
        group = self.file["iterations"].create_group(f"k{it.k:03d}")
        n = it.n_valid
        group.create_dataset("t", data=it.t[:n])
        group.create_dataset("x0", data=it.x0)
        # uncompressed: lzf (with shuffle) shrank these float64 traces by ~20 % at ~20× the
        # write time (1.15 s against 0.06 s per iteration of chapter5_error exp 2)
        for j, name in enumerate(self.loop.states):
            group.create_dataset(name, data=it.Y[:n, j])
        for j, name in enumerate(self.loop.signals):
            group.create_dataset(name, data=it.S[:n, j])
        for key, value in metrics.items():
            group.attrs[key] = value
        self.rows.append(metrics)
        self.file.flush()

    def close(self, status: str, diverged: tuple[int, float] | None = None) -> None:
        """Record the final status and make the file visible under its final name."""
        if self.rows:
            keys = list(self.rows[0])
            table = np.array([tuple(r.get(k, np.nan) for k in keys) for r in self.rows],
                             dtype=[(k, "f8") for k in keys])  # fmt: skip
            self.file.create_dataset("metrics", data=table)
        self.file.attrs["status"] = status
        if diverged is not None:
            self.file.attrs["diverged_k"], self.file.attrs["diverged_t"] = diverged
        self.file.close()
        os.replace(self.part, self.path)


def read_status(path: Path) -> str:
    with h5py.File(path, "r") as f:
        return str(f.attrs["status"])
