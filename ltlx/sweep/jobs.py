"""The jobs of a sweep, each one `ltlx` process per attempt, and how each knows from its files
whether its work is done:

- `TrainJob`: one trial, `ltlx train` into its own results folder; a later attempt (a retry, or a
  rerun of a killed sweep) is `ltlx train --resume RUN`, which continues from the last checkpoint.
  Done when the run's metrics reach the trial's budget and the checkpoint was written after them
  (the engine logs the last row, then checkpoints: a run killed in between is not done). A
  finished trial's small files (config, run.json, metrics, learning curves) are archived in the
  sweep folder (`archive`), and a trial whose run folder is gone — a sweep committed on one machine
  and rerun on another — is done when its archive reached the budget: studies too long for one
  session accumulate their seeds across sessions.
- `FinalEvalJob`: `ltlx eval --run RUN --episodes K` on a finished trial's final checkpoint,
  appending to SWEEP/final/TRIAL.csv (rows already there are kept, never duplicated).
- `ReferenceJob`: `ltlx eval --method random|oracle` on a suite, the comparison's floor and ceiling.

Their status fields (steps done, latest success) are read from the files the processes write,
re-read only when a file changed, so polling them costs next to nothing.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TypeVar

from ltlx.config.run_dir import CONFIG_NAME, RUN_INFO_NAME, load_run_config, logged_steps, newest_run, runs_root
from ltlx.config.strict import ConfigError
from ltlx.files import atomic_path
from ltlx.sweep.plan import SweepPlan, TrialPlan
from ltlx.sweep.status import FINAL, REFERENCE, TRAIN, JobStatus

CHECKPOINT_FILE = "checkpoint.pt"
"""The engine's checkpoint (`ltlx.train.checkpoint.CHECKPOINT_NAME`), named here so that the
sweep, which only looks at files, never loads torch."""
METRICS_FILE = "metrics.csv"
ARCHIVED_FILES = (CONFIG_NAME, RUN_INFO_NAME, METRICS_FILE)
"""What the archive keeps of a finished run besides its learning curves (RUN/eval/*.csv): config,
provenance and training log. Checkpoints, policies and the explorer's large logs stay behind."""
T = TypeVar("T")


class Job(Protocol):
    status: JobStatus
    depends_on: str | None
    """The job that must have finished first (a final evaluation needs its trial)."""

    def command(self) -> list[str]:
        """The `ltlx` arguments of the next attempt (decided when it starts: a retry resumes)."""
        ...

    def complete(self) -> bool:
        """The job's work is on disk already: it need not run."""
        ...

    def refresh(self) -> None:
        """Update the status fields (steps done, latest success, run folder) from the job's files."""
        ...

    def finished(self) -> None:
        """Its process exited cleanly: keep at once what must outlive the machine (a trial's small
        files, in the sweep's archive), not only when the sweep itself ends."""
        ...


class _Watched:
    """Values derived from files, recomputed only when a file's size or mtime changed."""

    def __init__(self) -> None:
        self._seen: dict[Path, tuple[tuple[int, int], Any]] = {}

    def get(self, path: Path, compute: Callable[[Path], T], default: T) -> T:
        try:
            stat = path.stat()
        except OSError:
            return default
        key = (stat.st_mtime_ns, stat.st_size)
        cached = self._seen.get(path)
        if cached is None or cached[0] != key:
            cached = (key, compute(path))
            self._seen[path] = cached
        return cached[1]


def run_complete(run: Path, target_steps: int) -> bool:
    """The run trained to `target_steps` and its last checkpoint holds that (see the module docstring)."""
    try:
        checkpoint, metrics = (run / CHECKPOINT_FILE).stat(), (run / METRICS_FILE).stat()
    except OSError:
        return False
    return checkpoint.st_mtime_ns >= metrics.st_mtime_ns and logged_steps(run) >= target_steps


def eval_rows(path: Path, run: str | None = None, env_step: int | None = None) -> tuple[int, float]:
    """(episodes, success rate) of an evaluation CSV, restricted to one run and env step if given;
    (0, nan) for a missing or unreadable file."""
    from ltlx.eval.results_csv import EvalCsvError, read_eval_csv

    try:
        df = read_eval_csv(path)
    except (OSError, EvalCsvError):
        return 0, math.nan
    if run is not None:
        df = df[df["run"] == run]
    if env_step is not None:
        df = df[df["env_step"] == env_step]
    return len(df), float(df["success"].mean()) if len(df) else math.nan


def latest_success(curve: Path) -> float:
    """The success rate of a learning curve's latest evaluation (nan before the first)."""
    from ltlx.eval.results_csv import EvalCsvError, read_eval_csv

    try:
        df = read_eval_csv(curve)
    except (OSError, EvalCsvError):
        return math.nan
    if df.empty:
        return math.nan
    return float(df[df["env_step"] == df["env_step"].max()]["success"].mean())


class TrainJob:
    def __init__(self, trial: TrialPlan, plan: SweepPlan) -> None:
        self.trial, self.plan = trial, plan
        self.root = plan.layout.trial_root(trial.id)
        spec = trial.spec
        self.status = JobStatus(
            job=trial.id, kind=TRAIN, experiment=spec.experiment, seed=spec.seed,
            point=" ".join(f"{k}={v}" for k, v in spec.point), target_steps=trial.target_steps,
            log=str(plan.layout.log(trial.id)),
        )  # fmt: skip
        self.depends_on: str | None = None
        self._run: Path | None = None
        self._watch = _Watched()

    def live_run(self) -> Path | None:
        """The trial's run folder: the newest one (with a config) under its own results folder."""
        if self._run is None or not self._run.is_dir():
            self._run = newest_run(self.root, self.trial.spec.experiment)
        return self._run

    def archived_run(self) -> Path | None:
        """The trial's archived run folder (small files only), if a sweep archived it."""
        return newest_run(self.plan.layout.archive_root(self.trial.id), self.trial.spec.experiment)

    def run_dir(self) -> Path | None:
        """The run folder whose files tell the trial's state: a live run that reached the budget,
        else an archived one that did (an interrupted live run next to a finished archive, e.g. one
        pulled from another machine, is not the trial's result), else whichever exists."""
        live, archived = self.live_run(), self.archived_run()
        if archived is None or live is None:  # the common case: one of them, read nothing more
            return live or archived
        if run_complete(live, self.trial.target_steps):
            return live
        return archived if logged_steps(archived) >= self.trial.target_steps else live

    def is_archived(self, run: Path) -> bool:
        """`run` is an archived copy: no checkpoint, no policy to evaluate."""
        return run.is_relative_to(self.plan.layout.archive_root(self.trial.id))

    def command(self) -> list[str]:
        run = self.live_run()  # an archive has no checkpoint to resume: without a live run, train anew
        if run is not None:
            argv = ["train", "--resume", str(run), "-q"]
            try:
                extend = load_run_config(run).total_steps < self.trial.target_steps
            except ConfigError:
                extend = True  # `ltlx train --resume` reports the damaged config in the log
            return argv + (["--steps", str(self.trial.target_steps)] if extend else [])
        grid = self.plan.grid
        argv = ["train", self.trial.spec.experiment, "--seed", str(self.trial.spec.seed), "--steps", str(self.trial.target_steps)]
        argv += ["--results", str(self.root), "-q"]
        argv += ["--preset", grid.preset] if grid.preset else []
        argv += ["--device", grid.device] if grid.device else []
        for item in self.trial.train_overrides:
            argv += ["--set", item]
        return argv

    def complete(self) -> bool:
        run = self.run_dir()
        if run is None:
            return False
        return logged_steps(run) >= self.trial.target_steps if self.is_archived(run) else run_complete(run, self.trial.target_steps)

    def archive(self) -> Path | None:
        """Copy the live run's small files into the sweep's archive (atomically, file by file) once
        it reached the budget; returns the archived run folder (None if there is nothing to archive)."""
        run = self.live_run()
        if run is None or not run_complete(run, self.trial.target_steps):
            return None
        target = runs_root(self.plan.layout.archive_root(self.trial.id)) / self.trial.spec.experiment / run.name
        sources = [run / name for name in ARCHIVED_FILES] + sorted((run / "eval").glob("*.csv"))
        for source in sources:
            if source.is_file():
                copy = target / source.relative_to(run)
                copy.parent.mkdir(parents=True, exist_ok=True)
                with atomic_path(copy) as tmp:
                    shutil.copyfile(source, tmp)
        return target

    def curve(self) -> Path | None:
        run = self.run_dir()
        return None if run is None or self.trial.suite is None else run / "eval" / f"{self.trial.suite}.csv"

    def refresh(self) -> None:
        run = self.run_dir()
        if run is None:
            return
        self.status.run = str(run)
        self.status.steps_done = self._watch.get(run / METRICS_FILE, lambda path: logged_steps(path.parent), self.status.steps_done)
        curve = self.curve()
        if curve is not None:
            self.status.last_success = self._watch.get(curve, latest_success, self.status.last_success)

    def finished(self) -> None:
        self.archive()


class FinalEvalJob:
    """`ltlx eval --run RUN --episodes K` of a finished trial (its own log is the trial's)."""

    def __init__(self, train: TrainJob, episodes: int, tasks: int) -> None:
        self.train, self.episodes, self.tasks = train, episodes, tasks
        self.out = train.plan.layout.final_csv(train.trial.id)
        t = train.status
        self.status = JobStatus(job=f"final:{t.job}", kind=FINAL, experiment=t.experiment, seed=t.seed, point=t.point,
                                target_steps=train.trial.target_steps, log=t.log)  # fmt: skip
        self.depends_on: str | None = t.job

    def command(self) -> list[str]:
        run = self.train.run_dir()
        if run is None:
            raise FileNotFoundError(f"trial {self.train.trial.id} has no run folder under {self.train.root}")
        if self.train.is_archived(run):
            raise FileNotFoundError(
                f"trial {self.train.trial.id} is archived without its weights ({run}); its final evaluation can only run "
                "where its run folder is, or after training it anew with a larger --steps"
            )
        suite = str(self.train.trial.suite)
        return ["eval", "--tasks", suite, "--run", str(run), "--episodes", str(self.episodes), "--out", str(self.out),
                "--no-published", "--overall-only"]  # fmt: skip

    def _evaluated(self) -> tuple[int, float]:
        run = self.train.run_dir()
        if run is None:
            return 0, math.nan
        self.status.run, self.status.steps_done = str(run), logged_steps(run)
        return eval_rows(self.out, run.name, self.status.steps_done)

    def complete(self) -> bool:
        return self._evaluated()[0] >= self.episodes * self.tasks

    def refresh(self) -> None:
        self.status.last_success = self._evaluated()[1]

    def finished(self) -> None:
        """Its CSV is written in the sweep folder already."""


class ReferenceJob:
    """`ltlx eval --method METHOD` on a suite: a level without training."""

    def __init__(self, method: str, suite: str, plan: SweepPlan, episodes: int, tasks: int) -> None:
        self.method, self.suite, self.episodes, self.tasks = method, suite, episodes, tasks
        self.out = plan.suite_dir(suite) / f"{method}.csv"
        name = method if len(plan.suites) == 1 else f"{method}:{suite}"
        self.status = JobStatus(job=f"reference:{name}", kind=REFERENCE, experiment=suite, log=str(plan.layout.log(f"reference-{name.replace(':', '-')}")))
        self.depends_on: str | None = None

    def command(self) -> list[str]:
        return ["eval", "--tasks", self.suite, "--method", self.method, "--episodes", str(self.episodes), "--out", str(self.out),
                "--no-published", "--overall-only"]  # fmt: skip

    def complete(self) -> bool:
        return eval_rows(self.out, self.method)[0] >= self.episodes * self.tasks

    def refresh(self) -> None:
        self.status.run = str(self.out)
        self.status.last_success = eval_rows(self.out, self.method)[1]

    def finished(self) -> None:
        """Its CSV is written in the sweep folder already."""


def reference_methods(env: str) -> list[str]:
    """The untrained reference levels of an env: random always, oracle where one is registered."""
    from ltlx.eval.loaders import PolicyLoadError, scripted_policy

    try:
        scripted_policy("oracle", env)
    except PolicyLoadError:
        return ["random"]
    return ["random", "oracle"]


@dataclass(frozen=True, slots=True)
class EvalSettings:
    final_episodes: int = 0
    """Episodes per task of each finished trial's final evaluation (0: none)."""
    reference_episodes: int = 5
    """Episodes per task of each reference level (0: none)."""


def sweep_jobs(plan: SweepPlan, settings: EvalSettings, suite_tasks: Mapping[str, int], suite_envs: Mapping[str, str]) -> list[Job]:
    """Every job of the sweep in the order they start: the trials, the reference levels, then the
    final evaluations (each as soon as its trial has finished)."""
    trains = [TrainJob(t, plan) for t in plan.trials]
    jobs: list[Job] = list(trains)
    if settings.reference_episodes > 0:
        for suite in plan.suites:
            for method in reference_methods(suite_envs[suite]):
                jobs.append(ReferenceJob(method, suite, plan, settings.reference_episodes, suite_tasks[suite]))
    if settings.final_episodes > 0:
        jobs += [FinalEvalJob(t, settings.final_episodes, suite_tasks[str(t.trial.suite)]) for t in trains if t.trial.suite is not None]
    return jobs

