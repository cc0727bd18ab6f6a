"""The training engine reproduces the recorded golden runs row for row (see golden_runs.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.train.golden_runs import RUNS, differences

FAST = ("toy", "toy-protogoal", "toy-gcrl", "toy-ltl2action")


@pytest.mark.parametrize("name", FAST)
def test_toy_runs_match_their_golden_csvs(name: str, tmp_path: Path) -> None:
    assert differences(name, tmp_path) == []


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in RUNS if n not in FAST])
def test_zones_run_matches_its_golden_csvs(name: str, tmp_path: Path) -> None:
    assert differences(name, tmp_path) == []
