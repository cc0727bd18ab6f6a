"""GCRL-LTL end to end on the continuous toy grid: train reach(p) goals without LTL, then solve `!x U y` tasks."""

from __future__ import annotations

import pytest

from pathlib import Path

import gymnasium as gym
import pandas as pd
from gymnasium.vector import AutoresetMode

from ltlx.agents.config import SACConfig
from ltlx.buffers.config import ReplayConfig
from ltlx.config.schema import AgentConfig
from ltlx.baselines.gcrl.config import GCRLConfig
from ltlx.baselines.gcrl.policy import load_task_policy
from ltlx.train.gcrl import train_gcrl
from tests.baselines.task_eval import TOY_PROPS, run_tasks, toy_tasks

SUCCESS_LEVEL = 0.8
"""Success on 64 fixed `!x U y` tasks after 8k steps with hindsight relabelling (≈ 20 s; 0.95 measured)."""


def _vec() -> gym.vector.VectorEnv:
    return gym.vector.SyncVectorEnv([lambda: gym.make("ltlx/ToyContinuous-v0") for _ in range(4)], autoreset_mode=AutoresetMode.NEXT_STEP)


@pytest.mark.slow  # ~20-30 s of training; runs with `bash scripts/test.sh --slow` (CI runs both)
def test_reach_policy_plus_planning_solves_until_tasks(tmp_path: Path):
    # The toy budget needs hindsight relabelling (GCRL-LTL trains without it; the ZoneEnv default is 0).
    cfg = GCRLConfig(eval_episodes=50, edge_step_budget=50)
    learner = AgentConfig(
        sac=SACConfig(gamma=0.9, actor_lr=1e-3, critic_lr=1e-3, hidden=(64, 64)), replay=ReplayConfig(relabel_ratio=0.8),
        batch_size=128, learning_starts=500, updates_per_step=0.5, num_threads=1,
    )  # fmt: skip
    result = train_gcrl(_vec(), cfg, learner, propositions=TOY_PROPS, total_steps=8_000, seed=0, run_dir=tmp_path,
                        checkpoint_every=100_000, eval_env=_vec(), eval_every=4_000)  # fmt: skip
    df = pd.read_csv(result.metrics_path)
    assert list(df["step"]) == [0, 4_000, 8_000]
    assert df["eval/success_rate"].iloc[-1] > df["eval/success_rate"].iloc[0]
    policy = load_task_policy(tmp_path)
    assert policy.method == "gcrl-ltl" and policy.env_step == 8_000
    outcome = run_tasks(policy, "ltlx/ToyContinuous-v0", toy_tasks(64, 1))
    assert outcome["success_rate"] >= SUCCESS_LEVEL, outcome
