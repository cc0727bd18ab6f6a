"""The one run loop that every training method goes through.

A run is cut into chunks of `checkpoint_every` env steps. Every chunk starts with the method's
seeded reset (`Method.begin_chunk`) and ends with an atomic checkpoint of everything: the method's
state (networks, optimisers, replay buffer, explorer statistics, counters), the RNG streams and the
engine's own counters. Because a chunk never depends on simulator state carried over from the one
before, a run resumed from the checkpoint of chunk k repeats exactly what the uninterrupted run did
from there on (CSV rows written after that checkpoint are dropped and written again). Inside a
chunk the engine repeats

    collect (one vector step, or one rollout) → learn → report on the log / eval cadence → progress

and at the run's end reports once more if the last step was not on the cadence. A method supplies
only what differs between methods (the `Method` protocol below): how it collects and stores
experience, how it learns, what its CSV rows hold, what its evaluation is, what it checkpoints.

Run folders are locked while a process trains them (`RunLock`), so two processes never write the
same logs.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ltlx.train.checkpoint import CHECKPOINT_NAME, CheckpointError, load_checkpoint, save_checkpoint
from ltlx.train.csv_logs import CsvLogs
from ltlx.train.run_lock import RunLock
from ltlx.train.seeding import restore_rng_state, rng_state

ProgressFn = Callable[[int, Callable[[], Mapping[str, Any]]], None]
"""progress(env steps so far, status): called after every collection; `status()` builds the
method's status fields (cheap to skip: a display calls it only when it redraws)."""


@dataclass(frozen=True, kw_only=True, slots=True)
class Cadence:
    """When a run checkpoints, logs and evaluates, in env steps (summed over sub-envs)."""

    total_steps: int
    checkpoint_every: int
    """Steps per chunk: a seeded reset at its start, a checkpoint at its end."""
    log_every: int
    """Steps between rows of the method's CSV logs (also at step 0 and at the end)."""
    eval_every: int
    """Steps between evaluations (also at step 0 and at the end)."""

    def __post_init__(self) -> None:
        for name in ("total_steps", "checkpoint_every", "log_every", "eval_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")

    def chunk_end(self, chunk: int) -> int:
        return min((chunk + 1) * self.checkpoint_every, self.total_steps)


class Method(Protocol):
    """What a training method supplies to the engine. Every call gets the env steps done so far."""

    log_names: tuple[str, ...]
    """The CSV logs the method writes through `CsvLogs` (file names in the run folder)."""
    rng: np.random.Generator
    """The method's training RNG; saved and restored with the checkpoint."""

    def bind(self, logs: CsvLogs) -> None:
        """Receive the run's CSV logs before anything is collected."""
        ...

    def begin_chunk(self, chunk: int, step: int) -> None:
        """Reset every sub-env from seeds derived from (seed, chunk) and start collecting."""
        ...

    def collect(self, step: int) -> int:
        """Act and step the env once (an on-policy method: one rollout and its update); store what
        was seen. Returns the env transitions collected."""
        ...

    def learn(self, step: int, collected: int) -> None:
        """Gradient updates and other periodic work owed after `collected` more transitions."""
        ...

    def report(self, step: int, *, log: bool, evaluate: bool) -> None:
        """Write the rows of the method's logs (`log`) and/or run its evaluation (`evaluate`)."""
        ...

    def end_chunk(self, step: int) -> None:
        """Close the chunk: store open segments as truncated, log interrupted tasks."""
        ...

    def finish(self, step: int) -> None:
        """The run reached its budget (after the last `end_chunk`, before the final report)."""
        ...

    def status(self) -> Mapping[str, Any]:
        """Fields for the progress display (recent success, current hypothesis, ...)."""
        ...

    def state_dict(self) -> dict[str, Any]:
        """Everything the method needs to continue exactly (top-level checkpoint keys)."""
        ...

    def load_state_dict(self, state: Mapping[str, Any]) -> None: ...

    def on_checkpoint(self, run_dir: Path, step: int) -> None:
        """Write files beside the checkpoint (e.g. the evaluation policy)."""
        ...


@dataclass
class EngineState:
    """The engine's counters; saved as the checkpoint's `loop` entry."""

    step: int = 0
    chunk: int = 0
    last_log_step: int = -1
    last_eval_step: int = -1
    rows: dict[str, int] = field(default_factory=dict)
    """Rows of each CSV log at the checkpoint."""
    elapsed_s: float = 0.0
    """Wall-clock seconds spent in the loop over all sessions of the run."""


@dataclass(frozen=True, slots=True)
class RunOutcome:
    steps: int
    run_dir: Path
    finished: bool
    """False when the run stopped early (stop_after_chunks)."""


def run(
    method: Method,
    cadence: Cadence,
    *,
    run_dir: str | Path,
    resume: bool = False,
    progress: ProgressFn | None = None,
    stop_after_chunks: int | None = None,
    map_location: Any = "cpu",
) -> RunOutcome:
    """Train `method` into `run_dir` on `cadence` (see the module docstring)."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    with RunLock(run_dir), _restored(method, run_dir, resume, map_location) as (state, logs):
        started = time.perf_counter() - state.elapsed_s

        def checkpoint() -> None:
            method_state = method.state_dict()  # first: a method may flush buffered rows here
            state.rows = logs.counts()
            state.elapsed_s = time.perf_counter() - started
            logs.flush()
            payload = {**method_state, "rng": rng_state(method.rng), "loop": asdict(state)}
            save_checkpoint(run_dir / CHECKPOINT_NAME, payload)
            method.on_checkpoint(run_dir, state.step)

        def report(log: bool, evaluate: bool) -> None:
            method.report(state.step, log=log, evaluate=evaluate)
            if log:
                state.last_log_step = state.step
            if evaluate:
                state.last_eval_step = state.step

        if state.last_log_step < 0:  # a fresh run: the untrained method, at step 0
            report(log=True, evaluate=True)
        chunks_run = 0
        while state.step < cadence.total_steps:
            chunk_end = cadence.chunk_end(state.chunk)
            method.begin_chunk(state.chunk, state.step)
            while state.step < chunk_end:
                collected = method.collect(state.step)
                state.step += collected
                method.learn(state.step, collected)
                log = state.step // cadence.log_every > state.last_log_step // cadence.log_every
                evaluate = state.step // cadence.eval_every > state.last_eval_step // cadence.eval_every
                if log or evaluate:
                    report(log, evaluate)
                if progress is not None:
                    progress(state.step, method.status)
            method.end_chunk(state.step)
            state.chunk += 1
            if state.step >= cadence.total_steps:
                method.finish(state.step)
                log, evaluate = state.last_log_step != state.step, state.last_eval_step != state.step
                if log or evaluate:
                    report(log, evaluate)
            checkpoint()
            chunks_run += 1
            if stop_after_chunks is not None and chunks_run >= stop_after_chunks and state.step < cadence.total_steps:
                return RunOutcome(state.step, run_dir, finished=False)
        return RunOutcome(state.step, run_dir, finished=True)


@contextmanager
def _restored(method: Method, run_dir: Path, resume: bool, map_location: Any) -> Iterator[tuple[EngineState, CsvLogs]]:
    """Restore the method and the engine's state from the last checkpoint (when resuming), then
    open the CSV logs cut back to their rows at that checkpoint."""
    state = EngineState()
    ckpt_path = run_dir / CHECKPOINT_NAME
    if resume and ckpt_path.exists():
        ckpt = load_checkpoint(ckpt_path, map_location=map_location)
        try:
            method.load_state_dict(ckpt)
        except (RuntimeError, KeyError, ValueError) as err:
            # Networks or buffers of other shapes, or state the settings now need that the checkpoint
            # lacks (a fork's --set). Any other RuntimeError is a fault, and is shown as one.
            if isinstance(err, RuntimeError) and "loading state_dict" not in str(err):
                raise
            reason = " ".join(line.strip() for line in str(err).splitlines() if line.strip()) or type(err).__name__
            raise CheckpointError(f"the checkpoint does not fit this run's settings: {reason[:200]}") from err
        restore_rng_state(ckpt["rng"], method.rng)
        state = EngineState(**ckpt["loop"])
    with CsvLogs(run_dir, method.log_names, keep_rows=state.rows if resume else None) as logs:
        method.bind(logs)
        yield state, logs


class UpdateSchedule:
    """Off-policy updates: `updates_per_step` gradient steps per collected transition once
    `learning_starts` steps are collected (fractions accumulate: 0.25 = one update per 4 steps)."""

    def __init__(self, updates_per_step: float, learning_starts: int) -> None:
        self.updates_per_step = updates_per_step
        self.learning_starts = learning_starts
        self.owed = 0.0

    def due(self, step: int, collected: int, ready: bool) -> int:
        """How many updates to run now (`ready`: the buffer can be sampled)."""
        if step < self.learning_starts or not ready:
            return 0
        self.owed += collected * self.updates_per_step
        count = 0
        while self.owed >= 1.0:
            self.owed -= 1.0
            count += 1
        return count


@dataclass
class Outcomes:
    """Goals, tasks or episodes that ended since the last row: how many, how many succeeded or violated."""

    ended: int = 0
    successes: int = 0
    violations: int = 0

    def add(self, *, success: bool, violation: bool = False) -> None:
        self.ended += 1
        self.successes += int(success)
        self.violations += int(violation)

    def success_rate(self) -> float:
        return self.successes / self.ended if self.ended else float("nan")

    def violation_rate(self) -> float:
        return self.violations / self.ended if self.ended else float("nan")


@dataclass
class Throughput:
    """Seconds a method spent collecting and learning: in all, and since its last row."""

    elapsed_s: float = 0.0
    steps_at_last_row: int = 0
    time_since_row: float = 0.0

    def add(self, seconds: float) -> None:
        self.elapsed_s += seconds
        self.time_since_row += seconds

    def steps_per_s(self, step: int) -> float:
        return (step - self.steps_at_last_row) / self.time_since_row if self.time_since_row > 0 else float("nan")

    def row_written(self, step: int) -> None:
        self.steps_at_last_row, self.time_since_row = step, 0.0


class LossMeter:
    """Mean of each loss over the updates since the last row."""

    def __init__(self, names: tuple[str, ...]) -> None:
        self.names = names
        self.sums: dict[str, float] = {}
        self.count = 0

    def add(self, losses: Mapping[str, float]) -> None:
        for k, v in losses.items():
            self.sums[k] = self.sums.get(k, 0.0) + v
        self.count += 1

    def means(self) -> dict[str, float]:
        return {k: self.sums.get(k, 0.0) / self.count if self.count else float("nan") for k in self.names}

    def reset(self) -> None:
        self.sums, self.count = {}, 0

    def state_dict(self) -> dict[str, Any]:
        return {"sums": dict(self.sums), "count": self.count}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.sums, self.count = dict(state["sums"]), int(state["count"])
