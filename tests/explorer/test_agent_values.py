"""The explorer's state features ψ(s) for LSPI (`FrozenFeatures`): embedding once per fit."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.explorer.agent_values import FrozenFeatures


@pytest.mark.parametrize("kind", ["critic-goal", "critic", "observation"])
def test_features_from_an_embedding_equal_the_direct_features(kind: str) -> None:
    torch.manual_seed(0)
    agent = make_dqn((12, 12, 3), goal_dim=5, num_actions=4, config=DQNConfig(encoder="cnn", hidden=(32,)))
    obs = np.random.default_rng(0).integers(0, 256, size=(7, 12, 12, 3), dtype=np.uint8)
    features = FrozenFeatures(agent, kind)
    goal_a, goal_b = np.eye(5, dtype=np.float32)[0], np.eye(5, dtype=np.float32)[3]
    z = features.embed(obs)
    for goal in (goal_a, goal_b):
        np.testing.assert_allclose(features.from_embedding(z, goal), features(obs, goal), rtol=1e-6, atol=1e-6)
    # the goal enters ψ only for critic-goal features
    differs = not np.allclose(features(obs, goal_a), features(obs, goal_b))
    assert differs == (kind == "critic-goal")
