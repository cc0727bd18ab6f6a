"""The pursuit controller on hand-made label sequences (no env, no learner)."""

from __future__ import annotations

import math

import pytest

from ltlx.explorer.pursuit import Event, Pursuit
from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal

pytestmark = pytest.mark.spot
AVOID = "!y U (w & (!j U r))"  # nodes: 0 initial, 1 after w, 2 y after w, 3 rejecting, 4 accepting


def no_shortcut(edge, goal: Goal) -> float:
    return math.inf if (edge.src, edge.dst) in ((0, 4), (0, 2)) else 1.0


def test_follows_the_plan_edge_by_edge() -> None:
    p = Pursuit(compile_formula(AVOID))
    first = p.reset(set(), no_shortcut)
    assert first.event is Event.STARTED and first.edge == (0, 1)
    assert dict(first.goal.reach)["w"] is True and ("y", False) in first.goal.maintain
    assert p.step(set()).event is Event.CONTINUE
    second = p.step({"w"})
    assert second.event is Event.EDGE_DONE and second.edge == (1, 4) and second.goal.reach == (("r", True),)
    done = p.step({"r"})
    assert done.event is Event.ACCEPTED and done.done and done.goal is None


def test_violation_and_initial_label() -> None:
    p = Pursuit(compile_formula(AVOID))
    p.reset(set(), no_shortcut)
    assert p.step({"y"}).event is Event.VIOLATED
    # The first state's label counts: starting on y violates at once.
    assert Pursuit(compile_formula(AVOID)).reset({"y"}).event is Event.VIOLATED
    assert Pursuit(compile_formula("F a")).reset({"a"}).event is Event.ACCEPTED


def test_off_plan_move_triggers_a_replan() -> None:
    p = Pursuit(compile_formula(AVOID))
    p.reset(set(), no_shortcut)
    p.step({"w"})  # now at 1, pursuing 1 -> 4 (reach r, keep !j & !y)
    off = p.step({"j"}, no_shortcut)  # j before r: back to waiting for w (node 0)
    assert off.event is Event.OFF_PLAN and off.node == 0 and off.edge == (0, 1) and p.replans == 1


def test_step_budget_excludes_the_edge_then_retries() -> None:
    p = Pursuit(compile_formula("!a U b"), edge_step_budget=3)
    start = p.reset(set())
    assert start.edge is not None
    events = [p.step(set()).event for _ in range(3)]
    assert events[:2] == [Event.CONTINUE, Event.CONTINUE]
    # The only edge timed out; with nothing else plannable the exclusion is lifted once.
    assert events[2] is Event.TIMEOUT and p.current[1] == start.goal
    assert [p.step(set()).event for _ in range(3)][-1] is Event.NO_PLAN


@pytest.mark.parametrize("max_retries", [0, 2, 5])
def test_max_retries_is_how_often_an_exhausted_node_is_tried_again(max_retries: int) -> None:
    p = Pursuit(compile_formula("!a U b"), edge_step_budget=3, max_retries=max_retries)
    p.reset(set())
    events = [p.step(set()).event for _ in range(3 * (max_retries + 1))]
    assert events.count(Event.TIMEOUT) == max_retries and events[-1] is Event.NO_PLAN


def test_unlimited_retries_never_give_up_while_a_way_on_exists() -> None:
    p = Pursuit(compile_formula("!a U b"), edge_step_budget=3, max_retries=None)
    p.reset(set())
    events = [p.step(set()).event for _ in range(300)]
    assert Event.NO_PLAN not in events and events.count(Event.TIMEOUT) == 100
    assert p.step({"b"}).event is Event.ACCEPTED
    # Pruned edges are no way on: with nothing plannable at all it still ends at once.
    assert Pursuit(compile_formula("!a U b"), max_retries=None).reset(set(), lambda e, g: math.inf).event is Event.NO_PLAN


def test_no_plan_when_every_edge_is_pruned() -> None:
    p = Pursuit(compile_formula("!a U b"))
    assert p.reset(set(), lambda e, g: math.inf).event is Event.NO_PLAN


def _no_joint_ab(edge, goal: Goal) -> float:
    """F(a & (a U b)) with a & b never seen together: only the way through node 1 is plannable."""
    return math.inf if dict(goal.reach).get("a") and dict(goal.reach).get("b") else 1.0


@pytest.mark.parametrize("exclude", [False, True])
def test_a_deviation_can_exclude_the_edge_it_left(exclude: bool) -> None:
    p = Pursuit(compile_formula("F(a & (a U b))"), exclude_deviations=exclude)
    p.reset(set(), _no_joint_ab)
    assert p.step({"a"}, _no_joint_ab).edge == (1, 2)  # reach b, keep a
    events = []
    for _ in range(4):  # lose a on the way to b, then take a again
        events.append(p.step(set(), _no_joint_ab).event)
        if events[-1] is Event.NO_PLAN:
            break
        events.append(p.step({"a"}, _no_joint_ab).event)
    if exclude:
        # the edge is excluded after the first loss; its one retry goes the same way, then no plan
        assert events == [Event.OFF_PLAN, Event.EDGE_DONE, Event.NO_PLAN]
    else:
        assert events == [Event.OFF_PLAN, Event.EDGE_DONE] * 4 and p.replans == 4
