"""Where a sweep's job processes run: the `Backend` protocol and the local process pool.

A backend starts `ltlx ARGS...` processes (`Launch`), at most `capacity` at a time, and reports
each one's exit code and wall time (`Exit`); the scheduler (`ltlx.sweep.runner`) decides what to
start, retries and bookkeeping. Every process gets `threads` BLAS/OpenMP threads through the
environment (torch's own threads are set by the trial's config), its own log file (appended to, one
header line per attempt) and the sweep's working directory, so relative paths and a ./experiments
registry mean what they mean to the sweep.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from ltlx.sweep.child import PARENT_ENV

ENTRY = "from ltlx.sweep.child import die_with_parent; die_with_parent(); from ltlx.cli.app import run; run()"
"""The job process's program: the `ltlx` console script, after `die_with_parent` (a process
boundary, like running `ltlx`, not an import of the CLI by this layer)."""

STOP_GRACE_S = 10.0
"""Seconds a stopped job has to exit after SIGTERM before it is killed."""

_POLL_S = 0.05


@dataclass(frozen=True, slots=True)
class Launch:
    job: str
    argv: tuple[str, ...]
    """`ltlx` arguments (the interpreter and entry point are the backend's)."""
    log: Path
    threads: int = 1
    header: str = ""
    """The line written to the log before the process starts (command and attempt)."""
    cwd: str = field(default_factory=os.getcwd)
    env: Mapping[str, str] = field(default_factory=dict)
    """Variables to set beyond the backend's own environment (e.g. LTLX_EXPERIMENTS)."""


@dataclass(frozen=True, slots=True)
class Exit:
    job: str
    code: int
    """The process's exit status (negative: killed by that signal)."""
    wall_s: float


class Backend(Protocol):
    capacity: int
    """Jobs that may run at once."""

    def submit(self, launch: Launch) -> None: ...

    def wait(self, timeout: float) -> list[Exit]:
        """The jobs that ended, waiting up to `timeout` seconds for the first."""
        ...

    def stop(self) -> None:
        """End every running job now (the sweep is stopping); they are not reported by `wait`."""
        ...

    def close(self) -> None: ...


def thread_environment(threads: int) -> dict[str, str]:
    return {name: str(threads) for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")}


def spawn(launch: Launch) -> subprocess.Popen[bytes]:
    """Start `ltlx` for `launch` in a session of its own (a Ctrl-C at the sweep's terminal reaches
    the sweep, which then stops its jobs itself), writing stdout and stderr to the log."""
    launch.log.parent.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, **thread_environment(launch.threads), **launch.env, PARENT_ENV: str(os.getpid())}
    with open(launch.log, "ab") as log:
        if launch.header:
            log.write((launch.header.rstrip("\n") + "\n").encode("utf-8", "backslashreplace"))
            log.flush()
        return subprocess.Popen(
            [sys.executable, "-c", ENTRY, *launch.argv], stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=env, cwd=launch.cwd, start_new_session=True,
        )  # fmt: skip


def terminate(processes: list[subprocess.Popen[bytes]], grace_s: float = STOP_GRACE_S) -> None:
    """SIGTERM each process's session (the job and anything it started), then SIGKILL what is
    left after `grace_s`."""
    for p in processes:
        _signal_group(p, signal.SIGTERM)
    deadline = time.monotonic() + grace_s
    for p in processes:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            _signal_group(p, signal.SIGKILL)
            p.wait()


def _signal_group(p: subprocess.Popen[bytes], sig: int) -> None:
    if p.poll() is not None:
        return
    try:
        os.killpg(p.pid, sig)  # start_new_session: the group id is the job's pid
    except ProcessLookupError:
        pass


class LocalBackend:
    """A pool of local processes, `jobs` at a time: no dependency beyond ltlx itself."""

    def __init__(self, jobs: int) -> None:
        if jobs < 1:
            raise ValueError(f"jobs must be >= 1, got {jobs}")
        self.capacity = jobs
        self._running: dict[str, tuple[subprocess.Popen[bytes], float]] = {}

    def submit(self, launch: Launch) -> None:
        self._running[launch.job] = (spawn(launch), time.monotonic())

    def wait(self, timeout: float) -> list[Exit]:
        deadline = time.monotonic() + timeout
        while True:
            ended = [Exit(job, code, time.monotonic() - started) for job, (p, started) in self._running.items()
                     if (code := p.poll()) is not None]  # fmt: skip
            for e in ended:
                del self._running[e.job]
            if ended or time.monotonic() >= deadline or not self._running:
                return ended
            time.sleep(min(_POLL_S, max(0.0, deadline - time.monotonic())))

    def stop(self) -> None:
        terminate([p for p, _ in self._running.values()])
        self._running.clear()

    def close(self) -> None:
        self.stop()
