"""`random_action_floor`: exploring steps draw random actions among those valued above the floor."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn


def _agent(floor: float | None, bias: list[float], guard: bool = False):  # type: ignore[no-untyped-def]
    cfg = DQNConfig(hidden=(8,), eps_start=1.0, eps_end=1.0, random_action_floor=floor, self_loop_guard=guard)
    agent = make_dqn((3,), goal_dim=2, num_actions=len(bias), config=cfg)
    with torch.no_grad():  # Q(s, g, a) = bias[a] everywhere
        for p in agent.q_net.parameters():
            p.zero_()
        agent.q_net.head[-1].bias.copy_(torch.tensor(bias))
    return agent


def _random_actions(agent, n: int = 2000) -> np.ndarray:  # type: ignore[no-untyped-def]
    torch.manual_seed(0)
    obs, goal = np.random.default_rng(0).random((n, 3)).astype(np.float32), np.zeros((n, 2), np.float32)
    return agent.act(obs, goal, explore=True, step=0)


def test_actions_predicted_to_violate_are_never_explored() -> None:
    bias = [0.2, -0.95, 0.1, -0.9, 0.0]  # actions 1 and 3: Q near -1, a predicted violation
    plain = np.bincount(_random_actions(_agent(None, bias)), minlength=5)
    floored = np.bincount(_random_actions(_agent(-0.5, bias)), minlength=5)
    assert plain[1] > 300 and plain[3] > 300  # uniform: about 400 each
    assert floored[1] == 0 and floored[3] == 0
    # the rest stay uniform among themselves
    assert floored[[0, 2, 4]].min() > 550 and floored.sum() == 2000


def test_with_every_action_below_the_floor_all_are_explored() -> None:
    counts = np.bincount(_random_actions(_agent(-0.5, [-0.9, -0.8, -0.99])), minlength=3)
    assert counts.min() > 550


def test_greedy_actions_ignore_the_floor() -> None:
    agent = _agent(0.5, [0.2, 0.3, 0.1])
    obs, goal = np.zeros((4, 3), np.float32), np.zeros((4, 2), np.float32)
    assert agent.act(obs, goal, explore=False, step=0).tolist() == [1, 1, 1, 1]


def test_the_floor_and_the_self_loop_guard_compose() -> None:
    agent = _agent(-0.5, [0.2, -0.95, 0.1, 0.0], guard=True)
    obs, goal = np.zeros((500, 3), np.float32), np.zeros((500, 2), np.float32)
    torch.manual_seed(1)
    first = agent.act(obs, goal, explore=True, step=0)
    second = agent.act(obs, goal, explore=True, step=0)  # same observation: `first` is ruled out
    assert not (first == 1).any() and not (second == 1).any()
    assert (first != second).all()


def test_the_floor_is_validated() -> None:
    with pytest.raises(ValueError, match="random_action_floor"):
        DQNConfig(random_action_floor=1.0)
