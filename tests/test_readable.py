"""Output readable anywhere (issue 23 item 6): at 80 columns, in a pipe and in a log no line
is cut or wrapped mid-value; tables fit or fold; paths are never split."""

from __future__ import annotations

import io
import re

import pytest
from rich.console import Console

from ailc_cli.records.tables import print_table

ROWS = [{"k": k, "int_s2": 8.31003e-06 * k, "int_e1_sq": 0.137304 / k, "max_abs_e1": 0.442938,
         "max_abs_v": 160.677 * k, "es_bound_fraction": 0.612444, "wall_s": 0.00657862,
         "status": "complete"} for k in range(1, 4)]  # fmt: skip
TITLE = "/a/run/folder/whose/path/is/longer/than/a/narrow/terminal/is/wide/outputs/2026-12-23/x"


def _printed(width: int) -> list[str]:
    out = io.StringIO()
    print_table(Console(file=out, width=width, force_terminal=False), ROWS, TITLE)
    return out.getvalue().splitlines()


@pytest.mark.parametrize("width", [200, 80, 60, 40, 24])
def test_a_table_fits_any_width_and_no_cell_is_split(width):
    """Every line fits; the title (a path) is one line of its own; every header and every
    cell appears whole on some line, so no number is split across lines; at 200 columns the
    table is one table, narrower it is several, each repeating the first column."""
    lines = _printed(width)
    assert lines[0] == TITLE
    assert all(len(ln) <= width for ln in lines[1:])
    text = "\n".join(lines[1:])
    for row in ROWS:
        for key, value in row.items():
            shown = f"{value:.6g}" if isinstance(value, float) else str(value)
            assert re.search(rf"(?<![\w.+-]){re.escape(shown)}(?![\w.+-])", text), (key, shown)
            assert key in text
    tables = text.count("┏")
    assert tables == 1 if width == 200 else (tables > 1 if width >= 40 else tables == 0)
    assert text.count("┃ k ┃") == tables  # the first column in every one


def test_too_narrow_for_two_columns_folds_to_key_value_lines():
    lines = _printed(22)
    assert lines[1:3] == ["k = 1", "  int_s2: 8.31003e-06"]
    assert lines[6:8] == ["  es_bound_fraction:", "    0.612444"]  # 29 columns on one line
    assert all(len(ln) <= 22 for ln in lines[1:])


def test_ailc_table_prints_a_sweeps_table_at_80_columns(ailc):
    """``ailc table SWEEP`` prints its table (not only the files' names), and ``by=q`` its
    statistics, each fitting 80 columns as in a pipe or a SLURM log."""
    assert ailc("run", "-m", "chapter2", "q=1,2", "iterations=2", "dt=2e-3").returncode == 0
    (sweep,) = (ailc.cwd / "outputs" / "sweeps").iterdir()
    env = {"COLUMNS": "80"}
    r = ailc("table", str(sweep), env=env)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == f"{sweep / 'sweep_summary'}.csv"  # a path: whole, on its own line
    assert all(len(ln) <= 80 for ln in lines[1:-1])
    for folder in (sweep / "0", sweep / "1"):
        last = (folder / "summary.csv").read_text().splitlines()[-1].split(",")
        header = (folder / "summary.csv").read_text().splitlines()[0].split(",")
        assert f"{float(last[header.index('int_s2')]):.6g}" in r.stdout
    r = ailc("table", str(sweep), "by=q", env=env)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()  # the title and the files' line hold paths, whole
    assert lines[0] == f"{sweep}: the last iteration by q" and "int_s2_mean" in r.stdout
    assert all(len(ln) <= 80 for ln in lines[1:-1])


@pytest.mark.parametrize("name", ["chapter2", "chapter6"])
def test_help_folds_at_80_columns_between_words(ailc, name):
    """``--help`` at 80 columns: every line fits, but for a default value longer than a line,
    which stays whole on a line of its own; the meanings are folded between words."""
    r = ailc("run", name, "--help", env={"COLUMNS": "80"})
    assert r.returncode == 0, r.stderr
    for line in r.stdout.splitlines():
        assert len(line) <= 80 or re.fullmatch(r"  [\w.]+ = \S+( \S+)*", line), line
    assert "not given in the book: seed of the" in r.stdout  # seed's meaning, folded
