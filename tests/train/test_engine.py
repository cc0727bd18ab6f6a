"""The run engine's guarantees: one writer per run folder, logs that a kill at any instant cannot
lose, resumes that check what they need, failed runs that leave nothing behind, and one trainer
per registry method."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ltlx.cli.app import main
from ltlx.config.schema import METHODS
from ltlx.eval.loaders import run_loaders
from ltlx.train.csv_logs import CsvLog, ResumeError
from ltlx.train.engine import UpdateSchedule
from ltlx.train.run_lock import RunLock, RunLocked
from ltlx.train.trainers import TRAINERS

pytestmark = pytest.mark.spot
TINY = ["--preset", "quick", "--steps", "400", "--seed", "1", "-q", "--set", "env.num_envs=2", "--set", "explorer.log_every=200",
        "--set", "explorer.refresh_every=200", "--set", "explorer.lspi.warmup=200", "--set", "agent.learning_starts=100",
        "--set", "checkpoint_every=200", "--set", "eval_episodes=2"]  # fmt: skip


def _train_tiny(results: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    assert main(["train", "toy", "--results", str(results), *TINY]) == 0
    return Path(capsys.readouterr().out.strip().splitlines()[-1])


def test_every_registry_method_has_one_trainer_and_one_run_loader() -> None:
    assert set(TRAINERS) == set(METHODS)
    assert set(run_loaders()) == set(METHODS)


def test_a_second_writer_of_a_run_folder_is_refused_with_the_holders_pid(tmp_path: Path) -> None:
    with RunLock(tmp_path):
        with pytest.raises(RunLocked, match=f"pid {os.getpid()}"):
            RunLock(tmp_path).__enter__()
    with RunLock(tmp_path):  # released on exit: the next writer gets it
        pass


def test_resume_of_a_locked_run_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _train_tiny(tmp_path, capsys)
    before = {p.name: p.read_bytes() for p in run.glob("*.csv")}
    with RunLock(run):
        assert main(["train", "--resume", str(run), "--steps", "600", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "being written by another process" in err[0]
    assert {p.name: p.read_bytes() for p in run.glob("*.csv")} == before


def test_resuming_a_finished_run_changes_no_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _train_tiny(tmp_path, capsys)
    before = {p.relative_to(run): p.read_bytes() for p in run.rglob("*.csv")}
    assert main(["train", "--resume", str(run), "-q"]) == 0
    assert {p.relative_to(run): p.read_bytes() for p in run.rglob("*.csv")} == before


def test_resume_names_a_log_the_checkpoint_needs_but_the_folder_lacks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _train_tiny(tmp_path, capsys)
    (run / "goals.csv").unlink()
    assert main(["train", "--resume", str(run), "--steps", "600", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "goals.csv is missing" in err[0]


def test_a_failed_train_leaves_no_half_made_run_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # SAC on the toy grid's discrete actions fails when the learner is built, before any checkpoint.
    assert main(["train", "toy", "--results", str(tmp_path), *TINY, "--set", "agent.algo=sac"]) == 2
    assert "needs a Box action space" in capsys.readouterr().err
    assert list((tmp_path / "runs").rglob("config.resolved.yaml")) == []


def _log_with_rows(path: Path, rows: int) -> None:
    log = CsvLog(path, keep_rows=None)
    for k in range(rows):
        log.append({"step": k, "value": k * 0.5})
    log.close()


def test_cutting_a_log_back_keeps_the_checkpointed_rows_and_appends_after_them(tmp_path: Path) -> None:
    path = tmp_path / "metrics.csv"
    _log_with_rows(path, 10)
    log = CsvLog(path, keep_rows=4)
    log.append({"step": 99, "value": 1.0})
    log.close()
    assert path.read_text().splitlines() == ["step,value", "0,0.0", "1,0.5", "2,1.0", "3,1.5", "99,1.0"]


def test_a_kill_while_a_log_is_cut_back_loses_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "hypotheses.csv"
    _log_with_rows(path, 10)
    original = path.read_bytes()

    def killed(*_: object) -> None:
        raise KeyboardInterrupt  # the process dies between writing the rebuilt file and renaming it

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        CsvLog(path, keep_rows=4)
    assert path.read_bytes() == original
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hypotheses.csv"]


def test_a_log_shorter_than_its_checkpoint_says_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "metrics.csv"
    _log_with_rows(path, 3)
    with pytest.raises(ResumeError, match="has 3 complete rows, but the checkpoint counts 5"):
        CsvLog(path, keep_rows=5)


def test_update_schedule_accumulates_fractions_and_waits_for_learning_starts() -> None:
    schedule = UpdateSchedule(updates_per_step=0.25, learning_starts=8)
    assert schedule.due(4, 4, ready=True) == 0  # before learning_starts nothing is owed
    assert [schedule.due(step, 2, ready=True) for step in (8, 10, 12, 14)] == [0, 1, 0, 1]
    assert schedule.due(16, 2, ready=False) == 0 and schedule.owed == 0.0  # an empty buffer owes nothing
