"""The run function that Hydra (and any Hydra launcher) calls once per job, and the sweep table.

:func:`run_job` takes a composed config and writes one run folder: ``traces.h5``,
``summary.csv``, ``summary.md``, ``config.yaml`` (resolved) and ``run.json`` (status). It
depends only on its config and its Hydra output folder, so the basic, joblib, submitit or Ray
launcher can each run it.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ailc_cli.config import check_values
from ailc_cli.engine import DIVERGED
from ailc_cli.experiment import build_loop, iterate
from ailc_cli.metrics import theorem_bounds
from ailc_cli.tables import read_csv, rich_table, write_atomic, write_tables
from ailc_cli.traces import TraceWriter

# Statuses of the runs finished in this process (the CLI's exit code reads them).
STATUSES: list[str] = []

SUMMARY_COLUMNS = [
    "k", "int_s2", "int_z1_sq", "int_e_q1_sq", "int_e_q2_sq", "int_e1_sq", "max_abs_e1",
    "max_abs_v", "wall_s",
]  # fmt: skip


def run_job(cfg: DictConfig) -> str:
    """Hydra's task function: one job into its Hydra output folder; returns the status."""
    hc = HydraConfig.get()
    out = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    overrides = list(hc.overrides.task)
    console = Console()
    status, rows, diverged = run_folder(cfg, out, overrides, console.is_terminal and not multirun)
    STATUSES.append(status)
    job = hc.job.num if multirun else 0
    _report(console, out, rows, status, diverged, overrides, multirun, job)
    return status


def run_folder(
    cfg: DictConfig, out: Path, overrides: list[str], show_bar: bool = False
) -> tuple[str, list[dict], tuple[int, float] | None]:
    """Simulate ``cfg.iterations`` iterations into the run folder ``out``.

    Writes ``config.yaml``, ``traces.h5``, ``summary.csv``/``.md`` and ``run.json``; returns
    (status, per-iteration metrics, (k, t) of a divergence or None).
    """
    check_values(cfg)
    out.mkdir(parents=True, exist_ok=True)
    loop = build_loop(cfg)
    resolved = OmegaConf.to_yaml(cfg, resolve=True)
    write_atomic(out / "config.yaml", resolved)
    meta = {"config": resolved, "overrides": json.dumps(overrides), "seed": int(cfg.seed),
            "scheme": cfg.scheme, "bounds": json.dumps(theorem_bounds(loop))}  # fmt: skip
    writer = TraceWriter(out / "traces.h5", loop, meta)
    rows: list[dict] = []
    status, diverged = "complete", None
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TextColumn("{task.fields[last]}"),
                  disable=not show_bar) as bar:  # fmt: skip
        task = bar.add_task(f"{cfg.scheme} exp {cfg.experiment.number}", total=cfg.iterations,
                            last="")  # fmt: skip
        for it, metrics in iterate(cfg, loop):
            writer.add(it, metrics)
            rows.append(metrics)
            if it.status == DIVERGED:
                status, diverged = "diverged", (it.k, float(it.t[it.n_valid]))
                break
            last = f"∫s² = {metrics['int_s2']:.3g}" if "int_s2" in metrics else ""
            bar.update(task, advance=1, last=last)
    writer.close(status, diverged)
    write_tables(out, "summary", rows)
    record = {"status": status, "iterations_done": len(rows), "overrides": overrides,
              "scheme": cfg.scheme, "experiment": cfg.experiment.number,
              "info": json.loads(json.dumps(loop.info, default=_plain))}  # fmt: skip
    if diverged:
        record["diverged_k"], record["diverged_t"] = diverged
    write_atomic(out / "run.json", json.dumps(record, indent=2) + "\n")
    return status, rows, diverged


def _plain(value):
    """JSON for numpy values in ``loop.info``."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def _report(console, out, rows, status, diverged, overrides, multirun, job_num) -> None:
    where = f" at k = {diverged[0]}, t = {diverged[1]:.4g}" if diverged else ""
    if multirun:
        last = rows[-1] if rows else {}
        metric = f", int_s2[k={last['k']}] = {last['int_s2']:.4g}" if "int_s2" in last else ""
        print(f"[job {job_num}] {' '.join(overrides) or '(defaults)'}: {status}{where}{metric}"
              f" -> {out}", flush=True)  # fmt: skip
        return
    cols = [c for c in SUMMARY_COLUMNS if rows and c in rows[0]]
    console.print(rich_table(rows, f"{out}  ({status}{where})", cols))
    console.print(f"run folder: {out}")
    if diverged:
        print(f"ailc: the simulation diverged{where}; iterations so far are in {out}",
              file=sys.stderr)  # fmt: skip


class SweepSummary(Callback):
    """After a multirun: ``sweep_summary.csv``/``.md``, one row per job with its overrides,
    status and its last iteration's metrics."""

    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        sweep = Path(config.hydra.sweep.dir)
        rows = []
        jobs = [p for p in sweep.iterdir() if p.is_dir() and p.name.isdigit()]
        for job in sorted(jobs, key=lambda p: int(p.name)):
            row: dict = {"job": int(job.name)}
            ov = job / ".hydra" / "overrides.yaml"
            row["overrides"] = " ".join(OmegaConf.load(ov)) if ov.exists() else ""
            run = job / "run.json"
            row["status"] = json.loads(run.read_text())["status"] if run.exists() else "failed"
            summary = job / "summary.csv"
            if summary.exists():
                last = read_csv(summary)[-1]
                row.update({k: float(v) for k, v in last.items()})
            rows.append(row)
            STATUSES.append(row["status"])
        if rows:
            write_tables(sweep, "sweep_summary", rows)
            wanted = ["job", "overrides", "status", *SUMMARY_COLUMNS[:-1]]
            cols = [c for c in wanted if c in rows[0]]
            Console().print(rich_table(rows, f"sweep {sweep}", cols))
