"""``hydra/launcher=ray`` end to end, on a Ray that each sweep starts (the ray extra).

    python3 -m venv /tmp/rayvenv && /tmp/rayvenv/bin/pip install -e '.[ray,dev]'
    /tmp/rayvenv/bin/python benchmarks/ray_sweep.py

Not a test of ``make test``: the extra adds 382 MB to the venv and every sweep starts a Ray
(4-13 s here), which CI's time cannot afford (docs/cluster.md). Each case runs
``ailc run -m ...`` as a subprocess, from its own temporary folder, with a *relative*
``hydra.sweep.dir``:

a. ``chapter2 q=1,2``: exit 0; ``sweep_summary.csv`` lists both jobs complete; each job folder
   keeps the promises of a run folder (``tests/promises.py``); the sweep folder recorded in
   ``multirun.yaml`` is absolute; q = 2's summary is the one of the same job run alone (default
   launcher); the sweep under the default launcher is timed too, for comparison;
b. a sweep with a job that fails (an injected crash, ``tests/faults``): exit 1, that job
   ``failed``, the others complete; and one with a job that diverges (``diverge_bound=20``):
   exit 3, ``diverged`` and ``complete``;
c. the sweep of (a) with a stale ``/tmp/ray/ray_current_cluster`` naming a port where nothing
   listens (as a Ray that died leaves it), which Ray's own address lookup would join with
   ``ray.init``'s default address: exit 0, both jobs complete. A real file there is moved
   aside first and put back after;
d. a sweep whose job 0's worker is killed (SIGKILL) while it runs: Ray reruns the task (its
   ``max_retries``, 3 by default) into the same job folder: exit 0, both jobs complete, and the
   rerun folder keeps the promises;
e. SIGTERM to the driver (SLURM preemption) while job 0 runs: exit 143 with its one line, the
   summary lists every job: the two that Ray's end killed ``failed``, the third ``not run``.

After each sweep no process of its Ray session is left. Prints one line per case with the exit
code and the times (the sweep's wall time; ``ray.init``'s, read from Hydra's log), and exits 1
if any check failed. The Ray session folders the sweeps leave under ``/tmp/ray`` are removed.
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from datetime import datetime
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tests.promises import check_run_folder  # noqa: E402

AILC = Path(sys.executable).with_name("ailc")
FAULTS = ROOT / "tests" / "faults"
QUICK = ["iterations=2", "dt=2e-3"]
LONG = ["iterations=20", "dt=1e-4", "save_signals=[s]"]  # a few seconds a job: time for a kill
RAY_TMP = Path("/tmp/ray")
CURRENT = RAY_TMP / "ray_current_cluster"
STAMP = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3})\]\[HYDRA\] (.*)$", re.M)


def ailc(cwd: Path, *args: str, env: dict | None = None, during: Callable | None = None
         ) -> tuple[subprocess.CompletedProcess, float]:  # fmt: skip
    """``ailc ARGS`` in ``cwd``: (its CompletedProcess, its wall time); ``during(cwd, process)``
    is called while it runs."""
    start = time.monotonic()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        process = subprocess.Popen([str(AILC), *args], cwd=cwd, stdout=out, stderr=err,
                                   env=dict(os.environ, COLUMNS="200", **(env or {})))  # fmt: skip
        try:
            if during is not None:
                during(cwd, process)
            process.wait(timeout=600)
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()
        wall = time.monotonic() - start
        out.seek(0)
        err.seek(0)
        return subprocess.CompletedProcess(args, process.returncode, out.read(), err.read()), wall


def rows(sweep: Path) -> list[dict]:
    with open(sweep / "sweep_summary.csv") as f:
        return list(csv.DictReader(f))


def ray_init_s(out: str) -> float | None:
    """Seconds from Hydra's 'Initializing ray' line to its first job line (ray.init's time)."""
    stamps = [(datetime.strptime(t, "%Y-%m-%d %H:%M:%S,%f"), text)
              for t, text in STAMP.findall(out)]  # fmt: skip
    init = next((t for t, text in stamps if text.startswith("Initializing ray")), None)
    job = next((t for t, text in stamps if text.lstrip().startswith("#")), None)
    return (job - init).total_seconds() if init and job else None


def sessions() -> set[str]:
    return {p.name for p in RAY_TMP.glob("session_2*")} if RAY_TMP.is_dir() else set()


def leftovers(session_names: set[str]) -> list[str]:
    """The processes whose command line names one of these Ray sessions (waits up to 15 s)."""
    deadline = time.monotonic() + 15
    while True:
        found = []
        for proc in Path("/proc").glob("[0-9]*"):
            try:
                cmd = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            if any(name in cmd for name in session_names):
                found.append(f"{proc.name}: {cmd[:100]}")
        if not found or time.monotonic() > deadline:
            return found
        time.sleep(0.5)


def kill_worker(job: Path, driver: subprocess.Popen | None = None) -> bool:
    """SIGKILL the process that runs a job (or SIGTERM to the ``driver``), once the job has
    begun its trace file; False if the job ended first."""
    deadline = time.monotonic() + 300
    while not (job / "traces.h5.part").exists():
        if time.monotonic() > deadline or (job / "run.json").exists():
            return False
        time.sleep(0.05)
    time.sleep(0.5)
    try:
        if driver is not None:
            driver.send_signal(signal.SIGTERM)
        else:
            os.kill(json.loads((job / ".ailc.lock").read_text())["pid"], signal.SIGKILL)
    except (OSError, ValueError, KeyError):
        return False
    return True


def dead_port() -> int:
    """A loopback port where nothing listens (bound, then closed)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Report:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.failures: list[str] = []
        self.created: set[str] = set()  # the Ray session folders the sweeps left
        self.killed: list[bool] = []

    def check(self, ok: bool, what: str) -> None:
        if not ok:
            self.failures.append(what)
            print(f"FAILED: {what}", file=sys.stderr, flush=True)

    def sweep(self, case: str, tmp: Path, args: list[str], env: dict | None = None,
              code: int = 0, statuses: tuple[str, ...] = ("complete", "complete"),
              during: Callable | None = None
              ) -> tuple[subprocess.CompletedProcess, Path]:  # fmt: skip
        """Run one Ray sweep into the relative folder ``s`` of a new folder; check its exit
        code, its summary's statuses, every job folder, and that its Ray is gone."""
        cwd = tmp / case
        cwd.mkdir()
        before = sessions()
        r, wall = ailc(cwd, "run", "-m", "chapter2", *args, "hydra/launcher=ray",
                       "hydra.sweep.dir=s", env=env, during=during)  # fmt: skip
        sweep = cwd / "s"
        self.check(r.returncode == code, f"{case}: exit {r.returncode}, expected {code}\n"
                   f"{r.stderr[-2000:]}")  # fmt: skip
        got = tuple(row["status"] for row in rows(sweep)) if (sweep / "sweep_summary.csv") \
            .exists() else ()  # fmt: skip
        self.check(got == statuses, f"{case}: statuses {got}, expected {statuses}")
        for job, status in enumerate(statuses):
            if status == "not run":
                self.check(not (sweep / str(job)).exists(), f"{case}: job {job} has a folder")
                continue
            try:
                check_run_folder(sweep / str(job))
            except (AssertionError, OSError) as exc:
                self.check(False, f"{case}: job folder {job}: {exc!r}")
        recorded = yaml.safe_load((sweep / "multirun.yaml").read_text())["hydra"]["sweep"]["dir"]
        self.check(recorded == str(sweep), f"{case}: multirun.yaml's sweep dir {recorded!r}")
        self.check("Started a local Ray instance" in r.stderr, f"{case}: no local Ray started")
        self.check("Initializing ray with config: {'address': 'local', 'object_store_memory': "
                   "None" in r.stdout, f"{case}: not ailc's ray.init defaults")  # fmt: skip
        self.check("Traceback" not in r.stderr, f"{case}: a traceback\n{r.stderr[-2000:]}")
        new = sessions() - before
        self.check(len(new) == 1, f"{case}: {len(new)} new Ray sessions, expected 1")
        left = leftovers(new)
        self.check(not left, f"{case}: processes of its Ray left running: {left}")
        self.created |= new
        init = ray_init_s(r.stdout)
        init_text = f"{init:.1f} s" if init is not None else "?"
        self.lines.append(f"{case:<28} exit {r.returncode} (expected {code})  statuses "
                          f"{','.join(got)}  wall {wall:.1f} s  ray.init {init_text}")  # fmt: skip
        return r, sweep


def without_wall(summary: Path) -> list[list[str]]:
    """A summary.csv's cells without its wall_s column."""
    lines = [ln.split(",") for ln in summary.read_text().splitlines()]
    wall = lines[0].index("wall_s")
    return [ln[:wall] + ln[wall + 1 :] for ln in lines]


def main() -> int:
    if not AILC.exists():
        print(f"no ailc next to {sys.executable}: run this with the venv that has the ray "
              "extra", file=sys.stderr)  # fmt: skip
        return 2
    report = Report()
    backup, wrote = None, False
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="ailc-ray-") as name:
        tmp = Path(name)
        try:
            # (a) two jobs, complete; the same numbers as the job alone; the default launcher
            r, sweep = report.sweep("a  q=1,2", tmp, ["q=1,2", *QUICK])
            one, wall_one = ailc(tmp, "run", "chapter2", "q=2", *QUICK, "hydra.run.dir=one")
            report.check(one.returncode == 0, f"a: the job alone exited {one.returncode}")
            alone, swept = (without_wall(f / "summary.csv") for f in (tmp / "one", sweep / "1"))
            report.check(alone == swept, "a: q=2's summary differs from the job run alone")
            default, wall_default = ailc(tmp, "run", "-m", "chapter2", "q=1,2", *QUICK,
                                         "hydra.sweep.dir=default")  # fmt: skip
            report.check(default.returncode == 0, f"a: default launcher exit {default.returncode}")
            report.lines.append(f"{'a  (hydra/launcher=ailc)':<28} exit {default.returncode} "
                                f"(expected 0)  wall {wall_default:.1f} s")  # fmt: skip
            # (b) a job that fails; a job that diverges
            path = os.pathsep.join(p for p in (str(FAULTS), os.environ.get("PYTHONPATH")) if p)
            r, _ = report.sweep("b  q=1,2,4, crash at q=2", tmp, ["q=1,2,4", *QUICK], code=1,
                                statuses=("complete", "failed", "complete"),
                                env={"PYTHONPATH": path, "AILC_FAULT": "crash:q:2"})  # fmt: skip
            report.check("failed: RuntimeError: injected crash for q=2" in r.stdout + r.stderr,
                         "b: the failed job's line is missing")  # fmt: skip
            report.sweep("b  diverge_bound=20,1e8", tmp, ["diverge_bound=20,1e8", *QUICK],
                         code=3,
                         statuses=("diverged", "complete"))  # fmt: skip
            # (c) a stale /tmp/ray/ray_current_cluster
            if CURRENT.exists():
                backup = CURRENT.with_name(f"{CURRENT.name}.ailc-backup-{os.getpid()}")
                CURRENT.rename(backup)
            RAY_TMP.mkdir(parents=True, exist_ok=True)
            stale = f"127.0.0.1:{dead_port()}"
            CURRENT.write_text(stale)
            wrote = True
            from ray._private.services import canonicalize_bootstrap_address

            joined = canonicalize_bootstrap_address(None)  # what ray.init(address=None) joins
            report.check(
                joined is not None and joined.endswith(stale.split(":")[1]),
                f"c: ray.init's default would not join the stale {stale}: {joined}",
            )
            report.sweep("c  stale ray_current_cluster", tmp, ["q=1,2", *QUICK])
            report.check(CURRENT.read_text() == stale, "c: the sweep rewrote the stale file")
            # (d) the worker of job 0 killed (SIGKILL) in its first iteration: Ray reruns it
            r, _ = report.sweep("d  worker of job 0 killed", tmp, ["q=1,2", *LONG],
                                during=lambda cwd, _: report.killed.append(
                                    kill_worker(cwd / "s" / "0")))  # fmt: skip
            report.check(report.killed[-1], "d: no worker to kill (job 0 ended too soon)")
            report.check(
                "worker died or was killed" in r.stdout + r.stderr, "d: Ray saw no dead worker"
            )
            # (e) SIGTERM to the driver (SLURM preemption) while job 0 runs: exit 143
            r, _ = report.sweep("e  SIGTERM to the driver", tmp, ["q=1,2,4", *LONG], code=143,
                                statuses=("failed", "failed", "not run"),
                                during=lambda cwd, process: report.killed.append(
                                    kill_worker(cwd / "s" / "0", process)))  # fmt: skip
            report.check(report.killed[-1], "e: no driver to stop (job 0 ended too soon)")
            report.check("ailc: interrupted (SIGTERM)" in r.stderr, "e: no line for SIGTERM")
        finally:
            if wrote:
                CURRENT.unlink(missing_ok=True)
            if backup is not None:
                backup.rename(CURRENT)
            for session in report.created:
                shutil.rmtree(RAY_TMP / session, ignore_errors=True)
    import ray

    print(f"hydra/launcher=ray, ray {ray.__version__}, chapter2 {' '.join(QUICK)}, "
          f"{os.cpu_count()} CPUs, load average {load:.1f} at start:")  # fmt: skip
    print(f"{'job alone (hydra.run.dir)':<28} exit {one.returncode} (expected 0)  wall "
          f"{wall_one:.1f} s")  # fmt: skip
    for line in report.lines:
        print(line)
    if report.failures:
        print(f"{len(report.failures)} check(s) failed", file=sys.stderr)
        return 1
    print("every check passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
