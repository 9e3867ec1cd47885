"""Convergence study in the step size: chapter 2 experiment 1, fixed x0, 10 iterations.

    .venv/bin/python benchmarks/convergence.py                 # the tables of docs/convergence.md
    .venv/bin/python benchmarks/convergence.py --csv out.csv   # also the raw numbers
    .venv/bin/python benchmarks/convergence.py --ensemble 0    # the dt sweep alone (~10 s)

For every dt (halved from 2e-3 to 6.25e-5) it runs the experiment through the same API as
``ailc run`` (``ailc_cli.running.experiment.simulate``, RK4, the project's defaults apart from
``dt``, ``x0`` and ``iterations``) and prints per-iteration metrics, their relative difference
against the finest step and an observed order p = log2(|q_h − q_h/2| / |q_h/2 − q_h/4|).

It then reruns every dt from ``--ensemble`` initial states moved by ``--delta`` (1e-12, in six
directions): the relative spread of a metric over that ensemble is its *round-off floor*, what
no step size removes. The closed loop contains (b/2s)·tanh²(s/η)·‖e‖², which acts like b/(2s)
once η(t) = 3e^{−3t} ≪ |s|: each zero crossing of s after t ≈ 3.5 s amplifies any perturbation
(a step size, a last bit) to O(1e-2) in x within ~0.01 s. See docs/convergence.md.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

DTS = (2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)
X0 = (0.2, 1.3)
ITERATIONS = 10
T_WINDOW = 3.5  # before the first s-crossing with η ≪ |s| (η(3.5) = 8e-5): well-posed window
DIVERGED_AT = 1e-8  # |Δx| that marks where two nearby runs part


def _window_s2(loop, it, t_end: float) -> float:
    n = int(round(t_end / (it.t[1] - it.t[0])))
    return float(np.trapezoid(it.signal(loop, "s")[: n + 1] ** 2, it.t[: n + 1]))


# (key, label, value from (loop, iterations, metric rows))
QUANTITIES = [
    ("s2_k1", "∫s² k=1", lambda lp, its, rows: rows[0]["int_s2"]),
    ("s2_k2", "∫s² k=2", lambda lp, its, rows: rows[1]["int_s2"]),
    ("s2_k10", "∫s² k=10", lambda lp, its, rows: rows[-1]["int_s2"]),
    ("s2_sum", "Σ_k ∫s²", lambda lp, its, rows: sum(r["int_s2"] for r in rows)),
    ("e1_k10", "∫e1² k=10", lambda lp, its, rows: rows[-1]["int_e1_sq"]),
    ("maxe1_k10", "max|e1| k=10", lambda lp, its, rows: rows[-1]["max_abs_e1"]),
    ("s2w_k1", f"∫₀^{T_WINDOW:g} s² k=1", lambda lp, its, rows: _window_s2(lp, its[0], T_WINDOW)),
    (
        "s2w_k10",
        f"∫₀^{T_WINDOW:g} s² k=10",
        lambda lp, its, rows: _window_s2(lp, its[-1], T_WINDOW),
    ),
]
KEYS = [q[0] for q in QUANTITIES]


def run(dt: float, x0=X0, iterations: int = ITERATIONS) -> dict:
    """The quantities of one run, plus the plant state traces of k = 1 and the last k."""
    from ailc_cli.running.experiment import simulate

    overrides = [f"dt={dt!r}", f"x0=[{x0[0]!r},{x0[1]!r}]", f"iterations={iterations}"]
    start = time.perf_counter()
    loop, its, rows = simulate("chapter2", overrides)
    wall = time.perf_counter() - start
    if len(rows) != iterations or any(it.status != 0 for it in its):
        raise SystemExit(f"dt={dt}: the run diverged")
    out = {key: float(f(loop, its, rows)) for key, _, f in QUANTITIES}
    e1, s, v = (its[0].signal(loop, name) for name in ("e1", "s", "v"))
    out["s_sign_changes_k1"] = int(np.count_nonzero(np.diff(np.sign(s)) != 0))
    out["max_v_k1"] = float(np.max(np.abs(v)))
    out["wall_s"] = wall
    out["_t"] = its[0].t
    out["_x"] = (its[0].Y[:, :2].copy(), its[-1].Y[:, :2].copy())
    return out


def observed_order(q: list[float]) -> list[float | None]:
    """p_i from q_i, q_i+1, q_i+2 (successive halvings); None where undefined."""
    out: list[float | None] = []
    for i in range(len(q) - 2):
        d1, d2 = abs(q[i] - q[i + 1]), abs(q[i + 1] - q[i + 2])
        out.append(math.log2(d1 / d2) if d1 > 0 and d2 > 0 else None)
    return out


def parting_time(a: dict, b: dict, which: int) -> float:
    """First grid time where the plant states of two runs differ by more than DIVERGED_AT."""
    d = np.max(np.abs(a["_x"][which] - b["_x"][which]), axis=1)
    i = int(np.argmax(d > DIVERGED_AT))
    return float(a["_t"][i]) if d[i] > DIVERGED_AT else math.inf


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--dts", type=float, nargs="+", default=list(DTS))
    ap.add_argument("--ensemble", type=int, default=6, help="perturbed reruns per dt (0: none)")
    ap.add_argument("--delta", type=float, default=1e-12, help="size of the x0 perturbation")
    ap.add_argument(
        "--compare",
        type=float,
        nargs=2,
        default=[1e-3, 2.5e-4],
        metavar="DT",
        help="two dts whose ensembles are compared pairwise (the test's tolerances)",
    )
    ap.add_argument("--csv", help="also write the raw numbers to this CSV file")
    args = ap.parse_args(argv)

    from rich.console import Console
    from rich.table import Table

    console = Console()
    dts = sorted(args.dts, reverse=True)
    results, spreads, worst, means, parting, members = [], [], [], [], [], {}
    for dt in dts:
        r = run(dt)
        results.append(r)
        if args.ensemble:
            angles = 2 * np.pi * np.arange(args.ensemble) / args.ensemble
            moved = [run(dt, (X0[0] + args.delta * math.cos(a), X0[1] + args.delta * math.sin(a)))
                     for a in angles]  # fmt: skip
            ens = {key: np.array([r[key]] + [m[key] for m in moved]) for key in KEYS}
            members[dt] = ens
            worst.append(
                {key: float(np.max(np.abs(v - v[0])) / abs(v[0])) for key, v in ens.items()}
            )
            spreads.append(
                {key: float(np.std(v, ddof=1) / abs(np.mean(v))) for key, v in ens.items()}
            )
            means.append({key: float(np.mean(v)) for key, v in ens.items()})
            parting.append((parting_time(r, moved[0], 0), parting_time(r, moved[0], 1)))
        console.print(f"dt = {dt:g}: done ({r['wall_s']:.1f} s a run)", style="dim")

    fine = results[-1]
    title = f"chapter 2 exp 1, x0 = {list(X0)}, {ITERATIONS} iterations, RK4"
    table = Table(title=title)
    table.add_column("dt", justify="right")
    for _, label, _ in QUANTITIES:
        table.add_column(label, justify="right")
    for r, dt in zip(results, dts, strict=True):
        table.add_row(f"{dt:g}", *[f"{r[key]:.7g}" for key in KEYS])
    table.add_section()
    for r, dt in zip(results[:-1], dts[:-1], strict=True):
        table.add_row(f"rel. diff {dt:g} vs {dts[-1]:g}",
                      *[f"{(r[key] - fine[key]) / fine[key]:+.1e}" for key in KEYS])  # fmt: skip
    table.add_section()
    orders = {key: observed_order([r[key] for r in results]) for key in KEYS}
    for i, dt in enumerate(dts[:-2]):
        cells = ["—" if orders[key][i] is None else f"{orders[key][i]:.2f}" for key in KEYS]
        table.add_row(f"order {dt:g}, /2, /4", *cells)
    if spreads:
        table.add_section()
        for sp, dt in zip(spreads, dts, strict=True):
            table.add_row(f"floor: rel. std, {dt:g}", *[f"{sp[key]:.1e}" for key in KEYS])
        table.add_section()
        for wo, dt in zip(worst, dts, strict=True):
            table.add_row(f"floor: worst, {dt:g}", *[f"{wo[key]:.1e}" for key in KEYS])
        table.add_section()
        last = means[-1]
        for m, dt in zip(means[:-1], dts[:-1], strict=True):
            cells = [f"{(m[key] - last[key]) / last[key]:+.1e}" for key in KEYS]
            table.add_row(f"ens. mean {dt:g} vs {dts[-1]:g}", *cells)
    console.print(table)
    if spreads:
        console.print(f"floor: relative standard deviation over x0 and {args.ensemble} initial "
                      f"states moved by {args.delta:g}, and the worst relative deviation from x0's "
                      f"run; ens. mean: mean over those {args.ensemble + 1} runs")  # fmt: skip
    a, b = args.compare
    if a in members and b in members:
        n_pairs = len(members[a][KEYS[0]]) * len(members[b][KEYS[0]])
        title = f"all {n_pairs} pairs (a run at dt = {a:g}, one at {b:g}): relative difference"
        pairs = Table(title=title)
        pairs.add_column("", justify="right")
        for _, label, _ in QUANTITIES:
            pairs.add_column(label, justify="right")
        rel = {key: np.abs(members[a][key][:, None] - members[b][key][None, :])
               / np.abs(members[b][key][None, :]) for key in KEYS}  # fmt: skip
        pairs.add_row("x0 vs x0", *[f"{rel[key][0, 0]:.1e}" for key in KEYS])
        pairs.add_row("median", *[f"{np.median(rel[key]):.1e}" for key in KEYS])
        pairs.add_row("worst", *[f"{np.max(rel[key]):.1e}" for key in KEYS])
        console.print(pairs)

    chatter = Table(title="chattering, iteration 1 (and where runs from x0 and x0 + δ part)")
    for col in ("dt", "sign changes of s", "max |v|", "parting t, k=1", "parting t, k=10"):
        chatter.add_column(col, justify="right")
    for i, (r, dt) in enumerate(zip(results, dts, strict=True)):
        pk = parting[i] if parting else (math.nan, math.nan)
        chatter.add_row(f"{dt:g}", str(r["s_sign_changes_k1"]), f"{r['max_v_k1']:.3g}",
                        f"{pk[0]:.3f}", f"{pk[1]:.3f}")  # fmt: skip
    console.print(chatter)

    if args.csv:
        cols = ["dt", *KEYS, "s_sign_changes_k1", "max_v_k1", "wall_s"]
        with open(args.csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols + [f"{k}_floor" for k in KEYS] + [f"{k}_ens_mean" for k in KEYS])
            for i, (r, dt) in enumerate(zip(results, dts, strict=True)):
                row = [dt, *[r[c] for c in cols[1:]]]
                if spreads:
                    row += [spreads[i][k] for k in KEYS] + [means[i][k] for k in KEYS]
                w.writerow(row)
        console.print(f"wrote {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
