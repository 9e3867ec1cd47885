"""Summary tables: CSV and Markdown files, and the console's rich table."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from rich.console import Console
from rich.table import Table

from ailc_cli.interrupt import silence_stdout


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def size_text(n: float) -> str:
    """A number of bytes for people: ``1.5 MB``."""
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return ""


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write ``text`` (or bytes) to ``path`` through a temporary name, so a reader never sees
    half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    try:
        if isinstance(text, bytes):
            tmp.write_bytes(text)
        else:
            tmp.write_text(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def to_csv(rows: list[dict]) -> str:
    """One column per key of any row (in the order first seen); a row without one is blank."""
    keys = list(dict.fromkeys(k for row in rows for k in row))
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=keys, lineterminator="\n", restval="")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
    return out.getvalue()


def to_markdown(rows: list[dict], columns: list[str] | None = None) -> str:
    keys = columns or list(dict.fromkeys(k for row in rows for k in row))
    cell = lambda v: _fmt(v).replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        lines.append("| " + " | ".join(cell(row.get(k, "")) for k in keys) + " |")
    return "\n".join(lines) + "\n"


_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
        "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\^{}"}  # fmt: skip


def _tex(value) -> str:
    return "".join(_TEX.get(ch, ch) for ch in _fmt(value))


def to_latex(rows: list[dict], caption: str, columns: list[str] | None = None) -> str:
    """A booktabs table (needs ``\\usepackage{booktabs}``)."""
    keys = columns or (list(rows[0]) if rows else [])
    lines = [r"\begin{table}[htbp]", r"\centering", f"\\caption{{{_tex(caption)}}}",
             r"\begin{tabular}{" + "l" * len(keys) + "}", r"\toprule",
             " & ".join(_tex(k) for k in keys) + r" \\", r"\midrule"]  # fmt: skip
    lines += [" & ".join(_tex(row.get(k, "")) for k in keys) + r" \\" for row in rows]
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n"


def write_tables(folder: Path, stem: str, rows: list[dict], caption: str | None = None) -> None:
    """``stem.csv`` and ``stem.md`` in ``folder``; with a ``caption``, also ``stem.tex``."""
    write_atomic(folder / f"{stem}.csv", to_csv(rows))
    write_atomic(folder / f"{stem}.md", to_markdown(rows))
    if caption is not None:
        write_atomic(folder / f"{stem}.tex", to_latex(rows, caption))


def numbers_or_text(values: list[str]) -> list[int | float | str]:
    """A column's values as ints where every one is an int, floats where every one is a
    number, else as the text (the rule for a sweep's key columns)."""
    for kind in (int, float):
        try:
            return [kind(v) for v in values]
        except ValueError:
            pass
    return list(values)


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class BadFile(ValueError):
    """A missing, empty, truncated or malformed file of a run; the message names the file."""


def read_rows(path: Path, numbers: bool = False) -> list[dict]:
    """The rows of a table that :func:`to_csv` wrote, or :class:`BadFile` when the file is
    missing, empty, has a header only, ends inside a line or has a row whose field count is
    not the header's (truncated); with ``numbers``, every field must be a number."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise BadFile(f"{path}: missing (not a finished run folder)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise BadFile(f"{path}: cannot read it ({exc})") from None
    if not text.strip():
        raise BadFile(f"{path}: empty file")
    if not text.endswith("\n"):
        raise BadFile(f"{path}: truncated (its last line is unfinished)")
    rows = list(csv.DictReader(io.StringIO(text, newline="")))
    if not rows:
        raise BadFile(f"{path}: a header but no rows")
    width = len(next(csv.reader(io.StringIO(text, newline=""))))
    for line, row in enumerate(rows, start=2):
        if None in row or None in row.values():
            fields = len([v for k, v in row.items() if k is not None and v is not None])
            raise BadFile(f"{path}: line {line} has {fields} fields, the header {width} "
                          "(truncated or corrupt)")  # fmt: skip
        if numbers:
            for key, value in row.items():
                try:
                    float(value)
                except ValueError:
                    raise BadFile(f"{path}: line {line}: {key} = {value!r} is not a number") \
                        from None  # fmt: skip
    return rows


def rich_table(rows: list[dict], title: str, columns: list[str] | None = None) -> Table:
    keys = columns or (list(rows[0]) if rows else [])
    table = Table(title=title)
    for key in keys:
        table.add_column(key, justify="right", overflow="fold")  # narrow terminal: wrapped, not cut
    for row in rows:
        table.add_row(*(_fmt(row.get(k, "")) for k in keys))
    return table


class PipeConsole(Console):
    """A rich console that goes quiet when its pipe closes (rich's own exits with code 1)."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        silence_stdout()
