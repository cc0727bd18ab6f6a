"""LTL2Action's PPO: losses on hand-made numbers, learning on the toy grid, and exact resume."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
import torch

from ltlx.baselines.ltl2action.config import LTL2ActionConfig, PPOConfig
from ltlx.baselines.ltl2action.policy import load_task_policy
from ltlx.baselines.ltl2action.ppo import gae, ppo_losses
from gymnasium.vector import AutoresetMode

from ltlx.envs.vector import make_vector_env
from ltlx.train.ltl2action import train_ltl2action
from tests.baselines.task_eval import TOY_PROPS, run_tasks, toy_tasks

TOY_PPO = PPOConfig(num_envs=8, frames_per_proc=64, epochs=4, batch_size=256, gamma=0.94, lr=3e-3, entropy_coef=0.01)
TOY = LTL2ActionConfig(sampler="Until_1_1_1_1", ppo=TOY_PPO, num_threads=1)


def test_gae_on_hand_computed_numbers():
    # One env, three steps; the task ends after step 1 (done), so step 1 does not bootstrap.
    rewards = torch.tensor([[0.0], [1.0], [0.0]])
    values = torch.tensor([[0.5], [0.8], [0.2]])
    dones = torch.tensor([[False], [True], [False]])
    adv, ret = gae(rewards, values, dones, torch.tensor([0.4]), gamma=0.9, lam=0.5)
    d2 = 0.0 + 0.9 * 0.4 - 0.2  # 0.16
    d1 = 1.0 - 0.8  # 0.2, no bootstrap
    d0 = 0.0 + 0.9 * 0.8 - 0.5  # 0.22
    expected = torch.tensor([[d0 + 0.9 * 0.5 * d1], [d1], [d2]])
    torch.testing.assert_close(adv, expected)
    torch.testing.assert_close(ret, expected + values)


def test_ppo_losses_clip_ratio_and_value():
    old = torch.log(torch.tensor([0.5, 0.5]))
    new = torch.log(torch.tensor([0.8, 0.2]))  # ratios 1.6 and 0.4
    adv = torch.tensor([1.0, -1.0])
    policy, value = ppo_losses(new, old, adv, torch.tensor([2.0, 0.0]), torch.tensor([1.0, 0.0]), torch.tensor([1.5, 1.0]), clip_eps=0.2)
    # min(1.6·1, 1.2·1) = 1.2; min(0.4·−1, 0.8·−1) = −0.8; loss = −mean = −0.2
    assert math.isclose(policy.item(), -0.2, abs_tol=1e-6)
    # v=2 (old 1, clipped to 1.2): max(0.25, 0.09) = 0.25; v=0: max(1, 1) = 1 → mean 0.625
    assert math.isclose(value.item(), 0.625, abs_tol=1e-6)


def _train(run_dir: Path, total: int, config: LTL2ActionConfig = TOY, *, updates_per_chunk: int = 10, **kwargs):
    env = make_vector_env("ltlx/Toy-v0", config.ppo.num_envs, autoreset_mode=AutoresetMode.DISABLED)
    return train_ltl2action(env, config, propositions=TOY_PROPS, total_steps=total, seed=0, run_dir=run_dir,
                            checkpoint_every=updates_per_chunk * config.ppo.rollout_size, **kwargs)  # fmt: skip


SUCCESS_LEVEL = 0.8
"""Deterministic success on 48 fixed `!x U y` toy tasks after 60k steps (≈ 20–30 s on 2 shared cores; 0.875 measured); the untrained policy scores below 0.5."""


@pytest.mark.slow  # ~20-30 s of training; runs with `bash scripts/test.sh --slow` (CI runs both)
def test_learns_until_tasks_on_the_toy_grid(tmp_path: Path):
    untrained = _train(tmp_path / "untrained", 1)  # one update: essentially the initial policy
    before = run_tasks(load_task_policy(tmp_path / "untrained"), "ltlx/Toy-v0", toy_tasks(48, 7))
    result = _train(tmp_path / "run", 60_000)
    df = pd.read_csv(result.run_dir / "metrics.csv")
    assert df["step"].iloc[0] == 0 and df["step"].iloc[-1] == result.steps >= 60_000
    assert df["train/success_rate"].iloc[-5:].mean() > df["train/success_rate"].iloc[1:6].mean()
    after = run_tasks(load_task_policy(tmp_path / "run"), "ltlx/Toy-v0", toy_tasks(48, 7))
    assert untrained.steps == TOY_PPO.rollout_size and before["success_rate"] < 0.5
    assert after["success_rate"] >= SUCCESS_LEVEL, (before, after)


class _Killed(Exception):
    pass


def test_resume_after_a_kill_writes_the_same_metrics(tmp_path: Path):
    cfg = TOY
    total = 6 * TOY_PPO.rollout_size  # two chunks of 3 updates
    full = pd.read_csv(_train(tmp_path / "full", total, cfg, updates_per_chunk=3).run_dir / "metrics.csv")

    def kill(step: int, status: object) -> None:
        if step >= 5 * TOY_PPO.rollout_size:  # inside the second chunk: rows 4-5 are written again
            raise _Killed

    with pytest.raises(_Killed):
        _train(tmp_path / "killed", total, cfg, updates_per_chunk=3, progress=kill)
    resumed = pd.read_csv(_train(tmp_path / "killed", total, cfg, updates_per_chunk=3, resume=True).run_dir / "metrics.csv")
    keep = [c for c in full.columns if not c.startswith("time/")]
    pd.testing.assert_frame_equal(full[keep], resumed[keep])
    assert len(full) == 7 and not full.iloc[1:][keep].isna().any().any()
