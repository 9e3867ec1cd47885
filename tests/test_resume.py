"""Resuming a sweep (``resume=true``) and ``ailc status``."""

from __future__ import annotations

import csv
import json
import socket
import subprocess

import pytest
import yaml

from ailc_cli.running.folder import take
from tests.promises import check_run_folder

pytestmark = pytest.mark.serial  # processes raced against each other: run alone (make test)

QUICK = ["iterations=2", "dt=2e-3"]


def _rows(sweep):
    with open(sweep / "sweep_summary.csv") as f:
        return list(csv.DictReader(f))


def _fingerprint(folder):
    """What must stay untouched in a kept job folder: every file's bytes and inode (but Hydra's
    record of the job's number, which a renumbered job's folder updates)."""
    return {p.relative_to(folder): (p.stat().st_ino, p.read_bytes())
            for p in sorted(folder.rglob("*"))
            if p.is_file() and p.relative_to(folder).as_posix() != ".hydra/hydra.yaml"}  # fmt: skip


def test_resume_runs_only_the_jobs_that_are_not_complete(ailc):
    assert ailc("run", "-m", "chapter2", "q=1,2,4,8", *QUICK, "hydra.sweep.dir=s").returncode == 0
    sweep = ailc.cwd / "s"
    (sweep / "1" / "run.json").unlink()  # killed after its traces: not complete
    (sweep / "1" / "traces.h5").rename(sweep / "1" / "traces.h5.part")
    record = json.loads((sweep / "2" / "run.json").read_text())
    (sweep / "2" / "run.json").write_text(json.dumps({**record, "status": "failed"}))
    (sweep / "3" / "config.yaml").write_text("q: 99\n")  # another config: runs again
    kept = _fingerprint(sweep / "0")
    r = ailc("status", str(sweep))  # job 3's run.json says complete, its config.yaml changed
    assert r.returncode == 0
    assert ("4 jobs: 0 running, 1 complete, 0 diverged, 0 interrupted, 2 failed, 1 changed, "
            "0 not started") in r.stdout  # fmt: skip
    # the same sweep in another order, with one job more: matched by overrides, not numbers
    r = ailc("run", "-m", "chapter2", "q=8,4,2,1,16", *QUICK, "hydra.sweep.dir=s", "resume=true")
    assert r.returncode == 0, r.stderr
    ran = sorted(line.split("]")[0] + "]" for line in r.stdout.splitlines()
                 if line.startswith("[job"))  # fmt: skip
    assert ran == ["[job 0]", "[job 1]", "[job 2]", "[job 4]"]  # q=8, 4, 2 and the new 16
    assert _fingerprint(sweep / "3") == kept  # q=1: kept untouched, renumbered 0 -> 3
    told = yaml.safe_load((sweep / "3" / ".hydra" / "hydra.yaml").read_text())["hydra"]["job"]
    assert told["num"] == 3 and str(told["id"]) == "3"
    rows = _rows(sweep)
    assert [row["overrides"].split()[0] for row in rows] == ["q=8", "q=4", "q=2", "q=1", "q=16"]
    assert all(row["status"] == "complete" for row in rows)
    s2 = [float(row["int_s2"]) for row in rows]
    assert s2[4] < s2[0] < s2[1] < s2[2] < s2[3]  # a larger q learns faster
    for job in range(5):
        check_run_folder(sweep / str(job))
    r = ailc("status", str(sweep))
    assert "5 jobs: 0 running, 5 complete" in r.stdout and "0 not started" in r.stdout
    # nothing left to do: nothing runs, nothing changes
    before = {n: _fingerprint(sweep / str(n)) for n in range(5)}
    r = ailc("run", "-m", "chapter2", "q=8,4,2,1,16", *QUICK, "hydra.sweep.dir=s", "resume=true")
    assert r.returncode == 0 and "[job" not in r.stdout
    assert {n: _fingerprint(sweep / str(n)) for n in range(5)} == before


def test_resume_takes_over_dead_locks_and_refuses_live_ones_and_other_sweeps(ailc):
    assert ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=s").returncode == 0
    sweep = ailc.cwd / "s"
    dead = subprocess.Popen(["true"])
    dead.wait()
    (sweep / "1" / "run.json").unlink()
    lock = {"host": socket.gethostname(), "pid": dead.pid, "start": "1"}
    (sweep / "1" / ".ailc.lock").write_text(json.dumps(lock))
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=s", "resume=true")
    assert r.returncode == 0, r.stderr
    assert [row["status"] for row in _rows(sweep)] == ["complete", "complete"]
    held = take(sweep / "1", "test")  # this test process holds job 1's folder
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=s", "resume=true")
    assert r.returncode == 2 and "is in use by a running process" in r.stderr
    held.release()
    r = ailc("run", "-m", "chapter2", "q=1,3", *QUICK, "hydra.sweep.dir=s", "resume=true")
    assert r.returncode == 2 and "not in this sweep (q=2 iterations=2 dt=0.002)" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = ailc("run", "chapter2", "q=1", "resume=true")  # not a sweep
    assert r.returncode == 2 and r.stderr.startswith("ailc: error: resume:"), r.stderr
    r = ailc("run", "-m", "chapter2", "q=1,2", "resume=true", "replace=true")
    assert r.returncode == 2 and r.stderr.startswith("ailc: error: resume:"), r.stderr
    assert ailc("status", str(ailc.cwd)).returncode == 2
