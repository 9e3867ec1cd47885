"""Summary tables: CSV and Markdown files, and the console's rich table."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from rich.table import Table


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary name, so a reader never sees half a file."""
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


def to_csv(rows: list[dict]) -> str:
    keys = list(rows[0]) if rows else []
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=keys, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
    return out.getvalue()


def to_markdown(rows: list[dict], columns: list[str] | None = None) -> str:
    keys = columns or (list(rows[0]) if rows else [])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(row.get(k, "")) for k in keys) + " |")
    return "\n".join(lines) + "\n"


def write_tables(folder: Path, stem: str, rows: list[dict]) -> None:
    """``stem.csv`` and ``stem.md`` in ``folder``."""
    write_atomic(folder / f"{stem}.csv", to_csv(rows))
    write_atomic(folder / f"{stem}.md", to_markdown(rows))


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def rich_table(rows: list[dict], title: str, columns: list[str] | None = None) -> Table:
    keys = columns or (list(rows[0]) if rows else [])
    table = Table(title=title)
    for key in keys:
        table.add_column(key, justify="right")
    for row in rows:
        table.add_row(*(_fmt(row.get(k, "")) for k in keys))
    return table
