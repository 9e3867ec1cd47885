"""The files a finished run wrote, as it wrote them: each one's size and hash, recorded in its
``run.json`` (``files``), so that ``ailc status``, ``resume=true`` and the sweep summary tell a
finished job from one whose files were since renamed, truncated, replaced, edited or deleted.

A file up to :data:`WHOLE` bytes is hashed whole; a larger one (a trace file) by its size and
its first and last :data:`SAMPLE` bytes: a truncated copy changes the size, a replaced or
rewritten HDF5 file its superblock at the start or its metadata at the end, and checking a
10,000-job sweep reads at most 128 KiB per file.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

SAMPLE = 64 * 1024
WHOLE = 2 * SAMPLE


def fingerprint(path: Path) -> dict:
    """``{"size": bytes, "blake2b": hex}`` of a file (:data:`SAMPLE` bytes at each end if large)."""
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        if size <= WHOLE:
            h.update(f.read())
        else:
            h.update(f.read(SAMPLE))
            f.seek(size - SAMPLE)
            h.update(f.read(SAMPLE))
    return {"size": size, "blake2b": h.hexdigest()}


def written(folder: Path, names: list[str]) -> dict[str, dict]:
    """The fingerprint of each of ``names`` in ``folder``: what run.json records at the end."""
    return {name: fingerprint(folder / name) for name in names}


def damage(folder: Path, record: dict) -> str:
    """Why the files of a finished run are no longer what it wrote ("traces.h5 is missing",
    "config.yaml was changed"), or "" when they are. A record from before fingerprints were
    kept only needs the files its save mode writes to be there."""
    files = record.get("files")
    if files is None:
        names = ["config.yaml", "summary.csv"] + (["traces.h5"] if record.get("save") != "metrics"
                                                  else [])  # fmt: skip
        missing = [n for n in names if not (folder / n).is_file()]
        return f"{missing[0]} is missing" if missing else ""
    for name, kept in files.items():
        try:
            now = fingerprint(folder / name)
        except OSError:
            return f"{name} is missing"
        if now != kept:
            return f"{name} was changed"
    return ""
