from __future__ import annotations

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlx.taskgraph.goals import Goal, GoalLayout, GoalSpace, GoalType, goal_reward

PROPS = ("J", "R", "W", "Y")


def test_layout_is_documented_order() -> None:
    full = GoalLayout(PROPS, GoalSpace.FULL)
    assert full.dim == 16
    assert full.slot_names()[:4] == ("reach(J)", "reach(!J)", "maintain(J)", "maintain(!J)")
    avoid = GoalLayout(PROPS, GoalSpace.REACH_MAINTAIN_NEG)
    assert avoid.slot_names() == (
        "reach(J)", "maintain(!J)", "reach(R)", "maintain(!R)", "reach(W)", "maintain(!W)", "reach(Y)", "maintain(!Y)",
    )  # fmt: skip
    assert avoid.slot("W", GoalType.MAINTAIN_NEG) == 5
    with pytest.raises(KeyError):
        avoid.slot("W", GoalType.MAINTAIN_POS)


@st.composite
def goals_in(draw: st.DrawFn, space: GoalSpace) -> Goal:
    reach, maintain = {}, {}
    for p in PROPS:
        t = draw(st.sampled_from((None, *space.types)))
        if t in (GoalType.REACH_POS, GoalType.REACH_NEG):
            reach[p] = t is GoalType.REACH_POS
        elif t is not None:
            maintain[p] = t is GoalType.MAINTAIN_POS
    return Goal.of(reach, maintain)


@settings(max_examples=200, deadline=None)
@given(data=st.data(), space=st.sampled_from(list(GoalSpace)))
def test_encode_decode_round_trip(data: st.DataObject, space: GoalSpace) -> None:
    layout = GoalLayout(PROPS, space)
    goal = data.draw(goals_in(space))
    vec = layout.encode(goal)
    assert vec.shape == (layout.dim,) and set(np.unique(vec)) <= {0.0, 1.0}
    assert layout.decode(vec) == goal


def test_encode_rejects_goals_outside_the_space() -> None:
    with pytest.raises(KeyError):
        GoalLayout(PROPS, GoalSpace.REACH).encode(Goal.of(maintain={"Y": False}))


# (goal, label, R): reach W while maintaining !Y, and a full-space goal.
CASES = [
    (Goal.of({"W": True}, {"Y": False}), set(), 0),
    (Goal.of({"W": True}, {"Y": False}), {"W"}, 1),
    (Goal.of({"W": True}, {"Y": False}), {"W", "Y"}, -1),  # violation wins over success
    (Goal.of({"W": True}, {"Y": False}), {"Y"}, -1),
    (Goal.of({"W": True}, {"Y": False}), {"J", "R"}, 0),
    (Goal.of({"J": False, "R": True}, {"W": True}), {"R", "W"}, 1),
    (Goal.of({"J": False, "R": True}, {"W": True}), {"R"}, -1),
    (Goal.of({"J": False, "R": True}, {"W": True}), {"J", "R", "W"}, 0),
    (Goal.of({"J": False}), set(), 1),
    # a goal of maintain literals only is a safety goal: violated or open, never a success
    (Goal.of(maintain={"W": True}), {"W"}, 0),
    (Goal.of(maintain={"W": True}), set(), -1),
    (Goal.of(maintain={"W": True, "J": False}), {"W", "R"}, 0),
    (Goal.of(maintain={"W": True, "J": False}), {"W", "J"}, -1),
    (Goal.of(maintain={"Y": False}), set(), 0),
    (Goal.of(), set(), 1),  # the empty goal, true, holds at once
]


@pytest.mark.parametrize(("goal", "label", "expected"), CASES)
def test_reward_single(goal: Goal, label: set[str], expected: int) -> None:
    assert goal.reward(label) == expected


def test_reward_vectorised_numpy_and_torch_agree_with_the_table() -> None:
    layout = GoalLayout(PROPS, GoalSpace.FULL)
    goals = layout.encode_many(g for g, _, _ in CASES)
    labels = np.stack([layout.encode_label(lab) for _, lab, _ in CASES])
    expected = np.array([r for _, _, r in CASES], dtype=np.float32)
    reward, terminal = goal_reward(labels, goals, layout)
    np.testing.assert_array_equal(reward, expected)
    np.testing.assert_array_equal(terminal, expected != 0)
    t_reward, t_terminal = goal_reward(torch.from_numpy(labels), torch.from_numpy(goals), layout)
    assert torch.equal(t_reward, torch.from_numpy(expected))
    assert torch.equal(t_terminal, torch.from_numpy(expected != 0))


def test_reward_broadcasts_over_leading_dimensions() -> None:
    layout = GoalLayout(PROPS, GoalSpace.REACH_MAINTAIN_NEG)
    goal = layout.encode(Goal.of({"W": True}, {"Y": False}))
    labels = np.zeros((3, 5, 4), dtype=bool)
    labels[1, :, 2] = True  # W
    reward, _ = goal_reward(labels, np.broadcast_to(goal, (3, 5, layout.dim)), layout)
    assert reward.shape == (3, 5)
    assert (reward[1] == 1).all() and (reward[0] == 0).all()


def test_goal_rejects_a_proposition_twice() -> None:
    with pytest.raises(ValueError):
        Goal.of(reach={"a": True}, maintain={"a": False})
