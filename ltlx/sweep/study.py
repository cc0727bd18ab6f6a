"""One sweep from start to end: the folder's lock and record, its jobs on a backend, then the
comparison of what finished."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ltlx.config.schema import TaskSuite
from ltlx.sweep.backends import Backend
from ltlx.sweep.compare import FinishedTrial, SuiteComparison, compare_sweep
from ltlx.sweep.jobs import EvalSettings, FinalEvalJob, Job, ReferenceJob, TrainJob, sweep_jobs
from ltlx.sweep.plan import SweepPlan, check_same_study, write_record
from ltlx.sweep.runner import Observer, RunSettings, run_jobs
from ltlx.sweep.status import FAILED, FINISHED, JobStatus
from ltlx.train.run_lock import RunLock


@dataclass(frozen=True, slots=True)
class SweepOutcome:
    statuses: tuple[JobStatus, ...]
    comparisons: tuple[SuiteComparison, ...]

    @property
    def failed(self) -> tuple[JobStatus, ...]:
        return tuple(s for s in self.statuses if s.state == FAILED)


@contextmanager
def open_sweep(plan: SweepPlan, argv: Sequence[str]) -> Iterator[None]:
    """Hold the sweep folder for one run of the sweep: lock it (a second sweep into it is refused,
    not interleaved), check that it holds this study (`check_same_study`) and record it."""
    plan.layout.root.mkdir(parents=True, exist_ok=True)
    with RunLock(plan.layout.root):
        check_same_study(plan)
        write_record(plan, argv)
        yield


def run_sweep(
    plan: SweepPlan,
    make_backend: Callable[[], Backend],
    suites: Mapping[str, TaskSuite],
    *,
    evaluation: EvalSettings,
    settings: RunSettings,
    observer: Observer | None = None,
    threshold: float = 0.8,
) -> SweepOutcome:
    """Inside `open_sweep`: start the backend, run every job that is not done, compare the finished trials."""
    jobs = sweep_jobs(plan, evaluation, {n: len(s.tasks) for n, s in suites.items()}, {n: s.env for n, s in suites.items()})
    backend = make_backend()
    try:
        statuses = run_jobs(jobs, backend, plan.layout.status, settings, observer)
    finally:
        backend.close()
        _archive(jobs)  # also when the sweep is stopped: what finished survives a lost trials/ folder
    comparisons = compare_sweep(plan, _finished(jobs), _references(jobs), dict(suites), threshold=threshold)
    return SweepOutcome(tuple(statuses), tuple(comparisons))


def _finished(jobs: Sequence[Job]) -> list[FinishedTrial]:
    finals = {j.train.trial.id: j.out for j in jobs if isinstance(j, FinalEvalJob) and j.status.state == FINISHED}
    out = []
    for job in jobs:
        if isinstance(job, TrainJob) and job.status.state == FINISHED:
            if (run := job.run_dir()) is not None:
                out.append(FinishedTrial(job.trial, run, job.status.wall_s, finals.get(job.trial.id)))
    return out


def _archive(jobs: Sequence[Job]) -> None:
    for job in jobs:
        if isinstance(job, TrainJob):
            job.archive()


def _references(jobs: Sequence[Job]) -> list[Path]:
    return [j.out for j in jobs if isinstance(j, ReferenceJob) and j.status.state == FINISHED]
