from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import pytest

from ltlx.config.registry import load_registry
from ltlx.config.run_dir import create_run_dir, git_commit, load_run_config, newest_run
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
