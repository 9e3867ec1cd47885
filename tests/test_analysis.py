"""Analysis of a sweep: its key columns, `ailc table by=`, `ailc plot x=`, load_run, load_sweep.

One small sweep (chapter 2, q = 1, 2 × seed = 0, 1, two iterations) is run once for the module;
every expected number is recomputed here from the job folders' own files."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

from tests.conftest import run_ailc

KEYS = ["q", "seed", "iterations", "dt"]
SWEEP = ["q=1,2", "seed=0,1", "iterations=2", "dt=2e-3"]


def _ailc(cwd, *args: str) -> subprocess.CompletedProcess:
    return run_ailc(list(args), cwd, {"COLUMNS": "200"})


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """The sweep folder, run once for the module (tests that change it work on a copy)."""
    root = tmp_path_factory.mktemp("analysis")
    folder = root / "sweep"
    r = _ailc(root, "run", "-m", "chapter2", *SWEEP, f"hydra.sweep.dir={folder}")
    assert r.returncode == 0, r.stderr
    return folder


def _csv(path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def _jobs(sweep) -> list[dict]:
    """Each job's config values of the swept keys and its last iteration's metrics, read from
    the job's own config.yaml and summary.csv."""
    jobs = []
    for num in range(4):
        cfg = yaml.safe_load((sweep / str(num) / "config.yaml").read_text())
        last = {k: float(v) for k, v in _csv(sweep / str(num) / "summary.csv")[-1].items()}
        jobs.append({**{k: cfg[k] for k in KEYS}, **last})
    return jobs


def test_sweep_summary_has_a_numeric_column_per_key(sweep):
    rows = _csv(sweep / "sweep_summary.csv")
    header = list(rows[0])
    assert header[header.index("overrides") + 1 : header.index("status")] == KEYS
    for row, job in zip(rows, _jobs(sweep), strict=True):
        assert {k: float(row[k]) for k in KEYS} == pytest.approx({k: job[k] for k in KEYS})
        assert float(row["int_s2"]) == job["int_s2"]
    assert sorted((float(r["q"]), int(r["seed"])) for r in rows) == [(1, 0), (1, 1), (2, 0), (2, 1)]


def test_load_sweep_has_numeric_keys_statuses_and_metrics(sweep, tmp_path):
    from ailc_cli import load_sweep

    table = load_sweep(sweep)
    assert len(table) == 4 and list(table["status"]) == ["complete"] * 4
    assert table.attrs["keys"] == KEYS and "int_s2" in table.attrs["metrics"]
    assert all(pd.api.types.is_numeric_dtype(table[k]) for k in KEYS)
    jobs = _jobs(sweep)
    for k in [*KEYS, "int_s2", "max_abs_u"]:
        assert table[k].tolist() == pytest.approx([job[k] for job in jobs])
    assert all((sweep / str(n)).samefile(table.loc[n, "folder"]) for n in table.index)

    # a job that diverged and one that never ran: their statuses, no metrics for the latter
    from ailc_cli.running.app import sweep_summary

    copy = tmp_path / "sweep"
    shutil.copytree(sweep, copy)
    record = json.loads((copy / "1" / "run.json").read_text())
    (copy / "1" / "run.json").write_text(json.dumps({**record, "status": "diverged"}))
    overrides = [r["overrides"].split() for r in _csv(sweep / "sweep_summary.csv")]
    sweep_summary(copy, [*overrides, ["q=2", "seed=2", "iterations=2", "dt=0.002"]])
    table = load_sweep(copy)
    assert list(table["status"]) == ["complete", "diverged", "complete", "complete", "not run"]
    assert np.isnan(table.loc[4, "int_s2"]) and table.loc[4, "seed"] == 2


def test_table_by_q_equals_the_statistics_of_the_job_summaries(sweep):
    r = _ailc(sweep.parent, "table", str(sweep), "by=q")
    assert r.returncode == 0, r.stderr
    rows = _csv(sweep / "tables" / "sweep_by_q.csv")
    assert (sweep / "tables" / "sweep_by_q.tex").read_text().count(r"\\") >= 3
    jobs = _jobs(sweep)
    metrics = [c for c in jobs[0] if c not in KEYS and c != "k"]
    assert [float(row["q"]) for row in rows] == [1.0, 2.0]
    for row in rows:
        mine = [job for job in jobs if job["q"] == float(row["q"])]
        assert int(row["jobs"]) == int(row["complete"]) == len(mine) == 2
        for m in metrics:
            values = np.array([job[m] for job in mine])
            expected = [values.mean(), values.std(ddof=1), values.min(), values.max()]
            got = [float(row[f"{m}_{s}"]) for s in ("mean", "std", "min", "max")]
            assert got == pytest.approx(expected, rel=1e-9), m
    printed = r.stdout.splitlines()  # the table, readable at the terminal's width (200 here)
    assert printed[0] == f"{sweep}: the last iteration by q"
    assert printed[-1] == f"{sweep / 'tables' / 'sweep_by_q'}.md, .csv, .tex"
    assert max(len(ln) for ln in printed) <= 200
    header = [ln for ln in printed if ln.startswith("┃")][0].split("┃")[1:-1]
    assert [h.strip() for h in header[:4]] == ["q", "jobs", "complete", "int_s2_mean"]
    first = [ln for ln in printed if ln.startswith("│")][0].split("│")[1:-1]
    assert [c.strip() for c in first[:2]] == ["1", "2"]  # q = 1: two jobs

    r = _ailc(sweep.parent, "table", str(sweep), "by=seed", "metric=int_s2")
    assert r.returncode == 0, r.stderr
    rows = _csv(sweep / "tables" / "sweep_by_seed_int_s2.csv")
    stats = [f"int_s2_{s}" for s in ("mean", "std", "min", "max")]
    assert list(rows[0]) == ["seed", "jobs", "complete", *stats]
    for row in rows:
        values = [job["int_s2"] for job in jobs if job["seed"] == int(row["seed"])]
        assert float(row["int_s2_mean"]) == pytest.approx(np.mean(values), rel=1e-12)


def test_aggregate_counts_only_complete_jobs(sweep):
    from ailc_cli.records.analysis import aggregate, load_sweep

    table = load_sweep(sweep)
    table.loc[1, "status"] = "diverged"  # job 1 is q = 1, seed = 1
    stats = aggregate(table, "q", "int_s2").set_index("q")
    assert stats.loc[1, "jobs"] == 2 and stats.loc[1, "complete"] == 1
    assert stats.loc[1, "int_s2_mean"] == table.loc[0, "int_s2"]
    assert np.isnan(stats.loc[1, "int_s2_std"])  # one job: no spread
    assert stats.loc[2, "complete"] == 2


def test_load_run_metrics_config_and_traces(sweep):
    from ailc_cli import load_run

    run = load_run(sweep / "2")
    summary = pd.read_csv(sweep / "2" / "summary.csv")
    pd.testing.assert_frame_equal(run.metrics, summary, check_dtype=False, rtol=0, atol=0)
    assert run.status == "complete" and run.iterations == [1, 2]
    assert run.config.q == 2 and run.config.seed == 0 and run.config.dt == pytest.approx(2e-3)
    for k in (1, 2):
        trace = run.trace(k)
        assert {"t", "x1", "x2", "s", "u", "v", "y_d"} <= set(trace.columns)
        assert len(trace) == 5001 and trace["t"].iloc[-1] == pytest.approx(10.0)
        int_s2 = np.trapezoid(trace["s"] ** 2, trace["t"])
        assert int_s2 == pytest.approx(summary["int_s2"][k - 1], rel=1e-12)
    assert not run.trace(1)["s"].equals(run.trace(2)["s"])
    with pytest.raises(ValueError, match=r"k = 3: .*saved: 1, 2"):
        run.trace(3)


def test_load_run_of_a_corrupt_folder_says_which_file(sweep, tmp_path):
    from ailc_cli import load_run
    from ailc_cli.records.tables import BadFile

    copy = tmp_path / "run"
    shutil.copytree(sweep / "0", copy)
    with h5py.File(copy / "traces.h5", "r+") as f:
        config, f.attrs["config"] = f.attrs["config"], "q: [1"
    with pytest.raises(BadFile, match="traces.h5: no readable config attribute"):
        load_run(copy)
    with h5py.File(copy / "traces.h5", "r+") as f:
        f.attrs["config"] = config
    text = (copy / "summary.csv").read_text()
    (copy / "summary.csv").write_text(text[: len(text) - 5])
    with pytest.raises(BadFile, match="summary.csv: truncated"):
        load_run(copy)
    (copy / "traces.h5").write_bytes(b"not hdf5")
    with pytest.raises(BadFile, match="traces.h5: not a readable HDF5 file"):
        load_run(copy)


def test_plot_writes_the_metric_against_the_key(sweep):
    r = _ailc(sweep.parent, "plot", str(sweep), "x=q", "metric=int_s2")
    assert r.returncode == 0, r.stderr
    stem = sweep / "figures" / "sweep_int_s2_vs_q"
    png, pdf = stem.with_suffix(".png"), stem.with_suffix(".pdf")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 5_000


@pytest.mark.parametrize(
    ("spread", "log"),
    [((0.5, 0.8, 1.0), False), ((1e-4, 1e-3, 5e-2), True), ((-1.0, 0.5, 1e3), False)],
)
def test_the_band_figure_goes_logarithmic_past_two_decades(spread, log):
    from ailc_cli.records.figures import band_figure, plt

    x = [1e-3, 1.0, 10.0] if log else [1, 2, 3]
    values = np.array(spread)
    stats = {"mean": values, "std": values / 2, "min": values / 3, "max": values * 3}
    fig = band_figure(x, stats, "q", "int_s2", "t")
    ax = fig.axes[0]
    assert (ax.get_yscale() == "log") == log and (ax.get_xscale() == "log") == log
    plt.close(fig)
    fig = band_figure(["book", "p_type", "pd_type"], stats, "law", "int_s2", "t")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["book", "p_type", "pd_type"]
    assert ax.get_xscale() == "linear" and (ax.get_yscale() == "log") == log
    plt.close(fig)


def _truncated(sweep, tmp_path):
    copy = tmp_path / "sweep"
    shutil.copytree(sweep, copy)
    text = (copy / "sweep_summary.csv").read_text()
    (copy / "sweep_summary.csv").write_text(text[:-10])
    return copy


@pytest.mark.parametrize(
    ("args", "key", "listed"),
    [
        (["table", "by=gain"], "by=gain", "q, seed, iterations, dt"),
        (["table", "by=q", "metric=int_z9"], "metric=int_z9", "int_s2, int_es2"),
        (["table", "metric=int_s2"], "metric", None),
        (["table", "bye=q"], "bye", None),
        (["table", "by="], "by", None),
        (["plot", "x=gain", "metric=int_s2"], "x=gain", "q, seed, iterations, dt"),
        (["plot", "x=q", "metric=k"], "metric=k", "int_s2"),
        (["plot", "x=q"], "metric", "int_s2"),
        (["plot", "x=q", "metric=int_s2", "y=1"], "y", None),
    ],
)
def test_bad_keys_and_metrics_exit_2_with_one_line(sweep, args, key, listed):
    r = _ailc(sweep.parent, args[0], str(sweep), *args[1:])
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ailc: error: {key}:"), r.stderr
    assert listed is None or f"available: {listed}" in lines[0]
    assert "Traceback" not in r.stderr


def test_a_run_folder_or_a_corrupt_summary_is_refused(sweep, tmp_path):
    cases = [(sweep / "0", "not a sweep folder"),
             (_truncated(sweep, tmp_path), "sweep_summary.csv: truncated")]  # fmt: skip
    for folder, expected in cases:
        r = _ailc(sweep.parent, "table", str(folder), "by=q")
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and expected in lines[0], r.stderr


def test_import_ailc_and_the_run_path_do_not_import_pandas():
    code = ("import sys, ailc_cli, ailc_cli.cli.commands, ailc_cli.running.app; "
            "assert 'pandas' not in sys.modules, 'pandas imported'; "
            "assert callable(ailc_cli.load_run) and 'pandas' in sys.modules")  # fmt: skip
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_load_run_reads_what_a_thinned_or_a_metrics_run_saved(tmp_path):
    from ailc_cli import load_run
    from ailc_cli.records.analysis import UnknownName

    base = ["run", "chapter2", "iterations=3", "dt=2e-3", "T=2"]
    thin = ["save_signals=[s,e1]", "save_every=10", "save_iterations=[1,-1]"]
    for name, extra in (("full", []), ("thin", thin), ("lean", ["save=metrics"])):
        r = _ailc(tmp_path, *base, *extra, f"hydra.run.dir={tmp_path / name}")
        assert r.returncode == 0, r.stderr
    full, run, lean = (load_run(tmp_path / name) for name in ("full", "thin", "lean"))
    assert run.iterations == [1, 3] and run.status == "complete"
    for k in (1, 3):
        trace = run.trace(k)
        assert list(trace.columns)[0] == "t" and set(trace.columns) == {"t", "s", "e1"}
        kept = full.trace(k).iloc[::10].reset_index(drop=True)[["t", "s", "e1"]]
        pd.testing.assert_frame_equal(trace[["t", "s", "e1"]], kept, rtol=0, atol=0)
    summary = pd.read_csv(tmp_path / "lean" / "summary.csv")
    pd.testing.assert_frame_equal(lean.metrics, summary, check_dtype=False, rtol=0, atol=0)
    pd.testing.assert_frame_equal(lean.metrics.drop(columns="wall_s"),
                                  full.metrics.drop(columns="wall_s"), rtol=0, atol=0)  # fmt: skip
    assert lean.status == "complete" and lean.iterations == [] and lean.config.q == full.config.q
    assert "k=none" in repr(lean)
    with pytest.raises(UnknownName, match="save=metrics: no traces"):
        lean.trace(1)
