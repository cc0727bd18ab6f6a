"""benchmarks/next_goal_values.py: the values a learner that reads the next goal gives along one episode."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.cli.toy_run import train_tiny_toy
from tests.repo_scripts import load_script

values = load_script("benchmarks/next_goal_values.py")
CONTINUOUS = ("env.name=toy-continuous", "eval_suite=toy-continuous", "agent.sac.hidden=[32, 32]", "agent.batch_size=64")


def test_an_episode_s_rows_carry_the_goal_the_next_one_and_their_values(tmp_path: Path) -> None:
    run = train_tiny_toy(tmp_path / "run", *CONTINUOUS, "agent.sac.next_goal_share=0.5")
    rows = values.trace(run, "GF a & GF b", layout_seed=3, env_name="toy-continuous", steps=30, every=5)
    assert list(rows["step"]) == [0, 5, 10, 15, 20, 25]
    assert {"goal", "next_goal", "v_goal", "v_pair", "v_next", "thrust", "turn", "visits"} <= set(rows.columns)
    assert np.isfinite(rows["v_goal"]).all() and (rows["visits"].diff().fillna(0) >= 0).all()
    paired = rows[rows["next_goal"] != ""]
    assert np.isfinite(paired["v_pair"]).all() and np.isfinite(paired["v_next"]).all()
    assert rows.loc[rows["next_goal"] == "", "v_pair"].isna().all()
    out = tmp_path / "values.csv"
    assert values.main(["--run", str(run), "--formula", "GF a & GF b", "--layout-seed", "3", "--env", "toy-continuous",
                        "--steps", "10", "--every", "5", "--out", str(out)]) == 0  # fmt: skip
    assert out.read_text().count("\n") == 3


def test_a_run_trained_without_next_goals_is_refused(tmp_path: Path) -> None:
    run = train_tiny_toy(tmp_path / "run", *CONTINUOUS)
    with pytest.raises(SystemExit, match="without next goals"):
        values.trace(run, "GF a & GF b", layout_seed=3, env_name="toy-continuous", steps=5, every=1)
