from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.config.run_dir import create_run_dir, fork_run_dir, git_commit, load_run_config, newest_run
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


def test_a_fork_copies_the_source_and_keeps_its_evaluations_up_to_the_step(tmp_path: Path) -> None:
    cfg = load_registry().experiment("toy")
    t0 = dt.datetime(2026, 12, 13, 4, 0, 0, tzinfo=dt.UTC)
    source = create_run_dir(tmp_path, cfg, now=t0)
    (source / "checkpoint.pt").write_bytes(b"weights")
    (source / ".lock").write_text("123")
    (source / "eval").mkdir()
    (source / "eval" / "toy.csv").write_text(
        "run,env_step,success\n" + "".join(f"{source.name},{s},{s % 3}\n" for s in (0, 400, 800)))
    changed = load_run_config(source, ["explorer.label_count_epsilon=2"])
    assert changed.explorer.label_count_epsilon == 2.0 and load_run_config(source) == cfg
    fork = fork_run_dir(source, tmp_path, changed, step=400, overrides=["explorer.label_count_epsilon=2"],
                        now=t0 + dt.timedelta(seconds=1))  # fmt: skip
    assert load_run_config(fork) == changed
    assert (fork / "checkpoint.pt").read_bytes() == b"weights" and not (fork / ".lock").exists()
    assert (fork / "eval" / "toy.csv").read_text() == f"run,env_step,success\n{fork.name},0,0\n{fork.name},400,1\n"
    assert json.loads((fork / "run.json").read_text())["forked_from"] == {
        "run": str(source), "step": 400, "overrides": ["explorer.label_count_epsilon=2"]}
    assert (source / "eval" / "toy.csv").read_text().count("\n") == 4 and (source / ".lock").exists()
    with pytest.raises(ConfigError, match="label_count_epsilon: must be >= 0"):
        load_run_config(source, ["explorer.label_count_epsilon=-1"])
