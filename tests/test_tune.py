"""``ailc tune``: trials as run folders, the study and its continuation, refusals, failures."""

from __future__ import annotations

import csv
import subprocess
import sys

import optuna
import pytest
import yaml

from ailc_cli.cli import commands as cli
from ailc_cli.config import jobs
from ailc_cli.studies.tune import search_of
from tests.conftest import run_folders

QUICK = ["iterations=2", "dt=2e-3"]


def _tune(ailc, *args: str, trials: int = 4):
    return ailc("tune", "chapter2", *QUICK, *args, "objective=int_s2", f"trials={trials}",
                "out=study")  # fmt: skip


def _rows(path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def _trials(out) -> list[optuna.trial.FrozenTrial]:
    return optuna.load_study(study_name="ailc", storage=f"sqlite:///{out / 'study.db'}").trials


def test_a_study_is_reproducible_by_ailc_run_and_continues(ailc):
    r = _tune(ailc, "q=interval(0.5,8)")
    assert r.returncode == 0, r.stderr
    out = ailc.cwd / "study"
    assert [t.state for t in _trials(out)] == [optuna.trial.TrialState.COMPLETE] * 4
    rows = _rows(out / "trials.csv")
    assert [int(row["number"]) for row in rows] == [0, 1, 2, 3]
    assert len({row["q"] for row in rows}) == 4
    for row in rows:  # each trial is its run folder: its last iteration's int_s2, its q
        folder = out / row["folder"]
        assert row["status"] == "complete" and 0.5 <= float(row["q"]) <= 8
        assert float(row["objective"]) == float(_rows(folder / "summary.csv")[-1]["int_s2"])
        assert yaml.safe_load((folder / "config.yaml").read_text())["q"] == float(row["q"])
    best = yaml.safe_load((out / "best.yaml").read_text())
    assert best["value"] == min(float(row["objective"]) for row in rows)
    assert (out / "objective.png").stat().st_size and (out / "objective.pdf").stat().st_size

    r = ailc("run", "chapter2", *best["overrides"])  # best.yaml reproduces the best trial
    assert r.returncode == 0, r.stderr
    (rerun,) = run_folders(ailc.cwd)
    assert float(_rows(rerun / "summary.csv")[-1]["int_s2"]) == best["value"]

    first = {row["folder"]: (out / row["folder"] / "traces.h5").stat().st_mtime_ns for row in rows}
    r = _tune(ailc, "q=interval(0.5,8)", trials=6)  # the total: two more
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("[trial ") == 2
    rows6 = _rows(out / "trials.csv")
    assert rows6[:4] == rows and len(rows6) == 6 and len(_trials(out)) == 6
    assert {(out / f / "traces.h5").stat().st_mtime_ns for f in first} == set(first.values())
    assert not {row["q"] for row in rows6[4:]} & {row["q"] for row in rows}  # no replayed draws

    (out / "trials.csv").unlink()
    r = _tune(ailc, "q=interval(0.5,8)", trials=6)  # nothing to run; the outputs are rewritten
    assert r.returncode == 0 and "[trial " not in r.stdout
    assert _rows(out / "trials.csv") == rows6

    for args, key in (
        (["q=interval(0.5,8)", "objective=int_e1_sq"], "objective"),
        (["q=interval(0.5,4)", "objective=int_s2"], "q"),
        (["q=interval(0.5,8)", "K1=3", "objective=int_s2"], "overrides"),
    ):
        r = ailc("tune", "chapter2", *QUICK, *args, "trials=8", "out=study")
        assert r.returncode == 2 and r.stderr.startswith(f"ailc: error: {key}: "), r.stderr
        assert len(r.stderr.splitlines()) == 1
    assert len(_trials(out)) == 6


@pytest.mark.parametrize(
    "args, key",
    [
        (["q=interval(-1,2)"], "q"),  # q = -1 is refused by ailc run
        (["q=interval(0.5,8)", "K1=range(-2,3)"], "K1"),  # K1 = -2 too
        (["q=tag(log,interval(0,8))"], "q"),
        (["q=interval(3,1)"], "q"),
        (["q=range(2,2)"], "q"),  # b is excluded: empty
        (["q=0.5,8"], "q"),
        (["q=interval(0.5,8)", "objective=int_z1_sq"], "objective"),  # not a chapter 2 column
        (["q=interval(0.5,8)", "objective=wall_s"], "objective"),  # not a result: not reproducible
        (["q=interval(0.5,8)", "trials=0"], "trials"),
        (["q=interval(0.5,8)", "sampler_seed=-1"], "sampler_seed"),
        (["q=interval(0.5,8)", "K1=-1"], "K1"),
        (["q=interval(0.5,8)", "dt=1e-12"], "dt"),  # no memory for it
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(args, key, tmp_path, monkeypatch,
                                                         capsys):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    given = {a.split("=")[0] for a in args}
    defaults = [d for d in ("objective=int_s2", "trials=2") if d.split("=")[0] not in given]
    with pytest.raises(SystemExit) as exit_:
        cli.main(["tune", "chapter2", *args, *defaults])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.startswith(f"ailc: error: {key}: "), err
    assert len(err.splitlines()) == 1 and not list(tmp_path.iterdir())


def test_ranges_follow_hydra():
    (k, n, g) = jobs.parse(["K=range(1,5)", "n=range(1,10,3)", "g=tag(log,interval(0.1,10))"])
    assert (search_of(k).distribution().low, search_of(k).distribution().high) == (1, 4)
    assert search_of(n).distribution().high == 7 and search_of(n).spec() == "range(1,8,3)"
    assert search_of(g).distribution().log and search_of(g).spec() == "tag(log,interval(0.1,10.0))"


def test_diverged_trials_fail_and_the_command_exits_1(ailc):
    r = _tune(ailc, "q=interval(0.5,8)", "diverge_bound=20", trials=2)
    assert r.returncode == 1, r.stderr
    out = ailc.cwd / "study"
    assert [t.state for t in _trials(out)] == [optuna.trial.TrialState.FAIL] * 2
    rows = _rows(out / "trials.csv")
    assert [(row["status"], row["objective"]) for row in rows] == [("diverged", "")] * 2
    assert not (out / "best.yaml").exists() and (out / "objective.png").exists()


def test_ailc_run_does_not_import_optuna():
    code = "import sys, ailc_cli.cli.commands, ailc_cli.running.app; print('optuna' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"  # fmt: skip


def test_a_study_db_that_holds_no_study_is_refused_and_left_as_it_was(tmp_path, monkeypatch,
                                                                      capsys):  # fmt: skip
    """An empty (or foreign) ``study.db`` in ``out=`` is refused in one line, and not written
    into: Optuna's own load creates its tables first."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "study.db").write_bytes(b"")
    with pytest.raises(SystemExit) as exit_:
        cli.main(["tune", "chapter2", "q=interval(0.5,8)", "objective=int_s2", "trials=1",
                  "out=o"])  # fmt: skip
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "is not a readable study" in err, err
    assert (tmp_path / "o" / "study.db").read_bytes() == b""
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["study.db"]


@pytest.mark.serial  # a process interrupted while its trials run
def test_an_interrupted_trial_names_its_folder_in_trials_csv(ailc):
    """SIGINT while the trials run: the trial that was interrupted is ``interrupted`` in
    trials.csv, with the folder that records it (the column was blank)."""
    import signal
    import subprocess
    import time

    from tests.conftest import AILC

    args = ["tune", "chapter2", "q=interval(0.5,8)", "objective=int_s2", "trials=2",
            "iterations=10", "dt=1e-5", "out=o"]  # fmt: skip
    proc = subprocess.Popen([str(AILC), *args], cwd=ailc.cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip
    first = ailc.cwd / "o" / "trials" / "0000"
    deadline = time.monotonic() + 120
    while not (first / "traces.h5.part").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(120) == 130
    with open(ailc.cwd / "o" / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    stopped = {r["number"]: r["folder"] for r in rows if r["status"] == "interrupted"}
    assert stopped.get("0") == "trials/0000"  # it was running: its folder records it
    for number, folder in stopped.items():  # a folder is named exactly when there is one
        assert (ailc.cwd / "o" / "trials" / f"{int(number):04d}").is_dir() == bool(folder)
