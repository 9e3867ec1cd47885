"""A property-based test of the command-line path (issue 12, item 10): override sets drawn over
each experiment's own keys and hostile values (wrong types, NaN, inf, huge and tiny numbers,
lists of the wrong length, unknown, added and deleted keys) either run (exit 0), diverge
(exit 3) or are refused (exit 2, one line, nothing written): never a traceback, never a failed
run, and every folder left behind keeps the run folder's promises (tests/promises.py).

Runs in-process through ``ailc_cli.cli.commands.main``; derandomized with a fixed number of
examples.
"""

from __future__ import annotations

import contextlib
import io
import signal
from itertools import count
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf import DictConfig, ListConfig

from ailc_cli.cli.commands import main
from ailc_cli.config.checks import experiments
from ailc_cli.running.experiment import compose
from tests.promises import check_run_folder

EXAMPLES = 20  # per experiment

# Hostile values as typed on a command line. Deliberately no mid-sized T or iteration count:
# a drawn run must stay short (a huge one is refused by the memory and disk estimate).
NUMBERS = ["0", "-1", "-0.5", "1e-300", "1e300", "nan", "inf", "-inf", ".nan", "2", "0.5",
           "10", "123456789012345678901234567890", "1" * 400, "abc", "true", "null", "[1,2]",
           "[]", "[nan]", "'3'"]  # fmt: skip
STEPS = ["nan", "inf", "-1", "0", "1e-300", "1e300", "2e-3", "0.003", "abc", "[1]"]
LISTS = ["[]", "[1]", "[1,2]", "[1,2,3]", "[nan,1]", "[inf,0]", "[[0,1]]", "[[0,1],[1,0]]",
         "[[nan,1],[0,1]]", "[a,b]", "1", "null"]  # fmt: skip
STRINGS = ["bogus", "''", "1", "null", "[x]"]


def _leaves(cfg, prefix: str = "") -> dict[str, object]:
    """Dotted key -> default value of every leaf outside ``hydra``."""
    found: dict[str, object] = {}
    for key, value in cfg.items():
        path = f"{prefix}{key}"
        if path == "hydra":
            continue
        if isinstance(value, DictConfig):
            found.update(_leaves(value, f"{path}."))
        else:
            found[path] = value
    return found


def _plausible(default) -> list[str]:
    """Values of the default's type near it, or far (1e3×, which may diverge): most run."""
    if isinstance(default, bool) or not isinstance(default, int | float):
        return []
    return [repr(type(default)(default * f)) for f in (0.5, 2, 1.5, 1e3)]


def _values_for(key: str, default) -> list[str]:
    if key in ("T", "dt"):
        return STEPS
    if key == "iterations":
        return ["0", "-1", "1.5", "1e20", "100000000000", "abc", "nan", "2"]
    if isinstance(default, ListConfig) or default is None:
        return LISTS + NUMBERS[:8]
    if isinstance(default, str):
        return STRINGS + NUMBERS[:4]
    return NUMBERS


def _override_sets(name: str) -> st.SearchStrategy[list[str]]:
    leaves = _leaves(compose(name, ["iterations=1"]))
    keyed = st.sampled_from(sorted(leaves)).flatmap(
        lambda key: st.sampled_from(_values_for(key, leaves[key])).map(lambda v: f"{key}={v}")
    )
    strange = st.sampled_from(["newkey=1", "+newkey=1", "~q", "~T", "~plant", "q.r=1",
                               "++x=2", "exp=9", "law=nowhere", "variant=other", "=1", "q=[1,2",
                               "q=${oops}", "qé=1", "replace=maybe", "seed=-1",
                               "seed=9223372036854775808", "+hydra.job.env_set.A=1"])  # fmt: skip
    hostile = st.lists(st.one_of(keyed, keyed, keyed, strange), min_size=1, max_size=3)
    near = {k: _plausible(v) for k, v in leaves.items() if k not in ("T", "dt", "iterations")}
    near_keys = sorted(k for k, values in near.items() if values)
    plausible = st.sampled_from(near_keys).flatmap(
        lambda key: st.sampled_from(near[key]).map(lambda v: f"{key}={v}")
    )
    return st.one_of(hostile, st.lists(plausible, min_size=1, max_size=2))


@pytest.fixture
def restore_signals():
    """ailc installs its SIGINT and SIGTERM handlers; give pytest its own back."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, handler in saved.items():
        signal.signal(s, handler)


def _ailc(args: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(args)
        except SystemExit as exc:
            return int(exc.code or 0), err.getvalue()
    return 0, err.getvalue()


@pytest.mark.parametrize("name", sorted(experiments()))
def test_hostile_override_sets_never_crash_and_never_leave_a_wrong_folder(
    name, tmp_path_factory, restore_signals
):
    root = tmp_path_factory.mktemp(f"fuzz_{name}")
    numbers = count()

    @settings(max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))  # fmt: skip
    @given(_override_sets(name))
    def check(overrides: list[str]) -> None:
        folder = Path(root) / f"run{next(numbers)}"
        code, err = _ailc(["run", name, "iterations=1", *overrides, f"hydra.run.dir={folder}"])
        assert code in (0, 2, 3), (overrides, code, err)
        assert "Traceback" not in err, (overrides, err)
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("ailc: error: "), (overrides, err)
            assert not folder.exists(), (overrides, "a refused run wrote its folder")
        else:
            check_run_folder(folder)

    check()


# Hydra's own keys as a user may type them: allowed, refused, hostile values, sweeps, deletions
HYDRA = ["hydra.sweep.subdir=${seed}", "hydra.sweep.subdir=.", "hydra.output_subdir=../v",
         "hydra.output_subdir=null", "hydra.job.chdir=true", "hydra.job.chdir=false",
         "hydra.job.name=mine", "+hydra.job.env_set.A=1", "~hydra.job.name",
         "hydra/launcher=basic", "hydra/launcher=nowhere", "hydra.launcher.n_jobs=1",
         "hydra.verbose=true", "hydra/sweeper=basic", "hydra.sweeper.max_batch_size=1",
         "hydra.runtime.output_dir=/tmp", "hydra.searchpath=[x]", "hydra.mode=MULTIRUN",
         "hydra.mode=RUN", "hydra/job_logging=disabled", "hydra.job_logging.root.level=ERROR",
         "hydra.job.config.override_dirname.kv_sep=:", "+hydra.callbacks.x={}",
         "hydra.sweep.dir=a,b", "hydra.run.dir=''", "hydra.job.num=7", "hydra=1"]  # fmt: skip


@settings(max_examples=30, derandomize=True, database=None, deadline=None,
          suppress_health_check=list(HealthCheck))  # fmt: skip
@given(st.lists(st.sampled_from(HYDRA), min_size=1, max_size=3))
def test_hydra_overrides_are_honoured_or_refused_never_a_wrong_folder(overrides):
    """A single run with Hydra's own keys runs into the folder it names and keeps its
    promises, or is refused (exit 2, one line, nothing written)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        with contextlib.chdir(tmp):
            code, err = _ailc(["run", "chapter2", "iterations=1", "T=0.2", *overrides,
                               f"hydra.run.dir={folder}"])  # fmt: skip
        assert code in (0, 2), (overrides, code, err)
        assert "Traceback" not in err, (overrides, err)
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("ailc: error: "), (overrides, err)
            assert not folder.exists() and sorted(Path(tmp).iterdir()) == [], overrides
        else:  # everything it wrote is in its folder
            assert sorted(Path(tmp).iterdir()) == [folder], overrides
            check_run_folder(folder)


@pytest.mark.serial  # sweeps in subprocesses, on both cores
@settings(max_examples=3, derandomize=True, database=None, deadline=None,
          suppress_health_check=list(HealthCheck))  # fmt: skip
@given(st.lists(st.sampled_from(["rename", "truncate", "garble", "delete", "edit_summary",
                                 "delete_run_json", "none"]), min_size=3, max_size=3))  # fmt: skip
def test_status_and_resume_after_tampering_keep_the_sweeps_promises(tampers):
    """A 3-job sweep whose job folders are tampered with at random: ``ailc status`` counts the
    tampered as not complete, ``resume=true`` completes every job, and the sweep folder keeps
    its promises (every job folder a run folder's, the summary describing the folders)."""
    import tempfile

    from tests.conftest import run_ailc
    from tests.promises import TAMPERS, check_sweep_folder

    args = ["run", "-m", "chapter2", "seed=0,1,2", "iterations=1", "T=0.3", "hydra.sweep.dir=S"]
    with tempfile.TemporaryDirectory() as tmp:
        run = lambda *a: run_ailc(list(a), Path(tmp), {"COLUMNS": "200"})  # noqa: E731
        assert run(*args).returncode == 0
        sweep = Path(tmp) / "S"
        for n, how in enumerate(tampers):
            if how != "none":
                TAMPERS[how](sweep / str(n))
        intact = tampers.count("none")
        r = run("status", "S")
        assert f"3 jobs: 0 running, {intact} complete" in r.stdout, (tampers, r.stdout)
        r = run(*args, "resume=true")
        assert r.returncode == 0, (tampers, r.stderr)
        assert r.stdout.count("[job ") == 3 - intact, (tampers, r.stdout)
        assert "3 jobs: 0 running, 3 complete" in run("status", "S").stdout
        check_sweep_folder(sweep)
