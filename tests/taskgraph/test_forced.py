"""`ForcedEdges` and `with_forced_edges`: which edges of an infinite task need no move, priced
before any learned or scripted weight."""

from __future__ import annotations

import math

import pytest

from ltlx.taskgraph.compile import compile_formula
from ltlx.taskgraph.forced import ForcedEdges, single_proposition_labels, with_forced_edges
from ltlx.taskgraph.goals import Goal
from ltlx.taskgraph.model import TaskEdge
from ltlx.taskgraph.plan import lasso_path

pytestmark = pytest.mark.spot


def test_the_exits_of_a_patrols_accepting_node_need_no_move_on_any_one_proposition_label() -> None:
    compiled = compile_formula("GF a & GF b & GF c", infinite=True)
    graph = compiled.task_graph
    forced = ForcedEdges(compiled, single_proposition_labels(("a", "b", "c")))
    (accepting,) = graph.accepting_nodes
    away = [n.id for n in graph.nodes if n.id != accepting][0]
    exits = [e for e in graph.edges if e.src == accepting and not e.violation and e.dst != accepting]
    # Entered on one letter only, the node is left by the exit that letter picks: cost 0 from afar.
    free = [e for e in exits if forced.cost(e, e.goals[0], away, frozenset()) == 0.0]
    assert len(free) == 1
    # The stay needs a & b & c at once: no possible label holds it.
    stays = [e for e in graph.edges if e.stay]
    assert all(forced.cost(e, e.goals[0], away, frozenset()) == math.inf for e in stays)


def test_the_wrapped_weight_plans_a_patrol_whose_plain_weights_prune_every_exit() -> None:
    compiled = compile_formula("GF a & GF b & GF c", infinite=True)
    graph = compiled.task_graph
    (accepting,) = graph.accepting_nodes
    def plain(edge: TaskEdge, goal: Goal) -> float:
        return math.inf if edge.src == accepting else 1.0  # what a learner that never saw two at once says

    assert lasso_path(graph, weight=plain) is None
    forced = ForcedEdges(compiled, single_proposition_labels(("a", "b", "c")))
    where = (graph.initial, frozenset[str]())
    plan = lasso_path(graph, weight=with_forced_edges(forced, plain, lambda: where))
    assert plan is not None and plan.loop is not None
    assert sorted(p for s in plan.cycle for p, v in s.goal.reach if v) == ["a", "b", "c"]
    assert with_forced_edges(None, plain, lambda: where) is plain
