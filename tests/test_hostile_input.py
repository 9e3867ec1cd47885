"""Hostile input (issue 12): values that cannot mean anything, broken overrides, a bad book
command line and corrupt run files are refused with exit 2 and one line naming the key or the
file, before anything is simulated or written."""

from __future__ import annotations

import shutil
import subprocess

import h5py
import pytest

from tests.conftest import run_ailc

FIVE_THOUSAND_DIGITS = "q=" + "1" * 5000


def _refused(r: subprocess.CompletedProcess, start: str, cwd) -> str:
    """Exit 2, exactly one stderr line starting ``ailc: error: <start>``, nothing written."""
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ailc: error: {start}"), r.stderr
    assert "Traceback" not in r.stderr
    assert not (cwd / "outputs").exists()
    return lines[0]


@pytest.mark.parametrize(
    ("name", "args", "message"),
    [
        # nan / inf anywhere a number is: one rule, the full dotted key path
        ("chapter2", ["q=nan"], "q: expected a finite number, got nan"),
        ("chapter2", ["K1=inf"], "K1: expected a finite number, got inf"),
        ("chapter2", ["x0=[0,-inf]"], "x0[1]: expected a finite number, got -inf"),
        ("chapter2", ["x0_interval=[[nan,0.5],[0.5,1.5]]"], "x0_interval[0][0]: expected a"),
        ("chapter2", ["plant.g0=-inf"], "plant.g0: expected a finite number"),
        ("chapter2", ["exp=2", "reference.omega=[1,nan]"], "reference.omega[1]: expected a fin"),
        ("chapter2", ["q=.nan"], "q: expected a number, got '.nan'"),
        ("chapter6", ["observer.Q=[0.001,0.002,inf,0.004]"], "observer.Q[2]: expected a fin"),
        ("chapter2", ["q=" + "1" * 400], "q: expected a finite number, got an integer of 400"),
        # delays τ(t) ≥ 0 for all t
        ("chapter2", ["plant.tau_amp=-0.1"], "plant.tau_amp: a delay must be ≥ 0 for all t"),
        ("chapter3", ["plant.tau2.cos=-1.5"], "plant.tau2.cos: a delay must be ≥ 0"),
        ("chapter5", ["plant.tau1_amp=-1"], "plant.tau1_amp: a delay must be ≥ 0"),
        ("chapter6", ["plant.tau1.sign=2"], "plant.tau1.sign: a delay must be ≥ 0"),
        # lists indexed by position
        ("chapter2", ["exp=2", "reference.omega=[1]"], "reference.omega: expected 2 entries"),
        ("chapter2", ["reference.amplitude=[1,1]"], "reference.amplitude: expected 1 entries"),
        ("chapter6", ["reference.channel=[0,2]"], "reference.channel: expected entries in"),
        (
            "chapter2",
            ["reference.amplitude=[]", "reference.omega=[]", "reference.phase=[]"],
            "reference.amplitude: expected at least one term of y_d",
        ),
        ("scalar", ["plant.xi=cubic"], "plant.xi: expected 'x2' or 'x_sin_x', got 'cubic'"),
        ("chapter2", ["x0_interval=[[0,1]]"], "x0_interval: expected 2 entries"),
        ("chapter5_error", ["K_c=[1,2,3]"], "K_c: expected"),
        # the seed is an HDF5 int64 attribute
        ("chapter2", ["seed=9223372036854775808"], "seed: expected a whole number in [0, 2**63"),
        ("chapter2", ["seed=-1"], "seed: expected a whole number in [0, 2**63"),
        # no key added or deleted outside hydra
        ("chapter2", ["+newkey=1"], "newkey: unknown key"),
        ("chapter3", ["++nn.xi.foo=1"], "nn.xi.foo: unknown key"),
        ("chapter2", ["~q"], "q: deleting a key is refused"),
        ("chapter2", ["~law"], "law: deleting a key is refused"),
        ("chapter2", ["+q=2"], "q: already a key of chapter2"),
        # an observer LMI without a solution is found before the run
        (
            "chapter5",
            ["observer.gain=lmi", "observer.lam=0.01"],
            "observer.gain: lmi: the LMI (5.11)",
        ),
        (
            "chapter6",
            ["observer.gain=lmi", "observer.D2=1000"],
            "observer.gain: lmi: the LMI (6.10)",
        ),
        ("chapter5_error", ["observer.K_o=[6]"], "observer.K_o: expected 2 entries"),
        # a Q-filter cutoff at or above the Nyquist frequency π/dt (a digital filter needs Wn < 1)
        (
            "chapter5_error",
            ["variant=corrected", "qfilter.cutoff=5000"],
            "qfilter.cutoff: expected a cutoff below the Nyquist frequency π/dt = 3141.59 rad/s",
        ),
        ("chapter3", ["law=filtered", "dt=2e-3", "qfilter.cutoff=1571"], "qfilter.cutoff: exp"),
        # overrides the parser refuses are named as typed
        ("chapter2", ["q=[1,2"], "q=[1,2: cannot parse this override (no viable alternative"),
        ("chapter2", ["=1"], "=1: cannot parse this override (no key before '=')"),
        ("chapter2", ["qé=1"], "qé=1: cannot parse this override (unexpected character 'é'"),
        ("chapter2", [FIVE_THOUSAND_DIGITS], "q=11111111"),
        ("chapter2", ["q=${oops}"], "q: cannot resolve '${oops}'"),
    ],
)
def test_meaningless_values_are_refused_before_anything_runs(ailc, name, args, message):
    line = _refused(ailc("run", name, *args), message, ailc.cwd)
    if args == [FIVE_THOUSAND_DIGITS]:
        assert "(5002 characters): cannot parse this override" in line and len(line) < 300


@pytest.mark.parametrize(
    ("args", "key"),
    [
        # every q of the first 600 jobs is 1: the bad value is in job 601
        (["q=1,-1", "seed=range(0,600)"], "q: expected"),
        # each value passes with the other key at its first value; only the pair fails
        (["T=10,9.999", "dt=1e-3,2.5e-3", "seed=range(0,130)"], "dt: expected a step"),
    ],
)
def test_every_value_of_a_large_sweep_is_checked_before_any_job(ailc, args, key):
    _refused(ailc("run", "-m", "chapter2", *args), key, ailc.cwd)


def test_a_job_is_the_hydra_composition_applied_once(monkeypatch):
    """check's fast path (the group choices composed once, then Hydra's override step on a
    copy of the task part) gives the config that Hydra composes for the job."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from ailc_cli.config.checks import CONF_DIR
    from ailc_cli.config.jobs import check

    monkeypatch.setenv("AILC_CONF_DIR", str(CONF_DIR))
    job = ["variant=corrected", "exp='2'", "q1=3", "observer.Q=[1,2]", "nn.xi={width: 3}"]
    (checked,) = check("chapter5", job, multirun=False)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        full = compose("chapter5", overrides=job)
    assert OmegaConf.to_yaml(checked.cfg) == OmegaConf.to_yaml(full)
    assert checked.base.hydra.runtime.choices.variant == "corrected"


# sweeps whose jobs pass, and sweeps with a bad job (a range, a type, a non-finite number, a
# list's length, a pair of keys, a component's key, a law choice beside a value) after good ones
CHECKED_SWEEPS = [
    ("chapter2", ["q=0.5,2", "exp='1','2'", "seed=range(3)", "x0=[0.2,1.3]", "T=2"]),
    ("chapter2", ["q=1,2,-1", "seed=0,1"]),
    ("chapter2", ["seed=0,1", "iterations=2,abc"]),
    ("chapter2", ["q=1,2", "x0=[0.2,1.3],[0.2,nan]"]),
    ("chapter2", ["T=10,9.999", "dt=1e-3,2.5e-3"]),
    ("chapter2", ["x0=[0.2,1.3],[0.2,1.3,4]", "q=1,2"]),
    ("chapter2", ["q=1,2", "plant.tau_amp=0.1,-5"]),
    ("chapter3", ["law=aillc_ch3,adaptive_ch3", "q1=1,2,-3"]),
    ("chapter5", ["variant=book,corrected", "observer.Q=[1,2],[1,2,3]"]),
    ("chapter4", ["seed=range(4)", "rand=0.5,uniform,nan"]),
    ("chapter2", ["x0=[0.2,1.3]", "T=2", "iterations=2", "q=1,2,-1"]),  # fixed keys, then a bad q
    ("chapter2", ["T=3", "save=metrics", "dt=0.001,0.7"]),  # a job's dt that does not divide T
    ("chapter2", ["x0=[0.2,1.3]", "x0.0=0.5,0.7", "seed=1,2"]),  # a fixed key holds a swept one
]


@pytest.mark.parametrize(("name", "args"), CHECKED_SWEEPS)
def test_a_sweeps_checks_of_the_keys_it_changes_are_the_full_checks(monkeypatch, name, args):
    """check looks at the keys a job's value overrides change alone (where its base passed
    whole): every sweep gives the same jobs, or the same first refusal, as checking every key
    of every job."""
    from omegaconf import OmegaConf

    from ailc_cli.config import jobs
    from ailc_cli.config.checks import CONF_DIR
    from ailc_cli.errors import ConfigError

    monkeypatch.setenv("AILC_CONF_DIR", str(CONF_DIR))

    def outcome():
        try:
            return [(job.overrides, OmegaConf.to_yaml(job.cfg))
                    for job in jobs.check(name, args, multirun=True)]  # fmt: skip
        except ConfigError as exc:
            return str(exc)

    calls = []
    passes = jobs._passes
    monkeypatch.setattr(jobs, "_passes", lambda *a: calls.append(passes(*a)) or calls[-1])
    restricted = outcome()
    assert calls and all(calls)  # every base passed whole: the restricted checks ran
    monkeypatch.setattr(jobs, "_passes", lambda *a: False)
    assert restricted == outcome()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["jobs=0"], "jobs: expected a whole number ≥ 1"),
        (["jobs=1.5"], "jobs: expected a whole number ≥ 1"),
        (["chapters=[2,9]"], "chapters: expected some of ['2', '3', '4', '5', '6']"),
        (["out=a_file"], "out: a_file exists and is not a folder"),
        (["chapters=[2]", "q=-1"], "q: expected a finite number ≥ 0, got -1 (in experiment"),
        (["chapters=[2]", "foo=1"], "foo: unknown key for chapter2"),
        (["user=."], "user: ailc book runs the book's own experiments"),
    ],
)
def test_book_arguments_are_checked_before_the_book_starts(ailc, args, message):
    (ailc.cwd / "a_file").write_text("")
    _refused(ailc("book", *args), message, ailc.cwd)


@pytest.mark.parametrize(("arg", "key"), [("D2=nan", "D2: expected a finite number"),
                                          ("lam=inf", "lam: expected a finite number"),
                                          ("foo=1", "foo: expected an option")])  # fmt: skip
def test_lmi_options_are_finite(ailc, arg, key):
    _refused(ailc("lmi", "chapter6", arg), key, ailc.cwd)


def test_run_help(ailc):
    for flag in ("--help", "-h"):
        r = ailc("run", flag)
        assert r.returncode == 0 and r.stdout.startswith("usage: ailc run NAME"), r.stderr
    r = ailc("run", "chapter2", "--help")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "usage: ailc run chapter2 [-m] [key=value ...]"
    q = next(ln for ln in lines if ln.strip().startswith("q = "))
    assert "q = 1.0" in q and "learning gain q > 0" in q  # conf/law/aillc_ch2.yaml
    tau = next(ln for ln in lines if "plant.tau_amp = 0.5" in ln)
    assert "τ(t) = 0.5 (1 + sin t)" in tau  # conf/plant/chapter2.yaml
    assert any(ln.split() == ["exp", "=", "1", "options:", "1,", "2,", "3"] for ln in lines)
    r = ailc("run", "chapter2", "law=p_type", "-h")
    assert r.returncode == 0 and any("q = 0.8" in ln for ln in r.stdout.splitlines())
    assert not (ailc.cwd / "outputs").exists()


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """One short run of chapter 2, to be corrupted by the tests."""
    cwd = tmp_path_factory.mktemp("run")
    r = run_ailc(["run", "chapter2", "iterations=2", "T=1", "dt=2e-3"], cwd)
    assert r.returncode == 0, r.stderr
    (folder,) = (cwd / "outputs" / "runs").iterdir()
    return folder


def _truncate(path, size):
    with open(path, "r+b") as f:
        f.truncate(size)


def _h5_without_attributes(path):
    path.unlink()
    h5py.File(path, "w").close()


CORRUPT = {
    "empty traces.h5": ("traces.h5", lambda p: _truncate(p, 0), "empty file"),
    "truncated traces.h5": ("traces.h5", lambda p: _truncate(p, p.stat().st_size // 2),
                            "not a readable HDF5 file (truncated file"),
    "text as traces.h5": ("traces.h5", lambda p: p.write_text("not hdf5\n"),
                          "not a readable HDF5 file (file signature not found)"),
    "HDF5 of no run": ("traces.h5", _h5_without_attributes, "not the traces of a run"),
    "empty summary.csv": ("summary.csv", lambda p: p.write_text(""), "empty file"),
    "header-only summary.csv": ("summary.csv", lambda p: p.write_text(
        p.read_text().splitlines()[0] + "\n"), "a header but no rows"),
    "truncated summary.csv": ("summary.csv", lambda p: _truncate(p, p.stat().st_size - 5),
                              "truncated (its last line is unfinished)"),
    "short row in summary.csv": ("summary.csv", lambda p: p.write_text(
        "\n".join(p.read_text().splitlines()[:2] + ["3,0.5"]) + "\n"), "line 3 has 2 fields"),
}  # fmt: skip


@pytest.mark.parametrize(
    ("command", "case"),
    [("plot", case) for case in CORRUPT]
    + [("table", case) for case in CORRUPT if CORRUPT[case][0] == "summary.csv"],
)
def test_corrupt_run_files_are_named(ailc, run_folder, command, case):
    name, corrupt, message = CORRUPT[case]
    folder = ailc.cwd / "run"
    shutil.copytree(run_folder, folder, ignore=shutil.ignore_patterns("figures", "tables"))
    corrupt(folder / name)
    r = ailc(command, str(folder))
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    (line,) = r.stderr.strip().splitlines()
    assert line.startswith(f"ailc: error: {folder / name}: {message}"), line
    assert not (folder / "figures").exists() and not (folder / "tables").exists()


def test_corrupt_sweep_summary_is_named(ailc, run_folder):
    folder = ailc.cwd / "sweep"
    folder.mkdir()
    rows = (run_folder / "summary.csv").read_text().splitlines()
    (folder / "sweep_summary.csv").write_text(rows[0] + "\n" + rows[1][:10])
    r = ailc("table", str(folder))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f"ailc: error: {folder / 'sweep_summary.csv'}: truncated " \
                               "(its last line is unfinished)"  # fmt: skip
