"""`act_average`: greedy actions come from a moving average of the Q-network's weights."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ltlx.agents.build import build_learner
from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.buffers.replay import Batch

OBS, GOALS = np.zeros((4, 3), np.float32), np.zeros((4, 2), np.float32)


def _agent(rate: float):  # type: ignore[no-untyped-def]
    torch.manual_seed(0)
    return make_dqn((3,), goal_dim=2, num_actions=3, config=DQNConfig(hidden=(8,), act_average=rate, eps_start=0.0, eps_end=0.0))


def _set_bias(net: torch.nn.Module, bias: list[float]) -> None:
    with torch.no_grad():  # Q(s, g, a) = bias[a] everywhere
        for p in net.parameters():
            p.zero_()
        net.head[-1].bias.copy_(torch.tensor(bias))


def _batch(n: int = 16) -> Batch[torch.Tensor]:
    rng = np.random.default_rng(0)
    return Batch(
        obs=rng.random((n, 3)).astype(np.float32), action=rng.integers(3, size=n), next_obs=rng.random((n, 3)).astype(np.float32),
        goal=np.eye(2, dtype=np.float32)[rng.integers(2, size=n)], reward=rng.choice([-1.0, 0.0, 1.0], n).astype(np.float32),
        terminal=rng.random(n) < 0.5, relabelled=np.zeros(n, bool), index=np.arange(n), steps=np.ones(n, np.int64),
    ).to_torch("cpu")  # fmt: skip


def test_without_the_option_there_is_no_average_and_greedy_acts_online() -> None:
    agent = _agent(0.0)
    assert agent.q_average is None and "q_average" not in agent.state_dict()
    _set_bias(agent.q_net, [0.1, 0.5, 0.2])
    assert agent.act(OBS, GOALS, explore=False, step=0).tolist() == [1, 1, 1, 1]


def test_greedy_actions_follow_the_average_and_exploring_ones_the_online_network() -> None:
    agent = _agent(0.01)
    _set_bias(agent.q_net, [0.1, 0.5, 0.2])
    _set_bias(agent.q_average, [0.6, 0.0, 0.2])
    assert agent.act(OBS, GOALS, explore=False, step=0).tolist() == [0, 0, 0, 0]
    assert agent.act(OBS, GOALS, explore=True, step=10**9).tolist() == [1, 1, 1, 1]  # ε = 0: online greedy
    # the explorer's values stay the online network's
    np.testing.assert_allclose(agent.value(OBS, GOALS), 0.5)


def test_every_update_moves_the_average_by_the_rate_towards_the_online_weights() -> None:
    rate = 0.25
    agent = _agent(rate)
    before = [p.detach().clone() for p in agent.q_average.parameters()]
    agent.update(_batch())
    moved = False
    for old, avg, online in zip(before, agent.q_average.parameters(), agent.q_net.parameters(), strict=True):
        torch.testing.assert_close(avg, old + rate * (online - old))
        moved |= not torch.equal(avg, old)
    assert moved


def test_the_average_survives_a_checkpoint_and_a_rebuild_from_the_spec() -> None:
    agent = _agent(0.5)
    for _ in range(3):
        agent.update(_batch())
    rebuilt = build_learner(agent.spec(), "cpu")
    rebuilt.load_state_dict(agent.state_dict())
    for a, b in zip(agent.q_average.parameters(), rebuilt.q_average.parameters(), strict=True):
        assert torch.equal(a, b)
    assert not all(torch.equal(a, b) for a, b in zip(rebuilt.q_average.parameters(), rebuilt.q_net.parameters(), strict=True))


@pytest.mark.parametrize("rate", [-0.1, 1.0])
def test_the_rate_is_validated(rate: float) -> None:
    with pytest.raises(ValueError, match="act_average"):
        DQNConfig(act_average=rate)
