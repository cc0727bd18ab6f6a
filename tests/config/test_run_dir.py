from __future__ import annotations

import datetime as dt
import json
import shutil
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.config.run_dir import create_run_dir, fork_run_dir, git_commit, load_run_config, newest_run, record_fork
from ltlx.config.strict import ConfigError


def test_run_folder_records_config_versions_and_commit(tmp_path: Path) -> None:
    cfg = load_registry().experiment("zones", ["seed=4"])
    t0 = dt.datetime(2026, 12, 13, 4, 0, 0, tzinfo=dt.UTC)
    run = create_run_dir(tmp_path, cfg, argv=["ltlx", "train", "zones"], now=t0)
    assert run.parent == tmp_path / "runs" / "zones" and run.name == "zones__ltlx__seed4__20261213T040000Z"
    assert load_run_config(run) == cfg
    info = json.loads((run / "run.json").read_text())
    assert info["argv"] == ["ltlx", "train", "zones"] and info["versions"]["spottl"] != "not installed"
    assert info["version"] == info["versions"]["ltlx"] != "not installed"
    assert set(info["git"]) == {"commit", "dirty"}  # the tests run from the checkout
    later = create_run_dir(tmp_path, cfg, now=t0 + dt.timedelta(seconds=5))
    same_second = create_run_dir(tmp_path, cfg, now=t0 + dt.timedelta(seconds=5))
    assert same_second.name.endswith("-2")
    assert newest_run(tmp_path, "zones") in (later, same_second)
    assert newest_run(tmp_path, "minigrid") is None


def test_git_is_none_outside_a_checkout(tmp_path: Path) -> None:
    assert git_commit(tmp_path) is None
    assert git_commit()["commit"]  # type: ignore[index]


def test_load_run_config_refuses_other_folders(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not a run folder"):
        load_run_config(tmp_path)


def test_a_fork_copies_the_source_checkpoint_first_but_not_its_lock(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cfg = load_registry().experiment("toy")
    t0 = dt.datetime(2026, 12, 13, 4, 0, 0, tzinfo=dt.UTC)
    source = create_run_dir(tmp_path, cfg, now=t0)
    for name in ("a_log.csv", "checkpoint.pt", "z_policy.pt"):
        (source / name).write_bytes(name.encode())
    (source / ".lock").write_text("123")
    (source / "eval").mkdir()
    (source / "eval" / "toy.csv").write_text("rows\n")
    # unfinished atomic writes of a source still training
    (source / "checkpoint.pt.k3j2.tmp").write_bytes(b"half")
    (source / "eval" / ".toy.csv.x81.tmp.csv").write_text("half")
    changed = load_run_config(source, ["explorer.label_count_epsilon=2"])
    assert changed.explorer.label_count_epsilon == 2.0 and load_run_config(source) == cfg
    copied: list[str] = []
    real_copy = shutil.copy2
    monkeypatch.setattr(shutil, "copy2", lambda src, dst: (copied.append(Path(src).name), real_copy(src, dst))[1])
    fork = fork_run_dir(source, tmp_path, changed, first=("checkpoint.pt",), skip=(".lock",), now=t0 + dt.timedelta(seconds=1))
    assert copied == ["checkpoint.pt", "a_log.csv", "z_policy.pt"]
    assert load_run_config(fork) == changed
    assert (fork / "checkpoint.pt").read_bytes() == b"checkpoint.pt" and not (fork / ".lock").exists()
    assert (fork / "eval" / "toy.csv").read_text() == "rows\n"
    assert not list(fork.glob("*.tmp")) and [f.name for f in (fork / "eval").iterdir()] == ["toy.csv"]
    record_fork(fork, source, 400, ["explorer.label_count_epsilon=2"])
    info = json.loads((fork / "run.json").read_text())
    assert info["forked_from"] == {"run": str(source), "step": 400, "overrides": ["explorer.label_count_epsilon=2"]}
    assert info["experiment"] == "toy" and (source / ".lock").exists() and "forked_from" not in json.loads((source / "run.json").read_text())
    with pytest.raises(ConfigError, match="label_count_epsilon: must be >= 0"):
        load_run_config(source, ["explorer.label_count_epsilon=-1"])


def test_a_fork_that_cannot_copy_leaves_no_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cfg = load_registry().experiment("toy")
    source = create_run_dir(tmp_path / "a", cfg)
    (source / "checkpoint.pt").write_bytes(b"weights")

    def full_disk(src: object, dst: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(shutil, "copy2", full_disk)
    with pytest.raises(OSError, match="No space"):
        fork_run_dir(source, tmp_path / "b", cfg)
    assert not list((tmp_path / "b" / "runs" / "toy").iterdir())
