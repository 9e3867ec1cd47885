"""Diff two ``ailc book`` output folders file by file, timing fields excluded.

    .venv/bin/python benchmarks/bookdiff.py outputs/book /tmp/book_after

Every file is compared byte for byte (figures PNG and PDF, tables, claims, config.yaml,
run.json), except what holds wall times or the moment and commit of the run:

- ``timing.md`` (wall times only) is not compared;
- the ``wall_s`` column of ``summary.csv`` and ``summary.md``;
- the ``git commit`` line of ``book.md``;
- ``traces.h5``: compared dataset by dataset and attribute by attribute, without the ``wall_s``
  field and attributes and the root's ``created`` and ``git_commit``.

Prints each file that differs or is in one folder only, then a count; exits 1 if any.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

SKIPPED = {"created", "git_commit", "wall_s"}


def _without_wall_s(text: str, sep: str) -> list[str]:
    """The lines of a CSV (``sep`` ",") or Markdown table ("|") without its wall_s column."""
    rows = [line.split(sep) for line in text.splitlines()]
    header = next((r for r in rows if "wall_s" in (c.strip() for c in r)), None)
    if header is None:
        return text.splitlines()
    i = [c.strip() for c in header].index("wall_s")
    return [sep.join(c for j, c in enumerate(r) if j != i) if len(r) == len(header)
            else sep.join(r) for r in rows]  # fmt: skip


def _h5_differences(a: Path, b: Path) -> list[str]:
    import h5py

    out: list[str] = []

    def attrs(x, y, name):
        keys_x, keys_y = set(x.attrs) - SKIPPED, set(y.attrs) - SKIPPED
        if keys_x != keys_y:
            out.append(f"{name}: attributes {sorted(keys_x ^ keys_y)}")
        for k in sorted(keys_x & keys_y):
            if not np.array_equal(np.asarray(x.attrs[k]), np.asarray(y.attrs[k])):
                out.append(f"{name}: attribute {k}")

    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        attrs(fa, fb, "/")
        names_a: list[str] = []
        names_b: list[str] = []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        if names_a != names_b:
            out.append(f"members {sorted(set(names_a) ^ set(names_b))}")
        for n in (n for n in names_a if n in fb):
            x, y = fa[n], fb[n]
            attrs(x, y, n)
            if not isinstance(x, h5py.Dataset):
                continue
            dx, dy = x[()], y[()]
            if dx.dtype.names:
                fields = [f for f in dx.dtype.names if f not in SKIPPED]
                if fields != [f for f in (dy.dtype.names or ()) if f not in SKIPPED]:
                    out.append(f"{n}: fields")
                    continue
                out += [f"{n}: field {f}" for f in fields if dx[f].tobytes() != dy[f].tobytes()]
            elif dx.dtype != dy.dtype or np.asarray(dx).tobytes() != np.asarray(dy).tobytes():
                out.append(f"{n}: data")
    return out


def difference(a: Path, b: Path, rel: Path) -> str | None:
    """Why file ``rel`` differs between the folders ``a`` and ``b`` (None: it does not)."""
    x, y = (a / rel).read_bytes(), (b / rel).read_bytes()
    if x == y or rel.name == "timing.md":
        return None
    if rel.name in ("summary.csv", "summary.md"):
        sep = "," if rel.suffix == ".csv" else "|"
        same = _without_wall_s(x.decode(), sep) == _without_wall_s(y.decode(), sep)
        return None if same else "content"
    if rel.name == "book.md":
        lines = [[ln for ln in t.decode().splitlines() if not ln.startswith("- git commit:")]
                 for t in (x, y)]  # fmt: skip
        return None if lines[0] == lines[1] else "content"
    if rel.suffix == ".h5":
        return "; ".join(_h5_differences(a / rel, b / rel)) or None
    return "bytes"


def main(a: str, b: str) -> int:
    a_dir, b_dir = Path(a), Path(b)
    files_a = {p.relative_to(a_dir) for p in a_dir.rglob("*") if p.is_file()}
    files_b = {p.relative_to(b_dir) for p in b_dir.rglob("*") if p.is_file()}
    for rel in sorted(files_a ^ files_b):
        print(f"only in {a if rel in files_a else b}: {rel}")
    identical = differ = 0
    for rel in sorted(files_a & files_b):
        why = difference(a_dir, b_dir, rel)
        if why:
            print(f"differs: {rel} ({why})")
            differ += 1
        elif (a_dir / rel).read_bytes() == (b_dir / rel).read_bytes():
            identical += 1
    common = len(files_a & files_b)
    print(f"{common} files in both: {identical} byte-identical, "
          f"{common - identical - differ} equal but for timing fields, {differ} differ; "
          f"{len(files_a ^ files_b)} in one folder only")  # fmt: skip
    return 1 if differ or files_a ^ files_b else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
