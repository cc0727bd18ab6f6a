"""The training engine reproduces the recorded golden runs row for row (see golden_runs.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.train.golden_runs import RUNS, differences

FAST = ("toy", "toy-protogoal")
"""In the default suite: the explorer's two methods; GCRL-LTL's, LTL2Action's and the ZoneEnv run
go with the slow tests (the default suite has three minutes on two cores)."""


@pytest.mark.parametrize("name", FAST)
def test_toy_runs_match_their_golden_csvs(name: str, tmp_path: Path) -> None:
    assert differences(name, tmp_path) == []


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in RUNS if n not in FAST])
def test_the_other_runs_match_their_golden_csvs(name: str, tmp_path: Path) -> None:
    assert differences(name, tmp_path) == []
