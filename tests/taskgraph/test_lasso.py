"""Lasso planning on hand-built task graphs: prefix + loop_weight × cycle, stays, ε-edges, violations."""

from __future__ import annotations

import math

import pytest

from ltlx.taskgraph.goals import Goal, GoalSpace
from ltlx.taskgraph.model import TaskEdge, TaskGraph, TaskNode
from ltlx.taskgraph.plan import lasso_path, shortest_path

A, B, C = Goal.of(reach={"a": True}), Goal.of(reach={"b": True}), Goal.of(reach={"c": True})
STAY_A = Goal.of(maintain={"a": True})


def graph(edges: list[TaskEdge], accepting: set[int], n: int, rejecting: frozenset[int] = frozenset()) -> TaskGraph:
    nodes = tuple(TaskNode(q, ((),), "true") for q in range(n))
    return TaskGraph(GoalSpace.FULL, 0, frozenset(), rejecting, nodes, tuple(edges), (), acceptance="buchi", accepting_nodes=frozenset(accepting))


def by_goal(weights: dict[Goal, float]):  # noqa: ANN201
    return lambda edge, goal: weights[goal]


def test_prefix_then_cycle_through_the_accepting_node() -> None:
    # 0 -a-> 1 (accepting) -b-> 2 -c-> 1
    g = graph([TaskEdge(0, 1, (A,), False), TaskEdge(1, 2, (B,), False), TaskEdge(2, 1, (C,), False)], {1}, 3)
    plan = lasso_path(g, weight=by_goal({A: 1.0, B: 2.0, C: 3.0}))
    assert plan is not None and plan.nodes == (0, 1, 2, 1) and plan.loop == 1
    assert [s.goal for s in plan.prefix] == [A] and [s.goal for s in plan.cycle] == [B, C]
    assert plan.cost == 1.0 + 5.0
    assert shortest_path(g) is None  # no goal node: co-safe planning finds nothing here


def test_loop_weight_trades_a_long_prefix_for_a_short_cycle() -> None:
    # Accepting node 1: cheap to reach, expensive loop; accepting node 3: dearer to reach, cheap stay.
    edges = [
        TaskEdge(0, 1, (A,), False), TaskEdge(1, 2, (B,), False), TaskEdge(2, 1, (C,), False),
        TaskEdge(0, 3, (B,), False), TaskEdge(3, 3, (STAY_A,), False),
    ]  # fmt: skip
    g = graph(edges, {1, 3}, 4)
    w = by_goal({A: 1.0, B: 3.0, C: 3.0, STAY_A: 0.5})
    # loop_weight 1: via 1 costs 1 + 6 = 7, via 3 costs 3 + 0.5 = 3.5; loop_weight 0: prefixes decide.
    assert lasso_path(g, weight=w).nodes == (0, 3, 3)
    assert lasso_path(g, weight=w, loop_weight=0.0).nodes == (0, 1, 2, 1)
    stay = lasso_path(g, weight=w).cycle
    assert len(stay) == 1 and stay[0].stay and stay[0].goal == STAY_A


def test_gcrl_omega_of_five_prefers_the_short_loop() -> None:
    # via 1: prefix 1, loop 2 (two unit edges); via 3: prefix 4, stay 0.5. ω=1: 3 < 4.5; ω=5: 11 > 6.5.
    edges = [
        TaskEdge(0, 1, (A,), False), TaskEdge(1, 2, (B,), False), TaskEdge(2, 1, (A,), False),
        TaskEdge(0, 3, (C,), False), TaskEdge(3, 3, (STAY_A,), False),
    ]  # fmt: skip
    g = graph(edges, {1, 3}, 4)
    w = by_goal({A: 1.0, B: 1.0, C: 4.0, STAY_A: 0.5})
    assert lasso_path(g, weight=w, loop_weight=1.0).nodes[1] == 1
    five = lasso_path(g, weight=w, loop_weight=5.0)
    assert five.nodes == (0, 3, 3) and five.cost == pytest.approx(4.0 + 5 * 0.5)


def test_violations_infinite_weights_and_epsilon_edges() -> None:
    edges = [
        TaskEdge(0, 1, (A,), False), TaskEdge(1, 2, (), False, epsilon=True),
        TaskEdge(2, 2, (STAY_A,), False), TaskEdge(2, 3, (B,), True), TaskEdge(0, 4, (C,), False), TaskEdge(4, 4, (STAY_A,), False),
    ]  # fmt: skip
    g = graph(edges, {2, 4}, 5, rejecting=frozenset({3}))
    calls: list[tuple[int, int]] = []

    def weigh(edge: TaskEdge, goal: Goal) -> float:
        calls.append((edge.src, edge.dst))
        return math.inf if goal == C else 1.0

    plan = lasso_path(g, weight=weigh)
    assert plan.nodes == (0, 1, 2, 2) and [s.epsilon for s in plan.steps] == [False, True, False]
    assert plan.steps[1].weight == 0.0 and (1, 2) not in calls and (2, 3) not in calls  # jumps and violations are never weighed
    assert lasso_path(g, start=3, weight=weigh) is None
    assert lasso_path(g, start=2, weight=weigh).nodes == (2, 2)  # already accepting: empty prefix


def test_no_lasso_without_a_reachable_cycle() -> None:
    g = graph([TaskEdge(0, 1, (A,), False)], {1}, 2)  # accepting node 1, but no way to come back
    assert lasso_path(g) is None
    with pytest.raises(ValueError, match="loop_weight"):
        lasso_path(g, loop_weight=-1.0)
