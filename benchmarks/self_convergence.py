"""Self-convergence of every book experiment under ``solver=trbdf2``: each metric at the
default tolerances against rtol and atol 100× tighter (same dt), and what each costs.

    .venv/bin/python benchmarks/self_convergence.py                  # every experiment (~minutes)
    .venv/bin/python benchmarks/self_convergence.py --only ch2_exp1   # the ids of the catalogue
    .venv/bin/python benchmarks/self_convergence.py --iterations 3    # fewer iterations

For each experiment of the catalogue (``ailc_cli.studies.catalogue.experiments``, chapters 2-6, both
variants where there are two) it runs the book's overrides with ``solver=trbdf2`` at the
defaults and at its ``rtol``/100, ``atol``/100, and prints per experiment the worst relative
difference of each metric over the iterations (fractions as absolute differences), whether
it is within 1 % (fractions 0.01), the statuses, and the simulation time of both against rk4
at the same dt. Metrics below 1e-12 in both runs count as equal.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

FRACTIONS = ("es_bound_fraction", "frac_saturated")
SKIP = ("k", "wall_s", "es_bound_holds_until", "regularised_from")


def worst(a: list[dict], b: list[dict]) -> tuple[str, float, bool]:
    """(metric, its worst difference, all within bounds) of two runs' metric rows."""
    name, value, ok = "", 0.0, True
    for ra, rb in zip(a, b, strict=False):
        for key, x in ra.items():
            if key in SKIP or key.startswith("solver_") or key not in rb:
                continue
            y = rb[key]
            if not (math.isfinite(x) and math.isfinite(y)):
                d = 0.0 if (math.isnan(x) and math.isnan(y)) or x == y else math.inf
            elif key in FRACTIONS:
                d = abs(x - y)
            elif max(abs(x), abs(y)) < 1e-12:
                d = 0.0
            else:
                d = abs(x - y) / max(abs(x), abs(y))
            bound = 0.01
            if d > value:
                name, value = key, d
            ok = ok and d <= bound
    return name, value, ok


def main() -> int:
    from ailc_cli.running.experiment import compose, simulate
    from ailc_cli.studies.catalogue import experiments

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="experiment ids")
    ap.add_argument("--iterations", type=int, default=None, help="instead of the book's")
    args = ap.parse_args()
    print("| experiment | statuses | worst metric | difference | within | rk4 s | trbdf2 s | "
          "tight s |\n|---|---|---|---:|---|---:|---:|---:|")  # fmt: skip
    for ex in experiments():
        if args.only and ex.id not in args.only:
            continue
        base = [*ex.overrides, *([f"iterations={args.iterations}"] if args.iterations else [])]
        cfg = compose(ex.config, base)
        tight = [f"rtol={cfg.rtol / 100:g}", f"atol={cfg.atol / 100:g}"]
        runs = {}
        for label, extra in (("rk4", ["solver=rk4"]), ("trbdf2", ["solver=trbdf2"]),
                             ("tight", ["solver=trbdf2", *tight])):  # fmt: skip
            simulate(ex.config, [*base, *extra, "iterations=1", "T=0.01"])  # compile first
            start = time.perf_counter()
            loop, its, rows = simulate(ex.config, [*base, *extra])
            runs[label] = (its, rows, sum(it.wall_s for it in its), time.perf_counter() - start)
        statuses = "/".join(
            "".join(str(it.status) for it in runs[k][0]) for k in ("trbdf2", "tight")
        )
        name, value, ok = worst(runs["trbdf2"][1], runs["tight"][1])
        print(f"| {ex.id} | {statuses} | {name} | {value:.2g} | {'yes' if ok else 'NO'} | "
              f"{runs['rk4'][2]:.2f} | {runs['trbdf2'][2]:.2f} | {runs['tight'][2]:.2f} |",
              flush=True)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
