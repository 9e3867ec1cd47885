"""``ailc tune NAME [overrides] KEY=interval(a,b) ... objective=METRIC trials=N`` (Optuna).

Searches the keys given as ``KEY=interval(a,b)`` (floats in [a, b]), ``KEY=range(a,b[,step])``
(whole numbers a, a+step, ... below b: b is excluded, as in Hydra's ``range``) or
``KEY=tag(log,interval(a,b))`` / ``tag(log,range(a,b))`` (a log scale, a > 0) with Optuna's
TPE sampler, minimising METRIC (a column of ``summary.csv``) of the last iteration.

Before anything runs, every other override is checked as ``ailc run`` checks it, with every
search key at each end of its range (every corner, :func:`ailc_cli.config.jobs.check`), the
disk room of the trials and METRIC against the columns the scheme writes. Each trial is one
run folder ``DIR/trials/NNNN`` (written by :func:`ailc_cli.running.app.run_folder`, so
``ailc run`` reproduces it) run in a forked worker of the pool (:mod:`ailc_cli.running.pool`),
as many at once as this process has CPUs: a batch is asked from the study, run, and told. A
diverged or failed trial (a killed worker included) is an Optuna
``FAIL``. The study is ``DIR/study.db``: a rerun with a larger ``trials=N`` (the total)
continues it; one with another experiment, other overrides, search space or objective is
refused. ``DIR`` gets ``trials.csv``, ``best.yaml`` and ``objective.png``/``.pdf``.
``user=FOLDER`` (components of one's own, docs/extending.md) is an override like the others:
it joins every check and trial as it joins ``ailc run``, and best.yaml keeps it.

Exit codes: 0 done (some trial complete), 1 every trial failed, 2 bad input, 130/143 an
interrupt (after the finished trials were recorded).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

from ailc_cli.errors import ConfigError
from ailc_cli.running.app import RunFailed, run_folder
from ailc_cli.running.experiment import build_loop, compose

if TYPE_CHECKING:
    import optuna
    from hydra.core.override_parser.types import Override
    from omegaconf import DictConfig

    from ailc_cli.config.jobs import Job

USAGE = ("ailc tune NAME [key=value ...] KEY=interval(a,b)|range(a,b)|tag(log,interval(a,b)) "
         "... objective=METRIC trials=N [sampler_seed=S] [out=DIR]")  # fmt: skip
STUDY = "ailc"  # the study's name in study.db
NOT_METRICS = ("k", "wall_s")  # summary columns that say nothing about the result


@dataclass(frozen=True)
class Search:
    """One search key: floats in [low, high], or whole numbers low, low+step, ..., high."""

    key: str
    low: float
    high: float
    log: bool
    step: int | None  # None: a float interval

    def spec(self) -> str:
        """The range as Hydra writes it (b excluded for a range)."""
        if self.step is None:
            inner = f"interval({self.low!r},{self.high!r})"
        else:
            stop = int(self.high) + 1
            inner = f"range({self.low},{stop}{f',{self.step}' if self.step != 1 else ''})"
        return f"tag(log,{inner})" if self.log else inner

    def distribution(self) -> optuna.distributions.BaseDistribution:
        from optuna.distributions import FloatDistribution, IntDistribution

        if self.step is None:
            return FloatDistribution(self.low, self.high, log=self.log)
        return IntDistribution(int(self.low), int(self.high), log=self.log, step=self.step)


@dataclass
class Plan:
    """A checked tuning job: what to run and where."""

    name: str
    fixed: list[str]  # the overrides that are not searched, as typed
    space: list[Search]
    objective: str
    trials: int
    sampler_seed: int
    out: Path
    done: int  # trials the study in out already finished
    cfg: DictConfig  # one checked config (to compile the loop before forking)

    def attrs(self) -> dict:
        """What a study's folder must agree on to be continued."""
        return {"experiment": self.name, "overrides": sorted(self.fixed),
                "search": {s.key: s.spec() for s in self.space},
                "objective": self.objective}  # fmt: skip


def _fail(message: str) -> int:
    print(f"ailc: error: {message}", file=sys.stderr)
    return 2


def _whole(key: str, text: str | None, low: int, high: int) -> int:
    if text is None or not re.fullmatch(r"[0-9]{1,20}", text) or not low <= int(text) <= high:
        shown = "nothing" if text is None else repr(text)
        raise ConfigError(f"{key}: expected a whole number in [{low}, {high}], got {shown}")
    return int(text)


def search_of(o: Override) -> Search:
    """The search range of a sweep override, or ConfigError naming its key."""
    from hydra.core.override_parser.types import IntervalSweep, RangeSweep

    key, value, typed = o.key_or_group, o.value(), o.input_line
    kinds = "interval(a,b), range(a,b) or tag(log,interval(a,b))"
    if not isinstance(value, IntervalSweep | RangeSweep) or value.tags - {"log"}:
        raise ConfigError(f"{key}: ailc tune searches {kinds}, not {typed}")
    log = "log" in value.tags
    if isinstance(value, IntervalSweep):
        low, high = value.start, value.end
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ConfigError(f"{key}: interval(a,b) needs finite a < b, got {typed}")
        step = None
    else:
        low, stop, step = value.start, value.stop, value.step
        if not all(isinstance(v, int) for v in (low, stop, step)) or step < 1:
            raise ConfigError(f"{key}: range(a,b[,step]) needs whole numbers and a step ≥ 1, "
                              f"got {typed} (a float range is interval(a,b))")  # fmt: skip
        if stop <= low:
            raise ConfigError(f"{key}: {typed} holds no value (b is excluded, as in Hydra)")
        if log and step != 1:
            raise ConfigError(f"{key}: a log range needs step 1, got {typed}")
        high = low + step * ((stop - 1 - low) // step)
    if log and low <= 0:
        raise ConfigError(f"{key}: a log scale needs a > 0, got {typed}")
    return Search(key, low, high, log, step)


def _split(overrides: list[str]) -> tuple[dict[str, str], list[str], list[Search]]:
    """(tune's own options, the fixed overrides as typed, the search keys)."""
    from ailc_cli.config.jobs import is_hydra, parse

    options: dict[str, str] = {}
    rest = []
    for o in overrides:
        key, _, value = o.partition("=")
        if key in ("objective", "trials", "sampler_seed", "out"):
            if key in options:
                raise ConfigError(f"{key}: given twice")
            options[key] = value.strip()
        else:
            rest.append(o)
    fixed, space, seen = [], [], set()
    for text, o in zip(rest, parse(rest), strict=True):
        key = o.key_or_group
        if is_hydra(key):
            raise ConfigError(f"{key}: ailc tune writes its trials into out=DIR; Hydra's own "
                              "options do not apply")  # fmt: skip
        if key in seen:
            raise ConfigError(f"{key}: given twice")
        seen.add(key)
        if o.is_sweep_override():
            space.append(search_of(o))
        else:
            fixed.append(text)
    if not space:
        raise ConfigError(f"ailc tune needs a key to search: {USAGE}")
    return options, fixed, space


def _checked(name: str, fixed: list[str], space: list[Search]) -> list[Job]:
    """Every corner of the search space composed and validated with the fixed overrides."""
    from ailc_cli.config.jobs import as_hydra, check, with_user

    ends = [f"{s.key}={_text(s.low, s)},{_text(s.high, s)}" for s in space]
    try:
        return check(name, as_hydra(with_user(name, [*fixed, *ends])), multirun=True)
    except ConfigError as exc:
        s = next((s for s in space if str(exc).startswith(f"{s.key}:")), None)
        raise ConfigError(f"{exc} (an end of {s.key}={s.spec()})" if s else str(exc)) from None


def _text(value: float, s: Search) -> str:
    """A search value as an override value (floats exactly: repr round-trips)."""
    return repr(float(value)) if s.step is None else str(int(value))


def columns(cfg: DictConfig) -> list[str]:
    """The per-iteration metric columns the scheme of ``cfg`` writes (those of an iteration
    with no valid point: nothing is simulated)."""
    import numpy as np

    from ailc_cli.engine.loop import COMPLETE, Iteration
    from ailc_cli.records.metrics import iteration_metrics
    from ailc_cli.running.experiment import build_loop

    loop = build_loop(cfg)
    traces = np.zeros((1, len(loop.states))), np.zeros((1, len(loop.signals)))
    empty = Iteration(0, np.zeros(1), *traces, np.zeros(loop.n_plant), COMPLETE, 0, 0.0)
    return [c for c in iteration_metrics(loop, empty) if c not in NOT_METRICS]


def _open_study(out: Path) -> optuna.Study | None:
    """The study in ``out``, None for a folder that does not exist or is empty."""
    import optuna

    from ailc_cli.running.folder import FolderError, check_path, contents

    check_path(out, "out")
    if out.exists() and not out.is_dir():
        raise FolderError(f"out: {out} is a file, not a folder")
    if not out.is_dir() or not contents(out):
        return None
    if not (out / "study.db").is_file():
        raise FolderError(f"out: {out} holds files but no study.db (not a tune folder); "
                          "choose another out=")  # fmt: skip
    if not _holds_study(out / "study.db"):  # read-only: a refused study.db is left as it was
        raise FolderError(f"out: {out / 'study.db'} is not a readable study of ailc tune "
                          "(no study named ailc in it)")  # fmt: skip
    try:
        return optuna.load_study(study_name=STUDY, storage=_storage(out))
    except Exception as exc:  # noqa: BLE001 - SQLAlchemy's, Alembic's or Optuna's errors
        raise FolderError(f"out: {out / 'study.db'} is not a readable study "
                          f"({type(exc).__name__})") from None  # fmt: skip


def _holds_study(db: Path) -> bool:
    """Whether ``db`` is an SQLite file holding Optuna's study :data:`STUDY`, read without
    writing (Optuna's own load writes its tables into an empty or foreign file first)."""
    import sqlite3

    try:
        with contextlib.closing(sqlite3.connect(f"{db.resolve().as_uri()}?mode=ro", uri=True)) as c:
            return c.execute("SELECT 1 FROM studies WHERE study_name = ?", (STUDY,)).fetchone() \
                is not None  # fmt: skip
    except sqlite3.Error:
        return False


def _storage(out: Path) -> str:
    return f"sqlite:///{out / 'study.db'}"


def _agree(study: optuna.Study, plan: Plan) -> None:
    """Refuse to continue a study that was made for another tuning job."""
    have, want = study.user_attrs, plan.attrs()
    if not have and not study.trials:  # killed while it was being created
        return
    where = f"{plan.out} holds a study of"
    if have.get("experiment") != want["experiment"]:
        raise ConfigError(f"{plan.name}: {where} {have.get('experiment')}; choose another out=")
    if have.get("objective") != want["objective"]:
        raise ConfigError(f"objective: {where} objective={have.get('objective')}, "
                          f"not {plan.objective}; choose another out=")  # fmt: skip
    searched, wanted = have.get("search", {}), want["search"]
    for key in dict.fromkeys([*searched, *wanted]):
        if key not in searched:
            raise ConfigError(f"{key}: {plan.out} holds a study that does not search {key}; "
                              "choose another out=")  # fmt: skip
        if key not in wanted:
            raise ConfigError(f"{key}: {plan.out} holds a study that also searches "
                              f"{key}={searched[key]}; choose another out=")  # fmt: skip
        if searched[key] != wanted[key]:
            raise ConfigError(f"{key}: {where} {key}={searched[key]}, not {key}={wanted[key]}; "
                              "choose another out=")  # fmt: skip
    if have.get("overrides") != want["overrides"]:
        raise ConfigError(f"overrides: {where} {' '.join(have.get('overrides', [])) or 'none'}, "
                          f"not {' '.join(want['overrides']) or 'none'}; "
                          "choose another out=")  # fmt: skip


def _finished(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The trials that count towards ``trials=N``: all but the interrupted and running ones."""
    return [t for t in study.trials if t.user_attrs.get("status", "interrupted") != "interrupted"]


def plan(args: list[str]) -> Plan:
    """Parse and check a tune command line; ConfigError or FolderError (exit 2) on bad input."""
    from ailc_cli.running.experiment import check_room

    name = args[0]
    options, fixed, space = _split(args[1:])  # as typed: exp=2 is quoted where it is composed
    for key, what in (("objective", "METRIC, e.g. int_s2"), ("trials", "N, the total")):
        if key not in options:
            raise ConfigError(f"{key}: missing; give {key}={what}")
    trials = _whole("trials", options["trials"], 1, 100_000)
    seed = _whole("sampler_seed", options.get("sampler_seed", "0"), 0, 2**32 - 1)
    stamp = datetime.now().strftime("%Y-%m-%d_%H-%M-%S-%f")
    out_text = options.get("out", f"outputs/tune/{stamp}_{name}")
    if not out_text:
        raise ConfigError("out: expected a folder, got an empty path")
    checked = _checked(name, fixed, space)
    known = columns(checked[0].cfg)
    if options["objective"] in NOT_METRICS:
        raise ConfigError(f"objective: {options['objective']} is a summary column, not a result "
                          "of the equations (the wall time differs from run to run: a study on "
                          f"it would not reproduce); available: {', '.join(known)}")  # fmt: skip
    if options["objective"] not in known:
        raise ConfigError(f"objective: {name} writes no column {options['objective']!r}; "
                          f"available: {', '.join(known)}")  # fmt: skip
    out = Path(os.path.abspath(out_text))
    result = Plan(name, fixed, space, options["objective"], trials, seed, out, 0, checked[0].cfg)
    study = _open_study(out)
    if study is not None:
        _agree(study, result)
        result.done = len(_finished(study))
    check_room(checked, max(trials - result.done, 1), str(out))
    return result


def _sampler_seed(seed: int, done: int) -> int:
    """TPE's seed: ``sampler_seed`` and the trials done, so that a continued study does not
    draw its first trials again."""
    import numpy as np

    return int(np.random.SeedSequence([seed, done]).generate_state(1)[0])


def optimize(job: Plan) -> int:
    """Run the trials that the study in ``job.out`` lacks, then write its outputs."""
    import optuna

    from ailc_cli.interrupt import exit_code, handled, signal_name
    from ailc_cli.running.folder import STUDY_MARKS, FolderError, own_output

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        lock = own_output(job.out, STUDY_MARKS)
    except FolderError as exc:
        return _fail(str(exc))
    try:
        sampler = optuna.samplers.TPESampler(seed=_sampler_seed(job.sampler_seed, job.done))
        study = optuna.create_study(storage=_storage(job.out), study_name=STUDY, sampler=sampler,
                                    direction="minimize", load_if_exists=True)  # fmt: skip
        _agree(study, job)  # again, now that the folder is ours
        for key, value in job.attrs().items():
            study.set_user_attr(key, value)
        _close_running(study)  # trials of a tune that was killed
        try:
            _run(job, study)
        except KeyboardInterrupt as exc:
            handled()
            _close_running(study)
            report(job, study)
            print(f"ailc: interrupted ({signal_name(exc)}); {job.out} records the trials that "
                  "finished", file=sys.stderr)  # fmt: skip
            return exit_code(exc)
        if report(job, study):
            return 0
        print(f"ailc: every trial failed; see {job.out / 'trials.csv'}", file=sys.stderr)
        return 1
    except ConfigError as exc:
        return _fail(str(exc))
    finally:
        lock.release()


def _close_running(study: optuna.Study) -> None:
    """Fail the trials still running (their status stays unset: ``interrupted``)."""
    from optuna.trial import TrialState

    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)


def _run(job: Plan, study: optuna.Study) -> None:
    """Ask batches of as many trials as there are CPUs, run each batch, tell its results."""
    from ailc_cli.engine.loop import warm_up
    from ailc_cli.running.experiment import solver_of

    warm_up(build_loop(job.cfg), solver_of(job.cfg))  # compiled once, before the workers are forked
    space = {s.key: s.distribution() for s in job.space}
    workers = len(os.sched_getaffinity(0))
    while (done := len(_finished(study))) < job.trials:
        _batch(job, study, [study.ask(space) for _ in range(min(workers, job.trials - done))])


def _batch(job: Plan, study: optuna.Study, batch: list[optuna.Trial]) -> None:
    """Run the batch's trials at once in the worker pool; tell each trial's outcome as it ends
    (an interrupted trial's included: the pool waits for it to record the interrupt)."""
    from ailc_cli.running.pool import Lost, Pool

    pool = Pool(len(batch))
    trials = {trial.number: trial for trial in batch}
    for trial in batch:
        values = [f"{s.key}={_text(trial.params[s.key], s)}" for s in job.space]
        pool.submit(trial.number, _trial, job.name, [*job.fixed, *values],
                    _folder(job, trial.number), job.objective)  # fmt: skip

    def done(number: int, outcome) -> None:
        if isinstance(outcome, Lost):
            outcome = ("failed", math.nan, f"failed: its worker {outcome.why}")
        _tell(job, study, trials[number], outcome)

    pool.run(done)


def _folder(job: Plan, number: int) -> Path:
    return job.out / "trials" / f"{number:04d}"


def _folder_of(job: Plan, number: int) -> str:
    """A trial's folder as ``trials.csv`` names it (also for a trial interrupted before its
    outcome was told: its folder records the interruption); "" if it never got one."""
    folder = _folder(job, number)
    return str(folder.relative_to(job.out)) if folder.is_dir() else ""


def _trial(name: str, overrides: list[str], folder: Path, objective: str
           ) -> tuple[str, float, str]:  # fmt: skip
    """A trial in a worker of the pool: (status, objective value, reason), never raising."""
    try:
        return run_trial(name, overrides, folder, objective)
    except KeyboardInterrupt:  # the run folder recorded it
        return "interrupted", math.nan, "interrupted"
    except Exception as exc:  # noqa: BLE001 - told as the trial's failure, in one line
        return "failed", math.nan, f"failed: {type(exc).__name__}: {exc}".splitlines()[0]


def run_trial(name: str, overrides: list[str], folder: Path, objective: str
              ) -> tuple[str, float, str]:  # fmt: skip
    """One trial as ``ailc run NAME overrides`` into ``folder``: (status, the last iteration's
    ``objective``, what happened if it did not complete)."""
    try:
        status, rows, diverged = run_folder(compose(name, overrides), folder, overrides)
    except (ConfigError, RunFailed) as exc:
        return "failed", math.nan, f"failed: {exc}"
    value = float(rows[-1].get(objective, math.nan)) if rows else math.nan
    why = f"diverged at k = {diverged[0]}, t = {diverged[1]:.4g}" if diverged else ""
    return status, value, why


def _tell(job: Plan, study: optuna.Study, trial: optuna.Trial, outcome: tuple) -> None:
    """Record a trial's outcome: a complete run with a finite objective is a value, anything
    else an Optuna FAIL."""
    from optuna.trial import TrialState

    status, value, why = outcome
    folder = _folder(job, trial.number)
    trial.set_user_attr("status", status)
    trial.set_user_attr("folder", str(folder.relative_to(job.out)))
    trial.set_user_attr("overrides", [*job.fixed, *(f"{s.key}={_text(trial.params[s.key], s)}"
                                                    for s in job.space)])  # fmt: skip
    if why:
        trial.set_user_attr("error", why)
    searched = " ".join(trial.user_attrs["overrides"][len(job.fixed) :])
    if status == "complete" and math.isfinite(value):
        study.tell(trial, value)
        print(f"[trial {trial.number}] {searched}: complete, {job.objective} = {value:.6g} "
              f"-> {folder}", flush=True)  # fmt: skip
        return
    study.tell(trial, state=TrialState.FAIL)
    told = why or f"{status}, but {job.objective} = {value}"
    print(f"[trial {trial.number}] {searched}: {told} -> {folder}", flush=True)


def report(job: Plan, study: optuna.Study) -> bool:
    """``trials.csv``, ``best.yaml``, ``objective.png``/``.pdf`` and the best trials' table;
    whether a trial is complete."""
    import shlex

    import yaml
    from optuna.trial import TrialState

    from ailc_cli.records.tables import PipeConsole, print_table, to_csv, write_atomic

    trials = study.get_trials(deepcopy=False)
    rows = [{"number": t.number, **{s.key: t.params.get(s.key, "") for s in job.space},
             "objective": t.value if t.state == TrialState.COMPLETE else "",
             "status": t.user_attrs.get("status", "interrupted"),
             "folder": _folder_of(job, t.number)} for t in trials]  # fmt: skip
    write_atomic(job.out / "trials.csv", to_csv(rows))
    _figure(job, trials)
    complete = sorted((r for r in rows if r["objective"] != ""), key=lambda r: r["objective"])
    if not complete:
        return False
    best = study.best_trial
    overrides = best.user_attrs["overrides"]
    command = shlex.join(["ailc", "run", job.name, *overrides])
    record = {"experiment": job.name, "trial": best.number, "objective": job.objective,
              "value": best.value, "folder": best.user_attrs["folder"],
              "overrides": overrides}  # fmt: skip
    write_atomic(job.out / "best.yaml", f"# {command}\n" + yaml.safe_dump(record, sort_keys=False))
    console = PipeConsole()
    title = f"best of {len(rows)} trials ({len(complete)} complete), minimising {job.objective}"
    print_table(console, complete[:5], title)
    print(f"{job.out}: trials.csv, best.yaml, objective.png, .pdf\nbest (trial {best.number}): "
          f"{command}")  # fmt: skip
    return True


def _figure(job: Plan, trials: list[optuna.trial.FrozenTrial]) -> None:
    """The objective of each trial (failed ones marked) and the running best."""
    import matplotlib.pyplot as plt
    import numpy as np
    from optuna.trial import TrialState

    from ailc_cli.records.figures import LABELS, save

    fig, ax = plt.subplots(layout="constrained")
    done = [(t.number, t.value) for t in trials if t.state == TrialState.COMPLETE]
    failed = [t.number for t in trials if t.state != TrialState.COMPLETE]
    if done:
        numbers, values = zip(*done, strict=True)
        ax.plot(numbers, values, "o", ms=4, label="trial")
        ax.step(numbers, np.minimum.accumulate(values), where="post", label="best so far")
        if min(values) > 0:
            ax.set_yscale("log")
    if failed:
        ax.plot(failed, [0.03] * len(failed), "x", color="C3", ms=6,
                transform=ax.get_xaxis_transform(), label=f"failed ({len(failed)})")  # fmt: skip
    ax.set_xlabel("trial")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel(f"{LABELS.get(job.objective, job.objective)}, last iteration")
    ax.set_title(f"ailc tune {job.name}: {' '.join(s.key + '=' + s.spec() for s in job.space)}",
                 fontsize=8)  # fmt: skip
    ax.legend(fontsize=7)
    save(fig, job.out / "objective")


def main(args: list[str]) -> int:
    """``ailc tune``: the exit code."""
    from ailc_cli.config.checks import experiment_file
    from ailc_cli.running.folder import FolderError

    if not args or args[0] in ("-h", "--help"):
        print(f"usage: {USAGE}")
        return 0 if args else 2
    if args[0].startswith("-") or "=" in args[0]:
        return _fail(f"ailc tune needs an experiment NAME first: {USAGE}")
    try:
        experiment_file(args[0], args[1:])
        job = plan(args)
    except (ConfigError, FolderError) as exc:
        return _fail(str(exc))
    return optimize(job)
