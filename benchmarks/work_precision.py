"""Work-precision of chapter 2 and 3's loops: error against simulation time, for rk4 at several
dt and trbdf2 at several tolerances (docs/convergence.md, section 5).

    .venv/bin/python benchmarks/work_precision.py              # both chapters (~5 min)
    .venv/bin/python benchmarks/work_precision.py --out DIR    # where the figure goes

Each case is the experiment's exp 1 from x0 = [0.2, 1.3], two iterations, with η floored at
eta_min = 9e-7 for every solver (so that all solve the same equations: trbdf2's default
floor, which rk4 does not take unless asked). The reference is trbdf2 at rtol 1e-11, atol
1e-14. The error of a run is the larger of the worst relative error of ∫s² over the
iterations and the worst |Δx| of the plant's states at the grid points the runs share
(t = 0, 1e-3, ...); its time is the simulation alone (wall_s, compiled). Writes
``work_precision.png`` and ``.pdf`` and prints the table.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

CASES = {"chapter2": ["exp=1"], "chapter3": ["exp=1"]}
COMMON = ["x0=[0.2,1.3]", "iterations=2", "eta_min=9e-7"]
RK4_DTS = (2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4)
TOLERANCES = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10)


def run(name: str, extra: list[str]):
    from ailc_cli.running.experiment import simulate

    simulate(name, [*CASES[name], *COMMON, *extra, "iterations=1", "T=0.01"])  # compiled
    _, its, rows = simulate(name, [*CASES[name], *COMMON, *extra])
    return its, rows


def error(its, rows, ref_its, ref_rows) -> float:
    worst = 0.0
    for it, row, rit, rrow in zip(its, rows, ref_its, ref_rows, strict=True):
        worst = max(worst, abs(row["int_s2"] - rrow["int_s2"]) / abs(rrow["int_s2"]))
        every = int(round(1e-3 / (it.t[1] - it.t[0]))) if it.t[1] - it.t[0] < 1e-3 else 1
        ref_every = 1 if every > 1 else int(round((it.t[1] - it.t[0]) / 1e-3))
        mine, theirs = it.Y[::every, :2], rit.Y[::ref_every, :2]
        n = min(len(mine), len(theirs))
        worst = max(worst, float(np.max(np.abs(mine[:n] - theirs[:n]))))
    return worst


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, axes = plt.subplots(1, len(CASES), figsize=(10, 4))
    print("| case | solver | setting | error | simulation s |\n|---|---|---|---:|---:|")
    for ax, name in zip(axes, CASES, strict=True):
        ref_its, ref_rows = run(name, ["solver=trbdf2", "rtol=1e-11", "atol=1e-14"])
        for solver, settings in (("rk4", RK4_DTS), ("trbdf2", TOLERANCES)):
            xs, ys = [], []
            for value in settings:
                extra = ([f"dt={value}"] if solver == "rk4" else
                         [f"rtol={value}", f"atol={value * 1e-3:g}"])  # fmt: skip
                its, rows = run(name, [f"solver={solver}", *extra])
                if len(its) < 2 or any(it.status for it in its):
                    print(f"| {name} | {solver} | {extra[0]} | did not complete | |")
                    continue
                err, wall = error(its, rows, ref_its, ref_rows), sum(it.wall_s for it in its)
                print(f"| {name} | {solver} | {extra[0]} | {err:.2g} | {wall:.3f} |", flush=True)
                xs.append(wall)
                ys.append(max(err, 1e-16))
                ax.annotate(extra[0].split("=")[1], (wall, ys[-1]), fontsize=7)
            ax.loglog(xs, ys, "o-", label=solver)
        ax.set(title=f"{name} exp 1, 2 iterations (η ≥ 9e-7)", xlabel="simulation time (s)",
               ylabel="error against trbdf2 at rtol 1e-11")  # fmt: skip
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "pdf"):
        fig.savefig(args.out / f"work_precision.{ext}", dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
