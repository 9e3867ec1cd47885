"""A stand-in for SLURM on this machine: ``sbatch``, ``srun``, ``sacct`` and ``scancel`` that run
a submitit job array as local processes, so that ``hydra/launcher=submitit_slurm`` runs end to
end without a cluster (tests/test_cluster.py, benchmarks/bench.py's SLURM row).

``sbatch SCRIPT`` prints ``Submitted batch job ID`` and returns; a runner it leaves in the
background then runs the script once per index of its ``#SBATCH --array=0-N%P`` line, P at a
time, in the folder sbatch was started in (as SLURM does), each with the variables SLURM sets
for an array task (submitit's job environment reads them) and its output in the file of
``#SBATCH --output`` (``%A``, ``%a``, ``%j``, ``%x`` filled in), once submitit (if it wrote the
script) has put the task's pickle in place. ``srun`` runs its command with its ``--output`` and
``--error`` files (``%A``, ``%a``, ``%j``, ``%t`` filled in). ``sacct`` knows no job (submitit
then waits for the tasks' result files); ``scancel`` does nothing. What it does not stand in
for: queues, nodes, time limits, preemption.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

SBATCH = r"""
import os, re, shlex, subprocess, sys, time
from pathlib import Path

script = Path(sys.argv[-1])
text = script.read_text()
array = re.search(r"^#SBATCH --array=(\d+)-(\d+)%(\d+)$", text, re.M)
first, last, at_once = map(int, array.groups()) if array else (0, 0, 1)
job = str(os.getpid())
print(f"Submitted batch job {job}", flush=True)
if os.fork():
    sys.exit(0)
os.setsid()
null = os.open(os.devnull, os.O_RDWR)
for fd in (0, 1, 2):  # sbatch's caller reads its output to the end: not the runner's
    os.dup2(null, fd)
submitit = [ln for ln in text.splitlines() if "submitit.core._submit" in ln]
folder = shlex.split(submitit[0])[-1] if submitit else None  # where submitit puts its pickles
output = re.search(r"^#SBATCH --output=(\S+)$", text, re.M)
name = re.search(r"^#SBATCH --job-name=(\S+)$", text, re.M)
cpus = re.search(r"^#SBATCH --cpus-per-task=(\d+)$", text, re.M)
running = []
for index in range(first, last + 1):
    task = f"{job}_{index}"
    pickle = folder and Path(folder.replace("%j", task)) / f"{task}_submitted.pkl"
    while pickle and not pickle.exists():
        time.sleep(0.05)
    while len(running) >= at_once:
        running = [p for p in running if p.poll() is None]
        time.sleep(0.05)
    env = {**os.environ, "SLURM_JOB_ID": str(int(job) + index), "SLURM_ARRAY_JOB_ID": job,
           "SLURM_ARRAY_TASK_ID": str(index), "SLURM_NTASKS": "1", "SLURM_JOB_NUM_NODES": "1",
           "SLURM_NODEID": "0", "SLURM_PROCID": "0", "SLURM_LOCALID": "0",
           "SLURM_JOB_NODELIST": "localhost", "SLURM_CPUS_PER_TASK": cpus.group(1) if cpus else "1"}
    log = subprocess.DEVNULL
    if output:  # sbatch's own --output (submitit's srun line has its own)
        path = output.group(1).replace("%A", job).replace("%a", str(index))
        path = path.replace("%x", name.group(1) if name else script.name)
        log = open(path.replace("%j", env["SLURM_JOB_ID"]), "a")
    running.append(subprocess.Popen(["bash", str(script)], env=env, stdin=subprocess.DEVNULL,
                                    stdout=log, stderr=subprocess.STDOUT))
for p in running:
    p.wait()
"""

SRUN = r"""
import os, sys

args, files = sys.argv[1:], {}
while args and args[0].startswith("--"):
    flag = args.pop(0)
    if flag in ("--output", "--error"):
        files[flag] = args.pop(0)
fill = {"%A": os.environ["SLURM_ARRAY_JOB_ID"], "%a": os.environ["SLURM_ARRAY_TASK_ID"],
        "%j": os.environ["SLURM_JOB_ID"], "%t": "0"}
for flag, fd in (("--output", 1), ("--error", 2)):
    if flag in files:
        path = files[flag]
        for key, value in fill.items():
            path = path.replace(key, value)
        os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644), fd)
os.execvp(args[0], args)
"""


def install(bin_dir: Path) -> dict[str, str]:
    """Write the stand-ins into ``bin_dir``; the environment that puts them first on PATH."""
    bin_dir.mkdir(parents=True, exist_ok=True)
    tools = {"sbatch": SBATCH, "srun": SRUN, "sacct": "", "scancel": ""}
    for name, body in tools.items():
        path = bin_dir / name
        path.write_text(f"#!{sys.executable}\n{body}")
        path.chmod(0o755)
    return {"PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"}
