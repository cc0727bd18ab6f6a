"""The pure pieces of SAC and Double DQN: targets cut bootstrapping on termination only, and the networks."""

from __future__ import annotations

import math
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import torch
from torch import distributions as D

from ltlx.agents.build import LearnerMismatch, make_learner
from ltlx.agents.config import DQNConfig, SACConfig
from ltlx.agents.dqn import double_q_target, epsilon_at, make_dqn
from ltlx.agents.networks import CNNEncoder, FlatEncoder, SquashedGaussianActor
from ltlx.agents.sac import alpha_loss, polyak_update, soft_td_target


def test_double_q_target_bootstraps_truncated_and_stops_at_terminal() -> None:
    reward = torch.tensor([0.0, 1.0, -1.0, 0.0])
    terminal = torch.tensor([False, True, True, False])  # row 3 is a time-limit truncation: not terminal
    online = torch.tensor([[0.1, 0.9], [0.5, 0.0], [0.3, 0.2], [0.8, 0.2]])
    target_q = torch.tensor([[0.4, 0.6], [7.0, 7.0], [7.0, 7.0], [0.3, 0.9]])
    out = double_q_target(reward, terminal, online, target_q, gamma=0.9, bounds=(-1.0, 1.0))
    # Double DQN: the online net picks the action (1, -, -, 0), the target net values it.
    torch.testing.assert_close(out, torch.tensor([0.9 * 0.6, 1.0, -1.0, 0.9 * 0.3]))


def test_double_q_target_is_clipped_to_the_return_range() -> None:
    out = double_q_target(
        torch.tensor([0.0, 0.0]), torch.tensor([False, False]), torch.tensor([[5.0], [-5.0]]),
        torch.tensor([[5.0], [-5.0]]), gamma=0.9, bounds=(-1.0, 1.0),
    )
    torch.testing.assert_close(out, torch.tensor([1.0, -1.0]))


def test_soft_td_target_uses_min_q_and_entropy_only_when_not_terminal() -> None:
    out = soft_td_target(
        reward=torch.tensor([0.0, 1.0]), terminal=torch.tensor([False, True]),
        next_q1=torch.tensor([0.5, 3.0]), next_q2=torch.tensor([0.4, 3.0]),
        next_log_prob=torch.tensor([-1.0, -1.0]), alpha=torch.tensor(0.1), gamma=0.9,
    )
    torch.testing.assert_close(out, torch.tensor([0.9 * (0.4 + 0.1), 1.0]))


def test_soft_td_target_without_entropy_backup_and_with_per_row_discounts() -> None:
    out = soft_td_target(
        reward=torch.tensor([0.0, 0.5, 1.0]), terminal=torch.tensor([False, False, True]),
        next_q1=torch.tensor([0.5, 0.2, 3.0]), next_q2=torch.tensor([0.4, 0.3, 3.0]),
        next_log_prob=torch.tensor([-1.0, -1.0, -1.0]), alpha=torch.tensor(0.1),
        gamma=torch.tensor([0.9, 0.81, 0.9]), backup_entropy=False,
    )
    # no α log π term; each row bootstraps with its own γ^steps (n-step returns)
    torch.testing.assert_close(out, torch.tensor([0.9 * 0.4, 0.5 + 0.81 * 0.2, 1.0]))


def test_alpha_loss_raises_alpha_when_entropy_is_below_target() -> None:
    log_alpha = torch.zeros((), requires_grad=True)
    # log π = 3 means entropy ≈ -3, below a target of -1: the gradient step must increase α.
    alpha_loss(log_alpha, torch.full((8,), 3.0), target_entropy=-1.0).backward()
    assert log_alpha.grad is not None and log_alpha.grad.item() < 0


def test_polyak_update_moves_target_by_tau() -> None:
    source, target = torch.nn.Linear(2, 1), torch.nn.Linear(2, 1)
    before = target.weight.detach().clone()
    polyak_update(target, source, tau=0.25)
    torch.testing.assert_close(target.weight, 0.75 * before + 0.25 * source.weight.detach())


def test_squashed_gaussian_log_prob_matches_torch_distributions() -> None:
    torch.manual_seed(0)
    actor = SquashedGaussianActor(FlatEncoder((3,)), goal_dim=2, action_dim=2, hidden=(16, 16))
    obs, goal = torch.randn(64, 3), torch.randn(64, 2)
    action, logp = actor(obs, goal)
    assert action.abs().max() < 1.0
    # Recompute the density of the same actions with torch's own tanh-transformed Normal.
    h = torch.relu(actor.body(torch.cat([obs, goal], -1)))
    lo, hi = actor.log_std_bounds
    std = (lo + 0.5 * (hi - lo) * (torch.tanh(actor.log_std(h)) + 1.0)).exp()
    dist = D.TransformedDistribution(D.Normal(actor.mean(h), std), [D.TanhTransform(cache_size=1)])
    expected = dist.log_prob(action.clamp(-1 + 1e-6, 1 - 1e-6)).sum(-1)
    torch.testing.assert_close(logp, expected, atol=2e-3, rtol=1e-3)


def test_epsilon_schedule_is_linear_then_flat() -> None:
    cfg = DQNConfig(eps_start=1.0, eps_end=0.1, eps_decay_steps=100)
    assert epsilon_at(0, cfg) == 1.0 and math.isclose(epsilon_at(50, cfg), 0.55) and epsilon_at(500, cfg) == pytest.approx(0.1)


def test_cnn_q_network_reads_rgb_images() -> None:
    torch.manual_seed(0)
    agent = make_dqn((10, 10, 3), goal_dim=6, num_actions=4, config=DQNConfig(encoder="cnn", hidden=(32,)))
    assert isinstance(agent.q_net.encoder, CNNEncoder)
    images = torch.zeros(2, 10, 10, 3, dtype=torch.uint8)
    images[1, 3, 4] = 255  # one pixel differs
    goal = torch.zeros(2, 6)
    q = agent.q_net(images, goal)
    assert q.shape == (2, 4) and not torch.allclose(q[0], q[1])
    actions = agent.act(images.numpy(), goal.numpy(), explore=False, step=0)
    assert actions.shape == (2,) and np.isin(actions, np.arange(4)).all()


def test_patch_cnn_sees_one_vector_per_tile_at_a_fraction_of_the_cost() -> None:
    torch.manual_seed(0)
    full = CNNEncoder((56, 56, 3))
    patch = CNNEncoder((56, 56, 3), patch=8)
    # one 8 × 8 tile → one cell of a 7 × 7 grid; the later convolutions keep that grid
    assert patch.convs[0].kernel_size == (8, 8) and patch.convs[0].stride == (8, 8)
    assert patch.head[0].in_features == 32 * 7 * 7
    assert full.head[0].in_features == 32 * 14 * 14
    assert sum(p.numel() for p in patch.parameters()) < sum(p.numel() for p in full.parameters()) / 2
    images = torch.zeros(3, 56, 56, 3, dtype=torch.uint8)
    images[1, 8:16, 0:8] = 255  # one tile differs
    images[2, 9, 1] = 255  # one pixel of the same tile
    features = patch(images)
    assert features.shape == (3, 128)
    assert not torch.allclose(features[0], features[1]) and not torch.allclose(features[0], features[2])
    agent = make_dqn((56, 56, 3), goal_dim=6, num_actions=4, config=DQNConfig(encoder="cnn", cnn_patch=8, hidden=(32,)))
    assert agent.q_net.encoder.convs[0].stride == (8, 8)


def test_cnn_patch_must_divide_the_image() -> None:
    with pytest.raises(ValueError, match="divide"):
        CNNEncoder((56, 56, 3), patch=5)
    with pytest.raises(ValueError, match="cnn_patch"):
        DQNConfig(encoder="cnn", cnn_patch=-1)


def test_per_goal_epsilon_runs_one_schedule_per_goal_and_survives_a_checkpoint() -> None:
    torch.manual_seed(0)
    cfg = DQNConfig(hidden=(16,), eps_start=1.0, eps_end=0.0, eps_decay_steps=50, eps_per_goal=True)
    agent = make_dqn((4,), goal_dim=3, num_actions=5, config=cfg)
    obs = np.zeros((2, 4), np.float32)
    practised, new = np.array([1, 0, 0], np.float32), np.array([0, 1, 0], np.float32)
    for _ in range(50):  # 50 exploring steps under the practised goal: its ε is down to 0
        agent.act(obs[:1], practised[None], explore=True, step=10**6)
    greedy = agent.act(obs, np.stack([practised, new]), explore=False, step=0)
    restored = make_dqn((4,), goal_dim=3, num_actions=5, config=cfg)
    restored.load_state_dict(agent.state_dict())
    for learner in (agent, restored):
        actions = np.stack([learner.act(obs, np.stack([practised, new]), explore=True, step=10**6) for _ in range(60)])
        assert (actions[:, 0] == greedy[0]).all()  # practised: greedy whatever the run's step
        assert len(set(actions[:, 1])) > 1  # new goal: ε starts at 1
    assert restored.goal_steps == agent.goal_steps and agent.goal_steps[practised.tobytes()] == 110
    # The run-wide schedule (the default) ignores which goal a row has.
    plain = make_dqn((4,), goal_dim=3, num_actions=5, config=DQNConfig(hidden=(16,), eps_end=0.0, eps_decay_steps=50))
    late = np.stack([plain.act(obs, np.stack([practised, new]), explore=True, step=50) for _ in range(20)])
    assert (late == plain.act(obs, np.stack([practised, new]), explore=False, step=0)).all()
    assert "goal_steps" not in plain.state_dict()


def test_reach_clock_shares_one_schedule_among_goals_with_the_same_reach_literals() -> None:
    torch.manual_seed(0)
    cfg = DQNConfig(hidden=(16,), eps_start=1.0, eps_end=0.0, eps_decay_steps=50, eps_per_goal=True, eps_goal_clock="reach")
    reach_mask = np.array([True, True, False, False])  # entries 0-1 reach literals, 2-3 maintain literals
    agent = make_dqn((4,), goal_dim=4, num_actions=5, config=cfg, reach_mask=reach_mask)
    obs = np.zeros((3, 4), np.float32)
    practised = np.array([1, 0, 0, 0], np.float32)
    constrained = np.array([1, 0, 1, 1], np.float32)  # the same reach literal under maintain literals
    other = np.array([0, 1, 1, 0], np.float32)
    for _ in range(50):
        agent.act(obs[:1], practised[None], explore=True, step=0)
    goals = np.stack([practised, constrained, other])
    greedy = agent.act(obs, goals, explore=False, step=0)
    actions = np.stack([agent.act(obs, goals, explore=True, step=0) for _ in range(60)])
    assert (actions[:, 1] == greedy[1]).all()  # its clock is the practised goal's: ε is 0
    assert len(set(actions[:, 2])) > 1  # another reach literal: its own clock, ε starts at 1
    # One clock per goal vector (the default) treats the constrained goal as new.
    per_vector = make_dqn((4,), goal_dim=4, num_actions=5, config=replace(cfg, eps_goal_clock="goal"), reach_mask=reach_mask)
    for _ in range(50):
        per_vector.act(obs[:1], practised[None], explore=True, step=0)
    fresh = np.stack([per_vector.act(obs[:2], goals[:2], explore=True, step=0) for _ in range(60)])
    assert len(set(fresh[:, 1])) > 1


def test_reach_clock_is_refused_without_a_goal_layout() -> None:
    cfg = DQNConfig(hidden=(16,), eps_per_goal=True, eps_goal_clock="reach")
    obs_space, act_space = gym.spaces.Box(-1.0, 1.0, (4,)), gym.spaces.Discrete(5)
    with pytest.raises(LearnerMismatch, match="eps_goal_clock"):
        make_learner("dqn", obs_space, act_space, 4, sac=SACConfig(), dqn=cfg)
    assert make_learner("dqn", obs_space, act_space, 4, sac=SACConfig(), dqn=cfg, reach_mask=np.ones(4, bool)).clock_mask is not None
    with pytest.raises(ValueError, match="eps_goal_clock"):
        DQNConfig(eps_goal_clock="vector")
