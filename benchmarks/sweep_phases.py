"""Where a sweep's time goes per job: ailc's own task function (``ailc_cli.running.app.run_job``:
build the loop, simulate, write the job's folder) against the sweep's wall time, for issue 24
(the sweep overhead).

    .venv/bin/python benchmarks/sweep_phases.py run -m chapter2 'seed=range(64)' iterations=2 \\
        T=2 save=metrics hydra.sweep.dir=/tmp/phases

The arguments are ``ailc``'s. The timer is installed before ``ailc_cli.cli.commands.main`` runs, so
the workers the ailc launcher forks inherit it; each writes its jobs' times to a file of its own
in a temporary folder, summed at the end with the sweep's wall time.
"""

from __future__ import annotations

import functools
import os
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    import ailc_cli.running.app as app
    from ailc_cli.cli.commands import main as ailc

    folder = Path(tempfile.mkdtemp(prefix="ailc-phases-"))
    task = app.run_job

    @functools.wraps(task)
    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return task(*args, **kwargs)
        finally:
            with open(folder / str(os.getpid()), "a") as f:
                f.write(f"{time.perf_counter() - start:.6f}\n")

    app.run_job = timed
    sys.argv = ["ailc", *sys.argv[1:]]
    start = time.perf_counter()
    try:
        ailc()
    except SystemExit:
        pass
    wall = time.perf_counter() - start
    times = [float(x) for f in folder.iterdir() for x in f.read_text().split()]
    print(f"{len(times)} jobs in {wall:.2f} s wall ({os.cpu_count()} CPUs); ailc's task function "
          f"{1000 * sum(times) / max(len(times), 1):.1f} ms per job, "
          f"{sum(times):.2f} s in all", file=sys.stderr)  # fmt: skip


if __name__ == "__main__":
    main()
