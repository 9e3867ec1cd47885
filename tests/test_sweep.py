"""ailc's own sweep path (``hydra/launcher=ailc``, the default of ``-m``): each job composed once,
by ``ailc run``'s check, and that config the one run; one progress bar in a terminal."""

from __future__ import annotations

import copy
import io
import os
import pty
import re
import subprocess
from pathlib import Path

import pytest
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.types import RunMode
from omegaconf import OmegaConf

from ailc_cli.config import jobs as jobs_module
from ailc_cli.config.checks import CONF_DIR
from ailc_cli.config.jobs import JOB_NAME, check, run_config, sweep_jobs, task_overrides
from ailc_cli.running import app
from hydra_plugins.ailc_launcher import ailc_launcher
from tests.conftest import AILC

pytestmark = pytest.mark.serial  # processes raced against each other: run alone (make test)

FAULTS = str(Path(__file__).parent / "faults")


def test_a_handed_over_job_is_the_config_hydra_composes(tmp_path) -> None:
    """Each job of a sweep over a value and a group, as ``ailc run -m`` checked it and hands it
    to the launcher, equals (Hydra node included) what Hydra's ``load_sweep_config`` composes."""
    os.environ.setdefault("AILC_CONF_DIR", str(CONF_DIR))
    overrides = ["q=0.5,2", "exp='1','2'", "iterations=2", "hydra.job.chdir=false",
                 f"hydra.sweep.dir={tmp_path}"]  # fmt: skip
    checked = check("chapter2", overrides, multirun=True)
    jobs = sweep_jobs(overrides)
    assert len(checked) == len(jobs) == 4
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        hydra = GlobalHydra.instance().hydra
        master = hydra.compose_config("chapter2", overrides, run_mode=RunMode.MULTIRUN)
        owned = copy.deepcopy(master)  # a worker's own, lending its node to job after job
        try:
            for idx, (job, one) in enumerate(zip(jobs, checked, strict=True)):
                assert task_overrides(one.overrides) == job
                jobs_module.hand_over({tuple(job): (one.recipe, one.base.hydra.runtime.choices)})
                handed = ailc_launcher.job_config(owned, hydra.config_loader, job, idx)
                jobs_module.hand_over({})
                composed = ailc_launcher.job_config(master, hydra.config_loader, job, idx)
                lent = owned._get_node("hydra")  # the two paths were taken:
                assert handed._get_node("hydra") is lent  # the master's node lent to the job
                assert composed._get_node("hydra") is not master._get_node("hydra")
                assert OmegaConf.to_container(handed) == OmegaConf.to_container(composed)
                assert handed.hydra.overrides.task == job
        finally:
            jobs_module.hand_over({})


@pytest.mark.parametrize(("extra", "name"), [([], JOB_NAME), (["hydra.job.name=mine"], "mine")])
def test_a_single_run_is_the_config_hydra_composes(tmp_path, extra, name) -> None:
    """A single run's config as ``ailc run`` checked it and runs it (``run_config``, Hydra node
    included) equals what Hydra's ``run`` (``hydra.main``'s, task JOB_NAME) composes for the same
    overrides; a job name given keeps its place, as in Hydra."""
    os.environ.setdefault("AILC_CONF_DIR", str(CONF_DIR))
    folder = str(tmp_path / "run")
    overrides = ["plant=linear", "q=0.5", "iterations=2", "+hydra.job.env_set.AILC_X=1",
                 "hydra.job.config.override_dirname.kv_sep=:", *extra,
                 f"hydra.run.dir='{folder}'"]  # fmt: skip
    (job,) = check("chapter2", overrides, multirun=False)
    ours = run_config(job, overrides, folder)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name=JOB_NAME):
        hydra = GlobalHydra.instance().hydra
        theirs = hydra.compose_config("chapter2", [*overrides, "hydra.mode=RUN"],
                                      run_mode=RunMode.RUN)  # fmt: skip
    assert OmegaConf.to_container(ours) == OmegaConf.to_container(theirs)
    assert ours.hydra.job.override_dirname == "iterations:2,plant:linear,q:0.5"
    assert ours.hydra.job.name == name


def test_a_single_run_composes_its_config_once(tmp_path, monkeypatch) -> None:
    """``ailc run`` composes a single run once (its check), not three times (``hydra.main``
    composes once more to read the mode and once to run), and its folder holds Hydra's files."""
    from hydra._internal.hydra import Hydra

    from ailc_cli.cli.commands import main

    calls = []
    compose = Hydra.compose_config

    def counted(self, *args, **kwargs):
        calls.append(args)
        return compose(self, *args, **kwargs)

    monkeypatch.setattr(Hydra, "compose_config", counted)
    folder = tmp_path / "run"
    with pytest.raises(SystemExit) as done:
        main(["run", "chapter2", "iterations=1", "dt=2e-3", f"hydra.run.dir={folder}"])
    assert done.value.code == 0
    assert len(calls) == 1
    hydra = OmegaConf.load(folder / ".hydra" / "hydra.yaml").hydra
    assert list(hydra.overrides.task) == ["iterations=1", "dt=2e-3"]
    assert list(hydra.overrides.hydra) == [f"hydra.run.dir='{folder}'", "hydra.mode=RUN"]
    assert (folder / "cli.log").exists() and (folder / "summary.csv").exists()


def test_a_sweep_composes_its_base_once_and_hydra_its_master_once(tmp_path, monkeypatch) -> None:
    """``ailc run -m`` composes a sweep's experiment twice: its check (once per group choice)
    and Hydra's master config of the multirun, not a third time to read ``hydra.mode`` as
    ``hydra.main`` does; Hydra adds ``hydra.mode=MULTIRUN`` as it would, and each job logs to
    ``cli.log`` as a single run does."""
    from hydra._internal.hydra import Hydra

    from ailc_cli.cli.commands import main

    calls = []
    compose = Hydra.compose_config

    def counted(self, *args, **kwargs):
        calls.append(kwargs.get("run_mode"))
        return compose(self, *args, **kwargs)

    monkeypatch.setattr(Hydra, "compose_config", counted)
    folder = tmp_path / "sweep"
    with pytest.raises(SystemExit) as done:
        main(["run", "-m", "chapter2", "q=1,2", "iterations=1", "dt=2e-3", "T=1",
              f"hydra.sweep.dir={folder}"])  # fmt: skip
    assert done.value.code == 0
    assert calls == [RunMode.RUN, RunMode.MULTIRUN]
    for job in ("0", "1"):
        hydra = OmegaConf.load(folder / job / ".hydra" / "hydra.yaml").hydra
        assert list(hydra.overrides.hydra) == [f"hydra.sweep.dir='{folder}'", "hydra.mode=MULTIRUN"]
        assert hydra.mode == "MULTIRUN" and hydra.job.name == JOB_NAME
        assert (folder / job / "cli.log").exists() and (folder / job / "summary.csv").exists()


def _in_terminal(args: list[str], cwd: Path, env: dict) -> tuple[int, str]:
    """Run ``ailc ARGS`` with its stdout and stderr on a pseudo-terminal; (exit code, output)."""
    controller, terminal = pty.openpty()
    env = dict(os.environ, COLUMNS="150", TERM="xterm", **env)
    process = subprocess.Popen([str(AILC), *args], cwd=cwd, stdout=terminal, stderr=terminal,
                               env=env)  # fmt: skip
    os.close(terminal)
    chunks = []
    while True:
        try:
            chunk = os.read(controller, 65536)
        except OSError:  # the terminal closed: every process on it ended
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(controller)
    return process.wait(timeout=300), b"".join(chunks).decode(errors="replace")


def test_a_sweep_in_a_terminal_shows_one_bar_over_its_jobs(tmp_path) -> None:
    """Four jobs, one failing (an injected crash): the bar ends at 4/4 with 1 failed, and each
    job's line is printed once, above it."""
    path = os.pathsep.join(p for p in (FAULTS, os.environ.get("PYTHONPATH")) if p)
    code, out = _in_terminal(["run", "-m", "chapter2", "q=0.5,1,2,4", "iterations=2",
                              "save=metrics", "hydra.sweep.dir=sweep"],
                             tmp_path, {"PYTHONPATH": path, "AILC_FAULT": "crash:q:2"})  # fmt: skip
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", out)  # without the terminal's control codes
    assert code == 1, text
    assert re.search(r"sweep .*4/4 1 failed", text), text
    for q, status in (("0.5", "complete"), ("1", "complete"), ("2", "failed"), ("4", "complete")):
        lines = [line for line in text.splitlines() if re.search(rf"\] q={q} .*: {status}", line)]
        assert len(lines) == 1, text


def test_a_sweep_outside_a_terminal_prints_its_progress_among_its_jobs_lines(ailc) -> None:
    """Piped (a log, SLURM's output file), a sweep says every ``progress_every`` seconds how
    many of its jobs are done and failed; here after every job, one failing (injected)."""
    path = os.pathsep.join(p for p in (FAULTS, os.environ.get("PYTHONPATH")) if p)
    r = ailc("run", "-m", "chapter2", "q=0.5,1,2", "iterations=2", "dt=2e-3", "save=metrics",
             "hydra.launcher.progress_every=0", "hydra.launcher.n_jobs=1", "hydra.sweep.dir=s",
             env={"PYTHONPATH": path, "AILC_FAULT": "crash:q:1"})  # fmt: skip
    assert r.returncode == 1, r.stderr
    told = re.findall(r"^\[sweep\] (\d+)/3 jobs done, (\d+) failed, \d+ s, \S+ s left$",
                      r.stdout, re.M)  # fmt: skip
    assert told == [("1", "0"), ("2", "1"), ("3", "1")], r.stdout
    lines = r.stdout.splitlines()
    job0 = next(i for i, ln in enumerate(lines) if ln.startswith("[job 0]"))
    first = next(i for i, ln in enumerate(lines) if ln.startswith("[sweep] 1/3"))
    assert job0 < first  # the job's own line, then the count that includes it


def test_each_job_of_a_sweep_records_what_the_config_run_alone_records(ailc) -> None:
    """The default ``-m`` path, ``save=metrics``: every job's config.yaml and summary.csv (its
    wall times aside) are those of the same overrides run alone."""
    common = ["x0=[0.2,1.3]", "iterations=3", "save=metrics"]
    r = ailc("run", "-m", "chapter2", "q=0.5,4", *common, "hydra.sweep.dir=s")
    assert r.returncode == 0, r.stderr
    for job, q in enumerate(("0.5", "4")):
        alone = ailc("run", "chapter2", f"q={q}", *common, f"hydra.run.dir=one{job}")
        assert alone.returncode == 0, alone.stderr
        single, swept = ailc.cwd / f"one{job}", ailc.cwd / "s" / str(job)
        assert (single / "config.yaml").read_text() == (swept / "config.yaml").read_text()
        lines = [(f / "summary.csv").read_text().splitlines() for f in (single, swept)]
        wall = lines[0][0].split(",").index("wall_s")
        cut = [[line.split(",")[:wall] + line.split(",")[wall + 1 :] for line in f] for f in lines]
        assert len(cut[0]) == 4 and cut[0] == cut[1]


def test_a_jobs_line_reaches_the_shared_stream_in_one_write() -> None:
    """Unbuffered (``PYTHONUNBUFFERED``, as in CI), ``print`` writes a line and its newline
    apart, and two jobs' lines joined into one (a job then missed from the output)."""
    raw = io.FileIO(os.devnull, "w")
    writes = []
    real = raw.write
    raw.write = lambda b: writes.append(bytes(b)) or real(b)
    stream = io.TextIOWrapper(raw, write_through=True)  # as python -u makes sys.stdout
    app._say("[job 1] q=4: complete -> s/1", stream)
    stream.close()
    assert writes == [b"[job 1] q=4: complete -> s/1\n"]
