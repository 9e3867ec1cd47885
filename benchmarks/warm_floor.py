"""How close a warm ``ailc run chapter2`` can come to issue 10's yardstick.

    .venv/bin/python benchmarks/warm_floor.py [--reps 7]

Times, each in a fresh process, interleaved, medians of ``--reps``:

- ``yardstick``: ``import numpy, numba, h5py, hydra, omegaconf, rich`` (issue 10's imports,
  ``bench.WARM_IMPORTS``);
- ``+ numba load``: the same (with the cyclic collector off, as ``ailc`` starts), then what
  numba does before it can run any cached function (``target_context.refresh()``: its typing
  and lowering registries, and with them ``numba.np.arraymath``'s BLAS check, which imports
  ``scipy.linalg``);
- ``+ compose``: the same, then one Hydra composition of the experiment (``hydra.compose``);
- ``ailc run chapter2`` (``bench.WARM``: warm JIT cache, its default 10 iterations).

The ``+ compose`` process does nothing a run could leave out while it still loads a cached
numba loop and composes its config with Hydra; its ratio to ``yardstick + simulation`` is the
floor of the warm-run ratio that ``bench.py`` reports. Each step's ratio is its median plus the
run's simulation time (the steps simulate nothing) over ``yardstick + simulation``.
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from bench import WARM, WARM_IMPORTS  # noqa: E402 - the yardstick and the run bench.py times

IMPORTS = f"import {', '.join(WARM_IMPORTS)}"
RUN = f"ailc run {' '.join(WARM)}"
LOAD = "from numba.core.registry import cpu_target; cpu_target.target_context.refresh()"
COMPOSE = (
    "from hydra import compose, initialize_config_dir; "
    f"initialize_config_dir(config_dir={str(ROOT / 'conf')!r}, version_base='1.3').__enter__(); "
    f"compose({WARM[0]!r}, return_hydra_config=True)"
)
OFF = "import gc; gc.disable()"  # as ailc starts (ailc_cli/__main__.py)
STEPS = {
    "yardstick": IMPORTS,
    "+ numba load": f"{OFF}; {IMPORTS}; {LOAD}",
    "+ compose": f"{OFF}; {IMPORTS}; {LOAD}; {COMPOSE}",
}


def wall(cmd: list[str], **kw) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, **kw)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=7)
    args = ap.parse_args()
    env = dict(os.environ, PYTHONPATH=str(ROOT), AILC_CONF_DIR=str(ROOT / "conf"))
    times: dict[str, list[float]] = {k: [] for k in [*STEPS, RUN]}
    sims = []
    with tempfile.TemporaryDirectory(prefix="ailc-floor-") as tmp:
        run = [sys.executable, "-m", "ailc_cli", "run", *WARM]
        subprocess.run([*run, f"hydra.run.dir={tmp}/warm-up"], check=True, capture_output=True,
                       env=env, cwd=ROOT)  # fmt: skip
        for rep in range(args.reps):
            for name, code in STEPS.items():
                times[name].append(wall([sys.executable, "-c", code], env=env, cwd=ROOT))
            folder = f"{tmp}/{rep}"
            times[RUN].append(wall([*run, f"hydra.run.dir={folder}"], env=env, cwd=ROOT))
            with open(f"{folder}/summary.csv") as f:
                sims.append(sum(float(r["wall_s"]) for r in csv.DictReader(f)))
    sim = statistics.median(sims)
    budget = statistics.median(times["yardstick"]) + sim
    print(f"simulation (Σ wall_s) {sim:.3f} s; yardstick + simulation {budget:.3f} s; "
          f"load average {os.getloadavg()[0]:.1f}")  # fmt: skip
    for name, samples in times.items():
        median = statistics.median(samples)
        simulated = median if name == RUN else median + sim  # the steps simulate nothing
        print(f"{name:18s} {median:6.3f} s  ratio {simulated / budget:4.2f}  "
              f"{[round(s, 2) for s in samples]}")  # fmt: skip


if __name__ == "__main__":
    main()
