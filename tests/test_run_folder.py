"""What a run folder promises, under faults: concurrent runs, reruns, unwritable places, full
disks, kills, signals, crashing and killed sweep workers, closed pipes."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest
import yaml

from tests.conftest import AILC
from tests.promises import check_run_folder

pytestmark = pytest.mark.serial  # processes raced against each other: run alone (make test)

QUICK = ["iterations=2", "dt=2e-3"]
SLOW = ["iterations=400", "dt=1e-4"]  # ~0.2 s an iteration: long enough to be caught running
FAULTS = str(Path(__file__).parent / "faults")


def _fault(spec: str) -> dict:
    """The environment of a run with an injected fault (the caller's PYTHONPATH kept after it)."""
    path = os.pathsep.join(p for p in (FAULTS, os.environ.get("PYTHONPATH")) if p)
    return {"PYTHONPATH": path, "AILC_FAULT": spec}


def _one_line(r: subprocess.CompletedProcess, start: str) -> str:
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(start), r.stderr
    return lines[0]


def _start(cwd: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([str(AILC), *args], cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip


def _wait_for_iteration(part: Path, k: int = 1, timeout: float = 120) -> None:
    """Wait until the trace file being written holds iteration ``k``."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if part.exists():
            try:
                with h5py.File(part, "r", locking=False) as f:
                    if f"iterations/k{k:03d}" in f:
                        return
            except (OSError, KeyError, RuntimeError):
                pass  # caught between two writes
        time.sleep(0.1)
    raise AssertionError(f"{part} never got to iteration {k}")


def _status(path: Path) -> str:
    with h5py.File(path, "r") as f:
        return str(f.attrs["status"])


def _children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _sweep_rows(sweep: Path) -> list[dict]:
    with open(sweep / "sweep_summary.csv") as f:
        return list(csv.DictReader(f))


# ------------------------------------------------------------------ one run per folder


@pytest.mark.parametrize(
    ("sig", "code", "name"), [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")]
)
def test_a_busy_folder_is_refused_and_an_interrupt_is_recorded(ailc, sig, code, name):
    first = _start(ailc.cwd, "run", "chapter2", *SLOW, "hydra.run.dir=busy")
    folder = ailc.cwd / "busy"
    _wait_for_iteration(folder / "traces.h5.part")
    second = ailc("run", "chapter2", *QUICK, "hydra.run.dir=busy")
    assert second.returncode == 2
    line = _one_line(second, "ailc: error: hydra.run.dir:")
    assert f"in use by process {first.pid} on {socket.gethostname()}" in line
    first.send_signal(sig)
    assert first.wait(60) == code
    _, err = first.communicate()
    assert err.strip().splitlines() == [f"ailc: interrupted ({name}); {folder} records it"]
    assert _status(folder / "traces.h5.part") == "interrupted"
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == "interrupted" and record["iterations_done"] >= 1
    assert yaml.safe_load((folder / "config.yaml").read_text())["iterations"] == 400
    check_run_folder(folder)


def test_a_lock_whose_owner_is_gone_is_taken_over(ailc):
    dead = subprocess.Popen(["true"])
    dead.wait()
    folder = ailc.cwd / "stale"
    folder.mkdir()
    lock = {"host": socket.gethostname(), "pid": dead.pid, "start": "1"}
    (folder / ".ailc.lock").write_text(json.dumps(lock))
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=stale")
    assert r.returncode == 0, r.stderr
    check_run_folder(folder)
    # a lock held on another host is respected: it cannot be checked from here
    other = ailc.cwd / "elsewhere"
    other.mkdir()
    (other / ".ailc.lock").write_text(json.dumps({"host": "node-17", "pid": 1, "start": "1"}))
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=elsewhere")
    assert r.returncode == 2
    assert "in use by process 1 on node-17" in _one_line(r, "ailc: error: hydra.run.dir:")
    assert [p.name for p in other.iterdir()] == [".ailc.lock"]


def test_a_finished_folder_is_refused_unless_replaced_as_a_whole(ailc):
    assert ailc("run", "chapter2", *QUICK, "q=2", "hydra.run.dir=done").returncode == 0
    folder = ailc.cwd / "done"
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=done")
    assert r.returncode == 2
    assert "holds a run that is complete" in _one_line(r, "ailc: error: hydra.run.dir:")
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before
    # replace=true, killed mid-run: nothing of the old run is left beside the new config
    rerun = _start(ailc.cwd, "run", "chapter2", *SLOW, "q=3", "hydra.run.dir=done",
                   "replace=true")  # fmt: skip
    _wait_for_iteration(folder / "traces.h5.part")
    rerun.send_signal(signal.SIGKILL)
    rerun.wait()
    names = {p.name for p in folder.iterdir()}
    assert not names & {"traces.h5", "run.json", "summary.csv", "summary.md"}, names
    assert yaml.safe_load((folder / "config.yaml").read_text())["q"] == 3
    check_run_folder(folder)
    # the killed rerun's folder is not finished, but it is another run's: refused as well
    assert ailc("run", "chapter2", *QUICK, "hydra.run.dir=done").returncode == 2
    r = ailc("run", "chapter2", *QUICK, "q=4", "hydra.run.dir=done", "replace=true")
    assert r.returncode == 0, r.stderr
    assert yaml.safe_load((folder / "config.yaml").read_text())["q"] == 4
    check_run_folder(folder)
    assert ailc("run", "chapter2", "replace=maybe").returncode == 2


# ------------------------------------------------------------ places and disks


def test_places_that_cannot_hold_a_run_are_refused_before_anything_is_written(ailc, tmp_path):
    (tmp_path / "a_file").write_text("x")
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=a_file")
    assert r.returncode == 2 and "is a file" in _one_line(r, "ailc: error: hydra.run.dir:")
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=")
    assert r.returncode == 2 and "empty" in _one_line(r, "ailc: error: hydra.run.dir:")
    denied = tmp_path / "denied"
    r = ailc("run", "chapter2", *QUICK, f"hydra.run.dir={denied}/run",
             env=_fault(f"errno:mkdir:13:{denied}"))  # fmt: skip
    assert r.returncode == 2
    assert "Permission denied" in _one_line(r, "ailc: error: hydra.run.dir:")
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, f"hydra.sweep.dir={denied}/sweep",
             env=_fault(f"errno:mkdir:13:{denied}"))  # fmt: skip
    assert r.returncode == 2 and "Permission denied" in _one_line(r, "ailc: error: hydra.sweep")
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=nolock",
             env=_fault(f"errno:open:28:{tmp_path / 'nolock'}"))  # fmt: skip
    assert r.returncode == 2
    assert "No space left on device" in _one_line(r, "ailc: error: hydra.run.dir:")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "nolock"]
    assert not any((tmp_path / "nolock").iterdir())
    assert not (tmp_path / "outputs").exists()


@pytest.fixture
def small_disk(tmp_path):
    """A real 12 MB file system (tmpfs), and a read-only one of 64 MB."""
    disk, ro = tmp_path / "disk", tmp_path / "ro"
    disk.mkdir()
    ro.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=12m", "tmpfs", str(disk)], check=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64m", "tmpfs", str(ro)], check=True)
    yield disk, ro
    subprocess.run(["umount", str(disk)], check=True)
    subprocess.run(["umount", str(ro)], check=True)


def test_real_full_and_read_only_disks(ailc, small_disk):
    disk, ro = small_disk
    r = ailc("run", "chapter2", f"hydra.run.dir={ro}/run")
    assert r.returncode == 2
    assert "Read-only file system" in _one_line(r, "ailc: error: hydra.run.dir:")
    # ten iterations of chapter 2 take 22 MB: seen before the run
    r = ailc("run", "chapter2", f"hydra.run.dir={disk}/run")
    assert r.returncode == 2
    line = _one_line(r, "ailc: error: dt: the traces of dt = 0.001, T = 10.0 and 10 iterations")
    assert "free on the disk" in line
    assert not any(disk.iterdir())
    # the disk fills during the run (its free space misreported, as when another process
    # fills it): HDF5 itself hits ENOSPC, and the run stops with one line and exit 1
    r = ailc("run", "chapter2", f"hydra.run.dir={disk}/run", env=_fault("disk:1:100000000000"))
    assert r.returncode == 1
    line = _one_line(r, "ailc: error: No space left on device (errno 28)")
    assert "iteration(s) done" in line
    check_run_folder(disk / "run")
    assert not (disk / "run" / "run.json").exists()  # no room for it: no complete-looking file


@pytest.mark.parametrize("fault", ["disk:3:1000", "h5:40:28"])
def test_a_disk_that_fills_during_the_run_stops_it_with_exit_1(ailc, fault):
    """``disk``: the free space drops before iteration 2 is written (ailc's own check);
    ``h5``: HDF5 reports ENOSPC in the middle of iteration 2's datasets."""
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=full", env=_fault(fault))
    assert r.returncode == 1
    line = _one_line(r, "ailc: error: No space left on device (errno 28)")
    assert "1 iteration(s) done" in line
    folder = ailc.cwd / "full"
    check_run_folder(folder)
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == "failed" and record["iterations_done"] == 1
    assert "No space left on device" in record["error"]
    assert not (folder / "summary.csv").exists()


def test_a_part_file_never_says_complete(tmp_path, monkeypatch):
    """A kill just before the rename of traces.h5.part leaves a .part that says running; a
    kill between the rename and the status, a traces.h5 that says running."""
    from ailc_cli.records import traces
    from ailc_cli.running.experiment import build_loop, compose, iterate

    cfg = compose("chapter2", QUICK)
    loop = build_loop(cfg)

    def write(folder: Path, killed_at) -> None:
        folder.mkdir()
        writer = traces.TraceWriter(folder / "traces.h5", loop, {"config": "", "seed": 0})
        for it, metrics in iterate(cfg, loop):
            writer.add(it, metrics)
        with monkeypatch.context() as m:
            m.setattr(*killed_at)
            with pytest.raises(SystemExit):
                writer.close("complete")

    def kill(*args, **kwargs):
        raise SystemExit(137)

    write(tmp_path / "a", (traces.os, "replace", kill))
    assert _status(tmp_path / "a" / "traces.h5.part") == "running"
    real_file = traces.h5py.File

    def open_then_kill(path, mode="r", **kwargs):
        if mode == "r+":
            raise SystemExit(137)
        return real_file(path, mode, **kwargs)

    write(tmp_path / "b", (traces.h5py, "File", open_then_kill))
    assert not (tmp_path / "b" / "traces.h5.part").exists()
    assert _status(tmp_path / "b" / "traces.h5") == "running"


# -------------------------------------------------------------------- sweeps


def test_a_sweep_survives_a_crashing_job_and_a_killed_worker(ailc):
    r = ailc("run", "-m", "chapter2", "q=1,2,4", *QUICK, "hydra.sweep.dir=crash",
             env=_fault("crash:q:2"))  # fmt: skip
    assert r.returncode == 1
    assert "[job 1] q=2 iterations=2 dt=0.002: failed: RuntimeError: injected crash" in r.stderr
    assert "Traceback" not in r.stderr
    rows = _sweep_rows(ailc.cwd / "crash")
    assert [row["status"] for row in rows] == ["complete", "failed", "complete"]
    assert rows[0]["int_s2"] and not rows[1]["int_s2"]
    for job in range(3):
        check_run_folder(ailc.cwd / "crash" / str(job))
    # kill -9 of the worker running job 0: jobs 1 and 2 still run to the end
    sweep = _start(ailc.cwd, "run", "-m", "chapter2", "q=1,2,4", "iterations=20", "dt=1e-4",
                   "hydra.sweep.dir=killed", "hydra.launcher.n_jobs=2")  # fmt: skip
    _wait_for_iteration(ailc.cwd / "killed" / "0" / "traces.h5.part")
    worker = json.loads((ailc.cwd / "killed" / "0" / ".ailc.lock").read_text())["pid"]
    assert worker in _children(sweep.pid)
    os.kill(worker, signal.SIGKILL)
    assert sweep.wait(300) == 1
    _, err = sweep.communicate()
    assert "its worker killed by SIGKILL" in err and "Traceback" not in err
    rows = _sweep_rows(ailc.cwd / "killed")
    assert [row["status"] for row in rows] == ["failed", "complete", "complete"]
    for job in range(3):
        check_run_folder(ailc.cwd / "killed" / str(job))


def test_workers_end_with_their_driver_and_sigterm_stops_a_sweep(ailc):
    sweep = _start(ailc.cwd, "run", "-m", "chapter2", "q=1,2,4", *SLOW, "hydra.sweep.dir=dead")
    _wait_for_iteration(ailc.cwd / "dead" / "0" / "traces.h5.part")
    workers = _children(sweep.pid)
    assert len(workers) == 2
    sweep.send_signal(signal.SIGKILL)
    sweep.wait()
    deadline = time.time() + 30
    while any(_alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.2)
    assert not any(_alive(w) for w in workers)
    for job in range(2):  # told by SIGTERM when the driver died: they recorded it
        assert json.loads((ailc.cwd / "dead" / str(job) / "run.json").read_text())["status"] \
            == "interrupted"  # fmt: skip
        check_run_folder(ailc.cwd / "dead" / str(job))
    # SIGTERM to a sweep (SLURM preemption): 143, and the summary lists every job
    sweep = _start(ailc.cwd, "run", "-m", "chapter2", "q=1,2,4", *SLOW, "hydra.sweep.dir=term")
    _wait_for_iteration(ailc.cwd / "term" / "0" / "traces.h5.part")
    sweep.send_signal(signal.SIGTERM)
    assert sweep.wait(120) == 143
    _, err = sweep.communicate()
    assert "Traceback" not in err and "ailc: interrupted (SIGTERM)" in err
    rows = _sweep_rows(ailc.cwd / "term")
    assert [row["status"] for row in rows] == ["interrupted", "interrupted", "not run"]


def test_a_sweeps_exit_code_is_3_when_a_job_diverged_and_none_failed(ailc):
    r = ailc("run", "-m", "chapter2", "diverge_bound=20,1e8", *QUICK, "hydra.sweep.dir=div")
    assert r.returncode == 3, r.stderr
    assert [row["status"] for row in _sweep_rows(ailc.cwd / "div")] == ["diverged", "complete"]


# -------------------------------------------------------------------- pipes


def test_a_closed_output_pipe_changes_nothing(ailc):
    def piped(*args: str) -> tuple[int, str]:
        command = " ".join([str(AILC), *args]) + ' | head -1 > /dev/null; echo "${PIPESTATUS[0]}"'
        r = subprocess.run(["bash", "-c", command], cwd=ailc.cwd, capture_output=True,
                           text=True, timeout=300)  # fmt: skip
        return int(r.stdout.strip()), r.stderr

    code, err = piped("list")
    assert code == 0 and err == ""
    code, err = piped("run", "chapter2", *QUICK, "hydra.run.dir=piped")
    assert code == 0 and err == ""
    check_run_folder(ailc.cwd / "piped")
    assert json.loads((ailc.cwd / "piped" / "run.json").read_text())["status"] == "complete"
    code, err = piped("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=pipedsweep")
    assert code == 0 and "Traceback" not in err, err


def test_lock_module_refuses_a_live_owner_in_process(tmp_path):
    """Two claims of one folder by two live processes: the second is refused."""
    code = ("import sys; from ailc_cli.running.folder import claim, FolderError\n"
            "try:\n    claim(sys.argv[1], 'hydra.run.dir', False)\n"
            "except FolderError as e:\n    print(e); sys.exit(2)\n")  # fmt: skip
    from ailc_cli.running.folder import claim

    lock = claim(str(tmp_path / "f"), "hydra.run.dir", False)
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "f")], capture_output=True,
                       text=True)  # fmt: skip
    assert r.returncode == 2 and f"in use by process {os.getpid()}" in r.stdout
    lock.release()
    assert not (tmp_path / "f" / ".ailc.lock").exists()


def test_of_five_simultaneous_claims_exactly_one_wins(tmp_path):
    """Five processes claim one folder at the same instant (ten folders at once, half of them
    over a lock file left by a dead process): one wins each (flock, not a pid file). The
    winner holds its folder 3 s past the instant, so a process that starts late still meets
    a held folder."""
    code = ("import sys, time; from ailc_cli.running.folder import claim, FolderError\n"
            "at = float(sys.argv[2])\n"
            "time.sleep(max(0.0, at - time.time()))\n"
            "try:\n    lock = claim(sys.argv[1], 'hydra.run.dir', False)\n"
            "except FolderError:\n    sys.exit(2)\n"
            "time.sleep(max(0.0, at + 3.0 - time.time()))\nlock.release()\n")  # fmt: skip
    folders = [tmp_path / f"f{trial}" for trial in range(10)]
    for trial, folder in enumerate(folders):
        if trial % 2:
            folder.mkdir()
            (folder / ".ailc.lock").write_text(json.dumps({"host": socket.gethostname(),
                                                           "pid": 999999}))  # fmt: skip
    at = str(time.time() + 4.0)  # 50 processes start on 2 cores before it
    procs = {folder: [subprocess.Popen([sys.executable, "-c", code, str(folder), at])
                      for _ in range(5)] for folder in folders}  # fmt: skip
    for trial, folder in enumerate(folders):
        codes = sorted(p.wait(60) for p in procs[folder])
        assert codes == [0, 2, 2, 2, 2], (trial, codes)


def test_replace_never_deletes_a_folder_a_live_run_holds(ailc):
    held = _start(ailc.cwd, "run", "chapter2", *SLOW, "hydra.run.dir=outer/inner")
    _wait_for_iteration(ailc.cwd / "outer" / "inner" / "traces.h5.part")
    r = ailc("run", "chapter2", *QUICK, "hydra.run.dir=outer", "replace=true")
    assert r.returncode == 2
    assert "which a running process holds" in _one_line(r, "ailc: error: hydra.run.dir:")
    r = ailc("run", "-m", "chapter2", "q=1,2", *QUICK, "hydra.sweep.dir=outer/inner/sweep")
    assert r.returncode == 2
    assert "is inside" in _one_line(r, "ailc: error: hydra.sweep.dir:")
    held.send_signal(signal.SIGINT)
    assert held.wait(60) == 130
    check_run_folder(ailc.cwd / "outer" / "inner")
