"""Sweeps through the submitit launchers: local end to end, and SLURM up to the submission
(stand-in ``sbatch``, ``srun`` and ``sacct`` on PATH; ``sbatch`` keeps the job script and then
stops the driver as a preemption would, with SIGTERM)."""

from __future__ import annotations

import csv
import os
import re
import subprocess
import sys
import time
from importlib.util import find_spec
from pathlib import Path

import pytest

from benchmarks.slurm_array import RECIPE, script
from tests.slurm_standin import install

pytestmark = pytest.mark.serial  # processes raced against each other: run alone (make test)

QUICK = ["iterations=2", "dt=2e-3"]


def _rows(sweep):
    with open(sweep / "sweep_summary.csv") as f:
        return list(csv.DictReader(f))


def test_submitit_local_runs_a_sweep_end_to_end(ailc):
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=s",
             "hydra/launcher=submitit_local")  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = _rows(ailc.cwd / "s")
    assert [row["status"] for row in rows] == ["complete", "complete"]
    assert float(rows[0]["int_s2"]) > float(rows[1]["int_s2"])  # q = 2 learns faster
    assert (ailc.cwd / "s" / ".submitit").is_dir()  # the jobs went through submitit
    ran = ailc("run", "chapter2", "q=2", *QUICK, "hydra.run.dir=one")
    assert ran.returncode == 0
    single = (ailc.cwd / "one" / "summary.csv").read_text().splitlines()
    swept = (ailc.cwd / "s" / "1" / "summary.csv").read_text().splitlines()
    wall = single[0].split(",").index("wall_s")
    cut = lambda lines: [ln.split(",")[:wall] for ln in lines]  # noqa: E731
    assert cut(single) == cut(swept)  # the same numbers as the job run alone


def test_submitit_slurm_writes_the_sbatch_lines_asked_for(ailc, tmp_path):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "sbatch").write_text(
        '#!/bin/bash\ncp "${@: -1}" "$SBATCH_CAPTURE"\n'
        'echo "Submitted batch job 4242"\nkill -TERM $PPID\n'
    )
    for tool in ("srun", "sacct"):
        (bin_dir / tool).write_text("#!/bin/bash\nexit 0\n")
    for tool in bin_dir.iterdir():
        tool.chmod(0o755)
    script = tmp_path / "job.sh"
    env = {"PATH": f"{bin_dir}:{os.environ['PATH']}", "SBATCH_CAPTURE": str(script)}
    slurm = ["hydra/launcher=submitit_slurm", "hydra.launcher.partition=short",
             "hydra.launcher.timeout_min=30", "hydra.launcher.cpus_per_task=2"]  # fmt: skip
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=s", *slurm, env=env)
    assert r.returncode == 143, r.stderr  # stopped by the stand-in sbatch, as on preemption
    lines = script.read_text().splitlines()
    for line in ("#SBATCH --partition=short", "#SBATCH --time=30", "#SBATCH --cpus-per-task=2",
                 "#SBATCH --array=0-1%2"):  # fmt: skip
        assert line in lines
    sweep = ailc.cwd / "s"
    assert f"#SBATCH --output={sweep}/.submitit/%A_%a/%A_%a_0_log.out" in lines  # absolute
    assert [row["status"] for row in _rows(sweep)] == ["not run", "not run"]


RAY_EXTRA = find_spec("hydra_plugins.hydra_ray_launcher") is not None


@pytest.mark.skipif(RAY_EXTRA, reason="the ray extra is installed: benchmarks/ray_sweep.py")
def test_the_ray_launcher_without_its_extra_is_refused_with_the_line_that_installs_it(ailc):
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=s", "hydra/launcher=ray")
    assert r.returncode == 2
    assert r.stderr.startswith("ailc: error: hydra/launcher: no option 'ray' for chapter2")
    assert "pip install -e '.[ray]'" in r.stderr and len(r.stderr.splitlines()) == 1
    assert not (ailc.cwd / "s").exists()


def test_submitit_local_runs_a_chunk_of_jobs_in_each_task(ailc):
    r = ailc("run", "-m", "chapter2", "q=1,2,4", *QUICK, "hydra.sweep.dir=s",
             "hydra/launcher=submitit_local", "hydra.launcher.jobs_per_task=2")  # fmt: skip
    assert r.returncode == 0, r.stderr
    sweep = ailc.cwd / "s"
    assert [row["status"] for row in _rows(sweep)] == ["complete"] * 3
    tasks = [p for p in (sweep / ".submitit").iterdir() if p.name != "%j"]
    assert len(tasks) == 2  # jobs 0 and 1 in one task, job 2 in the other
    ran = sorted(re.findall(r"^\[job (\d+)\]", (t / f"{t.name}_0_log.out").read_text(), re.M)
                 for t in tasks)  # fmt: skip
    assert ran == [["0", "1"], ["2"]]


def test_submitit_slurm_runs_its_array_tasks_on_the_stand_in(ailc, tmp_path):
    env = install(tmp_path / "bin")
    swept = ["q=1,2", "seed=0,1,2", *QUICK]
    r = ailc("run", "-m", "chapter2", *swept, "hydra.sweep.dir=s",
             "hydra/launcher=submitit_slurm", "hydra.launcher.jobs_per_task=4",
             env=env)  # fmt: skip
    assert r.returncode == 0, r.stderr
    submitit = ailc.cwd / "s" / ".submitit"
    tasks = sorted(p.name for p in submitit.iterdir() if p.is_dir() and "_" in p.name)
    assert [t.rsplit("_", 1)[1] for t in tasks] == ["0", "1"]  # 6 jobs: 4 and 2 per task
    r = ailc("run", "-m", "chapter2", *swept, "hydra.sweep.dir=a")  # hydra/launcher=ailc
    assert r.returncode == 0, r.stderr
    slurm, local = _rows(ailc.cwd / "s"), _rows(ailc.cwd / "a")
    assert [row["status"] for row in slurm] == ["complete"] * 6
    drop = lambda rows: [{k: v for k, v in row.items() if k != "wall_s"} for row in rows]  # noqa: E731
    assert drop(slurm) == drop(local)  # the same jobs, the same numbers


def test_a_negative_jobs_per_task_is_refused_before_anything_runs(ailc):
    r = ailc("run", "-m", "chapter2", "q=1,2", "hydra.sweep.dir=s",
             "hydra/launcher=submitit_local", "hydra.launcher.jobs_per_task=-1")  # fmt: skip
    assert r.returncode == 2
    assert r.stderr.strip().startswith("ailc: error: hydra.launcher.jobs_per_task: expected 0")
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (ailc.cwd / "s").exists()


def test_the_job_array_recipe_runs_on_the_stand_in_as_docs_cluster_shows_it(ailc, tmp_path):
    docs = (Path(__file__).parent.parent / "docs" / "cluster.md").read_text()
    assert f"```bash\n{script(**RECIPE)}```" in docs
    env = install(tmp_path / "bin")
    ailc_bin = str(Path(sys.executable).parent / "ailc")
    (ailc.cwd / "array.sh").write_text(script(2, 1, 2, 1, ailc_bin, str(ailc.cwd / "array")))
    r = ailc("run", "-m", "chapter2", "q=0.5,1,2,4", "seed=range(2)", "x0=[0.2,1.3]", "T=2",
             "iterations=2", "save=metrics", "hydra.sweep.dir=one")  # fmt: skip
    assert r.returncode == 0, r.stderr
    out = subprocess.run(["sbatch", "array.sh"], cwd=ailc.cwd, env={**os.environ, **env},
                         capture_output=True, text=True, timeout=60)  # fmt: skip
    assert out.stdout.startswith("Submitted batch job"), out.stderr
    parts = [ailc.cwd / "array" / f"part_{i}" for i in range(2)]
    deadline = time.monotonic() + 240
    while not all((p / "sweep_summary.csv").exists() for p in parts):
        assert time.monotonic() < deadline, [p.name for p in (ailc.cwd / "array").iterdir()]
        time.sleep(0.2)
    by_job = lambda rows: {(r["q"], r["seed"]): r["int_s2"] for r in rows}  # noqa: E731
    array = {k: v for p in parts for k, v in by_job(_rows(p)).items()}
    assert array == by_job(_rows(ailc.cwd / "one"))  # 8 jobs, in two parts of 4
    assert all(row["status"] == "complete" for p in parts for row in _rows(p))
