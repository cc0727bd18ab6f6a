"""Checkpoints: atomic, code-free, and a killed-then-resumed run repeats the uninterrupted one exactly."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import torch

from ltlx.train.checkpoint import CHECKPOINT_NAME, CheckpointError, load_checkpoint, save_checkpoint
from ltlx.train.lowlevel import METRICS_NAME

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def _script(run_dir: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONHASHSEED": "0"}
    return subprocess.run(
        [sys.executable, str(HERE / "toy_runs.py"), str(run_dir), *args], env=env, capture_output=True, text=True, timeout=120
    )


def _deterministic_columns(path: Path) -> pd.DataFrame:
    df = pd.read_csv(path)
    return df[[c for c in df.columns if not c.startswith("time/")]]


# Each trains three times over (about 15 s on a free core): with the slow tests, to keep the
# default suite inside its three minutes; the explorer's kill-and-resume test is the default's.
@pytest.mark.slow
@pytest.mark.parametrize("algo", ["dqn", "dqn-self-loop-guard", "dqn-loop-guard", "sac", "sac-zones-recipe"])
def test_kill_and_resume_gives_the_same_metrics_as_an_uninterrupted_run(tmp_path: Path, algo: str) -> None:
    total = "1400"
    straight = _script(tmp_path / "straight", algo, total)
    assert straight.returncode == 0, straight.stderr

    # Killed with SIGKILL mid-chunk (checkpoints at 400 and 800; rows already written at 900).
    killed = _script(tmp_path / "killed", algo, total, "--kill-at", "1000")
    assert killed.returncode == -9, killed.stderr
    assert load_checkpoint(tmp_path / "killed" / CHECKPOINT_NAME)["loop"]["step"] == 800
    resumed = _script(tmp_path / "killed", algo, total, "--resume")
    assert resumed.returncode == 0, resumed.stderr

    a = _deterministic_columns(tmp_path / "straight" / METRICS_NAME)
    b = _deterministic_columns(tmp_path / "killed" / METRICS_NAME)
    assert len(a) == 6 and list(a["step"]) == [0, 300, 600, 900, 1200, 1400]
    assert not a.iloc[1:].isna().any().any()  # the step-0 row has no training stats yet
    pd.testing.assert_frame_equal(a, b)
    end_a = load_checkpoint(tmp_path / "straight" / CHECKPOINT_NAME)
    end_b = load_checkpoint(tmp_path / "killed" / CHECKPOINT_NAME)
    for name, tensor in end_a["agent"][next(iter(end_a["agent"]))].items():
        torch.testing.assert_close(tensor, end_b["agent"][next(iter(end_b["agent"]))][name], rtol=0, atol=0)


def test_failed_save_keeps_the_previous_checkpoint_and_leaves_no_temp_file(tmp_path: Path) -> None:
    path = tmp_path / "ckpt.pt"
    save_checkpoint(path, {"step": 1, "w": torch.ones(3)})

    class Unsaveable:
        def __reduce__(self) -> tuple[object, ...]:
            raise RuntimeError("boom, mid-write")

    with pytest.raises(RuntimeError, match="mid-write"):
        save_checkpoint(path, {"step": 2, "w": torch.zeros(1000), "bad": Unsaveable()})
    assert load_checkpoint(path)["step"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ckpt.pt"]


class _Payload:
    """Unpickling this would run code; weights_only loading must refuse it."""

    def __reduce__(self) -> tuple[object, ...]:
        return (os.system, ("echo pwned",))


def test_loading_refuses_a_checkpoint_that_would_execute_code(tmp_path: Path) -> None:
    path = tmp_path / "evil.pt"
    with path.open("wb") as f:
        torch.save({"format": "ltlx.run/2", "x": _Payload()}, f)
    with pytest.raises(CheckpointError, match="damaged or not an ltlx file") as err:
        load_checkpoint(path)
    assert "weights_only" not in str(err.value)


@pytest.mark.parametrize("content", [b"", b"\x00garbage" * 10, b"PK\x03\x04 truncated zip"])
def test_damaged_or_foreign_files_are_named_as_such(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / CHECKPOINT_NAME
    path.write_bytes(content)
    with pytest.raises(CheckpointError, match="damaged or not an ltlx file"):
        load_checkpoint(path)


def test_a_checkpoint_of_another_layout_is_refused_with_its_format(tmp_path: Path) -> None:
    path = tmp_path / CHECKPOINT_NAME
    torch.save({"format": "ltlx.lowlevel/1", "step": 3}, path)
    with pytest.raises(CheckpointError, match="'ltlx.lowlevel/1'"):
        load_checkpoint(path)
    torch.save({"step": 3}, path)
    with pytest.raises(CheckpointError, match="no ltlx format tag"):
        load_checkpoint(path)


def test_a_save_removes_temporary_files_a_killed_save_left(tmp_path: Path) -> None:
    path = tmp_path / CHECKPOINT_NAME
    (tmp_path / f"{CHECKPOINT_NAME}.abc123.tmp").write_bytes(b"half a checkpoint")
    save_checkpoint(path, {"step": 1})
    assert sorted(p.name for p in tmp_path.iterdir()) == [CHECKPOINT_NAME]
