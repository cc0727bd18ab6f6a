"""The sweep's status table, SWEEP/status.csv: one row per job (training trial, final evaluation,
reference level), rewritten atomically whenever a job changes state and every few seconds while
jobs run, so that a killed sweep leaves a complete table that its rerun reads back.

Columns: job, kind, experiment, seed, point, state, attempts, steps_done, target_steps, wall_s,
last_success, run, log, error. `state` is one of STATES; `attempts` counts processes started over
every invocation of the sweep; `wall_s` is their summed wall time; `last_success` is the latest
learning-curve success rate of a trial (the success rate of an evaluation job); `error` the last
line its log held when it last failed.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, fields
from pathlib import Path

from ltlx.files import write_text_atomic

PENDING, RUNNING, FINISHED, FAILED, SKIPPED, INTERRUPTED = "pending", "running", "finished", "failed", "skipped", "interrupted"
STATES = (PENDING, RUNNING, FINISHED, FAILED, SKIPPED, INTERRUPTED)
"""skipped: never run because the job it needs failed; interrupted: running when the sweep was stopped."""

TRAIN, FINAL, REFERENCE = "train", "final", "reference"


@dataclass
class JobStatus:
    job: str
    kind: str
    experiment: str = ""
    seed: int | None = None
    point: str = ""
    """The grid point, `key=value` pairs separated by spaces."""
    state: str = PENDING
    attempts: int = 0
    steps_done: int = 0
    target_steps: int = 0
    wall_s: float = 0.0
    last_success: float = math.nan
    run: str = ""
    log: str = ""
    error: str = ""


COLUMNS = tuple(f.name for f in fields(JobStatus))


def write_status(path: Path, rows: list[JobStatus]) -> None:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_cell(getattr(row, name)) for name in COLUMNS])
    write_text_atomic(path, buf.getvalue())


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def read_status(path: Path) -> dict[str, JobStatus]:
    """The rows of a previous invocation by job id; {} if there is no readable table (the sweep
    then judges every job from its files alone)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return {}
    rows: dict[str, JobStatus] = {}
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is None or tuple(reader.fieldnames) != COLUMNS:
        return {}
    for record in reader:
        try:
            status = JobStatus(
                job=record["job"], kind=record["kind"], experiment=record["experiment"],
                seed=int(record["seed"]) if record["seed"] else None, point=record["point"],
                state=record["state"] if record["state"] in STATES else PENDING, attempts=int(record["attempts"] or 0),
                steps_done=int(record["steps_done"] or 0), target_steps=int(record["target_steps"] or 0),
                wall_s=float(record["wall_s"] or 0.0), last_success=float(record["last_success"] or "nan"),
                run=record["run"], log=record["log"], error=record["error"],
            )  # fmt: skip
        except ValueError:
            continue
        rows[status.job] = status
    return rows
