"""The simple single-edge goal sampler gives plausible reach(X) ∧ maintain(!Y) goals of the goal space."""

from __future__ import annotations

import numpy as np
import pytest

from ltlx.agents.goal_samplers import GoalSampler, SingleEdgeGoalSampler
from ltlx.taskgraph.goals import GoalLayout, GoalSpace

PROPS = ("J", "R", "W", "Y")


def test_single_edge_goals_are_open_and_fit_the_space() -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH_MAINTAIN_NEG)
    sampler: GoalSampler = SingleEdgeGoalSampler(layout)
    rng = np.random.default_rng(0)
    labels = rng.random((500, 4)) < 0.3
    goals = sampler.sample(np.arange(500), np.zeros((500, 1)), labels, rng)
    seen = set()
    for label, goal in zip(labels, goals, strict=True):
        true = {p for p, v in zip(PROPS, label, strict=True) if v}
        assert goal.fits(layout.space) and len(goal.reach) == 1
        (x, vx), = goal.reach
        assert vx and (x not in true or len(true) == 4)
        if len(true) <= 2:  # two free propositions exist, so a maintain literal must be there
            (y, vy), = goal.maintain
            assert not vy and y != x and y not in true
        if len(true) < 4:
            assert goal.reward(true) == 0  # neither reached nor violated when it is set
        if goal.maintain:
            seen.add((x, goal.maintain[0][0]))
    assert len(seen) == 12  # every ordered pair (X, Y) of distinct colours occurs


def test_reach_only_space_gets_reach_only_goals() -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH)
    goals = SingleEdgeGoalSampler(layout).sample(np.arange(50), np.zeros((50, 1)), np.zeros((50, 4), bool), np.random.default_rng(1))
    assert all(not g.maintain and g.fits(GoalSpace.REACH) for g in goals)


def test_sampler_is_reproducible_from_the_rng() -> None:
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    sampler = SingleEdgeGoalSampler(layout, maintain_prob=0.5)
    labels = np.zeros((20, 4), bool)
    a = sampler.sample(np.arange(20), labels, labels, np.random.default_rng(3))
    b = sampler.sample(np.arange(20), labels, labels, np.random.default_rng(3))
    assert a == b and any(g.maintain for g in a) and any(not g.maintain for g in a)


def test_invalid_maintain_probability_is_rejected() -> None:
    with pytest.raises(ValueError):
        SingleEdgeGoalSampler(GoalLayout(PROPS, GoalSpace.REACH_MAINTAIN_NEG), maintain_prob=2.0)
