from __future__ import annotations

import math

import pytest

from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.plan import shortest_path

pytestmark = pytest.mark.spot


def test_unit_weights_take_the_fewest_edges() -> None:
    plan = shortest_path(compile_formula("!y U (w & (!j U r))").task_graph)
    assert plan is not None and plan.nodes == (0, 4)
    assert plan.steps[0].goal.reach == (("r", True), ("w", True))


def test_weights_choose_the_path_and_the_goal_per_edge() -> None:
    g = compile_formula("!y U (w & (!j U r))").task_graph

    def weight(edge, goal: Goal) -> float:
        if (edge.src, edge.dst) in ((0, 4), (0, 2)):
            return math.inf  # pruned, e.g. w and r at once is implausible
        return 1.0 + len(goal.maintain)  # prefer goals with fewer constraints

    plan = shortest_path(g, weight=weight)
    assert plan is not None and plan.nodes == (0, 1, 4)
    assert plan.steps[0].goal == Goal.of(reach={"j": False, "r": False, "w": True}, maintain={"y": False})
    assert plan.cost == pytest.approx(2.0 + 3.0)


def test_no_path_and_start_at_goal() -> None:
    g = compile_formula("!a U b").task_graph
    assert shortest_path(g, weight=lambda e, goal: math.inf) is None
    goal_node = next(iter(g.goal_nodes))
    assert shortest_path(g, start=goal_node).steps == ()


def test_negative_weights_are_refused() -> None:
    with pytest.raises(ValueError):
        shortest_path(compile_formula("F a").task_graph, weight=lambda e, goal: -1.0)
