"""A reduced book (every experiment, two iterations, coarse step): files, numbers, determinism.

The determinism check runs the book a second time for chapters 2 and 6 (one SISO chapter and
the MIMO one with both variants and their comparison figures), in new processes, and compares
every file of that run with the first run's: a whole second book would add a minute of
figure drawing to the default suite for no other scheme code."""

from __future__ import annotations

import hashlib

import h5py
import pytest
import yaml

from ailc_cli.config.checks import CONF_DIR
from ailc_cli.records.tables import read_csv
from ailc_cli.studies import book
from ailc_cli.studies.catalogue import claims, experiments
from ailc_cli.studies.claims import claims_markdown, parse_claims

REDUCED = ["iterations=2", "dt=2e-3"]


def _digest(folder):
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in files}  # fmt: skip


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    out_a = tmp_path_factory.mktemp("book_a")
    out_b = tmp_path_factory.mktemp("book_b")
    codes = [book.main([f"out={out_a}", *REDUCED]), book.main([f"out={out_b}", "chapters=[2,6]",
                                                                *REDUCED])]  # fmt: skip
    return out_a, out_b, codes


def _available():
    return [e for e in experiments() if (CONF_DIR / f"{e.config}.yaml").exists()]


def test_every_experiment_ran_and_has_its_files(reduced):
    out, _, codes = reduced
    overview = {r["experiment"]: r for r in read_csv(out / "tables" / "overview.csv")}
    for e in _available():
        assert overview[e.id]["status"] == "complete", overview[e.id]
        assert (out / "tables" / f"{e.id}.md").exists() and (
            out / "tables" / f"{e.id}.tex"
        ).exists()
        for spec in e.figures:
            assert list((out / "figures").glob(f"fig{spec.number.replace('.', '-')}_{e.id}.png"))
    for name in ("book.md", "claims.md", "timing.md", "tables/overview.md", "tables/overview.tex"):
        assert (out / name).exists()
    missing = [e for e in experiments() if e not in _available()]
    assert codes[0] == (1 if missing else 0)  # a missing chapter is reported, not hidden


def test_tables_equal_the_traces_metrics(reduced):
    """Every iteration's metrics are in the trace file's metrics table (and in the attributes
    of each saved iteration); a run whose figures are all metrics keeps no trace file."""
    out = reduced[0]
    for e in _available():
        rows = read_csv(out / "tables" / f"{e.id}.csv")
        folder = out / "runs" / e.id
        if "save=metrics" in e.saving():
            assert not (folder / "traces.h5").exists(), e.id
            summary = [{k: v for k, v in r.items() if k != "wall_s"}
                       for r in read_csv(folder / "summary.csv")]  # fmt: skip
            assert rows == summary, e.id
            continue
        with h5py.File(folder / "traces.h5") as f:
            saved = f["iterations"]
            assert len(saved) and len(f["metrics"]) == len(rows) == 2, e.id
            for i, row in enumerate(rows):
                group = saved.get(f"k{int(float(row['k'])):03d}")
                for key, value in row.items():
                    assert float(value) == f["metrics"][key][i], (e.id, key)
                    assert group is None or float(value) == group.attrs[key], (e.id, key)


def test_the_book_keeps_only_the_traces_its_figures_draw(reduced):
    out = reduced[0]
    for e in _available():
        drawn = {n for f in e.figures if f.kind != "metric" for n in f.names}
        if not drawn:
            continue
        with h5py.File(out / "runs" / e.id / "traces.h5") as f:
            points = 1 + round(yaml.safe_load(f.attrs["config"])["T"] / 2e-3)
            for group in f["iterations"].values():
                assert set(group) == {"t", "x0", *drawn}, e.id
                assert len(group["t"]) == points, e.id  # every grid point: the same figures


def test_claims_read_back_what_was_written(reduced):
    out = reduced[0]
    text = (out / "claims.md").read_text()
    rows = parse_claims(text)
    assert claims_markdown(rows) == text
    assert {r["verdict"] for r in rows} <= {"reproduced", "not reproduced", "not run"}
    assert len(rows) == len(claims())


def test_same_seed_gives_byte_identical_tables_claims_and_figures(reduced):
    a, b, codes = reduced
    assert codes[1] == 0
    da, db = _digest(a), _digest(b)
    compared = [n for n in db if n.startswith(("tables/", "figures/")) and "overview" not in n]
    assert any(n.startswith("figures/fig6-3_ch6_book_vs_corrected") for n in compared)
    assert any(n.startswith("tables/ch2_exp1") for n in compared)
    for name in compared:
        assert db[name] == da[name], name
    overview_a = {r["experiment"]: r for r in read_csv(a / "tables" / "overview.csv")}
    overview_b = read_csv(b / "tables" / "overview.csv")
    assert len(overview_b) == 5 and all(overview_a[r["experiment"]] == r for r in overview_b)
    claims_a = {r["id"]: r for r in parse_claims((a / "claims.md").read_text())}
    claims_b = parse_claims((b / "claims.md").read_text())
    assert claims_b and all(claims_a[r["id"]] == r for r in claims_b)


def test_a_diverging_experiment_is_reported_and_the_book_exits_nonzero(tmp_path):
    # |x| ≤ 0.05 is left at once by every chapter 2 experiment (x2(0) ∈ [0.5, 1.5]): each one
    # diverges, the others still run, and the index and the claims say why
    code = book.main([f"out={tmp_path}", "chapters=[2]", "iterations=2", "dt=2e-3",
                      "diverge_bound=0.05"])  # fmt: skip
    assert code == 1
    overview = {r["experiment"]: r for r in read_csv(tmp_path / "tables" / "overview.csv")}
    ids = [e.id for e in experiments() if e.id.startswith("ch2_")]
    assert sorted(overview) == sorted(ids)
    assert {overview[i]["status"] for i in ids} == {"diverged"}
    index = (tmp_path / "book.md").read_text()
    for i in ids:
        assert f"| {i} | diverged | diverged at k = 1, t = " in index
    rows = parse_claims((tmp_path / "claims.md").read_text())
    assert rows and all(r["verdict"] == "not run" and "diverged at k = 1" in r["measured"]
                        for r in rows)  # fmt: skip
