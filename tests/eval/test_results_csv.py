"""The eval CSV: schema, crash-safe appending, resume without duplicates, repair of a cut-off row."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from ltlx.eval.results_csv import (
    COLUMNS,
    EpisodeRow,
    EvalCsvError,
    EvalCsvWriter,
    keep_evaluations_through,
    parquet_available,
    read_eval_csv,
    write_parquet,
)

ISSUE_COLUMNS = "run, method, seed, env_step, suite, task, layout_seed, episode, success, violation, steps, discounted_return"


def _row(episode: int, *, env_step: int = 1000, success: bool = True) -> EpisodeRow:
    return EpisodeRow(
        run="toy__ltlx__seed0__20260101T000000Z", method="ltlx", seed=0, env_step=env_step, suite="toy",
        task=f"task-{episode % 3}", layout_seed=10 + episode, episode=episode, success=success,
        violation=not success, steps=7 + episode, discounted_return=(0.99 ** (6 + episode)) * (1 if success else -1),
    )  # fmt: skip


def test_schema_is_exactly_the_issue_columns(tmp_path: Path) -> None:
    assert COLUMNS == tuple(c.strip() for c in ISSUE_COLUMNS.split(","))
    path = tmp_path / "eval.csv"
    with EvalCsvWriter(path) as w:
        w.append(_row(0))
        w.append(_row(1, success=False))
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(COLUMNS)
    assert lines[1].split(",")[8:11] == ["1", "0", "7"]
    df = read_eval_csv(path)
    assert list(df.columns) == list(COLUMNS)
    assert df["success"].tolist() == [True, False] and df["violation"].tolist() == [False, True]
    assert df["discounted_return"].tolist() == [_row(0).discounted_return, _row(1, success=False).discounted_return]
    assert df["env_step"].dtype.kind == "i" and df["run"].iloc[0] == _row(0).run


def test_resume_does_not_duplicate_rows(tmp_path: Path) -> None:
    path = tmp_path / "eval.csv"
    with EvalCsvWriter(path) as w:
        assert w.extend(_row(e) for e in range(3)) == 3
    with EvalCsvWriter(path) as w:  # a resumed run re-evaluates the same checkpoint
        assert w.complete(_row(0).run, "toy", 1000, 3) and not w.complete(_row(0).run, "toy", 1000, 4)
        assert w.extend(_row(e) for e in range(5)) == 2
        assert w.append(_row(0, env_step=2000))  # another evaluation point is new
    df = read_eval_csv(path)
    assert len(df) == 6 and not df.duplicated(["run", "suite", "env_step", "episode"]).any()


def test_a_cut_off_last_row_is_dropped_and_writing_continues(tmp_path: Path) -> None:
    path = tmp_path / "eval.csv"
    with EvalCsvWriter(path) as w:
        w.extend(_row(e) for e in range(2))
    with open(path, "a") as fh:
        fh.write("toy__ltlx__seed0,ltlx,0,1000,toy,task-2,12,2,1")  # killed in the middle of a row
    assert len(read_eval_csv(path)) == 2  # readers ignore it without touching the file
    with EvalCsvWriter(path) as w:
        assert w.append(_row(2))
    df = read_eval_csv(path)
    assert df["episode"].tolist() == [0, 1, 2]
    assert all(len(line.split(",")) == len(COLUMNS) for line in path.read_text().splitlines())


def test_a_forks_copy_keeps_the_rows_up_to_its_step_under_its_own_name(tmp_path: Path) -> None:
    path = tmp_path / "eval.csv"
    with EvalCsvWriter(path) as w:
        w.extend(_row(e, env_step=step) for step in (0, 400, 800) for e in range(2))
    with open(path, "a") as fh:
        fh.write("toy__ltlx__seed0,ltlx,0,80")  # the source was killed while evaluating
    keep_evaluations_through(path, 400, run="fork")
    df = read_eval_csv(path)
    assert df["env_step"].tolist() == [0, 0, 400, 400] and set(df["run"]) == {"fork"}
    assert df["discounted_return"].tolist() == [_row(e).discounted_return for e in (0, 1, 0, 1)]
    with EvalCsvWriter(path) as w:  # the fork's own evaluations append to it
        assert w.append(dataclasses.replace(_row(0, env_step=800), run="fork"))
    foreign = tmp_path / "foreign.csv"
    foreign.write_text("a,b\n1,2\n")
    with pytest.raises(EvalCsvError, match="not an ltlx evaluation CSV"):
        keep_evaluations_through(foreign, 400, run="fork")
    assert foreign.read_text() == "a,b\n1,2\n"


def test_foreign_or_malformed_files_are_refused(tmp_path: Path) -> None:
    other = tmp_path / "other.csv"
    other.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(EvalCsvError, match="not an ltlx evaluation CSV"):
        EvalCsvWriter(other)
    with pytest.raises(EvalCsvError, match="not an ltlx evaluation CSV"):
        read_eval_csv(other)
    bad = tmp_path / "bad.csv"
    bad.write_text(",".join(COLUMNS) + "\n1,2,3\n")
    with pytest.raises(EvalCsvError, match=r"bad.csv:2: expected 12 columns"):
        EvalCsvWriter(bad)


_WRITER_SCRIPT = """
import sys, time
from ltlx.eval.results_csv import EpisodeRow, EvalCsvWriter
with EvalCsvWriter(sys.argv[1]) as w:
    for e in range(100000):
        w.append(EpisodeRow("r", "ltlx", 0, 5, "toy", "t" * 200, e, e, e % 2 == 0, False, e, 0.5))
        time.sleep(0.0005)
"""


def test_a_killed_writer_leaves_only_complete_rows(tmp_path: Path) -> None:
    path = tmp_path / "eval.csv"
    proc = subprocess.Popen([sys.executable, "-c", _WRITER_SCRIPT, str(path)])
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and (not path.exists() or path.stat().st_size < 20_000):
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    df = read_eval_csv(path)
    assert len(df) > 50 and df["episode"].tolist() == list(range(len(df)))
    with EvalCsvWriter(path) as w:  # reopening repairs the file; every line is a full row
        w.append(EpisodeRow("r", "ltlx", 0, 5, "toy", "t", len(df), len(df), True, False, 1, 1.0))
    lines = path.read_text().splitlines()
    assert all(len(line.split(",")) == len(COLUMNS) for line in lines)
    assert len(lines) == len(df) + 2


def test_parquet_only_where_an_engine_is_installed(tmp_path: Path) -> None:
    df = pd.DataFrame([dataclasses.asdict(_row(0))])
    written = write_parquet(df, tmp_path / "eval.parquet")
    if not parquet_available():
        assert written is None and not (tmp_path / "eval.parquet").exists()
        return
    assert written is not None and len(pd.read_parquet(written)) == 1
