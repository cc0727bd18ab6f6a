"""The scheduler: run a sweep's jobs on a backend, retry the ones that fail, keep the status table.

- A job whose work is already on disk (`Job.complete`) is finished without starting anything; this
  is how a rerun of a killed sweep skips what finished, and starts the rest again (a trial resumes
  from its checkpoint).
- Jobs start in order as slots free up; one that needs another job (a final evaluation needs its
  trial) waits for it, starts before the rest once it has finished, and is skipped if it failed.
- A process that exits non-zero is started again (a trial resumes) up to `retries` times in this
  invocation, then the job is failed, with the last line of its log in the table. Rerunning the
  sweep gives failed jobs a fresh set of retries.
- SIGTERM, SIGINT (Ctrl-C) or any error stops every running job (`Backend.stop`), marks them
  interrupted and writes the table before the sweep exits (as KeyboardInterrupt); after SIGKILL the table is the last one
  written, at most `write_every_s` old, and the jobs' processes end with it (`ltlx.sweep.child`).
"""

from __future__ import annotations

import contextlib
import math
import signal
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Protocol

from ltlx.sweep.backends import Backend, Launch
from ltlx.sweep.jobs import Job
from ltlx.sweep.status import FAILED, FINISHED, INTERRUPTED, PENDING, RUNNING, SKIPPED, JobStatus, read_status, write_status

LOG_TAIL_LINES = 12
"""Lines of a failed job's log shown in the sweep's report."""


class Observer(Protocol):
    def event(self, status: JobStatus, message: str) -> None:
        """A job changed state (`message`: what happened, e.g. 'finished in 3.2 min')."""
        ...

    def tick(self, statuses: Sequence[JobStatus]) -> None:
        """Regular refresh with every job's status (running ones: wall time so far)."""
        ...


@dataclass(frozen=True, kw_only=True, slots=True)
class RunSettings:
    """How the scheduler runs jobs: `retries` restarts of a failed process per invocation; `threads`
    BLAS/OpenMP threads per process (torch's come from the trial's config); `env`, variables every
    process gets (e.g. LTLX_EXPERIMENTS). It waits up to `tick_s` for a process to end before it
    refreshes the view, re-reads running jobs' files at most every `refresh_every_s` and rewrites
    the status table at least every `write_every_s` (and on every change)."""

    retries: int = 1
    threads: int = 1
    env: dict[str, str] | None = None
    tick_s: float = 0.5
    refresh_every_s: float = 2.0
    write_every_s: float = 5.0


def log_tail(path: Path, lines: int = LOG_TAIL_LINES) -> list[str]:
    """The last non-empty lines of a log (read from its end: logs of long runs grow)."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, 2)
            size = fh.tell()
            fh.seek(max(0, size - 64 * 1024))
            text = fh.read().decode("utf-8", "replace")
    except OSError:
        return []
    return [line for line in text.splitlines() if line.strip()][-lines:]


def _took(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


class _StopRequest:
    """SIGTERM and SIGINT (Ctrl-C) ask the scheduler to stop; it does so at its next step, never
    in the middle of whatever the signal interrupted (an import cut short leaves a module half
    initialised). A second request stops at once."""

    def __init__(self) -> None:
        self.requested: int | None = None

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        if self.requested is not None:
            raise KeyboardInterrupt(f"signal {signum}")
        self.requested = signum

    def check(self) -> None:
        if self.requested is not None:
            raise KeyboardInterrupt(f"signal {self.requested}")


@contextlib.contextmanager
def _stop_on_signals() -> Iterator[_StopRequest]:
    request = _StopRequest()
    previous = {}
    try:
        for sig in (signal.SIGTERM, signal.SIGINT):
            previous[sig] = signal.signal(sig, request)
    except ValueError:  # not the main thread: signals stay with whoever handles them there
        pass
    try:
        yield request
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


class _Schedule:
    def __init__(self, jobs: Sequence[Job], backend: Backend, status_path: Path, settings: RunSettings,
                 observer: Observer | None, clock: Callable[[], float]) -> None:  # fmt: skip
        self.jobs, self.backend, self.path, self.settings = list(jobs), backend, status_path, settings
        self.observer, self.clock = observer, clock
        self.by_id = {job.status.job: job for job in self.jobs}
        self.failures: dict[str, int] = {}
        self.started: dict[str, float] = {}
        self.last_write = self.last_refresh = -math.inf

    def restore(self) -> None:
        """Take attempts and wall time from the previous table; judge every state from the files."""
        previous = read_status(self.path)
        for job in self.jobs:
            old = previous.get(job.status.job)
            if old is not None:
                job.status.attempts, job.status.wall_s, job.status.error = old.attempts, old.wall_s, old.error
            job.refresh()
            job.status.state = FINISHED if job.complete() else PENDING
            if job.status.state == FINISHED:
                job.status.error = ""

    def statuses(self) -> list[JobStatus]:
        return [job.status for job in self.jobs]

    def write(self) -> None:
        write_status(self.path, self.statuses())
        self.last_write = self.clock()

    def _event(self, job: Job, message: str) -> None:
        if self.observer is not None:
            self.observer.event(job.status, message)

    def _next(self) -> Job | None:
        """The next job to start: one whose job it needs has finished (a final evaluation: short,
        and it makes a trial's result whole, so a sweep stopped part-way leaves no trial without
        one), else the first ready job in order."""
        ready: Job | None = None
        for job in self.jobs:
            if job.status.state != PENDING:
                continue
            needed = self.by_id.get(job.depends_on) if job.depends_on else None
            if needed is not None and needed.status.state == FINISHED:
                return job
            if needed is None and ready is None:
                ready = job
            if needed is not None and needed.status.state in (FAILED, SKIPPED):
                job.status.state, job.status.error = SKIPPED, f"{needed.status.job} did not finish"
                self._event(job, "skipped: " + job.status.error)
        return ready

    def _waiting(self) -> bool:
        return any(j.status.state == PENDING for j in self.jobs)

    def _launch(self, job: Job) -> None:
        status = job.status
        try:
            argv = job.command()
        except (OSError, ValueError) as err:
            status.state, status.error = FAILED, str(err)
            self._event(job, f"failed: {err}")
            return
        status.attempts += 1
        status.state = RUNNING
        stamp = time.strftime("%Y-%m-%d %H:%M:%S")
        header = f"[{stamp}] attempt {status.attempts}: $ ltlx {' '.join(argv)}"
        self.backend.submit(Launch(status.job, tuple(argv), Path(status.log), self.settings.threads, header, env=dict(self.settings.env or {})))
        self.started[status.job] = self.clock()
        self._event(job, f"started (attempt {status.attempts}): ltlx {' '.join(argv)}")

    def _ended(self, job: Job, code: int, wall_s: float) -> None:
        status = job.status
        status.wall_s += wall_s
        self.started.pop(status.job, None)
        job.refresh()
        if code == 0:
            status.state, status.error = FINISHED, ""
            job.finished()
            self._event(job, f"finished in {_took(wall_s)}")
            return
        tail = log_tail(Path(status.log), 1)
        status.error = f"exit code {code}: {tail[-1] if tail else 'no output'}"
        self.failures[status.job] = self.failures.get(status.job, 0) + 1
        if self.failures[status.job] <= self.settings.retries:
            status.state = PENDING
            self._event(job, f"failed ({status.error}); retry {self.failures[status.job]} of {self.settings.retries}")
        else:
            status.state = FAILED
            self._event(job, f"failed ({status.error}); no retries left")

    def _tick(self, changed: bool) -> None:
        now = self.clock()
        if now - self.last_refresh >= self.settings.refresh_every_s:
            for job in self.jobs:
                if job.status.state == RUNNING:
                    job.refresh()
            self.last_refresh = now
            changed = True
        if changed or now - self.last_write >= self.settings.write_every_s:
            self.write()
        if self.observer is not None:
            shown = []
            for job in self.jobs:
                status = job.status
                if status.job in self.started:  # wall time so far, not yet added to the total
                    status = JobStatus(**{**vars(status), "wall_s": status.wall_s + now - self.started[status.job]})
                shown.append(status)
            self.observer.tick(shown)

    def run(self, stop: _StopRequest) -> None:
        running = 0
        while True:
            stop.check()
            changed = False
            while running < self.backend.capacity and (job := self._next()) is not None:
                self._launch(job)
                running += job.status.state == RUNNING
                changed = True
            if running == 0 and not self._waiting():
                break
            for ended in self.backend.wait(self.settings.tick_s):
                running -= 1
                self._ended(self.by_id[ended.job], ended.code, ended.wall_s)
                changed = True
            self._tick(changed)

    def interrupt(self) -> None:
        self.backend.stop()
        now = self.clock()
        for job in self.jobs:
            if job.status.state == RUNNING:
                job.status.wall_s += now - self.started.pop(job.status.job, now)
                job.refresh()
                job.status.state = INTERRUPTED
                self._event(job, "interrupted; the next run of this sweep resumes it")


def run_jobs(
    jobs: Sequence[Job],
    backend: Backend,
    status_path: Path,
    settings: RunSettings | None = None,
    observer: Observer | None = None,
    clock: Callable[[], float] = time.monotonic,
) -> list[JobStatus]:
    """Run `jobs` to the end (see the module docstring); the final status of each, in order."""
    schedule = _Schedule(jobs, backend, status_path, settings or RunSettings(), observer, clock)
    schedule.restore()
    schedule.write()
    with _stop_on_signals() as stop:
        try:
            schedule.run(stop)
        except BaseException:
            schedule.interrupt()
            raise
        finally:
            schedule.write()
    return schedule.statuses()
