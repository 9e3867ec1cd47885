"""Summary tables: CSV, Markdown and LaTeX files, and the console's tables."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from rich.cells import cell_len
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


def typed_rows(rows: list[dict]) -> list[dict]:
    """``rows`` read from a CSV with each column's values as :func:`numbers_or_text` gives
    them (numbers where every value of the column is one), to be shown as numbers."""
    columns = {k: numbers_or_text([r.get(k, "") for r in rows]) for k in (rows[0] if rows else [])}
    return [
        dict(zip(columns, values, strict=True)) for values in zip(*columns.values(), strict=True)
    ]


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


def _table(keys: list[str], cells: dict[str, list[str]]) -> Table:
    table = Table()
    for key in keys:
        table.add_column(key, justify="right", no_wrap=True)  # a number is never split
    for row in zip(*(cells[k] for k in keys), strict=True):
        table.add_row(*row)
    return table


def _width(keys: list[str], cells: dict[str, list[str]]) -> int:
    """The columns :func:`_table` of ``keys`` takes: each column its widest cell or header and
    a space either side, one rule between columns and at each edge (rich's default box)."""
    return 1 + sum(3 + max(cell_len(k), *map(cell_len, cells[k])) for k in keys)


def print_table(console: Console, rows: list[dict], title: str,
                columns: list[str] | None = None) -> None:  # fmt: skip
    """``rows`` on ``console``, readable at any width, in a terminal, a pipe or a log: the
    title on a line of its own (never wrapped: it may hold a path); the table if it fits the
    console's width, else its columns in consecutive tables that each fit, every one repeating
    the first column (as pandas prints a wide frame); where even the first column and one other
    do not fit, each row as ``key: value`` lines (the value below its key where the two do not
    fit on one). No cell is ever cut or wrapped."""
    keys = columns or (list(rows[0]) if rows else [])
    console.print(title, soft_wrap=True, markup=False, highlight=False)
    if not keys:
        return
    cells = {k: [_fmt(r.get(k, "")) for r in rows] for k in keys}
    first, blocks = keys[0], [[]]
    for key in keys[1:]:
        if blocks[-1] and _width([first, *blocks[-1], key], cells) > console.width:
            blocks.append([])
        blocks[-1].append(key)
    if any(_width([first, *block], cells) > console.width for block in blocks):
        for i, _ in enumerate(rows):
            console.print(f"{first} = {cells[first][i]}", soft_wrap=True, highlight=False)
            for key in keys[1:]:
                line = f"  {key}: {cells[key][i]}"
                if len(line) > console.width:  # the value on a line of its own
                    line = f"  {key}:\n    {cells[key][i]}"
                console.print(line, soft_wrap=True, highlight=False)
        return
    for block in blocks:
        console.print(_table([first, *block], cells), soft_wrap=True)


class PipeConsole(Console):
    """A rich console that goes quiet when its pipe closes (rich's own exits with code 1)."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        silence_stdout()
