"""Where a sweep's time goes per job, for issue 24 (the sweep overhead): the driver's checks
before the launch, and in each worker ailc's task function (``ailc_cli.running.app.run_job``:
build the loop, simulate, write the job's folder) inside the launcher's own part of the
worker's task (:func:`hydra_plugins.ailc_launcher.ailc_launcher._job`: ``job_config`` sets the
handed-over config's Hydra node, ``run_owned`` does Hydra's ``run_job``: the job's Hydra node,
its ``.hydra/`` files, logging, the working directory), printed as the whole task less ailc's
task function, with the job logging's share of it; the rest of the wall time is the driver's
own (forking, collecting) and the workers' start and end.

    .venv/bin/python benchmarks/sweep_phases.py run -m chapter2 'x0=[0.2,1.3]' T=2 iterations=2 \\
        save=metrics solver=rk4 'seed=range(128)' hydra.sweep.dir=/tmp/phases

The arguments are ``ailc``'s. The timers are installed before ``ailc_cli.cli.commands`` is
imported (Hydra re-executes the launcher's module when it scans its plugins, so it is timed
through the functions it imports), and the workers the ailc launcher forks inherit them; each
writes its times to a file of its own in a temporary folder, summed at the end with the sweep's
wall time. The timers cost a few microseconds per call.
"""

from __future__ import annotations

import collections
import functools
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path


def _timed(func: Callable, tag: str, folder: Path) -> Callable:
    """``func``, appending its wall time under ``tag`` to this process's file in ``folder``."""

    @functools.wraps(func)
    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return func(*args, **kwargs)
        finally:
            with open(folder / str(os.getpid()), "a") as f:
                f.write(f"{tag} {time.perf_counter() - start:.6f}\n")

    return timed


def main() -> None:
    import hydra.core.utils as hydra_utils

    import ailc_cli.config.jobs as jobs
    import ailc_cli.running.app as app
    import ailc_cli.running.pool as pool

    folder = Path(tempfile.mkdtemp(prefix="ailc-phases-"))
    jobs.check = _timed(jobs.check, "driver: compose and check every job", folder)
    hydra_utils.configure_log = _timed(hydra_utils.configure_log, "worker: job logging", folder)
    app.run_job = _timed(app.run_job, "worker: ailc's task function", folder)
    serve = pool._serve

    def timed_serve(conn, parent, started, fn, args, reuse):
        return serve(conn, parent, started, _timed(fn, "worker: the whole task", folder), args,
                     reuse)  # fmt: skip

    pool._serve = timed_serve
    from ailc_cli.cli.commands import main as ailc

    sys.argv = ["ailc", *sys.argv[1:]]
    start = time.perf_counter()
    try:
        ailc()
    except SystemExit:
        pass
    wall = time.perf_counter() - start
    total: dict[str, float] = collections.defaultdict(float)
    calls: collections.Counter = collections.Counter()
    for path in folder.iterdir():
        for line in path.read_text().splitlines():
            tag, seconds = line.rsplit(" ", 1)
            total[tag] += float(seconds)
            calls[tag] += 1
    n = calls["worker: the whole task"]
    print(f"{n} jobs in {wall:.2f} s wall ({len(os.sched_getaffinity(0))} CPUs), "
          f"{1000 * wall / max(n, 1):.1f} ms of wall time per job; per job:",
          file=sys.stderr)  # fmt: skip
    total["worker: the launcher's own (job_config, run_owned)"] = (
        total["worker: the whole task"] - total["worker: ailc's task function"]
    )
    for tag in sorted(total):
        print(f"  {tag}: {1000 * total[tag] / max(n, 1):.1f} ms", file=sys.stderr)


if __name__ == "__main__":
    main()
