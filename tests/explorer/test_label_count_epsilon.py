"""`explorer.label_count_epsilon`: a floor c / √N(label) under the learner's exploration ε."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ltlx.agents.config import DQNConfig
from ltlx.agents.dqn import make_dqn
from ltlx.explorer.config import ExplorerConfig
from ltlx.explorer.explorer import Explorer
from ltlx.explorer.goal_stats import GoalTracker
from tests.explorer.toy_explorer import LAYOUT, labels, toy_explorer

pytestmark = pytest.mark.spot


def test_label_visits_count_whole_labels() -> None:
    tr = GoalTracker(LAYOUT)
    tr.observe(labels(("a",), ("a",), ("a", "b"), ()), None)
    tr.observe(labels(("a",)), labels(()))
    # {a} three times, {a, b} once, {} once; {b} and {a, b, c} never, and {a} is not {a, b}
    assert tr.label_visits(labels(("a",), ("a", "b"), (), ("b",), ("a", "b", "c"))).tolist() == [3, 1, 1, 0, 0]


def _explorer(c: float) -> Explorer:
    """{} seen 100 times, {a} 4 times, {a, b} once."""
    ex, _ = toy_explorer(ExplorerConfig(label_count_epsilon=c), labels(*([()] * 101), *([("a",)] * 4), ("a", "b")))
    return ex


def test_the_floor_is_c_over_the_root_of_the_label_visits_and_at_most_one() -> None:
    floor = _explorer(2.0).epsilon_floor(labels((), ("a",), ("a", "b"), ("c",)))
    assert floor is not None
    # {}: 100 visits, 2 / 10; {a}: 4 visits, 2 / 2; {a, b}: once, 2 capped at 1; {c}: never seen, as once
    assert floor.tolist() == pytest.approx([0.2, 1.0, 1.0, 1.0])
    assert _explorer(0.0).epsilon_floor(labels(())) is None


def _greedy_agent(eps_per_goal: bool):  # type: ignore[no-untyped-def]
    """A DQN whose ε has decayed to 0 and whose greedy action is 2 everywhere."""
    cfg = DQNConfig(hidden=(8,), eps_start=0.0, eps_end=0.0, eps_per_goal=eps_per_goal)
    agent = make_dqn((3,), goal_dim=2, num_actions=4, config=cfg)
    with torch.no_grad():
        for p in agent.q_net.parameters():
            p.zero_()
        agent.q_net.head[-1].bias.copy_(torch.tensor([0.0, 0.1, 0.5, 0.2]))
    return agent


@pytest.mark.parametrize("eps_per_goal", [False, True], ids=["one-schedule", "per-goal"])
def test_rows_explore_at_least_at_their_floor(eps_per_goal: bool) -> None:
    agent = _greedy_agent(eps_per_goal)
    n = 4000
    obs, goal = np.zeros((n, 3), np.float32), np.zeros((n, 2), np.float32)
    floor = np.repeat([0.0, 0.5, 1.0], [n // 4, n // 4, n // 2])
    torch.manual_seed(0)
    actions = agent.act(obs, goal, explore=True, step=10**6, epsilon_floor=floor)
    off_greedy = actions != 2
    assert not off_greedy[: n // 4].any()  # floor 0: ε stays at its schedule's 0
    # a random action is the greedy one a quarter of the time: 3/8 and 3/4 of the rows leave it
    assert off_greedy[n // 4 : n // 2].mean() == pytest.approx(0.375, abs=0.05)
    assert off_greedy[n // 2 :].mean() == pytest.approx(0.75, abs=0.04)
    greedy = agent.act(obs, goal, explore=False, step=10**6, epsilon_floor=np.ones(n))
    assert greedy.tolist() == [2] * n  # greedy acts take no floor, not even one of 1


def test_the_option_is_checked() -> None:
    with pytest.raises(ValueError, match="label_count_epsilon: must be >= 0"):
        ExplorerConfig(label_count_epsilon=-0.5)
