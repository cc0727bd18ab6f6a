"""The one-hot encoder for small-integer observations (MiniGrid's symbolic view)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import ltlx.envs.registry  # noqa: F401  (registers the env ids)
from ltlx.agents.build import LearnerMismatch, build_learner, make_learner
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.networks import OneHotEncoder, categories_of


def test_each_feature_becomes_a_one_hot_block_of_its_cardinality() -> None:
    encoder = OneHotEncoder((3, 2, 4))
    out = encoder(torch.tensor([[2, 0, 3], [0, 1, 0]], dtype=torch.uint8))
    expected = torch.tensor([[0, 0, 1, 1, 0, 0, 0, 0, 1], [1, 0, 0, 0, 1, 1, 0, 0, 0]], dtype=torch.float32)
    assert encoder.out_dim == 9
    torch.testing.assert_close(out, expected)


def test_cardinalities_come_from_the_spaces_upper_bounds() -> None:
    assert categories_of(np.array([[10, 5, 2], [10, 5, 2]])) == (11, 6, 3, 11, 6, 3)
    with pytest.raises(ValueError, match="at most 64 values"):
        categories_of(np.full((2, 2), 255))


def test_minigrid_symbolic_view_declares_its_channel_bounds_and_stays_inside_them() -> None:
    env = gym.make("ltlx/MiniGrid-TwoKeysTwoDoors-v0", observation="symbolic")
    assert env.observation_space.high[0, 0].tolist() == [10, 5, 2]
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(200):
        assert env.observation_space.contains(obs)
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
        if terminated or truncated:
            obs, _ = env.reset()


def test_a_onehot_dqn_rebuilds_from_its_spec_with_the_same_values() -> None:
    env = gym.make("ltlx/MiniGrid-TwoKeysTwoDoors-v0", observation="symbolic")
    torch.manual_seed(0)
    agent = make_learner("dqn", env.observation_space, env.action_space, 18, sac=SACConfig(), dqn=DQNConfig(encoder="onehot", hidden=(32,)))
    copy = build_learner(agent.spec())
    copy.load_state_dict(agent.state_dict())
    obs = np.stack([env.reset(seed=s)[0] for s in range(4)])
    goals = np.eye(18, dtype=np.float32)[:4]
    np.testing.assert_array_equal(agent.value(obs, goals), copy.value(obs, goals))


def test_onehot_on_an_unbounded_observation_space_is_a_clear_mismatch() -> None:
    env = gym.make("ltlx/MiniGrid-TwoKeysTwoDoors-v0", observation="rgb")
    with pytest.raises(LearnerMismatch, match="encoder 'onehot'"):
        make_learner("dqn", env.observation_space, env.action_space, 18, sac=SACConfig(), dqn=DQNConfig(encoder="onehot"))
