"""A run folder is never wrong, round two: Hydra's output-layout keys, resume and status after
tampering (issue 22). Each test names the promise it holds (docs/run-folder.md, "What a
run folder promises")."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

import ailc_cli
from ailc_cli.config.jobs import check, user_folder
from ailc_cli.errors import ConfigError
from ailc_cli.records.analysis import load_sweep
from ailc_cli.records.tables import BadFile
from tests.conftest import AILC
from tests.promises import TAMPERS, check_run_folder, check_sweep_folder

# Keys that would move a job's files where the summary, status, resume and load_sweep do not
# look (or change which jobs run): each is refused before anything runs
LAYOUT = ["hydra.sweep.subdir=${seed}", "hydra.sweep.subdir=0", "hydra.sweep.subdir=.",
          "hydra.output_subdir=../victim", "hydra.output_subdir=null", "hydra.run.dir=a,b",
          "hydra.sweep.dir=/x,/y", "hydra.launcher.n_jobs=1,2", "hydra/sweeper=basic",
          "hydra.sweeper.skip=[0]", "hydra.runtime.output_dir=/tmp", "hydra.job.num=3",
          "+hydra.callbacks.x={}", "~hydra.job.name", "hydra.searchpath=[/tmp]",
          "hydra.job.id=7", "++hydra.sweep.subdir=x", "hydra.job.name=../outside",
          "hydra.job.name=a/b", "hydra.job_logging.handlers.file.filename=/tmp/x.log"]  # fmt: skip


@pytest.mark.parametrize("override", LAYOUT)
def test_a_hydra_key_that_changes_the_layout_is_refused(override):
    key = override.lstrip("+~").split("=")[0]
    with pytest.raises(ConfigError, match=f"^{key.replace('.', '[.]')}: "):
        check("chapter2", ["seed=0,1", override], multirun=True)


@pytest.mark.parametrize("override", ["hydra.job.name=mine", "+hydra.job.env_set.A=1",
                                      "hydra.job.chdir=false", "hydra/launcher=basic",
                                      "hydra.launcher.n_jobs=1", "hydra.verbose=true",
                                      "hydra/job_logging=disabled"])  # fmt: skip
def test_the_hydra_keys_a_run_may_set_compose(override):
    jobs = check("chapter2", ["seed=0,1", override], multirun=True)
    assert [job.cfg.seed for job in jobs] == [0, 1]


def test_user_folders_search_path_is_the_only_one_allowed(tmp_path):
    """``user=DIR`` appends one folder to the experiment's search path; typed by hand, the same
    override is the same thing, and any other search path is refused."""
    (job,) = check("chapter2", [user_folder("chapter2", str(tmp_path))], multirun=False)
    assert job.cfg.scheme == "chapter2"
    with pytest.raises(ConfigError, match="user=DIR"):
        check("chapter2", [f"hydra.searchpath=['file://{tmp_path}']"], multirun=False)


def test_a_refused_hydra_key_writes_nothing(ailc):
    """Exit 2, one line naming the key, and no folder: the sweep of issue 22's first case (each
    job's metrics in the other's row) does not start."""
    res = ailc("run", "-m", "chapter2", "seed=1,0", "iterations=2", "T=2", "hydra.sweep.dir=S",
               "hydra.sweep.subdir=${seed}")  # fmt: skip
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [res.stderr.strip()]
    assert res.stderr.startswith("ailc: error: hydra.sweep.subdir: refused")
    assert not (ailc.cwd / "S").exists() and not (ailc.cwd / "multirun").exists()


# the tampered jobs (each read as changed), by job number
CHANGED = ("rename", "truncate", "garble", "delete", "edit_config", "delete_summary")
TAMPERED = dict(enumerate(TAMPERS[name] for name in CHANGED))


@pytest.mark.serial  # three sweeps in a row, each on both cores
def test_status_and_resume_check_the_files_not_only_run_json(ailc):
    """A finished job is complete only while its files are what its run wrote (run.json's
    ``files``): renamed to .part, truncated, garbled, deleted or edited, it is ``changed`` for
    ``ailc status`` and the sweep summary, and ``resume=true`` runs it again; the untouched job
    is kept as it was."""
    sweep_args = ["run", "-m", "chapter2", "seed=range(7)", "iterations=1", "T=0.5",
                  "hydra.sweep.dir=S"]  # fmt: skip
    assert ailc(*sweep_args).returncode == 0
    sweep = ailc.cwd / "S"
    for n, tamper in TAMPERED.items():
        tamper(sweep / str(n))
    kept = (sweep / "6" / "traces.h5").stat().st_mtime_ns
    r = ailc("status", str(sweep))
    assert "7 jobs: 0 running, 1 complete, 0 diverged, 0 interrupted, 0 failed, 6 changed" \
        in r.stdout  # fmt: skip
    r = ailc(*sweep_args, "resume=true")
    assert r.returncode == 0, r.stderr
    ran = sorted(int(line[5:].split("]")[0]) for line in r.stdout.splitlines()
                 if line.startswith("[job "))  # fmt: skip
    assert ran == sorted(TAMPERED)
    assert (sweep / "6" / "traces.h5").stat().st_mtime_ns == kept
    r = ailc("status", str(sweep))
    assert "7 jobs: 0 running, 7 complete" in r.stdout
    for n in range(7):
        check_run_folder(sweep / str(n))


@pytest.mark.serial  # a process killed while it runs: alone, on both cores
def test_a_killed_resume_leaves_no_summary_of_other_folders(ailc):
    """The summary goes before a resume changes any job folder: killed with -9 while a job
    reruns, the sweep has no summary for ``ailc table`` or ``load_sweep`` to read as current,
    and both say so in one line."""
    args = ["run", "-m", "chapter2", "seed=0,1", "iterations=3", "dt=1e-5", "hydra.sweep.dir=S"]
    assert ailc(*args).returncode == 0
    sweep = ailc.cwd / "S"
    assert (sweep / "sweep_summary.csv").exists()
    (sweep / "1" / "run.json").unlink()  # job 1 runs again
    proc = subprocess.Popen([str(AILC), *args, "resume=true"], cwd=ailc.cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 60
    while not (sweep / "1" / ".ailc.lock").exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert proc.poll() is None, "the resumed job ended before it could be killed"
    assert not (sweep / "sweep_summary.csv").exists()  # stale while the resume runs: gone
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (sweep / "sweep_summary.csv").exists()
    r = ailc("table", str(sweep))
    assert r.returncode == 2 and "a sweep without its summary" in r.stderr
    with pytest.raises(BadFile, match="a sweep without its summary"):
        load_sweep(sweep)
    r = ailc(*args, "resume=true")  # and a resume finishes it
    assert r.returncode == 0 and (sweep / "sweep_summary.csv").exists()


@pytest.mark.serial  # sweeps and resumes in a row
def test_resume_refuses_what_is_not_this_sweep_and_keeps_duplicate_jobs(ailc):
    """``q=1,1`` is two jobs, and a resume keeps both; a numbered folder of the user's, a job
    folder that is a symbolic link and a single run's folder are refused (exit 2, one line),
    and left as they were."""
    args = ["run", "-m", "chapter2", "q=1,1", "iterations=1", "T=0.5", "hydra.sweep.dir=S"]
    r = ailc(*args)
    assert r.returncode == 0 and r.stdout.count("[job ") == 2
    r = ailc(*args, "resume=true")
    assert r.returncode == 0 and "[job " not in r.stdout  # both kept: nothing reruns
    sweep = ailc.cwd / "S"
    user = sweep / "2024"
    user.mkdir()
    (user / "thesis.tex").write_text("mine")
    r = ailc(*args, "resume=true")
    assert r.returncode == 2 and "2024 is not a job folder of a sweep" in r.stderr
    assert (user / "thesis.tex").read_text() == "mine"
    user.rename(ailc.cwd / "mine")
    (sweep / "1").rename(ailc.cwd / "job1")
    (sweep / "1").symlink_to(ailc.cwd / "job1")
    r = ailc(*args, "resume=true")
    assert r.returncode == 2 and "is a symbolic link" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and (ailc.cwd / "job1" / "run.json").exists()
    assert not (sweep / ".ailc.lock").exists()
    single = ["run", "chapter2", "iterations=1", "T=0.5", "hydra.run.dir=R"]
    assert ailc(*single).returncode == 0
    r = ailc("run", "-m", "chapter2", "q=1,2", "iterations=1", "hydra.sweep.dir=R", "resume=true")
    assert r.returncode == 2 and "holds a single run" in r.stderr
    assert sorted(p.name for p in (ailc.cwd / "R").iterdir() if p.name != ".hydra") == [
        "cli.log",
        "config.yaml",
        "run.json",
        "summary.csv",
        "summary.md",
        "traces.h5",
    ]
    check_run_folder(ailc.cwd / "R")


def _key_in_a_fresh_process(folder, env=None) -> str:
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); "
        "from ailc_cli.components.extension import load, source_key; "
        "print(source_key(load('mine')))"
    )
    return subprocess.run([sys.executable, "-c", code, str(folder)], capture_output=True,
                          text=True, check=True, env={**os.environ, **(env or {})}
                          ).stdout.strip()  # fmt: skip


def test_a_modules_compiled_code_is_keyed_by_its_helpers_and_frozen_globals(tmp_path):
    """numba keys a cached function by its own file and freezes the globals it reads: the key
    of a module of one's own changes with a helper file it imports and with a global it reads
    from the environment, and stays with the same sources and environment."""
    (tmp_path / "helper.py").write_text("SCALE = 2.0\n")
    (tmp_path / "mine.py").write_text("import os\nfrom helper import SCALE\nFORM = '(3.59)'\n"
                                      "GAIN = float(os.environ.get('MY_GAIN', '1'))\n")  # fmt: skip
    key = _key_in_a_fresh_process(tmp_path)
    assert key == _key_in_a_fresh_process(tmp_path) and key.startswith("mine_")
    assert _key_in_a_fresh_process(tmp_path, {"MY_GAIN": "3"}) != key
    (tmp_path / "helper.py").write_text("SCALE = 4.0\n")
    assert _key_in_a_fresh_process(tmp_path) != key


def test_a_modules_key_does_not_depend_on_where_its_folder_is(tmp_path):
    """The same sources at another path (a fresh clone, a cluster's copy) give the same key, so
    the loops compiled from them are found in numba's cache instead of compiled again."""
    keys = []
    for where in ("one", "two/deeper"):
        folder = tmp_path / where
        folder.mkdir(parents=True)
        (folder / "mine.py").write_text("SCALE = 2.0\n")
        keys.append(_key_in_a_fresh_process(folder))
    assert keys[0] == keys[1] and keys[0].startswith("mine_")


def test_the_commit_recorded_is_ailcs_own(tmp_path, ailc):
    """``git_commit`` is ailc's commit in a checkout of ailc, and ``unknown`` for a copy of the
    package inside another repository (a wheel installed in someone's project), whose HEAD
    says nothing about ailc; ``ailc --version`` prints the same identity."""

    other = tmp_path / "project"
    copy = other / "venv" / "site" / "ailc_cli"
    shutil.copytree(ailc_cli.PACKAGE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    git = ["git", "-c", "user.name=x", "-c", "user.email=x@y"]
    subprocess.run([*git, "init", "-q", str(other)], check=True)
    subprocess.run([*git, "-C", str(other), "add", "-A"], check=True)
    subprocess.run([*git, "-C", str(other), "commit", "-qm", "their project"], check=True)
    code = (
        "import sys, ailc_cli; assert ailc_cli.__file__.startswith(sys.argv[1]); "
        "from ailc_cli.records.traces import git_commit; print(git_commit())"
    )  # the copy, not ours
    out = subprocess.run(
        [sys.executable, "-c", code, str(copy)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONPATH": str(copy.parent)},
    ).stdout.strip()
    assert out == "unknown"
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ailc_cli.PACKAGE_DIR,
                          capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    r = ailc("--version")
    assert r.returncode == 0 and r.stdout.startswith(f"ailc {ailc_cli.__version__} (git {head}")


def test_replace_replaces_a_runs_own_files_and_nothing_else(ailc):
    """``hydra.run.dir=.`` in a folder with the user's thesis is refused, with and without
    ``replace=true``, and the thesis stays; so is ``/``. A finished run is replaced as before,
    and a file of the user's put into it since makes it the user's: refused too."""
    (ailc.cwd / "thesis.tex").write_text("mine")
    for extra in ([], ["replace=true"]):
        r = ailc("run", "chapter2", "iterations=1", "T=0.2", "hydra.run.dir=.", *extra)
        assert r.returncode == 2 and "holds files no run wrote (thesis.tex)" in r.stderr
        assert "rerun with replace=true" not in r.stderr
    assert [p.name for p in ailc.cwd.iterdir()] == ["thesis.tex"]
    r = ailc("run", "chapter2", "iterations=1", "hydra.run.dir=/", "replace=true")
    assert r.returncode == 2 and "holds files no run wrote" in r.stderr
    run = ["run", "chapter2", "iterations=1", "T=0.2", "hydra.run.dir=R"]
    assert ailc(*run).returncode == 0
    assert ailc(*run, "replace=true").returncode == 0
    (ailc.cwd / "R" / "notes.txt").write_text("mine too")
    r = ailc(*run, "replace=true")
    assert r.returncode == 2 and "(notes.txt)" in r.stderr
    assert (ailc.cwd / "R" / "notes.txt").read_text() == "mine too"
    assert json.loads((ailc.cwd / "R" / "run.json").read_text())["status"] == "complete"


def test_every_writer_owns_its_folder_and_writes_inside_no_others(ailc):
    """No output goes inside another's: a run into a finished run's folder (by its path or by a
    symbolic link that resolves there), a comparison or a study into a run's folder, a book
    into a folder a live process holds, are refused before anything is simulated (exit 2, one
    line), and the run's folder is left as it was."""
    from ailc_cli.running.folder import take

    run = ailc.cwd / "R"
    assert ailc("run", "chapter2", "iterations=1", "T=0.2", "hydra.run.dir=R").returncode == 0
    before = sorted(p.name for p in run.iterdir())
    (ailc.cwd / "L").symlink_to(run / "new")  # resolves inside R
    for args in (["run", "chapter2", "iterations=1", "hydra.run.dir=R/sub"],
                 ["run", "chapter2", "iterations=1", "hydra.run.dir=L"],
                 ["compare", "chapter3", "laws=[book,p_type]", "iterations=1", "out=R"],
                 ["compare", "chapter3", "laws=[book,p_type]", "iterations=1", "out=R/cmp"],
                 ["tune", "chapter2", "q=interval(0.5,4)", "objective=int_s2", "trials=1",
                  "iterations=1", "out=R/tune"]):  # fmt: skip
        r = ailc(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and "the output of another run" in r.stderr
    assert sorted(p.name for p in run.iterdir()) == before
    check_run_folder(run)
    book = ailc.cwd / "B"
    book.mkdir()
    lock = take(book, "out")  # a live writer of B: this process
    try:
        r = ailc("book", "chapters=[2]", "iterations=1", "out=B")
        assert r.returncode == 2 and "is in use by" in r.stderr
        r = ailc("run", "chapter2", "iterations=1", "hydra.run.dir=B/x")
        assert r.returncode == 2 and "which a running process holds" in r.stderr
    finally:
        lock.release()
    assert [p.name for p in book.iterdir()] == []


LONG = "a" * 300  # one path component over the 255 bytes a file system takes


@pytest.mark.parametrize("args", [
    ["run", "chapter2", "iterations=1", f"hydra.run.dir={LONG}"],
    ["run", "-m", "chapter2", "q=1,2", "iterations=1", f"hydra.sweep.dir=x/{LONG}"],
    ["book", "chapters=[2]", "iterations=1", f"out={LONG}"],
    ["compare", "chapter3", "laws=[book,p_type]", "iterations=1", f"out={LONG}"],
    ["tune", "chapter2", "q=interval(0.5,4)", "objective=int_s2", "trials=1", f"out={LONG}"],
    ["table", LONG], ["plot", LONG], ["status", LONG]])  # fmt: skip
def test_a_folder_name_too_long_is_refused_in_one_line(ailc, args):
    r = ailc(*args)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.startswith("ailc: error: ") and len(r.stderr.strip().splitlines()) == 1
    assert "more than the 255" in r.stderr
    assert list(ailc.cwd.iterdir()) == []


PENDULUM = ["run", "-m", "chapter3", "user=.", "plant=pendulum", "lam=1,2", "iterations=1",
            "T=0.2", "hydra.sweep.dir=S"]  # fmt: skip


@pytest.mark.parametrize(("edit", "told"), [
    (('    """ẋ2 of the delayed pendulum."""\n',
      '    """ẋ2 of the delayed pendulum."""\n    if t == 0.0:\n        raise ValueError("no")\n'),
     "plant.module=pendulum: its code raises in the first step of the job plant=pendulum lam=1 "
     "iterations=1 T=0.2 (ValueError: no)"),
    (("FORM = ", "import sys\nsys.exit(0)\nFORM = "), "it calls sys.exit(0) at its import"),
    (("FORM = ", "import sys\nsys.exit(3)\nFORM = "), "it calls sys.exit(3) at its import"),
    (("FORM = ", "raise KeyboardInterrupt\nFORM = "), "it raised KeyboardInterrupt at its import"),
])  # fmt: skip
def test_a_module_of_ones_own_that_raises_or_exits_is_refused(tmp_path, edit, told):
    """A module whose code raises in its first step (it killed the sweep with the warm-up's
    traceback), or that calls sys.exit() or raises KeyboardInterrupt at its import (exit 0
    having run nothing, exit 3 read as "diverged", an interrupt), is refused like any bad
    input: exit 2, one line, nothing run."""
    from tests.test_extending import _ailc, _example

    folder = _example(tmp_path)
    source = folder / "pendulum.py"
    assert edit[0] in source.read_text()
    source.write_text(source.read_text().replace(*edit, 1))
    r = _ailc(folder, PENDULUM)
    assert r.returncode == 2, r.stderr
    assert told in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (folder / "S").exists()


def test_user_twice_and_a_shadowing_option_are_refused(tmp_path):
    """Two ``user=`` (the first was dropped) and a YAML of one's own with the name of one of
    the package's options (Hydra chose the package's, silently) are refused, naming them."""
    from tests.test_extending import _ailc, _example

    folder = _example(tmp_path)
    r = _ailc(folder, ["run", "chapter3", "user=.", "user=/tmp", "plant=pendulum"])
    assert r.returncode == 2 and "user: given twice (., /tmp)" in r.stderr
    shutil.copy(folder / "plant" / "pendulum.yaml", folder / "plant" / "linear.yaml")
    r = _ailc(folder, ["run", "chapter3", "user=.", "plant=linear", "iterations=1"])
    assert r.returncode == 2 and "has the name of the package's option plant=linear" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_ailc_conf_dir_in_the_environment_changes_nothing(ailc):
    """``AILC_CONF_DIR`` is ailc's own pointer at its configs: a value in the environment (it
    composed nothing: "exp: no option '1'") is overridden."""
    r = ailc("run", "chapter2", "iterations=1", "T=0.2", "hydra.run.dir=R",
             env={"AILC_CONF_DIR": "/nonexistent"})  # fmt: skip
    assert r.returncode == 0, r.stderr
    check_run_folder(ailc.cwd / "R")


def test_numba_disable_jit_and_a_sweep_plotted_without_its_key_are_told(ailc):
    """``NUMBA_DISABLE_JIT=1`` is refused naming the variable (it said "cannot build the closed
    loop"); ``ailc plot SWEEP`` without ``x=`` says how to plot a sweep ("summary.csv:
    missing"); a table that cannot be written says so in one line (a traceback)."""
    r = ailc("run", "chapter2", "iterations=1", env={"NUMBA_DISABLE_JIT": "1"})
    assert r.returncode == 2 and r.stderr.startswith("ailc: error: NUMBA_DISABLE_JIT: ")
    args = ["run", "-m", "chapter2", "seed=0,1", "iterations=1", "T=0.2", "hydra.sweep.dir=S"]
    assert ailc(*args).returncode == 0
    r = ailc("plot", "S")
    assert r.returncode == 2 and "S is a sweep: ailc plot S x=KEY" in r.stderr
    (ailc.cwd / "S" / "0" / "tables").write_text("in the way")
    r = ailc("table", "S/0")
    assert r.returncode == 2 and "cannot write the tables into it" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("command", [["compare", "chapter3", "laws=[book,p_type]"],
                                     ["book", "chapters=[2]"]])  # fmt: skip
def test_an_output_folder_that_cannot_be_made_is_refused_before_simulating(ailc, command):
    """``compare`` made its folder after it had simulated every law (a traceback then): the
    output folder is made and owned first."""
    start = time.monotonic()
    r = ailc(*command, "iterations=1", "out=/proc/ailc-out")
    assert r.returncode == 2 and "out: cannot make the folder /proc/ailc-out" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and time.monotonic() - start < 30


@pytest.mark.serial  # sweeps in a row
def test_a_job_folder_a_killed_resume_left_parked_is_matched_again(ailc):
    """A resume renumbers kept job folders through ``.resume-N``; killed in between, the
    folder is still the job's: the next resume keeps it (it was left behind, and its job ran
    again)."""
    args = ["run", "-m", "chapter2", "q=1,2", "iterations=1", "T=0.3", "hydra.sweep.dir=S"]
    assert ailc(*args).returncode == 0
    sweep = ailc.cwd / "S"
    (sweep / "1").rename(sweep / ".resume-1")  # killed while parked on its way to number 1
    kept = (sweep / ".resume-1" / "run.json").read_bytes()
    r = ailc(*args, "resume=true")
    assert r.returncode == 0 and "[job " not in r.stdout, r.stdout
    assert (sweep / "1" / "run.json").read_bytes() == kept
    assert not (sweep / ".resume-1").exists()
    check_sweep_folder(sweep)


@pytest.mark.parametrize("name", ["chapter2", "chapter3", "chapter5_error", "chapter6", "scalar"])
def test_a_configs_yaml_is_omegaconfs_character_for_character(name):
    """records.yaml_text.to_yaml (libyaml's emitter) writes what OmegaConf.to_yaml writes, for
    an experiment's config (as composed and resolved) and its Hydra node."""
    from omegaconf import OmegaConf

    from ailc_cli.records.yaml_text import to_yaml

    (job,) = check(name, [], multirun=False)
    hydra = OmegaConf.masked_copy(job.with_hydra(), "hydra")
    for node, resolve in ((job.cfg, False), (job.cfg, True), (hydra, False)):
        assert to_yaml(node, resolve) == OmegaConf.to_yaml(node, resolve=resolve)


def test_any_strings_yaml_is_omegaconfs_character_for_character():
    """Keys and values that quote, fold, escape or leave the Basic Multilingual Plane: the same
    text as OmegaConf.to_yaml (through libyaml where both emitters agree, else OmegaConf's)."""
    from hypothesis import given, settings
    from hypothesis import strategies as st
    from omegaconf import OmegaConf

    from ailc_cli.records.yaml_text import to_yaml

    text = st.text(st.characters(blacklist_characters="$\x00"), max_size=200) | st.text(
        " \t\n\r\\:#'\"-abé€", min_size=60, max_size=300
    )  # fmt: skip  (long: folded)
    key = text | st.text("abé€ ", min_size=30, max_size=99)  # long keys, multibyte

    @settings(max_examples=400, deadline=None, derandomize=True)
    @given(key=key, value=text, number=st.floats(allow_nan=False) | st.integers())
    def same(key, value, number):
        cfg = OmegaConf.create({"k": value, key or "e": [value, {"n": number, "z": None}]})
        assert to_yaml(cfg) == OmegaConf.to_yaml(cfg)

    same()
