"""What a run folder promises (docs/run-folder.md, "What a run folder promises"), as one check
that the tests of faults, signals and hostile input apply to every folder they leave behind."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import h5py
import yaml

from ailc_cli.records.manifest import damage
from ailc_cli.running.app import job
from ailc_cli.running.folder import foreign, lock_alive

STATUSES = {"running", "complete", "diverged", "interrupted", "failed", "not run"}  # written
READ = STATUSES | {"changed"}  # what a folder can be read as


def _status(path: Path) -> str | None:
    """The status a trace file says, or None if it does not open."""
    try:
        with h5py.File(path, "r") as f:
            return str(f.attrs["status"])
    except (OSError, KeyError):
        return None


def check_run_folder(folder: Path) -> None:
    """Assert the promises of one run folder whose process has ended."""
    names = {p.name for p in folder.iterdir()}
    strays = {n for n in names if n.endswith(".part") and n != "traces.h5.part"}
    assert not strays, f"stray temporary files {strays} in {folder}"
    # a lock outlives only a process that was killed; the next run takes it over
    assert not lock_alive(folder / ".ailc.lock"), f"a live lock in {folder}"
    assert not [n for n in names if n.startswith(".ailc.lock.")], f"a stale lock in {folder}"
    assert not {"traces.h5", "traces.h5.part"} <= names, f"two trace files in {folder}"
    if "traces.h5.part" in names:  # a .part never says complete
        assert _status(folder / "traces.h5.part") != "complete", folder
    run = json.loads((folder / "run.json").read_text()) if "run.json" in names else None
    if run is not None:
        assert run["status"] in STATUSES, run
    config = folder / "config.yaml"
    metrics_only = config.exists() and yaml.safe_load(config.read_text()).get("save") == "metrics"
    if metrics_only:  # save=metrics: no trace file at all
        assert not {"traces.h5", "traces.h5.part"} & names, folder
    if "traces.h5" in names:
        with h5py.File(folder / "traces.h5", "r") as f:  # a final trace file opens
            status = str(f.attrs["status"])
            assert status in STATUSES, status
            if status == "complete":  # what the save mode keeps (format 1: everything)
                cfg = yaml.safe_load(f.attrs["config"])
                n, ks, kept = cfg["iterations"], cfg.get("save_iterations"), cfg.get("save_signals")
                saved = range(1, n + 1) if ks is None else sorted({n if k == -1 else k for k in ks})
                assert sorted(f["iterations"]) == [f"k{k:03d}" for k in saved], folder
                assert len(f["metrics"]) == n
                for group in f["iterations"].values():
                    assert kept is None or set(group) <= {"t", "x0", *kept}, (folder, set(group))
            overrides = json.loads(f.attrs["overrides"])
        hydra_overrides = folder / ".hydra" / "overrides.yaml"
        if hydra_overrides.exists():  # one run: the trace file's overrides are the folder's
            assert yaml.safe_load(hydra_overrides.read_text()) == overrides, folder
    if run is not None and run["status"] in ("complete", "diverged") and not metrics_only:
        assert _status(folder / "traces.h5") == run["status"], folder
        assert (folder / "summary.csv").read_text().count("\n") == run["iterations_done"] + 1
    if run is not None and run["status"] in ("complete", "diverged"):
        # what a finished run wrote is there as it wrote it, and nothing else is in its folder
        assert not damage(folder, run), (folder, damage(folder, run))
    assert not foreign(folder), (folder, foreign(folder))


def check_sweep_folder(sweep: Path) -> None:
    """Assert the promises of a sweep folder whose processes have ended: every job folder keeps
    a run folder's, and a summary, where there is one, describes the folders as they are."""
    jobs = sorted((p for p in sweep.iterdir() if p.name.isdigit()), key=lambda p: int(p.name))
    for folder in jobs:
        assert folder.is_dir() and not folder.is_symlink(), folder
        check_run_folder(folder)
    summary = sweep / "sweep_summary.csv"
    if summary.exists():
        rows = list(csv.DictReader(summary.open()))
        for row in rows:
            status = job(sweep / row["job"])[0]
            assert status in READ and row["status"] == status, (sweep, row["job"], status)


def _garble(path: Path) -> None:
    path.write_bytes(bytes(path.stat().st_size))  # the same size, other bytes


# What happens to a finished job's files after its run (copies, hands, disks), by name: each
# leaves a folder that status and resume must not take for complete
TAMPERS = {
    "rename": lambda f: (f / "traces.h5").rename(f / "traces.h5.part"),
    "truncate": lambda f: (f / "traces.h5").write_bytes((f / "traces.h5").read_bytes()[:4096]),
    "garble": lambda f: _garble(f / "traces.h5"),
    "delete": lambda f: (f / "traces.h5").unlink(),
    "edit_config": lambda f: (f / "config.yaml").write_text(
        (f / "config.yaml").read_text() + "# edited\n"
    ),  # fmt: skip
    "edit_summary": lambda f: (f / "summary.csv").write_text("k,int_s2\n1,0\n"),
    "delete_summary": lambda f: (f / "summary.csv").unlink(),
    "delete_run_json": lambda f: (f / "run.json").unlink(),
}
