"""How a large sweep starts (issue 24, item 2): the time from ``ailc run -m`` to its first
complete job, and the driver's peak memory (VmHWM) by then, for a sweep of N short jobs
(``chapter2 x0=[0.2,1.3] T=2 iterations=2 save=metrics solver=rk4 'seed=range(N)'``). The
sweep is then stopped (SIGTERM: the running jobs record ``interrupted``).

    .venv/bin/python benchmarks/large_sweep.py [--jobs 10000 2000]

Targets: a 10,000-job sweep simulating within 20 s, its driver under 1 GB.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

JOB = ("chapter2", "x0=[0.2,1.3]", "T=2", "iterations=2", "save=metrics", "solver=rk4")


def vm_hwm(pid: int) -> float:
    """The peak resident memory of process ``pid`` so far, in MB (0 once it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def start(n: int) -> tuple[float, float]:
    """(seconds to the first complete job, the driver's peak MB by then) of an N-job sweep."""
    ailc = str(Path(sys.executable).parent / "ailc")
    with tempfile.TemporaryDirectory(prefix="ailc-large-") as tmp:
        sweep = Path(tmp) / "s"
        began = time.perf_counter()
        proc = subprocess.Popen([ailc, "run", "-m", *JOB, f"seed=range({n})",
                                 f"hydra.sweep.dir={sweep}"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)  # fmt: skip
        peak, first = 0.0, None
        while first is None and proc.poll() is None:
            peak = max(peak, vm_hwm(proc.pid))
            if (sweep / "0" / "summary.csv").exists():
                first = time.perf_counter() - began
            time.sleep(0.05)
        peak = max(peak, vm_hwm(proc.pid))
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=120)
    if first is None:
        raise SystemExit(f"{n} jobs: the sweep ended (exit {proc.returncode}) before a job did")
    return first, peak


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--jobs", type=int, nargs="+", default=[10000, 2000])
    args = ap.parse_args(argv)
    start(16)  # the JIT cache warm
    print("| jobs | first job complete after | per job | driver peak |")
    print("|---|---|---|---|")
    for n in args.jobs:
        first, peak = start(n)
        print(f"| {n:,} | {first:.1f} s | {first / n * 1e3:.2f} ms | {peak:.0f} MB |")
    load = os.getloadavg()[0]
    print(
        f"load average {load:.2f}; targets (issue 24, item 2): 10,000 jobs within 20 s, "
        "under 1,024 MB"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
