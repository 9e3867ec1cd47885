"""The cost per job of a sweep on SLURM, on the stand-in of tests/slurm_standin.py (no cluster):
the job-array recipe of docs/cluster.md (each array task an ``ailc run -m`` of its part of the
sweep, ``hydra/launcher=ailc`` on the task's CPUs, into a sweep folder of its own), beside the
same jobs as one sweep under ``hydra/launcher=submitit_slurm`` (one driver; chunks of jobs per
array task) and under the default ``hydra/launcher=ailc``, each ∫s² checked equal job by job.

    .venv/bin/python benchmarks/slurm_array.py [--parts 4] [--seeds 64]

The stand-in runs two array tasks at once (``%2``) with one CPU each, on this 2-core machine:
the three sweeps use the same two cores.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.slurm_standin import install  # noqa: E402

QS = "0.5,1,2,4"
JOB = ("chapter2", "x0=[0.2,1.3]", "T=2", "iterations=2", "save=metrics")

# docs/cluster.md shows this script rendered with RECIPE (tests/test_cluster.py checks)
SCRIPT = """#!/bin/bash
#SBATCH --job-name=ch2_mc
#SBATCH --array=0-{last}%{at_once}
#SBATCH --cpus-per-task={cpus}
#SBATCH --time=60
#SBATCH --output=ch2_mc_%A_%a.out
# {jobs:,} jobs: 4 gains x {all_seeds:,} seeds, in {parts} parts of 4 x {seeds}, one per array task
SEEDS={seeds}
first=$((SLURM_ARRAY_TASK_ID * SEEDS))
{ailc} run -m chapter2 q={qs} "seed=range($first,$((first + SEEDS)))" \\
    x0=[0.2,1.3] T=2 iterations=2 save=metrics \\
    hydra.launcher.n_jobs=$SLURM_CPUS_PER_TASK resume=true \\
    hydra.sweep.dir={root}/part_$SLURM_ARRAY_TASK_ID
code=$?
[ $code -eq 0 ] || [ $code -eq 3 ]  # 3: some jobs diverged, and their folders say so
"""
RECIPE = {"parts": 100, "seeds": 250, "at_once": 50, "cpus": 8,
          "ailc": "~/ailc/.venv/bin/ailc", "root": "$HOME/sweeps/ch2_mc"}  # fmt: skip


def script(parts: int, seeds: int, at_once: int, cpus: int, ailc: str, root: str) -> str:
    """The job-array script of ``parts`` parts of 4 gains × ``seeds`` seeds."""
    return SCRIPT.format(last=parts - 1, at_once=at_once, cpus=cpus, root=root,
                         jobs=4 * seeds * parts, all_seeds=seeds * parts, parts=parts,
                         seeds=seeds, ailc=ailc, qs=QS)  # fmt: skip


def rows(folder: Path) -> dict[str, tuple[str, str]]:
    """(status, ∫s²) of every job of a sweep folder, by its q and seed."""
    with open(folder / "sweep_summary.csv") as f:
        return {(r["q"], r["seed"]): (r["status"], r["int_s2"]) for r in csv.DictReader(f)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--parts", type=int, default=4)
    ap.add_argument("--seeds", type=int, default=64, help="seeds per part (4 gains each)")
    args = ap.parse_args(argv)
    jobs = 4 * args.seeds * args.parts
    ailc = str(Path(sys.executable).parent / "ailc")
    with tempfile.TemporaryDirectory(prefix="ailc-slurm-") as tmp:
        tmp = Path(tmp)
        env = {**os.environ, **install(tmp / "bin")}
        seeds = f"seed=range({args.seeds * args.parts})"
        times, found = {}, {}

        def sweep(label: str, *extra: str) -> None:
            start = time.perf_counter()
            proc = subprocess.run([ailc, "run", "-m", *JOB, f"q={QS}", seeds, *extra,
                                   f"hydra.sweep.dir={tmp / label}"], env=env,
                                  capture_output=True, text=True)  # fmt: skip
            if proc.returncode != 0:
                raise SystemExit(f"{label}: exit {proc.returncode}\n{proc.stderr}")
            times[label] = time.perf_counter() - start
            found[label] = rows(tmp / label)

        sweep("warm-up")  # the JIT cache warm for the others
        sweep("ailc")
        sweep("submitit_slurm", "hydra/launcher=submitit_slurm",
              "hydra.launcher.array_parallelism=2", "hydra.launcher.cpus_per_task=1")  # fmt: skip
        text = script(args.parts, args.seeds, 2, 1, ailc, str(tmp / "array"))
        (tmp / "array.sh").write_text(text)
        (tmp / "array").mkdir()
        start = time.perf_counter()
        subprocess.run(["sbatch", str(tmp / "array.sh")], env=env, check=True, cwd=tmp,
                       capture_output=True)  # fmt: skip
        parts = [tmp / "array" / f"part_{i}" for i in range(args.parts)]
        while not all((p / "sweep_summary.csv").exists() for p in parts):
            time.sleep(0.05)
        times["array"] = time.perf_counter() - start
        found["array"] = {k: v for p in parts for k, v in rows(p).items()}
    # the parts' jobs are the sweep's: seed ranges of each part, q the same
    reference = found["ailc"]
    found.pop("warm-up")
    for label, got in found.items():
        statuses = {s for s, _ in got.values()}
        if len(got) != jobs or statuses != {"complete"}:
            print(f"{label}: {len(got)} jobs, statuses {statuses}")
            return 1
        mismatched = [k for k, v in reference.items() if got.get(k) != v]
        if mismatched:
            print(f"{label}: {len(mismatched)} jobs differ from hydra/launcher=ailc's, e.g. "
                  f"{mismatched[0]}")  # fmt: skip
            return 1
    print(f"{jobs} short jobs ({' '.join(JOB)} q={QS} {seeds}), every job's ∫s² equal:")
    print("| sweep | wall s | wall ms per job | per job vs hydra/launcher=ailc |")
    print("|---|---|---|---|")
    names = {"ailc": "one `ailc run -m`, `hydra/launcher=ailc` (2 workers)",
             "submitit_slurm": "one `ailc run -m`, `hydra/launcher=submitit_slurm`, 2 tasks",
             "array": f"the job-array recipe, {args.parts} parts, 2 at once"}  # fmt: skip
    for label, name in names.items():
        print(
            f"| {name} | {times[label]:.1f} | {times[label] / jobs * 1e3:.1f} | "
            f"{times[label] / times['ailc']:.2f}× |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
