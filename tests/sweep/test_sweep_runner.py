"""The scheduler on the local backend with real `ltlx` processes: retries, failures with their log
tail, dependencies, resume from the status table, and a stop that marks running jobs interrupted."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from ltlx.sweep.backends import Exit, Launch, LocalBackend
from ltlx.sweep.runner import RunSettings, run_jobs
from ltlx.sweep.status import FAILED, FINISHED, INTERRUPTED, SKIPPED, JobStatus, read_status

pytestmark = pytest.mark.spot


class FakeJob:
    """A job whose process is any `ltlx` command; done when `marker` exists (if given)."""

    def __init__(self, name: str, argv: list[str], log: Path, marker: Path | None = None, depends_on: str | None = None) -> None:
        self.status = JobStatus(job=name, kind="train", log=str(log))
        self.argv, self.marker, self.depends_on = argv, marker, depends_on
        self.refreshed = 0
        self.finished_calls = 0

    def command(self) -> list[str]:
        return list(self.argv)

    def complete(self) -> bool:
        return self.marker is not None and self.marker.exists()

    def refresh(self) -> None:
        self.refreshed += 1

    def finished(self) -> None:
        self.finished_calls += 1


class Events:
    def __init__(self) -> None:
        self.seen: list[tuple[str, str]] = []
        self.ticks = 0

    def event(self, status: JobStatus, message: str) -> None:
        self.seen.append((status.job, message))

    def tick(self, statuses: object) -> None:
        self.ticks += 1


def _jobs(tmp_path: Path) -> list[FakeJob]:
    logs = tmp_path / "logs"
    return [
        FakeJob("good", ["compile", "F a", "--out", str(tmp_path / "a.json")], logs / "good.log", marker=tmp_path / "a.json"),
        FakeJob("broken", ["experiments", "no-such-entry"], logs / "broken.log"),
        FakeJob("after-broken", ["experiments"], logs / "after.log", depends_on="broken"),
    ]


def test_failures_are_retried_then_reported_and_a_rerun_skips_what_is_done(tmp_path: Path) -> None:
    status = tmp_path / "status.csv"
    events = Events()
    result = run_jobs(_jobs(tmp_path), LocalBackend(2), status, RunSettings(retries=1, tick_s=0.05), events)
    by_job = {s.job: s for s in result}
    assert by_job["good"].state == FINISHED and by_job["good"].attempts == 1 and (tmp_path / "a.json").is_file()
    broken = by_job["broken"]
    assert broken.state == FAILED and broken.attempts == 2  # the first run and one retry
    assert broken.error.startswith("exit code 2: error: unknown experiment or suite 'no-such-entry'")
    assert by_job["after-broken"].state == SKIPPED and by_job["after-broken"].attempts == 0 and "broken did not finish" in by_job["after-broken"].error
    log = (tmp_path / "logs" / "broken.log").read_text()
    assert log.count("attempt 1: $ ltlx experiments no-such-entry") == 1 and log.count("attempt 2: $ ltlx experiments no-such-entry") == 1
    messages = [m for j, m in events.seen if j == "broken"]
    assert [m.split(" (")[0] for m in messages] == ["started", "failed", "started", "failed"]
    assert messages[1].endswith("; retry 1 of 1") and messages[3].endswith("; no retries left") and events.ticks > 0
    assert {k: (v.state, v.attempts) for k, v in read_status(status).items()} == {k: (v.state, v.attempts) for k, v in by_job.items()}

    # The same jobs again: the finished one is not started, the failed one gets fresh retries, and
    # attempts and wall time add up over invocations.
    again = {s.job: s for s in run_jobs(_jobs(tmp_path), LocalBackend(2), status, RunSettings(retries=0, tick_s=0.05))}
    assert again["good"].state == FINISHED and again["good"].attempts == 1
    assert again["broken"].state == FAILED and again["broken"].attempts == 3 and again["broken"].wall_s > broken.wall_s
    assert (tmp_path / "logs" / "good.log").read_text().count("attempt") == 1


class StoppingBackend:
    """Starts nothing; while the first job 'runs', the sweep is stopped (Ctrl-C or SIGTERM)."""

    capacity = 1

    def __init__(self, how: str) -> None:
        self.how, self.launches, self.stopped = how, [], False

    def submit(self, launch: Launch) -> None:
        self.launches.append(launch)

    def wait(self, timeout: float) -> list[Exit]:
        if self.how == "sigterm":  # the scheduler stops at its next step
            os.kill(os.getpid(), signal.SIGTERM)
            return []
        raise KeyboardInterrupt

    def stop(self) -> None:
        self.stopped = True

    def close(self) -> None:
        pass


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_a_stopped_sweep_stops_its_jobs_and_marks_them_interrupted(tmp_path: Path, how: str) -> None:
    backend = StoppingBackend(how)
    jobs = _jobs(tmp_path)
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        run_jobs(jobs, backend, tmp_path / "status.csv", RunSettings(threads=3, env={"LTLX_EXPERIMENTS": "/x"}))
    assert backend.stopped and (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before
    launch = backend.launches[0]
    assert launch.argv == tuple(jobs[0].argv) and launch.threads == 3 and launch.env == {"LTLX_EXPERIMENTS": "/x"}
    assert launch.header.endswith("attempt 1: $ ltlx compile F a --out " + str(tmp_path / "a.json"))
    table = read_status(tmp_path / "status.csv")
    assert table["good"].state == INTERRUPTED and table["good"].attempts == 1 and table["broken"].state == "pending"


class InstantBackend:
    """One slot; every submitted job exits 0 at the next wait, in submission order."""

    capacity = 1

    def __init__(self) -> None:
        self.launches: list[str] = []
        self.pending: list[str] = []

    def submit(self, launch: Launch) -> None:
        self.launches.append(launch.job)
        self.pending.append(launch.job)

    def wait(self, timeout: float) -> list[Exit]:
        done, self.pending = self.pending, []
        return [Exit(job, 0, 0.0) for job in done]

    def stop(self) -> None:
        pass

    def close(self) -> None:
        pass


def test_a_final_evaluation_starts_as_soon_as_its_trial_has_finished(tmp_path: Path) -> None:
    logs = tmp_path / "logs"
    jobs = [
        FakeJob("train-a", ["experiments"], logs / "a.log"),
        FakeJob("train-b", ["experiments"], logs / "b.log"),
        FakeJob("final-b", ["experiments"], logs / "fb.log", depends_on="train-b"),
        FakeJob("final-a", ["experiments"], logs / "fa.log", depends_on="train-a"),
    ]
    backend = InstantBackend()
    result = run_jobs(jobs, backend, tmp_path / "status.csv", RunSettings(tick_s=0.01))
    assert all(s.state == FINISHED for s in result)
    # each trial's evaluation before the next trial, so a sweep stopped part-way has whole trials
    assert backend.launches == ["train-a", "final-a", "train-b", "final-b"]
    assert [j.finished_calls for j in jobs] == [1, 1, 1, 1]  # each kept its files as it ended
